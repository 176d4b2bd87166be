#pragma once
/// @file The disk budget of a command: what its outputs would take on disk is estimated before
/// any work, and a run over the budget is refused with a message that gives the estimate, the
/// budget and the knobs that shrink it (docs/scenario.md, "Disk budget").
#include <cstddef>
#include <cstdint>
#include <string>

#include "awquad/sim/scenario.hpp"

namespace awquad::io {

/// The default budget: this fraction of the space free on the file system of --out.
inline constexpr double kDefaultDiskBudgetFraction = 0.5;

/// The space [bytes] free to awquad (statvfs f_bavail x f_frsize) on the file system that
/// holds `path`, or its nearest existing ancestor when it does not exist yet; UINT64_MAX when
/// it cannot be measured (a file system without a size, such as /proc, or a path that is not a
/// directory: then there is no default budget, and writing fails with its own error).
std::uint64_t free_disk_bytes(const std::string& path);

/// The budget [bytes] for outputs under `out_dir`: $AWQUAD_DISK_BUDGET when set (bytes, or a
/// number with a suffix K, M, G or T, powers of 1024, e.g. "20G"), else
/// kDefaultDiskBudgetFraction x free_disk_bytes(out_dir). Throws InputError on a malformed
/// $AWQUAD_DISK_BUDGET.
std::uint64_t disk_budget_bytes(const std::string& out_dir);

/// What a paper/run/compare writes.
struct RunDiskPlan {
  std::size_t cases = 1;          ///< cases run
  bool trace_csv = true;          ///< <case>/trace.csv
  bool trace_hdf5 = false;        ///< <case>/trace.h5
  std::size_t trace_columns = 0;  ///< --trace-columns (0 = all)
  int trace_every = 1;            ///< --trace-every
  bool mat = false;               ///< results.mat (every case's trace, all columns)
  bool figures = false;           ///< figures/ and report.html
};

/// Estimated bytes written [bytes], an upper bound for the traces: trace.csv up to 25 bytes a
/// value (the longest shortest form of a double and its comma), trace.h5 8 bytes a value in
/// whole chunks of 2048 rows plus its headers, results.mat its values uncompressed, and an
/// allowance for the figures, report.html and the small files.
std::uint64_t run_disk_estimate(const sim::Scenario& sc, const RunDiskPlan& plan);

/// Throws InputError when run_disk_estimate() exceeds disk_budget_bytes(out_dir); the message
/// gives the estimate, the budget and the knobs: --trace-every, --trace-columns, --no-trace,
/// fewer cases, a shorter simulation.duration, AWQUAD_DISK_BUDGET.
void check_run_disk(const sim::Scenario& sc, const RunDiskPlan& plan, const std::string& out_dir);

/// Throws InputError "<what> would write about <need> under <out_dir>, more than the disk
/// budget of ...; <knobs>, or raise the budget with AWQUAD_DISK_BUDGET" when `need` exceeds
/// disk_budget_bytes(out_dir) (for a sweep or a course).
void check_disk(std::uint64_t need, const std::string& out_dir, const std::string& what,
                const std::string& knobs);

}  // namespace awquad::io
