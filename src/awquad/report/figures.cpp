#include "awquad/report/figures.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "awquad/io/outputs.hpp"
#include "awquad/report/geometry.hpp"
#include "awquad/io/process.hpp"

#ifndef AWQUAD_VERSION
#define AWQUAD_VERSION "unknown"
#endif

namespace awquad::report {

namespace {

using io::ProcessSpec;
using io::run_processes;
using Member = double sim::TraceRow::*;

// Case colours (Tableau 10: blue, red, green, orange, ...) and rotor colours.
const char* const kCaseColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                                    "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
const char* const kRotorColours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728"};

const char* case_colour(std::size_t i) { return kCaseColours[i % 10]; }

std::string num(double v) { return std::isfinite(v) ? fmt::format("{:.9g}", v) : "NaN"; }

std::optional<Member> column(const std::string& name) {
  for (const auto& c : sim::trace_columns())
    if (name == c.name) return c.member;
  return std::nullopt;
}

struct Job {
  FigureInfo info;
  int width = 1000, height = 700;
  std::string setup;  ///< settings before the terminal loop
  std::string plot;   ///< plot commands, run once per format
  std::vector<std::pair<std::string, std::string>> data;  ///< file name, content
};

std::string formats_string(const ReportOptions& opt) {
  std::string s;
  for (auto f : opt.formats) s += (s.empty() ? "" : " ") + std::string(extension(f));
  return s;
}

std::string script_text(const Job& j, const sim::Scenario& sc, const ReportOptions& opt) {
  std::string files;
  for (const auto& d : j.data) files += (files.empty() ? "" : ", ") + d.first;
  std::string s;
  s += fmt::format("# {}.gp: {} (scenario {}).\n", j.info.stem, j.info.title, sc.name);
  s += fmt::format(
      "# Written by awquad {} (docs/report.md). Edit this file and re-run it in this folder:\n"
      "#   gnuplot {}.gp\n"
      "# Data beside it: {}.\n"
      "# Units SI; the world frame W is z down, so altitude is -z.\n\n",
      AWQUAD_VERSION, j.info.stem, files.empty() ? "none" : files);
  s += fmt::format("formats = '{}'   # the files to write: any of png svg pdf\n",
                   formats_string(opt));
  s += fmt::format(
      "width = {}; height = {}   # png and svg size [px]; the pdf is width/100 x height/100 in\n",
      j.width, j.height);
  s += "fontname = 'DejaVu Sans'; fontsize = 11\n";
  s += fmt::format("stem = {}\n\n", gp_quote(j.info.stem));
  s += "set encoding utf8\nset datafile missing 'NaN'\n";
  s += j.setup;
  s += "\ndo for [fmt in formats] {\n";
  s += "  if (fmt eq 'png') { set terminal pngcairo size width,height noenhanced font "
       "sprintf('%s,%g', fontname, fontsize) }\n";
  s += "  if (fmt eq 'svg') { set terminal svg size width,height dynamic noenhanced font "
       "sprintf('%s,%g', fontname, fontsize) background rgb 'white' }\n";
  s += "  if (fmt eq 'pdf') { set terminal pdfcairo size width/100.0,height/100.0 noenhanced "
       "font sprintf('%s,%g', fontname, 0.75*fontsize) }\n";
  s += "  set output stem.'.'.fmt\n";
  std::istringstream body(j.plot);
  for (std::string line; std::getline(body, line);) s += "  " + line + "\n";
  s += "  unset output\n}\n";
  return s;
}

struct Series {
  std::string name;  ///< the trace column
  Member member;
};

/// A data file of time series, one index block per series (t, value), each decimated on its
/// own with M4 (first, last, min and max of each bucket of rows: exact on screen at up to
/// `buckets` pixels across).
std::string series_file(const sim::Trace& t, const std::vector<Series>& series, int buckets,
                        const std::string& what) {
  fmt::memory_buffer b;
  auto out = std::back_inserter(b);
  fmt::format_to(out,
                 "# {}: one block per series (gnuplot index i), columns t [s] and the value.\n"
                 "# Rows: {} (the full trace is <case>/trace.csv).\n",
                 what,
                 buckets > 0 ? fmt::format("M4-decimated to {} buckets (first, last, min, max of "
                                           "each)", buckets)
                             : std::string("every recorded row"));
  for (std::size_t i = 0; i < series.size(); ++i) {
    std::string unit;
    for (const auto& c : sim::trace_columns())
      if (series[i].name == c.name) unit = c.unit;
    fmt::format_to(out, "{}# index {}: {} [{}]\n", i ? "\n\n" : "", i, series[i].name, unit);
    for (std::size_t k : m4_rows(t, {series[i].member}, buckets))
      fmt::format_to(out, "{} {}\n", num(t[k].t), num(t[k].*(series[i].member)));
  }
  return fmt::to_string(b);
}

/// gnuplot settings shading the gust window on time axes.
std::string gust_object(const sim::Scenario& sc, double t_end) {
  const auto& w = sc.wind;
  if (!w.enabled || w.magnitude_N <= 0.0 || w.t_start_s >= t_end || w.t_end_s <= w.t_start_s)
    return "";
  return fmt::format(
      "# The wind gust window, shaded\n"
      "set object 1 rect from {}, graph 0 to {}, graph 1 behind fillcolor rgb '#ececec' "
      "fillstyle solid 1.0 noborder\n",
      num(w.t_start_s), num(std::min(w.t_end_s, t_end)));
}

double end_time(const std::vector<sim::RunResult>& runs, const sim::Scenario& sc) {
  double t = 0.0;
  for (const auto& r : runs)
    if (!r.trace.empty()) t = std::max(t, r.trace.back().t);
  return t > 0.0 ? t : sc.simulation.duration_s;
}

std::string fig_number_suffix(bool paper_like, int n) {
  return paper_like ? fmt::format(" (paper Fig. {})", n) : std::string();
}

// ---- Fig. 2 ---------------------------------------------------------------------------------

void fig2(std::vector<Job>& jobs, const sim::Scenario& sc, const std::vector<sim::RunResult>& runs) {
  const Box3 vb = view_box(sc, runs);
  const double diag = (vb.hi - vb.lo).norm();
  // Trajectories: one block per case (index i), columns t x y z.
  std::string traj;
  std::vector<std::size_t> with_trace;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const auto& t = runs[i].trace;
    if (t.empty()) continue;
    if (!with_trace.empty()) traj += "\n\n";
    traj += fmt::format("# index {}: {}\n# t x y z\n", with_trace.size(), runs[i].case_spec.name);
    for (std::size_t k : path_rows(t, 1e-3 * diag))
      traj += fmt::format("{} {} {} {}\n", num(t[k].t), num(t[k].x), num(t[k].y), num(t[k].z));
    with_trace.push_back(i);
  }
  // Obstacles: wireframe polylines (blank-line separated), pm3d surfaces (index per grid),
  // footprints (index per obstacle).
  std::string wire = "# obstacle wireframes: x y z, one polyline per block\n";
  std::string surf = "# obstacle surfaces: x y z grids for pm3d, one grid per index\n";
  std::string top = "# obstacle footprints seen from above: x y, one polygon per index\n";
  int n_surf = 0, n_top = 0, n_wire = 0;
  for (const auto& o : sc.obstacles) {
    for (const auto& line : wireframe(o, vb)) {
      for (const Vec3& p : line) wire += fmt::format("{} {} {}\n", num(p.x()), num(p.y()), num(p.z()));
      wire += "\n";
      ++n_wire;
    }
    for (const auto& grid : surface_grids(o, vb)) {
      if (n_surf++) surf += "\n\n";
      for (const auto& row : grid) {
        for (const Vec3& p : row) surf += fmt::format("{} {} {}\n", num(p.x()), num(p.y()), num(p.z()));
        surf += "\n";
      }
    }
    const auto fp = footprint(o, vb);
    if (!fp.empty()) {
      if (n_top++) top += "\n\n";
      for (const auto& p : fp) top += fmt::format("{} {}\n", num(p[0]), num(p[1]));
    }
  }
  const std::string markers = fmt::format(
      "# index 0: start, index 1: goal (x y z)\n{} {} {}\n\n\n{} {} {}\n", num(sc.start_W.x()),
      num(sc.start_W.y()), num(sc.start_W.z()), num(sc.goal_W.x()), num(sc.goal_W.y()),
      num(sc.goal_W.z()));

