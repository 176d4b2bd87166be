// The run layer: case selection and its one given-twice message, the memory plan, run_cases()
// against sim::run_case one case at a time (bit for bit), streamed trace files against the
// held trace, the stop flag, and commit_outputs() as one all-or-nothing set.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "awquad/io/outputs.hpp"
#include "awquad/io/scenario_file.hpp"
#include "awquad/math/error.hpp"
#include "awquad/run/cases.hpp"
#include "awquad/run/memory_plan.hpp"
#include "awquad/run/outputs.hpp"
#include "awquad/sim/trace.hpp"
#include "support/errors.hpp"
#include "support/files.hpp"

namespace awquad::run {
namespace {

namespace fs = std::filesystem;

std::string error_of(const std::function<void()>& f) { return test::input_error_of(f, ""); }

sim::Scenario short_paper(double duration_s = 2.0) {
  return io::paper_scenario({{"simulation.duration", format_value(duration_s)}});
}

/// Keeps every row it is given (the streamed trace of a case).
class RowSink final : public io::TraceSink {
 public:
  explicit RowSink(std::vector<double>* rows) : rows_(rows), columns_(io::all_trace_columns()) {}
  const std::vector<std::size_t>& columns() const override { return columns_; }
  void write_rows(const double* rows, std::size_t n) override {
    rows_->insert(rows_->end(), rows, rows + n * columns_.size());
  }
  void close(const std::string&, const std::string&) override { closed = true; }
  bool closed = false;

