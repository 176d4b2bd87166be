#include "awquad/io/scenario_file.hpp"

#include "awquad/math/assert.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "awquad/io/input_file.hpp"
#include "awquad/io/key_path.hpp"
#include "awquad/io/paper_toml.hpp"  // generated from scenarios/paper.toml
#include "awquad/math/user_text.hpp"
#include "awquad/math/assert.hpp"
#include "awquad/math/error.hpp"

namespace awquad::io {

namespace {

std::string where(const std::string& source, const toml::source_region& r) {
  if (r.begin.line == 0) return source;
  return fmt::format("{}:{}:{}", source, r.begin.line, r.begin.column);
}

/// "--set KEY=VALUE", as messages name an override.
std::string set_text(const Override& ov) { return "--set " + user_text(ov.key + "=" + ov.value); }

/// Where a value came from: the file (with line and column), or the --set override that wrote
/// it (the last one whose key is the value's key path or encloses it).
struct Origin {
  const std::string& file;
  const std::vector<Override>& overrides;

  const Override* override_of(const std::string& key_path) const {
    for (auto it = overrides.rbegin(); it != overrides.rend(); ++it) {
      const std::string& k = it->key;
      if (key_path == k || (key_path.size() > k.size() && key_path.compare(0, k.size(), k) == 0 &&
                            (key_path[k.size()] == '.' || key_path[k.size()] == '[')))
        return &*it;
    }
    return nullptr;
  }
  std::string of(const toml::node& n, const std::string& key_path) const {
    if (const Override* ov = override_of(key_path)) return set_text(*ov);
    return where(file, n.source());
  }
};

const char* type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::array: return "an array";
    case toml::node_type::table: return "a table";
    default: return "a date/time";
  }
}

template <class E>
using EnumNames = std::vector<std::pair<const char*, E>>;

/// Reads a TOML table into structs; one instance per table. Keys not consumed are errors.
class Reader {
 public:
  Reader(const toml::table& t, std::string path, const Origin& origin)
      : t_(t), path_(std::move(path)), origin_(origin) {}

  std::string key_path(const char* key) const { return path_.empty() ? key : path_ + "." + key; }

  [[noreturn]] void fail(const toml::node& n, const char* key, const std::string& what) const {
    throw InputError(fmt::format("{}: {}: {}", origin_.of(n, key_path(key)), key_path(key), what));
  }

  const toml::node* get(const char* key) {
    known_.insert(key);
    return t_.get(key);
  }

  double number(const toml::node& n, const char* key) const {
    if (auto f = n.as_floating_point()) return f->get();
    if (auto i = n.as_integer()) return static_cast<double>(i->get());
    fail(n, key, fmt::format("expected a number, found {}", type_name(n)));
  }

