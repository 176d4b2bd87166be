/// @file Fig. 2: the trajectories of all cases in 3D and seen from above.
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

/// The axes of the top view [m] in W: the bounding box of the paths, start, goal and the
/// footprints of the obstacles in the view box (those near the paths), grown by a margin of
/// 4 % of its larger side (at least 0.15 m).
struct TopRange {
  double x0, x1, y0, y1, margin;
};
TopRange top_range(const sim::Scenario& sc, const std::vector<sim::RunResult>& runs,
                   const std::vector<std::size_t>& with_trace, const Box3& vb) {
  double x0 = std::min(sc.start_W.x(), sc.goal_W.x()), x1 = std::max(sc.start_W.x(), sc.goal_W.x());
  double y0 = std::min(sc.start_W.y(), sc.goal_W.y()), y1 = std::max(sc.start_W.y(), sc.goal_W.y());
  auto add = [&](double x, double y) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
  };
  for (std::size_t i : with_trace)
    for (const auto& row : runs[i].trace) add(row.x, row.y);
  for (const auto& o : sc.obstacles)
    for (const auto& q : footprint(o, vb)) add(q[0], q[1]);
  const double margin = std::max(0.15, 0.04 * std::max(x1 - x0, y1 - y0));
  return {x0 - margin, x1 + margin, y0 - margin, y1 + margin, margin};
}

/// What the two views of Fig. 2 share: the data files, the cases drawn (those with a trace),
/// their line styles and legend titles, the kinds of terminal event, the view box.
struct Fig2Data {
  Box3 vb;
  double diag = 0.0;                                      ///< the view box's diagonal [m]
  std::vector<std::size_t> with_trace;                    ///< the cases drawn, in output order
  std::string traj, wire, surf, top_fp, markers, events;  ///< the data files' contents
  int n_surf = 0, n_top = 0, n_wire = 0;  ///< surface grids, footprints, wireframe polylines
  std::vector<std::string> event_kinds;
  std::string ranges;                                      ///< the view box as gnuplot variables
  std::string colours;                                     ///< the cases' line styles (11, 12, ...)
  std::vector<std::pair<std::string, std::string>> names;  ///< case0, case1, ...: legend titles
};

/// Trajectories: one block per case (index i), columns t x y z h (altitude h = -z, up); sets
/// d.with_trace.
void trajectories_file(Fig2Data& d, const std::vector<sim::RunResult>& runs) {
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const auto& t = runs[i].trace;
    if (t.empty()) continue;
    if (!d.with_trace.empty()) d.traj += "\n\n";
    d.traj += fmt::format(
        "# index {}: case {} of the scenario (its name: case{} in the scripts)\n"
        "# t x y z h [s, m]: h = -z is the altitude (W is z down)\n",
        d.with_trace.size(), i + 1, d.with_trace.size());
    for (std::size_t k : path_rows(t, 1e-3 * d.diag))
      d.traj += fmt::format("{} {} {} {} {}\n", num(t[k].t), num(t[k].x), num(t[k].y), num(t[k].z),
                            num(-t[k].z));
    d.with_trace.push_back(i);
  }
}

/// Obstacles: wireframe polylines (blank-line separated), pm3d surfaces (index per grid),
/// footprints (index per obstacle).
void obstacle_files(Fig2Data& d, const sim::Scenario& sc) {
  d.wire = "# obstacle wireframes: x y z h (h = -z), one polyline per block\n";
  d.surf = "# obstacle surfaces: x y z h (h = -z) grids for pm3d, one grid per index\n";
  d.top_fp = "# obstacle footprints seen from above: x y, one polygon per index\n";
  for (const auto& o : sc.obstacles) {
    for (const auto& line : wireframe(o, d.vb)) {
      for (const Vec3& p : line)
        d.wire += fmt::format("{} {} {} {}\n", num(p.x()), num(p.y()), num(p.z()), num(-p.z()));
      d.wire += "\n";
      ++d.n_wire;
    }
    for (const auto& grid : surface_grids(o, d.vb)) {
      if (d.n_surf++) d.surf += "\n\n";
      for (const auto& row : grid) {
        for (const Vec3& p : row)
          d.surf += fmt::format("{} {} {} {}\n", num(p.x()), num(p.y()), num(p.z()), num(-p.z()));
        d.surf += "\n";
      }
    }
    const auto fp = footprint(o, d.vb);
    if (!fp.empty()) {
      if (d.n_top++) d.top_fp += "\n\n";
      for (const auto& p : fp) d.top_fp += fmt::format("{} {}\n", num(p[0]), num(p[1]));
    }
  }
}

