#include "awquad/io/memory_budget.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include "awquad/math/error.hpp"
#include "awquad/math/user_text.hpp"
#include "awquad/sim/trace.hpp"

namespace awquad::io {

namespace {

constexpr std::uint64_t kCsvBytesPerCell = 20;  // measured ~16 on the paper's traces

std::uint64_t saturating_mul(std::uint64_t a, std::uint64_t b) {
  if (a != 0 && b > std::numeric_limits<std::uint64_t>::max() / a)
    return std::numeric_limits<std::uint64_t>::max();
  return a * b;
}
std::uint64_t saturating_add(std::uint64_t a, std::uint64_t b) {
  return a > std::numeric_limits<std::uint64_t>::max() - b ? std::numeric_limits<std::uint64_t>::max()
                                                           : a + b;
}

}  // namespace

std::uint64_t parse_byte_count(const char* variable, const std::string& text) {
  const auto bad = [&] {
    throw InputError(fmt::format("{} = \"{}\": expected a number of bytes, "
                                 "optionally with a suffix K, M, G or T (powers of 1024), e.g. 8G",
                                 variable, user_text(text)));
  };
  std::size_t i = 0;
  while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i]))) ++i;
  if (i == 0 || i > 15) bad();
  std::uint64_t v = std::stoull(text.substr(0, i));
  std::string suffix = text.substr(i);
  if (!suffix.empty() && (suffix.back() == 'B' || suffix.back() == 'b')) suffix.pop_back();
  if (!suffix.empty() && (suffix.back() == 'i')) suffix.pop_back();
  int shift = 0;
  if (suffix.size() == 1) {
    switch (std::toupper(static_cast<unsigned char>(suffix[0]))) {
      case 'K': shift = 10; break;
      case 'M': shift = 20; break;
      case 'G': shift = 30; break;
      case 'T': shift = 40; break;
      default: bad();
    }
  } else if (!suffix.empty()) {
    bad();
  }
  if (v == 0) bad();
  return saturating_mul(v, std::uint64_t{1} << shift);
}

std::uint64_t memory_budget_bytes() {
  if (const char* env = std::getenv("AWQUAD_MEMORY_BUDGET"); env && *env)
    return parse_byte_count("AWQUAD_MEMORY_BUDGET", env);
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page = ::sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page <= 0) return kDefaultMemoryBudgetBytes;
  const std::uint64_t half =
      saturating_mul(static_cast<std::uint64_t>(pages), static_cast<std::uint64_t>(page)) / 2;
  return std::min(kDefaultMemoryBudgetBytes, half);
}

std::string bytes_text(std::uint64_t b) {
  if (b >= (std::uint64_t{1} << 30)) return fmt::format("{:.3g} GiB", static_cast<double>(b) / (1 << 30));
  if (b >= (std::uint64_t{1} << 20)) return fmt::format("{:.3g} MiB", static_cast<double>(b) / (1 << 20));
  return fmt::format("{} bytes", b);
}

std::uint64_t case_memory_estimate(const sim::Scenario& sc) {
  const std::uint64_t rays = sc.sensor.ray_count();
  const std::uint64_t obstacles = sc.obstacles.size();
  return saturating_add(saturating_add(saturating_mul(rays, kSensorBytesPerRay),
                                       saturating_mul(obstacles, kWorldBytesPerObstacle)),
                        kCaseFixedBytes);
}

RunMemoryEstimate run_memory_breakdown(const sim::Scenario& sc, const RunMemoryPlan& plan) {
  RunMemoryEstimate e;
  e.at_once = std::max<std::size_t>(1, std::min(plan.cases, std::max<std::size_t>(1, plan.jobs)));
  e.per_case = case_memory_estimate(sc);
  e.cases = saturating_mul(e.per_case, e.at_once);
  if (plan.record_trace) {
    const auto rows = static_cast<std::uint64_t>(std::max(0L, sc.simulation.control_steps())) + 1;
    const std::uint64_t cases = plan.cases;
    e.traces = saturating_mul(saturating_mul(rows, sizeof(sim::TraceRow)), cases);
    if (plan.csv) {
      const std::uint64_t every = static_cast<std::uint64_t>(std::max(1, plan.trace_every));
      const std::uint64_t csv_rows = rows / every + 2;
      const std::uint64_t one = saturating_mul(
          saturating_mul(csv_rows, sim::trace_columns().size()), kCsvBytesPerCell);
      e.traces = saturating_add(e.traces, saturating_mul(one, std::min<std::uint64_t>(cases, e.at_once)));
    }
    if (plan.mat) e.traces = saturating_add(e.traces, saturating_mul(rows, sizeof(sim::TraceRow)));
  }
  e.total = saturating_add(e.traces, e.cases);
  return e;
}