  void operator()(const char* key, double& v) {
    if (const toml::node* n = get(key)) {
      v = number(*n, key);
      if (!std::isfinite(v)) fail(*n, key, "expected a finite number, found " + format_value(v));
    }
  }
  void operator()(const char* key, int& v) {
    if (const toml::node* n = get(key)) {
      auto i = n->as_integer();
      if (!i) fail(*n, key, fmt::format("expected an integer, found {}", type_name(*n)));
      if (i->get() < -1000000000 || i->get() > 1000000000)
        fail(*n, key, "expected an integer of moderate size, found " + std::to_string(i->get()));
      v = static_cast<int>(i->get());
    }
  }
  void operator()(const char* key, std::uint64_t& v) {
    if (const toml::node* n = get(key)) {
      auto i = n->as_integer();
      if (!i || i->get() < 0) {
        // A number above 2^63 - 1 is no TOML integer: --set takes its digits as a bare word.
        const auto* text = n->as_string();
        const bool digits = text && !text->get().empty() &&
                            std::all_of(text->get().begin(), text->get().end(),
                                        [](char ch) { return ch >= '0' && ch <= '9'; });
        fail(*n, key, fmt::format("expected an integer seed in 0 .. {}, found {}", kMaxSeed,
                                  digits ? user_text(text->get()) + " (too large)"
                                         : std::string(type_name(*n))));
      }
      v = static_cast<std::uint64_t>(i->get());
    }
  }
  void operator()(const char* key, bool& v) {
    if (const toml::node* n = get(key)) {
      auto b = n->as_boolean();
      if (!b) fail(*n, key, fmt::format("expected true or false, found {}", type_name(*n)));
      v = b->get();
    }
  }
  void operator()(const char* key, std::string& v) {
    if (const toml::node* n = get(key)) {
      auto s = n->as_string();
      if (!s) fail(*n, key, fmt::format("expected a string, found {}", type_name(*n)));
      v = s->get();
    }
  }
  void operator()(const char* key, Vec3& v) {
    if (const toml::node* n = get(key)) {
      auto a = n->as_array();
      if (!a || a->size() != 3)
        fail(*n, key, fmt::format("expected an array of 3 numbers, found {}",
                                  a ? fmt::format("{} elements", a->size()) : type_name(*n)));
      for (int i = 0; i < 3; ++i) {
        v[i] = number(*a->get(static_cast<std::size_t>(i)), key);
        if (!std::isfinite(v[i])) fail(*n, key, "expected finite numbers");
      }
    }
  }
  void operator()(const char* key, std::optional<double>& v) {
    if (get(key)) {
      double d = 0.0;
      (*this)(key, d);
      v = d;
    }
  }
  template <class E, class Names>
  void enumeration(const char* key, std::optional<E>& v, const Names& names) {
    if (t_.get(key)) {
      E e{};
      enumeration(key, e, names);
      v = e;
    } else {
      known_.insert(key);
    }
  }
  template <class E, class Names>
  void enumeration(const char* key, E& v, const Names& names) {
    if (const toml::node* n = get(key)) {
      auto s = n->as_string();
      std::string allowed;
      for (auto& [name, val] : names) allowed += fmt::format("{}\"{}\"", allowed.empty() ? "" : ", ", name);
      if (!s) fail(*n, key, fmt::format("expected one of {}, found {}", allowed, type_name(*n)));
      for (auto& [name, val] : names)
        if (s->get() == name) {
          v = val;
          return;
        }
      fail(*n, key, fmt::format("expected one of {}, found \"{}\"", allowed, user_text(s->get())));
    }
  }
  template <class F>
  void section(const char* key, F&& body) {
    if (const toml::node* n = get(key)) {
      auto t = n->as_table();
      if (!t) fail(*n, key, fmt::format("expected a table [{}], found {}", key_path(key), type_name(*n)));
      Reader sub(*t, key_path(key), origin_);
      body(sub);
      sub.finish();
    }
  }
  /// Array of tables [[key]]; body(reader, index) reads one element into a new item.
  template <class F>
  void array_of_tables(const char* key, F&& body) {
    if (const toml::node* n = get(key)) {
      auto a = n->as_array();
      if (!a) fail(*n, key, fmt::format("expected an array of tables [[{}]], found {}", key_path(key), type_name(*n)));
      for (std::size_t i = 0; i < a->size(); ++i) {
        auto t = a->get(i)->as_table();
        if (!t) fail(*a->get(i), key, "expected each element to be a table");
        Reader sub(*t, fmt::format("{}[{}]", key_path(key), i), origin_);
        body(sub, i);
        sub.finish();
      }
    }
  }
  /// An optional array of tables [[key]] held in a vector: when present it replaces the
  /// vector, one default-constructed T per table read by body(reader, item); each table must
  /// hold every key of `required`.
  template <class T, class F>
  void table_array(const char* key, std::vector<T>& items, std::initializer_list<const char*> required,
                   F&& body) {
    if (!t_.get(key)) {
      known_.insert(key);
      return;
    }
    items.clear();
    array_of_tables(key, [&](Reader& sub, std::size_t) {
      for (const char* k : required)
        if (!sub.table().get(k))
          throw InputError(fmt::format("{}: {}: expected this key in every [[{}]] table",
                                       origin_.of(sub.table(), sub.key_path(k)), sub.key_path(k),
                                       key_path(key)));
      items.emplace_back();
      body(sub, items.back());
    });
  }
  /// A table of numbers under `key` (a part's [<part>.params]); the keys are checked against
  /// the part's schema by Scenario::validate().
  void number_table(const char* key, PartParamValues& v) {
    if (const toml::node* n = get(key)) {
      auto t = n->as_table();
      if (!t) fail(*n, key, fmt::format("expected a table [{}] of numbers, found {}", key_path(key), type_name(*n)));
      v.clear();
      Reader sub(*t, key_path(key), origin_);
      for (auto&& [k, node] : *t) {
        const std::string name(k.str());
        double d = 0.0;
        sub(name.c_str(), d);
        v[name] = d;
      }
    }
  }
  /// Rejects keys that no field consumed, suggesting the nearest valid one.
  void finish() const {
    for (auto&& [k, node] : t_) {
      const std::string key(k.str());
      if (known_.count(key)) continue;
      const std::string hint =
          did_you_mean(key, std::vector<std::string>(known_.begin(), known_.end()));
      std::string valid;
      for (const std::string& c : known_) valid += (valid.empty() ? "" : ", ") + c;
      const std::string path = key_path(key.c_str());
      const Override* ov = origin_.override_of(path);
      throw InputError(fmt::format("{}: unknown key \"{}\"{} (valid keys here: {})",
                                   ov ? set_text(*ov) : where(origin_.file, k.source()),
                                   user_text(path), hint, valid));
    }
  }
  // Lets a visitor register a key it handles itself (so finish() does not reject it).
  void mark_known(const char* key) { known_.insert(key); }
  const toml::table& table() const { return t_; }
  const Origin& origin() const { return origin_; }