/// Start (index 0) and goal (index 1): x y z h.
std::string markers_file(const sim::Scenario& sc) {
  return fmt::format(
      "# index 0: start, index 1: goal (x y z h, h = -z)\n{} {} {} {}\n\n\n{} {} {} {}\n",
      num(sc.start_W.x()), num(sc.start_W.y()), num(sc.start_W.z()), num(-sc.start_W.z()),
      num(sc.goal_W.x()), num(sc.goal_W.y()), num(sc.goal_W.z()), num(-sc.goal_W.z()));
}

/// Where runs ended early: one index per kind of terminal event (collision, flip, ...), a
/// row per case that ended so (x y z h at its last row), drawn as a cross with a legend entry.
void events_file(Fig2Data& d, const std::vector<sim::RunResult>& runs) {
  d.events = "# terminal events: one index per kind, x y z h (h = -z) of each run's end\n";
  for (std::size_t i : d.with_trace) {
    const std::string e = terminal_event(runs[i]);
    if (!e.empty() &&
        std::find(d.event_kinds.begin(), d.event_kinds.end(), e) == d.event_kinds.end())
      d.event_kinds.push_back(e);
  }
  for (std::size_t e = 0; e < d.event_kinds.size(); ++e) {
    d.events += fmt::format("{}# index {}: {}\n", e ? "\n\n" : "", e, d.event_kinds[e]);
    for (std::size_t i : d.with_trace)
      if (terminal_event(runs[i]) == d.event_kinds[e]) {
        const auto& b = runs[i].trace.back();
        d.events += fmt::format("{} {} {} {}   # case {}\n", num(b.x), num(b.y), num(b.z),
                                num(-b.z), i + 1);
      }
  }
}

/// The view box as gnuplot variables.
std::string view_ranges(const Box3& vb) {
  return fmt::format(
      "# The view box [m] in W. The plot axes are (y, x, altitude h = -z): with z down, (y, x, h)\n"
      "# is right-handed, so the picture is not mirrored (x points up the page seen from above).\n"
      "x0 = {}; x1 = {}; y0 = {}; y1 = {}; alt0 = {}; alt1 = {}\n",
      num(vb.lo.x()), num(vb.hi.x()), num(vb.lo.y()), num(vb.hi.y()), num(-vb.hi.z()),
      num(-vb.lo.z()));
}

/// The legend title of drawn case j: its display name, and when its path lies on an earlier
/// one's (within a line width) which one (the later one is drawn dashed over it: every case
/// has its own dash pattern).
std::string case_title(const Fig2Data& d, const std::vector<sim::RunResult>& runs, std::size_t j) {
  const auto& tj = runs[d.with_trace[j]].trace;
  std::string title = display_name(runs[d.with_trace[j]].case_spec.name);
  for (std::size_t e = 0; e < j; ++e) {
    const auto& te = runs[d.with_trace[e]].trace;
    if (te.size() != tj.size()) continue;
    double dmax = 0.0;
    for (std::size_t k = 0; k < tj.size(); ++k)
      dmax = std::max(dmax,
                      (Vec3(tj[k].x, tj[k].y, tj[k].z) - Vec3(te[k].x, te[k].y, te[k].z)).norm());
    if (!(dmax <= 2e-3 * d.diag)) continue;
    const std::string other = display_name(runs[d.with_trace[e]].case_spec.name);
    const std::string short_other = other.substr(0, other.find(':'));
    title += dmax == 0.0
                 ? " (identical to " + short_other + ")"
                 : fmt::format(" (within {:.0f} mm of {})", std::ceil(1e3 * dmax), short_other);
    break;
  }
  return title;
}

