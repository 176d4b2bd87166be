#include "awquad/study/sweep.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/info.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>
#include <optional>
#include <sstream>
#include <toml++/toml.h>
#include <tuple>

#include "awquad/actuation/allocator.hpp"
#include "awquad/io/input_file.hpp"
#include "awquad/io/memory_budget.hpp"
#include "awquad/math/assert.hpp"
#include "awquad/math/error.hpp"
#include "awquad/math/names.hpp"
#include "awquad/math/user_text.hpp"
#include "awquad/run/cases.hpp"
#include "awquad/run/memory_plan.hpp"
#include "awquad/run/parallel.hpp"
#include "awquad/sim/resolve_gains.hpp"
#include "awquad/study/merge.hpp"
#include "awquad/study/progress.hpp"
#include "awquad/study/row_journal.hpp"
#include "awquad/study/table.hpp"
#include "awquad/version.hpp"


namespace awquad::study {

const char* awquad_version() { return AWQUAD_VERSION; }

std::string fnv1a64_hex(std::string_view text) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (const char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ull;
  }
  return fmt::format("{:016x}", h);
}

namespace {

std::string where(const std::string& source, const toml::node& n) {
  const auto& r = n.source();
  if (r.begin.line == 0) return source;
  return fmt::format("{}:{}:{}", source, r.begin.line, r.begin.column);
}

// ---- TOML nodes as inline TOML text (for the override values) ----

bool bare_key(std::string_view k) {
  return !k.empty() && std::all_of(k.begin(), k.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  });
}

std::string inline_toml(const toml::node& n) {
  if (const auto* t = n.as_table()) {
    std::string s = "{";
    bool first = true;
    for (const auto& [k, v] : *t) {
      s += first ? "" : ", ";
      first = false;
      s += bare_key(k.str()) ? std::string(k.str()) : io::toml_string(k.str());
      s += " = " + inline_toml(v);
    }
    return s + "}";
  }
  if (const auto* a = n.as_array()) {
    std::string s = "[";
    for (std::size_t i = 0; i < a->size(); ++i) s += (i ? ", " : "") + inline_toml(*a->get(i));
    return s + "]";
  }
  if (const auto* f = n.as_floating_point()) return toml_literal(Value(f->get()));
  if (const auto* i = n.as_integer()) return fmt::format("{}", i->get());
  if (const auto* b = n.as_boolean()) return b->get() ? "true" : "false";
  if (const auto* s = n.as_string()) return io::toml_string(s->get());
  throw InputError("a date/time value cannot be swept");
}

/// Assigns v to array element i (keeps the container's other elements).
void assign_element(toml::array& a, std::size_t i, const Value& v) {
  const auto pos = a.cbegin() + static_cast<std::ptrdiff_t>(i);
  std::visit([&](const auto& x) { a.replace(pos, x); }, v);
}
void assign_key(toml::table& t, const std::string& k, const Value& v) {
  std::visit([&](const auto& x) { t.insert_or_assign(k, x); }, v);
}

bool is_number(const Value& v) {
  return std::holds_alternative<double>(v) || std::holds_alternative<std::int64_t>(v);
}

std::string join_key(const std::vector<PathStep>& steps, std::size_t n) {
  std::string s;
  for (std::size_t i = 0; i < n; ++i) s += (i ? "." : "") + steps[i].name;
  return s;
}

std::string case_list(const sim::Scenario& sc) {
  std::string s;
  for (std::size_t i = 0; i < sc.cases.size(); ++i)
    s += fmt::format("{}{} ({})", i ? ", " : "", i + 1, sc.cases[i].name);
  return s;
}