 private:
  const toml::table& t_;
  std::string path_;
  const Origin& origin_;
  std::set<std::string> known_;
};

/// Writes structs into a TOML table (the same visit functions drive both directions).
class Writer {
 public:
  explicit Writer(toml::table& t) : t_(t) {}
  void operator()(const char* key, double& v) { t_.insert_or_assign(key, v); }
  void operator()(const char* key, int& v) { t_.insert_or_assign(key, static_cast<int64_t>(v)); }
  void operator()(const char* key, bool& v) { t_.insert_or_assign(key, v); }
  void operator()(const char* key, std::uint64_t& v) {
    t_.insert_or_assign(key, static_cast<int64_t>(v));
  }
  void operator()(const char* key, std::string& v) { t_.insert_or_assign(key, v); }
  void operator()(const char* key, Vec3& v) { t_.insert_or_assign(key, toml::array{v.x(), v.y(), v.z()}); }
  void operator()(const char* key, std::optional<double>& v) {
    if (v) t_.insert_or_assign(key, *v);
  }
  template <class E, class Names>
  void enumeration(const char* key, E& v, const Names& names) {
    for (auto& [name, val] : names)
      if (v == val) t_.insert_or_assign(key, std::string(name));
  }
  template <class E, class Names>
  void enumeration(const char* key, std::optional<E>& v, const Names& names) {
    if (v) enumeration(key, *v, names);
  }
  template <class F>
  void section(const char* key, F&& body) {
    toml::table sub;
    Writer w(sub);
    body(w);
    t_.insert_or_assign(key, std::move(sub));
  }
  /// Writes [[key]] tables, or nothing for an empty vector (its default).
  template <class T, class F>
  void table_array(const char* key, std::vector<T>& items, std::initializer_list<const char*>, F&& body) {
    if (items.empty()) return;
    toml::array a;
    for (T& item : items) {
      toml::table sub;
      Writer w(sub);
      body(w, item);
      a.push_back(std::move(sub));
    }
    t_.insert_or_assign(key, std::move(a));
  }
  void number_table(const char* key, PartParamValues& v) {
    if (v.empty()) return;
    toml::table sub;
    for (const auto& [k, d] : v) sub.insert_or_assign(k, d);
    t_.insert_or_assign(key, std::move(sub));
  }
  toml::table& table() { return t_; }

 private:
  toml::table& t_;
};

/// Lists the declared keys of each section (scenario_schema()): the same visit functions,
/// on the default scenario. Keys not declared by a struct's fields() are listed by name only.
class Describer {
 public:
  Describer(std::vector<SectionSchema>& out, std::string path) : out_(out), at_(out.size()) {
    out_.push_back({std::move(path), {}, {}});
  }
  template <class T>
  void operator()(const char* key, T&) {
    undeclared(key);
  }
  template <class E, class Names>
  void enumeration(const char* key, E&, const Names&) {
    undeclared(key);
  }
  template <class F>
  void section(const char* key, F&& body) {
    const std::string& path = out_[at_].path;
    Describer sub(out_, path.empty() ? key : path + "." + key);
    body(sub);
  }
  template <class T, class F>
  void table_array(const char* key, std::vector<T>&, std::initializer_list<const char*>, F&&) {
    undeclared(key);
  }
  void number_table(const char* key, PartParamValues&) { undeclared(key); }

  template <class S>
  void declared(S& s) {
    for_each_field<S>([&](const auto& f) { out_[at_].keys.push_back(describe(f, s.*f.member)); });
  }

 private:
  std::vector<SectionSchema>& out_;
  std::size_t at_;

  void undeclared(const char* key) { out_[at_].undeclared.emplace_back(key); }

  template <class F, class T>
  static KeySchema describe(const F& f, const T& d) {
    KeySchema k{f.name, "", "", Range::finite(), {}, {}, {}, f.doc};
    if constexpr (requires { f.choices; }) {
      k.type = "enum";
      for (const auto& c : f.choices) k.choices.emplace_back(c.name);
      if constexpr (requires { d.has_value(); }) {
        k.default_text = d ? fmt::format("\"{}\"", choice_name(f.choices, *d)) : "unset";
      } else {
        k.default_text = fmt::format("\"{}\"", choice_name(f.choices, d));
      }
    } else {
      k.unit = f.unit;
      k.range = f.range;
      if constexpr (std::is_same_v<T, double>) {
        k.type = "float";
        k.default_values = {d};
      } else if constexpr (std::is_same_v<T, int>) {
        k.type = "integer";
        k.default_values = {static_cast<double>(d)};
      } else if constexpr (std::is_same_v<T, Vec3>) {
        k.type = "[float x3]";
        k.default_values = {d.x(), d.y(), d.z()};
      } else if constexpr (std::is_same_v<T, std::optional<double>>) {
        k.type = "float";
        if (d)
          k.default_values = {*d};
        else
          k.default_text = "unset";
      } else if constexpr (std::is_same_v<T, bool>) {
        k.type = "bool";
        k.default_text = d ? "true" : "false";
      } else if constexpr (std::is_same_v<T, std::uint64_t>) {
        k.type = "integer";
        k.unit = "1";
        k.range = Range::at_least(0.0);
        k.default_values = {static_cast<double>(d)};
      } else {
        static_assert(std::is_same_v<T, std::string>);
        k.type = "string";
        k.default_text = fmt::format("\"{}\"", d);
      }
    }
    return k;
  }
};

