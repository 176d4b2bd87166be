#include "awquad/study/course.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <map>
#include <set>
#include <tuple>

#include "awquad/io/escape.hpp"
#include "awquad/io/outputs.hpp"
#include "awquad/io/scenario_file.hpp"
#include "awquad/math/assert.hpp"
#include "awquad/math/error.hpp"
#include "awquad/math/names.hpp"
#include "awquad/math/random.hpp"
#include "awquad/math/user_text.hpp"
#include "awquad/study/param.hpp"

namespace awquad::study {

namespace {

std::string num(double v) { return toml_literal(Value(v)); }

constexpr const char* kPrimaryNames[] = {"success", "arrival", "convergence", "tracking", "energy"};
constexpr const char* kPrimaryTag = "; primary metric: ";

/// The course_metrics() index of a continuous primary metric.
std::optional<std::size_t> primary_metric_index(PrimaryMetric p) {
  switch (p) {
    case PrimaryMetric::Success:
      return std::nullopt;
    case PrimaryMetric::Arrival:
      return 0;
    case PrimaryMetric::Convergence:
      return 1;
    case PrimaryMetric::Tracking:
      return 2;
    case PrimaryMetric::Energy:
      return 3;
  }
  return std::nullopt;
}

}  // namespace

const char* primary_name(PrimaryMetric p) { return kPrimaryNames[static_cast<int>(p)]; }

PrimaryMetric parse_primary(const std::string& what, const std::string& name) {
  for (int i = 0; i < 5; ++i)
    if (name == kPrimaryNames[i]) return static_cast<PrimaryMetric>(i);
  throw InputError(
      fmt::format("{} = \"{}\": expected success, arrival, convergence, tracking or energy", what,
                  user_text(name)));
}

std::pair<std::uint64_t, std::uint64_t> parse_seed_range(const std::string& text) {
  const auto colon = text.find(':');
  const auto bad = [&] {
    return InputError(
        fmt::format("--seeds = \"{}\": expected A:B, two seeds 0 <= A <= B <= {} "
                    "with at most 1000 seeds (e.g. 1:3)",
                    user_text(text), io::kMaxSeed));
  };
  if (colon == std::string::npos) throw bad();
  const auto parse = [&](const std::string& s) {
    if (s.empty() || s.size() > 20 || s.find_first_not_of("0123456789") != std::string::npos)
      throw bad();
    const unsigned long long v = std::strtoull(s.c_str(), nullptr, 10);
    if (v > io::kMaxSeed) throw bad();
    return static_cast<std::uint64_t>(v);
  };
  const std::uint64_t a = parse(text.substr(0, colon)), b = parse(text.substr(colon + 1));
  if (a > b || b - a >= 1000) throw bad();
  return {a, b};
}

// ---- the sweep of a course ----

StudyDefinition course_definition(const CourseOptions& o) {
  if (o.count < 1) throw InputError("--count = 0: expected at least one layout");
  if (o.count > kMaxValuesPerParam)
    throw InputError(
        fmt::format("--count = {}: expected at most {} layouts", o.count, kMaxValuesPerParam));
  if (o.seeds && (o.seeds->first > o.seeds->second || o.seeds->second - o.seeds->first >= 1000))
    throw InputError("--seeds: expected A:B with A <= B and at most 1000 seeds");
  StudyDefinition d;
  d.scenario = o.scenario;
  std::vector<std::string> sets;
  if (!o.keep_obstacles) sets.push_back("obstacles=[]");
  sets.push_back("course.enabled=true");
  sets.push_back("course.family=" + io::toml_string(o.family));
  if (!o.seeds) sets.push_back(fmt::format("course.seed={}", o.seed));
  if (o.density_per_m2) sets.push_back("course.density=" + num(*o.density_per_m2));
  if (o.gap_m) sets.push_back("course.gap=" + num(*o.gap_m));
  sets.push_back("simulation.stop_at_arrival=true");
  sets.push_back(std::string("stall.enabled=") + (o.stall ? "true" : "false"));
  if (o.stall_window_s) sets.push_back("stall.window=" + num(*o.stall_window_s));
  if (o.stall_min_progress_m) sets.push_back("stall.min_progress=" + num(*o.stall_min_progress_m));
  if (o.stall_roam_radius_m) sets.push_back("stall.roam_radius=" + num(*o.stall_roam_radius_m));
  if (o.trials) {
    if (*o.trials < 1 || *o.trials > 10000)
      throw InputError(
          fmt::format("--trials = {}: expected 1 .. 10000 trials per layout", *o.trials));
    sets.push_back(fmt::format("course.vary.trials={}", *o.trials));
  }
  sets.push_back(std::string("ground.enabled=") + (o.ground ? "true" : "false"));
  // The scenario as the runs see it (without a ground, then with the user's overrides): the
  // floor of the course's band (docs/course.md) and the trials of [course.vary]. Read only when
  // needed.
  std::optional<sim::Scenario> seen;
  const auto scenario = [&]() -> const sim::Scenario& {
    if (!seen) {
      std::vector<io::Override> ov;
      for (const auto& s : sets)
        if (s.rfind("ground.", 0) != 0) ov.push_back(io::parse_override(s));
      for (const auto& s : o.sets) ov.push_back(io::parse_override(s));
      seen = o.scenario.empty() ? io::paper_scenario(ov) : io::load_scenario(o.scenario, ov);
    }
    return *seen;
  };
  if (o.ground) {
    double z = 0.0;
    if (o.ground_z_m) {
      z = *o.ground_z_m;
    } else {
      const sim::Scenario& sc = scenario();
      z = std::max(sc.start_W.z(), sc.goal_W.z()) + sc.course.config.band_margin_m;
    }
    sets.push_back("ground.z=" + num(z));
  }
  const int trials = o.trials ? *o.trials : scenario().course_vary.trials;
  sets.insert(sets.end(), o.sets.begin(), o.sets.end());
  d.sets = std::move(sets);
  d.params = {fmt::format("course.layout=0:1:{}", o.count - 1)};
  if (trials > 1) d.params.push_back(fmt::format("course.trial=0:1:{}", trials - 1));
  if (o.seeds)
    d.params.insert(d.params.begin(),
                    fmt::format("course.seed={}:1:{}", o.seeds->first, o.seeds->second));
  d.cases = o.cases;
  if (const std::string bad = name_problem(o.family); bad.empty()) {
    d.name = "course_" + o.family;
  } else {
    d.name = "course";  // the reader names the bad family when the sweep is validated
  }
  const std::string seeds = o.seeds ? fmt::format("seeds {}-{}", o.seeds->first, o.seeds->second)
                                    : fmt::format("seed {}", o.seed);
  d.description = fmt::format("awquad course: {} layout(s) of family {}, {}{}{}", o.count,
                              user_text(o.family), seeds, kPrimaryTag, primary_name(o.primary));
  return d;
}

PrimaryMetric course_primary(const StudyDefinition& def) {
  const auto at = def.description.rfind(kPrimaryTag);
  if (at == std::string::npos) return PrimaryMetric::Success;
  const std::string name = def.description.substr(at + std::string_view(kPrimaryTag).size());
  for (int i = 0; i < 5; ++i)
    if (name == kPrimaryNames[i]) return static_cast<PrimaryMetric>(i);
  return PrimaryMetric::Success;
}

bool is_course(const StudyDefinition& def) {
  if (def.random > 0 || def.params.empty() || def.params.size() > 3) return false;
  try {
    std::vector<std::string> keys;
    for (const std::string& p : def.params) keys.push_back(parse_param(p).key);
    std::size_t i = 0;
    if (keys[i] == "course.seed") ++i;
    if (i >= keys.size() || keys[i] != "course.layout") return false;
    ++i;
    if (i < keys.size() && keys[i] == "course.trial") ++i;
    return i == keys.size();
  } catch (const InputError&) {
    return false;
  }
}

// ---- statistics ----

Interval wilson_interval(std::size_t k, std::size_t n, double z) {
  AWQUAD_ASSERT(n > 0 && k <= n, "wilson_interval: 0 <= k <= n, n > 0");
  const double nn = static_cast<double>(n);
  const double p = static_cast<double>(k) / nn;
  const double z2 = z * z;
  const double denom = 1.0 + z2 / nn;
  const double centre = (p + z2 / (2.0 * nn)) / denom;
  const double half = z * std::sqrt(p * (1.0 - p) / nn + z2 / (4.0 * nn * nn)) / denom;
  // At k = 0 and k = n the bound is exactly 0 and 1 (centre and half cancel up to rounding).
  return {k == 0 ? 0.0 : std::max(0.0, centre - half), k == n ? 1.0 : std::min(1.0, centre + half)};
}

Interval paired_difference_interval(std::size_t both, std::size_t a_only, std::size_t b_only,
                                    std::size_t neither, double z) {
  const std::size_t n = both + a_only + b_only + neither;
  AWQUAD_ASSERT(n > 0, "paired_difference_interval: n > 0");
  const double nn = static_cast<double>(n);
  const double pa = static_cast<double>(both + a_only) / nn;
  const double pb = static_cast<double>(both + b_only) / nn;
  const Interval A = wilson_interval(both + a_only, n, z);
  const Interval B = wilson_interval(both + b_only, n, z);
  const double e = static_cast<double>(both + a_only), f = static_cast<double>(b_only + neither);
  const double g = static_cast<double>(both + b_only), h = static_cast<double>(a_only + neither);
  const double margins = e * f * g * h;
  const double phi =
      margins > 0.0 ? (static_cast<double>(both) * static_cast<double>(neither) -
                       static_cast<double>(a_only) * static_cast<double>(b_only)) /
                          std::sqrt(margins)
                    : 0.0;
  const double d = pa - pb;
  const double dl_a = pa - A.lo, du_a = A.hi - pa, dl_b = pb - B.lo, du_b = B.hi - pb;
  const double lo = d - std::sqrt(std::max(0.0, dl_a * dl_a - 2.0 * phi * dl_a * du_b + du_b * du_b));
  const double hi = d + std::sqrt(std::max(0.0, du_a * du_a - 2.0 * phi * du_a * dl_b + dl_b * dl_b));
  return {std::max(-1.0, lo), std::min(1.0, hi)};
}

const std::vector<std::string>& course_outcomes() {
  static const std::vector<std::string> o = {"arrived", "collision", "stalled",
                                             "flipped", "diverged",  "timeout"};
  return o;
}

const std::vector<CourseMetric>& course_metrics() {
  static const std::vector<CourseMetric> m = {
      {"arrival", "arrival_time_s", "arrival time", "s"},
      {"convergence", "convergence_time_s", "convergence time", "s"},
      {"tracking", "tracking_error_m", "tracking-error integral", "m"},
      {"energy", "rotor_energy_J", "rotor energy", "J"},
      {"saturated_time", "saturated_time_s", "time saturated", "s"}};
  return m;
}

double CaseSummary::rate(std::size_t outcome) const {
  return runs ? static_cast<double>(outcome_counts[outcome]) / static_cast<double>(runs) : 0.0;
}

// ---- the summary of results.csv ----

namespace {

/// One run of results.csv, as the summary needs it.
struct Row {
  std::string seed, layout, trial, case_name;  // trial: "" without a course.trial column
  std::size_t outcome = 0;
  double distance = 0.0, time = 0.0, saturated = 0.0;  // distance and time: arrivals only
  std::vector<std::optional<double>> metric;           // per course_metrics()
  std::string saturation, awc, antiwindup;             // "" when the column is absent
};

/// The continuous metrics compared per pair: arrival, convergence, and a continuous primary.
std::vector<std::size_t> compared_metrics(PrimaryMetric primary) {
  std::vector<std::size_t> m = {0, 1};
  if (const auto p = primary_metric_index(primary); p && *p > 1) m.push_back(*p);
  return m;
}

CourseSummary summarize_rows(const std::vector<Row>& rows, PrimaryMetric primary) {
  const std::size_t nm = course_metrics().size();
  struct Acc {
    CaseSummary s;
    std::vector<double> dist, time;
    std::vector<std::vector<double>> metric;
    double sat_sum = 0.0;
    std::string saturation, awc, antiwindup;
    std::map<std::string, const Row*> by_layout;  ///< key: seed/layout
  };
  std::vector<Acc> acc;
  std::set<std::string> layouts;
  for (const Row& r : rows) {
    auto it =
        std::find_if(acc.begin(), acc.end(), [&](const Acc& a) { return a.s.name == r.case_name; });
    if (it == acc.end()) {
      acc.emplace_back();
      acc.back().s.name = r.case_name;
      acc.back().s.outcome_counts.assign(course_outcomes().size(), 0);
      acc.back().metric.resize(nm);
      acc.back().saturation = r.saturation;
      acc.back().awc = r.awc;
      acc.back().antiwindup = r.antiwindup;
      it = acc.end() - 1;
    }
    const std::string key = r.seed + "/" + r.layout + "/" + r.trial;  // the pairing unit
    layouts.insert(key);
    it->by_layout[key] = &r;
    CaseSummary& s = it->s;
    ++s.runs;
    ++s.outcome_counts[r.outcome];
    if (r.outcome == 0) {
      ++s.successes;
      it->dist.push_back(r.distance);
      it->time.push_back(r.time);
      for (std::size_t m = 0; m < nm; ++m)
        if (r.metric[m]) it->metric[m].push_back(*r.metric[m]);
    }
    it->sat_sum += r.saturated;
  }

  CourseSummary out;
  out.primary = primary;
  out.layouts = layouts.size();
  for (const Acc& a : acc) {
    if (!out.reference && a.saturation == "0") out.reference = a.s.name;
    const bool no_aw = a.antiwindup.empty() ? a.awc == "0" : a.antiwindup == "none";
    if (!out.none && a.saturation == "1" && no_aw) out.none = a.s.name;
  }
  const Acc* ref = nullptr;
  for (const Acc& a : acc)
    if (out.reference && a.s.name == *out.reference) ref = &a;
  for (const Acc& a : acc) {
    CaseSummary s = a.s;
    s.success_ci = wilson_interval(s.successes, s.runs);
    s.median_distance_m = median(a.dist);
    s.median_time_s = median(a.time);
    s.mean_saturated_percent = a.sat_sum / static_cast<double>(s.runs);
    for (std::size_t m = 0; m < nm; ++m) s.median_metric.push_back(median(a.metric[m]));
    if (ref) {
      std::size_t n = 0, k = 0;
      for (const auto& [key, r] : ref->by_layout) {
        if (r->outcome != 0) continue;
        const auto jt = a.by_layout.find(key);
        if (jt == a.by_layout.end()) continue;
        ++n;
        if (jt->second->outcome == 0) ++k;
      }
      s.retained = k;
      s.reference_successes = n;
      s.retention_ci = stats::clopper_pearson(k, n);
    }
    out.cases.push_back(std::move(s));
  }

  // The comparisons: each case against the reference and against none, else every pair.
  std::vector<std::tuple<std::size_t, std::size_t, std::string>> plan;
  const auto index_of = [&](const std::optional<std::string>& name) -> std::optional<std::size_t> {
    if (!name) return std::nullopt;
    for (std::size_t i = 0; i < acc.size(); ++i)
      if (acc[i].s.name == *name) return i;
    return std::nullopt;
  };
  const auto iref = index_of(out.reference), inone = index_of(out.none);
  if (iref || inone) {
    if (iref)
      for (std::size_t i = 0; i < acc.size(); ++i)
        if (i != *iref) plan.emplace_back(i, *iref, "reference");
    if (inone)
      for (std::size_t i = 0; i < acc.size(); ++i)
        if (i != *inone && (!iref || i != *iref)) plan.emplace_back(i, *inone, "none");
  } else {
    for (std::size_t i = 0; i < acc.size(); ++i)
      for (std::size_t j = i + 1; j < acc.size(); ++j) plan.emplace_back(i, j, "");
  }
  const std::vector<std::size_t> metrics = compared_metrics(primary);
  for (std::size_t q = 0; q < plan.size(); ++q) {
    const auto& [i, j, against] = plan[q];
    PairedComparison p;
    p.a = acc[i].s.name;
    p.b = acc[j].s.name;
    p.against = against;
    std::vector<std::vector<double>> diffs(metrics.size());
    for (const auto& [key, ra] : acc[i].by_layout) {
      const auto jt = acc[j].by_layout.find(key);
      if (jt == acc[j].by_layout.end()) continue;
      const Row* rb = jt->second;
      const bool sa = ra->outcome == 0, sb = rb->outcome == 0;
      ++p.layouts;
      if (sa && sb)
        ++p.both;
      else if (sa)
        ++p.a_only;
      else if (sb)
        ++p.b_only;
      else
        ++p.neither;
      if (sa && sb)
        for (std::size_t m = 0; m < metrics.size(); ++m)
          if (ra->metric[metrics[m]] && rb->metric[metrics[m]])
            diffs[m].push_back(*ra->metric[metrics[m]] - *rb->metric[metrics[m]]);
    }
    if (p.layouts > 0)
      p.difference = (static_cast<double>(p.a_only) - static_cast<double>(p.b_only)) /
                     static_cast<double>(p.layouts);
    p.ci = stats::paired_difference_exact(p.a_only, p.b_only, p.layouts);
    p.discordance_ci = stats::clopper_pearson(p.a_only + p.b_only, p.layouts);
    p.mcnemar_p = mcnemar_exact_p(p.a_only, p.b_only);
    for (std::size_t m = 0; m < metrics.size(); ++m) {
      MetricComparison c;
      c.metric = metrics[m];
      c.pairs = diffs[m].size();
      c.median_difference = median(diffs[m]);
      c.ci = stats::bootstrap_median_ci(diffs[m], item_seed(kBootstrapSeed, q * 8 + metrics[m]),
                                        kBootstrapResamples);
      c.wilcoxon = stats::wilcoxon_signed_rank(diffs[m]);
      p.metrics.push_back(c);
    }
    out.pairs.push_back(std::move(p));
  }
  // Holm over the comparisons of each table: the success table, and each metric's.
  std::vector<double> ps;
  for (const PairedComparison& p : out.pairs) ps.push_back(p.mcnemar_p);
  const std::vector<double> adj = stats::holm_adjust(ps);
  for (std::size_t q = 0; q < out.pairs.size(); ++q) out.pairs[q].mcnemar_p_holm = adj[q];
  for (std::size_t m = 0; m < metrics.size(); ++m) {
    std::vector<double> pm;
    for (const PairedComparison& p : out.pairs) pm.push_back(p.metrics[m].wilcoxon.p);
    const std::vector<double> am = stats::holm_adjust(pm);
    for (std::size_t q = 0; q < out.pairs.size(); ++q) out.pairs[q].metrics[m].p_holm = am[q];
  }
  return out;
}

}  // namespace

CourseSummary summarize_course(std::string_view csv, PrimaryMetric primary) {
  const std::vector<std::string> records = io::csv_records(csv);
  if (records.empty()) throw InputError("results.csv: empty; expected a header line");
  const std::vector<std::string> header = io::split_csv_line(records[0]);
  const auto find = [&](const char* name) -> std::optional<std::size_t> {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    return std::nullopt;
  };
  const auto column = [&](std::initializer_list<const char*> names) -> std::size_t {
    for (const char* name : names)
      if (const auto i = find(name)) return *i;
    throw InputError(fmt::format("results.csv: no column \"{}\"; expected the columns of a "
                                 "course's results.csv (docs/course.md)",
                                 *names.begin()));
  };
  const std::size_t c_layout = column({"course.layout", "sample"}), c_case = column({"case"}),
                    c_outcome = column({"outcome"}), c_time = column({"arrival_time_s"}),
                    c_dist = column({"distance_at_arrival_m"}),
                    c_sat = column({"saturated_percent"});
  const std::optional<std::size_t> c_seed = find("course.seed"), c_trial = find("course.trial"),
                                   c_saturation = find("saturation"), c_awc = find("awc"),
                                   c_aw = find("antiwindup");
  std::vector<std::optional<std::size_t>> c_metric;
  for (const CourseMetric& m : course_metrics()) c_metric.push_back(find(m.column));

  std::vector<Row> rows;
  std::set<std::pair<std::string, std::string>> seen;  // (seed/layout, case)
  for (std::size_t r = 1; r < records.size(); ++r) {
    if (records[r].empty()) continue;
    const std::vector<std::string> f = io::split_csv_line(records[r]);
    if (f.size() != header.size())
      throw InputError(fmt::format("results.csv: line {}: {} field(s), expected {}", r + 1,
                                   f.size(), header.size()));
    const auto bad = [&](std::size_t col, const char* what) {
      return InputError(fmt::format("results.csv: line {}, column {}: \"{}\": expected {}", r + 1,
                                    user_text(header[col]), user_text(f[col]), what));
    };
    const auto number = [&](std::size_t col) {
      char* end = nullptr;
      const double v = std::strtod(f[col].c_str(), &end);
      if (f[col].empty() || end != f[col].c_str() + f[col].size() || !std::isfinite(v))
        throw bad(col, "a finite number");
      return v;
    };
    Row row;
    row.seed = c_seed ? f[*c_seed] : std::string();
    row.layout = f[c_layout];
    row.trial = c_trial ? f[*c_trial] : std::string();
    row.case_name = f[c_case];
    const auto& outs = course_outcomes();
    const auto o = std::find(outs.begin(), outs.end(), f[c_outcome]);
    if (o == outs.end()) throw bad(c_outcome, "arrived, collision, stalled, flipped, diverged or timeout");
    row.outcome = static_cast<std::size_t>(o - outs.begin());
    if (!seen.insert({row.seed + "/" + row.layout + "/" + row.trial, row.case_name}).second)
      throw InputError(
          fmt::format("results.csv: line {}: layout {}{} of case {} is given twice", r + 1,
                      user_text(row.seed.empty() ? row.layout : row.seed + "/" + row.layout),
                      row.trial.empty() ? std::string() : " trial " + user_text(row.trial),
                      user_text(row.case_name)));
    if (row.outcome == 0) {
      row.distance = number(c_dist);
      row.time = number(c_time);
    }
    row.saturated = number(c_sat);
    for (const auto& c : c_metric) {
      if (c && !f[*c].empty())
        row.metric.push_back(number(*c));
      else
        row.metric.push_back(std::nullopt);
    }
    if (c_saturation) row.saturation = f[*c_saturation];
    if (c_awc) row.awc = f[*c_awc];
    if (c_aw) row.antiwindup = f[*c_aw];
    rows.push_back(std::move(row));
  }

  CourseSummary out = summarize_rows(rows, primary);
  out.trials = c_trial.has_value();
  std::vector<std::string> seeds;
  for (const Row& r : rows)
    if (std::find(seeds.begin(), seeds.end(), r.seed) == seeds.end()) seeds.push_back(r.seed);
  if (seeds.size() > 1) {
    std::sort(seeds.begin(), seeds.end(), [](const std::string& a, const std::string& b) {
      return a.size() != b.size() ? a.size() < b.size() : a < b;  // numeric order of digits
    });
    for (const std::string& seed : seeds) {
      std::vector<Row> part;
      for (const Row& r : rows)
        if (r.seed == seed) part.push_back(r);
      out.per_seed.emplace_back(seed, summarize_rows(part, primary));
    }
  }
  return out;
}

// ---- the tables ----

namespace {

std::string pct(double v) { return fmt::format("{:.1f}", 100.0 * v); }
std::string spct(double v) { return fmt::format("{:+.1f}", 100.0 * v); }
std::string opt2(const std::optional<double>& v) { return v ? fmt::format("{:.2f}", *v) : "–"; }
std::string sopt2(const std::optional<double>& v) { return v ? fmt::format("{:+.2f}", *v) : "–"; }
std::string raw(double v) { return fmt::format("{}", v); }
std::string raw_opt(const std::optional<double>& v) { return v ? raw(*v) : std::string(); }
std::string json_opt(const std::optional<double>& v) { return v ? raw(*v) : std::string("null"); }
std::string pvalue(double p) { return p < 1e-4 ? fmt::format("{:.1e}", p) : fmt::format("{:.4f}", p); }

std::string metric_heading(const CourseMetric& m) {
  return fmt::format("{} [{}]", m.label, m.unit);
}

/// The cell of a comparison's primary metric: the effect, its interval and the Holm p.
std::string primary_cell(const PairedComparison& p, PrimaryMetric primary) {
  const auto mi = primary_metric_index(primary);
  if (!mi)
    return fmt::format("{} [{}, {}]; p {}", spct(p.difference), spct(p.ci.lo), spct(p.ci.hi),
                       pvalue(p.mcnemar_p_holm));
  for (const MetricComparison& c : p.metrics)
    if (c.metric == *mi) {
      if (!c.median_difference) return "– (no layout where both arrive)";
      return fmt::format("{} [{}, {}] (n {}); p {}", sopt2(c.median_difference), sopt2(c.ci->lo),
                         sopt2(c.ci->hi), c.pairs, pvalue(c.p_holm));
    }
  return "–";
}

std::string comparison_json(const PairedComparison& p,
                            const std::function<std::string(std::string_view)>& q) {
  std::string j = fmt::format(
      "{{\"a\": {}, \"b\": {}, \"against\": {}, \"layouts\": {}, \"both\": {}, \"a_only\": {}, "
      "\"b_only\": {}, \"neither\": {}, \"difference\": {}, \"ci\": [{}, {}], "
      "\"discordance_ci\": [{}, {}], \"mcnemar_p\": {}, \"mcnemar_p_holm\": {}, \"metrics\": [",
      q(p.a), q(p.b), q(p.against), p.layouts, p.both, p.a_only, p.b_only, p.neither,
      raw(p.difference), raw(p.ci.lo), raw(p.ci.hi), raw(p.discordance_ci.lo),
      raw(p.discordance_ci.hi), raw(p.mcnemar_p), raw(p.mcnemar_p_holm));
  for (std::size_t m = 0; m < p.metrics.size(); ++m) {
    const MetricComparison& c = p.metrics[m];
    j += fmt::format(
        "{}{{\"metric\": {}, \"pairs\": {}, \"median_difference\": {}, \"ci\": {}, "
        "\"wilcoxon_w_plus\": {}, \"wilcoxon_n\": {}, \"wilcoxon_exact\": {}, "
        "\"wilcoxon_p\": {}, \"p_holm\": {}}}",
        m ? ", " : "", q(course_metrics()[c.metric].key), c.pairs, json_opt(c.median_difference),
        c.ci ? fmt::format("[{}, {}]", raw(c.ci->lo), raw(c.ci->hi)) : "null",
        raw(c.wilcoxon.w_plus), c.wilcoxon.n, c.wilcoxon.exact ? "true" : "false",
        raw(c.wilcoxon.p), raw(c.p_holm));
  }
  return j + "]}";
}

std::string cases_and_pairs_json(const CourseSummary& s, const std::string& indent) {
  const auto q = [](std::string_view t) { return io::json_string(t); };
  std::string j;
  j += fmt::format("{}\"layouts\": {},\n{}\"reference\": {},\n{}\"none\": {},\n{}\"cases\": [",
                   indent, s.layouts, indent, s.reference ? q(*s.reference) : "null", indent,
                   s.none ? q(*s.none) : "null", indent);
  for (std::size_t i = 0; i < s.cases.size(); ++i) {
    const CaseSummary& c = s.cases[i];
    j += i ? ",\n" : "\n";
    j += fmt::format(
        "{}  {{\"name\": {}, \"runs\": {}, \"successes\": {}, \"success_rate\": {}, "
        "\"success_ci\": [{}, {}], \"outcomes\": {{",
        indent, q(c.name), c.runs, c.successes, raw(c.rate(0)), raw(c.success_ci.lo),
        raw(c.success_ci.hi));
    for (std::size_t o = 0; o < course_outcomes().size(); ++o)
      j += fmt::format("{}{}: {}", o ? ", " : "", q(course_outcomes()[o]), c.outcome_counts[o]);
    j += "}, \"rates\": {";
    for (std::size_t o = 0; o < course_outcomes().size(); ++o)
      j += fmt::format("{}{}: {}", o ? ", " : "", q(course_outcomes()[o]), raw(c.rate(o)));
    j += fmt::format(
        "}}, \"median_distance_m\": {}, \"median_time_s\": {}, "
        "\"mean_saturated_percent\": {}, \"medians\": {{",
        json_opt(c.median_distance_m), json_opt(c.median_time_s), raw(c.mean_saturated_percent));
    for (std::size_t m = 0; m < course_metrics().size(); ++m)
      j += fmt::format("{}{}: {}", m ? ", " : "", q(course_metrics()[m].column),
                       json_opt(c.median_metric[m]));
    j += "}, \"retention\": ";
    j += c.retained
             ? fmt::format("{{\"retained\": {}, \"of\": {}, \"ci\": [{}, {}]}}", *c.retained,
                           *c.reference_successes, raw(c.retention_ci->lo), raw(c.retention_ci->hi))
             : "null";
    j += "}";
  }
  j += "\n" + indent + "],\n" + indent + "\"pairs\": [";
  for (std::size_t i = 0; i < s.pairs.size(); ++i) {
    j += i ? ",\n" : "\n";
    j += indent + "  " + comparison_json(s.pairs[i], q);
  }
  j += "\n" + indent + "]";
  return j;
}

}  // namespace

std::string course_table_md(const CourseSummary& s, const StudyDefinition& def) {
  const auto cell = [](std::string_view t) { return io::markdown_cell(t); };
  std::string m = "# Course benchmark: " + cell(def.name) + "\n\n";
  if (!def.description.empty()) m += cell(def.description) + "\n\n";
  const auto mi = primary_metric_index(s.primary);
  m += fmt::format(
      "**Primary metric (declared before the run): {}{}.** The other figures are "
      "secondary.\n\n",
      primary_name(s.primary),
      mi ? fmt::format(" ({}, the median paired difference on the layouts both cases "
                       "arrive)",
                       course_metrics()[*mi].label)
         : std::string(" (the paired difference of success rates)"));
  m += fmt::format(
      "{} {} x {} case(s){}. Success: the run arrived (within the arrival radius, no "
      "fault). Rates are shares of the runs of the case; the 95 % interval of the success rate "
      "is Wilson's; retention is the share of the layouts the reference solves that the case "
      "solves too; distance, time and the other metrics are medians over the arrivals; "
      "saturated is the mean share of control steps with a rotor clipped (docs/course.md).\n\n",
      s.layouts,
      s.trials ? "(layout, trial) pair(s) (each trial of a layout a vehicle of [course.vary]; "
                 "the comparisons pair the cases on each)"
               : "layout(s)",
      s.cases.size(),
      s.per_seed.empty() ? "" : fmt::format(", {} seeds pooled", s.per_seed.size()));
  if (s.reference)
    m += "Reference: " + cell(*s.reference) + " (the first case without saturation). ";
  if (s.none) m += "None: " + cell(*s.none) + " (the first saturated case without anti-windup). ";
  if (s.reference || s.none) m += "\n\n";
  m += "| case | runs | success [%] | 95 % CI [%] | collision [%] | stalled [%] | flipped [%] | "
       "diverged [%] | timeout [%] | retention [%] | median distance [m] | median time [s] |";
  for (std::size_t k = 1; k < course_metrics().size(); ++k)
    m += " median " + metric_heading(course_metrics()[k]) + " |";
  m += " saturated [%] |\n|---|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|";
  for (std::size_t k = 1; k < course_metrics().size(); ++k) m += "---:|";
  m += "---:|\n";
  for (const CaseSummary& c : s.cases) {
    const std::string retention =
        c.retained && *c.reference_successes > 0
            ? fmt::format("{} ({}/{})",
                          pct(static_cast<double>(*c.retained) /
                              static_cast<double>(*c.reference_successes)),
                          *c.retained, *c.reference_successes)
            : "–";
    m += fmt::format("| {} | {} | {} | [{}, {}] | {} | {} | {} | {} | {} | {} | {} | {} |",
                     cell(c.name), c.runs, pct(c.rate(0)), pct(c.success_ci.lo),
                     pct(c.success_ci.hi), pct(c.rate(1)), pct(c.rate(2)), pct(c.rate(3)),
                     pct(c.rate(4)), pct(c.rate(5)), retention, opt2(c.median_distance_m),
                     opt2(c.median_time_s));
    for (std::size_t k = 1; k < course_metrics().size(); ++k)
      m += " " + opt2(c.median_metric[k]) + " |";
    m += fmt::format(" {:.1f} |\n", c.mean_saturated_percent);
  }
  if (!s.pairs.empty()) {
    m += fmt::format(
        "\n## Paired comparisons of success (the same layouts)\n\n"
        "Counts of layouts where both cases succeed, only A, only B, neither; the difference of "
        "the success rates A − B with an exact 95 % interval (Clopper-Pearson intervals of the "
        "A-only and B-only shares at 97.5 % each, Bonferroni-combined: coverage at least 95 %, "
        "and never a point when no layout is discordant); the share of discordant layouts with "
        "its Clopper-Pearson 95 % interval; McNemar's exact two-sided p-value on the discordant "
        "layouts, and the same Holm-adjusted over the {} comparisons of this table.\n\n",
        s.pairs.size());
    m += "| A | against | B | layouts | both | A only | B only | neither | A − B [%] | exact 95 % "
         "CI "
         "[%] | discordant [%] (95 % CI) | McNemar p | Holm p |\n";
    m += "|---|---|---|---:|---:|---:|---:|---:|---:|---|---|---:|---:|\n";
    for (const PairedComparison& p : s.pairs)
      m += fmt::format(
          "| {} | {} | {} | {} | {} | {} | {} | {} | {} | [{}, {}] | {} [{}, {}] | {} | {} |\n",
          cell(p.a), p.against.empty() ? "–" : p.against, cell(p.b), p.layouts, p.both, p.a_only,
          p.b_only, p.neither, spct(p.difference), spct(p.ci.lo), spct(p.ci.hi),
          pct(p.layouts ? static_cast<double>(p.a_only + p.b_only) / static_cast<double>(p.layouts)
                        : 0.0),
          pct(p.discordance_ci.lo), pct(p.discordance_ci.hi), pvalue(p.mcnemar_p),
          pvalue(p.mcnemar_p_holm));
    for (std::size_t k = 0; k < s.pairs[0].metrics.size(); ++k) {
      const CourseMetric& cm = course_metrics()[s.pairs[0].metrics[k].metric];
      m += fmt::format(
          "\n## Paired {} (the layouts where both arrive)\n\n"
          "Per layout d = A − B [{}]; the median of d with its percentile-bootstrap 95 % interval "
          "({} resamples, seeded: the same numbers on every run); Wilcoxon's signed-rank p-value "
          "(exact up to {} non-zero differences, else normal), and the same Holm-adjusted over the "
          "{} comparisons of this table.\n\n",
          cm.label, cm.unit, kBootstrapResamples, stats::kWilcoxonExactMax, s.pairs.size());
      m += fmt::format(
          "| A | against | B | layouts | median A − B [{}] | bootstrap 95 % CI [{}] | "
          "Wilcoxon p | Holm p |\n",
          cm.unit, cm.unit);
      m += "|---|---|---|---:|---:|---|---:|---:|\n";
      for (const PairedComparison& p : s.pairs) {
        const MetricComparison& c = p.metrics[k];
        m += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} |\n", cell(p.a),
                         p.against.empty() ? "–" : p.against, cell(p.b), c.pairs,
                         sopt2(c.median_difference),
                         c.ci ? fmt::format("[{}, {}]", sopt2(c.ci->lo), sopt2(c.ci->hi)) : "–",
                         c.pairs ? pvalue(c.wilcoxon.p) : "–", c.pairs ? pvalue(c.p_holm) : "–");
      }
    }
  }
  if (!s.per_seed.empty() && !s.pairs.empty()) {
    m += fmt::format(
        "\n## Replication: the primary metric ({}) per seed and pooled\n\n"
        "Each seed is a course of its own (its own layouts); each cell is the comparison's "
        "effect with its 95 % interval and its Holm-adjusted p-value within that seed's table "
        "(pooled: over every layout of every seed). A finding replicates when it has the same "
        "sign, and a small p, on every seed.\n\n",
        primary_name(s.primary));
    m += "| A | against | B |";
    std::string rule = "|---|---|---|";
    for (const auto& [seed, sub] : s.per_seed) {
      m += " seed " + cell(seed) + " |";
      rule += "---|";
    }
    m += " pooled |\n" + rule + "---|\n";
    for (std::size_t q = 0; q < s.pairs.size(); ++q) {
      const PairedComparison& p = s.pairs[q];
      m += fmt::format("| {} | {} | {} |", cell(p.a), p.against.empty() ? "–" : p.against,
                       cell(p.b));
      for (const auto& [seed, sub] : s.per_seed) {
        const auto it =
            std::find_if(sub.pairs.begin(), sub.pairs.end(),
                         [&](const PairedComparison& x) { return x.a == p.a && x.b == p.b; });
        m += " " + (it == sub.pairs.end() ? std::string("–") : primary_cell(*it, s.primary)) + " |";
      }
      m += " " + primary_cell(p, s.primary) + " |\n";
    }
  }
  return m;
}