/// The cases' line styles (d.colours) and legend titles (d.names).
void case_styles(Fig2Data& d, const std::vector<sim::RunResult>& runs) {
  d.colours = "# The line styles of the cases (11, 12, ...): colour and dash pattern\n";
  for (std::size_t j = 0; j < d.with_trace.size(); ++j) {
    d.names.emplace_back(fmt::format("case{}", j), case_title(d, runs, j));
    d.colours +=
        fmt::format("set style line {} lw 1.2 lc rgb '{}' dt {}   # case {}\n", 11 + j,
                    case_colour(d.with_trace[j]), case_dash(d.with_trace[j]), d.with_trace[j] + 1);
  }
}

Fig2Data fig2_data(const sim::Scenario& sc, const std::vector<sim::RunResult>& runs) {
  Fig2Data d;
  d.vb = view_box(sc, runs);
  d.diag = (d.vb.hi - d.vb.lo).norm();
  trajectories_file(d, runs);
  obstacle_files(d, sc);
  d.markers = markers_file(sc);
  events_file(d, runs);
  d.ranges = view_ranges(d.vb);
  case_styles(d, runs);
  return d;
}

/// The plot clauses of the terminal events (a cross each kind, in the legend).
std::string event_plots(const Fig2Data& d, bool three_d) {
  std::string p;
  for (std::size_t e = 0; e < d.event_kinds.size(); ++e)
    p += fmt::format(
        ", \\\n     'fig2_events.dat' index {} using 2:1{} with points pt 2 ps 1.6 lw "
        "1.5 lc rgb 'black' title {}",
        e, three_d ? ":4" : "", gp_quote(d.event_kinds[e]));
  return p;
}

/// The plot clauses of the trajectories (line styles 11, 12, ...; titles case0, case1, ...).
std::string traj_plots(const Fig2Data& d, bool three_d) {
  std::string p;
  for (std::size_t j = 0; j < d.with_trace.size(); ++j)
    p += fmt::format(
        ", \\\n     'fig2_trajectories.dat' index {} using 3:2{} with lines ls {} "
        "title case{} noenhanced",
        j, three_d ? ":5" : "", 11 + j, j);
  return p;
}

/// Start and goal are labelled beside their markers (not in the legend).
std::string marker_labels(const sim::Scenario& sc, bool three_d) {
  std::string l;
  const Vec3* pts3[2] = {&sc.start_W, &sc.goal_W};
  const char* what[2] = {"start", "goal"};
  for (int m = 0; m < 2; ++m)
    l += fmt::format("set label {} '{}' at first {}, {}{} offset 0.7, 0 front\n", m + 1, what[m],
                     num(pts3[m]->y()), num(pts3[m]->x()),
                     three_d ? ", " + num(-pts3[m]->z()) : std::string());
  return l;
}

/// The start and goal markers (circle, star), the last clauses of both views' plots.
std::string marker_plots(bool three_d) {
  const char* u = three_d ? "2:1:4" : "2:1";
  return fmt::format(
      ", \\\n     'fig2_markers.dat' index 0 using {} with points pt 7 ps 0.7 lc rgb 'black' "
      "notitle"
      ", \\\n     'fig2_markers.dat' index 1 using {} with points pt 3 ps 1.1 lw 1 lc rgb "
      "'black' notitle\n",
      u, u);
}

