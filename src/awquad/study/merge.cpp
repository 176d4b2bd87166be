#include "awquad/study/merge.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "awquad/actuation/allocator.hpp"
#include "awquad/io/input_file.hpp"
#include "awquad/io/memory_budget.hpp"
#include "awquad/math/assert.hpp"
#include "awquad/math/error.hpp"
#include "awquad/math/user_text.hpp"
#include "awquad/study/table.hpp"

namespace awquad::study {

namespace {

/// A shard's file: a readable regular file of at most max_bytes (io/input_file.hpp).
std::string read_file(const std::string& dir, const char* name,
                      std::uint64_t max_bytes = io::kMaxTextInputBytes) {
  const std::string path = dir + "/" + name;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw InputError(fmt::format("{}: no {} (not a finished awquad sweep directory?)",
                                 user_text(dir), name));
  return io::read_input_file(path, name, max_bytes);
}

struct Shard_ {
  std::string dir;
  std::string sweep_text, definition_text;  // definition_text: sweep.toml up to [shard]
  toml::table root;
  std::size_t index = 0, count = 0, rows = 0;
  std::string csv, scenario;
};

std::int64_t get_int(const Shard_& s, const char* table, const char* key) {
  const auto n = s.root[table][key];
  if (!n.is_integer() || n.as_integer()->get() < 0)
    throw InputError(fmt::format("{}/sweep.toml: {}.{}: expected an integer >= 0", s.dir, table, key));
  return n.as_integer()->get();
}

std::string toml_text(const toml::node* n) {
  if (!n) return "(absent)";
  std::ostringstream ss;
  if (const auto* a = n->as_array()) ss << *a;
  else if (const auto* t = n->as_table()) ss << *t;
  else if (const auto* s = n->as_string()) ss << '"' << s->get() << '"';
  else if (const auto* i = n->as_integer()) ss << i->get();
  else if (const auto* f = n->as_floating_point()) ss << fmt::format("{}", f->get());
  else if (const auto* b = n->as_boolean()) ss << (b->get() ? "true" : "false");
  else ss << "(a value)";
  return ss.str();
}

/// The first key of [study] or [record] whose value differs, ignoring study.scenario (a path:
/// shards may run from different checkouts; record.scenario_hash identifies the content).
std::string first_difference(const toml::table& a, const toml::table& b) {
  for (const char* table : {"study", "record"}) {
    const toml::table* ta = a[table].as_table();
    const toml::table* tb = b[table].as_table();
    if (!ta || !tb) return fmt::format("[{}]", table);
    std::vector<std::string> keys;
    for (const auto& [k, v] : *ta) keys.emplace_back(k.str());
    for (const auto& [k, v] : *tb)
      if (!ta->contains(k.str())) keys.emplace_back(k.str());
    for (const auto& k : keys) {
      if (std::string(table) == "study" && k == "scenario") continue;
      const toml::node* na = ta->get(k);
      const toml::node* nb = tb->get(k);
      if (!na || !nb || na->type() != nb->type() || toml_text(na) != toml_text(nb))
        return fmt::format("{}.{} is {} there and {} here", table, k, toml_text(na), toml_text(nb));
    }
  }
  return {};
}

/// Checks one results.csv field against what awquad sweep writes in its column; returns what
/// is wrong ("" when it is fine).
std::string check_metric_field(const std::string& column, const std::string& v) {
  const auto finite = [&] {
    if (v.empty()) return false;
    double d = 0.0;
    const auto r = std::from_chars(v.data(), v.data() + v.size(), d);
    return r.ec == std::errc() && r.ptr == v.data() + v.size() && std::isfinite(d);
  };
  if (column == "saturation" || column == "awc")
    return v == "0" || v == "1" ? "" : "expected 0 or 1";
  // Empty for a controller other than the paper's (no Remark 1/2 regimes).
  if (column == "online_ever_failed")
    return v.empty() || v == "0" || v == "1" ? "" : "expected 0, 1 or nothing";
  if (column == "antiwindup") {
    for (const auto a : {control::AntiWindup::None, control::AntiWindup::Clamping,
                         control::AntiWindup::BackCalculation, control::AntiWindup::StaticAwc,
                         control::AntiWindup::Mraw})
      if (v == control::antiwindup_name(a)) return "";
    return "expected none, clamping, back_calculation, static_awc or mraw";
  }
  if (column == "allocation") {
    if (actuation::allocator_registry().get(v) != nullptr) return "";
    std::string names;
    for (const std::string& n : actuation::allocator_registry().names()) names += (names.empty() ? "" : ", ") + n;
    return "expected a registered allocator (" + names + ")";
  }
  if (column == "outcome") {
    for (const auto o : {sim::Outcome::Arrived, sim::Outcome::Timeout, sim::Outcome::Collision,
                         sim::Outcome::Diverged, sim::Outcome::Flipped, sim::Outcome::Stalled})
      if (v == sim::to_string(o)) return "";
    return "expected arrived, timeout, collision, diverged, flipped or stalled";
  }
  if (column == "arrival_time_s" || column == "distance_at_arrival_m" ||
      column == "first_remark_s" || column == "first_online_failure_s" ||
      column == "remark_time_s" || column == "convergence_time_s" ||
      column.find("_integrator_") != std::string::npos)
    return v.empty() || finite() ? "" : "expected a finite number or nothing";
  if (column == "control_steps")
    return !v.empty() && std::all_of(v.begin(), v.end(), [](char c) { return c >= '0' && c <= '9'; })
               ? ""
               : "expected a whole number";
  return finite() ? "" : "expected a finite number";
}

/// One shard directory: its sweep.toml parsed and checked for the [study], [record] and
/// [shard] tables of awquad sweep, its scenario.toml.
Shard_ read_shard(const std::string& dir) {
  Shard_ s;
  s.dir = dir;
  s.sweep_text = read_file(dir, "sweep.toml");
  try {
    s.root = toml::parse(s.sweep_text, std::string_view(dir + "/sweep.toml"));
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}/sweep.toml:{}:{}: invalid TOML: {}", dir,
                                 e.source().begin.line, e.source().begin.column, e.description()));
  }
  const auto cut = s.sweep_text.find("\n[shard]\n");
  if (cut == std::string::npos || !s.root["study"].is_table() || !s.root["record"].is_table())
    throw InputError(
        fmt::format("{}/sweep.toml: expected the [study], [record] and [shard] "
                    "tables written by awquad sweep",
                    dir));
  s.definition_text = s.sweep_text.substr(0, cut + 1);
  s.index = static_cast<std::size_t>(get_int(s, "shard", "index"));
  s.count = static_cast<std::size_t>(get_int(s, "shard", "count"));
  s.rows = static_cast<std::size_t>(get_int(s, "shard", "rows"));
  if (s.count == 0 || s.index >= s.count)
    throw InputError(fmt::format("{}/sweep.toml: shard {}/{} is not valid", dir, s.index, s.count));
  s.scenario = read_file(dir, "scenario.toml");
  return s;
}

