#pragma once
/// @file Portable random numbers: the same draws on every platform and standard library.
///
/// std::mt19937_64 is specified bit for bit by the C++ standard, but the distributions
/// (std::uniform_real_distribution, ...) are not: libstdc++ and libc++ may draw different
/// numbers from the same engine. What must be reproducible across machines (generated
/// layouts, seeds of per-item generators) uses these instead.
#include <cstdint>
#include <random>

namespace awquad {

/// A well-mixed 64-bit seed for item `index` of a stream seeded with `seed`: the splitmix64
/// finaliser of seed + golden-ratio step * (index + 1). Items do not depend on each other, so
/// item k can be drawn without drawing items 0..k-1 (a shard, a scan, a layout).
inline std::uint64_t item_seed(std::uint64_t seed, std::uint64_t index) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (index + 1u);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// A uniform double in [0, 1) from the top 53 bits of one engine draw.
inline double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

/// A uniform double in [lo, hi).
inline double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * uniform01(rng);
}

/// A uniform integer in [0, n), n >= 1 (multiply-shift: unbiased enough for n << 2^32).
inline std::uint64_t uniform_index(std::mt19937_64& rng, std::uint64_t n) {
  return static_cast<std::uint64_t>(uniform01(rng) * static_cast<double>(n)) % n;
}

}  // namespace awquad