/// The declared fields of s (S::fields(), math/params.hpp), read, written or described by v.
template <class V, class S>
void visit_fields(V& v, S& s) {
  if constexpr (std::is_same_v<V, Describer>) {
    v.declared(s);
  } else {
    for_each_field<S>([&](const auto& f) {
      if constexpr (requires { f.choices; })
        v.enumeration(f.name, s.*f.member, f.choices);
      else
        v(f.name, s.*f.member);
    });
  }
}

// ---- The schema: one visit function per struct, shared by Reader and Writer. ----

template <class V>
void visit(V& v, model::VehicleParams& p) {
  visit_fields(v, p);
  v.table_array("rotors", p.rotors, {"position_B", "spin"}, [](auto& r, model::Rotor& rotor) {
    r("position_B", rotor.position_B);
    r("spin", rotor.spin);
  });
}

template <class V>
void visit(V& v, control::Gains& g) {
  visit_fields(v, g);
}

template <class V>
void visit(V& v, control::ControllerConfig& c) {
  visit_fields(v, c);
}

/// `kind` and `params` of a pluggable part, in its section. The resolved scenario names a part
/// other than the paper's with every parameter (defaults included); the paper's part, which
/// has no parameters, is not written (the paper's resolved scenario stays as it was).
template <class V, class Registry>
void visit_part(V& v, sim::PartChoice& c, const char* paper_kind, const Registry& reg,
                const char* prefix) {
  if constexpr (std::is_same_v<V, Writer>) {
    if (c.kind == paper_kind && c.params.empty()) return;
    v("kind", c.kind);
    PartParamValues resolved = c.params;
    if (const auto* e = reg.get(c.kind)) {
      try {
        const PartParams p = PartParams::resolve(e->params, c.params, prefix, c.kind);
        for (const auto& [k, d] : p.values()) resolved[k] = d;
      } catch (const InputError&) {  // not validated yet (a --set being applied): as given
      }
    }
    v.number_table("params", resolved);
  } else {
    v("kind", c.kind);
    v.number_table("params", c.params);
  }
}

template <class V>
void visit(V& v, guidance::GuidanceParams& g) {
  visit_fields(v, g);  // terminal_radius, terminal_gain unset (off) are not written
}

template <class V>
void visit(V& v, world::RangeSensorConfig& s) {
  visit_fields(v, s);
}

template <class V>
void visit(V& v, world::RectangularGust& w) {
  visit_fields(v, w);
}

template <class V>
void visit(V& v, sim::SimulationSettings& s) {
  visit_fields(v, s);
}

const EnumNames<control::AntiWindup>& antiwindup_names() {
  using A = control::AntiWindup;
  static const EnumNames<A> names{{"none", A::None},
                                  {"clamping", A::Clamping},
                                  {"back_calculation", A::BackCalculation},
                                  {"static_awc", A::StaticAwc},
                                  {"mraw", A::Mraw}};
  return names;
}

template <class V>
void visit(V& v, sim::CaseSpec& c) {
  v("name", c.name);
  v("saturation", c.saturation);
  v("awc", c.awc);
  v("allocation", c.allocation);  // a registered allocator (checked by Scenario::validate)
  v("paper_distance", c.paper_distance_m);
  v.enumeration("antiwindup", c.antiwindup, antiwindup_names());
  // antiwindup, when given, decides; awc follows it (docs/scenario.md, [[cases]]).
  if (c.antiwindup) c.awc = *c.antiwindup == control::AntiWindup::StaticAwc;
}

/// [course.vary] (sim/vary.hpp): `trials` and one [course.vary.<name>] table per varied
/// parameter (the docs list one table, [course.vary.<name>], for all of them).
template <class V>
void visit(V& v, sim::CourseVary& cv) {
  visit_fields(v, cv);
  if constexpr (std::is_same_v<V, Describer>) {
    sim::VaryDistribution d;
    v.section("<name>", [&](auto& e) { visit_fields(e, d); });
  } else {
    for (std::size_t i = 0; i < sim::kVaryParamCount; ++i) {
      const char* key = sim::vary_params()[i].key;
      auto& entry = cv.entries[i];
      if constexpr (std::is_same_v<V, Reader>) {
        if (!v.table().get(key)) {
          v.mark_known(key);
          continue;
        }
        entry.emplace();
      } else if (!entry) {
        continue;
      }
      v.section(key, [&](auto& e) { visit_fields(e, *entry); });
    }
  }
}