/// Every shard is of the same sweep as the first, with the same shard count and scenario.
void check_same_sweep(const std::vector<Shard_>& shards) {
  const Shard_& first = shards.front();
  for (const Shard_& s : shards) {
    if (const std::string d = first_difference(first.root, s.root); !d.empty())
      throw InputError(fmt::format("{} is not a shard of the same sweep as {}: {}", s.dir,
                                   first.dir, d));
    if (s.count != first.count)
      throw InputError(fmt::format("shard counts differ: {} is shard {}/{}, {} is shard {}/{}",
                                   first.dir, first.index, first.count, s.dir, s.index, s.count));
    if (s.scenario != first.scenario)
      throw InputError(fmt::format("{}/scenario.toml differs from {}/scenario.toml", s.dir, first.dir));
  }
}

/// The shards by index: each index below the shard count exactly once (given twice or
/// missing ones are refused, a count above the directories given before any allocation).
std::vector<Shard_*> shards_by_index(std::vector<Shard_>& shards) {
  const Shard_& first = shards.front();
  const std::size_t N = first.count;
  // Everything indexed by the shard count is bounded by the directories actually given: a
  // merge needs every shard, so a count above their number is refused before any allocation.
  std::map<std::size_t, const Shard_*> given;
  for (const Shard_& s : shards) {
    if (const auto [it, fresh] = given.emplace(s.index, &s); !fresh)
      throw InputError(
          fmt::format("shard {}/{} is given twice: {} and {}", s.index, N, it->second->dir, s.dir));
  }
  if (N > shards.size()) {
    // The missing indices, listed when there are only a few.
    std::string missing;
    if (N - shards.size() <= 10) {
      missing = " (missing shard(s) ";
      for (std::size_t i = 0, listed = 0; i < N; ++i)
        if (!given.count(i)) missing += fmt::format("{}{}/{}", listed++ == 0 ? "" : ", ", i, N);
      missing += ")";
    }
    throw InputError(
        fmt::format("incomplete shard set: {}/sweep.toml: shard.count = {}: only {} "
                    "shard director{} given; a merge needs all {} shards{}",
                    user_text(first.dir), N, shards.size(),
                    shards.size() == 1 ? "y was" : "ies were", N, missing));
  }
  std::vector<Shard_*> by_index(N, nullptr);
  for (Shard_& s : shards) by_index[s.index] = &s;
  // Distinct indices below N and no more than N shards: each index is given exactly once.
  AWQUAD_ASSERT(shards.size() == N, "merge: a shard index is missing after the checks");
  return by_index;
}

