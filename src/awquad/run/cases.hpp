#pragma once
/// @file Running the cases of a scenario: the one path of `awquad paper`, `run`, `compare` and
/// the Python module's runs (docs/architecture.md, "The run layer").
///
/// Two steps, so that everything is checked before any work: plan_cases() selects the cases
/// (names or 1-based indices, a case given twice is an error) and checks the memory the run
/// would hold against the budget; run_cases() then runs them in parallel on at most `jobs`
/// threads, with the caller's stop flag, progress counter and per-case trace sinks. The
/// outputs of a command are written by commit_outputs() (run/outputs.hpp).
#include <atomic>
#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "awquad/io/trace_files.hpp"
#include "awquad/math/error.hpp"
#include "awquad/sim/closed_loop.hpp"
#include "awquad/sim/scenario.hpp"

namespace awquad::run {

/// The one message for a case selected twice (`--cases 1,1`, a name and its index, or the
/// same in Python's run_cases): `--cases: case "NAME" is given twice`, NAME through user_text.
InputError case_given_twice(std::string_view case_name);

/// Which cases run: names or 1-based indices, in output order; std::nullopt: every case of the
/// scenario, in its order.
using CaseKeys = std::optional<std::vector<std::string>>;

/// The cases of `keys`. Throws InputError: an unknown key (Scenario::find_case), a case given
/// twice (case_given_twice).
std::vector<sim::CaseSpec> select_cases(const sim::Scenario& sc, const CaseKeys& keys);

/// The trace files of one case: opened (in the case's task) before it runs; its rows are
/// thinned by RunPlan::trace_every into them. The sinks are closed by commit_outputs().
using TraceSinks = std::vector<std::unique_ptr<io::TraceSink>>;
using SinkFactory = std::function<TraceSinks(const sim::CaseSpec&)>;

/// How the cases run.
struct RunPlan {
  int jobs = 0;             ///< threads running cases (a oneTBB arena); <= 0: all cores
  bool hold_traces = true;  ///< record each case's whole trace into its RunResult
  int trace_every = 1;      ///< every N-th row into the trace sinks (and the memory estimate)
  bool mat = false;         ///< results.mat will be written (one more trace in memory)
  /// When set and true (SIGINT, KeyboardInterrupt), the runs stop at their next control steps.
  const std::atomic<bool>* stop_requested = nullptr;
  /// When set, counts the control steps done (a progress display).
  std::atomic<std::size_t>* steps_done = nullptr;
  /// When set, the trace files of each case (streamed while it runs; nothing of them is held).
  SinkFactory open_sinks;
};

/// The selected, checked cases of a scenario and how they run (plan_cases()).
struct CaseBatch {
  std::vector<sim::CaseSpec> cases;
  RunPlan plan;
};

/// select_cases() and the memory check of the run (run::check_run_memory: the traces held when
/// plan.hold_traces, the buffers of min(cases, jobs) cases at once). Throws InputError.
CaseBatch plan_cases(const sim::Scenario& sc, const CaseKeys& keys, RunPlan plan);

/// What run_cases() did.
struct CasesResult {
  enum class Status { Finished, Interrupted };
  Status status = Status::Finished;
  std::vector<sim::RunResult> runs;  ///< one per case, in the batch's order
  std::vector<TraceSinks> sinks;     ///< one per case: its trace files, still open
  double wall_s = 0;                 ///< wall time of the runs [s]
};

/// Runs the batch's cases of `sc` (validated, gains resolved) in parallel; Interrupted when
/// plan.stop_requested was set before the end (the runs are then incomplete).
CasesResult run_cases(const sim::Scenario& sc, const CaseBatch& batch);

/// The texts every command makes of finished runs: summary.json, table.md and table.csv
/// (io/outputs).
struct CaseTables {
  std::string summary_json;
  std::string table_md;
  std::string table_csv;
};
CaseTables case_tables(const sim::Scenario& sc, const std::vector<sim::RunResult>& runs);

}  // namespace awquad::run