std::string course_table_csv(const CourseSummary& s) {
  std::vector<std::string> h = {"case", "runs", "successes", "success_rate", "success_ci_lo",
                                "success_ci_hi"};
  for (const auto& o : course_outcomes()) h.push_back(o);
  for (const auto& o : course_outcomes()) h.push_back(o + "_rate");
  for (const char* c : {"median_distance_m", "median_time_s", "mean_saturated_percent"}) h.push_back(c);
  for (const CourseMetric& m : course_metrics()) h.push_back(std::string("median_") + m.column);
  for (const char* c : {"retained", "reference_successes", "retention_ci_lo", "retention_ci_hi"})
    h.push_back(c);
  std::string t = io::csv_line(h);
  for (const CaseSummary& c : s.cases) {
    std::vector<std::string> f = {c.name, fmt::format("{}", c.runs), fmt::format("{}", c.successes),
                                  raw(c.rate(0)), raw(c.success_ci.lo), raw(c.success_ci.hi)};
    for (std::size_t i = 0; i < course_outcomes().size(); ++i) f.push_back(fmt::format("{}", c.outcome_counts[i]));
    for (std::size_t i = 0; i < course_outcomes().size(); ++i) f.push_back(raw(c.rate(i)));
    f.push_back(raw_opt(c.median_distance_m));
    f.push_back(raw_opt(c.median_time_s));
    f.push_back(raw(c.mean_saturated_percent));
    for (const auto& v : c.median_metric) f.push_back(raw_opt(v));
    f.push_back(c.retained ? fmt::format("{}", *c.retained) : "");
    f.push_back(c.reference_successes ? fmt::format("{}", *c.reference_successes) : "");
    f.push_back(c.retention_ci ? raw(c.retention_ci->lo) : "");
    f.push_back(c.retention_ci ? raw(c.retention_ci->hi) : "");
    t += io::csv_line(f);
  }
  return t;
}

