#pragma once
/// @file Scenario files (TOML): read with line/column errors, write the resolved scenario.
///
/// Every key is documented in docs/scenario.md. Reading starts from the built-in defaults
/// (the paper's values), so a file only needs the keys it changes. Unknown keys are errors,
/// with the nearest valid key suggested.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "awquad/sim/scenario.hpp"

namespace awquad::io {

/// "KEY=VALUE" override applied to the parsed file before it is read (VALUE is TOML,
/// e.g. wind.magnitude=2.5, controller.derivatives="command_filter", mission.goal=[4,0,1]).
struct Override {
  std::string key;
  std::string value;
};
/// Parses "KEY=VALUE"; throws InputError if malformed.
Override parse_override(const std::string& text);

/// The largest array a scenario value may hold, elements (a file's or a --set's; the Python
/// module's Scenario.set checks a list's length against it before converting it). Far above
/// any real scenario (obstacle lists, gain vectors): a longer one is refused, not parsed on.
inline constexpr std::size_t kMaxArrayElements = 1'000'000;
/// The largest seed (course.seed, a study's seed, --seed): TOML integers are signed 64-bit.
inline constexpr std::uint64_t kMaxSeed = 9'223'372'036'854'775'807ULL;

/// Reads a scenario from TOML text; `source` names it in error messages (a path or
/// "<builtin paper>"). Throws InputError("source:line:col: key: ...") on any problem,
/// including validation of the values.
sim::Scenario read_scenario(std::string_view toml_text, const std::string& source,
                            const std::vector<Override>& overrides = {});
/// Reads a scenario file.
sim::Scenario load_scenario(const std::string& path, const std::vector<Override>& overrides = {});
/// The paper scenario shipped as scenarios/paper.toml, embedded in the binary.
sim::Scenario paper_scenario(const std::vector<Override>& overrides = {});
std::string_view paper_scenario_toml();
/// scenarios/paper_pillar.toml, embedded: the paper scenario with its former single pillar
/// (docs/reproduction.md), the scene `awquad bench` measures on.
sim::Scenario paper_pillar_scenario(const std::vector<Override>& overrides = {});
std::string_view paper_pillar_scenario_toml();

/// One key of a scenario section declared by its struct's fields() (math/params.hpp), with
/// its default: what docs/scenario.md's tables show (test
/// Docs.ScenarioMdTablesMatchTheDeclarations).
struct KeySchema {
  std::string name;
  std::string type;  ///< "float", "integer", "bool", "string", "enum" or "[float x3]"
  std::string unit;  ///< ASCII SI unit, "1" dimensionless, "" for bool, string, enum
  Range range;       ///< of a number (each element of an array)
  std::vector<std::string> choices;    ///< an enum's names
  std::vector<double> default_values;  ///< a number's default (three for an array)
  std::string default_text;            ///< the default of a bool, string or enum as TOML; "unset"
  std::string doc;
};
/// A section ("vehicle", "noise.range", "" for the top level): its declared keys, in
/// declaration order, and the names of the keys it reads that no struct declares.
struct SectionSchema {
  std::string path;
  std::vector<KeySchema> keys;
  std::vector<std::string> undeclared;
};
/// Every section of a scenario, in the order the reader visits them.
std::vector<SectionSchema> scenario_schema();

/// Writes the fully resolved scenario (every key, defaults included) as TOML.
std::string write_scenario(const sim::Scenario& sc);

}  // namespace awquad::io
