// Tests for awquad::model: eq. (3) translational dynamics, eq. (4) rotational dynamics and the
// quaternion RK4 integrator. Oracles: closed-form motion (free fall, constant force, pure roll,
// torque-free axisymmetric precession), conservation laws of the torque-free rigid body, and an
// independent Euler-angle integrator written here (Phi_dot = Q^-1 omega, eq. 8).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>

#include "awquad/math/error.hpp"
#include "awquad/math/rotation.hpp"
#include "awquad/model/rigid_body.hpp"
#include "awquad/model/vehicle_params.hpp"

namespace {

using awquad::Mat3;
using awquad::Quat;
using awquad::Vec3;
using awquad::model::PlantInput;
using awquad::model::RigidBodyState;
using awquad::model::VehicleParams;

constexpr double kPi = std::numbers::pi;

Mat3 Rx(double a) {
  Mat3 R;
  R << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return R;
}

double wrap_pi(double a) { return std::remainder(a, 2.0 * kPi); }

RigidBodyState integrate(const VehicleParams& vp, RigidBodyState x, const PlantInput& u, double dt,
                         int steps) {
  for (int k = 0; k < steps; ++k) x = awquad::model::rk4_step(vp, x, u, dt);
  return x;
}

TEST(VehicleParams, PaperDefaultsAndDerivedFigures) {
  const VehicleParams vp;
  // Hand formula sqrt(m g / (4 k)) with the paper's values (paper_notes §3: 574.7 rad/s).
  const double w_h = std::sqrt(1.01 * 9.81 / (4.0 * 7.5e-6));
  EXPECT_NEAR(w_h, 574.7, 0.1);
  EXPECT_NEAR(vp.hover_rotor_speed(), 574.7, 0.1);
  EXPECT_NEAR(vp.hover_rotor_speed(), w_h, 1e-12 * w_h);
  EXPECT_NEAR(vp.hover_rotor_speed() / vp.rotor_speed_max, 0.915, 5e-4);
  EXPECT_NEAR(vp.thrust_max(), 11.83, 5e-3);  // 4 k w_max^2
  EXPECT_NEAR(vp.thrust_max() / (vp.mass_kg * vp.gravity), 1.19, 5e-3);
  EXPECT_NO_THROW(vp.validate());
  Mat3 I = Mat3::Zero();
  I.diagonal() << 0.00585, 0.0054, 0.007;
  EXPECT_EQ(vp.inertia(), I);
}

TEST(VehicleParams, ValidateRejectsBadValues) {
  VehicleParams vp;
  vp.mass_kg = -1.0;
  EXPECT_THROW(vp.validate(), awquad::InputError);
  vp = VehicleParams{};
  vp.inertia_diag.y() = 0.0;
  try {
    vp.validate("veh");
    FAIL() << "expected InputError";
  } catch (const awquad::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("veh.inertia[1]"), std::string::npos) << e.what();
  }
  vp = VehicleParams{};
  vp.rotor_speed_max = std::nan("");
  EXPECT_THROW(vp.validate(), awquad::InputError);
}

TEST(Translational, HoverTrimGivesZeroAcceleration) {
  const VehicleParams vp;
  const double w = vp.hover_rotor_speed();
  const double T = 4.0 * vp.thrust_coeff * w * w;  // four rotors, thrust k w^2 each
  const Vec3 a = awquad::model::translational_acceleration_eq3(vp, Mat3::Identity(), T, Vec3::Zero());
  EXPECT_LT(a.norm(), 1e-12);
  // Same at any yaw: the thrust axis is still vertical.
  const Mat3 R = awquad::rotation_from_euler(Vec3(0.0, 0.0, 1.1));
  EXPECT_LT(awquad::model::translational_acceleration_eq3(vp, R, T, Vec3::Zero()).norm(), 1e-12);
}

