// Tests for the rotor lag (rotor_dynamics.hpp) and the body drag (aerodynamics.hpp).
// Oracles: the closed-form first-order step response, the closed-form ramp-then-exponential
// response under a rate limit, and the closed-form coasting decelerations of linear
// (v0 exp(-d t / m)) and quadratic (v0 / (1 + d v0 t / m)) drag, integrated here with RK4.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "awquad/math/error.hpp"
#include "awquad/math/rotation.hpp"
#include "awquad/model/aerodynamics.hpp"
#include "awquad/model/rotor_dynamics.hpp"

namespace {

using awquad::Mat3;
using awquad::Vec3;
using awquad::Vec4;
using awquad::model::DragConfig;
using awquad::model::RotorDynamics;
using awquad::model::RotorDynamicsConfig;

// ---------------------------------------------------------------- rotor dynamics

namespace {
/// Four rotor entries as a rotor vector (the rest zero).
awquad::RotorVec rv(double a, double b, double c, double d) {
  awquad::RotorVec r = awquad::RotorVec::Zero();
  r.head<4>() << a, b, c, d;
  return r;
}
awquad::RotorVec rv(double a) { return rv(a, a, a, a); }
}  // namespace

TEST(RotorDynamics, DefaultIsIdeal) {
  const RotorDynamicsConfig c;
  EXPECT_FALSE(c.enabled());
  RotorDynamics r(c, 4);
  r.reset(rv(100, 200, 300, 400));
  const awquad::RotorVec cmd = rv(500, 400, 300, 0);
  EXPECT_EQ(r.step(cmd, 1e-3), cmd);
  EXPECT_EQ(r.s_rad2_s2(), cmd.cwiseAbs2());
  // A negative speed (the unsaturated mixer's signed square root) keeps its sign in s.
  EXPECT_EQ(r.step(rv(-500, 400, 300, 0), 1e-3), rv(-500, 400, 300, 0));
  EXPECT_EQ(r.s_rad2_s2(), rv(-250000, 160000, 90000, 0));
}

TEST(RotorDynamics, StepResponseIsTheFirstOrderClosedForm) {
  RotorDynamicsConfig c;
  c.time_constant_s = 0.03;
  const double w_cmd = 500.0, w0 = 100.0;
  for (double dt : {1e-4, 1e-3, 7e-3}) {
    RotorDynamics r(c, 4, w0);
    double t = 0.0;
    for (int k = 0; k < static_cast<int>(0.2 / dt); ++k) {
      r.step(rv(w_cmd, w_cmd, w0, 0.0), dt);
      t += dt;
      const double closed = w0 + (w_cmd - w0) * (1.0 - std::exp(-t / c.time_constant_s));
      ASSERT_NEAR(r.w_rad_s()[0], closed, 1e-9 * w_cmd) << "dt " << dt << " t " << t;
      ASSERT_NEAR(r.w_rad_s()[2], w0, 1e-12);  // commanded where it is: stays
      ASSERT_NEAR(r.w_rad_s()[3], w0 * std::exp(-t / c.time_constant_s), 1e-9 * w0);
    }
  }
  // At t = tau the response has covered 1 - 1/e of the step.
  RotorDynamics r(c, 4);
  r.step(rv(1.0), c.time_constant_s);
  EXPECT_NEAR(r.w_rad_s()[0], 1.0 - std::exp(-1.0), 1e-15);
}

TEST(RotorDynamics, RateLimitRampsThenDecaysExponentially) {
  RotorDynamicsConfig c;
  c.time_constant_s = 0.05;
  c.rate_limit_rad_s2 = 5000.0;
  // From 0 to 600 rad/s: the demanded rate 600 / 0.05 = 12000 > R, so w ramps at R until
  // |w_cmd - w| = tau R = 250, i.e. until t1 = 350 / 5000 = 0.07 s; then 600 - 250 e^{-(t-t1)/tau}.
  auto closed = [](double t) {
    const double t1 = 0.07;
    return t <= t1 ? 5000.0 * t : 600.0 - 250.0 * std::exp(-(t - t1) / 0.05);
  };
  for (double dt : {1e-3, 1.3e-2}) {
    RotorDynamics r(c, 4);
    double t = 0.0, w_prev = 0.0;
    for (int k = 0; k < static_cast<int>(0.3 / dt); ++k) {
      r.step(rv(600.0), dt);
      t += dt;
      ASSERT_NEAR(r.w_rad_s()[0], closed(t), 1e-9 * 600.0) << "dt " << dt << " t " << t;
      ASSERT_LE((r.w_rad_s()[0] - w_prev) / dt, 5000.0 * (1.0 + 1e-12));
      w_prev = r.w_rad_s()[0];
    }
  }
  // Down steps are symmetric.
  EXPECT_NEAR(awquad::model::rotor_speed_step(c, 600.0, 0.0, 0.01), 600.0 - 50.0, 1e-12);
  // A small step never reaches the limit: plain exponential.
  EXPECT_NEAR(awquad::model::rotor_speed_step(c, 500.0, 600.0, 0.01),
              600.0 - 100.0 * std::exp(-0.2), 1e-12);
}

TEST(RotorDynamics, PureSlewLimiter) {
  RotorDynamicsConfig c;
  c.rate_limit_rad_s2 = 1000.0;  // tau = 0
  EXPECT_TRUE(c.enabled());
  EXPECT_NEAR(awquad::model::rotor_speed_step(c, 0.0, 100.0, 0.05), 50.0, 1e-12);
  EXPECT_EQ(awquad::model::rotor_speed_step(c, 0.0, 100.0, 0.2), 100.0);
  EXPECT_NEAR(awquad::model::rotor_speed_step(c, 100.0, 0.0, 0.03), 70.0, 1e-12);
}

TEST(RotorDynamics, ValidateNamesTheField) {
  RotorDynamicsConfig c;
  c.time_constant_s = -0.1;
  try {
    c.validate();
    FAIL();
  } catch (const awquad::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("rotor.time_constant = -0.1"), std::string::npos)
        << e.what();
  }
  c.time_constant_s = 0.02;
  c.rate_limit_rad_s2 = 0.0;
  EXPECT_THROW(c.validate(), awquad::InputError);
  EXPECT_THROW((RotorDynamics{c, 4}), awquad::InputError);
}

