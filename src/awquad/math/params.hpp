#pragma once
/// @file Named numeric parameters of a pluggable part (a controller, a guidance): the schema
/// a part declares (name, default, allowed range, unit, doc) and the values a scenario gives,
/// resolved and checked against it (docs/scenario.md, "Choosing a part").
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace awquad {

/// One parameter of a part's schema.
struct PartParam {
  std::string name;            ///< key under [<part>.params]; a safe name (math/names.hpp)
  double default_value = 0.0;  ///< used when the scenario does not give the key
  double min = 0.0;            ///< allowed range [min, max], inclusive
  double max = 0.0;
  std::string unit;            ///< SI unit, "1" for dimensionless
  std::string doc;             ///< one line for the docs and messages
};
using PartSchema = std::vector<PartParam>;

/// Values given by a scenario, by key (unchecked until resolved).
using PartParamValues = std::map<std::string, double>;

/// A part's parameters resolved against its schema: every schema key has a value (the given
/// one or the default), in schema order.
class PartParams {
 public:
  PartParams() = default;
  /// Checks `given` against `schema` and fills in the defaults. Throws InputError
  /// "<prefix>.<key> = <value>: expected a value in [min, max] [unit]" for a value out of
  /// range, and "<prefix>.<key>: unknown parameter ...; did you mean ...? (parameters of
  /// <part>: ...)" for a key the schema lacks.
  static PartParams resolve(const PartSchema& schema, const PartParamValues& given,
                        std::string_view prefix, std::string_view part);
  /// The value of a schema key; a name the schema lacks is a programming error (assert).
  double get(std::string_view name) const;
  const std::vector<std::pair<std::string, double>>& values() const { return values_; }

 private:
  std::vector<std::pair<std::string, double>> values_;
};

}  // namespace awquad