/// Fig. 2 in 3D: the solids and the floor shadows of the paths, then over them the wireframes,
/// paths, events and markers, in one view.
Job fig2_3d(const sim::Scenario& sc, const Fig2Data& d) {
  const double sx = d.vb.hi.y() - d.vb.lo.y(), sy = d.vb.hi.x() - d.vb.lo.x(),
               sz = d.vb.hi.z() - d.vb.lo.z();
  auto step = [](double span) { return nice_step(span, 5); };
  Job j;
  j.info = {
      "fig2_trajectories_3d", "Trajectories in 3D",
      "Fig. 2: the trajectories of all cases in 3D with the obstacles (solids with a "
      "wireframe, all drawn alike), start (circle) and goal (star); a cross marks where a "
      "run ended early (collision, flip, ...). The vertical axis points up; its ticks read z, "
      "the world frame's z-down coordinate (so z falls as the vehicle climbs); the "
      "horizontal axes are y and x, which with up on the page is the world unmirrored. Paths are "
      "drawn over the solids."};
  j.size = {3.5, 3.1};
  j.names = d.names;
  j.setup = d.ranges + d.colours +
            "set xrange [y0:y1]   # the horizontal plot axes are W y, then W x\n"
            "set yrange [x0:x1]\n"
            "set zrange [alt0:alt1]\n"
            "set xyplane at alt0\n"
            "set view 62, 32, 1.3 # rotation about x, then z [deg], and zoom: turn the view here\n"
            "set view equal xyz   # equal scales on the three axes\n"
            "unset mxtics; unset mytics; unset mztics\n"
            "set key at screen 0.01, screen 0.99 left top reverse Left box opaque\n"
            "# The plot fills the canvas less a margin on each side, so that no label is cut\n"
            "set lmargin 0; set rmargin 0; set tmargin 0; set bmargin 0\n"
            "set origin 0.09, -0.05; set size 0.85, 1.02\n"
            "# The solids: opaque, one shade, hidden surfaces removed (pm3d depthorder), so\n"
            "# that overlapping obstacles look alike\n"
            "obstacle_colour = '#d3d7dc'\n"
            "set style fill solid 1.0 noborder\n"
            "set pm3d depthorder\nunset colorbox\n";
  // Two layers with one view: the axes and the solids, then the wireframes, paths and markers
  // over them (gnuplot draws depth-sorted pm3d after the lines of the same plot).
  const std::string axes = fmt::format(
      "set border 31 lw 0.5   # the floor box and the vertical axis\n"
      "set xtics {} offset 0, -0.2 out nomirror; set ytics {} offset 0.3, -0.2 out nomirror\n"
      "{}"
      "set grid x y z vertical lw 0.35 lc rgb '#dcdcdc'\n"
      "# Axis labels beside their tick labels, inside the canvas\n"
      "set xlabel 'y [m]' offset 0, -0.4\nset ylabel 'x [m]' offset 0.5, -0.5\n"
      "set zlabel 'z [m] (down)' rotate parallel offset -0.6, 0\n",
      num(step(sx)), num(step(sy)), z_down_tics(-d.vb.hi.z(), -d.vb.lo.z(), step(sz)));
  std::string p =
      "set multiplot\n# Layer 1: the axes, the shadows of the paths on the floor, the solids\n" +
      axes + "unset label\nunset key\nsplot NaN notitle";
  if (d.n_surf)
    p += ", \\\n     'fig2_obstacles_surface.dat' using 2:1:4 with pm3d fillcolor rgb "
         "obstacle_colour notitle";
  for (std::size_t k = 0; k < d.with_trace.size(); ++k)
    p += fmt::format(
        ", \\\n     'fig2_trajectories.dat' index {} using 3:2:(alt0) with lines "
        "lw 0.6 dt 1 lc rgb '#c8c8c8' notitle",
        k);
  p += "\n# Layer 2: the same view without axes: wireframes, paths, markers, legend\n"
       "unset border; unset xtics; unset ytics; unset ztics; unset grid\n"
       "unset xlabel; unset ylabel; unset zlabel\nset key\n" +
       marker_labels(sc, true) + "splot NaN notitle";
  if (d.n_wire)
    p += ", \\\n     'fig2_obstacles_wire.dat' using 2:1:4 with lines lw 0.3 dt 1 lc rgb "
         "'#6b7078' notitle";
  p += traj_plots(d, true);
  p += event_plots(d, true);
  p += marker_plots(true);
  p += "unset multiplot\n";
  j.plot = p;
  j.data = {{"fig2_trajectories.dat", d.traj}, {"fig2_markers.dat", d.markers}};
  if (!d.event_kinds.empty()) j.data.emplace_back("fig2_events.dat", d.events);
  if (d.n_wire) j.data.emplace_back("fig2_obstacles_wire.dat", d.wire);
  if (d.n_surf) j.data.emplace_back("fig2_obstacles_surface.dat", d.surf);
  return j;
}

