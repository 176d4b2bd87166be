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

namespace awquad::io {

namespace {

std::uint64_t saturating_mul(std::uint64_t a, std::uint64_t b) {
  if (a != 0 && b > std::numeric_limits<std::uint64_t>::max() / a)
    return std::numeric_limits<std::uint64_t>::max();
  return a * b;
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

}  // namespace awquad::io
