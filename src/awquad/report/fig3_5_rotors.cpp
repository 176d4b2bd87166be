/// @file Figs. 3-5: the rotor speeds of each case (commanded and applied, whole run and zoom).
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

/// The data file of case i's rotor figure: the series, then (index 8) the terminal event
/// (collision, flip, ...), where the curves end and a cross marks it.
std::string rotor_data(const sim::RunResult& r, const std::vector<Series>& series, int buckets,
                       std::size_t i, const std::string& event, double t_event) {
  std::string data =
      series_file(r, series, buckets, fmt::format("rotor speeds [rad/s] of case {}", i + 1));
  if (!event.empty()) {
    data += fmt::format(
        "\n\n# index 8: the terminal event ({}) at t = {} s: t and the applied "
        "speed of each rotor there, one row per rotor\n",
        event, num(t_event));
    for (int k = 0; k < 4; ++k)
      data += fmt::format(
          "{} {}\n", num(t_event),
          num(series_value(r, series[static_cast<std::size_t>(k)], r.trace.size() - 1)));
  }
  return data;
}

/// The caption of case i's rotor figure.
std::string rotor_caption(const sim::Scenario& sc, const sim::RunResult& r, std::size_t i,
                          bool paper_like, const std::string& event, double t_event) {
  const bool sat = r.case_spec.saturation;
  return fmt::format(
      "{}Rotor speeds of {} (saturation {}, AWC {}): applied ω1..ω4{}, and the limit "
      "ω_max = {} rad/s (thin black). {}Speeds are signed roots sign(s)·√|s| of the squared "
      "speeds s = ω² of eq. (54), so a negative value is a negative ω² ({}). The gust window "
      "is shaded.",
      i < 3 && paper_like ? fmt::format("Fig. {}: ", 3 + i) : "", r.case_spec.name,
      sat ? "on" : "off", r.case_spec.awc ? "on" : "off",
      sat ? " (solid, dashed, dash-dot, dash-dot-dot) and commanded (thin dotted, before "
            "clipping)"
          : " (commanded = applied: this case does not clip)",
      num(sc.vehicle.rotor_speed_max),
      event.empty() ? ""
                    : fmt::format("The run ends in a {} at t = {} s (×): the curves end there. ",
                                  event, num(t_event)),
      sat ? "commanded only: the rotors apply 0" : "this case applies it");
}

/// The plot command of one panel: the commanded speeds (thin dotted, when the case clips), the
/// applied ones, the limit, and the terminal event; the legend titles only `with_key`.
std::string rotor_curves(const sim::Scenario& sc, const std::string& file, const std::string& event,
                         bool sat, double t_end, bool with_key) {
  std::string p = "plot ";
  bool first = true;
  auto sep = [&] {
    const char* s2 = first ? "" : ", \\\n     ";
    first = false;
    return s2;
  };
  if (sat)
    for (int k = 1; k <= 4; ++k)
      p += fmt::format(
          "{}'{}' index {} using 1:2 with lines lw 0.5 dt {} lc rgb colour{} notitle", sep(),
          file, 3 + k, plot::kDottedPattern, k);
  for (int k = 1; k <= 4; ++k)
    p += fmt::format("{}'{}' index {} using 1:2 with lines lt {} lc rgb colour{} title {}",
                     sep(), file, k - 1, k, k, with_key ? fmt::format("'ω_{}'", k) : "''");
  if (sat && with_key)
    p += fmt::format(", \\\n     NaN with lines lw 0.5 dt {} lc rgb 'black' title 'commanded'",
                     plot::kDottedPattern);
  p += fmt::format(", \\\n     wmax with lines ls 9 title {}", with_key ? "'ω_{max}'" : "''");
  if (with_key) p += gust_key(sc, t_end);
  if (!event.empty())
    p += fmt::format(
        ", \\\n     '{}' index 8 using 1:2 with points pt 2 ps 1.3 lw 1.5 lc rgb "
        "'black' title {}",
        file, with_key ? gp_quote(event) : "''");
  return p + "\n";
}

}  // namespace