template <class V>
void visit_common(V& v, sim::Scenario& sc) {
  v.section("scenario", [&](auto& s) {
    s("name", sc.name);
    s("description", sc.description);
  });
  v.section("vehicle", [&](auto& s) { visit(s, sc.vehicle); });
  v.section("gains", [&](auto& s) { visit(s, sc.controller.gains); });
  v.section("controller", [&](auto& s) {
    visit(s, sc.controller);
    visit_part(s, sc.controller_choice, control::kPaperControllerKind, control::controller_registry(),
               "controller.params");
  });
  v.section("guidance", [&](auto& s) {
    visit(s, sc.guidance);
    visit_part(s, sc.guidance_choice, guidance::kPaperGuidanceKind, guidance::guidance_registry(),
               "guidance.params");
  });
  v.section("sensor", [&](auto& s) { visit(s, sc.sensor); });
  v.section("wind", [&](auto& s) { visit(s, sc.wind); });
  v.section("mission", [&](auto& s) {
    s("start", sc.start_W);
    s("goal", sc.goal_W);
    s("start_euler", sc.start_euler);
    // The start's velocity and rates: written only when not at rest (a scenario that starts
    // at rest, every one before these keys, resolves to the same text).
    if constexpr (std::is_same_v<std::decay_t<decltype(s)>, Writer>) {
      if (!sc.start_v_W.isZero(0.0)) s("start_velocity", sc.start_v_W);
      if (!sc.start_omega_B.isZero(0.0)) s("start_rates", sc.start_omega_B);
    } else {
      s("start_velocity", sc.start_v_W);
      s("start_rates", sc.start_omega_B);
    }
  });
  v.section("simulation", [&](auto& s) { visit(s, sc.simulation); });
  v.section("ground", [&](auto& s) { visit_fields(s, sc.ground); });
  v.section("stall", [&](auto& s) { visit_fields(s, sc.stall); });
  v.section("metrics", [&](auto& s) { visit_fields(s, sc.metrics); });
  v.section("actuation", [&](auto& s) { s("px4_yaw_headroom", sc.px4_yaw_headroom); });
  v.section("rotor", [&](auto& s) {
    s("time_constant", sc.rotor.time_constant_s);
    s("rate_limit", sc.rotor.rate_limit_rad_s2);
  });
  v.section("drag", [&](auto& s) {
    s("linear", sc.drag.linear_N_s_m);
    s("quadratic", sc.drag.quadratic_N_s2_m2);
  });
  v.section("turbulence", [&](auto& s) { visit_fields(s, sc.turbulence); });
  v.section("gust_1cos", [&](auto& s) { visit_fields(s, sc.gust_1cos); });
  v.section("noise", [&](auto& s) {
    s.section("range", [&](auto& r) { visit_fields(r, sc.range_noise); });
    s.section("state", [&](auto& r) { visit_fields(r, sc.state_noise); });
  });
  v.section("course", [&](auto& s) {  // docs/course.md
    visit_fields(s, sc.course);
    visit_fields(s, sc.course.config);
    s.section("vary", [&](auto& t) { visit(t, sc.course_vary); });
  });
  v.section("design", [&](auto& s) { visit_fields(s, sc.gain_design); });
  v.table_array("faults", sc.faults, {"rotor", "start", "effectiveness"},
                [](auto& r, model::RotorFault& f) { visit_fields(r, f); });
}

world::Obstacle read_obstacle(Reader& r) {
  std::string type;
  r("type", type);
  Vec3 center = Vec3::Zero();
  r("center", center);
  if (!r.table().get("type")) throw InputError(fmt::format("{}: {}: expected a key type = \"box\", \"cylinder\" or \"sphere\"",
                                                           r.origin().of(r.table(), r.key_path("type")), r.key_path("type")));
  if (!r.table().get("center")) throw InputError(fmt::format("{}: {}: expected a key center = [x, y, z]",
                                                             r.origin().of(r.table(), r.key_path("center")), r.key_path("center")));
  if (type == "box") {
    world::Box b{center, Vec3::Zero()};
    r("size", b.size_m);
    return b;
  }
  if (type == "cylinder") {
    world::Cylinder c{center, 0.0, 0.0};
    r("radius", c.radius_m);
    r("height", c.height_m);
    return c;
  }
  if (type == "sphere") {
    world::Sphere s{center, 0.0};
    r("radius", s.radius_m);
    return s;
  }
  r.fail(*r.table().get("type"), "type",
         fmt::format("expected \"box\", \"cylinder\" or \"sphere\", found \"{}\"", user_text(type)));
}