  const std::string ranges = fmt::format(
      "# The view box [m] in W. The plot axes are (y, x, altitude -z): with z down, (y, x, -z)\n"
      "# is right-handed, so the picture is not mirrored (x points up the page seen from above).\n"
      "x0 = {}; x1 = {}; y0 = {}; y1 = {}; alt0 = {}; alt1 = {}\n",
      num(vb.lo.x()), num(vb.hi.x()), num(vb.lo.y()), num(vb.hi.y()), num(-vb.hi.z()),
      num(-vb.lo.z()));
  std::string colours;
  for (std::size_t j = 0; j < with_trace.size(); ++j)
    colours += fmt::format("colour{} = '{}'   # {}\n", j, case_colour(with_trace[j]),
                           runs[with_trace[j]].case_spec.name);

  auto traj_plots = [&](bool three_d) {
    std::string p;
    for (std::size_t j = 0; j < with_trace.size(); ++j)
      // Earlier cases drawn wider, so a case hidden under a later one still shows.
      p += fmt::format(", \\\n     'fig2_trajectories.dat' index {} using 3:2{} with lines lw {} "
                       "lc rgb colour{} title {}",
                       j, three_d ? ":(-$4)" : "",
                       std::min(4.0, 1.4 + 0.9 * static_cast<double>(with_trace.size() - 1 - j)), j,
                       gp_quote(runs[with_trace[j]].case_spec.name));
    return p;
  };