void rotors(std::vector<Job>& jobs, const sim::Scenario& sc,
            const std::vector<sim::RunResult>& runs, const ReportOptions& opt) {
  const bool paper_like = runs.size() <= 3;
  const double t_end = end_time(runs, sc);
  std::set<std::string> stems;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const auto& r = runs[i];
    if (r.trace.empty()) continue;
    const std::string slug = file_slug(r.case_spec.name);
    std::string stem =
        i < 3 ? fmt::format("fig{}_rotors_{}", 3 + i, slug) : fmt::format("rotors_{}", slug);
    for (int k = 2; !stems.insert(stem).second; ++k)  // two names with one slug
      stem = fmt::format("rotors_{}_{}", slug, k);
    const bool sat = r.case_spec.saturation;
    using R = sim::TraceRow;
    const std::vector<Series> series = {{"w1", &R::w1, true},         {"w2", &R::w2, true},
                                        {"w3", &R::w3, true},         {"w4", &R::w4, true},
                                        {"w1_cmd", &R::w1_cmd, true}, {"w2_cmd", &R::w2_cmd, true},
                                        {"w3_cmd", &R::w3_cmd, true}, {"w4_cmd", &R::w4_cmd, true}};
    const std::string event = terminal_event(r);
    const double t_event = r.trace.back().t;
    const std::string data = rotor_data(r, series, opt.buckets, i, event, t_event);
    Job j;
    j.info.stem = stem;
    j.info.title = "Rotor speeds, " + display_name(r.case_spec.name);
    j.info.caption = rotor_caption(sc, r, i, paper_like, event, t_event);
    const double t_zoom = activity_end(runs, sc);
    const bool zoom = t_zoom < t_end;
    // The legend sits above the axes, outside them: the y ranges are those of the data.
    const int entries =
        4 + (sat ? 1 : 0) + 1 + (gust_shown(sc, t_end) ? 1 : 0) + (event.empty() ? 0 : 1);
    // Three columns fit one column's width at 7 pt; a row is 0.125 in.
    const int key_cols = std::min(3, entries), key_rows = (entries + key_cols - 1) / key_cols;
    const double key_h = 0.125 * key_rows + 0.08, top = 0.06 + key_h, bottom = 0.36, gap = 0.46,
                 panel_h = 1.1;
    j.size = {3.5, top + bottom + (zoom ? 2.0 * panel_h + gap : 1.6 * panel_h)};
    const double wmax = sc.vehicle.rotor_speed_max;
    std::vector<std::array<double, 2>> pts;
    for (std::size_t s2 = 0; s2 < series.size(); ++s2)
      if (sat || s2 < 4) add_points(pts, r, series[s2], opt.buckets);
    for (int k = 0; k <= 20; ++k) pts.push_back({t_end * k / 20.0, wmax});
    const auto yr_all = padded_range(pts, 0.0, t_end);
    const auto yr_zoom = padded_range(pts, 0.0, zoom ? t_zoom : t_end);
    std::string setup = fmt::format("wmax = {}   # rotor_speed_max [rad/s]\n", num(wmax));
    for (int k = 0; k < 4; ++k) setup += fmt::format("colour{} = '{}'\n", k + 1, kRotorColours[k]);
    setup += gust_object(sc, t_end);
    setup += fmt::format("t_end = {}   # the time axis of the whole run [s]\n", num(t_end));
    if (!event.empty())
      setup += fmt::format("t_event = {}   # this case's run ends here: {}\n", num(t_event), event);
    if (zoom)
      setup += fmt::format("t_zoom = {}   # panel (b) shows 0 <= t <= t_zoom [s]\n", num(t_zoom));
    setup += fmt::format(
        "w_lo = {}; w_hi = {}   # the rotor speed axis [rad/s]: the data's range, padded\n",
        num(yr_all[0]), num(yr_all[1]));
    if (zoom)
      setup += fmt::format("w_lo_zoom = {}; w_hi_zoom = {}   # that of panel (b)\n",
                           num(yr_zoom[0]), num(yr_zoom[1]));
    setup +=
        "set ylabel 'rotor speed [rad/s]'\n"
        "# Panel labels (a), (b): opaque, over the data in the top left corner\n"
        "set style textbox opaque noborder margins 1, 1\n";
    j.setup = setup;
    const std::string file = stem + ".dat";
    const std::string key = fmt::format(
        "set key at screen 0.5, screen 1 - 0.03/height_in center top horizontal maxcols {} "
        "maxrows {} width 1 Left reverse\n",
        key_cols, key_rows);
    std::string p;
    if (zoom) {
      p += fmt::format(
          "set multiplot layout 2,1 margins 0.47/width_in, 1 - 0.08/width_in, {}/height_in, "
          "1 - {}/height_in spacing 0, {}/height_in\n",
          num(bottom), num(top), num(gap));
      p += "# Panel (a): the whole run\n"
           "set xrange [0:t_end]\nset xlabel 't [s]' offset 0, 0.4\nset yrange [w_lo:w_hi]\n" +
           fmt::format("set ytics {}\n", num(nice_step(yr_all[1] - yr_all[0], 4))) + key +
           "set label 20 '(a)' at graph 0.015, graph 0.88 left front boxed\n" + rotor_curves(sc, file, event, sat, t_end, true);
      p += "# Panel (b): the start, where the rotors clip\n"
           "unset key\nset xrange [0:t_zoom]\nset xlabel 't [s]' offset 0, 0.4\n"
           "set yrange [w_lo_zoom:w_hi_zoom]\n" +
           fmt::format("set ytics {}\n", num(nice_step(yr_zoom[1] - yr_zoom[0], 4))) +
           "set label 20 '(b)' at graph 0.015, graph 0.88 left front boxed\n" + rotor_curves(sc, file, event, sat, t_end, false);
      p += "unset multiplot\n";
    } else {
      p += fmt::format(
          "set lmargin at screen 0.47/width_in; set rmargin at screen 1 - 0.08/width_in\n"
          "set bmargin at screen {}/height_in; set tmargin at screen 1 - {}/height_in\n",
          num(bottom), num(top));
      p += "set xrange [0:t_end]\nset xlabel 't [s]'\nset yrange [w_lo:w_hi]\n" + key + rotor_curves(sc, file, event, sat, t_end, true);
    }
    j.plot = p;
    j.data = {{file, data}};
    jobs.push_back(std::move(j));
  }
}

}  // namespace awquad::report::fig
