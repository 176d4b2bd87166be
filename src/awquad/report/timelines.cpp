/// @file The timelines: rotor clipping and the Remark 1/2 regimes of each case, one panel a case.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include "awquad/io/escape.hpp"
#include "awquad/math/assert.hpp"
#include "awquad/report/figure_parts.hpp"
#include "awquad/report/geometry.hpp"
#include "awquad/report/number_format.hpp"

namespace awquad::report::fig {

namespace {

double last_dt(const sim::Trace& t) {
  return t.size() >= 2 ? t[t.size() - 1].t - t[t.size() - 2].t : 0.0;
}

struct Lane {
  std::string label;
  std::vector<Interval> iv;
};
struct Panel {
  std::string title;
  std::vector<Lane> lanes;
};
struct State {
  int id;
  std::string label;
  std::string colour;
  double half_height;  ///< of the bar, in lane units
};

std::string state_var(int id) {
  return id < 0 ? fmt::format("colour_m{}", -id) : fmt::format("colour_{}", id);
}

/// A timeline figure: one panel per case, one lane per signal, a bar per interval coloured by
/// its state. The time axis ends at t_hi (the end of the activity, see activity_end()).
Job timeline_job(const std::string& stem, const std::string& title, const std::string& caption,
                 const std::vector<Panel>& panels, const std::vector<State>& states,
                 const sim::Scenario& sc, double t_hi, double t_end) {
  Job j;
  j.info = {stem, title, caption};
  std::string data = "# lane t_start t_end state: one block per panel (gnuplot index i)\n# states:";
  for (const auto& st : states)
    data += fmt::format(" {} = {};", st.id, io::gnuplot_comment(st.label));
  data += "\n";
  for (std::size_t p = 0; p < panels.size(); ++p) {
    if (p) data += "\n\n";
    data += fmt::format("# index {}: panel {}; lanes", p, p + 1);
    for (std::size_t l = 0; l < panels[p].lanes.size(); ++l)
      data += fmt::format(" {} = {}", l + 1, io::gnuplot_comment(panels[p].lanes[l].label));
    data += "\n";
    bool any = false;
    for (std::size_t l = 0; l < panels[p].lanes.size(); ++l)
      for (const auto& iv : panels[p].lanes[l].iv) {
        data += fmt::format("{} {} {} {}\n", l + 1, num(iv.t0), num(iv.t1), iv.state);
        any = true;
      }
    if (!any) data += "0 NaN NaN 0\n";  // keeps the block
  }
  // gap: the tick labels of a panel plus the title of the next one [in].
  const double key_h = 0.36, top = 0.04, bottom = 0.36, gap = 0.42, panel_h = 0.62;
  j.size = {3.5, top + key_h + bottom + static_cast<double>(panels.size()) * panel_h +
                     static_cast<double>(panels.size() - 1) * gap};
  for (std::size_t p = 0; p < panels.size(); ++p)
    j.names.emplace_back(fmt::format("panel{}", p + 1), display_name(panels[p].title));
  std::string setup = gust_object(sc, t_end);
  setup += fmt::format(
      "t0 = 0; t1 = {}   # the time axis [s] (the run ends at {} s; nothing is clipped after {})\n",
      num(t_hi), num(t_end), num(t_hi));
  setup +=
      "set xrange [t0:t1]\n"
      "set grid noytics\nset style fill solid 1.0 noborder\n"
      "unset mytics\nset ytics scale 0\n"
      "# The legend above the first panel, clear of the data.\n" +
      fmt::format(
          "set key at screen 0.5, screen 1 - 0.03/height_in center top horizontal "
          "maxcols {} maxrows 2 width 1\n",
          (states.size() + (gust_shown(sc, t_end) ? 1 : 0) + 1) / 2);
  for (const auto& st : states)
    setup += fmt::format("{} = '{}'   # state {}: {}\n", state_var(st.id), st.colour, st.id,
                         io::gnuplot_comment(st.label));
  j.setup = setup;
  std::string p = fmt::format(
      "# One panel per case, one time axis: the same left and right margins for each (aligned)\n"
      "set multiplot layout {},1 margins 0.42/width_in, 1 - 0.08/width_in, {}/height_in, "
      "1 - {}/height_in spacing 0, {}/height_in\n",
      panels.size(), num(bottom), num(top + key_h + 0.14), num(gap));
  for (std::size_t k = 0; k < panels.size(); ++k) {
    const auto& lanes = panels[k].lanes;
    std::string tics;
    for (std::size_t l = 0; l < lanes.size(); ++l)
      tics += fmt::format("{}{} {}", l ? ", " : "", gp_quote(lanes[l].label), l + 1);
    std::set<int> present;
    for (const auto& lane : lanes)
      for (const auto& iv : lane.iv) present.insert(iv.state);
    p += fmt::format("set yrange [0.4:{}.6]\nset ytics ({})\n", lanes.size(), tics);
    p += fmt::format("set title panel{}{} noenhanced offset 0, -0.7 font ',7'\n", k + 1,
                     present.empty() ? ".': none'" : "");
    p += k + 1 == panels.size() ? "set xlabel 't [s]'\nset format x '% h'\n"
                                : "unset xlabel\nset format x '% h'\n";
    p += "plot NaN notitle";
    for (const auto& st : states) {
      if (k == 0)  // the key, once: a filled sample per state
        p += fmt::format(", \\\n     NaN with boxes fillcolor rgb {} title {}", state_var(st.id),
                         gp_quote(st.label));
      if (present.count(st.id))
        p += fmt::format(
            ", \\\n     '{}.dat' index {} using (($2+$3)/2):($4 == {} ? $1 : NaN):(($3-$2)/2):({}) "
            "with boxxyerror fillcolor rgb {} notitle",
            stem, k, st.id, st.half_height, state_var(st.id));
    }
    if (k == 0) p += gust_key(sc, t_end);
    if (k == 0) p += "\nunset key";
    p += "\n";
  }
  p += "unset multiplot\n";
  j.plot = p;
  j.data = {{stem + ".dat", data}};
  return j;
}

/// Per-row rotor clipping state of a trace: +1 above w_max, -1 a negative w^2, 0 none.
std::vector<int> rotor_state(const sim::Trace& t, int m, double wmax) {
  const Member cmd[4] = {&sim::TraceRow::w1_cmd, &sim::TraceRow::w2_cmd, &sim::TraceRow::w3_cmd,
                         &sim::TraceRow::w4_cmd};
  std::vector<int> st(t.size());
  for (std::size_t k = 0; k < t.size(); ++k) {
    const double w = t[k].*cmd[m];
    st[k] = w > wmax ? 1 : (w < 0.0 ? -1 : 0);
  }
  return st;
}

std::vector<double> times_of(const sim::Trace& t) {
  std::vector<double> v(t.size());
  for (std::size_t k = 0; k < t.size(); ++k) v[k] = t[k].t;
  return v;
}

}  // namespace

/// Where the interesting part of the time axis ends: after the last rotor clipping of any case
/// and the gust, with a margin, rounded up; the run's end when that is most of the run.
double activity_end(const std::vector<sim::RunResult>& runs, const sim::Scenario& sc) {
  const double t_end = end_time(runs, sc);
  double last = sc.wind.enabled && sc.wind.magnitude_N > 0.0 ? sc.wind.t_end_s : 0.0;
  for (const auto& r : runs)
    for (int m = 0; m < 4; ++m)
      for (const auto& iv :
           intervals(times_of(r.trace), rotor_state(r.trace, m, sc.vehicle.rotor_speed_max),
                     last_dt(r.trace)))
        last = std::max(last, iv.t1);
  double hi = 1.25 * last + 0.5;
  hi = hi > 2.0 ? std::ceil(hi) : std::ceil(2.0 * hi) / 2.0;
  return hi >= 0.7 * t_end ? t_end : hi;
}

void saturation_timeline(std::vector<Job>& jobs, const sim::Scenario& sc,
                         const std::vector<sim::RunResult>& runs) {
  std::vector<Panel> panels;
  for (const auto& r : runs) {
    if (!r.case_spec.saturation || r.trace.empty()) continue;
    Panel pn{r.case_spec.name, {}};
    for (int m = 0; m < 4; ++m)
      pn.lanes.push_back(
          {fmt::format("ω_{}", m + 1),
           intervals(times_of(r.trace), rotor_state(r.trace, m, sc.vehicle.rotor_speed_max),
                     last_dt(r.trace))});
    panels.push_back(std::move(pn));
  }
  if (panels.empty()) return;
  jobs.push_back(timeline_job(
      "saturation_timeline", "Rotor saturation timelines",
      fmt::format("When each rotor command is clipped, per case with saturation: above ω_max = {} "
                  "rad/s (red) or below 0, a negative ω² commanded (blue), from the commanded "
                  "speeds w*_cmd of every recorded control step. The gust window is shaded.",
                  num(sc.vehicle.rotor_speed_max)),
      panels, {{1, "ω_{cmd} > ω_{max}", "#c0392b", 0.32}, {-1, "ω^2_{cmd} < 0", "#0b3c8c", 0.32}},
      sc, activity_end(runs, sc), end_time(runs, sc)));
}

/// The Remark 1/2 regime timeline, when the trace has the regime columns (docs/trace.md).
void regime_timeline(std::vector<Job>& jobs, const sim::Scenario& sc,
                     const std::vector<sim::RunResult>& runs) {
  const char* const chan[4] = {"T", "tau1", "tau2", "tau3"};
  const char* const label[4] = {"T", "τ_1", "τ_2", "τ_3"};
  std::optional<Member> reg[4], ok[4];
  for (int c = 0; c < 4; ++c) {
    reg[c] = column(std::string("sector_") + chan[c]);
    ok[c] = column(std::string("online_ok_") + chan[c]);
    if (!reg[c] || !ok[c]) return;  // an older trace schema
  }
  std::vector<Panel> panels;
  for (const auto& r : runs) {
    if (!r.case_spec.saturation || r.trace.empty()) continue;
    const auto& t = r.trace;
    const auto times = times_of(t);
    Panel pn{r.case_spec.name, {}};
    for (int c = 0; c < 4; ++c) {
      std::vector<int> regime(t.size()), fail(t.size());
      for (std::size_t k = 0; k < t.size(); ++k) {
        const double g = t[k].*(*reg[c]);
        regime[k] = g > 1.5 ? 2 : (g > 0.5 ? 1 : 0);
        fail[k] = t[k].*(*ok[c]) < 0.5 ? 3 : 0;
      }
      Lane lane{label[c], intervals(times, regime, last_dt(t))};
      for (const auto& iv : intervals(times, fail, last_dt(t))) lane.iv.push_back(iv);
      pn.lanes.push_back(std::move(lane));
    }
    panels.push_back(std::move(pn));
  }
  if (panels.empty()) return;
  jobs.push_back(timeline_job(
      "regime_timeline", "Saturation regimes per channel (Section III-A, Remarks 1-2)",
      "Per channel (T, τ1..τ3) and case with saturation: saturated with the sector condition "
      "(16)/(34) holding (orange), or in the Remark 1/2 regime where it fails (red); the thin "
      "black bar marks where the online condition (25)-(26) / (43)-(44) fails as well "
      "(docs/design.md). The gust window is shaded.",
      panels,
      {{1, "sector (16)/(34) holds", "#f5b041", 0.32},
       {2, "Remark 1/2 regime", "#a93226", 0.32},
       {3, "online condition fails", "#202020", 0.1}},
      sc, activity_end(runs, sc), end_time(runs, sc)));
}

}  // namespace awquad::report::fig
