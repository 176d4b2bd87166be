// The command shaper by oracle: the acceleration limit alone is a ramp in closed form; with
// jerk, both limits hold on every step of a seeded random command, and a step is reached
// without more than a small overshoot; without limits the paper's guidance is its law (45)
// bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "awquad/guidance/command_shaping.hpp"
#include "awquad/guidance/guidance.hpp"
#include "awquad/math/error.hpp"

namespace awquad::guidance {
namespace {

constexpr double kDt = 1e-3;

TEST(CommandShaper, AccelerationLimitAloneIsARampStraightToTheCommand) {
  CommandShaper s(kDt, {6.0, std::nullopt});
  ASSERT_TRUE(s.active());
  const Vec3 target(3.0, -4.0, 0.0);  // |target| = 5 m/s: reached after 5/6 s
  for (int k = 1; k <= 1200; ++k) {
    const Vec3 v = s.step(target);
    const double expected = std::min(6.0 * kDt * k, 5.0);
    EXPECT_NEAR(v.norm(), expected, 1e-9) << k;
    EXPECT_NEAR((v.normalized() - target / 5.0).norm(), 0.0, 1e-12) << k;  // on the straight line
  }
  EXPECT_EQ(s.step(target), target);  // reached: exactly the command from then on
}

TEST(CommandShaper, BothLimitsHoldOnEveryStepOfARandomCommand) {
  const double a_max = 5.0, j_max = 40.0;
  CommandShaper s(kDt, {a_max, j_max});
  std::mt19937_64 rng(20261225);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  Vec3 raw = Vec3::Zero(), v_prev = Vec3::Zero(), a_prev = Vec3::Zero();
  double worst_a = 0.0, worst_j = 0.0;
  for (int k = 0; k < 20000; ++k) {
    if (k % 350 == 0) raw = Vec3(u(rng), u(rng), u(rng));  // a jump every 0.35 s
    const Vec3 v = s.step(raw);
    const Vec3 a = (v - v_prev) / kDt;
    worst_a = std::max(worst_a, a.norm());
    worst_j = std::max(worst_j, (a - a_prev).norm() / kDt);
    v_prev = v;
    a_prev = a;
  }
  EXPECT_LE(worst_a, a_max * (1.0 + 1e-9));
  EXPECT_LE(worst_j, j_max * (1.0 + 1e-6));
  EXPECT_GT(worst_a, 0.9 * a_max);  // the limits were reached: the check can fail
  EXPECT_GT(worst_j, 0.9 * j_max);
}

TEST(CommandShaper, WithJerkAStepIsReachedWithLittleOvershoot) {
  CommandShaper s(kDt, {5.0, 40.0});
  const Vec3 target(2.87, 0.0, 0.0);
  double peak = 0.0;
  Vec3 v = Vec3::Zero();
  for (int k = 0; k < 5000; ++k) {
    v = s.step(target);
    peak = std::max(peak, v.x());
  }
  EXPECT_NEAR((v - target).norm(), 0.0, 1e-6);  // settled within 5 s
  EXPECT_LE(peak, target.x() * 1.02);           // at most 2 % overshoot
  s.reset();
  EXPECT_EQ(s.step(Vec3::Zero()), Vec3::Zero());  // reset: at rest again
}

TEST(CommandShaper, UnsetLimitsLeaveThePapersCommandBitForBit) {
  GuidanceParams gp;
  PotentialFieldGuidance g(gp, kDt);
  const Vec3 p(0.0, 1.5, 3.0), goal(4.0, 0.0, 1.1);
  const Mat3 R = Mat3::Identity();
  const std::vector<Vec3> pts{Vec3(1.0, 0.2, 0.1), Vec3(0.9, -0.3, 0.0)};
  const GuidanceCommand law = velocity_command_eq45(gp, p, R, goal, pts);
  GuidanceCommand out;
  g.command({0.0, p, R, goal, pts}, out);
  EXPECT_EQ(out.vel_c_W, law.vel_c_W);
  // With a limit the first command is one step of the ramp, and the law's terms are kept.
  gp.max_accel_m_s2 = 2.0;
  PotentialFieldGuidance shaped(gp, kDt);
  shaped.command({0.0, p, R, goal, pts}, out);
  EXPECT_NEAR(out.vel_c_W.norm(), 2.0 * kDt, 1e-15);
  EXPECT_EQ(out.attr_W, law.attr_W);
  EXPECT_EQ(out.rep_W, law.rep_W);
}

TEST(CommandShaper, AJerkLimitWithoutAnAccelerationLimitIsRefusedNamingBoth) {
  GuidanceParams gp;
  gp.max_jerk_m_s3 = 30.0;
  try {
    gp.validate();
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("guidance.max_jerk = 30"), std::string::npos) << m;
    EXPECT_NE(m.find("guidance.max_accel"), std::string::npos) << m;
  }
  gp.max_accel_m_s2 = 0.0;  // outside its range
  EXPECT_THROW(gp.validate(), InputError);
}

}  // namespace
}  // namespace awquad::guidance
