// The figures as a reader of a control journal sees them, checked on the scripts and data that
// render_figures() writes (gnuplot is not run: "true" stands in): altitude, labels inside the
// canvas, obstacles drawn alike, axes fitted to the data, runs that end at their terminal event
// with a marker, labelled panels, legends outside the data range, signed roots named, and dash
// patterns that survive the PNG.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "awquad/plot/style.hpp"
#include "awquad/plot/process.hpp"
#include "awquad/io/scenario_file.hpp"
#include "awquad/report/figures.hpp"
#include "awquad/report/geometry.hpp"
#include "test_support.hpp"

namespace awquad::report {
namespace {

namespace fs = std::filesystem;
using test::read_file;

/// The paper scenario run to 5.5 s: case 2 (saturation, no AWC) collides at about 5.0 s,
/// cases 1 and 3 fly on. Run once.
const sim::Scenario& collision_scenario() {
  static const sim::Scenario sc = io::paper_scenario({{"simulation.duration", "5.5"}});
  return sc;
}
const std::vector<sim::RunResult>& collision_runs() {
  static const std::vector<sim::RunResult> runs = test::run_all_cases(collision_scenario());
  return runs;
}

/// The figures folder of the 5.5 s run (scripts and data; no gnuplot), written once per process
/// (under the build tree's test output; removed at exit).
const std::string& figures_dir() {
  static const std::string dir = [] {
    // One folder per process: ctest runs the tests of this file in parallel processes.
    const std::string d = test::fresh_dir("figure_review_" + std::to_string(::getpid()));
    render_figures(d, plot::find_executable("true"), collision_scenario(), collision_runs(),
                   ReportOptions{});
    static const struct Cleanup {
      std::string dir;
      ~Cleanup() {
        std::error_code ec;
        fs::remove_all(dir, ec);
      }
    } cleanup{d};
    return d;
  }();
  return dir;
}
std::string file(const std::string& name) { return read_file(figures_dir() + "/" + name); }

/// The data rows (numbers) of index block `index` of a gnuplot data file.
std::vector<std::vector<double>> block(const std::string& text, int index) {
  std::vector<std::vector<double>> rows;
  std::istringstream in(text);
  int blank = 0, at = 0;
  bool started = false;
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) {
      ++blank;
      continue;
    }
    if (line[0] == '#') continue;
    if (started && blank >= 2) ++at;
    blank = 0;
    started = true;
    if (at != index) continue;
    std::istringstream ls(line.substr(0, line.find('#')));
    std::vector<double> v;
    for (double x; ls >> x;) v.push_back(x);
    rows.push_back(v);
  }
  return rows;
}

/// The number after "name = " on the last line of the script that assigns it.
double assigned(const std::string& script, const std::string& name) {
  double v = std::numeric_limits<double>::quiet_NaN();
  std::istringstream in(script);
  for (std::string line; std::getline(in, line);) {
    for (std::size_t p = line.find(name + " = "); p != std::string::npos;
         p = line.find(name + " = ", p + 1))
      if (p == 0 || line[p - 1] == ' ' || line[p - 1] == ';')
        v = std::stod(line.substr(p + name.size() + 3));
  }
  return v;
}

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(FigureReview, TheRunEndsInACollisionOfCase2) {
  const auto& runs = collision_runs();
  ASSERT_EQ(runs.size(), 3u);
  EXPECT_EQ(runs[1].metrics.outcome, sim::Outcome::Collision);
  EXPECT_LT(runs[1].trace.back().t, 5.4);
  EXPECT_NE(runs[0].metrics.outcome, sim::Outcome::Collision);
}

