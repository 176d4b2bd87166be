/// @file Figs. 6-7: the velocities and Euler angles of the focus case against their references.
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

void tracking(std::vector<Job>& jobs, const sim::Scenario& sc,
              const std::vector<sim::RunResult>& runs, const ReportOptions& opt) {
  const int fi = focus_case(runs);
  if (fi < 0 || runs[fi].trace.empty()) return;
  const auto& r = runs[fi];
  const double t_end = end_time(runs, sc);
  const bool paper_like = runs.size() <= 3;
  struct Panel {
    const char* actual;
    const char* desired;
    const char* label;    ///< the axis label (enhanced text)
    const char* a_title;  ///< legend entries (enhanced text)
    const char* d_title;
  };
  auto make = [&](const std::string& stem, const std::string& title, const std::string& caption,
                  const std::string& unit, std::vector<Panel> panels, std::vector<Series> series) {
    Job j;
    j.info = {stem, title, caption};
    const double panel_gap = 0.08, top = 0.06, bottom = 0.36, left = 0.50, right = 0.08;
    j.size = {3.5, 3.6};
    const double box_h =
        (j.size.height_in - top - bottom - panel_gap * static_cast<double>(panels.size() - 1)) /
        static_cast<double>(panels.size());
    const double box_w = j.size.width_in - left - right;
    std::string setup = gust_object(sc, t_end);
    setup += fmt::format(
        "t0 = 0; t1 = {}   # the time axis [s]: narrow it to zoom in\n"
        "set xrange [t0:t1]\n",
        num(t_end));
    setup += "colour_actual = '" + std::string(case_colour(static_cast<std::size_t>(fi))) +
             "'; colour_desired = 'black'\n";
    j.setup = setup;
    const std::string file = stem + ".dat";
    std::string p = fmt::format(
        "# {} panels, one time axis: the same left and right margins for each (aligned)\n"
        "set multiplot layout {},1 margins {}/width_in, 1 - {}/width_in, {}/height_in, "
        "1 - {}/height_in spacing 0, {}/height_in\n",
        panels.size(), panels.size(), left, right, bottom, top, panel_gap);
    for (std::size_t k = 0; k < panels.size(); ++k) {
      const auto& pn = panels[k];
      auto index_of = [&](const char* name) {
        for (std::size_t i = 0; i < series.size(); ++i)
          if (series[i].name == name) return i;
        return series.size();
      };
      const std::size_t ia = index_of(pn.actual), id = index_of(pn.desired);
      std::vector<std::array<double, 2>> pts;
      add_points(pts, r, series[ia], opt.buckets);
      add_points(pts, r, series[id], opt.buckets);
      // Small signals are shown in milli-units, so the tick labels stay short.
      double peak = 0.0;
      for (const auto& q : pts)
        if (std::isfinite(q[1])) peak = std::max(peak, std::abs(q[1]));
      const double scale = peak > 0.0 && peak < 0.02 ? 1e3 : 1.0;
      for (auto& q : pts) q[1] *= scale;
      const auto yr = padded_range(pts, 0.0, t_end);
      const bool gust = k == 0 && gust_shown(sc, t_end);
      const auto kf = key_fraction(1, gust ? 3 : 2, 4, box_w, box_h);
      const KeyPlace kp = place_key(pts, 0.0, t_end, yr[0], yr[1], kf[0], kf[1]);
      p += fmt::format("# Panel {}: {}\n", k + 1, pn.actual);
      p += fmt::format("set ylabel '{} [{}{}]'\nset yrange [{}:{}]\nset ytics {}\n", pn.label,
                       scale == 1.0 ? "" : "m", unit, num(kp.y0), num(kp.y1),
                       num(nice_step(yr[1] - yr[0], 4)));
      p += fmt::format("scale = {}   # the values are plotted times this (1000: milli-units)\n",
                       num(scale));
      p += "set key inside " + kp.corner + " horizontal width 1\n";
      p += k + 1 == panels.size() ? "set xlabel 't [s]'\nset format x '% h'\n"
                                  : "unset xlabel\nset format x ''\n";
      p += fmt::format(
          "plot '{}' index {} using 1:($2*scale) with lines lw 1.0 dt 1 lc rgb colour_actual title "
          "'{}', \\\n"
          "     '{}' index {} using 1:($2*scale) with lines lw 0.8 dt (7,4) lc rgb colour_desired "
          "title '{}'{}\n",
          file, ia, pn.a_title, file, id, pn.d_title, gust ? gust_key(sc, t_end) : "");
    }
    p += "unset multiplot\n";
    j.plot = p;
    j.data = {
        {file, series_file(r, series, opt.buckets, fmt::format("{} of case {}", stem, fi + 1))}};
    jobs.push_back(std::move(j));
  };
  using R = sim::TraceRow;
  const std::string who = display_name(r.case_spec.name);
  make("fig6_velocities", "Velocities vs desired, " + who,
       fmt::format("{}Translational velocities (u, v, w) = (vx, vy, vz) in W of {} (solid) against "
                   "the desired (u_d, v_d, w_d) from the reference filters (dashed). w is positive "
                   "down. The gust window is shaded.",
                   paper_like ? "Fig. 6: " : "", r.case_spec.name),
       "m/s",
       {{"vx", "u_d", "u", "u", "u_d"},
        {"vy", "v_d", "v", "v", "v_d"},
        {"vz", "w_d", "w", "w", "w_d"}},
       {{"vx", &R::vx},
        {"vy", &R::vy},
        {"vz", &R::vz},
        {"u_d", &R::u_d, true},
        {"v_d", &R::v_d, true},
        {"w_d", &R::w_d, true}});
  make("fig7_euler", "Euler angles vs desired, " + who,
       fmt::format("{}Euler angles (φ, θ, ψ) of {} (solid) against the commanded (φ_d, θ_d, ψ_d) "
                   "of eq. (52) (dashed). The gust window is shaded.",
                   paper_like ? "Fig. 7: " : "", r.case_spec.name),
       "rad",
       {{"phi", "phi_d", "φ", "φ", "φ_d"},
        {"theta", "theta_d", "θ", "θ", "θ_d"},
        {"psi", "psi_d", "ψ", "ψ", "ψ_d"}},
       {{"phi", &R::phi},
        {"theta", &R::theta},
        {"psi", &R::psi},
        {"phi_d", &R::phi_d, true},
        {"theta_d", &R::theta_d, true},
        {"psi_d", &R::psi_d, true}});
}

}  // namespace awquad::report::fig