  {  // 3D
    Job j;
    j.info = {"fig2_trajectories_3d", "Fig. 2: trajectories in 3D",
              "Fig. 2: the trajectories of all cases in 3D with the obstacles (translucent solids), "
              "start (circle) and goal (star). Altitude -z is up; the horizontal axes are y and x, "
              "which with altitude up is the z-down world unmirrored."};
    j.width = 1100;
    j.height = 850;
    j.setup = ranges + colours +
              "set xrange [y0:y1]   # the horizontal plot axes are W y, then W x\n"
              "set yrange [x0:x1]\n"
              "set zrange [alt0:alt1]\n"
              "set xyplane at alt0\n"
              "set view 58, 38, 1.3 # rotation about x, then z [deg], and zoom: turn the view here\n"
              "set view equal xyz   # equal scales on the three axes\n"
              "set xlabel 'y [m]'\nset ylabel 'x [m]'\n"
              "set zlabel 'altitude -z [m]' rotate parallel\n"
              "set grid x y z vertical lc rgb '#d0d0d0'\n"
              "set key at screen 0.02, screen 0.97 left top box opaque samplen 2\n"
              "set style fill transparent solid 0.22 noborder\n"
              "set pm3d depthorder\nunset colorbox\n"
              "set title " + gp_quote("Trajectories (scenario " + sc.name + ")") + "\n";
    std::string p = "splot ";
    std::string first = "NaN notitle";  // keeps the command valid when there is nothing to draw
    if (n_surf)
      first = "'fig2_obstacles_surface.dat' using 2:1:(-$3) with pm3d fillcolor rgb '#8a9099' "
              "notitle";
    p += first;
    if (n_wire)
      p += ", \\\n     'fig2_obstacles_wire.dat' using 2:1:(-$3) with lines lw 0.6 lc rgb "
           "'#6b7078' title 'obstacles'";
    // Shadows of the paths on the floor of the box, then the paths.
    for (std::size_t k = 0; k < with_trace.size(); ++k)
      p += fmt::format(", \\\n     'fig2_trajectories.dat' index {} using 3:2:(alt0) with lines "
                       "lw 1 lc rgb '#d6d6d6' notitle",
                       k);
    p += traj_plots(true);
    p += ", \\\n     'fig2_markers.dat' index 0 using 2:1:(-$3) with points pt 7 ps 1.6 lc rgb "
         "'black' title 'start'";
    p += ", \\\n     'fig2_markers.dat' index 1 using 2:1:(-$3) with points pt 3 ps 2.4 lw 2 lc "
         "rgb 'black' title 'goal'\n";
    j.plot = p;
    j.data = {{"fig2_trajectories.dat", traj}, {"fig2_markers.dat", markers}};
    if (n_wire) j.data.emplace_back("fig2_obstacles_wire.dat", wire);
    if (n_surf) j.data.emplace_back("fig2_obstacles_surface.dat", surf);
    jobs.push_back(std::move(j));
  }
  {  // Top view
    Job j;
    j.info = {"fig2_trajectories_top", "Fig. 2 (top view): trajectories seen from above",
              "Fig. 2, top view: the trajectories seen from above (x up the page, y to the right, "
              "as the z-down world looks from above), obstacle footprints shaded, start (circle) and goal "
              "(star)."};
    j.width = 920;
    j.height = 800;
    j.setup = ranges + colours +
              "set xrange [y0:y1]   # seen from above (z down): y to the right, x up the page\n"
              "set yrange [x0:x1]\n"
              "set size ratio -1    # equal scales\n"
              "set xlabel 'y [m]'\nset ylabel 'x [m]'\n"
              "set grid lc rgb '#d8d8d8'\n"
              "set key outside right top vertical box samplen 2\n"
              "set title " + gp_quote("Top view (scenario " + sc.name + ")") + "\n";
    std::string p = "plot ";
    if (n_top)
      p += fmt::format("for [i=0:{}] 'fig2_obstacles_top.dat' index i using 2:1 with filledcurves "
                       "closed fillcolor rgb '#b9bec5' fillstyle solid 0.6 border lc rgb '#6b7078' "
                       "title (i == 0 ? 'obstacles' : '')",
                       n_top - 1);
    else
      p += "NaN notitle";
    p += traj_plots(false);
    p += ", \\\n     'fig2_markers.dat' index 0 using 2:1 with points pt 7 ps 1.6 lc rgb 'black' "
         "title 'start'";
    p += ", \\\n     'fig2_markers.dat' index 1 using 2:1 with points pt 3 ps 2.4 lw 2 lc rgb "
         "'black' title 'goal'\n";
    j.plot = p;
    j.data = {{"fig2_trajectories.dat", traj}, {"fig2_markers.dat", markers}};
    if (n_top) j.data.emplace_back("fig2_obstacles_top.dat", top);
    jobs.push_back(std::move(j));
  }
}

double activity_end(const std::vector<sim::RunResult>& runs, const sim::Scenario& sc);

// ---- Figs. 3-5: rotor speeds ------------------------------------------------------------------

void rotors(std::vector<Job>& jobs, const sim::Scenario& sc, const std::vector<sim::RunResult>& runs,
            const ReportOptions& opt) {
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
    const std::vector<Series> series = {{"w1", &R::w1},         {"w2", &R::w2},
                                        {"w3", &R::w3},         {"w4", &R::w4},
                                        {"w1_cmd", &R::w1_cmd}, {"w2_cmd", &R::w2_cmd},
                                        {"w3_cmd", &R::w3_cmd}, {"w4_cmd", &R::w4_cmd}};
    const std::string data = series_file(r.trace, series, opt.buckets,
                                         "rotor speeds [rad/s] of " + r.case_spec.name);
    Job j;
    j.info.stem = stem;
    j.info.title = fmt::format("Rotor speeds, {}{}", r.case_spec.name,
                               i < 3 ? fig_number_suffix(paper_like, 3 + static_cast<int>(i)) : "");
    j.info.caption = fmt::format(
        "{}Rotor speeds of {} (saturation {}, AWC {}): applied ω1..ω4{}, and the limit "
        "ω_max = {} rad/s (dashed). The gust window is shaded.",
        i < 3 && paper_like ? fmt::format("Fig. {}: ", 3 + i) : "", r.case_spec.name,
        sat ? "on" : "off", r.case_spec.awc ? "on" : "off",
        sat ? " (solid) and commanded (thin dotted, before clipping)"
            : " (commanded = applied: this case does not clip)",
        num(sc.vehicle.rotor_speed_max));
    const double t_zoom = activity_end(runs, sc);
    const bool zoom = t_zoom < t_end;
    j.width = 1000;
    j.height = zoom ? 760 : 560;
    std::string setup = fmt::format("wmax = {}   # rotor_speed_max [rad/s]\n",
                                    num(sc.vehicle.rotor_speed_max));
    for (int k = 0; k < 4; ++k) setup += fmt::format("colour{} = '{}'\n", k + 1, kRotorColours[k]);
    setup += gust_object(sc, t_end);
    setup += fmt::format("t_end = {}   # the run's end [s]\n", num(t_end));
    if (zoom)
      setup += fmt::format("t_zoom = {}   # the lower panel shows 0 <= t <= t_zoom [s]\n", num(t_zoom));
    setup += "set ylabel 'rotor speed [rad/s]'\n"
             "set grid lc rgb '#d8d8d8'\n"
             "set lmargin at screen 0.09; set rmargin at screen 0.80\n";
    j.setup = setup;
    const std::string file = stem + ".dat";
    std::string plot = "plot ";
    bool first = true;
    if (sat)
      for (int k = 1; k <= 4; ++k) {
        plot += fmt::format("{}'{}' index {} using 1:2 with lines lw 0.8 dt 3 lc rgb colour{} "
                            "title 'ω{} commanded'",
                            first ? "" : ", \\\n     ", file, 3 + k, k, k);
        first = false;
      }
    for (int k = 1; k <= 4; ++k) {
      plot += fmt::format("{}'{}' index {} using 1:2 with lines lw 1.4 lc rgb colour{} title 'ω{}'",
                          first ? "" : ", \\\n     ", file, k - 1, k, k);
      first = false;
    }
    plot += ", \\\n     wmax with lines lw 1.5 dt 2 lc rgb 'black' title sprintf('ω_max = %g', wmax)\n";
    std::string p;
    if (zoom) {
      p += "set multiplot title " + gp_quote(j.info.title) + "\n";
      p += "# Upper panel: the whole run\n"
           "set origin 0, 0.62; set size 1, 0.33\nset xrange [0:t_end]\nunset key\nunset xlabel\n"
           "set title 'the whole run'\n" + plot;
      p += "# Lower panel: the start, where the rotors clip\n"
           "set origin 0, 0; set size 1, 0.62\nset xrange [0:t_zoom]\nset xlabel 't [s]'\n"
           "set key at screen 0.99, screen 0.6 right top samplen 2\n"
           "set title sprintf('0 <= t <= %g s', t_zoom)\n" + plot;
      p += "unset multiplot\n";
    } else {
      p += "set title " + gp_quote(j.info.title) + "\nset xrange [0:t_end]\nset xlabel 't [s]'\n"
           "set key at screen 0.99, screen 0.9 right top samplen 2\n" + plot;
    }
    j.plot = p;
    j.data = {{file, data}};
    jobs.push_back(std::move(j));
  }
}

