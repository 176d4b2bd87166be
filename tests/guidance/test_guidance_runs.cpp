// Closed-loop tests of the guidance laws (case 1, no saturation, short scenes): the grid
// planner finds a wall's gap and a corridor it has to discover, knows only what it sensed
// (an obstacle out of the sensor's reach changes nothing, bit for bit), its parameters fail
// with the scenario file's line; the paper's guidance with its terminal mode settles within
// the arrival radius and stays there to the end.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "awquad/io/scenario_file.hpp"
#include "awquad/math/error.hpp"
#include "awquad/sim/closed_loop.hpp"
#include "awquad/world/world.hpp"

namespace awquad::sim {
namespace {

using world::Box;

// The paper's mission (start (0, 1.5, 3), goal (4, 0, 1.1)) without its obstacles and gust.
Scenario scene(const std::vector<world::Obstacle>& obstacles, double duration_s,
               const std::string& kind = "grid_astar") {
  Scenario sc = io::paper_scenario(
      {io::parse_override("obstacles=[]"), io::parse_override("wind.enabled=false"),
       io::parse_override("guidance.kind=\"" + kind + "\""),
       io::parse_override("simulation.duration=" + std::to_string(duration_s))});
  sc.obstacles = obstacles;
  sc.validate();
  return sc;
}

// Walls span the flight's altitudes (z from -2 to 6, z down).
Box wall(double x0, double x1, double y0, double y1) {
  return Box{Vec3(0.5 * (x0 + x1), 0.5 * (y0 + y1), 2.0), Vec3(x1 - x0, y1 - y0, 8.0)};
}

double max_y(const Trace& t) {
  double m = -1e9;
  for (const TraceRow& r : t) m = std::max(m, r.y);
  return m;
}
double min_y(const Trace& t) {
  double m = 1e9;
  for (const TraceRow& r : t) m = std::min(m, r.y);
  return m;
}

// A wall across the way at x = 2 with one 1.2 m gap at y in [2.9, 4.1], off the straight line.
std::vector<world::Obstacle> wall_with_gap() {
  return {wall(1.85, 2.15, -8.0, 2.9), wall(1.85, 2.15, 4.1, 12.0)};
}

TEST(GridPlannerRuns, FindsTheGapInAWall) {
  const Scenario sc = scene(wall_with_gap(), 25.0);
  const RunResult r = run_case(sc, sc.cases.at(0));
  EXPECT_EQ(r.metrics.outcome, Outcome::Arrived);
  EXPECT_GT(r.metrics.min_clearance_m, sc.simulation.collision_radius_m);
  EXPECT_GT(max_y(r.trace), 2.9);  // through the gap
  // The same wall stops the paper's guidance short of the goal.
  const Scenario pf = scene(wall_with_gap(), 25.0, "potential_field");
  EXPECT_NE(run_case(pf, pf.cases.at(0)).metrics.outcome, Outcome::Arrived);
}

// A barrier at x = 2 whose only opening is a 2 m long corridor, 1.4 m wide, at y in
// [-2.7, -1.3]: the vehicle first flies at the barrier (unknown cells are free), then
// discovers the corridor and flies along it.
TEST(GridPlannerRuns, DiscoversACorridor) {
  const std::vector<world::Obstacle> obs = {
      wall(1.85, 2.15, -10.0, -2.85),
      wall(1.85, 2.15, -1.15, 10.0),                            // barrier, opening at the corridor
      wall(1.0, 3.0, -3.0, -2.7), wall(1.0, 3.0, -1.3, -1.0)};  // the corridor's sides
  const Scenario sc = scene(obs, 30.0);
  const RunResult r = run_case(sc, sc.cases.at(0));
  EXPECT_EQ(r.metrics.outcome, Outcome::Arrived);
  EXPECT_GT(r.metrics.min_clearance_m, sc.simulation.collision_radius_m);
  EXPECT_LT(min_y(r.trace), -1.3);
}

// An obstacle out of the sensor's reach at every step changes nothing the planner does: it
// knows only the sensed points, not the world.
TEST(GridPlannerRuns, CommandsAreBitIdenticalWhetherOrNotAnUnsensedObstacleExists) {
  const Scenario a = scene(wall_with_gap(), 12.0);
  // Built at its final size: growing a vector of obstacle variants trips GCC 12's
  // -Wmaybe-uninitialized (a false positive) under the sanitizer build's inlining.
  const std::vector<world::Obstacle> wall = wall_with_gap();
  std::vector<world::Obstacle> more;
  more.reserve(wall.size() + 1);
  more.insert(more.end(), wall.begin(), wall.end());
  more.emplace_back(world::Sphere{Vec3(2.0, -14.0, 2.0), 1.0});
  const Scenario b = scene(more, 12.0);
  const RunResult ra = run_case(a, a.cases.at(0));
  const RunResult rb = run_case(b, b.cases.at(0));
  ASSERT_EQ(ra.trace.size(), rb.trace.size());
  double nearest = 1e9;
  for (std::size_t k = 0; k < ra.trace.size(); ++k) {
    const TraceRow& x = ra.trace[k];
    const TraceRow& y = rb.trace[k];
    ASSERT_EQ(x.u_c, y.u_c) << k;
    ASSERT_EQ(x.v_c, y.v_c) << k;
    ASSERT_EQ(x.w_c, y.w_c) << k;
    ASSERT_EQ(x.x, y.x) << k;
    ASSERT_EQ(x.y, y.y) << k;
    nearest = std::min(nearest, (Vec3(x.x, x.y, x.z) - Vec3(2.0, -14.0, 2.0)).norm() - 1.0);
  }
  EXPECT_GT(nearest, a.sensor.range_max_m);  // never within the sensor's reach
  // The check can fail: a sensed obstacle does change the commands.
  std::vector<world::Obstacle> seen = wall_with_gap();
  seen.push_back(world::Sphere{Vec3(0.9, 2.9, 2.2), 0.25});  // on the way to the gap
  const Scenario c = scene(seen, 12.0);
  const RunResult rc = run_case(c, c.cases.at(0));
  bool differs = false;
  for (std::size_t k = 0; k < std::min(ra.trace.size(), rc.trace.size()); ++k)
    differs |= ra.trace[k].u_c != rc.trace[k].u_c;
  EXPECT_TRUE(differs);
}

// Settles: from the first step within the arrival radius, every later step stays within it.
void expect_settles(const Scenario& sc, const CaseSpec& cs) {
  const RunResult r = run_case(sc, cs);
  ASSERT_FALSE(r.trace.empty());
  std::size_t first = r.trace.size();
  for (std::size_t k = 0; k < r.trace.size(); ++k)
    if ((Vec3(r.trace[k].x, r.trace[k].y, r.trace[k].z) - sc.goal_W).norm() <=
        sc.simulation.arrival_radius_m) {
      first = k;
      break;
    }
  ASSERT_LT(first, r.trace.size()) << cs.name << ": never within the arrival radius";
  double worst = 0.0;
  for (std::size_t k = first; k < r.trace.size(); ++k)
    worst = std::max(worst, (Vec3(r.trace[k].x, r.trace[k].y, r.trace[k].z) - sc.goal_W).norm());
  EXPECT_LE(worst, sc.simulation.arrival_radius_m) << cs.name;
  EXPECT_NEAR(r.trace.back().t, sc.simulation.duration_s, 0.01) << cs.name;  // to the end
}

TEST(TerminalMode, PaperRunSettlesWithinTheArrivalRadiusAndStays) {
  const Scenario sc = io::paper_scenario({io::parse_override("guidance.terminal_radius=1.0")});
  // Cases 1 and 3 (case 2, saturation without anti-windup, does not reach the goal region).
  expect_settles(sc, sc.cases.at(0));
  expect_settles(sc, sc.cases.at(2));
  // Without it (the paper's law), case 3 does not stay: the check can fail.
  const Scenario paper = io::paper_scenario({});
  const RunResult r = run_case(paper, paper.cases.at(2));
  double worst_after = 0.0;
  bool arrived = false;
  for (const TraceRow& row : r.trace) {
    const double d = (Vec3(row.x, row.y, row.z) - paper.goal_W).norm();
    arrived |= d <= paper.simulation.arrival_radius_m;
    if (arrived) worst_after = std::max(worst_after, d);
  }
  EXPECT_GT(worst_after, paper.simulation.arrival_radius_m);
}

TEST(TerminalMode, PlannerSettlesOnThePaperScenario) {
  const Scenario sc = io::paper_scenario({io::parse_override("guidance.kind=\"grid_astar\"")});
  expect_settles(sc, sc.cases.at(0));
}

TEST(GridPlannerRuns, ParameterErrorsNameTheFileAndLine) {
  const std::string text =
      std::string(io::paper_scenario_toml()) + "\n[guidance.params]\ninflation_m = 0.1\n";
  std::string with_kind = text;
  const auto at = with_kind.find("[guidance]");
  ASSERT_NE(at, std::string::npos);
  with_kind.insert(at + std::string("[guidance]").size(), "\nkind = \"grid_astar\"");
  try {
    (void)io::read_scenario(with_kind, "my.toml", {});
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("my.toml:"), std::string::npos) << m;
    EXPECT_NE(m.find("guidance.params.inflation_m = 0.1"), std::string::npos) << m;
  }
}

TEST(CommandShaping, ThePapersRunFliesACommandWithinItsLimits) {
  const double a_max = 4.0;
  const Scenario sc = io::paper_scenario({io::parse_override("guidance.max_accel=4.0"),
                                          io::parse_override("guidance.max_jerk=40.0")});
  const RunResult r = run_case(sc, sc.cases.at(0));
  const double dt = sc.simulation.control_dt();
  double worst = 0.0;
  for (std::size_t k = 1; k < r.trace.size(); ++k) {
    const TraceRow &a = r.trace[k - 1], &b = r.trace[k];
    const double dt_rows = b.t - a.t;
    if (dt_rows <= 0.0) continue;
    const Vec3 dv(b.u_c - a.u_c, b.v_c - a.v_c, b.w_c - a.w_c);
    worst = std::max(worst, dv.norm() / std::max(dt_rows, dt));
  }
  EXPECT_LE(worst, a_max * (1.0 + 1e-6));
  EXPECT_EQ(r.metrics.outcome, Outcome::Arrived);
  // The paper's command, unshaped, jumps faster than that: the check can fail.
  const Scenario paper = io::paper_scenario({});
  const RunResult p = run_case(paper, paper.cases.at(0));
  double worst_paper = 0.0;
  for (std::size_t k = 1; k < p.trace.size(); ++k) {
    const TraceRow &a = p.trace[k - 1], &b = p.trace[k];
    if (b.t - a.t <= 0.0) continue;
    const Vec3 dv(b.u_c - a.u_c, b.v_c - a.v_c, b.w_c - a.w_c);
    worst_paper = std::max(worst_paper, dv.norm() / std::max(b.t - a.t, dt));
  }
  EXPECT_GT(worst_paper, 10.0 * a_max);
}

}  // namespace
}  // namespace awquad::sim
