#pragma once
/// @file Parameters declared once: a struct lists its fields (TOML key, member, unit, range,
/// doc) in one table, `static constexpr auto fields()`, and validate(), the scenario reader and
/// writer, `--set`, the docs test and the schema of a pluggable part all come from it.
///
///     struct StallSettings {
///       double window_s = 10.0;
///       static constexpr auto fields() {
///         return std::tuple{field("window", &StallSettings::window_s, "s",
///                                 Range::closed(1e-3, 1e5), "time allowed without progress")};
///       }
///     };
///
/// The table is compile-time data read only by the input/output and validation code, never on
/// the step path. Also here: the string-keyed schema of a pluggable part (a controller, a
/// guidance), and the values a scenario gives for it, resolved and checked against it
/// (docs/scenario.md, "Choosing a part").
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "awquad/math/assert.hpp"
#include "awquad/math/rotation.hpp"

namespace awquad {

// ---- Declared fields ----

/// The allowed values of a number: an interval, each end open or closed (an infinite end is
/// open). A value must also be finite.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = true;
  bool hi_open = true;

  /// [lo, hi]
  static constexpr Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  /// (lo, hi]
  static constexpr Range half_open(double lo, double hi) { return {lo, hi, true, false}; }
  /// (lo, hi)
  static constexpr Range open(double lo, double hi) { return {lo, hi, true, true}; }
  /// [lo, inf)
  static constexpr Range at_least(double lo) {
    return {lo, std::numeric_limits<double>::infinity(), false, true};
  }
  /// (lo, inf)
  static constexpr Range greater(double lo) {
    return {lo, std::numeric_limits<double>::infinity(), true, true};
  }
  /// (0, inf)
  static constexpr Range positive() { return greater(0.0); }
  /// Any finite value.
  static constexpr Range finite() { return {}; }