// Gains from the LMI design, per (mass, fixed K_omega's): SDPA runs once per distinct key.
sim::Scenario& resolve_gains_cached(sim::Scenario& sc) {
  sim::resolve_mraw_gains(sc);  // cached inside; nothing unless a case flies mraw
  if (sc.gain_design.source != sim::GainSource::Design) return sc;
  static std::mutex mu;
  using Key = std::tuple<double, bool, double, bool, double>;
  static std::map<Key, control::Gains> cache;
  const auto& g = sc.gain_design;
  const Key key{sc.vehicle.mass_kg, g.fixed_K_omega_attitude.has_value(),
                g.fixed_K_omega_attitude.value_or(0.0), g.fixed_K_omega_thrust.has_value(),
                g.fixed_K_omega_thrust.value_or(0.0)};
  const std::lock_guard<std::mutex> lock(mu);
  if (const auto it = cache.find(key); it != cache.end()) {
    sc.controller.gains = it->second;
  } else {
    sim::resolve_gains(sc);
    cache.emplace(key, sc.controller.gains);
  }
  return sc;
}

}  // namespace

// ---- study files ----

StudyDefinition read_study_file(const std::string& path) {
  const std::string text = io::read_input_file(path, "study file");
  toml::table root;
  try {
    root = toml::parse(text, std::string_view(path));
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}:{}: invalid TOML: {}", path, e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
  for (const auto& [k, v] : root) {
    const std::string key(k.str());
    if (key != "study" && key != "record" && key != "shard")
      throw InputError(fmt::format("{}: unknown table \"{}\"; a study file has a [study] table",
                                   where(path, v), key));
  }
  const toml::table* st = root["study"].as_table();
  if (!st) throw InputError(fmt::format("{}: expected a [study] table", path));

  StudyDefinition d;
  d.name = std::filesystem::path(path).stem().string();
  const std::vector<std::string> known = {"name",   "description", "scenario", "sets",
                                          "params", "cases",       "random",   "seed"};
  for (const auto& [k, v] : *st) {
    const std::string key(k.str());
    if (std::find(known.begin(), known.end(), key) != known.end()) continue;
    throw InputError(fmt::format("{}: unknown key \"study.{}\"{}; valid keys: name, description, "
                                 "scenario, sets, params, cases, random, seed",
                                 where(path, v), user_text(key), did_you_mean(key, known)));
  }
  const auto fail = [&](const toml::node& n, const char* key, const char* what) {
    throw InputError(fmt::format("{}: study.{}: expected {}", where(path, n), key, what));
  };
  const auto str = [&](const char* key, std::string& out) {
    if (const toml::node* n = st->get(key)) {
      if (!n->is_string()) fail(*n, key, "a string");
      out = n->as_string()->get();
    }
  };
  const auto strings = [&](const char* key, std::vector<std::string>& out) {
    if (const toml::node* n = st->get(key)) {
      if (n->is_string()) {
        out = {n->as_string()->get()};
        return;
      }
      const toml::array* a = n->as_array();
      if (!a) fail(*n, key, "an array of strings");
      out.clear();
      for (const auto& e : *a) {
        if (!e.is_string()) fail(e, key, "an array of strings");
        out.push_back(e.as_string()->get());
      }
    }
  };
  const auto count = [&](const char* key, std::uint64_t& out) {
    if (const toml::node* n = st->get(key)) {
      if (!n->is_integer() || n->as_integer()->get() < 0) fail(*n, key, "an integer >= 0");
      out = static_cast<std::uint64_t>(n->as_integer()->get());
    }
  };
  str("name", d.name);
  // The name becomes the default output folder out/sweep/<name> (docs/scenario.md, "Names").
  if (const std::string bad = name_problem(d.name); !bad.empty()) {
    const toml::node* n = st->get("name");
    throw InputError(fmt::format("{}: study.name = \"{}\": {}{}", n ? where(path, *n) : path,
                                 user_text(d.name), bad,
                                 n ? "" : " (the name defaults to the file's stem: set [study] name)"));
  }
  str("description", d.description);
  str("scenario", d.scenario);
  strings("sets", d.sets);
  strings("params", d.params);
  if (const toml::node* n = st->get("params")) {  // where each entry is, for later messages
    if (const toml::array* a = n->as_array())
      for (const auto& e : *a) d.param_origins.emplace(e.as_string()->get(), where(path, e));
    else
      d.param_origins.emplace(d.params.front(), where(path, *n));
  }
  strings("cases", d.cases);
  count("random", d.random);
  count("seed", d.seed);
  if (!d.scenario.empty()) {
    const std::filesystem::path p(d.scenario);
    if (p.is_relative())
      d.scenario = (std::filesystem::path(path).parent_path() / p).lexically_normal().string();
  }
  return d;
}