// ---- Figs. 6-7: velocities and Euler angles of the focus case --------------------------------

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
    const char* label;
    const char* a_title;
    const char* d_title;
  };
  auto make = [&](const std::string& stem, const std::string& title, const std::string& caption,
                  const std::string& unit, std::vector<Panel> panels,
                  std::vector<Series> series) {
    Job j;
    j.info = {stem, title, caption};
    j.width = 1000;
    j.height = 820;
    std::string setup = gust_object(sc, t_end);
    setup += fmt::format("t0 = 0; t1 = {}   # the time axis [s]: narrow it to zoom in\n"
                         "set xrange [t0:t1]\n",
                         num(t_end));
    setup += "set grid lc rgb '#d8d8d8'\n"
             "set key inside right top box opaque samplen 2\n";
    setup += "colour_actual = '" + std::string(case_colour(static_cast<std::size_t>(fi))) +
             "'; colour_desired = 'black'\n";
    j.setup = setup;
    const std::string file = stem + ".dat";
    std::string p = fmt::format("set multiplot layout {},1 title {}\n", panels.size(), gp_quote(title));
    for (std::size_t k = 0; k < panels.size(); ++k) {
      const auto& pn = panels[k];
      p += fmt::format("set ylabel '{} [{}]'\n", pn.label, unit);
      p += k + 1 == panels.size() ? "set xlabel 't [s]'\n" : "unset xlabel\n";
      auto index_of = [&](const char* name) {
        for (std::size_t i = 0; i < series.size(); ++i)
          if (series[i].name == name) return i;
        return series.size();
      };
      p += fmt::format(
          "plot '{}' index {} using 1:2 with lines lw 1.5 lc rgb colour_actual title '{}', \\\n"
          "     '{}' index {} using 1:2 with lines lw 1.2 dt 2 lc rgb colour_desired title '{}'\n",
          file, index_of(pn.actual), pn.a_title, file, index_of(pn.desired), pn.d_title);
    }
    p += "unset multiplot\n";
    j.plot = p;
    j.data = {{file, series_file(r.trace, series, opt.buckets, title)}};
    jobs.push_back(std::move(j));
  };
  using R = sim::TraceRow;
  make("fig6_velocities",
       fmt::format("Velocities vs desired, {}{}", r.case_spec.name, fig_number_suffix(paper_like, 6)),
       fmt::format("{}Translational velocities (u, v, w) = (vx, vy, vz) in W of {} (solid) against "
                   "the desired (u_d, v_d, w_d) from the reference filters (dashed). w is positive "
                   "down. The gust window is shaded.",
                   paper_like ? "Fig. 6: " : "", r.case_spec.name),
       "m/s",
       {{"vx", "u_d", "u", "u", "u_d"}, {"vy", "v_d", "v", "v", "v_d"}, {"vz", "w_d", "w", "w", "w_d"}},
       {{"vx", &R::vx}, {"vy", &R::vy}, {"vz", &R::vz}, {"u_d", &R::u_d}, {"v_d", &R::v_d},
        {"w_d", &R::w_d}});
  make("fig7_euler",
       fmt::format("Euler angles vs desired, {}{}", r.case_spec.name, fig_number_suffix(paper_like, 7)),
       fmt::format("{}Euler angles (φ, θ, ψ) of {} (solid) against the commanded (φ_d, θ_d, ψ_d) "
                   "of eq. (52) (dashed). The gust window is shaded.",
                   paper_like ? "Fig. 7: " : "", r.case_spec.name),
       "rad",
       {{"phi", "phi_d", "φ", "φ", "φ_d"}, {"theta", "theta_d", "θ", "θ", "θ_d"},
        {"psi", "psi_d", "ψ", "ψ", "ψ_d"}},
       {{"phi", &R::phi}, {"theta", &R::theta}, {"psi", &R::psi}, {"phi_d", &R::phi_d},
        {"theta_d", &R::theta_d}, {"psi_d", &R::psi_d}});
}