TEST(Translational, Eq3ComponentsAsPrinted) {
  // Compare with the scalar form of eq. (3) (plus f_ext/m) at random attitudes.
  const VehicleParams vp;
  const double T = 7.3;
  const Vec3 f(0.4, -2.0, 0.7);
  for (double phi : {-0.7, 0.1, 0.9})
    for (double th : {-0.5, 0.3})
      for (double psi : {-2.0, 0.6}) {
        const double cf = std::cos(phi), sf = std::sin(phi), ct = std::cos(th), st = std::sin(th),
                     cp = std::cos(psi), sp = std::sin(psi), m = vp.mass_kg;
        const Vec3 expect(-T * (cf * st * cp + sf * sp) / m + f.x() / m,
                          -T * (cf * st * sp - sf * cp) / m + f.y() / m,
                          vp.gravity - T * cf * ct / m + f.z() / m);
        const Vec3 a = awquad::model::translational_acceleration_eq3(
            vp, awquad::rotation_from_euler(Vec3(phi, th, psi)), T, f);
        EXPECT_LT((a - expect).norm(), 1e-13);
      }
}

TEST(Translational, FreeFallClosedForm) {
  const VehicleParams vp;
  RigidBodyState x;
  x.p_W = Vec3(1.0, -2.0, 3.0);
  x.v_W = Vec3(0.5, 0.2, -4.0);
  x.q_WB = awquad::quaternion_from_euler(Vec3(0.3, -0.2, 1.0));
  x.omega_B = Vec3(0.4, -0.3, 0.2);  // attitude is irrelevant without thrust
  const PlantInput u;                // thrust 0, no torque, no force
  const double dt = 1e-3, t = 2.0;
  const RigidBodyState y = integrate(vp, x, u, dt, 2000);
  const Vec3 e3 = Vec3::UnitZ();
  const Vec3 p = x.p_W + x.v_W * t + 0.5 * vp.gravity * t * t * e3;
  const Vec3 v = x.v_W + vp.gravity * t * e3;
  EXPECT_LT((y.p_W - p).norm(), 1e-9);
  EXPECT_LT((y.v_W - v).norm(), 1e-9);
}