std::vector<std::string> combine_params(const std::vector<std::string>& study,
                                        const std::vector<std::string>& cli) {
  const auto key_of = [](const std::string& t) {
    const auto eq = t.find('=');
    std::string k = t.substr(0, eq);
    k.erase(std::remove(k.begin(), k.end(), ' '), k.end());
    return k;
  };
  std::vector<std::string> out = study;
  for (const std::string& c : cli) {
    const auto it = std::find_if(out.begin(), out.end(),
                                 [&](const std::string& s) { return key_of(s) == key_of(c); });
    if (it != out.end())
      *it = c;
    else
      out.push_back(c);
  }
  return out;
}

Shard parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  const auto fail = [&] {
    throw InputError(fmt::format("--shard \"{}\": expected I/N with 0 <= I < N, e.g. 0/4", user_text(text)));
  };
  if (slash == std::string::npos) fail();
  const std::string a = text.substr(0, slash), b = text.substr(slash + 1);
  const auto digits = [](const std::string& s) {
    return !s.empty() && s.size() < 10 &&
           std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  if (!digits(a) || !digits(b)) fail();
  Shard s{std::stoul(a), std::stoul(b)};
  if (s.count == 0 || s.index >= s.count) fail();
  return s;
}

// ---- the sweep ----

std::uint64_t sweep_memory_estimate(std::uint64_t samples, bool random, std::size_t params,
                                    std::size_t cases) {
  // A results.csv row: ~20 bytes per field plus the string's own size; a random plan keeps
  // every draw (8 bytes per sample and parameter).
  const std::uint64_t row = (2 + params + metric_columns().size()) * 20 + 32;
  const long double total = static_cast<long double>(samples) * static_cast<long double>(cases) *
                                static_cast<long double>(row) +
                            (random ? static_cast<long double>(samples) * static_cast<long double>(params) * 8.0L : 0.0L);
  return total >= 1.8e19L ? std::numeric_limits<std::uint64_t>::max() : static_cast<std::uint64_t>(total);
}

void check_sweep_memory(std::uint64_t samples, bool random, std::size_t params, std::size_t cases) {
  const std::uint64_t need = sweep_memory_estimate(samples, random, params, cases);
  const std::uint64_t budget = io::memory_budget_bytes();
  if (need <= budget) return;
  throw InputError(fmt::format(
      "{} sample(s) x {} case(s): the sweep would hold about {} of results in memory, more than "
      "the memory budget of {}; use fewer samples (a smaller --random N or coarser --param "
      "ranges) or fewer --cases, or raise the budget with AWQUAD_MEMORY_BUDGET (e.g. "
      "AWQUAD_MEMORY_BUDGET=16G)",
      samples, cases, io::bytes_text(need), io::bytes_text(budget)));
}

struct Sweep::Group {
  std::string key;                 ///< the override key (dotted table path)
  std::optional<toml::table> holder;  ///< "v" = the resolved value at key, when it exists
  struct Entry {
    std::size_t param;
    std::vector<PathStep> rest;  ///< steps below key (starts with an index); empty: whole value
    bool broadcast = false;      ///< a scalar written to every element of a numeric array
  };
  std::vector<Entry> entries;

  /// The override for these parameter values (only: just that parameter's entry).
  io::Override render(const std::vector<Value>& values,
                      std::optional<std::size_t> only = std::nullopt) const {
    const bool plain = entries.size() == 1 && entries[0].rest.empty() && !entries[0].broadcast;
    if (plain) return {key, toml_literal(values[entries[0].param])};
    toml::table work = *holder;
    for (const Entry& e : entries) {
      if (only && e.param != *only) continue;
      const Value& v = values[e.param];
      toml::node* root = work.get("v");
      if (e.broadcast) {
        toml::array arr;
        for (std::size_t k = 0; k < root->as_array()->size(); ++k)
          std::visit([&](const auto& x) { arr.push_back(x); }, v);
        work.insert_or_assign("v", std::move(arr));
        continue;
      }
      toml::node* cur = root;
      for (std::size_t s = 0; s + 1 < e.rest.size(); ++s)
        cur = e.rest[s].is_index() ? cur->as_array()->get(e.rest[s].index)
                                   : cur->as_table()->get(e.rest[s].name);
      const PathStep& last = e.rest.back();
      if (last.is_index())
        assign_element(*cur->as_array(), last.index, v);
      else
        assign_key(*cur->as_table(), last.name, v);
    }
    return {key, inline_toml(*work.get("v"))};
  }
};