/// The study definition recorded in [study].
StudyDefinition recorded_definition(const toml::table& st) {
  StudyDefinition d;
  const auto strings = [&](const char* key) {
    std::vector<std::string> v;
    if (const toml::array* a = st[key].as_array())
      for (const auto& e : *a)
        if (e.is_string()) v.push_back(e.as_string()->get());
    return v;
  };
  d.name = st["name"].value_or(std::string());
  d.description = st["description"].value_or(std::string());
  d.scenario = st["scenario"].value_or(std::string());
  d.sets = strings("sets");
  d.params = strings("params");
  d.cases = strings("cases");
  d.random = static_cast<std::uint64_t>(st["random"].value_or(std::int64_t{0}));
  d.seed = static_cast<std::uint64_t>(st["seed"].value_or(std::int64_t{0}));
  return d;
}

/// The rows a shard holds: samples index, index + N, ... below `samples`, each with every case.
std::uint64_t expected_rows(const Shard_& s, std::size_t samples, std::size_t N,
                            std::size_t ncases) {
  return (samples > s.index ? (samples - s.index + N - 1) / N : 0) * ncases;
}

/// Each shard's results.csv into s.csv, read only up to a generous size for the rows it must
/// hold, and checked against the checksum written with the shard.
void read_results(const std::vector<Shard_*>& by_index, const StudyDefinition& def,
                  std::size_t samples, std::size_t n_columns) {
  const std::size_t N = by_index.size();
  const std::size_t ncases = def.cases.size();
  // The header, then per row the columns of sweep.toml and their longest plausible text.
  std::size_t longest_case = 0;
  for (const std::string& c : def.cases) longest_case = std::max(longest_case, c.size());
  const std::uint64_t row_bytes = 1024 + 128 * n_columns + longest_case;
  for (Shard_* sp : by_index) {
    Shard_& s = *sp;
    const std::uint64_t expected = expected_rows(s, samples, N, ncases);
    const std::uint64_t max_bytes =
        std::min<std::uint64_t>(io::memory_budget_bytes(), (expected + 1) * row_bytes);
    s.csv = read_file(s.dir, "results.csv", max_bytes);
    // The checksum written with the shard (sweep.toml [shard] results_hash): any edit of
    // results.csv after the sweep is refused.
    const auto hash = s.root["shard"]["results_hash"].value<std::string>();
    if (s.count > 1 && !hash)
      throw InputError(
          fmt::format("{}/sweep.toml: [shard] has no results_hash (written by awquad "
                      "sweep --shard); cannot check results.csv",
                      user_text(s.dir)));
    if (hash && *hash != shard_results_hash(s.csv))
      throw InputError(
          fmt::format("{}/results.csv: its checksum {} differs from results_hash = {} "
                      "in sweep.toml: the file was changed after the sweep",
                      user_text(s.dir), shard_results_hash(s.csv), user_text(*hash)));
  }
}

struct Row {
  std::size_t sample, c;
  std::string text;
};

/// What a merge checks the rows of results.csv against.
struct RowPlan {
  const SamplePlan& plan;
  const std::vector<std::string>& columns;
  const std::map<std::string, std::size_t>& case_order;
  std::string header;
  std::size_t samples, N, ncases, col_case;
};

/// The rows of shard s, each checked: its sample index is the shard's, its parameter values
/// the plan's, its case known, its metrics what awquad sweep writes.
void shard_rows(const Shard_* s, const RowPlan& rp, std::vector<Row>& rows) {
  const SamplePlan& plan = rp.plan;
  const std::vector<std::string>& columns = rp.columns;
  const std::size_t samples = rp.samples, N = rp.N, ncases = rp.ncases, col_case = rp.col_case;
  const auto recs = csv_records(s->csv);
  const std::string where = s->dir + "/results.csv";
  if (recs.empty() || recs[0] + "\n" != rp.header)
    throw InputError(fmt::format("{}: the header does not match the columns of sweep.toml", where));
  const std::size_t expected = expected_rows(*s, samples, N, ncases);
  if (recs.size() - 1 != expected || s->rows != expected)
    throw InputError(
        fmt::format("{}: {} rows (sweep.toml says {}), expected {} for shard {}/{} "
                    "of {} samples x {} cases: an incomplete or damaged shard",
                    where, recs.size() - 1, s->rows, expected, s->index, N, samples, ncases));
  for (std::size_t r = 1; r < recs.size(); ++r) {
    const auto f = split_csv_line(recs[r]);
    std::size_t sample = 0;
    bool ok = f.size() == columns.size() && !f[0].empty() &&
              std::all_of(f[0].begin(), f[0].end(), [](char ch) { return ch >= '0' && ch <= '9'; });
    if (ok) {
      const auto res = std::from_chars(f[0].data(), f[0].data() + f[0].size(), sample);
      if (res.ec != std::errc() || res.ptr != f[0].data() + f[0].size() || sample >= samples)
        throw InputError(
            fmt::format("{}: line {}, column {}: \"{}\": expected a sample index "
                        "below {} (record.samples)",
                        where, r + 1, user_text(columns[0]), user_text(f[0]), samples));
    }
    const auto co = ok ? rp.case_order.find(f[col_case]) : rp.case_order.end();
    if (!ok || co == rp.case_order.end() || sample >= samples || sample % N != s->index)
      throw InputError(
          fmt::format("{}: line {} is not a row of shard {}/{}", where, r + 1, s->index, N));
    const std::vector<Value> values = plan.values(sample);
    for (std::size_t j = 0; j < values.size(); ++j)
      if (f[1 + j] != value_text(values[j]))
        throw InputError(
            fmt::format("{}: line {}, column {}: \"{}\" is not the value of sample "
                        "{} in the plan ({})",
                        where, r + 1, user_text(columns[1 + j]), user_text(f[1 + j]), sample,
                        value_text(values[j])));
    for (std::size_t c = col_case + 1; c < f.size(); ++c)
      if (const std::string why = check_metric_field(columns[c], f[c]); !why.empty())
        throw InputError(fmt::format("{}: line {}, column {}: \"{}\": {}", where, r + 1,
                                     user_text(columns[c]), user_text(f[c]), why));
    rows.push_back({sample, co->second, recs[r] + "\n"});
  }
}

}  // namespace