toml::table write_obstacle(const world::Obstacle& o) {
  toml::table t;
  auto v3 = [](const Vec3& v) { return toml::array{v.x(), v.y(), v.z()}; };
  std::visit(
      [&](const auto& ob) {
        using T = std::decay_t<decltype(ob)>;
        if constexpr (std::is_same_v<T, world::Box>) {
          t.insert("type", "box");
          t.insert("center", v3(ob.center_W));
          t.insert("size", v3(ob.size_m));
        } else if constexpr (std::is_same_v<T, world::Cylinder>) {
          t.insert("type", "cylinder");
          t.insert("center", v3(ob.center_W));
          t.insert("radius", ob.radius_m);
          t.insert("height", ob.height_m);
        } else {
          t.insert("type", "sphere");
          t.insert("center", v3(ob.center_W));
          t.insert("radius", ob.radius_m);
        }
      },
      o);
  return t;
}

// The source location of a dotted key path such as "gains.K_omega[1]": the --set override that
// wrote it, else its line in the file; failing that the first of `also` (other key paths the
// message names, e.g. the obstacle a start point is inside) that is in the file, else the
// nearest enclosing key of path that is, else the file.
std::string locate(const toml::table& root, const Origin& origin, const std::string& path,
                   const std::vector<std::string>& also = {}) {
  if (const Override* ov = origin.override_of(path)) return set_text(*ov);
  const auto at = [&](const std::string& p) { return root.at_path(p); };
  if (auto n = at(path); n && n.node()->source().begin.line != 0) return where(origin.file, n.node()->source());
  for (const std::string& a : also) {
    if (const Override* ov = origin.override_of(a)) return set_text(*ov);
    if (auto n = at(a); n && n.node()->source().begin.line != 0) return where(origin.file, n.node()->source());
  }
  std::string p = path;
  toml::node_view<const toml::node> n = at(p);
  while (!n && !p.empty()) {  // fall back to the nearest enclosing key that exists
    const auto cut = p.find_last_of(".[");
    if (cut == std::string::npos) break;
    p = p.substr(0, cut);
    n = at(p);
  }
  if (n) return where(origin.file, n.node()->source());
  return origin.file;
}

/// Throws InputError "<where>: an array of N elements; at most kMaxArrayElements" for the
/// first array in n (at any depth) longer than the limit.
void check_array_sizes(const toml::node& n,
                       const std::function<std::string(const toml::node&)>& at) {
  if (const toml::array* a = n.as_array()) {
    if (a->size() > kMaxArrayElements)
      throw InputError(fmt::format("{}: an array of {} elements; a scenario value holds at most {}",
                                   at(n), a->size(), kMaxArrayElements));
    for (const auto& e : *a) check_array_sizes(e, at);
  } else if (const toml::table* t = n.as_table()) {
    for (const auto& [k, v] : *t) check_array_sizes(v, at);
  }
}

toml::table parse_toml(std::string_view text, const std::string& source) {
  toml::table t;
  try {
    t = toml::parse(text, std::string_view(source));
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}:{}: invalid TOML: {}", source, e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
  check_array_sizes(t, [&](const toml::node& n) { return where(source, n.source()); });
  return t;
}

}  // namespace

Override parse_override(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw InputError(fmt::format("--set \"{}\": expected KEY=VALUE, e.g. wind.magnitude=2.5",
                                 user_text(text)));
  return {text.substr(0, eq), text.substr(eq + 1)};
}