Sweep::Sweep(StudyDefinition def, int jobs, const Shard& validate) : def_(std::move(def)) {
  require_safe_name("study.name", def_.name);
  // The scenario text and the --set overrides.
  if (def_.scenario.empty()) {
    scenario_text_ = std::string(io::paper_scenario_toml());
    scenario_source_ = "<builtin scenarios/paper.toml>";
  } else {
    def_.scenario = std::filesystem::absolute(def_.scenario).lexically_normal().string();
    scenario_text_ = io::read_input_file(def_.scenario, "scenario file");
    scenario_source_ = def_.scenario;
  }
  for (const std::string& s : def_.sets) sets_.push_back(io::parse_override(s));
  base_ = io::read_scenario(scenario_text_, scenario_source_, sets_);
  if (base_.vary_applied)
    for (const auto& [column, value] : base_.vary_applied->drawn) vary_columns_.push_back(column);

  // Cases.
  if (def_.cases.empty())
    for (const auto& c : base_.cases) def_.cases.push_back(c.name);
  for (const std::string& key : def_.cases) {
    std::size_t idx = base_.cases.size();
    for (std::size_t i = 0; i < base_.cases.size(); ++i)
      if (base_.cases[i].name == key || std::to_string(i + 1) == key) idx = i;
    if (idx == base_.cases.size())
      throw InputError(fmt::format("--cases: no case \"{}\" in the scenario; its cases are {}", user_text(key),
                                   case_list(base_)));
    if (std::find(case_indices_.begin(), case_indices_.end(), idx) != case_indices_.end())
      throw run::case_given_twice(base_.cases[idx].name);
    case_indices_.push_back(idx);
    cases_.push_back(base_.cases[idx]);
  }
  def_.cases.clear();
  for (const auto& c : cases_) def_.cases.push_back(c.name);

  // Parameters: syntax, duplicates and overlaps. A message about a study file's entry starts
  // with the entry's file:line:column (StudyDefinition::param_origins).
  try {
    for (const std::string& t : def_.params) params_.push_back(parse_param(t));
    std::vector<std::vector<PathStep>> paths;
    for (const ParamSpec& p : params_) paths.push_back(parse_key_path(p.key));
    for (std::size_t i = 0; i < params_.size(); ++i)
      for (std::size_t j = 0; j < i; ++j) {
        const auto& a = paths[i];
        const auto& b = paths[j];
        const std::size_t n = std::min(a.size(), b.size());
        bool prefix = true;
        for (std::size_t s = 0; s < n && prefix; ++s)
          prefix = a[s].name == b[s].name && (!a[s].is_index() || a[s].index == b[s].index);
        if (prefix)
          throw InputError(fmt::format(
              "--param \"{}\" and --param \"{}\" set the same value{}", params_[j].text,
              params_[i].text, a.size() == b.size() ? " (a key may be swept once)" : ""));
      }
    check_sweep_memory(def_.random > 0 ? def_.random : SamplePlan::grid(params_).size(),
                       def_.random > 0, params_.size(), cases_.size());
    plan_ = def_.random > 0 ? SamplePlan::random(params_, def_.random, def_.seed)
                            : SamplePlan::grid(params_);

    // Group the parameters by top-level override key against the resolved scenario.
    const std::string resolved_text = io::write_scenario(base_);
    const toml::table resolved = toml::parse(resolved_text, std::string_view("<resolved scenario>"));
    for (std::size_t i = 0; i < params_.size(); ++i) {
      const ParamSpec& p = params_[i];
      const auto& steps = paths[i];
      std::size_t n_names = 0;
      while (n_names < steps.size() && !steps[n_names].is_index()) ++n_names;
      const std::string key = join_key(steps, n_names);
      const std::vector<PathStep> rest(steps.begin() + static_cast<std::ptrdiff_t>(n_names),
                                       steps.end());
      // The resolved value at key.
      const toml::node* node = &resolved;
      for (std::size_t s = 0; s < n_names && node; ++s)
        node = node->is_table() ? node->as_table()->get(steps[s].name) : nullptr;
      auto git = std::find_if(groups_.begin(), groups_.end(),
                              [&](const auto& g) { return g->key == key; });
      std::shared_ptr<Group> g;
      if (git == groups_.end()) {
        g = std::make_shared<Group>();
        g->key = key;
        if (node) {
          g->holder.emplace();
          g->holder->insert("v", *node);
        }
        groups_.push_back(g);
      } else {
        g = std::const_pointer_cast<Group>(*git);
      }
      Group::Entry e{i, rest, false};
      if (!rest.empty()) {
        if (!node)
          throw InputError(fmt::format("--param \"{}\": \"{}\" is not an array of the scenario, so "
                                       "it cannot be indexed (docs/scenario.md)",
                                       p.text, key));
        // Every step below key must exist (the value at the last one is replaced).
        const toml::node* cur = node;
        std::string at = key;
        for (const PathStep& s : rest) {
          if (s.is_index()) {
            const toml::array* a = cur->as_array();
            if (!a)
              throw InputError(fmt::format("--param \"{}\": \"{}\" is not an array", p.text, at));
            if (s.index >= a->size())
              throw InputError(fmt::format("--param \"{}\": \"{}\" has {} element(s); index {} is out "
                                           "of range",
                                           p.text, at, a->size(), s.index));
            cur = a->get(s.index);
            at += fmt::format("[{}]", s.index);
          } else {
            const toml::table* t = cur->as_table();
            if (!t) throw InputError(fmt::format("--param \"{}\": \"{}\" is not a table", p.text, at));
            at += "." + s.name;
            cur = t->get(s.name);
            if (!cur && &s != &rest.back())
              throw InputError(fmt::format("--param \"{}\": \"{}\" is not a key of the scenario",
                                           p.text, at));
            if (!cur) break;  // a new key in a table: the reader says whether it is valid
          }
        }
      } else if (node && node->is_array() && node->as_array()->size() > 0) {
        const toml::array& a = *node->as_array();
        const bool numeric = std::all_of(a.begin(), a.end(), [](const toml::node& x) {
          return x.is_integer() || x.is_floating_point();
        });
        const bool scalar_values =
            p.kind == ParamSpec::Kind::Uniform ||
            std::all_of(p.values.begin(), p.values.end(), [](const Value& v) { return is_number(v); });
        e.broadcast = numeric && scalar_values;
      }
      g->entries.push_back(std::move(e));
    }
    design_gains_ = base_.gain_design.source == sim::GainSource::Design;

    // Each key alone, at its first value: names the parameter in the message.
    for (std::size_t i = 0; i < params_.size(); ++i) {
      const ParamSpec& p = params_[i];
      const Value v = p.kind == ParamSpec::Kind::Uniform ? Value(p.lo) : p.values.front();
      std::vector<io::Override> ov = sets_;
      const std::vector<Value> values(params_.size(), v);
      for (const auto& g : groups_)
        for (const auto& e : g->entries)
          if (e.param == i) ov.push_back(g->render(values, i));
      try {
        io::read_scenario(scenario_text_, scenario_source_, ov);
      } catch (const InputError& e) {
        throw InputError(fmt::format("--param \"{}\": {}", p.text, e.what()));
      }
    }
  } catch (const InputError& e) {
    const std::string msg = e.what();
    for (const auto& [text, origin] : def_.param_origins)
      if (msg.rfind(fmt::format("--param \"{}\"", user_text(text)), 0) == 0 ||
          msg.rfind(fmt::format("--param \"{}\"", text), 0) == 0)
        throw InputError(fmt::format("{}: study.params: {}", origin, msg));
    throw;
  }

  // Every sample of the shard (in parallel; the first failing sample is reported).
  AWQUAD_ASSERT(validate.count > 0 && validate.index < validate.count, "a valid shard");
  const std::size_t n = plan_.size() > validate.index
                            ? (plan_.size() - validate.index + validate.count - 1) / validate.count
                            : 0;
  std::mutex mu;
  std::optional<std::pair<std::size_t, std::string>> first_error;
  std::optional<std::pair<std::uint64_t, std::pair<std::size_t, sim::Scenario>>> largest;
  tbb::task_arena arena(jobs > 0 ? jobs : tbb::info::default_concurrency());
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 16), [&](const auto& r) {
      for (std::size_t j = r.begin(); j != r.end(); ++j) {
        const std::size_t i = validate.index + j * validate.count;
        try {
          const sim::Scenario s = sample_scenario(i);
          const std::uint64_t m = run::case_memory_estimate(s);  // the buffers of one run
          const std::lock_guard<std::mutex> lock(mu);
          if (!largest || m > largest->first) largest.emplace(m, std::make_pair(i, s));
        } catch (const std::exception& e) {
          const std::lock_guard<std::mutex> lock(mu);
          if (!first_error || i < first_error->first) first_error.emplace(i, e.what());
        }
      }
    });
  });
  if (first_error)
    throw InputError(fmt::format("{}: {}", describe_sample(first_error->first), first_error->second));
  if (largest) {  // the runs at once, each with the buffers of the largest sample
    run::RunMemoryPlan mem;
    mem.cases = n * cases_.size();
    mem.record_trace = false;
    mem.jobs = static_cast<std::size_t>(run::thread_count(jobs));
    try {
      run::check_run_memory(largest->second.second, mem);
    } catch (const InputError& e) {
      throw InputError(fmt::format("{}: {}", describe_sample(largest->second.first), e.what()));
    }
  }
}

