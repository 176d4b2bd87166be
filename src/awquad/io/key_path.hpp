#pragma once
/// @file Scenario key paths, one syntax for `--set KEY=VALUE` (paper, run, compare, sweep) and
/// `sweep --param KEY=SPEC`: dotted table keys with array indices, e.g. wind.magnitude,
/// gains.K_a[0], obstacles[0].radius (docs/scenario.md).
#include <cstddef>
#include <string>
#include <vector>

namespace awquad::io {

/// One step of a key path: a table key or an array index.
struct PathStep {
  std::string name;  ///< empty for an index
  std::size_t index = 0;
  bool is_index() const { return name.empty(); }
};

/// Splits "a.b[2].c" into steps (names of [A-Za-z0-9_-], indices from 0); throws InputError
/// if malformed.
std::vector<PathStep> parse_key_path(const std::string& key);

}  // namespace awquad::io
