#include "awquad/math/params.hpp"

#include <fmt/format.h>

#include <cmath>

#include "awquad/math/assert.hpp"
#include "awquad/math/error.hpp"
#include "awquad/math/user_text.hpp"

namespace awquad {

std::string Range::text() const {
  const bool lo_inf = std::isinf(lo), hi_inf = std::isinf(hi);
  if (lo_inf && hi_inf) return "finite";
  if (hi_inf) return fmt::format("{} {}", lo_open ? ">" : ">=", format_value(lo));
  if (lo_inf) return fmt::format("{} {}", hi_open ? "<" : "<=", format_value(hi));
  return fmt::format("in {}{}, {}{}", lo_open ? "(" : "[", format_value(lo), format_value(hi),
                     hi_open ? ")" : "]");
}

void require_in(std::string_view field, double value, const Range& range) {
  require_finite(field, value);
  if (!range.contains(value))
    throw InputError(
        fmt::format("{} = {}: expected a value {}", field, format_value(value), range.text()));
}

namespace detail {

std::string field_key(std::string_view prefix, const char* name) {
  return prefix.empty() ? std::string(name) : fmt::format("{}.{}", prefix, name);
}

std::string element_key(std::string_view prefix, const char* name, int i) {
  return fmt::format("{}[{}]", field_key(prefix, name), i);
}

void require_choice(std::string_view key, bool known, const std::string& allowed) {
  if (!known) throw InputError(fmt::format("{}: expected one of {}", key, allowed));
}

}  // namespace detail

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