TEST(FigureReview, Fig2PlotsTheAltitudeColumnHEqualToMinusZ) {
  const std::string traj = file("fig2_trajectories.dat");
  for (int i = 0; i < 3; ++i) {
    const auto rows = block(traj, i);
    ASSERT_GT(rows.size(), 10u);
    for (const auto& r : rows) {
      ASSERT_EQ(r.size(), 5u) << "t x y z h";
      EXPECT_EQ(r[4], -r[3]);
    }
  }
  const std::string gp = file("fig2_trajectories_3d.gp");
  EXPECT_NE(gp.find("'fig2_trajectories.dat' index 0 using 3:2:5 "), std::string::npos);
  EXPECT_EQ(gp.find("(-$"), std::string::npos)
      << "the altitude is a data column, not -z in the script";
  // Up on the page is up in the world (h = -z), and the ticks read z itself, as the scenario
  // file and the paper give it: no negative "altitude" axis.
  EXPECT_NE(gp.find("set zlabel 'z [m] (down)'"), std::string::npos);
  EXPECT_EQ(gp.find("zlabel 'altitude"), std::string::npos) << "the label reads as a negative altitude";
  const auto zt = gp.find("set ztics out nomirror (");
  ASSERT_NE(zt, std::string::npos);
  const std::string tics = gp.substr(zt, gp.find('\n', zt) - zt);
  int n_tics = 0;
  for (std::size_t q = tics.find('\''); q != std::string::npos; q = tics.find('\'', q + 1)) {
    const auto close = tics.find('\'', q + 1);
    ASSERT_NE(close, std::string::npos);
    const double label = std::stod(tics.substr(q + 1, close - q - 1));
    const double pos = std::stod(tics.substr(close + 1));
    EXPECT_EQ(label, pos == 0.0 ? 0.0 : -pos) << tics;
    EXPECT_GE(label, 0.0) << "the paper's flight is below the origin: z > 0 " << tics;
    ++n_tics;
    q = close;
  }
  EXPECT_GE(n_tics, 3) << tics;
  for (const char* f :
       {"fig2_markers.dat", "fig2_obstacles_wire.dat", "fig2_obstacles_surface.dat"}) {
    const auto rows = block(file(f), 0);
    ASSERT_FALSE(rows.empty()) << f;
    EXPECT_EQ(rows[0].size(), 4u) << f << ": x y z h";
    EXPECT_EQ(rows[0][3], -rows[0][2]) << f;
  }
}

TEST(FigureReview, Fig2In3DKeepsItsAxisLabelsInsideTheCanvas) {
  const std::string gp = file("fig2_trajectories_3d.gp");
  // The plot sits in [origin, origin + size] of the canvas: room on the left for the altitude
  // label and on the right for the x label (it was cut at origin 0.11 + size 0.91).
  const auto o = gp.find("set origin ");
  ASSERT_NE(o, std::string::npos);
  double ox = 0, oy = 0, sx = 0, sy = 0;
  ASSERT_EQ(
      std::sscanf(gp.c_str() + o, "set origin %lf, %lf; set size %lf, %lf", &ox, &oy, &sx, &sy), 4);
  EXPECT_GE(ox, 0.08);
  EXPECT_LE(ox + sx, 0.95);
  for (const char* label : {"set xlabel 'y [m]' offset", "set ylabel 'x [m]' offset",
                            "set zlabel 'z [m] (down)' rotate parallel offset"})
    EXPECT_NE(gp.find(label), std::string::npos) << label;
}

TEST(FigureReview, Fig2In3DDrawsEveryObstacleAlike) {
  const std::string gp = file("fig2_trajectories_3d.gp");
  // Translucent solids darken where two overlap in the view: one looked darker, unexplained.
  EXPECT_EQ(gp.find("transparent"), std::string::npos);
  EXPECT_NE(gp.find("set style fill solid 1.0 noborder"), std::string::npos);
  EXPECT_NE(gp.find("set pm3d depthorder"), std::string::npos);
  EXPECT_EQ(count(gp, "'fig2_obstacles_surface.dat'"), 1u)
      << "one plot, one colour, for all solids";
  EXPECT_NE(
      gp.find("'fig2_obstacles_surface.dat' using 2:1:4 with pm3d fillcolor rgb obstacle_colour"),
      std::string::npos);
}

