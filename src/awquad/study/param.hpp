#pragma once
/// @file Swept parameters: `--param KEY=SPEC` parsing, their values, and the samples of a sweep.
///
/// SPEC is one of
///   START:STEP:STOP   a range, START + i STEP for i = 0, 1, ... while not past STOP (STOP is
///                     included when it lies on the grid, to 1e-9 of a step); integers when all
///                     three are integer literals; values are rounded to the decimals written
///   {V1, V2, ...}     a list of TOML values (bare words are strings), e.g. {exact, one_sample_delay}
///   uniform(A, B)     a uniform draw in [A, B) (random sweeps only: --random N --seed S)
/// KEY is any scenario key path (docs/scenario.md), with two conventions for arrays:
///   gains.K_a         on a key whose resolved value is an array of numbers, a scalar value is
///                     broadcast to every element: gains.K_a=0:1:5 sets K_a = [v, v, v];
///   gains.K_a[0]      an index sets one element and keeps the others (obstacles[0].radius too).
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "awquad/io/key_path.hpp"

namespace awquad::study {

/// The most values one swept parameter takes (a range or list); `awquad course --count` is
/// one range over course.layout, so this is also the most layouts.
inline constexpr std::uint64_t kMaxValuesPerParam = 10'000'000;

/// One parameter value: a float, an integer, a boolean or a string.
using Value = std::variant<double, std::int64_t, bool, std::string>;

/// The value as TOML (floats in shortest round-trip form, always with a '.' or an exponent).
std::string toml_literal(const Value& v);
/// The value for a CSV cell (floats in shortest round-trip form; strings unquoted).
std::string value_text(const Value& v);

struct ParamSpec {
  enum class Kind { Range, List, Uniform };
  std::string text;  ///< as given: KEY=SPEC
  std::string key;   ///< the key path, also the CSV column name
  Kind kind = Kind::Range;
  std::vector<Value> values;  ///< Range and List: every value, in order
  double lo = 0.0, hi = 0.0;  ///< Uniform: [lo, hi)
};

/// Parses "KEY=SPEC"; throws InputError with the text and what is wrong (step 0, START > STOP
/// with a positive step, a malformed number or key, an empty list, ...). Does not check that
/// KEY exists: Sweep::prepare does that against the scenario.
ParamSpec parse_param(const std::string& text);

/// Key paths: the one syntax of --set and --param (io/key_path.hpp).
using io::PathStep;
using io::parse_key_path;

/// The sample plan of a sweep: grid (cartesian product, the last parameter varying fastest)
/// or random (every parameter uniform, drawn from std::mt19937_64 seeded with `seed`; sample i
/// uses the draws i*P .. i*P+P-1 of the stream, P the number of parameters, so its values do
/// not depend on sharding or threads).
class SamplePlan {
 public:
  /// Grid over the given parameters (every one Range or List). Throws InputError otherwise.
  static SamplePlan grid(const std::vector<ParamSpec>& params);
  /// n random samples (every parameter Uniform). Throws InputError otherwise.
  static SamplePlan random(const std::vector<ParamSpec>& params, std::uint64_t n,
                           std::uint64_t seed);

  std::size_t size() const { return count_; }
  std::size_t param_count() const { return params_.size(); }
  /// The parameter values of sample i (i < size()), in the order of the parameters.
  std::vector<Value> values(std::size_t i) const;

 private:
  std::vector<ParamSpec> params_;
  std::size_t count_ = 1;
  bool random_ = false;
  std::vector<double> draws_;  ///< random: count_ x P values, row-major
};

/// Draws in [0, 1) from one 64-bit output: the top 53 bits (exact and portable, unlike
/// std::uniform_real_distribution).
double unit_interval(std::uint64_t bits);

}  // namespace awquad::study