std::string shard_results_hash(std::string_view results_csv) {
  return "fnv1a64:" + fnv1a64_hex(results_csv);
}

MergedSweep merge_shards(const std::vector<std::string>& dirs) {
  if (dirs.empty()) throw InputError("merge: no shard directories given");
  std::vector<Shard_> shards;
  for (const std::string& dir : dirs) shards.push_back(read_shard(dir));
  // One sweep, one shard count, every shard exactly once.
  check_same_sweep(shards);
  const Shard_& first = shards.front();
  const std::size_t N = first.count;
  const std::vector<Shard_*> by_index = shards_by_index(shards);
  // The definition and the expected rows.
  MergedSweep m;
  m.definition = recorded_definition(*first.root["study"].as_table());
  const std::size_t samples = static_cast<std::size_t>(get_int(first, "record", "samples"));
  const std::size_t ncases = m.definition.cases.size();
  std::vector<std::string> columns;
  if (const toml::array* a = first.root["record"]["columns"].as_array())
    for (const auto& e : *a)
      if (e.is_string()) columns.push_back(e.as_string()->get());
  m.header = csv_line(columns);
  const std::size_t col_case = 1 + m.definition.params.size();
  // The plan: a sample's index determines its parameter values (param.hpp).
  std::vector<ParamSpec> specs;
  for (const std::string& t : m.definition.params) specs.push_back(parse_param(t));
  const SamplePlan plan = m.definition.random > 0
                              ? SamplePlan::random(specs, m.definition.random, m.definition.seed)
                              : SamplePlan::grid(specs);
  // After the metrics, only the drawn values of a course's [course.vary] ("vary.<key>").
  const std::size_t fixed = col_case + 1 + metric_columns().size();
  const bool extra_ok =
      columns.size() >= fixed &&
      std::all_of(columns.begin() + static_cast<std::ptrdiff_t>(fixed), columns.end(),
                  [](const std::string& c) { return c.rfind("vary.", 0) == 0; });
  if (plan.size() != samples || !extra_ok)
    throw InputError(
        fmt::format("{}/sweep.toml: record.samples = {} and record.columns do not "
                    "match the plan of [study] ({} samples)",
                    user_text(first.dir), samples, plan.size()));
  read_results(by_index, m.definition, samples, columns.size());

  std::map<std::string, std::size_t> case_order;
  for (std::size_t c = 0; c < ncases; ++c) case_order[m.definition.cases[c]] = c;
  const RowPlan rp{plan, columns, case_order, m.header, samples, N, ncases, col_case};
  std::vector<Row> rows;
  rows.reserve(samples * ncases);
  for (const Shard_* s : by_index) shard_rows(s, rp, rows);
  std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
    return a.sample != b.sample ? a.sample < b.sample : a.c < b.c;
  });
  for (std::size_t i = 1; i < rows.size(); ++i)
    if (rows[i].sample == rows[i - 1].sample && rows[i].c == rows[i - 1].c)
      throw InputError(fmt::format("sample {} case {} appears twice", rows[i].sample,
                                   m.definition.cases[rows[i].c]));
  for (auto& r : rows) m.rows.push_back(std::move(r.text));
  m.sweep_toml = first.definition_text +
                 fmt::format("[shard]\nindex = 0\ncount = 1\nrows = {}\n", m.rows.size());
  m.scenario_toml = first.scenario;
  return m;
}

}  // namespace awquad::study
