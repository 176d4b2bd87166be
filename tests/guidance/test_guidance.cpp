// Tests for awquad::guidance: the potential field and velocity commands of eqs. (45)-(50).
// Oracles: the semi-axes, hand-derived values, continuity and monotonicity of eq. (47), the
// geometric meaning of eq. (48) (away from the obstacle, averaged over n_e, rotated by
// O^T = R_WB) and eq. (50)'s two regimes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <random>
#include <vector>

#include "awquad/guidance/guidance.hpp"
#include "awquad/math/error.hpp"
#include "awquad/math/rotation.hpp"

namespace {

using awquad::Mat3;
using awquad::Vec3;
using awquad::guidance::GuidanceParams;

Vec3 random_unit(std::mt19937& rng) {
  std::normal_distribution<double> nd;
  Vec3 v;
  do v = Vec3(nd(rng), nd(rng), nd(rng));
  while (v.norm() < 1e-3);
  return v.normalized();
}

TEST(Ellipsoid, RadiusAlongAxesIsSemiAxis) {
  const Vec3 axes(1.65, 1.12, 0.83);
  for (int i = 0; i < 3; ++i)
    for (double s : {0.3, 1.0, 7.0, -2.0}) {
      Vec3 p = Vec3::Zero();
      p[i] = s;
      EXPECT_NEAR(awquad::guidance::ellipsoid_radius_along(axes, p), axes[i], 1e-15);
    }
}

TEST(Ellipsoid, RadiusPointLiesOnSurface) {
  const Vec3 axes(0.84, 0.7, 0.36);
  std::mt19937 rng(1);
  for (int n = 0; n < 200; ++n) {
    const Vec3 d = random_unit(rng);
    const double r = awquad::guidance::ellipsoid_radius_along(axes, 3.3 * d);
    const Vec3 q = r * d;  // on the surface: x^2/a^2 + y^2/b^2 + z^2/c^2 = 1
    EXPECT_NEAR(q.cwiseQuotient(axes).squaredNorm(), 1.0, 1e-14);
    EXPECT_GE(r, axes.minCoeff() - 1e-15);
    EXPECT_LE(r, axes.maxCoeff() + 1e-15);
  }
  // Diagonal of a sphere-like case: r = a for a sphere of radius a.
  EXPECT_NEAR(awquad::guidance::ellipsoid_radius_along(Vec3(2, 2, 2), Vec3(1, -1, 1)), 2.0, 1e-15);
}

TEST(Potential, ZeroOutsideMaxInsideLinearBetween) {
  const GuidanceParams gp;
  EXPECT_EQ(awquad::guidance::potential_eq47(gp, Vec3(1.7, 0, 0)), 0.0);
  EXPECT_EQ(awquad::guidance::potential_eq47(gp, Vec3(0, 0, 0.9)), 0.0);
  EXPECT_EQ(awquad::guidance::potential_eq47(gp, Vec3(5, -3, 2)), 0.0);
  EXPECT_EQ(awquad::guidance::potential_eq47(gp, Vec3(0.5, 0, 0)), gp.U_max);
  EXPECT_EQ(awquad::guidance::potential_eq47(gp, Vec3(0, 0.1, 0.1)), gp.U_max);
  // On the x axis between 0.84 and 1.65: U = U_max (1.65 - x)/(1.65 - 0.84).
  for (double x : {0.9, 1.2, 1.6}) {
    EXPECT_NEAR(awquad::guidance::potential_eq47(gp, Vec3(x, 0, 0)), 5.5 * (1.65 - x) / 0.81, 1e-13);
    EXPECT_NEAR(awquad::guidance::potential_eq47(gp, Vec3(-x, 0, 0)), 5.5 * (1.65 - x) / 0.81, 1e-13);
  }
  // On the z axis between 0.36 and 0.83.
  EXPECT_NEAR(awquad::guidance::potential_eq47(gp, Vec3(0, 0, -0.5)), 5.5 * (0.83 - 0.5) / 0.47, 1e-13);
}

TEST(Potential, ContinuousAcrossBothSurfacesAndMonotone) {
  const GuidanceParams gp;
  std::mt19937 rng(2);
  const double step = 1e-9;
  for (int n = 0; n < 200; ++n) {
    const Vec3 d = random_unit(rng);
    const double r_i = awquad::guidance::ellipsoid_radius_along(gp.inner_axes_m, d);
    const double r_o = awquad::guidance::ellipsoid_radius_along(gp.outer_axes_m, d);
    ASSERT_LT(r_i, r_o);
    auto U = [&](double r) { return awquad::guidance::potential_eq47(gp, r * d); };
    // Across the inner surface.
    EXPECT_NEAR(U(r_i - step), gp.U_max, 1e-15);
    EXPECT_NEAR(U(r_i + step), gp.U_max, 1e-6 * gp.U_max);
    // Across the outer surface.
    EXPECT_NEAR(U(r_o - step), 0.0, 1e-6 * gp.U_max);
    EXPECT_EQ(U(r_o + step), 0.0);
    // Monotone non-increasing along the ray, strictly decreasing between the surfaces.
    double prev = U(0.01);
    for (double r = 0.02; r < 1.3 * r_o; r += 0.01) {
      const double u = U(r);
      EXPECT_LE(u, prev + 1e-15) << "r = " << r;
      if (r > r_i && r < r_o && r - 0.01 > r_i) {
        EXPECT_LT(u, prev);
      }
      EXPECT_GE(u, 0.0);
      EXPECT_LE(u, gp.U_max);
      prev = u;
    }
  }
}

TEST(Repulsion, PointsAwayFromObstacleAndCountsOnlyPointsInEo) {
  const GuidanceParams gp;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ang(-1.0, 1.0);
  for (int n = 0; n < 100; ++n) {
    const Mat3 R = awquad::rotation_from_euler(Vec3(0.5 * ang(rng), 0.5 * ang(rng), 3.0 * ang(rng)));
    const Vec3 d = random_unit(rng);
    const double r_o = awquad::guidance::ellipsoid_radius_along(gp.outer_axes_m, d);
    const Vec3 p = 0.7 * r_o * d;  // inside E_o
    const auto rep = awquad::guidance::repulsive_eq48(gp, R, {p});
    EXPECT_EQ(rep.n_e, 1);
    EXPECT_LT(rep.vel_W.dot(R * p), 0.0);  // away from the obstacle, in W
    // Exactly -U(p) R p/|p|.
    EXPECT_LT((rep.vel_W + awquad::guidance::potential_eq47(gp, p) * (R * p) / p.norm()).norm(), 1e-14);
    // A point outside E_o neither counts nor pushes.
    const auto out = awquad::guidance::repulsive_eq48(gp, R, {1.2 * r_o * d});
    EXPECT_EQ(out.n_e, 0);
    EXPECT_EQ(out.vel_W, Vec3::Zero());
    const auto both = awquad::guidance::repulsive_eq48(gp, R, {p, 1.2 * r_o * d, Vec3(9, 9, 9)});
    EXPECT_EQ(both.n_e, 1);
    EXPECT_LT((both.vel_W - rep.vel_W).norm(), 1e-15);
  }
  EXPECT_EQ(awquad::guidance::repulsive_eq48(gp, Mat3::Identity(), {}).n_e, 0);
}

TEST(Repulsion, SeveralPointsAverageOverNe) {
  const GuidanceParams gp;
  // Hand values on the body axes, level attitude: a point 1.2 m ahead and one 0.5 m below.
  const Vec3 p1(1.2, 0, 0), p2(0, 0, 0.5), far(0, 3, 0);
  const double U1 = 5.5 * (1.65 - 1.2) / 0.81, U2 = 5.5 * (0.83 - 0.5) / 0.47;
  const auto rep = awquad::guidance::repulsive_eq48(gp, Mat3::Identity(), {p1, p2, far});
  EXPECT_EQ(rep.n_e, 2);
  EXPECT_LT((rep.vel_W - Vec3(-U1, 0, -U2) / 2.0).norm(), 1e-14);
  // Two identical points give the same command as one (average, not sum).
  const auto one = awquad::guidance::repulsive_eq48(gp, Mat3::Identity(), {p1});
  const auto two = awquad::guidance::repulsive_eq48(gp, Mat3::Identity(), {p1, p1});
  EXPECT_EQ(two.n_e, 2);
  EXPECT_LT((one.vel_W - two.vel_W).norm(), 1e-15);
  // Symmetric points cancel.
  const auto sym = awquad::guidance::repulsive_eq48(gp, Mat3::Identity(), {p1, -p1});
  EXPECT_LT(sym.vel_W.norm(), 1e-15);
  // Random sets: the average of the single-point commands.
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> c(-1.8, 1.8);
  const Mat3 R = awquad::rotation_from_euler(Vec3(0.1, -0.2, 0.8));
  for (int n = 0; n < 50; ++n) {
    std::vector<Vec3> pts;
    Vec3 sum = Vec3::Zero();
    int inside = 0;
    for (int i = 0; i < 6; ++i) {
      const Vec3 p(c(rng), c(rng), 0.5 * c(rng));
      pts.push_back(p);
      if (p.cwiseQuotient(gp.outer_axes_m).squaredNorm() <= 1.0) {
        ++inside;
        sum += awquad::guidance::repulsive_eq48(gp, R, {p}).vel_W;
      }
    }
    const auto r = awquad::guidance::repulsive_eq48(gp, R, pts);
    EXPECT_EQ(r.n_e, inside);
    if (inside > 0) {
      EXPECT_LT((r.vel_W - sum / inside).norm(), 1e-13);
    }
  }
}

TEST(Repulsion, YawedAttitudeRotatesCommandByRwb) {
  // Vehicle yawed +90 deg: an obstacle dead ahead (body +x) is at world +y, so the push is -y.
  const GuidanceParams gp;
  const Mat3 R = awquad::rotation_from_euler(Vec3(0, 0, std::numbers::pi / 2));
  const Vec3 p(1.0, 0, 0);
  const double U = awquad::guidance::potential_eq47(gp, p);
  const auto rep = awquad::guidance::repulsive_eq48(gp, R, {p});
  EXPECT_LT((rep.vel_W - Vec3(0, -U, 0)).norm(), 1e-14);
  // General attitude: O^T = R_WB maps the body-frame result into W.
  const Vec3 Phi(0.3, -0.4, 2.0);
  const Mat3 O = awquad::orientation_matrix_eq49(Phi);
  const std::vector<Vec3> pts = {Vec3(0.9, 0.3, 0.1), Vec3(-0.2, 0.8, -0.3)};
  const auto body = awquad::guidance::repulsive_eq48(gp, Mat3::Identity(), pts);
  const auto world = awquad::guidance::repulsive_eq48(gp, awquad::rotation_from_euler(Phi), pts);
  EXPECT_LT((world.vel_W - O.transpose() * body.vel_W).norm(), 1e-14);
  EXPECT_GT(body.vel_W.norm(), 1.0);
}

TEST(Attraction, SaturatesFarAndIsProportionalNear) {
  const GuidanceParams gp;  // s_d = d_s = 2.87
  std::mt19937 rng(5);
  for (int n = 0; n < 100; ++n) {
    const Vec3 d = random_unit(rng);
    for (double dist : {2.87, 3.5, 10.0, 100.0}) {
      const Vec3 v = awquad::guidance::attractive_eq50(gp, dist * d);
      EXPECT_NEAR(v.norm(), 2.87, 1e-13);
      EXPECT_NEAR(v.normalized().dot(d), 1.0, 1e-14);
    }
    for (double dist : {0.0 + 1e-6, 0.5, 2.0, 2.8699}) {
      const Vec3 v = awquad::guidance::attractive_eq50(gp, dist * d);
      EXPECT_NEAR(v.norm(), 2.87 * dist / 2.87, 1e-13);
      EXPECT_NEAR(v.normalized().dot(d), 1.0, 1e-12);
    }
  }
  // Continuous at |p_g| = d_s, with s_d != d_s.
  GuidanceParams g2;
  g2.s_d = 1.5;
  g2.d_s = 2.0;
  const Vec3 dir = Vec3(1, 2, -2) / 3.0;
  const Vec3 in = awquad::guidance::attractive_eq50(g2, (2.0 - 1e-9) * dir);
  const Vec3 out = awquad::guidance::attractive_eq50(g2, (2.0 + 1e-9) * dir);
  EXPECT_LT((in - out).norm(), 1e-8);
  EXPECT_NEAR(awquad::guidance::attractive_eq50(g2, 1.0 * dir).norm(), 0.75, 1e-15);
  EXPECT_NEAR(awquad::guidance::attractive_eq50(g2, 5.0 * dir).norm(), 1.5, 1e-15);
  EXPECT_EQ(awquad::guidance::attractive_eq50(g2, Vec3::Zero()), Vec3::Zero());
}

TEST(VelocityCommand, Eq45IsRepulsionPlusAttraction) {
  const GuidanceParams gp;
  const Vec3 p(0, 1.5, 3), goal(4, 0, 1.1);
  const Mat3 R = awquad::rotation_from_euler(Vec3(0.05, -0.1, 0.3));
  const std::vector<Vec3> pts = {Vec3(1.0, 0.2, 0.0), Vec3(3.0, 0, 0)};
  const auto c = awquad::guidance::velocity_command_eq45(gp, p, R, goal, pts);
  const auto rep = awquad::guidance::repulsive_eq48(gp, R, pts);
  EXPECT_EQ(c.n_e, 1);
  EXPECT_EQ(c.rep_W, rep.vel_W);
  // Start to goal is 4.675 m > d_s: attraction at full speed toward the goal.
  EXPECT_NEAR((goal - p).norm(), 4.675, 5e-4);
  EXPECT_LT((c.attr_W - 2.87 * (goal - p).normalized()).norm(), 1e-14);
  EXPECT_LT((c.vel_c_W - (c.rep_W + c.attr_W)).norm(), 1e-15);
}

TEST(GuidanceParams, Validation) {
  GuidanceParams gp;
  EXPECT_NO_THROW(gp.validate());
  gp.inner_axes_m.x() = 2.0;  // inner larger than outer
  EXPECT_THROW(gp.validate(), awquad::InputError);
  gp = GuidanceParams{};
  gp.d_s = 0.0;
  EXPECT_THROW(gp.validate(), awquad::InputError);
}

// Guidance::command / velocity_command_eq45 into a record that held anything (ClosedLoop's
// call, into its step record) give a fresh record's bits, for random poses, goals and points near
// the vehicle.
TEST(VelocityCommand, IntoARecordEqualsTheReturnedCommandBitForBit) {
  const GuidanceParams gp;
  awquad::guidance::PotentialFieldGuidance g(gp, 1e-3);
  std::mt19937 rng(19);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const auto same = [](const awquad::guidance::GuidanceCommand& a,
                       const awquad::guidance::GuidanceCommand& b) {
    return std::memcmp(&a.vel_c_W, &b.vel_c_W, sizeof a.vel_c_W) == 0 &&
           std::memcmp(&a.rep_W, &b.rep_W, sizeof a.rep_W) == 0 &&
           std::memcmp(&a.attr_W, &b.attr_W, sizeof a.attr_W) == 0 && a.n_e == b.n_e;
  };
  std::vector<Vec3> pts;
  for (int n = 0; n < 500; ++n) {
    const Vec3 p(10.0 * U(rng), 10.0 * U(rng), -2.0 + U(rng));
    const Mat3 R = awquad::rotation_from_euler(Vec3(0.4 * U(rng), 0.4 * U(rng), 3.0 * U(rng)));
    const Vec3 goal = n % 7 == 0 ? p : Vec3(20.0 * U(rng), 20.0 * U(rng), -2.0);
    pts.clear();
    for (int i = 0; i < n % 9; ++i) pts.push_back(Vec3(2.0 * U(rng), 1.5 * U(rng), U(rng)));
    const awquad::guidance::GuidanceCommand ref =
        awquad::guidance::command(g, {0.0, p, R, goal, pts});
    awquad::guidance::GuidanceCommand out;
    out.rep_W.setConstant(NAN);
    out.n_e = -5;
    g.command({0.0, p, R, goal, pts}, out);
    ASSERT_TRUE(same(out, ref)) << n;
    awquad::guidance::GuidanceCommand direct;
    direct.attr_W.setConstant(3.0);
    awquad::guidance::velocity_command_eq45(gp, p, R, goal, pts, direct);
    ASSERT_TRUE(same(direct, ref)) << n;
    ASSERT_TRUE(same(awquad::guidance::velocity_command_eq45(gp, p, R, goal, pts), ref)) << n;
  }
}

}  // namespace