  constexpr bool contains(double v) const {  // false for NaN
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  constexpr bool is_closed() const { return !lo_open && !hi_open; }
  /// As messages and docs/scenario.md show it: "in [0.001, 10000]", "in (0, 10000]", ">= 0",
  /// "> 0", "<= 5", or "finite".
  std::string text() const;
};

/// Throws InputError "<field> = <value>: expected a finite number" for inf or NaN, and
/// "<field> = <value>: expected a value <range.text()>" outside the range.
void require_in(std::string_view field, double value, const Range& range);

/// A declared field of struct S: its TOML key, member, unit and allowed range.
template <class S, class T>
struct Field {
  const char* name;  ///< the key (TOML, --set, a part's [<part>.params]); a safe name
  T S::*member;
  const char* unit;  ///< SI unit in ASCII ("m/s^2"); "1" dimensionless; "" for bool, text
  Range range;       ///< of a number, each element of a Vec3, an optional's value when set
  const char* doc;   ///< one line (messages of a part's parameters)
};

/// One name of an enumeration as the scenario spells it.
template <class E>
struct Choice {
  const char* name = "";
  E value{};
};

/// A declared enumeration field: the key and the names of its values. M is E, or
/// std::optional<E> (unset: not written).
template <class S, class M, class E, std::size_t N>
struct EnumField {
  const char* name;
  M S::*member;
  std::array<Choice<E>, N> choices;
  const char* doc;
};

/// A numeric field (double, int, Vec3, std::optional<double>).
template <class S, class T>
constexpr Field<S, T> field(const char* name, T S::*member, const char* unit, Range range,
                            const char* doc) {
  return {name, member, unit, range, doc};
}
/// A bool, string or seed field: no unit, no range.
template <class S, class T>
constexpr Field<S, T> field(const char* name, T S::*member, const char* doc) {
  return {name, member, "", Range::finite(), doc};
}
/// An enumeration field; `choices` in the order the docs list them.
template <class S, class E, std::size_t N>
constexpr auto choice(const char* name, E S::*member, const char* doc,
                      const Choice<E> (&choices)[N]) {
  EnumField<S, E, E, N> f{name, member, {}, doc};
  for (std::size_t i = 0; i < N; ++i) f.choices[i] = choices[i];
  return f;
}
template <class S, class E, std::size_t N>
constexpr auto choice(const char* name, std::optional<E> S::*member, const char* doc,
                      const Choice<E> (&choices)[N]) {
  EnumField<S, std::optional<E>, E, N> f{name, member, {}, doc};
  for (std::size_t i = 0; i < N; ++i) f.choices[i] = choices[i];
  return f;
}

/// Whether S declares its fields.
template <class S>
concept DeclaresFields = requires {
  S::fields();
};

/// Calls f(field) for each declared field of S, in declaration order.
template <DeclaresFields S, class F>
constexpr void for_each_field(F&& f) {
  std::apply([&](const auto&... d) { (f(d), ...); }, S::fields());
}

/// The name of an enumeration value ("" if it has none).
template <class E, std::size_t N>
constexpr const char* choice_name(const std::array<Choice<E>, N>& choices, E e) {
  for (const Choice<E>& c : choices)
    if (c.value == e) return c.name;
  return "";
}

namespace detail {
std::string field_key(std::string_view prefix, const char* name);
std::string element_key(std::string_view prefix, const char* name, int i);
void require_choice(std::string_view key, bool known, const std::string& allowed);
template <class E, std::size_t N>
std::string choice_list(const std::array<Choice<E>, N>& choices) {
  std::string s;
  for (const Choice<E>& c : choices) s += (s.empty() ? "\"" : ", \"") + std::string(c.name) + "\"";
  return s;
}
}  // namespace detail

/// Checks one declared field of s: throws InputError "<prefix>.<name> = <value>: expected ..."
/// (for a Vec3 "<prefix>.<name>[i] = ...") for a value out of its range.
template <class S, class T>
void validate_field(const S& s, const Field<S, T>& f, std::string_view prefix) {
  const T& v = s.*f.member;
  if constexpr (std::is_same_v<T, double>) {
    require_in(detail::field_key(prefix, f.name), v, f.range);
  } else if constexpr (std::is_same_v<T, int>) {
    require_in(detail::field_key(prefix, f.name), static_cast<double>(v), f.range);
  } else if constexpr (std::is_same_v<T, Vec3>) {
    for (int i = 0; i < 3; ++i) require_in(detail::element_key(prefix, f.name, i), v[i], f.range);
  } else if constexpr (std::is_same_v<T, std::optional<double>>) {
    if (v) require_in(detail::field_key(prefix, f.name), *v, f.range);
  } else {
    static_assert(
        std::is_same_v<T, bool> || std::is_same_v<T, std::string> ||
            std::is_same_v<T, std::uint64_t>,
        "a declared field is a double, int, Vec3, optional<double>, bool, string or seed");
  }
}
template <class S, class M, class E, std::size_t N>
void validate_field(const S& s, const EnumField<S, M, E, N>& f, std::string_view prefix) {
  const auto& v = s.*f.member;
  bool known = true;
  if constexpr (requires { v.has_value(); }) {
    if (v) known = *choice_name(f.choices, *v) != '\0';
  } else {
    known = *choice_name(f.choices, v) != '\0';
  }
  detail::require_choice(detail::field_key(prefix, f.name), known, detail::choice_list(f.choices));
}

/// Checks every declared field of s against its range, in declaration order (the checks a
/// struct's validate() starts with; it adds those between fields).
template <DeclaresFields S>
void validate_fields(const S& s, std::string_view prefix) {
  for_each_field<S>([&](const auto& f) { validate_field(s, f, prefix); });
}

// ---- The parameters of a pluggable part ----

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

/// The schema of a part whose parameters are the declared fields of S (each a double with a
/// closed range), defaults from S{}: the same table gives the part's [<part>.params] and
/// S::validate().
template <DeclaresFields S>
PartSchema part_schema() {
  const S d{};
  PartSchema out;
  for_each_field<S>([&](const auto& f) {
    static_assert(std::is_same_v<std::remove_cvref_t<decltype(d.*f.member)>, double>,
                  "a part's parameter is a double");
    AWQUAD_ASSERT(f.range.is_closed(), "a part's parameter has a closed range [min, max]");
    out.push_back({f.name, d.*f.member, f.range.lo, f.range.hi, f.unit, f.doc});
  });
  return out;
}

/// S with each declared field set from resolved parameters of part_schema<S>().
template <DeclaresFields S>
S from_part_params(const PartParams& p) {
  S s{};
  for_each_field<S>([&](const auto& f) { s.*f.member = p.get(f.name); });
  return s;
}

}  // namespace awquad
