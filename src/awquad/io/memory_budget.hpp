#pragma once
/// @file The memory budget of a command [bytes] ($AWQUAD_MEMORY_BUDGET) and the byte counts of
/// the budgets' variables. What a run would hold against it is the run layer's policy
/// (run/memory_plan.hpp); the readers of tables and traces bound what they read with it.
#include <cstddef>
#include <cstdint>
#include <string>

namespace awquad::io {

/// The default budget: the smaller of this and half the physical memory.
inline constexpr std::uint64_t kDefaultMemoryBudgetBytes = std::uint64_t{4} << 30;

/// The budget [bytes]: $AWQUAD_MEMORY_BUDGET when set (bytes, or a number with a suffix K, M,
/// G or T, powers of 1024, e.g. "8G"), else min(kDefaultMemoryBudgetBytes, physical memory / 2).
/// Throws InputError on a malformed $AWQUAD_MEMORY_BUDGET.
std::uint64_t memory_budget_bytes();

/// A byte count as the budgets' variables take it: bytes, or a number with a suffix K, M, G or T
/// (powers of 1024; "KB", "KiB" too), e.g. "8G". Throws InputError naming `variable`.
std::uint64_t parse_byte_count(const char* variable, const std::string& text);

/// "4 GiB", "1.5 GiB", "300 MiB", "512 bytes".
std::string bytes_text(std::uint64_t bytes);

}  // namespace awquad::io