std::string Sweep::describe_sample(std::size_t i) const {
  const auto v = plan_.values(i);
  std::string s = fmt::format("sample {}", i);
  if (!v.empty()) {
    s += " (";
    for (std::size_t j = 0; j < v.size(); ++j)
      s += fmt::format("{}{}={}", j ? ", " : "", params_[j].key, value_text(v[j]));
    s += ")";
  }
  return s;
}

std::vector<io::Override> Sweep::sample_overrides(std::size_t i) const {
  const std::vector<Value> values = plan_.values(i);
  std::vector<io::Override> ov = sets_;
  for (const auto& g : groups_) ov.push_back(g->render(values));
  return ov;
}

sim::Scenario Sweep::sample_scenario(std::size_t i) const {
  sim::Scenario sc = io::read_scenario(scenario_text_, scenario_source_, sample_overrides(i));
  if (sc.cases.size() != base_.cases.size())
    throw InputError("the swept parameters change the number of cases; sweep case fields instead");
  return resolve_gains_cached(sc);
}

std::size_t Sweep::run_count(const Shard& shard) const {
  const std::size_t n = plan_.size();
  const std::size_t samples = n > shard.index ? (n - shard.index + shard.count - 1) / shard.count : 0;
  return samples * cases_.size();
}

const std::vector<std::string>& metric_columns() {
  static const std::vector<std::string> cols = {
      "saturation", "awc", "allocation", "outcome", "distance_m", "end_time_s", "arrival_time_s",
      "distance_at_arrival_m", "min_clearance_m", "peak_rotor_speed_cmd",
      "peak_rotor_speed_applied", "saturated_percent", "final_goal_distance_m", "control_steps",
      "remark_time_s", "first_remark_s", "online_ever_failed", "first_online_failure_s",
      // The figures that see windup (sim::WindupMetrics; docs/course.md).
      "antiwindup", "convergence_time_s", "tracking_error_m", "saturated_time_s", "rotor_energy_J",
      "vel_integrator_peak_m_s2", "vel_integrator_rms_m_s2", "rate_integrator_peak_rad_s2",
      "rate_integrator_rms_rad_s2"};
  return cols;
}

