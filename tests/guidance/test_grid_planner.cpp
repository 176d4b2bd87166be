// Tests of the grid planner guidance (kind "grid_astar") on its own: parameter validation,
// the grid's memory bound, replanning when a scan shows a new obstacle on the path, and the
// safety rule that it never commands toward a sensed point closer than its inflation.
// Oracles: the documented ranges and messages, the blocked cells of the map, and the sign of
// the command's component along every close point.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "awquad/guidance/grid_planner.hpp"
#include "awquad/math/error.hpp"

namespace awquad::guidance {
namespace {

const GuidanceParams kPaper;

struct Mission {
  PartParams params;
  Vec3 start{0.0, 1.5, 3.0};
  Vec3 goal{4.0, 0.0, 1.1};
  GuidanceSettings settings() const { return {kPaper, 0.001, params, start, goal, 9.81, 0.15}; }
};

Mission with(const PartParamValues& given) {
  return {PartParams::resolve(grid_planner_schema(), given, "guidance.params", kGridPlannerKind)};
}

std::string error_of(const PartParamValues& given) {
  try {
    const Mission s = with(given);
    GridPlannerGuidance g(GridPlannerParams::from(s.params), s.settings());
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(GridPlannerParams, DefaultsAreValidAndTheSchemaHasThem) {
  const GridPlannerParams d;
  EXPECT_NO_THROW(d.validate(0.15));
  const Mission s = with({});
  const GridPlannerParams p = GridPlannerParams::from(s.params);
  EXPECT_EQ(p.resolution_m, d.resolution_m);
  EXPECT_EQ(p.max_speed_m_s, d.max_speed_m_s);
  EXPECT_EQ(p.velocity_integral_1_s, d.velocity_integral_1_s);
  GridPlannerGuidance g(p, s.settings());
  EXPECT_EQ(g.cells_per_side(), static_cast<int>(std::ceil(d.extent_m / d.resolution_m - 1e-9)));
}

TEST(GridPlannerParams, ValidationNamesFieldValueAndRange) {
  // Out of the schema's range: caught when the scenario's params are resolved.
  try {
    (void)with({{"resolution_m", 5.0}});
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("guidance.params.resolution_m = 5"), std::string::npos) << m;
    EXPECT_NE(m.find("[0.02, 2]"), std::string::npos) << m;
  }
  // The struct's own validate() does the same for a value set in C++.
  GridPlannerParams p;
  p.max_accel_m_s2 = -1.0;
  try {
    p.validate(0.15);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("guidance.params.max_accel_m_s2 = -1"), std::string::npos) << m;
  }
  // Across fields.
  std::string m = error_of({{"inflation_m", 0.1}});
  EXPECT_NE(m.find("guidance.params.inflation_m = 0.1: expected at least the vehicle's radius"),
            std::string::npos)
      << m;
  m = error_of({{"inflation_m", 0.5}, {"clearance_m", 0.4}});
  EXPECT_NE(m.find("guidance.params.clearance_m = 0.4: expected at least inflation_m"),
            std::string::npos)
      << m;
  m = error_of({{"resolution_m", 0.02}, {"clearance_m", 20.0}});
  EXPECT_NE(m.find("guidance.params.clearance_m = 20: expected at most 100 cells"),
            std::string::npos)
      << m;
  m = error_of({{"extent_m", 5.0}});
  EXPECT_NE(m.find("guidance.params.extent_m = 5: expected at least"), std::string::npos) << m;
}

TEST(GridPlannerParams, TooLargeAGridIsRefusedWithTheSizeItNeeds) {
  const std::string m = error_of({{"resolution_m", 0.02}, {"extent_m", 1000.0}});
  EXPECT_NE(m.find("50000 x 50000 cells"), std::string::npos) << m;
  EXPECT_NE(m.find("MiB"), std::string::npos) << m;
  EXPECT_NE(m.find("expected at most 256 MiB"), std::string::npos) << m;
  EXPECT_GT(grid_planner_bytes(50000L * 50000L), kGridPlannerMaxBytes);
  EXPECT_LT(grid_planner_bytes(240L * 240L), kGridPlannerMaxBytes);
}

// A wall of sensed points across the straight way at x = 2 (y in [-1.5, 3]), seen from p.
std::vector<Vec3> wall_points_B(const Vec3& p_W) {
  std::vector<Vec3> pts;
  for (double y = -1.5; y <= 3.0; y += 0.05)
    for (double z : {1.2, 2.0, 2.8}) pts.emplace_back(Vec3(2.0, y, z) - p_W);  // R_WB = I
  return pts;
}

TEST(GridPlanner, ReplansWhenANewObstacleAppearsOnThePath) {
  const Mission s = with({});
  GridPlannerGuidance g(GridPlannerParams::from(s.params), s.settings());
  const Mat3 R = Mat3::Identity();
  const Vec3 p = s.start;
  const std::vector<Vec3> none;
  (void)command(g, {0.0, p, R, s.goal, none});
  ASSERT_EQ(g.plans(), 1);
  // The first plan, in an empty map, crosses x = 2 near the straight line.
  bool crosses_wall = false;
  for (const Vec3& c : g.path_W())
    crosses_wall |= std::abs(c.x() - 2.0) < 0.1 && c.y() > -1.5 && c.y() < 3.0;
  ASSERT_TRUE(crosses_wall);
  // Nothing new: no new plan.
  (void)command(g, {0.5, p, R, s.goal, none});
  EXPECT_EQ(g.plans(), 1);
  // The scan now shows a wall across the path: a new plan at once, round the wall.
  const std::vector<Vec3> wall = wall_points_B(p);
  (void)command(g, {0.501, p, R, s.goal, wall});
  EXPECT_EQ(g.plans(), 2);
  EXPECT_TRUE(g.blocked_at(Vec3(2.0, 1.0, 2.0)));
  const std::vector<Vec3> path = g.path_W();
  ASSERT_GT(path.size(), 2u);
  for (const Vec3& c : path) EXPECT_FALSE(g.blocked_at(c)) << c.transpose();
  EXPECT_LT(path.back().x() - s.goal.x(), 0.1);
  // The same scan again changes nothing: no new plan.
  (void)command(g, {0.9, p, R, s.goal, wall});
  EXPECT_EQ(g.plans(), 2);
}

TEST(GridPlanner, NeverCommandsTowardASensedPointCloserThanItsInflation) {
  const Mission s = with({});
  const GridPlannerParams gp = GridPlannerParams::from(s.params);
  GridPlannerGuidance g(gp, s.settings());
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Vec3 p = s.start;
  int checked = 0;
  for (int k = 0; k < 4000; ++k) {
    // A yawed, tilted attitude and a few points, some inside the inflation.
    const Mat3 R = rotation_from_euler(Vec3(0.3 * u(rng), 0.3 * u(rng), M_PI * u(rng)));
    std::vector<Vec3> pts;
    const int n = 1 + static_cast<int>(3.0 * (u(rng) + 1.0));
    for (int i = 0; i < n; ++i) {
      Vec3 d(u(rng), u(rng), 0.3 * u(rng));
      if (d.norm() < 1e-3) continue;
      pts.push_back(d.normalized() * (0.05 + 0.6 * (u(rng) + 1.0) / 2.0));
    }
    const Vec3 v_meas(2.0 * u(rng), 2.0 * u(rng), 0.5 * u(rng));
    GuidanceInput in{0.001 * k, p, R, s.goal, pts, &v_meas};
    const GuidanceCommand c = command(g, in);
    for (const Vec3& b : pts)
      if (b.norm() < gp.inflation_m) {
        EXPECT_LE(c.vel_c_W.dot(R * b), 1e-12) << "step " << k;
        ++checked;
      }
    p += 0.001 * c.vel_c_W;
  }
  EXPECT_GT(checked, 1000);
}

// With a long replan period, a change that blocks the path replans at once; a change off the
// path waits for the period.
TEST(GridPlanner, ABlockedPathReplansAtOnceAnOffPathChangeWaits) {
  const Mission s = with({{"replan_period_s", 10.0}});
  GridPlannerGuidance g(GridPlannerParams::from(s.params), s.settings());
  const Mat3 R = Mat3::Identity();
  const Vec3 p = s.start;
  (void)command(g, {0.0, p, R, s.goal, {}});
  ASSERT_EQ(g.plans(), 1);
  const std::vector<Vec3> off = {Vec3(-5.0, -8.0, 2.0) - p};  // far from the path
  (void)command(g, {0.001, p, R, s.goal, off});
  EXPECT_EQ(g.plans(), 1);
  (void)command(g, {0.002, p, R, s.goal, wall_points_B(p)});
  EXPECT_EQ(g.plans(), 2);
}

TEST(GridPlanner, ResetForgetsTheMap) {
  const Mission s = with({});
  GridPlannerGuidance g(GridPlannerParams::from(s.params), s.settings());
  const Mat3 R = Mat3::Identity();
  (void)command(g, {0.0, s.start, R, s.goal, wall_points_B(s.start)});
  EXPECT_TRUE(g.blocked_at(Vec3(2.0, 1.0, 2.0)));
  g.reset();
  EXPECT_FALSE(g.blocked_at(Vec3(2.0, 1.0, 2.0)));
  EXPECT_EQ(g.plans(), 0);
}

}  // namespace
}  // namespace awquad::guidance
