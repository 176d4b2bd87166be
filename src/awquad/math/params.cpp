#include "awquad/math/params.hpp"

#include <fmt/format.h>

#include "awquad/math/assert.hpp"
#include "awquad/math/error.hpp"
#include "awquad/math/user_text.hpp"

namespace awquad {

PartParams PartParams::resolve(const PartSchema& schema, const PartParamValues& given,
                       std::string_view prefix, std::string_view part) {
  std::vector<std::string> names;
  for (const PartParam& p : schema) names.push_back(p.name);
  for (const auto& [key, value] : given) {
    bool known = false;
    for (const PartParam& p : schema) known = known || p.name == key;
    if (known) continue;
    std::string list;
    for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
    throw InputError(fmt::format("{}.{}: unknown parameter of \"{}\"{} (its parameters: {})",
                                 prefix, user_text(key), part, did_you_mean(key, names),
                                 list.empty() ? "none" : list));
  }
  PartParams out;
  for (const PartParam& p : schema) {
    const auto it = given.find(p.name);
    const double v = it == given.end() ? p.default_value : it->second;
    const std::string field = fmt::format("{}.{}", prefix, p.name);
    require_finite(field, v);
    if (v < p.min || v > p.max)
      throw InputError(fmt::format("{} = {}: expected a value in [{}, {}] {} ({})", field,
                                   format_value(v), format_value(p.min), format_value(p.max),
                                   p.unit, p.doc));
    out.values_.emplace_back(p.name, v);
  }
  return out;
}

double PartParams::get(std::string_view name) const {
  for (const auto& [k, v] : values_)
    if (k == name) return v;
  AWQUAD_ASSERT(false, "PartParams::get: not a parameter of the part's schema");
}

}  // namespace awquad