namespace {

/// The override's value as a TOML node: VALUE parsed as TOML, or, when it is not valid TOML and
/// is a bare word of [A-Za-z0-9_-], that word as a string (controller.derivatives=command_filter).
toml::table override_value(const Override& ov) {
  // The size limit of a scenario file holds for one value too (checked before parsing).
  if (ov.value.size() > kMaxTextInputBytes)
    throw InputError(fmt::format("--set {}=...: the value is {} bytes; at most {} (the size limit "
                                 "of a scenario file)", user_text(ov.key), ov.value.size(),
                                 kMaxTextInputBytes));
  try {
    toml::table t = toml::parse("v = " + ov.value, std::string_view("--set"));
    check_array_sizes(t, [&](const toml::node&) { return set_text(ov); });
    return t;
  } catch (const toml::parse_error& e) {
    const bool bare_word = std::all_of(ov.value.begin(), ov.value.end(), [](char ch) {
      return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-';
    });
    if (!bare_word)
      throw InputError(fmt::format("{}: the value is not valid TOML ({}), and only a bare word of "
                                   "letters, digits, '_' and '-' is taken as a string; quote "
                                   "other strings, e.g. --set 'scenario.name=\"my run\"'",
                                   set_text(ov), e.description()));
    toml::table t;
    t.insert("v", ov.value);
    return t;
  }
}

bool is_number(const toml::node& n) { return n.is_integer() || n.is_floating_point(); }

/// The table at the dotted path `names`, created where missing; throws if a step is a value.
toml::table& table_at(toml::table& root, const std::vector<PathStep>& names, std::size_t n,
                      const Override& ov) {
  toml::table* t = &root;
  for (std::size_t i = 0; i < n; ++i) {
    toml::node* node = t->get(names[i].name);
    if (!node) {
      t->insert(names[i].name, toml::table{});
      node = t->get(names[i].name);
    }
    if (!node->is_table())
      throw InputError(fmt::format("{}: \"{}\" is not a table", set_text(ov), names[i].name));
    t = node->as_table();
  }
  return *t;
}

/// Applies one --set to the parsed file. The key syntax is that of `sweep --param`
/// (io/key_path.hpp): a dotted path writes the value there (missing tables are created; a
/// number on a key whose value is an array of numbers is written to every element);
/// a path with indices, e.g. obstacles[0].radius or gains.K_a[1], replaces one element of the
/// resolved value (`resolved(root)`: the scenario read so far, defaults included, as TOML) and
/// keeps the others.
void apply_override(toml::table& root, const Override& ov,
                    const std::function<toml::table(const toml::table&)>& resolved) {
  toml::table val = override_value(ov);
  const toml::node& v = *val.get("v");
  std::vector<PathStep> steps;
  try {
    steps = parse_key_path(ov.key);
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: {}", set_text(ov), e.what()));
  }
  std::size_t n_names = 0;
  while (n_names < steps.size() && !steps[n_names].is_index()) ++n_names;
  const auto resolved_at = [&](const toml::table& res) -> const toml::node* {
    const toml::node* node = &res;
    for (std::size_t i = 0; i < n_names && node; ++i)
      node = node->is_table() ? node->as_table()->get(steps[i].name) : nullptr;
    return node;
  };
  toml::table& parent = table_at(root, steps, n_names - 1, ov);
  const std::string& last = steps[n_names - 1].name;
  if (n_names == steps.size()) {  // a dotted path
    if (is_number(v)) {
      // Which keys hold arrays of numbers is a property of the schema (the Vec3 fields).
      static const toml::table schema = toml::parse(write_scenario(sim::Scenario{}));
      const toml::node* cur = resolved_at(schema);
      if (cur && cur->is_array() && cur->as_array()->size() > 0 &&
          std::all_of(cur->as_array()->begin(), cur->as_array()->end(),
                      [](const toml::node& x) { return is_number(x); })) {
        toml::array arr;
        for (std::size_t i = 0; i < cur->as_array()->size(); ++i) arr.push_back(v);
        parent.insert_or_assign(last, std::move(arr));
        return;
      }
    }
    parent.insert_or_assign(last, v);
    return;
  }
  // An indexed path: edit a copy of the resolved value and write it back whole.
  const toml::table res = resolved(root);
  const toml::node* base = resolved_at(res);
  const std::string head = ov.key.substr(0, ov.key.find('['));
  if (!base || !base->is_array())
    throw InputError(fmt::format("{}: \"{}\" is not an array of the scenario, so it cannot be "
                                 "indexed (docs/scenario.md)",
                                 set_text(ov), user_text(head)));
  toml::table work;
  work.insert("v", *base);
  toml::node* cur = work.get("v");
  std::string at = head;
  for (std::size_t i = n_names; i < steps.size(); ++i) {
    const PathStep& s = steps[i];
    const bool final_step = i + 1 == steps.size();
    if (s.is_index()) {
      toml::array* a = cur->as_array();
      if (!a) throw InputError(fmt::format("{}: \"{}\" is not an array", set_text(ov), user_text(at)));
      if (s.index >= a->size())
        throw InputError(fmt::format("{}: \"{}\" has {} element(s); index {} is out of range",
                                     set_text(ov), user_text(at), a->size(), s.index));
      at += fmt::format("[{}]", s.index);
      if (final_step) a->replace(a->cbegin() + static_cast<std::ptrdiff_t>(s.index), v);
      else cur = a->get(s.index);
    } else {
      toml::table* t = cur->as_table();
      if (!t) throw InputError(fmt::format("{}: \"{}\" is not a table", set_text(ov), user_text(at)));
      at += "." + s.name;
      if (final_step) {
        t->insert_or_assign(s.name, v);  // a new key: the reader says whether it is valid
      } else {
        cur = t->get(s.name);
        if (!cur)
          throw InputError(fmt::format("{}: \"{}\" is not a key of the scenario", set_text(ov),
                                       user_text(at)));
      }
    }
  }
  parent.insert_or_assign(last, *work.get("v"));
}

/// Reads the scenario from the (overridden) tree, without validating the values.
sim::Scenario read_tree(const toml::table& root, const Origin& origin) {
  sim::Scenario sc;
  Reader r(root, "", origin);
  visit_common(r, sc);
  if (root.get("obstacles")) sc.obstacles.clear();
  r.array_of_tables("obstacles", [&](Reader& o, std::size_t) { sc.obstacles.push_back(read_obstacle(o)); });
  if (root.get("cases")) sc.cases.clear();
  r.array_of_tables("cases", [&](Reader& c, std::size_t) {
    sim::CaseSpec cs;
    visit(c, cs);
    sc.cases.push_back(cs);
  });
  r.finish();
  return sc;
}

/// "obstacles[N]" named in a message, if any.
std::vector<std::string> obstacles_named(const std::string& msg) {
  std::vector<std::string> out;
  for (auto p = msg.find("obstacles["); p != std::string::npos; p = msg.find("obstacles[", p + 1)) {
    const auto close = msg.find(']', p);
    if (close != std::string::npos) out.push_back(msg.substr(p, close - p + 1));
  }
  return out;
}

}  // namespace