/// Fig. 2 seen from above: footprints, paths, events and markers at equal scales, the legend
/// below the axes.
Job fig2_top(const sim::Scenario& sc, const std::vector<sim::RunResult>& runs, const Fig2Data& d) {
  Job j;
  j.info = {
      "fig2_trajectories_top", "Trajectories seen from above",
      "Fig. 2, top view: the trajectories seen from above (x up the page, y to the right, "
      "as the z-down world looks from above), obstacle footprints shaded, start (circle) and goal "
      "(star); a cross marks where a run ended early. The axes fit the paths and the "
      "obstacles near them, at equal scales."};
  j.names = d.names;
  // The axes fit what is drawn (paths, start, goal, the footprints of the obstacles near the
  // paths, clipped to the view box) with a small margin; the legend is below the axes.
  const TopRange tr = top_range(sc, runs, d.with_trace, d.vb);
  const double tx = tr.y1 - tr.y0, ty = tr.x1 - tr.x0;
  // The axes box: 3.5 in wide less the margins, its height from the equal scales; when that
  // would be too tall, the box narrows instead (the width stays one column).
  const double left = 0.50, right = 0.10, top = 0.07, bottom = 0.38;
  const int key_entries =
      static_cast<int>(d.with_trace.size() + d.event_kinds.size()) + (d.n_top ? 1 : 0);
  const double key_h = 0.105 * key_entries + 0.08;  // one entry a line
  double box_w = 3.5 - left - right, box_h = box_w * ty / tx;
  const double max_box_h = 4.2;
  if (box_h > max_box_h) {
    box_w *= max_box_h / box_h;
    box_h = max_box_h;
  }
  j.size = {3.5, top + box_h + bottom + key_h};
  const double box_left = left + 0.5 * (3.5 - left - right - box_w);  // centred when narrowed
  j.setup = d.ranges + d.colours +
            fmt::format(
                "# The axes: the paths and the obstacles near them, a margin of {} m\n"
                "x0 = {}; x1 = {}; y0 = {}; y1 = {}\n",
                num(tr.margin), num(tr.x0), num(tr.x1), num(tr.y0), num(tr.y1)) +
            "set xrange [y0:y1]   # seen from above (z down): y to the right, x up the page\n"
            "set yrange [x0:x1]\n"
            "set size ratio -1    # equal scales\n"
            "set xlabel 'y [m]'\nset ylabel 'x [m]'\n" +
            fmt::format("key_h = {}   # the legend's height below the axes [in]\n", num(key_h)) +
            "set key at screen 0.5, screen 0.02/height_in center bottom vertical reverse Left\n" +
            marker_labels(sc, false) +
            fmt::format("set lmargin at screen {}/width_in; set rmargin at screen {}/width_in\n",
                        num(box_left), num(box_left + box_w)) +
            fmt::format(
                "set bmargin at screen ({} + key_h)/height_in; set tmargin at screen 1 - "
                "{}/height_in\n",
                num(bottom), num(top));
  std::string p = "plot ";
  if (d.n_top)
    p += fmt::format(
        "for [i=0:{}] 'fig2_obstacles_top.dat' index i using 2:1 with filledcurves "
        "closed fillcolor rgb '#b9bec5' fillstyle solid 0.6 border lc rgb '#6b7078' "
        "lw 0.5 dt 1 title (i == 0 ? 'obstacle' : '')",
        d.n_top - 1);
  else
    p += "NaN notitle";
  p += traj_plots(d, false);
  p += event_plots(d, false);
  p += marker_plots(false);
  j.plot = p;
  j.data = {{"fig2_trajectories.dat", d.traj}, {"fig2_markers.dat", d.markers}};
  if (!d.event_kinds.empty()) j.data.emplace_back("fig2_events.dat", d.events);
  if (d.n_top) j.data.emplace_back("fig2_obstacles_top.dat", d.top_fp);
  return j;
}

}  // namespace

void fig2(std::vector<Job>& jobs, const sim::Scenario& sc,
          const std::vector<sim::RunResult>& runs) {
  const Fig2Data d = fig2_data(sc, runs);
  jobs.push_back(fig2_3d(sc, d));
  jobs.push_back(fig2_top(sc, runs, d));
}

}  // namespace awquad::report::fig
