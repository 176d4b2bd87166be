#include "awquad/run/memory_plan.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <string>
#include <vector>

#include "awquad/math/error.hpp"
#include "awquad/sim/trace.hpp"

namespace awquad::run {

namespace {

constexpr std::uint64_t kCsvBytesPerCell = 20;  // measured ~16 on the paper's traces

std::uint64_t saturating_mul(std::uint64_t a, std::uint64_t b) {
  if (a != 0 && b > std::numeric_limits<std::uint64_t>::max() / a)
    return std::numeric_limits<std::uint64_t>::max();
  return a * b;
}
std::uint64_t saturating_add(std::uint64_t a, std::uint64_t b) {
  return a > std::numeric_limits<std::uint64_t>::max() - b
             ? std::numeric_limits<std::uint64_t>::max()
             : a + b;
}

}  // namespace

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
      const std::uint64_t one =
          saturating_mul(saturating_mul(csv_rows, sim::trace_columns().size()), kCsvBytesPerCell);
      e.traces =
          saturating_add(e.traces, saturating_mul(one, std::min<std::uint64_t>(cases, e.at_once)));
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
  const std::uint64_t budget = io::memory_budget_bytes();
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
    all.push_back(
        {e.traces, "simulation.duration = " + format_value(sc.simulation.duration_s) + " s",
         fmt::format("the traces {} (simulation.duration = {} s: {} case(s) x {} rows "
                     "(duration x simulation.control_rate_hz = {} Hz) x {} columns x 8 "
                     "bytes, plus their CSV text)",
                     io::bytes_text(e.traces), format_value(sc.simulation.duration_s), plan.cases,
                     rows, format_value(sc.simulation.control_rate_hz),
                     sizeof(sim::TraceRow) / sizeof(double)),
         "--no-trace, a shorter simulation.duration, a lower control rate or --trace-every N "
         "(thins the CSV text only)"});
  all.push_back(
      {saturating_mul(sensor, e.at_once),
       camera
           ? fmt::format("sensor.columns = {}, sensor.rows = {}", sc.sensor.columns, sc.sensor.rows)
           : "sensor.azimuth_step_deg = " + format_value(sc.sensor.azimuth_step_deg),
       camera
           ? fmt::format("the range sensor {} (sensor.columns x sensor.rows = {} x {} = {} rays, "
                         "about {} bytes a ray, for each of {} case(s) run at once)",
                         io::bytes_text(saturating_mul(sensor, e.at_once)), sc.sensor.columns,
                         sc.sensor.rows, sc.sensor.ray_count(), kSensorBytesPerRay, e.at_once)
           : fmt::format("the range sensor {} ({} rays from sensor.azimuth_step_deg and "
                         "sensor.elevation_step_deg, about {} bytes a ray, for each of {} "
                         "case(s) run at once)",
                         io::bytes_text(saturating_mul(sensor, e.at_once)), sc.sensor.ray_count(),
                         kSensorBytesPerRay, e.at_once),
       camera ? "fewer sensor.columns or sensor.rows, fewer --jobs"
              : "a coarser sensor.azimuth_step_deg or sensor.elevation_step_deg, fewer --jobs"});
  if (!sc.obstacles.empty())
    all.push_back(
        {saturating_mul(saturating_mul(sc.obstacles.size(), kWorldBytesPerObstacle), e.at_once),
         "obstacles",
         fmt::format("the world {} ({} obstacle(s), course included)",
                     io::bytes_text(saturating_mul(
                         saturating_mul(sc.obstacles.size(), kWorldBytesPerObstacle), e.at_once)),
                     sc.obstacles.size()),
         "fewer obstacles or a lower course.density"});
  std::stable_sort(all.begin(), all.end(),
                   [](const Part& a, const Part& b) { return a.bytes > b.bytes; });
  std::string text, how;
  for (const Part& p : all) {
    if (p.bytes < e.total / 100) continue;  // the parts that matter
    text += (text.empty() ? "" : ", ") + p.text;
    how += (how.empty() ? "" : "; ") + p.knob;
  }
  throw InputError(fmt::format(
      "{}: the run would need about {} of memory: {}; more than the memory budget of {}; use {}, "
      "or raise the budget with AWQUAD_MEMORY_BUDGET (e.g. AWQUAD_MEMORY_BUDGET=16G)",
      all.front().key, io::bytes_text(e.total), text, io::bytes_text(budget), how));
}

}  // namespace awquad::run