std::string Sweep::csv_header() const {
  std::vector<std::string> cols = {"sample"};
  for (const ParamSpec& p : params_) cols.push_back(p.key);
  cols.push_back("case");
  for (const auto& c : metric_columns()) cols.push_back(c);
  for (const auto& c : vary_columns_) cols.push_back(c);
  return csv_line(cols);
}

std::string Sweep::csv_row(std::size_t sample, std::size_t case_index,
                           const std::vector<Value>& values, const sim::RunMetrics& m,
                           const sim::Scenario* sc) const {
  const auto opt = [](const std::optional<double>& v) {
    return v ? fmt::format("{}", *v) : std::string();
  };
  const sim::CaseSpec& cs = cases_[case_index];
  std::vector<std::string> f;
  f.reserve(2 + values.size() + metric_columns().size());
  f.push_back(fmt::format("{}", sample));
  for (const Value& v : values) f.push_back(value_text(v));
  f.push_back(cs.name);
  f.push_back(cs.saturation ? "1" : "0");
  f.push_back(cs.awc ? "1" : "0");
  f.push_back(cs.allocation);
  f.push_back(sim::to_string(m.outcome));
  f.push_back(fmt::format("{}", m.distance_m));
  f.push_back(fmt::format("{}", m.end_time_s));
  f.push_back(opt(m.arrival_time_s));
  f.push_back(opt(m.distance_at_arrival_m));
  f.push_back(fmt::format("{}", m.min_clearance_m));
  f.push_back(fmt::format("{}", m.peak_rotor_speed_cmd));
  f.push_back(fmt::format("{}", m.peak_rotor_speed));
  f.push_back(fmt::format("{}", m.saturated_percent));
  f.push_back(fmt::format("{}", m.final_goal_distance_m));
  f.push_back(fmt::format("{}", m.control_steps));
  // The Remark 1/2 regimes and online conditions are the paper controller's (empty otherwise).
  const bool paper = m.paper_controller;
  f.push_back(paper ? fmt::format("{}", m.regimes.any_remark_s) : std::string());
  f.push_back(paper ? opt(m.regimes.first_remark_s) : std::string());
  f.push_back(!paper ? "" : m.regimes.online_ever_failed() ? "1" : "0");
  f.push_back(paper ? opt(m.regimes.first_online_failure_s) : std::string());
  f.push_back(control::antiwindup_name(m.antiwindup.value_or(cs.antiwindup_scheme())));
  const sim::WindupMetrics w = m.windup.value_or(sim::WindupMetrics{});
  f.push_back(opt(w.convergence_time_s));
  f.push_back(fmt::format("{}", w.tracking_error_m));
  f.push_back(fmt::format("{}", w.saturated_time_s));
  f.push_back(fmt::format("{}", w.rotor_energy_J));
  f.push_back(opt(w.vel_integrator_peak));
  f.push_back(opt(w.vel_integrator_rms));
  f.push_back(opt(w.rate_integrator_peak));
  f.push_back(opt(w.rate_integrator_rms));
  for (const std::string& column : vary_columns_) {  // the draws of [course.vary]
    std::optional<double> v;
    if (sc && sc->vary_applied)
      for (const auto& [c, x] : sc->vary_applied->drawn)
        if (c == column) v = x;
    f.push_back(opt(v));
  }
  return csv_line(f);
}