std::uint64_t run_memory_estimate(const sim::Scenario& sc, const RunMemoryPlan& plan) {
  return run_memory_breakdown(sc, plan).total;
}

void check_run_memory(const sim::Scenario& sc, const RunMemoryPlan& plan) {
  const RunMemoryEstimate e = run_memory_breakdown(sc, plan);
  const std::uint64_t budget = memory_budget_bytes();
  if (e.total <= budget) return;
  const auto rows = static_cast<std::uint64_t>(std::max(0L, sc.simulation.control_steps())) + 1;
  const std::uint64_t sensor = saturating_mul(sc.sensor.ray_count(), kSensorBytesPerRay);
  const bool camera = sc.sensor.kind == world::RangeSensorConfig::Kind::DepthCamera;
  // The parts in the order of their size, each with its keys and knobs.
  struct Part {
    std::uint64_t bytes;
    std::string key, text, knob;
  };
  std::vector<Part> all;
  if (e.traces > 0)
    all.push_back({e.traces, "simulation.duration = " + format_value(sc.simulation.duration_s) + " s",
                   fmt::format("the traces {} (simulation.duration = {} s: {} case(s) x {} rows "
                               "(duration x simulation.control_rate_hz = {} Hz) x {} columns x 8 "
                               "bytes, plus their CSV text)",
                               bytes_text(e.traces), format_value(sc.simulation.duration_s), plan.cases,
                               rows, format_value(sc.simulation.control_rate_hz),
                               sizeof(sim::TraceRow) / sizeof(double)),
                   "--no-trace, a shorter simulation.duration, a lower control rate or --trace-every N "
                   "(thins the CSV text only)"});
  all.push_back(
      {saturating_mul(sensor, e.at_once),
       camera ? fmt::format("sensor.columns = {}, sensor.rows = {}", sc.sensor.columns, sc.sensor.rows)
              : "sensor.azimuth_step_deg = " + format_value(sc.sensor.azimuth_step_deg),
       camera ? fmt::format("the range sensor {} (sensor.columns x sensor.rows = {} x {} = {} rays, "
                            "about {} bytes a ray, for each of {} case(s) run at once)",
                            bytes_text(saturating_mul(sensor, e.at_once)), sc.sensor.columns,
                            sc.sensor.rows, sc.sensor.ray_count(), kSensorBytesPerRay, e.at_once)
              : fmt::format("the range sensor {} ({} rays from sensor.azimuth_step_deg and "
                            "sensor.elevation_step_deg, about {} bytes a ray, for each of {} "
                            "case(s) run at once)",
                            bytes_text(saturating_mul(sensor, e.at_once)), sc.sensor.ray_count(),
                            kSensorBytesPerRay, e.at_once),
       camera ? "fewer sensor.columns or sensor.rows, fewer --jobs"
              : "a coarser sensor.azimuth_step_deg or sensor.elevation_step_deg, fewer --jobs"});
  if (!sc.obstacles.empty())
    all.push_back({saturating_mul(saturating_mul(sc.obstacles.size(), kWorldBytesPerObstacle), e.at_once),
                   "obstacles", fmt::format("the world {} ({} obstacle(s), course included)",
                               bytes_text(saturating_mul(saturating_mul(sc.obstacles.size(),
                                                                        kWorldBytesPerObstacle),
                                                         e.at_once)),
                               sc.obstacles.size()),
                   "fewer obstacles or a lower course.density"});
  std::stable_sort(all.begin(), all.end(), [](const Part& a, const Part& b) { return a.bytes > b.bytes; });
  std::string text, how;
  for (const Part& p : all) {
    if (p.bytes < e.total / 100) continue;  // the parts that matter
    text += (text.empty() ? "" : ", ") + p.text;
    how += (how.empty() ? "" : "; ") + p.knob;
  }
  throw InputError(fmt::format(
      "{}: the run would need about {} of memory: {}; more than the memory budget of {}; use {}, "
      "or raise the budget with AWQUAD_MEMORY_BUDGET (e.g. AWQUAD_MEMORY_BUDGET=16G)",
      all.front().key,
      bytes_text(e.total), text, bytes_text(budget), how));
}

}  // namespace awquad::io
