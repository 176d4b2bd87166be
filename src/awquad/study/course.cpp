#include "awquad/study/course.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>

#include "awquad/io/escape.hpp"
#include "awquad/io/outputs.hpp"
#include "awquad/io/scenario_file.hpp"
#include "awquad/math/assert.hpp"
#include "awquad/math/error.hpp"
#include "awquad/math/names.hpp"
#include "awquad/math/user_text.hpp"
#include "awquad/study/param.hpp"

namespace awquad::study {

namespace {

std::string num(double v) { return toml_literal(Value(v)); }

}  // namespace

// ---- the sweep of a course ----

StudyDefinition course_definition(const CourseOptions& o) {
  if (o.count < 1) throw InputError("--count = 0: expected at least one layout");
  if (o.count > kMaxValuesPerParam)
    throw InputError(
        fmt::format("--count = {}: expected at most {} layouts", o.count, kMaxValuesPerParam));
  StudyDefinition d;
  d.scenario = o.scenario;
  std::vector<std::string> sets;
  if (!o.keep_obstacles) sets.push_back("obstacles=[]");
  sets.push_back("course.enabled=true");
  sets.push_back("course.family=" + io::toml_string(o.family));
  sets.push_back(fmt::format("course.seed={}", o.seed));
  if (o.density_per_m2) sets.push_back("course.density=" + num(*o.density_per_m2));
  if (o.gap_m) sets.push_back("course.gap=" + num(*o.gap_m));
  sets.push_back("simulation.stop_at_arrival=true");
  sets.push_back(std::string("stall.enabled=") + (o.stall ? "true" : "false"));
  if (o.stall_window_s) sets.push_back("stall.window=" + num(*o.stall_window_s));
  if (o.stall_min_progress_m) sets.push_back("stall.min_progress=" + num(*o.stall_min_progress_m));
  sets.push_back(std::string("ground.enabled=") + (o.ground ? "true" : "false"));
  if (o.ground) {
    double z = 0.0;
    if (o.ground_z_m) {
      z = *o.ground_z_m;
    } else {
      // The floor of the course's band (docs/course.md), from the scenario as the runs see it:
      // read without a ground, then with the user's overrides.
      std::vector<io::Override> ov;
      for (const auto& s : sets)
        if (s.rfind("ground.", 0) != 0) ov.push_back(io::parse_override(s));
      for (const auto& s : o.sets) ov.push_back(io::parse_override(s));
      const sim::Scenario sc =
          o.scenario.empty() ? io::paper_scenario(ov) : io::load_scenario(o.scenario, ov);
      z = std::max(sc.start_W.z(), sc.goal_W.z()) + sc.course.config.band_margin_m;
    }
    sets.push_back("ground.z=" + num(z));
  }
  sets.insert(sets.end(), o.sets.begin(), o.sets.end());
  d.sets = std::move(sets);
  d.params = {fmt::format("course.layout=0:1:{}", o.count - 1)};
  d.cases = o.cases;
  if (const std::string bad = name_problem(o.family); bad.empty()) {
    d.name = "course_" + o.family;
  } else {
    d.name = "course";  // the reader names the bad family when the sweep is validated
  }
  d.description = fmt::format("awquad course: {} layout(s) of family {}, seed {}", o.count,
                              user_text(o.family), o.seed);
  return d;
}

bool is_course(const StudyDefinition& def) {
  if (def.params.size() != 1 || def.random > 0) return false;
  try {
    return parse_param(def.params[0]).key == "course.layout";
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

double mcnemar_exact_p(std::size_t b, std::size_t c) {
  const std::size_t m = b + c;
  if (m == 0) return 1.0;
  const std::size_t k = std::min(b, c);
  const double md = static_cast<double>(m);
  const double lm = std::lgamma(md + 1.0) - md * std::log(2.0);
  double tail = 0.0;
  for (std::size_t i = 0; i <= k; ++i) {
    const double id = static_cast<double>(i);
    tail += std::exp(lm - std::lgamma(id + 1.0) - std::lgamma(md - id + 1.0));
  }
  return std::min(1.0, 2.0 * tail);
}

std::optional<double> median(std::vector<double> v) {
  if (v.empty()) return std::nullopt;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

const std::vector<std::string>& course_outcomes() {
  static const std::vector<std::string> o = {"arrived", "collision", "stalled",
                                             "flipped", "diverged",  "timeout"};
  return o;
}

double CaseSummary::rate(std::size_t outcome) const {
  return runs ? static_cast<double>(outcome_counts[outcome]) / static_cast<double>(runs) : 0.0;
}

// ---- the summary of results.csv ----

CourseSummary summarize_course(std::string_view csv) {
  const std::vector<std::string> records = io::csv_records(csv);
  if (records.empty()) throw InputError("results.csv: empty; expected a header line");
  const std::vector<std::string> header = io::split_csv_line(records[0]);
  const auto column = [&](std::initializer_list<const char*> names) -> std::size_t {
    for (const char* name : names)
      for (std::size_t i = 0; i < header.size(); ++i)
        if (header[i] == name) return i;
    throw InputError(fmt::format("results.csv: no column \"{}\"; expected the columns of a "
                                 "course's results.csv (docs/course.md)",
                                 *names.begin()));
  };
  const std::size_t c_layout = column({"course.layout", "sample"}), c_case = column({"case"}),
                    c_outcome = column({"outcome"}), c_time = column({"arrival_time_s"}),
                    c_dist = column({"distance_at_arrival_m"}),
                    c_sat = column({"saturated_percent"});

  struct Acc {
    CaseSummary s;
    std::vector<double> dist, time;
    double sat_sum = 0.0;
    std::map<std::string, bool> success;  ///< per layout
  };
  std::vector<Acc> acc;
  std::map<std::string, int> layouts;
  for (std::size_t r = 1; r < records.size(); ++r) {
    if (records[r].empty()) continue;
    const std::vector<std::string> f = io::split_csv_line(records[r]);
    const auto bad = [&](std::size_t col, const char* what) {
      return InputError(fmt::format("results.csv: line {}, column {}: \"{}\": expected {}", r + 1,
                                    user_text(header[col]), user_text(f[col]), what));
    };
    if (f.size() != header.size())
      throw InputError(fmt::format("results.csv: line {}: {} field(s), expected {}", r + 1,
                                   f.size(), header.size()));
    const auto number = [&](std::size_t col) {
      char* end = nullptr;
      const double v = std::strtod(f[col].c_str(), &end);
      if (f[col].empty() || end != f[col].c_str() + f[col].size() || !std::isfinite(v))
        throw bad(col, "a finite number");
      return v;
    };
    auto it = std::find_if(acc.begin(), acc.end(), [&](const Acc& a) { return a.s.name == f[c_case]; });
    if (it == acc.end()) {
      acc.emplace_back();
      acc.back().s.name = f[c_case];
      acc.back().s.outcome_counts.assign(course_outcomes().size(), 0);
      it = acc.end() - 1;
    }
    const auto& outs = course_outcomes();
    const auto o = std::find(outs.begin(), outs.end(), f[c_outcome]);
    if (o == outs.end()) throw bad(c_outcome, "arrived, collision, stalled, flipped, diverged or timeout");
    if (it->success.count(f[c_layout]))
      throw InputError(fmt::format("results.csv: line {}: layout {} of case {} is given twice",
                                   r + 1, user_text(f[c_layout]), user_text(f[c_case])));
    layouts[f[c_layout]] = 1;
    CaseSummary& s = it->s;
    ++s.runs;
    ++s.outcome_counts[static_cast<std::size_t>(o - outs.begin())];
    const bool ok = *o == "arrived";
    it->success[f[c_layout]] = ok;
    if (ok) {
      ++s.successes;
      it->dist.push_back(number(c_dist));
      it->time.push_back(number(c_time));
    }
    it->sat_sum += number(c_sat);
  }

  CourseSummary out;
  out.layouts = layouts.size();
  for (Acc& a : acc) {
    CaseSummary s = a.s;
    s.success_ci = wilson_interval(s.successes, s.runs);
    s.median_distance_m = median(a.dist);
    s.median_time_s = median(a.time);
    s.mean_saturated_percent = a.sat_sum / static_cast<double>(s.runs);
    out.cases.push_back(std::move(s));
  }
  for (std::size_t i = 0; i < acc.size(); ++i)
    for (std::size_t j = i + 1; j < acc.size(); ++j) {
      PairedComparison p;
      p.a = acc[i].s.name;
      p.b = acc[j].s.name;
      for (const auto& [layout, sa] : acc[i].success) {
        const auto jt = acc[j].success.find(layout);
        if (jt == acc[j].success.end()) continue;
        const bool sb = jt->second;
        ++p.layouts;
        if (sa && sb) ++p.both;
        else if (sa) ++p.a_only;
        else if (sb) ++p.b_only;
        else ++p.neither;
      }
      if (p.layouts > 0) {
        p.difference = (static_cast<double>(p.a_only) - static_cast<double>(p.b_only)) /
                       static_cast<double>(p.layouts);
        p.ci = paired_difference_interval(p.both, p.a_only, p.b_only, p.neither);
      }
      p.mcnemar_p = mcnemar_exact_p(p.a_only, p.b_only);
      out.pairs.push_back(std::move(p));
    }
  return out;
}

// ---- the tables ----

namespace {

std::string pct(double v) { return fmt::format("{:.1f}", 100.0 * v); }
std::string opt2(const std::optional<double>& v) { return v ? fmt::format("{:.2f}", *v) : "–"; }
std::string raw(double v) { return fmt::format("{}", v); }
std::string raw_opt(const std::optional<double>& v) { return v ? raw(*v) : std::string(); }
std::string json_opt(const std::optional<double>& v) { return v ? raw(*v) : std::string("null"); }
std::string pvalue(double p) { return p < 1e-4 ? fmt::format("{:.1e}", p) : fmt::format("{:.4f}", p); }

}  // namespace

std::string course_table_md(const CourseSummary& s, const StudyDefinition& def) {
  const auto cell = [](std::string_view t) { return io::markdown_cell(t); };
  std::string m = "# Course benchmark: " + cell(def.name) + "\n\n";
  if (!def.description.empty()) m += cell(def.description) + "\n\n";
  m += fmt::format("{} layout(s) x {} case(s). Success: the run arrived (within the arrival radius, "
                   "no fault). Rates are shares of the runs of the case; the 95 % interval of the "
                   "success rate is Wilson's; distance and time are medians over the arrivals; "
                   "saturated is the mean share of control steps with a rotor clipped "
                   "(docs/course.md).\n\n",
                   s.layouts, s.cases.size());
  m += "| case | runs | success [%] | 95 % CI [%] | collision [%] | stalled [%] | flipped [%] | "
       "diverged [%] | timeout [%] | median distance [m] | median time [s] | saturated [%] |\n";
  m += "|---|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const CaseSummary& c : s.cases) {
    m += fmt::format("| {} | {} | {} | [{}, {}] | {} | {} | {} | {} | {} | {} | {} | {:.1f} |\n",
                     cell(c.name), c.runs, pct(c.rate(0)), pct(c.success_ci.lo),
                     pct(c.success_ci.hi), pct(c.rate(1)), pct(c.rate(2)), pct(c.rate(3)),
                     pct(c.rate(4)), pct(c.rate(5)), opt2(c.median_distance_m),
                     opt2(c.median_time_s), c.mean_saturated_percent);
  }
  if (!s.pairs.empty()) {
    m += "\n## Paired comparisons (the same layouts)\n\n"
         "Counts of layouts where both cases succeed, only A, only B, neither; the difference of "
         "the success rates A − B with Newcombe's 95 % interval for paired proportions; McNemar's "
         "exact two-sided p-value on the discordant layouts (A only vs B only).\n\n";
    m += "| A | B | layouts | both | A only | B only | neither | A − B [%] | 95 % CI [%] | McNemar p |\n";
    m += "|---|---|---:|---:|---:|---:|---:|---:|---|---:|\n";
    for (const PairedComparison& p : s.pairs)
      m += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | [{}, {}] | {} |\n", cell(p.a),
                       cell(p.b), p.layouts, p.both, p.a_only, p.b_only, p.neither,
                       pct(p.difference), pct(p.ci.lo), pct(p.ci.hi), pvalue(p.mcnemar_p));
  }
  return m;
}

std::string course_table_csv(const CourseSummary& s) {
  std::vector<std::string> h = {"case", "runs", "successes", "success_rate", "success_ci_lo",
                                "success_ci_hi"};
  for (const auto& o : course_outcomes()) h.push_back(o);
  for (const auto& o : course_outcomes()) h.push_back(o + "_rate");
  for (const char* c : {"median_distance_m", "median_time_s", "mean_saturated_percent"}) h.push_back(c);
  std::string t = io::csv_line(h);
  for (const CaseSummary& c : s.cases) {
    std::vector<std::string> f = {c.name, fmt::format("{}", c.runs), fmt::format("{}", c.successes),
                                  raw(c.rate(0)), raw(c.success_ci.lo), raw(c.success_ci.hi)};
    for (std::size_t i = 0; i < course_outcomes().size(); ++i) f.push_back(fmt::format("{}", c.outcome_counts[i]));
    for (std::size_t i = 0; i < course_outcomes().size(); ++i) f.push_back(raw(c.rate(i)));
    f.push_back(raw_opt(c.median_distance_m));
    f.push_back(raw_opt(c.median_time_s));
    f.push_back(raw(c.mean_saturated_percent));
    t += io::csv_line(f);
  }
  return t;
}

std::string course_summary_json(const CourseSummary& s, const StudyDefinition& def) {
  const auto q = [](std::string_view t) { return io::json_string(t); };
  std::string j = "{\n";
  j += fmt::format("  \"study\": {},\n  \"description\": {},\n", q(def.name), q(def.description));
  j += fmt::format("  \"layouts\": {},\n  \"confidence\": 0.95,\n  \"cases\": [", s.layouts);
  for (std::size_t i = 0; i < s.cases.size(); ++i) {
    const CaseSummary& c = s.cases[i];
    j += i ? ",\n" : "\n";
    j += fmt::format("    {{\"name\": {}, \"runs\": {}, \"successes\": {}, \"success_rate\": {}, "
                     "\"success_ci\": [{}, {}], \"outcomes\": {{",
                     q(c.name), c.runs, c.successes, raw(c.rate(0)), raw(c.success_ci.lo),
                     raw(c.success_ci.hi));
    for (std::size_t o = 0; o < course_outcomes().size(); ++o)
      j += fmt::format("{}{}: {}", o ? ", " : "", q(course_outcomes()[o]), c.outcome_counts[o]);
    j += "}, \"rates\": {";
    for (std::size_t o = 0; o < course_outcomes().size(); ++o)
      j += fmt::format("{}{}: {}", o ? ", " : "", q(course_outcomes()[o]), raw(c.rate(o)));
    j += fmt::format("}}, \"median_distance_m\": {}, \"median_time_s\": {}, "
                     "\"mean_saturated_percent\": {}}}",
                     json_opt(c.median_distance_m), json_opt(c.median_time_s),
                     raw(c.mean_saturated_percent));
  }
  j += "\n  ],\n  \"pairs\": [";
  for (std::size_t i = 0; i < s.pairs.size(); ++i) {
    const PairedComparison& p = s.pairs[i];
    j += i ? ",\n" : "\n";
    j += fmt::format("    {{\"a\": {}, \"b\": {}, \"layouts\": {}, \"both\": {}, \"a_only\": {}, "
                     "\"b_only\": {}, \"neither\": {}, \"difference\": {}, \"ci\": [{}, {}], "
                     "\"mcnemar_p\": {}}}",
                     q(p.a), q(p.b), p.layouts, p.both, p.a_only, p.b_only, p.neither,
                     raw(p.difference), raw(p.ci.lo), raw(p.ci.hi), raw(p.mcnemar_p));
  }
  j += "\n  ]\n}\n";
  return j;
}

void write_course_files(const std::string& dir, std::string_view csv, const StudyDefinition& def) {
  const CourseSummary s = summarize_course(csv);
  io::write_file_atomic(dir + "/table.md", course_table_md(s, def));
  io::write_file_atomic(dir + "/table.csv", course_table_csv(s));
  io::write_file_atomic(dir + "/summary.json", course_summary_json(s, def));
}

}  // namespace awquad::study