TEST(Translational, ConstantForceAndFixedThrustClosedForm) {
  const VehicleParams vp;
  RigidBodyState x;
  x.p_W = Vec3(0.0, 1.5, 3.0);
  x.v_W = Vec3(-1.0, 0.0, 0.3);
  const Vec3 Phi(0.2, -0.1, 0.5);
  x.q_WB = awquad::quaternion_from_euler(Phi);
  PlantInput u;
  u.thrust_N = 8.0;
  u.f_ext_W = Vec3(0.0, 2.0, -0.5);  // the paper's gust is 2 N along +y
  const double t = 2.0;
  const RigidBodyState y = integrate(vp, x, u, 1e-3, 2000);
  // a = g e3 - (T/m) R e3 + f/m, constant since omega = 0 keeps the attitude.
  const Mat3 R = awquad::rotation_from_euler(Phi);
  const Vec3 a = vp.gravity * Vec3::UnitZ() - (u.thrust_N / vp.mass_kg) * (R * Vec3::UnitZ()) +
                 u.f_ext_W / vp.mass_kg;
  EXPECT_LT((y.p_W - (x.p_W + x.v_W * t + 0.5 * a * t * t)).norm(), 1e-9);
  EXPECT_LT((y.v_W - (x.v_W + a * t)).norm(), 1e-9);
  EXPECT_LT((y.R_WB() - R).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(Rotational, Eq4MatchesEulerEquations) {
  const VehicleParams vp;
  const Vec3 I = vp.inertia_diag, w(1.3, -0.7, 2.1), tau(0.01, -0.02, 0.005);
  const Vec3 wd = awquad::model::angular_acceleration_eq4(vp, w, tau);
  // eq. (5): I_i omega_dot_i = Omega_i + tau_i
  EXPECT_NEAR(wd.x(), ((I.y() - I.z()) * w.y() * w.z() + tau.x()) / I.x(), 1e-12);
  EXPECT_NEAR(wd.y(), ((I.z() - I.x()) * w.x() * w.z() + tau.y()) / I.y(), 1e-12);
  EXPECT_NEAR(wd.z(), ((I.x() - I.y()) * w.x() * w.y() + tau.z()) / I.z(), 1e-12);
}

TEST(Rotational, TorqueFreeSpinConservesEnergyAndMomentum) {
  const VehicleParams vp;  // inertia (0.00585, 0.0054, 0.007): asymmetric
  RigidBodyState x;
  x.q_WB = awquad::quaternion_from_euler(Vec3(0.1, 0.2, -0.3));
  x.omega_B = Vec3(3.0, 0.2, 5.0);
  const Vec3 I = vp.inertia_diag;
  auto energy = [&](const RigidBodyState& s) { return 0.5 * s.omega_B.dot(I.cwiseProduct(s.omega_B)); };
  auto momentum = [&](const RigidBodyState& s) {
    return Vec3(s.q_WB.normalized().toRotationMatrix() * I.cwiseProduct(s.omega_B));
  };
  const double E0 = energy(x);
  const Vec3 H0 = momentum(x);
  EXPECT_NEAR(awquad::model::kinetic_energy(vp, x), E0, 1e-15);
  EXPECT_LT((awquad::model::angular_momentum_W(vp, x) - H0).norm(), 1e-15);
  const PlantInput u;
  double worst_E = 0.0, worst_H = 0.0, worst_w1 = 0.0;
  for (int k = 0; k < 5000; ++k) {
    x = awquad::model::rk4_step(vp, x, u, 1e-3);
    worst_E = std::max(worst_E, std::abs(energy(x) - E0) / E0);
    worst_H = std::max(worst_H, (momentum(x) - H0).norm() / H0.norm());
    worst_w1 = std::max(worst_w1, std::abs(x.omega_B.y()));
  }
  EXPECT_LT(worst_E, 1e-9);
  EXPECT_LT(worst_H, 1e-9);
  // The motion is not trivial: omega_2 moves well away from its initial 0.2 rad/s.
  EXPECT_GT(worst_w1, 1.0);
  // kinetic_energy() adds the translational part (the body falls freely under gravity).
  EXPECT_NEAR(awquad::model::kinetic_energy(vp, x),
              energy(x) + 0.5 * vp.mass_kg * x.v_W.squaredNorm(), 1e-12);
  EXPECT_NEAR(x.v_W.z(), vp.gravity * 5.0, 1e-9);
}

// Independent Euler-angle integrator: state (Phi, omega), Phi_dot = Q^-1(Phi) omega written
// out here, Euler's equations for omega_dot; torque held over the step, as rk4_step does.
struct EulerState {
  Vec3 Phi, w;
};
EulerState euler_rhs(const Vec3& I, const EulerState& s, const Vec3& tau) {
  const double cf = std::cos(s.Phi.x()), sf = std::sin(s.Phi.x());
  const double ct = std::cos(s.Phi.y()), tt = std::tan(s.Phi.y());
  const Vec3& w = s.w;
  const Vec3 Phi_dot(w.x() + (sf * w.y() + cf * w.z()) * tt, cf * w.y() - sf * w.z(),
                     (sf * w.y() + cf * w.z()) / ct);
  const Vec3 w_dot(((I.y() - I.z()) * w.y() * w.z() + tau.x()) / I.x(),
                   ((I.z() - I.x()) * w.z() * w.x() + tau.y()) / I.y(),
                   ((I.x() - I.y()) * w.x() * w.y() + tau.z()) / I.z());
  return {Phi_dot, w_dot};
}
EulerState euler_rk4(const Vec3& I, const EulerState& s, const Vec3& tau, double h) {
  auto add = [](const EulerState& a, const EulerState& d, double c) {
    return EulerState{a.Phi + c * d.Phi, a.w + c * d.w};
  };
  const EulerState k1 = euler_rhs(I, s, tau);
  const EulerState k2 = euler_rhs(I, add(s, k1, h / 2), tau);
  const EulerState k3 = euler_rhs(I, add(s, k2, h / 2), tau);
  const EulerState k4 = euler_rhs(I, add(s, k3, h), tau);
  return {s.Phi + h / 6 * (k1.Phi + 2 * k2.Phi + 2 * k3.Phi + k4.Phi),
          s.w + h / 6 * (k1.w + 2 * k2.w + 2 * k3.w + k4.w)};
}

TEST(Rotational, QuaternionAttitudeMatchesEulerAngleIntegration) {
  const VehicleParams vp;
  const Vec3 I = vp.inertia_diag;
  const Vec3 Phi0(0.2, -0.3, 0.4), w0(0.05, 0.05, -0.1);
  RigidBodyState x;
  x.q_WB = awquad::quaternion_from_euler(Phi0);
  x.omega_B = w0;
  EulerState e{Phi0, w0};
  const double dt = 1e-3;
  double worst_angle = 0.0, worst_rate = 0.0, max_theta = 0.0, max_phi = 0.0;
  for (int k = 0; k < 3000; ++k) {
    const double t = k * dt;
    // Smooth torque profile (held over each step).
    const Vec3 tau(I.x() * 1.6 * std::cos(2.0 * t), I.y() * 1.2 * std::cos(3.0 * t),
                   I.z() * 1.0 * std::cos(1.5 * t));
    PlantInput u;
    u.tau_B = tau;
    x = awquad::model::rk4_step(vp, x, u, dt);
    e = euler_rk4(I, e, tau, dt);
    const Vec3 Phi_q = x.euler();
    for (int i = 0; i < 3; ++i)
      worst_angle = std::max(worst_angle, std::abs(wrap_pi(Phi_q[i] - e.Phi[i])));
    worst_rate = std::max(worst_rate, (x.omega_B - e.w).norm());
    max_theta = std::max(max_theta, std::abs(e.Phi.y()));
    max_phi = std::max(max_phi, std::abs(e.Phi.x()));
  }
  EXPECT_LT(max_theta, 60.0 * kPi / 180.0);
  EXPECT_GT(max_phi, 0.5);  // the attitude really moves
  EXPECT_LT(worst_angle, 1e-8);
  EXPECT_LT(worst_rate, 1e-8);
}

TEST(Rotational, FlipKeepsUnitQuaternionAndMatchesPureRoll) {
  const VehicleParams vp;
  RigidBodyState x;  // level, at rest
  PlantInput u;
  u.tau_B = Vec3(0.05, 0.0, 0.0);  // large roll torque: 8.5 rad/s^2, > 1.3 turns in 1.4 s
  const double alpha = u.tau_B.x() / vp.inertia_diag.x(), dt = 1e-3;
  double worst_norm = 0.0, worst_R = 0.0;
  for (int k = 1; k <= 1400; ++k) {
    x = awquad::model::rk4_step(vp, x, u, dt);
    const double t = k * dt;
    worst_norm = std::max(worst_norm, std::abs(x.q_WB.norm() - 1.0));
    // Rotation about a principal axis stays about it: R(t) = Rx(alpha t^2 / 2).
    worst_R = std::max(worst_R, (x.R_WB() - Rx(0.5 * alpha * t * t)).cwiseAbs().maxCoeff());
    const Vec3 Phi = x.euler();
    ASSERT_TRUE(Phi.allFinite()) << "t = " << t;
    ASSERT_LE(std::abs(Phi.y()), kPi / 2 + 1e-12);
  }
  EXPECT_GT(0.5 * alpha * 1.4 * 1.4, 2.0 * kPi);  // it did flip over at least once
  EXPECT_LT(worst_norm, 1e-14);
  EXPECT_LT(worst_R, 1e-9);
  EXPECT_NEAR(x.omega_B.x(), alpha * 1.4, 1e-10);
  EXPECT_NEAR(x.omega_B.y(), 0.0, 1e-14);
  EXPECT_NEAR(x.omega_B.z(), 0.0, 1e-14);
}

// Closed-form torque-free motion of an axisymmetric body (I1 = I2): with H_W constant,
// h = H/|H|, mu = |H|/I1, lambda = (I3 - I1) omega_3 / I1,
//   R(t) = exp(mu t [h]x) R0 exp(-lambda t [e3]x),  omega_B(t) = mu R^T h - lambda e3.
struct Axisymmetric {
  VehicleParams vp;
  RigidBodyState x0;
  Vec3 h;
  double mu, lambda;
  Axisymmetric() {
    vp.inertia_diag = Vec3(0.006, 0.006, 0.010);
    x0.q_WB = awquad::quaternion_from_euler(Vec3(0.3, -0.4, 0.8));
    x0.omega_B = Vec3(2.0, 1.0, 6.0);
    const Vec3 H = x0.R_WB() * vp.inertia_diag.cwiseProduct(x0.omega_B);
    h = H.normalized();
    mu = H.norm() / vp.inertia_diag.x();
    lambda = (vp.inertia_diag.z() - vp.inertia_diag.x()) * x0.omega_B.z() / vp.inertia_diag.x();
  }
  Mat3 R(double t) const {
    return Eigen::AngleAxisd(mu * t, h).toRotationMatrix() * x0.R_WB() *
           Eigen::AngleAxisd(-lambda * t, Vec3::UnitZ()).toRotationMatrix();
  }
  Vec3 omega(double t) const { return mu * R(t).transpose() * h - lambda * Vec3::UnitZ(); }
  // Error of rk4 over [0, t_end] with n steps (max over attitude and rate).
  double error(double t_end, int n) const {
    const RigidBodyState y = integrate(vp, x0, PlantInput{}, t_end / n, n);
    return std::max((y.R_WB() - R(t_end)).cwiseAbs().maxCoeff(),
                    (y.omega_B - omega(t_end)).cwiseAbs().maxCoeff() / x0.omega_B.norm());
  }
};

TEST(Rotational, AxisymmetricClosedFormIsConsistent) {
  // The closed form itself starts at x0 (guards the oracle).
  const Axisymmetric a;
  EXPECT_LT((a.R(0.0) - a.x0.R_WB()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((a.omega(0.0) - a.x0.omega_B).norm(), 1e-13);
  // And RK4 at 1 ms follows it closely.
  EXPECT_LT(a.error(1.0, 1000), 1e-9);
}

TEST(Rotational, Rk4ConvergesWithOrderFour) {
  const Axisymmetric a;
  const double t_end = 1.0;
  const std::array<int, 4> n = {50, 100, 200, 400};
  std::array<double, 4> err{};
  for (int i = 0; i < 4; ++i) err[i] = a.error(t_end, n[i]);
  for (int i = 0; i + 1 < 4; ++i) {
    const double order = std::log2(err[i] / err[i + 1]);
    EXPECT_GT(order, 3.7) << "dt = " << t_end / n[i] << " err " << err[i] << " -> " << err[i + 1];
    EXPECT_LT(order, 4.3) << "dt = " << t_end / n[i] << " err " << err[i] << " -> " << err[i + 1];
  }
  EXPECT_GT(err[3], 1e-13);  // still above round-off, so the ratios mean something
}

TEST(RigidBodyState, EulerAndRotationAccessors) {
  RigidBodyState x;
  const Vec3 Phi(0.3, -0.2, 2.5);
  x.q_WB = awquad::quaternion_from_euler(Phi);
  EXPECT_LT((x.euler() - Phi).norm(), 1e-14);
  EXPECT_LT((x.R_WB() - awquad::rotation_from_euler(Phi)).cwiseAbs().maxCoeff(), 1e-15);
  // q_dot = 1/2 q (x) (0, omega): compare with central differences of exp(omega t).
  x.omega_B = Vec3(0.7, -1.1, 0.4);
  const auto d = awquad::model::rigid_body_derivative(VehicleParams{}, x, PlantInput{});
  const double h = 1e-6;
  const Quat qp = x.q_WB * Quat(Eigen::AngleAxisd(x.omega_B.norm() * h, x.omega_B.normalized()));
  const Quat qm = x.q_WB * Quat(Eigen::AngleAxisd(-x.omega_B.norm() * h, x.omega_B.normalized()));
  const Eigen::Vector4d fd((qp.w() - qm.w()) / (2 * h), (qp.x() - qm.x()) / (2 * h),
                           (qp.y() - qm.y()) / (2 * h), (qp.z() - qm.z()) / (2 * h));
  EXPECT_LT((d.q_dot - fd).norm(), 1e-9);
  EXPECT_EQ(d.p_dot_W, x.v_W);
}

// rk4_step takes a path of its own without drag (the thrust and external-force terms of
// eq. (3) computed once per step, only the body z axis of R_WB). The classical RK4 over the
// public rigid_body_derivative() is the oracle: the same bits on random states and inputs.
RigidBodyState reference_rk4(const VehicleParams& vp, const RigidBodyState& x, const PlantInput& u,
                             double dt) {
  using awquad::model::RigidBodyDerivative;
  const auto f = [&](RigidBodyState s) {
    s.q_WB.normalize();
    return awquad::model::rigid_body_derivative(vp, s, u);
  };
  const auto add = [](const RigidBodyState& a, const RigidBodyDerivative& d, double h) {
    RigidBodyState y;
    y.p_W = a.p_W + h * d.p_dot_W;
    y.v_W = a.v_W + h * d.v_dot_W;
    y.q_WB = Quat(a.q_WB.w() + h * d.q_dot[0], a.q_WB.x() + h * d.q_dot[1],
                  a.q_WB.y() + h * d.q_dot[2], a.q_WB.z() + h * d.q_dot[3]);
    y.omega_B = a.omega_B + h * d.omega_dot_B;
    return y;
  };
  const RigidBodyDerivative k1 = f(x), k2 = f(add(x, k1, 0.5 * dt)), k3 = f(add(x, k2, 0.5 * dt)),
                            k4 = f(add(x, k3, dt));
  RigidBodyDerivative sum;
  sum.p_dot_W = k1.p_dot_W + 2.0 * k2.p_dot_W + 2.0 * k3.p_dot_W + k4.p_dot_W;
  sum.v_dot_W = k1.v_dot_W + 2.0 * k2.v_dot_W + 2.0 * k3.v_dot_W + k4.v_dot_W;
  sum.q_dot = k1.q_dot + 2.0 * k2.q_dot + 2.0 * k3.q_dot + k4.q_dot;
  sum.omega_dot_B = k1.omega_dot_B + 2.0 * k2.omega_dot_B + 2.0 * k3.omega_dot_B + k4.omega_dot_B;
  RigidBodyState y = add(x, sum, dt / 6.0);
  y.q_WB.normalize();
  return y;
}

bool same_bits(const RigidBodyState& a, const RigidBodyState& b) {
  return a.p_W == b.p_W && a.v_W == b.v_W && a.q_WB.coeffs() == b.q_WB.coeffs() &&
         a.omega_B == b.omega_B;
}

TEST(Rk4, WithoutDragEqualsClassicalRk4OverRigidBodyDerivativeBitForBit) {
  std::mt19937_64 rng(15);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const auto v3 = [&](double s) { return Vec3(s * U(rng), s * U(rng), s * U(rng)); };
  VehicleParams vp;
  awquad::model::DragConfig drag;
  drag.linear_N_s_m = Vec3(0.3, 0.3, 0.2);
  drag.quadratic_N_s2_m2 = Vec3(0.01, 0.02, 0.03);
  for (int trial = 0; trial < 2000; ++trial) {
    RigidBodyState x;
    x.p_W = v3(50.0);
    x.v_W = v3(5.0);
    // Unit and slightly non-unit quaternions (RK4 stages are not unit).
    x.q_WB = Quat(U(rng), U(rng), U(rng), U(rng));
    x.q_WB.normalize();
    if (trial % 3 == 0) x.q_WB.coeffs() *= 1.0 + 1e-9 * U(rng);
    x.omega_B = v3(4.0);
    PlantInput u;
    u.thrust_N = 20.0 * (U(rng) + 1.0);
    u.tau_B = v3(0.5);
    u.f_ext_W = trial % 5 == 0 ? Vec3::Zero() : v3(3.0);
    u.wind_velocity_W = v3(2.0);
    const double dt = trial % 2 ? 1e-3 : 2.5e-4;
    // rk4_step_into (the closed loop's call): into another state and in place (out = x).
    const auto into_checks = [&](const RigidBodyState& ref) {
      RigidBodyState other;
      other.p_W = Vec3::Constant(NAN);
      awquad::model::rk4_step_into(vp, x, u, dt, other);
      RigidBodyState self = x;
      awquad::model::rk4_step_into(vp, self, u, dt, self);
      return same_bits(other, ref) && same_bits(self, ref);
    };
    const RigidBodyState ref = reference_rk4(vp, x, u, dt);
    ASSERT_TRUE(same_bits(awquad::model::rk4_step(vp, x, u, dt), ref)) << "trial " << trial;
    ASSERT_TRUE(into_checks(ref)) << "trial " << trial << " (rk4_step_into)";
    u.drag = &drag;  // the general path
    const RigidBodyState ref_drag = reference_rk4(vp, x, u, dt);
    ASSERT_TRUE(same_bits(awquad::model::rk4_step(vp, x, u, dt), ref_drag))
        << "trial " << trial << " with drag";
    ASSERT_TRUE(into_checks(ref_drag)) << "trial " << trial << " with drag (rk4_step_into)";
  }
}

}  // namespace
