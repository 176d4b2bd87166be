#include "awquad/run/cases.hpp"

#include <fmt/format.h>

#include <chrono>
#include <optional>
#include <utility>

#include "awquad/io/outputs.hpp"
#include "awquad/math/user_text.hpp"
#include "awquad/run/memory_plan.hpp"
#include "awquad/run/parallel.hpp"

namespace awquad::run {

InputError case_given_twice(std::string_view case_name) {
  return InputError(fmt::format("--cases: case \"{}\" is given twice", user_text(case_name)));
}

std::vector<sim::CaseSpec> select_cases(const sim::Scenario& sc, const CaseKeys& keys) {
  if (!keys) return sc.cases;
  std::vector<sim::CaseSpec> cases;
  for (const std::string& key : *keys) {
    cases.push_back(sc.find_case(key));
    for (std::size_t j = 0; j + 1 < cases.size(); ++j)
      if (cases[j].name == cases.back().name) throw case_given_twice(cases.back().name);
  }
  return cases;
}

CaseBatch plan_cases(const sim::Scenario& sc, const CaseKeys& keys, RunPlan plan) {
  CaseBatch b{select_cases(sc, keys), std::move(plan)};
  // Trace files are streamed in chunks while the runs go (nothing of them is held); a whole
  // trace is held in memory only when plan.hold_traces.
  RunMemoryPlan mem;
  mem.cases = b.cases.size();
  mem.record_trace = b.plan.hold_traces;
  mem.trace_every = b.plan.trace_every;
  mem.csv = false;
  mem.mat = b.plan.mat;
  mem.jobs = static_cast<std::size_t>(thread_count(b.plan.jobs));
  check_run_memory(sc, mem);
  return b;
}

CasesResult run_cases(const sim::Scenario& sc, const CaseBatch& batch) {
  const RunPlan& plan = batch.plan;
  const std::vector<sim::CaseSpec>& cases = batch.cases;
  CasesResult out;
  out.runs.resize(cases.size());
  out.sinks.resize(cases.size());
  const auto t0 = std::chrono::steady_clock::now();
  parallel_runs(plan.jobs, cases.size(), [&](std::size_t i) {
    const sim::CaseSpec& cs = cases[i];
    sim::RunOptions opt;
    opt.record_trace = plan.hold_traces;
    opt.stop_requested = plan.stop_requested;
    opt.steps_done = plan.steps_done;
    std::optional<io::TraceThinner> thin;
    if (plan.open_sinks) {
      out.sinks[i] = plan.open_sinks(cs);
      std::vector<io::TraceSink*> raw;
      for (auto& p : out.sinks[i]) raw.push_back(p.get());
      thin.emplace(raw, plan.trace_every);
      opt.on_row = [&thin](const sim::TraceRow& row) { thin->add(row); };
    }
    out.runs[i] = sim::run_case(sc, cs, opt);
    if (thin) thin->finish();
  });
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (plan.stop_requested && plan.stop_requested->load())
    out.status = CasesResult::Status::Interrupted;
  return out;
}

CaseTables case_tables(const sim::Scenario& sc, const std::vector<sim::RunResult>& runs) {
  return {io::summary_json(sc, runs), io::table_markdown(sc, runs), io::table_csv(runs)};
}

}  // namespace awquad::run