std::string course_summary_json(const CourseSummary& s, const StudyDefinition& def) {
  const auto q = [](std::string_view t) { return io::json_string(t); };
  std::string j = "{\n";
  j += fmt::format("  \"study\": {},\n  \"description\": {},\n", q(def.name), q(def.description));
  j += fmt::format(
      "  \"primary\": {},\n  \"confidence\": 0.95,\n  \"multiplicity\": \"holm\",\n"
      "  \"bootstrap\": {{\"resamples\": {}, \"seed\": {}}},\n",
      q(primary_name(s.primary)), kBootstrapResamples, kBootstrapSeed);
  j += cases_and_pairs_json(s, "  ");
  j += ",\n  \"per_seed\": [";
  for (std::size_t i = 0; i < s.per_seed.size(); ++i) {
    j += i ? ",\n" : "\n";
    j += fmt::format("    {{\n      \"seed\": {},\n", q(s.per_seed[i].first));
    j += cases_and_pairs_json(s.per_seed[i].second, "      ");
    j += "\n    }";
  }
  j += s.per_seed.empty() ? "]\n}\n" : "\n  ]\n}\n";
  return j;
}

void write_course_files(const std::string& dir, std::string_view csv, const StudyDefinition& def) {
  const CourseSummary s = summarize_course(csv, course_primary(def));
  io::write_file_atomic(dir + "/table.md", course_table_md(s, def));
  io::write_file_atomic(dir + "/table.csv", course_table_csv(s));
  io::write_file_atomic(dir + "/summary.json", course_summary_json(s, def));
}

}  // namespace awquad::study
