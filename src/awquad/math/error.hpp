#pragma once
/// @file Errors for bad user input and the range checks every validate() uses.
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace awquad {

/// Thrown for bad user input (scenario values, command-line arguments).
/// The message names the field, the value found and what was expected.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Formats a double the way messages show it (shortest round-trip form).
std::string format_value(double v);

/// Throws InputError unless lo <= value <= hi and value is finite.
void require_in_range(std::string_view field, double value, double lo, double hi);
/// Throws InputError unless value > lo and value is finite.
void require_greater(std::string_view field, double value, double lo);
/// Throws InputError unless value >= lo and value is finite.
void require_at_least(std::string_view field, double value, double lo);
/// Throws InputError unless value is finite.
void require_finite(std::string_view field, double value);

/// Levenshtein distance between a and b, ignoring ASCII case.
std::size_t edit_distance(std::string_view a, std::string_view b);
/// The entry of `valid` nearest to `key` by edit_distance (the first of equals), if that
/// distance is at most max_distance.
std::optional<std::string> nearest_match(std::string_view key, const std::vector<std::string>& valid,
                                         std::size_t max_distance);
/// For an unknown key: `; did you mean "K"?` with the nearest of `valid` (edit distance at
/// most max(3, |key|/2)), or "" when none is near enough.
std::string did_you_mean(std::string_view key, const std::vector<std::string>& valid);

}  // namespace awquad