std::string Sweep::base_scenario_toml() const { return io::write_scenario(base_); }

std::string Sweep::journal_id(const Shard& shard) const { return fnv1a64_hex(sweep_toml(shard, {})); }

std::string Sweep::sweep_toml(const Shard& shard, const std::vector<std::string>& rows) const {
  const auto q = [](const std::string& s) { return io::toml_string(s); };
  const auto list = [&](const std::vector<std::string>& v) {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + q(v[i]);
    return s + "]";
  };
  std::vector<std::string> columns = {"sample"};
  for (const ParamSpec& p : params_) columns.push_back(p.key);
  columns.push_back("case");
  for (const auto& c : metric_columns()) columns.push_back(c);
  for (const auto& c : vary_columns_) columns.push_back(c);

  std::string s;
  s += "# awquad sweep definition. Rerun with: awquad sweep --study sweep.toml\n";
  s += "# awquad merge checks that shards share everything but [shard] (docs/scaling.md).\n";
  s += "[study]\n";
  s += fmt::format("name = {}\n", q(def_.name));
  s += fmt::format("description = {}\n", q(def_.description));
  s += fmt::format("scenario = {}  # \"\": the built-in paper scenario\n", q(def_.scenario));
  s += fmt::format("sets = {}\n", list(def_.sets));
  s += fmt::format("params = {}\n", list(def_.params));
  s += fmt::format("cases = {}\n", list(def_.cases));
  s += fmt::format("random = {}\n", def_.random);
  s += fmt::format("seed = {}\n", def_.seed);
  s += "\n[record]\n";
  s += fmt::format("awquad_version = {}\n", q(awquad_version()));
  s += fmt::format("scenario_hash = {}  # FNV-1a 64 of the scenario file text\n",
                   q("fnv1a64:" + fnv1a64_hex(scenario_text_)));
  s += fmt::format("samples = {}\n", plan_.size());
  s += fmt::format("columns = {}\n", list(columns));
  s += "\n[shard]\n";
  s += fmt::format("index = {}\ncount = {}\nrows = {}\n", shard.index, shard.count, rows.size());
  if (shard.count > 1) {  // the checksum awquad merge verifies (merge.hpp)
    std::string csv = csv_header();
    for (const auto& r : rows) csv += r;
    s += fmt::format("results_hash = {}  # of results.csv, checked by awquad merge\n",
                     q(shard_results_hash(csv)));
  }
  return s;
}

