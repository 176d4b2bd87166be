// Tests for awquad::actuation: the mixer of eq. (55), its inverse (the corrected eq. (54),
// paper_notes §2) and rotor-by-rotor saturation (Remark 5). Oracles: the sign table of the
// docs/paper_notes.md §2 and of eq. (55) typed in here, matrix identities, and clip/deadzone recomputed from
// that table.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "awquad/actuation/mixer.hpp"
#include "awquad/math/error.hpp"
#include "awquad/model/rigid_body.hpp"
#include "awquad/model/vehicle_params.hpp"

namespace {

using awquad::Mat4;
using awquad::Vec3;
using awquad::Vec4;
using awquad::actuation::Mixer;
using awquad::model::VehicleParams;

// Sign table (s1, s2, s3) of paper_notes §2 for rotors 1..4: tau1, tau2 via k l, tau3 via b.
constexpr int kSign[4][3] = {{+1, +1, +1}, {-1, +1, -1}, {-1, -1, +1}, {+1, -1, -1}};

// eq. (55) built from the sign table.
Mat4 mixer_from_table(const VehicleParams& vp) {
  const double k = vp.thrust_coeff, l = vp.arm_length_m, b = vp.drag_coeff;
  Mat4 M;
  for (int i = 0; i < 4; ++i) {
    M(0, i) = k;
    M(1, i) = kSign[i][0] * k * l;
    M(2, i) = kSign[i][1] * k * l;
    M(3, i) = kSign[i][2] * b;
  }
  return M;
}

// Channel scale used for relative comparisons: [N, N m, N m, N m].
double rel_err(const Vec4& a, const Vec4& b) {
  const Vec4 scale(10.0, 0.1, 0.1, 0.02);
  return (a - b).cwiseQuotient(scale).cwiseAbs().maxCoeff();
}

Vec4 my_clip(const Vec4& s, double smax) {
  Vec4 c;
  for (int i = 0; i < 4; ++i) c[i] = std::clamp(s[i], 0.0, smax);
  return c;
}

TEST(Mixer, MatrixIsEq55) {
  const VehicleParams vp;
  const Mixer mx(vp);
  const Mat4 M = mixer_from_table(vp);
  EXPECT_EQ((mx.M() - M).cwiseAbs().maxCoeff(), 0.0);
  // Literal rows of eq. (55).
  const double k = vp.thrust_coeff, kl = vp.thrust_coeff * vp.arm_length_m, b = vp.drag_coeff;
  Mat4 M55;
  M55 << k, k, k, k, kl, -kl, -kl, kl, kl, kl, -kl, -kl, b, -b, b, -b;
  EXPECT_EQ((mx.M() - M55).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_DOUBLE_EQ(mx.s_max(), 628.0 * 628.0);
}

TEST(Mixer, InverseIsExact) {
  for (double scale : {1.0, 3.0, 0.2}) {
    VehicleParams vp;
    vp.thrust_coeff *= scale;
    vp.arm_length_m *= 1.0 / scale + 0.5;
    vp.drag_coeff *= scale * scale;
    const Mixer mx(vp);
    EXPECT_LT((mx.M() * mx.M_inv() - Mat4::Identity()).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((mx.M_inv() * mx.M() - Mat4::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Mixer, InverseHasCorrectedEq54Signs) {
  const VehicleParams vp;
  const Mixer mx(vp);
  const double k = vp.thrust_coeff, l = vp.arm_length_m, b = vp.drag_coeff;
  for (int i = 0; i < 4; ++i) {
    const double rel = 1e-14;
    EXPECT_NEAR(mx.M_inv()(i, 0), 1.0 / (4 * k), rel / (4 * k)) << "rotor " << i + 1;
    EXPECT_NEAR(mx.M_inv()(i, 1), kSign[i][0] / (4 * k * l), rel / (4 * k * l)) << "rotor " << i + 1;
    EXPECT_NEAR(mx.M_inv()(i, 2), kSign[i][1] / (4 * k * l), rel / (4 * k * l)) << "rotor " << i + 1;
    EXPECT_NEAR(mx.M_inv()(i, 3), kSign[i][2] / (4 * b), rel / (4 * b)) << "rotor " << i + 1;
  }
}

TEST(Mixer, SingleRotorTorqueSigns) {
  // Rotor i alone at speed^2 s: thrust k s, torques by the table; rotors 1, 3 give +b yaw.
  const VehicleParams vp;
  const Mixer mx(vp);
  const double s = 1e5;
  for (int i = 0; i < 4; ++i) {
    Vec4 si = Vec4::Zero();
    si[i] = s;
    const Vec4 u = mx.M() * si;
    EXPECT_DOUBLE_EQ(u[0], vp.thrust_coeff * s);
    EXPECT_DOUBLE_EQ(u[1], kSign[i][0] * vp.thrust_coeff * vp.arm_length_m * s);
    EXPECT_DOUBLE_EQ(u[2], kSign[i][1] * vp.thrust_coeff * vp.arm_length_m * s);
    EXPECT_DOUBLE_EQ(u[3], kSign[i][2] * vp.drag_coeff * s);
  }
  // Yaw sign convention: a pure positive yaw command speeds up rotors 1 and 3 only.
  const Vec4 s_yaw = mx.M_inv() * Vec4(0.0, 0.0, 0.0, 0.01);
  EXPECT_GT(s_yaw[0], 0.0);
  EXPECT_LT(s_yaw[1], 0.0);
  EXPECT_GT(s_yaw[2], 0.0);
  EXPECT_LT(s_yaw[3], 0.0);
  EXPECT_NEAR(s_yaw[0], 0.01 / (4 * vp.drag_coeff), 1e-9);
}

TEST(Mixer, HoverTrimThroughMixerGivesZeroAcceleration) {
  const VehicleParams vp;
  const Mixer mx(vp);
  const double w = std::sqrt(vp.mass_kg * vp.gravity / (4.0 * vp.thrust_coeff));
  EXPECT_NEAR(w, 574.7, 0.1);
  const Vec4 u = mx.M() * Vec4::Constant(w * w);
  EXPECT_NEAR(u[0], vp.mass_kg * vp.gravity, 1e-12);
  EXPECT_LT(u.tail<3>().cwiseAbs().maxCoeff(), 1e-15);
  const Vec3 a = awquad::model::translational_acceleration_eq3(vp, awquad::Mat3::Identity(), u[0],
                                                                Vec3::Zero());
  EXPECT_LT(a.norm(), 1e-12);
  // Going back: the hover command asks for w_h on every rotor.
  const auto out = mx.apply(Vec4(vp.mass_kg * vp.gravity, 0, 0, 0), true);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(out.w_app.head<4>()[i], 574.7, 0.1);
  EXPECT_FALSE(out.any_rotor_saturated);
}

TEST(Mixer, ApplyWithoutSaturationReturnsCommand) {
  const VehicleParams vp;
  const Mixer mx(vp);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> T(-5.0, 40.0), tq(-1.0, 1.0), yw(-0.1, 0.1);
  for (int n = 0; n < 100; ++n) {
    const Vec4 u(T(rng), tq(rng), tq(rng), yw(rng));  // far outside the limits, on purpose
    const auto out = mx.apply(u, false);
    EXPECT_EQ(out.u_cmd, u);
    EXPECT_EQ(out.u_app, u);
    EXPECT_EQ(out.deadzone, Vec4::Zero());
    EXPECT_EQ(out.s_app.head<4>(), out.s_cmd.head<4>());
    EXPECT_LT(rel_err(mixer_from_table(vp) * out.s_cmd.head<4>(), u),
              1e-12);            // s_cmd solves M s = u
    for (int i = 0; i < 4; ++i)  // signed square root
      EXPECT_NEAR(out.w_app.head<4>()[i] * std::abs(out.w_app.head<4>()[i]), out.s_cmd.head<4>()[i],
                  1e-9 * std::max(1.0, std::abs(out.s_cmd.head<4>()[i])));
  }
  // A command that needs a negative squared speed gives a negative rotor speed.
  const auto neg = mx.apply(Vec4(0.0, 0.5, 0.0, 0.0), false);
  EXPECT_TRUE(neg.any_rotor_saturated);
  EXPECT_LT(neg.w_app.head<4>()[1], 0.0);
  EXPECT_EQ(awquad::actuation::signed_sqrt(-4.0), -2.0);
  EXPECT_EQ(awquad::actuation::signed_sqrt(9.0), 3.0);
  EXPECT_EQ(awquad::actuation::signed_sqrt(0.0), 0.0);
}

TEST(Mixer, ApplyWithSaturationInsideLimitsIsIdentity) {
  const VehicleParams vp;
  const Mixer mx(vp);
  const Mat4 M = mixer_from_table(vp);
  const double smax = vp.rotor_speed_max * vp.rotor_speed_max;
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> s(0.01 * smax, 0.99 * smax);
  for (int n = 0; n < 200; ++n) {
    const Vec4 s_in(s(rng), s(rng), s(rng), s(rng));
    const Vec4 u = M * s_in;
    const auto out = mx.apply(u, true);
    EXPECT_FALSE(out.any_rotor_saturated);
    EXPECT_LT(rel_err(out.u_app, u), 1e-12);
    EXPECT_LT(rel_err(out.deadzone, Vec4::Zero()), 1e-12);
    EXPECT_LT((out.s_app.head<4>() - s_in).cwiseAbs().maxCoeff(), 1e-12 * smax);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(out.w_app.head<4>()[i], std::sqrt(s_in[i]), 1e-9);
    EXPECT_LT(rel_err(mx.saturate(u), u), 1e-12);
    EXPECT_LT(rel_err(mx.deadzone(u), Vec4::Zero()), 1e-12);
  }
}

TEST(Mixer, SaturatedCommandClipsRotorByRotor) {
  const VehicleParams vp;
  const Mixer mx(vp);
  const Mat4 M = mixer_from_table(vp);
  const double smax = vp.rotor_speed_max * vp.rotor_speed_max;
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> s(-0.6 * smax, 1.6 * smax);
  int n_sat = 0;
  for (int n = 0; n < 300; ++n) {
    const Vec4 s_cmd(s(rng), s(rng), s(rng), s(rng));
    const Vec4 u = M * s_cmd;
    const auto out = mx.apply(u, true);
    const Vec4 s_app = my_clip(s_cmd, smax);
    const bool sat = (s_cmd.array() < 0.0).any() || (s_cmd.array() > smax).any();
    n_sat += sat ? 1 : 0;
    EXPECT_EQ(out.any_rotor_saturated, sat);
    EXPECT_LT((out.s_cmd.head<4>() - s_cmd).cwiseAbs().maxCoeff(), 1e-9 * smax);
    EXPECT_LT((out.s_app.head<4>() - s_app).cwiseAbs().maxCoeff(), 1e-9 * smax);
    EXPECT_GE(out.s_app.head<4>().minCoeff(), 0.0);
    EXPECT_LE(out.s_app.head<4>().maxCoeff(), smax);
    EXPECT_LT(rel_err(out.u_app, M * s_app), 1e-12);
    EXPECT_LT(rel_err(out.deadzone, u - M * s_app), 1e-12);
    EXPECT_EQ(out.u_cmd, u);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(out.w_app.head<4>()[i], std::sqrt(s_app[i]), 1e-9);
    EXPECT_LT(rel_err(mx.saturate(u), M * s_app), 1e-12);
    EXPECT_LT(rel_err(mx.deadzone(u), u - M * s_app), 1e-12);
    awquad::RotorVec s_cmd8 = awquad::RotorVec::Zero();
    s_cmd8.head<4>() = s_cmd;
    EXPECT_EQ(Vec4(mx.clip(s_cmd8).head<4>()), s_app);
  }
  EXPECT_GT(n_sat, 250);  // the sample really exercises saturation
}

// Mixer::apply writes its products out (math/small_products.hpp) and builds the record in
// place: every field must be the bits of the Eigen computation it replaced, typed in here.
TEST(Mixer, ApplyEqualsTheEigenComputationBitForBit) {
  const VehicleParams vp;
  const Mixer mx(vp);
  const double smax = mx.s_max();
  std::mt19937 rng(14);
  std::uniform_real_distribution<double> s(-0.6 * smax, 1.6 * smax);
  const auto same = [](const Vec4& a, const Vec4& b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  for (int n = 0; n < 3000; ++n) {
    const Vec4 u = mx.M() * Vec4(s(rng), s(rng), s(rng), s(rng));
    for (const bool saturate : {true, false}) {
      const auto out = mx.apply(u, saturate);
      const Vec4 s_cmd = mx.M_inv() * u;
      const Vec4 s_app = saturate ? Vec4(s_cmd.cwiseMax(0.0).cwiseMin(smax)) : s_cmd;
      const Vec4 u_app = saturate ? Vec4(mx.M() * s_app) : u;
      ASSERT_TRUE(same(out.u_cmd, u));
      ASSERT_TRUE(same(out.s_cmd.head<4>(), s_cmd)) << n;
      ASSERT_TRUE(same(out.s_app.head<4>(), s_app)) << n;
      ASSERT_TRUE(same(out.u_app, u_app)) << n;
      ASSERT_TRUE(same(out.deadzone, Vec4(u - u_app))) << n;
      for (int i = 0; i < 4; ++i) {
        const double w = s_app[i] >= 0.0 ? std::sqrt(s_app[i]) : -std::sqrt(-s_app[i]);
        ASSERT_EQ(std::memcmp(&out.w_app[i], &w, sizeof w), 0) << n;
      }
      ASSERT_EQ(out.any_rotor_saturated, (s_cmd.array() < 0.0).any() || (s_cmd.array() > smax).any());
      ASSERT_TRUE(same(mx.saturate(u), Vec4(mx.M() * Vec4(s_cmd.cwiseMax(0.0).cwiseMin(smax)))));
    }
  }
}

// Mixer::apply_into fills a caller's record in place (ClosedLoop's step record): every byte
// as apply() gives it, whatever the record held before, also when u_cmd is the record's own
// u_cmd (every input is read before the record is written).
TEST(Mixer, ApplyIntoEqualsApplyBitForBitAlsoInPlace) {
  const VehicleParams vp;
  const Mixer mx(vp);
  const double smax = mx.s_max();
  std::mt19937 rng(15);
  std::uniform_real_distribution<double> s(-0.6 * smax, 1.6 * smax);
  const auto same = [](const awquad::actuation::ActuatorOutput& a,
                       const awquad::actuation::ActuatorOutput& b) {
    const auto eq = [](const Vec4& x, const Vec4& y) { return std::memcmp(&x, &y, sizeof x) == 0; };
    return eq(a.u_cmd, b.u_cmd) && eq(a.s_cmd.head<4>(), b.s_cmd.head<4>()) &&
           eq(a.s_app.head<4>(), b.s_app.head<4>()) && eq(a.w_app.head<4>(), b.w_app.head<4>()) &&
           eq(a.u_app, b.u_app) && eq(a.deadzone, b.deadzone) &&
           a.any_rotor_saturated == b.any_rotor_saturated;
  };
  for (int n = 0; n < 3000; ++n) {
    const Vec4 u = mx.M() * Vec4(s(rng), s(rng), s(rng), s(rng));
    for (const bool saturate : {true, false}) {
      const auto ref = mx.apply(u, saturate);
      awquad::actuation::ActuatorOutput out;
      out.s_cmd.head<4>().setConstant(NAN);
      out.deadzone.setConstant(7.0);
      out.any_rotor_saturated = !ref.any_rotor_saturated;
      mx.apply_into(u, saturate, out);
      ASSERT_TRUE(same(out, ref)) << n;
      awquad::actuation::ActuatorOutput self;
      self.u_cmd = u;
      self.u_app.setConstant(-3.0);
      mx.apply_into(self.u_cmd, saturate, self);
      ASSERT_TRUE(same(self, ref)) << n;
    }
  }
}

TEST(Mixer, SaturationExampleFullThrottle) {
  // Commanding 20 N with no torque: every rotor is clipped to w_max, thrust T_max, Dz = 20 - T_max.
  const VehicleParams vp;
  const Mixer mx(vp);
  const auto out = mx.apply(Vec4(20.0, 0.0, 0.0, 0.0), true);
  const double Tmax = 4.0 * vp.thrust_coeff * 628.0 * 628.0;
  EXPECT_NEAR(out.u_app[0], Tmax, 1e-12);
  EXPECT_NEAR(out.deadzone[0], 20.0 - Tmax, 1e-12);
  EXPECT_LT(out.u_app.tail<3>().cwiseAbs().maxCoeff(), 1e-15);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(out.w_app.head<4>()[i], 628.0, 1e-9);
  // Zero thrust and a roll torque: rotors 2, 3 would need negative speed^2 and are cut to 0.
  const auto roll = mx.apply(Vec4(0.0, 0.05, 0.0, 0.0), true);
  EXPECT_EQ(roll.s_app.head<4>()[1], 0.0);
  EXPECT_EQ(roll.s_app.head<4>()[2], 0.0);
  EXPECT_NEAR(roll.u_app[1], 0.025, 1e-15);  // half the torque survives
  EXPECT_NEAR(roll.u_app[0], 0.025 / vp.arm_length_m, 1e-13);
}

// ---- Rotor geometry as data (model::mixer_matrix_eq55, model::mixer_inverse_eq54) ----

// The closed forms the mixer had before the geometry became data, typed in: eq. (55) and the
// corrected eq. (54) for the X frame of arm l.
Mat4 x_frame_M_closed_form(double k, double l, double b) {
  Mat4 M;
  M << k, k, k, k,              //
      k * l, -k * l, -k * l, k * l,  //
      k * l, k * l, -k * l, -k * l,  //
      b, -b, b, -b;
  return M;
}
Mat4 x_frame_M_inv_closed_form(double k, double l, double b) {
  const double a = 1.0 / (4.0 * k), c = 1.0 / (4.0 * k * l), d = 1.0 / (4.0 * b);
  Mat4 Mi;
  Mi << a, c, c, d,  //
      a, -c, c, -d,  //
      a, -c, -c, d,  //
      a, c, -c, -d;
  return Mi;
}

std::vector<awquad::model::Rotor> plus_frame(double L) {
  return {{Vec3(L, 0, 0), +1}, {Vec3(0, L, 0), -1}, {Vec3(-L, 0, 0), +1}, {Vec3(0, -L, 0), -1}};
}

void expect_entrywise_equal(const Mat4& a, const Mat4& b) {
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) EXPECT_EQ(a(r, c), b(r, c)) << "entry (" << r << ", " << c << ")";
}

TEST(RotorGeometry, DefaultXFrameGivesTodaysMatricesBitForBit) {
  // Bit-identity of the paper's runs rests on this: the matrices derived from the default
  // rotor positions equal the closed forms entry by entry (==, not a tolerance), for the
  // paper's values and for others.
  for (double scale : {1.0, 3.0, 0.2, 1.7}) {
    VehicleParams vp;
    vp.thrust_coeff *= scale;
    vp.arm_length_m *= 1.0 / scale + 0.5;
    vp.drag_coeff *= scale * scale;
    SCOPED_TRACE(scale);
    const double k = vp.thrust_coeff, l = vp.arm_length_m, b = vp.drag_coeff;
    expect_entrywise_equal(awquad::model::mixer_matrix_eq55(vp), x_frame_M_closed_form(k, l, b));
    const Mixer mx(vp);
    expect_entrywise_equal(mx.M(), x_frame_M_closed_form(k, l, b));
    expect_entrywise_equal(mx.M_inv(), x_frame_M_inv_closed_form(k, l, b));
  }
}

TEST(RotorGeometry, ExplicitXFrameRotorsEqualTheDefault) {
  VehicleParams def, expl;
  const auto x = awquad::model::x_frame_rotors(expl.arm_length_m);
  expl.rotors.assign(x.begin(), x.end());
  expect_entrywise_equal(Mixer(expl).M(), Mixer(def).M());
  expect_entrywise_equal(Mixer(expl).M_inv(), Mixer(def).M_inv());
}

TEST(RotorGeometry, PlusFrameClosedForm) {
  VehicleParams vp;
  const double L = 0.16758, k = vp.thrust_coeff, b = vp.drag_coeff;
  vp.rotors = plus_frame(L);
  EXPECT_NO_THROW(vp.validate());
  const Mixer mx(vp);
  // Front, right, rear, left: roll from the side rotors, pitch from front and rear.
  Mat4 M;
  M << k, k, k, k,          //
      0, -k * L, 0, k * L,  //
      k * L, 0, -k * L, 0,  //
      b, -b, b, -b;
  EXPECT_EQ((mx.M() - M).cwiseAbs().maxCoeff(), 0.0);
  // The inverse: w_i^2 = T/(4k) + ... with 1/(2kL) on the two rotors of each torque axis.
  Mat4 Mi;
  const double a = 1 / (4 * k), c = 1 / (2 * k * L), d = 1 / (4 * b);
  Mi << a, 0, c, d,  //
      a, -c, 0, -d,  //
      a, 0, -c, d,   //
      a, c, 0, -d;
  EXPECT_LT(((mx.M_inv() - Mi).cwiseQuotient(Mi.cwiseAbs() + Mat4::Constant(1.0))).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((mx.M() * mx.M_inv() - Mat4::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((mx.M_inv() * mx.M() - Mat4::Identity()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(RotorGeometry, AsymmetricFrameInvertsExactly) {
  // An H-like frame with unequal arms and the rotors off the x axis: the rows of M are not
  // orthogonal, so the inverse comes from the LU path.
  VehicleParams vp;
  vp.rotors = {{Vec3(0.15, -0.10, -0.02), +1}, {Vec3(0.14, 0.11, -0.02), -1},
               {Vec3(-0.10, 0.13, 0.0), +1}, {Vec3(-0.11, -0.12, 0.0), -1}};
  EXPECT_NO_THROW(vp.validate());
  const Mixer mx(vp);
  EXPECT_LT((mx.M() * mx.M_inv() - Mat4::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((mx.M_inv() * mx.M() - Mat4::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  // Rotor 1 alone: thrust k s, roll -y k s, pitch x k s, yaw +b s (spin +1).
  const double s = 1e5, k = vp.thrust_coeff;
  const Vec4 u = mx.M() * Vec4(s, 0, 0, 0);
  EXPECT_DOUBLE_EQ(u[0], k * s);
  EXPECT_DOUBLE_EQ(u[1], 0.10 * k * s);
  EXPECT_DOUBLE_EQ(u[2], 0.15 * k * s);
  EXPECT_DOUBLE_EQ(u[3], vp.drag_coeff * s);
}

std::string validation_error(const VehicleParams& vp) {
  try {
    vp.validate();
  } catch (const awquad::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(RotorGeometry, BadGeometryIsRejectedWithTheReason) {
  VehicleParams vp;
  vp.rotors = plus_frame(0.15);
  vp.rotors[1].spin = +1;
  vp.rotors[3].spin = +1;  // every rotor the same spin: yaw is a multiple of thrust
  std::string e = validation_error(vp);
  EXPECT_NE(e.find("vehicle.rotors: the mixer M of eq. (55) is singular (rank 3 of 4)"), std::string::npos) << e;
  EXPECT_NE(e.find("every rotor has the same spin"), std::string::npos) << e;

  vp.rotors = plus_frame(0.15);  // all on the x axis: no roll torque
  for (auto& r : vp.rotors) r.position_B.y() = 0.0;
  e = validation_error(vp);
  EXPECT_NE(e.find("no rotor produces roll torque tau1"), std::string::npos) << e;
  EXPECT_NE(e.find("every rotor has y = 0"), std::string::npos) << e;

  vp.rotors = plus_frame(0.15);  // rotors on one line x = y: roll and pitch coupled
  for (auto& r : vp.rotors) r.position_B.y() = r.position_B.x() + r.position_B.y();
  for (auto& r : vp.rotors) r.position_B.x() = r.position_B.y();
  e = validation_error(vp);
  EXPECT_NE(e.find("is singular"), std::string::npos) << e;
  EXPECT_NE(e.find("roll torque tau1, pitch torque tau2"), std::string::npos) << e;

  vp.rotors = plus_frame(0.15);  // the centre of mass behind every rotor
  for (auto& r : vp.rotors) r.position_B.x() += 0.5;
  e = validation_error(vp);
  EXPECT_NE(e.find("hovering needs rotor 1 at w^2 = "), std::string::npos) << e;

  vp.rotors = plus_frame(0.15);
  vp.rotors[2].spin = 0;
  e = validation_error(vp);
  EXPECT_NE(e.find("vehicle.rotors[2].spin = 0: expected 1"), std::string::npos) << e;

  vp.rotors = plus_frame(0.15);
  vp.rotors[0].position_B.z() = 1e3;
  e = validation_error(vp);
  EXPECT_NE(e.find("vehicle.rotors[0].position_B[2] = 1000: expected a value in [-100, 100]"), std::string::npos) << e;

  vp.rotors = plus_frame(0.15);
  vp.rotors.pop_back();
  e = validation_error(vp);
  EXPECT_NE(e.find("vehicle.rotors: 3 rotor(s) given: expected 4 to 8"), std::string::npos) << e;
  vp.rotors.assign(9, plus_frame(0.15)[0]);
  e = validation_error(vp);
  EXPECT_NE(e.find("vehicle.rotors: 9 rotor(s) given: expected 4 to 8"), std::string::npos) << e;
}

}  // namespace
