#pragma once
/// @file The memory plan of a run: what a run of cases would hold at once is estimated before
/// any work, and a run over the budget (io::memory_budget_bytes) is refused with a message that
/// names the key behind the size and the knobs that shrink it (docs/scenario.md, "Memory
/// budget"). Used by paper/run/compare, the Python module's runs and the sweeps.
#include <cstddef>
#include <cstdint>
#include <string>

#include "awquad/io/memory_budget.hpp"
#include "awquad/sim/scenario.hpp"

namespace awquad::run {

/// What a paper/run/compare keeps in memory besides the fixed-size state.
struct RunMemoryPlan {
  std::size_t cases = 1;     ///< cases run (all traces are held until the outputs are written)
  bool record_trace = true;  ///< false with --no-trace: nothing grows with the duration
  int trace_every = 1;       ///< --trace-every: thins the CSV text (not the recorded trace)
  bool csv = true;           ///< trace.csv files are formatted
  bool mat = false;          ///< results.mat is written (one more copy of a trace at a time)
  std::size_t jobs = 1;      ///< cases run and formatted at once
};

/// Bytes a case holds while it runs, besides its trace, for the buffers whose size the
/// scenario sets [bytes]: the range sensor (its ray directions, the per-scan work arrays and
/// hits: measured ~106 bytes a ray, counted as kSensorBytesPerRay), the world (obstacles, the
/// course's included) and a fixed part.
inline constexpr std::uint64_t kSensorBytesPerRay = 128;
inline constexpr std::uint64_t kWorldBytesPerObstacle = 1024;
inline constexpr std::uint64_t kCaseFixedBytes = std::uint64_t{8} << 20;
std::uint64_t case_memory_estimate(const sim::Scenario& sc);

/// The parts of run_memory_estimate() [bytes].
struct RunMemoryEstimate {
  std::size_t at_once = 1;     ///< cases run at the same time: min(cases, jobs)
  std::uint64_t per_case = 0;  ///< case_memory_estimate()
  std::uint64_t cases = 0;     ///< per_case x at_once
  std::uint64_t traces = 0;    ///< the recorded traces and their text (0 without a trace)
  std::uint64_t total = 0;     ///< cases + traces
};

/// Estimated peak bytes that the scenario's sizes control: the buffers of the cases running at
/// once (case_memory_estimate() x min(cases, jobs)) and every case's recorded trace (rows x
/// sizeof(sim::TraceRow)), the CSV text of `jobs` traces at once (~20 bytes per cell) and, for
/// results.mat, one more trace. The one place this is estimated: streamed traces relax it here.
RunMemoryEstimate run_memory_breakdown(const sim::Scenario& sc, const RunMemoryPlan& plan);
std::uint64_t run_memory_estimate(const sim::Scenario& sc, const RunMemoryPlan& plan);

/// Throws InputError when run_memory_estimate() exceeds io::memory_budget_bytes(); the message
/// starts with the key behind the largest part (simulation.duration, sensor.columns and
/// sensor.rows, ...), gives the estimate, its parts and the budget, and the knobs: --no-trace,
/// --trace-every, a shorter duration, a smaller sensor, fewer --jobs, AWQUAD_MEMORY_BUDGET.
void check_run_memory(const sim::Scenario& sc, const RunMemoryPlan& plan);

}  // namespace awquad::run