// ---- running ----

std::vector<std::string> run_sweep(const Sweep& sweep, const RunSettings& rs) {
  struct Item {
    std::size_t sample, c;
  };
  std::vector<Item> items;
  items.reserve(sweep.run_count(rs.shard));
  for (std::size_t s = rs.shard.index; s < sweep.sample_count(); s += rs.shard.count)
    for (std::size_t c = 0; c < sweep.cases().size(); ++c) items.push_back({s, c});
  std::vector<std::string> rows(items.size());
  std::vector<std::size_t> todo;  // indices into items of the runs still to do
  for (std::size_t k = 0; k < items.size(); ++k) {
    if (rs.journal) {
      const auto it = rs.journal->done().find({items[k].sample, items[k].c});
      if (it != rs.journal->done().end()) {
        rows[k] = it->second;
        continue;
      }
    }
    todo.push_back(k);
  }
  sim::RunOptions opt;
  opt.record_trace = false;
  opt.windup_metrics = true;  // the columns of sim::WindupMetrics
  opt.stop_requested = rs.stop_requested;
  const auto stopped = [&] { return rs.stop_requested && rs.stop_requested->load(); };
  // Each run its own sample's scenario (run::parallel_runs: at most rs.jobs threads).
  run::parallel_runs(rs.jobs, todo.size(), [&](std::size_t j) {
    const std::size_t k = todo[j];
    const Item& it = items[k];
    if (stopped()) throw SweepInterrupted();  // cancels the other tasks too
    try {
      const sim::Scenario sc = sweep.sample_scenario(it.sample);
      const sim::RunResult res = sim::run_case(sc, sc.cases[sweep.case_index(it.c)], opt);
      if (res.metrics.outcome == sim::Outcome::Interrupted) throw SweepInterrupted();
      rows[k] = sweep.csv_row(it.sample, it.c, sweep.sample_values(it.sample), res.metrics, &sc);
      if (rs.journal) rs.journal->append(it.sample, it.c, rows[k]);
    } catch (const SweepInterrupted&) {
      throw;
    } catch (const std::exception& e) {
      throw std::runtime_error(fmt::format("{}, case {}: {}", sweep.describe_sample(it.sample),
                                           sweep.cases()[it.c].name, e.what()));
    }
    if (rs.progress) rs.progress->tick();
  });
  return rows;  // items are in (sample, case) order already
}

}  // namespace awquad::study