// ---- Timelines --------------------------------------------------------------------------------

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

std::string state_var(int id) { return id < 0 ? fmt::format("colour_m{}", -id) : fmt::format("colour_{}", id); }

/// A timeline figure: one panel per case, one lane per signal, a bar per interval coloured by
/// its state. The time axis ends at t_hi (the end of the activity, see activity_end()).
Job timeline_job(const std::string& stem, const std::string& title, const std::string& caption,
                 const std::vector<Panel>& panels, const std::vector<State>& states,
                 const sim::Scenario& sc, double t_hi, double t_end) {
  Job j;
  j.info = {stem, title, caption};
  j.width = 1000;
  j.height = std::max(320, 90 + 170 * static_cast<int>(panels.size()));
  std::string data = "# lane t_start t_end state: one block per panel (gnuplot index i)\n# states:";
  for (const auto& st : states) data += fmt::format(" {} = {};", st.id, st.label);
  data += "\n";
  for (std::size_t p = 0; p < panels.size(); ++p) {
    if (p) data += "\n\n";
    data += fmt::format("# index {}: {}; lanes", p, panels[p].title);
    for (std::size_t l = 0; l < panels[p].lanes.size(); ++l)
      data += fmt::format(" {} = {}", l + 1, panels[p].lanes[l].label);
    data += "\n";
    bool any = false;
    for (std::size_t l = 0; l < panels[p].lanes.size(); ++l)
      for (const auto& iv : panels[p].lanes[l].iv) {
        data += fmt::format("{} {} {} {}\n", l + 1, num(iv.t0), num(iv.t1), iv.state);
        any = true;
      }
    if (!any) data += "0 NaN NaN 0\n";  // keeps the block
  }
  std::string setup = gust_object(sc, t_end);
  setup += fmt::format(
      "t0 = 0; t1 = {}   # the time axis [s] (the run ends at {} s; nothing is clipped after {})\n",
      num(t_hi), num(t_end), num(t_hi));
  setup += "set xrange [t0:t1]\n"
           "set grid x lc rgb '#d8d8d8'\nset style fill solid 1.0 noborder\n"
           "set key at screen 0.99, screen 0.93 right top samplen 1 box opaque\n"
           "set lmargin at screen 0.08; set rmargin at screen 0.78   # the same for every panel\n";
  for (const auto& st : states)
    setup += fmt::format("{} = '{}'   # state {}: {}\n", state_var(st.id), st.colour, st.id, st.label);
  j.setup = setup;
  std::string p = fmt::format("set multiplot layout {},1 title {}\n", panels.size(), gp_quote(title));
  for (std::size_t k = 0; k < panels.size(); ++k) {
    const auto& lanes = panels[k].lanes;
    std::string tics;
    for (std::size_t l = 0; l < lanes.size(); ++l)
      tics += fmt::format("{}{} {}", l ? ", " : "", gp_quote(lanes[l].label), l + 1);
    std::set<int> present;
    for (const auto& lane : lanes)
      for (const auto& iv : lane.iv) present.insert(iv.state);
    p += fmt::format("set yrange [0.4:{}.6]\nset ytics ({})\n", lanes.size(), tics);
    p += "set title " + gp_quote(panels[k].title + (present.empty() ? ": none" : "")) + "\n";
    p += k + 1 == panels.size() ? "set xlabel 't [s]'\n" : "unset xlabel\n";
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

/// Where the interesting part of the time axis ends: after the last rotor clipping of any case
/// and the gust, with a margin, rounded up; the run's end when that is most of the run.
double activity_end(const std::vector<sim::RunResult>& runs, const sim::Scenario& sc) {
  const double t_end = end_time(runs, sc);
  double last = sc.wind.enabled && sc.wind.magnitude_N > 0.0 ? sc.wind.t_end_s : 0.0;
  for (const auto& r : runs)
    for (int m = 0; m < 4; ++m)
      for (const auto& iv : intervals(times_of(r.trace), rotor_state(r.trace, m, sc.vehicle.rotor_speed_max),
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
      pn.lanes.push_back({fmt::format("ω{}", m + 1),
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
      panels, {{1, "ω_cmd > ω_max", "#d62728", 0.32}, {-1, "ω²_cmd < 0", "#1f77b4", 0.32}}, sc,
      activity_end(runs, sc), end_time(runs, sc)));
}

/// The Remark 1/2 regime timeline, when the trace has the regime columns (docs/trace.md).
void regime_timeline(std::vector<Job>& jobs, const sim::Scenario& sc,
                     const std::vector<sim::RunResult>& runs) {
  const char* const chan[4] = {"T", "tau1", "tau2", "tau3"};
  const char* const label[4] = {"T", "τ1", "τ2", "τ3"};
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
      {{1, "sector (16)/(34) holds", "#ff9f1c", 0.32}, {2, "Remark 1/2 regime", "#d62728", 0.32},
       {3, "online condition fails", "#202020", 0.1}},
      sc, activity_end(runs, sc), end_time(runs, sc)));
}

std::vector<Job> plan_jobs(const sim::Scenario& sc, const std::vector<sim::RunResult>& runs,
                           const ReportOptions& opt) {
  std::vector<Job> jobs;
  fig2(jobs, sc, runs);
  rotors(jobs, sc, runs, opt);
  tracking(jobs, sc, runs, opt);
  saturation_timeline(jobs, sc, runs);
  regime_timeline(jobs, sc, runs);
  return jobs;
}

std::string tsv_field(std::string s) {
  for (char& c : s)
    if (c == '\t' || c == '\n' || c == '\r') c = ' ';
  return s;
}

std::string log_tail(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  std::string s;
  for (std::size_t i = lines.size() > 6 ? lines.size() - 6 : 0; i < lines.size(); ++i)
    s += "\n    " + lines[i];
  return s;
}

}  // namespace

std::string gp_quote(const std::string& s) {
  std::string o = "'";
  for (char c : s) {
    if (c == '\'') o += "''";
    else if (static_cast<unsigned char>(c) < 0x20) o += ' ';
    else o += c;
  }
  return o + "'";
}

std::string file_slug(const std::string& name) {
  std::string s;
  for (char c : name)
    s.push_back(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_' ? c : '_');
  if (s.empty() || s[0] == '.' || s[0] == '-') s = "case_" + s;
  return s;
}

int focus_case(const std::vector<sim::RunResult>& runs) {
  for (int i = static_cast<int>(runs.size()) - 1; i >= 0; --i)
    if (runs[i].case_spec.awc) return i;
  return static_cast<int>(runs.size()) - 1;
}

std::vector<FigureInfo> plan_figures(const sim::Scenario& sc,
                                     const std::vector<sim::RunResult>& runs) {
  std::vector<FigureInfo> out;
  for (const auto& j : plan_jobs(sc, runs, ReportOptions{})) out.push_back(j.info);
  return out;
}

FigureOutcome render_figures(const std::string& fig_dir, const std::string& gnuplot_exe,
                             const sim::Scenario& sc, const std::vector<sim::RunResult>& runs,
                             const ReportOptions& opt) {
  FigureOutcome res;
  io::make_directories(fig_dir);
  const std::vector<Job> jobs = plan_jobs(sc, runs, opt);
  std::set<std::string> written;
  std::vector<ProcessSpec> specs;
  for (const auto& j : jobs) {
    for (const auto& d : j.data)
      if (written.insert(d.first).second) {
        io::write_file_atomic(fig_dir + "/" + d.first, d.second);
        res.files.push_back(d.first);
      }
    const std::string gp = j.info.stem + ".gp";
    io::write_file_atomic(fig_dir + "/" + gp, script_text(j, sc, opt));
    res.files.push_back(gp);
    // Old outputs of this figure go first (every format, not only those requested), so no
    // stale file is left beside the new script and data.
    for (const char* ext : {"png", "svg", "pdf", "log"}) {
      std::error_code ec;
      std::filesystem::remove(fig_dir + "/" + j.info.stem + "." + ext, ec);
    }
    specs.push_back({gnuplot_exe, {gp}, fig_dir, fig_dir + "/" + j.info.stem + ".log"});
  }
  int jobs_n = opt.jobs;
  if (jobs_n <= 0) jobs_n = std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, 4);
  const std::vector<int> rc = specs.empty() ? std::vector<int>{} : run_processes(specs, jobs_n);
  std::string index;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const auto& info = jobs[i].info;
    std::vector<std::string> missing;
    for (auto f : opt.formats) {
      const std::string file = info.stem + "." + extension(f);
      std::error_code ec;
      const auto size = std::filesystem::file_size(fig_dir + "/" + file, ec);
      if (ec || size == 0) missing.push_back(file);
      else res.files.push_back(file);
    }
    const std::string log = fig_dir + "/" + info.stem + ".log";
    if (rc[i] != 0 || !missing.empty()) {
      res.warnings.push_back(fmt::format(
          "figure {} failed (gnuplot exit status {}{}); see {}{}", info.stem, rc[i],
          missing.empty() ? "" : ", missing " + fmt::format("{}", fmt::join(missing, ", ")), log,
          log_tail(log)));
      continue;
    }
    std::error_code ec;
    if (std::filesystem::file_size(log, ec) == 0 && !ec) std::filesystem::remove(log, ec);
    else if (!ec) res.files.push_back(info.stem + ".log");  // gnuplot warnings
    res.figures.push_back(info);
    index += tsv_field(info.stem) + "\t" + tsv_field(info.title) + "\t" + tsv_field(info.caption) + "\n";
  }
  io::write_file_atomic(fig_dir + "/index.tsv", index);
  res.files.push_back("index.tsv");
  return res;
}

std::vector<FigureInfo> read_figure_index(const std::string& fig_dir) {
  std::vector<FigureInfo> out;
  std::ifstream in(fig_dir + "/index.tsv");
  if (in) {
    for (std::string line; std::getline(in, line);) {
      if (line.empty()) continue;
      FigureInfo f;
      std::stringstream ss(line);
      std::getline(ss, f.stem, '\t');
      std::getline(ss, f.title, '\t');
      std::getline(ss, f.caption);
      if (!f.stem.empty()) out.push_back(f);
    }
    return out;
  }
  std::error_code ec;
  std::set<std::string> stems;
  for (const auto& e : std::filesystem::directory_iterator(fig_dir, ec)) {
    const auto ext = e.path().extension().string();
    if (ext == ".svg" || ext == ".png") stems.insert(e.path().stem().string());
  }
  for (const auto& s : stems) out.push_back({s, s, ""});
  return out;
}

}  // namespace awquad::report
