#include "awquad/io/disk_budget.hpp"

#include <fmt/format.h>
#include <sys/statvfs.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <limits>

#include "awquad/io/memory_budget.hpp"
#include "awquad/math/error.hpp"
#include "awquad/math/user_text.hpp"
#include "awquad/sim/trace.hpp"

namespace awquad::io {

namespace {

constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max();
constexpr std::uint64_t kCsvBytesPerValue = 25;  // "-2.2250738585072014e-308" and a comma
constexpr std::uint64_t kHdf5ChunkRows = 2048;   // trace_hdf5.cpp
constexpr std::uint64_t kMiB = std::uint64_t{1} << 20;

// Saturating arithmetic in long double: every product of a plan fits, however large.
std::uint64_t to_bytes(long double v) {
  return v >= 1.8e19L ? kMax : static_cast<std::uint64_t>(v);
}

/// The directory whose file system would hold `path`: path itself or its nearest existing
/// ancestor ("." for a relative path none of whose parts exists); "" when what exists there
/// is not a directory (writing fails with its own error).
std::string existing_ancestor(const std::string& path) {
  std::error_code ec;
  std::filesystem::path p = std::filesystem::absolute(path.empty() ? "." : path, ec);
  if (ec) return ".";
  while (!p.empty()) {
    if (std::filesystem::exists(p, ec)) return std::filesystem::is_directory(p, ec) ? p.string() : "";
    if (p == p.parent_path()) break;
    p = p.parent_path();
  }
  return ".";
}

bool budget_from_environment() {
  const char* env = std::getenv("AWQUAD_DISK_BUDGET");
  return env && *env;
}

std::string budget_text(std::uint64_t budget, const std::string& out_dir) {
  if (budget_from_environment()) return fmt::format("{} (AWQUAD_DISK_BUDGET)", bytes_text(budget));
  return fmt::format("{} (half of the {} free on the file system of {})", bytes_text(budget),
                     bytes_text(free_disk_bytes(out_dir)), user_text(out_dir));
}

}  // namespace

std::uint64_t free_disk_bytes(const std::string& path) {
  const std::string dir = existing_ancestor(path);
  struct statvfs st {};
  // A file system without a size (procfs, sysfs) holds no outputs: writing fails on its own.
  if (dir.empty() || ::statvfs(dir.c_str(), &st) != 0 || st.f_blocks == 0) return kMax;
  return to_bytes(static_cast<long double>(st.f_bavail) * static_cast<long double>(st.f_frsize));
}

std::uint64_t disk_budget_bytes(const std::string& out_dir) {
  if (budget_from_environment())
    return parse_byte_count("AWQUAD_DISK_BUDGET", std::getenv("AWQUAD_DISK_BUDGET"));
  const std::uint64_t free = free_disk_bytes(out_dir);
  if (free == kMax) return kMax;  // not measurable: no default limit
  return to_bytes(static_cast<long double>(free) * kDefaultDiskBudgetFraction);
}

std::uint64_t run_disk_estimate(const sim::Scenario& sc, const RunDiskPlan& plan) {
  const long double all_columns = static_cast<long double>(sim::trace_columns().size());
  const long double columns =
      plan.trace_columns > 0 ? static_cast<long double>(plan.trace_columns) : all_columns;
  const long double steps = static_cast<long double>(std::max(0L, sc.simulation.control_steps()));
  const long double every = static_cast<long double>(std::max(1, plan.trace_every));
  const long double rows = steps + 1;
  // Rows k with k mod every = 0, and the last one.
  const long double kept = std::floor(steps / every) + 2;
  const long double cases = static_cast<long double>(plan.cases);
  long double per_case = 4096;  // the case's directory entries
  if (plan.trace_csv) per_case += (kept + 1) * columns * kCsvBytesPerValue;
  if (plan.trace_hdf5)
    // Measured ~2.6 KiB of headers a column; the scenario and summary strings.
    per_case += std::ceil(kept / kHdf5ChunkRows) * kHdf5ChunkRows * columns * 8 + columns * 4096 +
                256 * 1024;
  // The figures' data and drawings and report.html: measured ~6 MiB a case at 30 000 rows.
  if (plan.figures) per_case += 4 * kMiB + rows * 16;
  // scenario.toml, table.*, summary.json, the manifest: a few KiB a case.
  long double total = 256 * 1024 + cases * (per_case + 8192);
  if (plan.figures) total += 8 * kMiB;  // plotly.min.js in report.html, scripts
  if (plan.mat) total += cases * kept * all_columns * 8 + 256 * 1024;
  return to_bytes(total);
}

void check_run_disk(const sim::Scenario& sc, const RunDiskPlan& plan, const std::string& out_dir) {
  const std::uint64_t need = run_disk_estimate(sc, plan);
  const std::uint64_t budget = disk_budget_bytes(out_dir);
  if (need <= budget) return;
  const auto rows = static_cast<std::uint64_t>(std::max(0L, sc.simulation.control_steps())) + 1;
  std::string files;
  const auto add = [&files](const char* f) {
    files += (files.empty() ? "" : ", ") + std::string(f);
  };
  if (plan.trace_csv) add("trace.csv");
  if (plan.trace_hdf5) add("trace.h5");
  if (plan.mat) add("results.mat");
  if (plan.figures) add("figures and report.html");
  if (files.empty()) add("no trace files: the tables and summary");
  const int every = std::max(1, plan.trace_every);
  throw InputError(fmt::format(
      "the outputs would take about {} on disk: {} case(s) x {} rows (simulation.duration = {} s x "
      "simulation.control_rate_hz = {} Hz){} of {} trace column(s) ({}), more than the disk budget "
      "of {}; use --trace-every N, --trace-columns, --no-trace, fewer cases or a shorter "
      "simulation.duration, or raise the budget with AWQUAD_DISK_BUDGET (e.g. "
      "AWQUAD_DISK_BUDGET=100G)",
      bytes_text(need), plan.cases, rows, format_value(sc.simulation.duration_s),
      format_value(sc.simulation.control_rate_hz),
      every > 1 ? fmt::format(", every {}th kept,", every) : std::string(),
      plan.trace_columns > 0 ? plan.trace_columns : sim::trace_columns().size(), files,
      budget_text(budget, out_dir)));
}

void check_disk(std::uint64_t need, const std::string& out_dir, const std::string& what,
                const std::string& knobs) {
  const std::uint64_t budget = disk_budget_bytes(out_dir);
  if (need <= budget) return;
  throw InputError(
      fmt::format("{} would write about {} under {}, more than the disk budget of {}; "
                  "{}, or raise the budget with AWQUAD_DISK_BUDGET (e.g. "
                  "AWQUAD_DISK_BUDGET=100G)",
                  what, bytes_text(need), user_text(out_dir), budget_text(budget, out_dir), knobs));
}

}  // namespace awquad::io