TEST(FigureReview, TopViewAxesFitThePathsAndNearObstaclesWithASmallMargin) {
  const auto& sc = collision_scenario();
  const auto& runs = collision_runs();
  double x0 = std::min(sc.start_W.x(), sc.goal_W.x()), x1 = std::max(sc.start_W.x(), sc.goal_W.x());
  double y0 = std::min(sc.start_W.y(), sc.goal_W.y()), y1 = std::max(sc.start_W.y(), sc.goal_W.y());
  for (const auto& r : runs)
    for (const auto& row : r.trace)
      x0 = std::min(x0, row.x), x1 = std::max(x1, row.x), y0 = std::min(y0, row.y),
      y1 = std::max(y1, row.y);
  const Box3 vb = view_box(sc, runs);
  for (const auto& o : sc.obstacles)
    for (const auto& q : footprint(o, vb))
      x0 = std::min(x0, q[0]), x1 = std::max(x1, q[0]), y0 = std::min(y0, q[1]),
      y1 = std::max(y1, q[1]);
  const std::string gp = file("fig2_trajectories_top.gp");
  const double span = std::max(x1 - x0, y1 - y0), most = std::max(0.15, 0.05 * span);
  const std::pair<const char*, double> edges[] = {{"x0", x0 - assigned(gp, "x0")},
                                                  {"x1", assigned(gp, "x1") - x1},
                                                  {"y0", y0 - assigned(gp, "y0")},
                                                  {"y1", assigned(gp, "y1") - y1}};
  for (const auto& [name, margin] : edges) {
    EXPECT_GE(margin, 0.0) << name << ": data outside the axes";
    EXPECT_LE(margin, most) << name << ": the axes run past the data";
  }
  EXPECT_NE(gp.find("set size ratio -1"), std::string::npos) << "equal scales";
  EXPECT_NE(gp.find("set key at screen"), std::string::npos) << "the legend is outside the axes";
  EXPECT_EQ(gp.find("set key inside"), std::string::npos);
  // The obstacle outlines are solid (they took the dash patterns of the line types).
  EXPECT_NE(gp.find("border lc rgb '#6b7078' lw 0.5 dt 1"), std::string::npos);
}

TEST(FigureReview, RotorCurvesEndAtTheTerminalEventWhichIsMarked) {
  const auto& r = collision_runs()[1];
  const double t_event = r.trace.back().t;
  const std::string dat = file("fig4_rotors_case2_saturation_no_awc.dat");
  for (int i = 0; i < 8; ++i) {
    const auto rows = block(dat, i);
    ASSERT_FALSE(rows.empty()) << i;
    EXPECT_EQ(rows.back()[0], t_event) << "series " << i << " ends at the collision";
    for (const auto& row : rows) EXPECT_LE(row[0], t_event);
  }
  // No control step runs at the event's row (its speeds read 0): the curves hold the last
  // control step's speeds up to the event instead of dropping to 0.
  const auto w1 = block(dat, 4);  // w1_cmd
  const auto& tr = r.trace;
  // (The data files hold 9 significant digits.)
  EXPECT_NEAR(w1.back()[1], tr[tr.size() - 2].w1_cmd, 1e-6);
  EXPECT_NE(tr.back().w1_cmd, tr[tr.size() - 2].w1_cmd);
  const auto marks = block(dat, 8);
  ASSERT_EQ(marks.size(), 4u) << "one cross per rotor at the event";
  for (std::size_t k = 0; k < 4; ++k) EXPECT_EQ(marks[k][0], t_event);
  EXPECT_NEAR(marks[0][1], tr[tr.size() - 2].w1, 1e-6);
  const std::string gp = file("fig4_rotors_case2_saturation_no_awc.gp");
  EXPECT_NE(gp.find("index 8 using 1:2 with points pt 2"), std::string::npos);
  EXPECT_NE(gp.find("title 'collision'"), std::string::npos) << "the marker has a legend entry";
  // Cases that did not end early get no marker.
  EXPECT_EQ(file("fig3_rotors_case1_no_saturation.gp").find("index 8"), std::string::npos);
  // Fig. 2 marks the same end, in both views.
  const auto ev = block(file("fig2_events.dat"), 0);
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_NEAR(ev[0][0], tr.back().x, 1e-7);
  EXPECT_NEAR(ev[0][1], tr.back().y, 1e-7);
  for (const char* f : {"fig2_trajectories_3d.gp", "fig2_trajectories_top.gp"})
    EXPECT_NE(file(f).find("'fig2_events.dat' index 0"), std::string::npos) << f;
  // The caption says it.
  bool said = false;
  for (const auto& f : plan_figures(collision_scenario(), collision_runs()))
    if (f.stem == "fig4_rotors_case2_saturation_no_awc")
      said = f.caption.find("ends in a collision at t = ") != std::string::npos;
  EXPECT_TRUE(said);
}