 private:
  std::vector<double>* rows_;
  std::vector<std::size_t> columns_;
};

TEST(RunCases, ACaseGivenTwiceIsOneMessage) {
  const sim::Scenario sc = io::paper_scenario();
  // By index and name, and by the same index twice: the CLI's text.
  for (const std::vector<std::string>& keys : {std::vector<std::string>{"1", "case1_no_saturation"},
                                               std::vector<std::string>{"2", "3", "2"}}) {
    const std::string e = error_of([&] { select_cases(sc, keys); });
    const std::string name = sc.find_case(keys.back()).name;
    EXPECT_EQ(e, "--cases: case \"" + name + "\" is given twice") << e;
    EXPECT_EQ(e, std::string(case_given_twice(name).what()));
  }
  // Echoed text is escaped (user_text), as every message is.
  EXPECT_EQ(std::string(case_given_twice(std::string("a\nb", 3)).what()),
            "--cases: case \"a\\nb\" is given twice");
  // An unknown case is Scenario::find_case's message; no keys: every case, in order; an empty
  // list: no case.
  EXPECT_NE(
      error_of([&] { select_cases(sc, std::vector<std::string>{"7"}); }).find("expected one of"),
      std::string::npos);
  const auto all = select_cases(sc, std::nullopt);
  ASSERT_EQ(all.size(), sc.cases.size());
  for (std::size_t i = 0; i < all.size(); ++i) EXPECT_EQ(all[i].name, sc.cases[i].name);
  EXPECT_TRUE(select_cases(sc, std::vector<std::string>{}).empty());
  const auto some = select_cases(sc, std::vector<std::string>{"3", "case1_no_saturation"});
  ASSERT_EQ(some.size(), 2u);
  EXPECT_EQ(some[0].name, sc.cases[2].name);
  EXPECT_EQ(some[1].name, sc.cases[0].name);
}

TEST(RunCases, EqualRunCaseOneCaseAtATimeBitForBit) {
  const sim::Scenario sc = short_paper();
  RunPlan plan;
  plan.jobs = 2;
  plan.hold_traces = true;
  const CasesResult got = run_cases(sc, plan_cases(sc, std::nullopt, plan));
  ASSERT_EQ(got.status, CasesResult::Status::Finished);
  ASSERT_EQ(got.runs.size(), sc.cases.size());
  std::vector<sim::RunResult> ref;
  for (const auto& cs : sc.cases) ref.push_back(sim::run_case(sc, cs));
  for (std::size_t i = 0; i < ref.size(); ++i) {
    EXPECT_EQ(got.runs[i].case_spec.name, ref[i].case_spec.name);
    ASSERT_EQ(got.runs[i].trace.size(), ref[i].trace.size());
    EXPECT_EQ(0, std::memcmp(got.runs[i].trace.data(), ref[i].trace.data(),
                             ref[i].trace.size() * sizeof(sim::TraceRow)))
        << ref[i].case_spec.name;
  }
  const CaseTables t = case_tables(sc, got.runs);
  EXPECT_EQ(t.summary_json, io::summary_json(sc, ref));
  EXPECT_EQ(t.table_md, io::table_markdown(sc, ref));
  EXPECT_EQ(t.table_csv, io::table_csv(ref));
}

TEST(RunCases, StreamedRowsAreTheHeldTraceThinned) {
  const sim::Scenario sc = short_paper(1.0);
  std::vector<std::vector<double>> streamed(sc.cases.size());
  std::vector<RowSink*> sinks(sc.cases.size(), nullptr);
  RunPlan plan;
  plan.jobs = 3;
  plan.trace_every = 7;
  plan.open_sinks = [&](const sim::CaseSpec& cs) {
    std::size_t i = 0;
    while (sc.cases[i].name != cs.name) ++i;
    auto s = std::make_unique<RowSink>(&streamed[i]);
    sinks[i] = s.get();
    TraceSinks v;
    v.push_back(std::move(s));
    return v;
  };
  std::atomic<std::size_t> steps{0};
  plan.steps_done = &steps;
  CasesResult got = run_cases(sc, plan_cases(sc, std::nullopt, plan));
  ASSERT_EQ(got.sinks.size(), sc.cases.size());
  for (std::size_t i = 0; i < sc.cases.size(); ++i) {
    std::vector<double> ref;
    RowSink ref_sink(&ref);
    io::write_trace(got.runs[i].trace, {&ref_sink}, 7);
    EXPECT_EQ(streamed[i], ref) << sc.cases[i].name;  // the same doubles, the same rows
    EXPECT_GT(ref.size(), 0u);
    ASSERT_NE(sinks[i], nullptr);
    EXPECT_FALSE(sinks[i]->closed);  // open until commit_outputs
    EXPECT_EQ(got.sinks[i].size(), 1u);
  }
  EXPECT_GT(steps.load(), 0u);
}

TEST(RunCases, AStopRequestIsInterrupted) {
  const sim::Scenario sc = short_paper();
  std::atomic<bool> stop{true};
  RunPlan plan;
  plan.stop_requested = &stop;
  const CasesResult got = run_cases(sc, plan_cases(sc, std::vector<std::string>{"3"}, plan));
  EXPECT_EQ(got.status, CasesResult::Status::Interrupted);
  ASSERT_EQ(got.runs.size(), 1u);
  EXPECT_EQ(got.runs[0].metrics.outcome, sim::Outcome::Interrupted);
}

TEST(RunCases, PlanChecksTheMemoryBeforeAnyWork) {
  const sim::Scenario sc = short_paper(1e5);
  RunPlan plan;
  plan.hold_traces = true;
  const std::string e = error_of([&] { plan_cases(sc, std::nullopt, plan); });
  EXPECT_EQ(e.rfind("simulation.duration = 100000 s: the run would need about", 0), 0u) << e;
  plan.hold_traces = false;  // only the buffers of the cases at once
  EXPECT_NO_THROW(plan_cases(sc, std::nullopt, plan));
}

TEST(CommitOutputs, WritesTheSetAndKeepsNothingWhenStopped) {
  const sim::Scenario sc = short_paper(1.0);
  const fs::path dir = test::fresh_temp_path("run", "commit");
  OutputRequest req;
  req.out_dir = dir.string();
  req.trace_every = 5;
  std::atomic<bool> stop{false};
  req.stop_requested = &stop;
  {
    OutputSet set(req);
    RunPlan plan;
    plan.hold_traces = req.needs_traces();
    EXPECT_FALSE(plan.hold_traces);
    plan.trace_every = req.trace_every;
    plan.open_sinks = set.sink_factory();
    CasesResult res = run_cases(sc, plan_cases(sc, std::nullopt, plan));
    const CommitResult c = commit_outputs(set, sc, res);
    ASSERT_EQ(c.status, CommitResult::Status::Committed);
    EXPECT_EQ(c.table_md, io::table_markdown(sc, res.runs));
    EXPECT_EQ(test::read_text(dir / "summary.json"), io::summary_json(sc, res.runs));
    EXPECT_EQ(test::read_text(dir / "table.csv"), io::table_csv(res.runs));
    EXPECT_EQ(test::read_text(dir / "scenario.toml"), io::write_scenario(sc));
    // The streamed trace.csv equals the trace written afterwards (trace_every 5).
    for (const auto& cs : sc.cases) {
      sim::RunOptions o;
      const sim::RunResult r = sim::run_case(sc, cs, o);
      EXPECT_EQ(test::read_text(dir / cs.name / "trace.csv"), io::trace_csv(r.trace, 5)) << cs.name;
    }
  }
  // Stopped after the runs: commit_outputs keeps nothing of the new set.
  const std::string before = test::read_text(dir / "summary.json");
  {
    OutputSet set(req);
    RunPlan plan;
    plan.hold_traces = false;
    plan.open_sinks = set.sink_factory();
    CasesResult res = run_cases(sc, plan_cases(sc, std::vector<std::string>{"1"}, plan));
    stop = true;
    EXPECT_EQ(commit_outputs(set, sc, res).status, CommitResult::Status::Interrupted);
  }
  EXPECT_EQ(test::read_text(dir / "summary.json"), before);
  EXPECT_TRUE(fs::exists(dir / "case3_saturation_awc" / "trace.csv"));
  fs::remove_all(dir);
}

TEST(MemoryBudget, TheEstimateGrowsWithTheTraceAndIsCheckedAgainstTheBudget) {
  sim::Scenario sc = io::paper_scenario();
  RunMemoryPlan p;
  p.cases = 3;
  p.jobs = 3;
  const std::uint64_t rows = 30001;  // 30 s at 1 kHz
  EXPECT_GE(run_memory_estimate(sc, p), 3 * rows * sizeof(sim::TraceRow));
  EXPECT_LT(run_memory_estimate(sc, p), 600u << 20);  // the paper fits any sane budget
  p.record_trace = false;  // only the buffers of the cases running at once
  EXPECT_EQ(run_memory_estimate(sc, p), 3 * case_memory_estimate(sc));
  EXPECT_LT(run_memory_estimate(sc, p), 64u << 20);
  p.record_trace = true;
  sc.simulation.duration_s = 1e5;
  const std::string e = error_of([&] { check_run_memory(sc, p); });
  for (const char* frag : {"simulation.duration = 100000 s", "more than the memory budget",
                           "--no-trace", "--trace-every", "AWQUAD_MEMORY_BUDGET"})
    EXPECT_NE(e.find(frag), std::string::npos) << frag << " in " << e;
  ::setenv("AWQUAD_MEMORY_BUDGET", "2T", 1);
  EXPECT_EQ(io::memory_budget_bytes(), std::uint64_t{2} << 40);
  EXPECT_NO_THROW(check_run_memory(sc, p));
  ::setenv("AWQUAD_MEMORY_BUDGET", "lots", 1);
  EXPECT_THROW(io::memory_budget_bytes(), InputError);
  ::unsetenv("AWQUAD_MEMORY_BUDGET");
  EXPECT_LE(io::memory_budget_bytes(), io::kDefaultMemoryBudgetBytes);
}

}  // namespace
}  // namespace awquad::run