// ---------------------------------------------------------------- drag

// RK4 of a coasting point mass m v' = F_W(v) (no gravity, no thrust).
Vec3 coast_rk4(const DragConfig& d, const Mat3& R_WB, double m, Vec3 v, double t_end, double dt) {
  const Vec3 wind = Vec3::Zero();
  auto f = [&](const Vec3& vv) -> Vec3 {
    return awquad::model::drag_force_W(d, R_WB, vv, wind) / m;
  };
  for (int k = 0; k < static_cast<int>(std::lround(t_end / dt)); ++k) {
    const Vec3 k1 = f(v), k2 = f(v + 0.5 * dt * k1), k3 = f(v + 0.5 * dt * k2), k4 = f(v + dt * k3);
    v += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return v;
}

TEST(Drag, DefaultIsOff) {
  const DragConfig d;
  EXPECT_FALSE(d.enabled());
  EXPECT_EQ(awquad::model::drag_force_W(d, Mat3::Identity(), Vec3(3, -2, 1), Vec3(1, 1, 0)),
            Vec3::Zero());
}

TEST(Drag, ComponentwiseBodyAxisFormula) {
  DragConfig d;
  d.linear_N_s_m = Vec3(0.1, 0.2, 0.3);
  d.quadratic_N_s2_m2 = Vec3(0.01, 0.02, 0.03);
  const Vec3 v_air_B(1.0, -2.0, 3.0);
  // -D_lin v - D_quad |v| v, per axis.
  const Vec3 expected(-0.1 - 0.01, 0.4 + 0.08, -0.9 - 0.27);
  EXPECT_LT((awquad::model::drag_force_B(d, v_air_B) - expected).norm(), 1e-15);
  // In W: R_WB F_B(R_WB^T (v_W - wind_W)); the air velocity, not the ground velocity, counts.
  const Mat3 R = awquad::rotation_from_euler(Vec3(0.3, -0.2, 1.1));
  const Vec3 wind_W(2.0, -1.0, 0.5);
  const Vec3 v_W = R * v_air_B + wind_W;
  EXPECT_LT((awquad::model::air_velocity_B(R, v_W, wind_W) - v_air_B).norm(), 1e-14);
  EXPECT_LT((awquad::model::drag_force_W(d, R, v_W, wind_W) - R * expected).norm(), 1e-14);
  // Moving with the wind: no drag.
  EXPECT_LT(awquad::model::drag_force_W(d, R, wind_W, wind_W).norm(), 1e-15);
}

TEST(Drag, LinearCoastingMatchesExponentialDecay) {
  DragConfig d;
  d.linear_N_s_m = Vec3(0.25, 0.4, 0.6);
  const double m = 1.01, v0 = 4.0;
  // Along each body axis of a tilted body (the velocity stays on that axis).
  const Mat3 R = awquad::rotation_from_euler(Vec3(0.2, 0.1, -0.7));
  for (int axis = 0; axis < 3; ++axis) {
    const Vec3 v0_W = v0 * R.col(axis);
    for (double t : {0.5, 2.0, 5.0}) {
      const Vec3 v = coast_rk4(d, R, m, v0_W, t, 1e-3);
      const double closed = v0 * std::exp(-d.linear_N_s_m[axis] * t / m);
      EXPECT_NEAR(v.dot(R.col(axis)), closed, 1e-10) << "axis " << axis << " t " << t;
      EXPECT_LT((v - v.dot(R.col(axis)) * R.col(axis)).norm(), 1e-12);
    }
  }
}

TEST(Drag, QuadraticCoastingMatchesHyperbolicDecay) {
  DragConfig d;
  d.quadratic_N_s2_m2 = Vec3(0.05, 0.08, 0.12);
  const double m = 1.01;
  const Mat3 R = awquad::rotation_from_euler(Vec3(-0.3, 0.25, 2.0));
  for (int axis = 0; axis < 3; ++axis) {
    for (double v0 : {3.0, -6.0}) {  // both directions: |v| v opposes the motion
      for (double t : {0.5, 2.0, 5.0}) {
        const Vec3 v = coast_rk4(d, R, m, v0 * R.col(axis), t, 1e-3);
        const double a = d.quadratic_N_s2_m2[axis];
        const double closed = v0 / (1.0 + a * std::abs(v0) * t / m);
        EXPECT_NEAR(v.dot(R.col(axis)), closed, 1e-9) << "axis " << axis << " t " << t;
      }
    }
  }
}

TEST(Drag, ValidateNamesTheComponent) {
  DragConfig d;
  d.linear_N_s_m[1] = -1.0;
  try {
    d.validate();
    FAIL();
  } catch (const awquad::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("drag.linear[1] = -1"), std::string::npos) << e.what();
  }
}

}  // namespace