TEST(FigureReview, RotorPanelsAreLabelledAndTheLegendDoesNotWidenTheRange) {
  const double wmax = collision_scenario().vehicle.rotor_speed_max;
  for (const char* stem : {"fig3_rotors_case1_no_saturation", "fig4_rotors_case2_saturation_no_awc",
                           "fig5_rotors_case3_saturation_awc"}) {
    SCOPED_TRACE(stem);
    const std::string gp = file(std::string(stem) + ".gp");
    if (gp.find("set multiplot") != std::string::npos) {
      EXPECT_NE(gp.find("set label 20 '(a)'"), std::string::npos);
      EXPECT_NE(gp.find("set label 20 '(b)'"), std::string::npos);
    }
    EXPECT_NE(gp.find("set key at screen"), std::string::npos) << "the legend is above the axes";
    EXPECT_EQ(gp.find("set key inside"), std::string::npos);
    // The y range is that of the data (and w_max), padded by at most 6 % a side.
    const std::string dat = file(std::string(stem) + ".dat");
    double lo = wmax, hi = wmax;
    for (int i = 0; i < 8; ++i)
      for (const auto& row : block(dat, i)) lo = std::min(lo, row[1]), hi = std::max(hi, row[1]);
    const double pad = 0.061 * (hi - lo);
    EXPECT_LE(assigned(gp, "w_hi"), hi + pad);
    EXPECT_GE(assigned(gp, "w_lo"), lo - pad);
  }
}

TEST(FigureReview, SignedRootsAreNamedInTheRotorCaptions) {
  for (const auto& f : plan_figures(collision_scenario(), collision_runs())) {
    if (f.stem.find("rotors") == std::string::npos) continue;
    EXPECT_NE(f.caption.find("signed roots sign(s)·√|s|"), std::string::npos) << f.stem;
  }
}

TEST(FigureReview, CaseDashPatternsAreExplicitDistinctAndScaledInThePng) {
  // Case styles in Fig. 2: solid, then explicit patterns, all different.
  const std::string gp = file("fig2_trajectories_top.gp");
  std::set<std::string> patterns;
  for (int k = 11; k <= 13; ++k) {
    const std::string head = "set style line " + std::to_string(k) + " ";
    const auto p = gp.find(head);
    ASSERT_NE(p, std::string::npos) << head;
    const std::string line = gp.substr(p, gp.find('\n', p) - p);
    const auto d = line.find(" dt ");
    ASSERT_NE(d, std::string::npos) << line;
    const std::string dt = line.substr(d + 4, line.find(' ', d + 4) - d - 4);
    if (k == 11) {
      EXPECT_EQ(dt, "1") << "case 1 solid";
    } else {
      EXPECT_EQ(dt[0], '(') << "an explicit pattern: " << line;
    }
    patterns.insert(dt);
    EXPECT_NE(
        gp.find("ls " + std::to_string(k) + " title case" + std::to_string(k - 11) + " noenhanced"),
        std::string::npos);
  }
  EXPECT_EQ(patterns.size(), 3u);
  // The line types of the common style too, and the PNG scales the dash lengths with the line
  // widths (else explicit patterns shrink to dots at 300 dpi).
  const std::string style = plot::gnuplot_style({3.5, 2.6}, "png");
  std::set<std::string> lt;
  for (std::size_t i = 0; i < 4; ++i) {
    const std::string d = plot::dash_pattern(i);
    EXPECT_NE(style.find(" dt " + d + " "), std::string::npos) << d;
    lt.insert(d);
  }
  EXPECT_EQ(lt.size(), 4u);
  EXPECT_NE(plot::gnuplot_terminals("").find("pngcairo"), std::string::npos);
  EXPECT_NE(plot::gnuplot_terminals("").find("dashlength png_dpi/96.0"), std::string::npos);
  EXPECT_NE(style.find("samplen 3.0"), std::string::npos) << "key samples long enough for a period";
}

}  // namespace
}  // namespace awquad::report