sim::Scenario read_scenario(std::string_view text, const std::string& source,
                            const std::vector<Override>& overrides) {
  toml::table root = parse_toml(text, source);
  for (std::size_t i = 0; i < overrides.size(); ++i) {
    // The overrides so far name the source of the values they wrote.
    const std::vector<Override> before(overrides.begin(), overrides.begin() + static_cast<std::ptrdiff_t>(i));
    const auto resolved = [&](const toml::table& r) {
      const Origin o{source, before};
      return toml::parse(write_scenario(read_tree(r, o)), std::string_view("<resolved scenario>"));
    };
    apply_override(root, overrides[i], resolved);
  }
  const Origin origin{source, overrides};
  sim::Scenario sc = read_tree(root, origin);
  try {
    sc.validate();
    sim::expand_course(sc);  // after validate: the course's settings are valid
    sim::apply_course_vary(sc);  // the vehicle of (course.seed, layout, trial)
  } catch (const InputError& e) {
    // Messages start with the key path ("vehicle.mass = ..."): prefix its location.
    const std::string msg = e.what();
    const auto end = msg.find_first_of(" :=,");
    throw InputError(fmt::format("{}: {}", locate(root, origin, msg.substr(0, end), obstacles_named(msg)), msg));
  }
  return sc;
}

sim::Scenario load_scenario(const std::string& path, const std::vector<Override>& overrides) {
  return read_scenario(read_input_file(path, "scenario file"), path, overrides);
}

std::string_view paper_scenario_toml() { return kPaperScenarioToml; }

sim::Scenario paper_scenario(const std::vector<Override>& overrides) {
  return read_scenario(paper_scenario_toml(), "<builtin scenarios/paper.toml>", overrides);
}

std::string_view paper_pillar_scenario_toml() { return kPaperPillarScenarioToml; }

sim::Scenario paper_pillar_scenario(const std::vector<Override>& overrides) {
  return read_scenario(paper_pillar_scenario_toml(), "<builtin scenarios/paper_pillar.toml>", overrides);
}

std::vector<SectionSchema> scenario_schema() {
  sim::Scenario sc;
  std::vector<SectionSchema> out;
  Describer d(out, "");
  visit_common(d, sc);
  return out;
}

std::string write_scenario(const sim::Scenario& sc_in) {
  sim::Scenario sc = sc_in;
  if (sc.vary_applied) {  // the scenario's own vehicle: reading it back draws again
    sc.vehicle = sc.vary_applied->vehicle;
    sc.rotor = sc.vary_applied->rotor;
    sc.state_noise = sc.vary_applied->state_noise;
  }
  toml::table root;
  Writer w(root);
  visit_common(w, sc);
  if (toml::table* course = root["course"].as_table()) {  // [course.vary], trial: when used
    if (!sc.course_vary.active()) course->erase("vary");
    if (sc.course.trial == 0) course->erase("trial");
  }
  if (!sc.course.enabled) root.erase("course");  // only a scenario with a course says so
  if (!sc.ground.enabled) root.erase("ground");  // nor with a ground or stall detection
  if (!sc.stall.enabled) root.erase("stall");
  // [metrics] only when it differs from the defaults (the written scenario of a run without it
  // stays as it was).
  if (sc.metrics.convergence_radius_m == sim::MetricSettings{}.convergence_radius_m)
    root.erase("metrics");
  // A course's obstacles are not written: reading the [course] table generates them again.
  AWQUAD_ASSERT(sc.course_obstacle_count <= sc.obstacles.size(), "more course obstacles than obstacles");
  sc.obstacles.resize(sc.obstacles.size() - sc.course_obstacle_count);
  toml::array obs;
  for (const world::Obstacle& o : sc.obstacles) obs.push_back(write_obstacle(o));
  root.insert("obstacles", std::move(obs));
  toml::array cases;
  for (sim::CaseSpec& c : sc.cases) {
    toml::table t;
    Writer cw(t);
    visit(cw, c);
    cases.push_back(std::move(t));
  }
  root.insert("cases", std::move(cases));
  std::ostringstream out;
  out << "# awquad resolved scenario: every key, defaults included (docs/scenario.md)\n";
  out << root << "\n";
  return out.str();
}

}  // namespace awquad::io
