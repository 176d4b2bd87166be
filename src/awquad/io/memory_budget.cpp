#include "awquad/io/memory_budget.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <limits>
#include <string>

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

std::uint64_t parse_budget(const std::string& text) {
  const auto bad = [&] {
    throw InputError(fmt::format("AWQUAD_MEMORY_BUDGET = \"{}\": expected a number of bytes, "
                                 "optionally with a suffix K, M, G or T (powers of 1024), e.g. 8G",
                                 user_text(text)));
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

}  // namespace

std::uint64_t memory_budget_bytes() {
  if (const char* env = std::getenv("AWQUAD_MEMORY_BUDGET"); env && *env)
    return parse_budget(env);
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

std::uint64_t run_memory_estimate(const sim::Scenario& sc, const RunMemoryPlan& plan) {
  if (!plan.record_trace) return 0;
  const auto rows = static_cast<std::uint64_t>(std::max(0L, sc.simulation.control_steps())) + 1;
  const std::uint64_t cases = plan.cases;
  const std::uint64_t traces = saturating_mul(saturating_mul(rows, sizeof(sim::TraceRow)), cases);
  std::uint64_t total = traces;
  if (plan.csv) {
    const std::uint64_t every = static_cast<std::uint64_t>(std::max(1, plan.trace_every));
    const std::uint64_t csv_rows = rows / every + 2;
    const std::uint64_t one = saturating_mul(
        saturating_mul(csv_rows, sim::trace_columns().size()), kCsvBytesPerCell);
    total = saturating_add(total, saturating_mul(one, std::min<std::uint64_t>(cases, std::max<std::size_t>(1, plan.jobs))));
  }
  if (plan.mat) total = saturating_add(total, saturating_mul(rows, sizeof(sim::TraceRow)));
  return total;
}

void check_run_memory(const sim::Scenario& sc, const RunMemoryPlan& plan) {
  const std::uint64_t need = run_memory_estimate(sc, plan);
  const std::uint64_t budget = memory_budget_bytes();
  if (need <= budget) return;
  const auto rows = static_cast<std::uint64_t>(std::max(0L, sc.simulation.control_steps())) + 1;
  throw InputError(fmt::format(
      "simulation.duration = {} s: the traces would need about {} of memory ({} case(s) x {} rows "
      "(duration x simulation.control_rate_hz = {} Hz) x {} columns x 8 bytes, plus their CSV "
      "text), more than the memory budget of {}; use --no-trace, a shorter simulation.duration, "
      "a lower control rate or --trace-every N (thins the CSV text only), or raise the budget "
      "with AWQUAD_MEMORY_BUDGET (e.g. AWQUAD_MEMORY_BUDGET=16G)",
      format_value(sc.simulation.duration_s), bytes_text(need), plan.cases, rows,
      format_value(sc.simulation.control_rate_hz), sizeof(sim::TraceRow) / sizeof(double),
      bytes_text(budget)));
}

}  // namespace awquad::io
