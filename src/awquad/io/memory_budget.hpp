#pragma once
/// @file The memory budget of a command: what a run would hold at once is estimated before any
/// work, and a run over the budget is refused with a message that names the key behind the size
/// and the knobs that shrink it (docs/scenario.md, "Memory budget").
#include <cstddef>
#include <cstdint>
#include <string>

#include "awquad/sim/scenario.hpp"

namespace awquad::io {

/// The default budget: the smaller of this and half the physical memory.
inline constexpr std::uint64_t kDefaultMemoryBudgetBytes = std::uint64_t{4} << 30;

/// The budget [bytes]: $AWQUAD_MEMORY_BUDGET when set (bytes, or a number with a suffix K, M,
/// G or T, powers of 1024, e.g. "8G"), else min(kDefaultMemoryBudgetBytes, physical memory / 2).
/// Throws InputError on a malformed $AWQUAD_MEMORY_BUDGET.
std::uint64_t memory_budget_bytes();

/// "4 GiB", "1.5 GiB", "300 MiB", "512 bytes".
std::string bytes_text(std::uint64_t bytes);

/// What a paper/run/compare keeps in memory besides the fixed-size state.
struct RunMemoryPlan {
  std::size_t cases = 1;      ///< cases run (all traces are held until the outputs are written)
  bool record_trace = true;   ///< false with --no-trace: nothing grows with the duration
  int trace_every = 1;        ///< --trace-every: thins the CSV text (not the recorded trace)
  bool csv = true;            ///< trace.csv files are formatted
  bool mat = false;           ///< results.mat is written (one more copy of a trace at a time)
  std::size_t jobs = 1;       ///< cases formatted at once
};

/// Estimated peak bytes that grow with simulation.duration x control_rate_hz: every case's
/// recorded trace (rows x sizeof(sim::TraceRow)), the CSV text of `jobs` traces at once
/// (~20 bytes per cell) and, for results.mat, one more trace. The one place this is estimated:
/// streamed traces relax it here.
std::uint64_t run_memory_estimate(const sim::Scenario& sc, const RunMemoryPlan& plan);

/// Throws InputError when run_memory_estimate() exceeds memory_budget_bytes(); the message
/// names simulation.duration (and the control rate), the estimate, the budget and the knobs:
/// --no-trace, --trace-every, a shorter duration, AWQUAD_MEMORY_BUDGET.
void check_run_memory(const sim::Scenario& sc, const RunMemoryPlan& plan);

}  // namespace awquad::io
