// Tests for awquad::control: reference/command filters, the AWC algebraic loop (paper_notes §5),
// the control laws (eqs. 9, 12, 27, 51, 52) and the Controller end to end.
// Oracles: closed-form step responses, the loop equation itself evaluated with a mixer matrix
// typed in here, eq. (3) for the thrust direction, finite differences, the exponential decay
// of eq. (12) and a closed-loop run differentiated numerically.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <random>
#include <vector>

#include "awquad/actuation/mixer.hpp"
#include "awquad/control/awc.hpp"
#include "awquad/control/awc_controller.hpp"
#include "awquad/control/laws.hpp"
#include "awquad/control/linear_filter.hpp"
#include "awquad/math/error.hpp"
#include "awquad/math/jet.hpp"
#include "awquad/model/rigid_body.hpp"

namespace {

using awquad::Jet2;
using awquad::Mat3;
using awquad::Mat4;
using awquad::Vec3;
using awquad::Vec4;
using awquad::actuation::Mixer;
using awquad::control::AwcLoopSolution;
using awquad::control::CompanionFilter;
using awquad::control::signal_vec3;
using awquad::control::signal_vec4;
namespace ps = awquad::control::paper_signal;
using awquad::model::VehicleParams;

/// One step of the paper controller at x with the command vel_c (no time, no accelerometer).
awquad::control::ControlOutput step_at(awquad::control::AwcController& c,
                                       const awquad::model::RigidBodyState& x, const Vec3& vel_c) {
  awquad::control::ControlInput in;
  in.x = x;
  in.vel_c_W = vel_c;
  return awquad::control::step(c, in);
}

double factorial(int n) { return n <= 1 ? 1.0 : n * factorial(n - 1); }
double binomial(int n, int k) { return factorial(n) / (factorial(k) * factorial(n - k)); }

// j-th derivative of the unit step response of a^n/(s+a)^n at t >= 0:
//   y(t) = 1 - e^{-at} sum_{k<n} (at)^k/k!,  y'(t) = a^n t^{n-1} e^{-at}/(n-1)!  (Erlang density),
//   y^(j) = a^n/(n-1)! d^{j-1}/dt^{j-1}[t^{n-1} e^{-at}]  by Leibniz's rule.
double repeated_pole_step(int n, double a, int j, double t) {
  if (j == 0) {
    double s = 0.0;
    for (int k = 0; k < n; ++k) s += std::pow(a * t, k) / factorial(k);
    return 1.0 - std::exp(-a * t) * s;
  }
  const int m = j - 1;
  double d = 0.0;
  for (int i = 0; i <= std::min(m, n - 1); ++i)
    d += binomial(m, i) * factorial(n - 1) / factorial(n - 1 - i) * std::pow(t, n - 1 - i) *
         std::pow(-a, m - i);
  return std::pow(a, n) / factorial(n - 1) * d * std::exp(-a * t);
}

TEST(CompanionFilter, RepeatedPoleStepResponseAndDerivatives) {
  const double dt = 1e-3;
  for (double a : {5.0, 10.0}) {
    for (int n = 1; n <= 4; ++n) {
      CompanionFilter f = CompanionFilter::repeated_pole(n, a, dt);
      ASSERT_EQ(f.order(), n);
      f.reset(0.0);
      double worst = 0.0;
      for (int k = 0; k <= 2000; ++k) {
        const double t = k * dt;
        for (int j = 0; j <= n; ++j) {
          const double expect = repeated_pole_step(n, a, j, t);
          worst = std::max(worst, std::abs(f.derivative(j, 1.0) - expect) / std::pow(a, j));
        }
        f.advance(1.0);
      }
      EXPECT_LT(worst, 1e-11) << "n = " << n << ", a = " << a;
    }
  }
}

// derivatives<N> reads the state directly: the same values as derivative(j, u), j < N, for
// every order the reference model may have (the order-th derivative included when N = n + 1).
TEST(CompanionFilter, DerivativesEqualsDerivativeOneByOne) {
  std::mt19937 rng(16);
  std::uniform_real_distribution<double> U(-2.0, 2.0);
  for (int n = 3; n <= awquad::control::kMaxFilterOrder; ++n) {
    CompanionFilter f = CompanionFilter::repeated_pole(n, 10.0, 1e-3);
    f.reset(U(rng));
    for (int k = 0; k < 50; ++k) {
      const double u = U(rng);
      double y[4];
      f.derivatives(u, y);
      for (int j = 0; j < 4; ++j) ASSERT_EQ(y[j], f.derivative(j, u)) << n << " " << j;
      double y3[3];
      f.derivatives(u, y3);
      for (int j = 0; j < 3; ++j) ASSERT_EQ(y3[j], f.derivative(j, u));
      f.advance(u);
    }
  }
}

TEST(CompanionFilter, OracleSanity) {
  // The closed form's derivatives agree with finite differences of its value (guards the oracle).
  const double h = 1e-4;
  for (int n = 1; n <= 4; ++n)
    for (double t : {0.05, 0.2, 0.7}) {
      const double fd1 = (repeated_pole_step(n, 5.0, 0, t + h) - repeated_pole_step(n, 5.0, 0, t - h)) / (2 * h);
      EXPECT_NEAR(repeated_pole_step(n, 5.0, 1, t), fd1, 1e-6);
      const double fd2 = (repeated_pole_step(n, 5.0, 1, t + h) - repeated_pole_step(n, 5.0, 1, t - h)) / (2 * h);
      EXPECT_NEAR(repeated_pole_step(n, 5.0, 2, t), fd2, 1e-5);
    }
  EXPECT_NEAR(repeated_pole_step(4, 5.0, 0, 100.0), 1.0, 1e-15);
}

TEST(CompanionFilter, ResetAndPiecewiseConstantInput) {
  // Start at rest at y0 = 2, input 1 for t < 0.5 then -0.5: superposition of step responses.
  const int n = 4;
  const double a = 8.0, dt = 1e-3;
  CompanionFilter f = CompanionFilter::repeated_pole(n, a, dt);
  f.reset(2.0);
  double worst = 0.0;
  for (int k = 0; k <= 1500; ++k) {
    const double t = k * dt;
    const double u = k < 500 ? 1.0 : -0.5;
    for (int j = 0; j < n; ++j) {
      double expect = (j == 0 ? 2.0 : 0.0) + (1.0 - 2.0) * repeated_pole_step(n, a, j, t);
      if (k >= 500) expect += (-0.5 - 1.0) * repeated_pole_step(n, a, j, t - 0.5);
      worst = std::max(worst, std::abs(f.derivative(j, u) - expect) / std::pow(a, j));
    }
    f.advance(u);
  }
  EXPECT_LT(worst, 1e-11);
}

TEST(CompanionFilter, SecondOrderCriticallyDampedAndUnderdamped) {
  const double dt = 1e-3, wn = 40.0;
  {
    CompanionFilter f = CompanionFilter::second_order(wn, 1.0, dt);
    f.reset(0.0);
    double worst = 0.0;
    for (int k = 0; k <= 500; ++k) {
      const double t = k * dt, e = std::exp(-wn * t);
      worst = std::max(worst, std::abs(f.derivative(0, 1.0) - (1.0 - e * (1.0 + wn * t))));
      worst = std::max(worst, std::abs(f.derivative(1, 1.0) - wn * wn * t * e) / wn);
      worst = std::max(worst, std::abs(f.derivative(2, 1.0) - wn * wn * e * (1.0 - wn * t)) / (wn * wn));
      f.advance(1.0);
    }
    EXPECT_LT(worst, 1e-11);
  }
  {
    const double z = 0.3, wd = wn * std::sqrt(1.0 - z * z);
    CompanionFilter f = CompanionFilter::second_order(wn, z, dt);
    f.reset(0.0);
    double worst = 0.0;
    for (int k = 0; k <= 500; ++k) {
      const double t = k * dt, e = std::exp(-z * wn * t);
      const double y = 1.0 - e * (std::cos(wd * t) + z / std::sqrt(1.0 - z * z) * std::sin(wd * t));
      const double yd = wn / std::sqrt(1.0 - z * z) * e * std::sin(wd * t);
      worst = std::max(worst, std::abs(f.derivative(0, 1.0) - y));
      worst = std::max(worst, std::abs(f.derivative(1, 1.0) - yd) / wn);
      f.advance(1.0);
    }
    EXPECT_LT(worst, 1e-11);
  }
}

// ---------------------------------------------------------------------------------------------
// The AWC algebraic loop (I + K_A) u - K_A sat(u) = u0, sat(u) = M clip(M^-1 u).

struct LoopOracle {
  Mat4 M, Minv;
  double smax;
  explicit LoopOracle(const VehicleParams& vp) {
    const double k = vp.thrust_coeff, kl = k * vp.arm_length_m, b = vp.drag_coeff;
    M << k, k, k, k, kl, -kl, -kl, kl, kl, kl, -kl, -kl, b, -b, b, -b;  // eq. (55)
    Minv = M.inverse();
    smax = vp.rotor_speed_max * vp.rotor_speed_max;
  }
  Vec4 sat(const Vec4& u) const {
    Vec4 s = Minv * u;
    for (int i = 0; i < 4; ++i) s[i] = std::clamp(s[i], 0.0, smax);
    return M * s;
  }
  double rel_residual(const Vec4& K, const Vec4& u0, const Vec4& u) const {
    const Vec4 r = u + K.cwiseProduct(u - sat(u)) - u0;
    return r.cwiseAbs().maxCoeff() / u0.cwiseAbs().maxCoeff();
  }
  bool saturated(const Vec4& u) const {
    const Vec4 s = Minv * u;
    return (s.array() < 0.0).any() || (s.array() > smax).any();
  }
};

// Random commands that saturate: half drawn in rotor space, half in channel space.
std::vector<Vec4> saturated_commands(const LoopOracle& o, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> s(-0.7 * o.smax, 1.7 * o.smax);
  std::uniform_real_distribution<double> T(0.0, 20.0), tq(-0.3, 0.3), yw(-0.06, 0.06);
  std::vector<Vec4> out;
  while (static_cast<int>(out.size()) < n) {
    const Vec4 u = out.size() % 2 == 0 ? Vec4(o.M * Vec4(s(rng), s(rng), s(rng), s(rng)))
                                       : Vec4(T(rng), tq(rng), tq(rng), yw(rng));
    if (o.saturated(u)) out.push_back(u);
  }
  return out;
}

TEST(AwcLoop, EqualGainsClosedFormSolvesLoop) {
  const VehicleParams vp;
  const Mixer mx(vp);
  const LoopOracle o(vp);
  for (double K : {1.0, 0.25, 4.0}) {
    const Vec4 KA = Vec4::Constant(K);
    for (const Vec4& u0 : saturated_commands(o, 400, 77)) {
      const auto r = awquad::control::solve_awc_loop(mx, KA, u0);
      EXPECT_EQ(r.how, AwcLoopSolution::ClosedForm);
      EXPECT_LT(o.rel_residual(KA, u0, r.u), 1e-12) << "K = " << K << " u0 = " << u0.transpose();
      EXPECT_LT(r.residual, 1e-12 * u0.cwiseAbs().maxCoeff());
      const Vec4 u_eq = awquad::control::solve_awc_loop_equal_gains(mx, K, u0);
      EXPECT_LT((u_eq - r.u).cwiseAbs().maxCoeff(), 1e-14 * u0.cwiseAbs().maxCoeff());
      // paper_notes §5: with equal gains the AWC does not change what the rotors receive.
      const Vec4 d = o.sat(r.u) - o.sat(u0);
      EXPECT_LT(d.cwiseAbs().maxCoeff(), 1e-12 * u0.cwiseAbs().maxCoeff());
    }
  }
}

TEST(AwcLoop, UnequalGainsExactSolveSolvesLoop) {
  const VehicleParams vp;
  const Mixer mx(vp);
  const LoopOracle o(vp);
  int active = 0, enumerated = 0, rotors_changed = 0;
  const std::vector<Vec4> gains = {Vec4(1.0, 0.5, 2.0, 1.5), Vec4(0.3, 1.0, 1.0, 1.0),
                                   Vec4(3.0, 1.0, 1.0, 0.1)};
  for (const Vec4& KA : gains) {
    for (const Vec4& u0 : saturated_commands(o, 400, 78)) {
      const auto r = awquad::control::solve_awc_loop(mx, KA, u0);
      ASSERT_TRUE(r.how == AwcLoopSolution::ActiveSet || r.how == AwcLoopSolution::Enumerated)
          << awquad::control::to_string(r.how) << " for u0 = " << u0.transpose();
      active += r.how == AwcLoopSolution::ActiveSet;
      enumerated += r.how == AwcLoopSolution::Enumerated;
      EXPECT_LT(o.rel_residual(KA, u0, r.u), 1e-12)
          << "K_A = " << KA.transpose() << " u0 = " << u0.transpose();
      EXPECT_NEAR(r.residual, awquad::control::awc_loop_residual(mx, KA, u0, r.u), 1e-15);
      // Unequal gains couple the rotors: the achieved channels generally differ from sat(u0).
      if ((o.sat(r.u) - o.sat(u0)).cwiseAbs().maxCoeff() > 1e-9) ++rotors_changed;
    }
  }
  EXPECT_GT(active, 0);
  EXPECT_GT(rotors_changed, 100);
  RecordProperty("active_set", active);
  RecordProperty("enumerated", enumerated);
}

TEST(AwcLoop, UnsaturatedCommandPassesThrough) {
  const VehicleParams vp;
  const Mixer mx(vp);
  const LoopOracle o(vp);
  std::mt19937 rng(79);
  std::uniform_real_distribution<double> s(0.05 * o.smax, 0.95 * o.smax);
  for (int n = 0; n < 50; ++n) {
    const Vec4 u0 = o.M * Vec4(s(rng), s(rng), s(rng), s(rng));
    for (const Vec4& KA : {Vec4(1, 1, 1, 1), Vec4(0.3, 1, 2, 1)}) {
      const auto r = awquad::control::solve_awc_loop(mx, KA, u0);
      EXPECT_EQ(r.how, AwcLoopSolution::Unsaturated);
      EXPECT_EQ(r.u, u0);
    }
  }
}

TEST(AwcLoop, ZeroGainIsNoCompensation) {
  const VehicleParams vp;
  const Mixer mx(vp);
  const LoopOracle o(vp);
  for (const Vec4& u0 : saturated_commands(o, 20, 80)) {
    const auto r = awquad::control::solve_awc_loop(mx, Vec4::Zero(), u0);
    EXPECT_LT((r.u - u0).cwiseAbs().maxCoeff(), 1e-14 * u0.cwiseAbs().maxCoeff());
  }
}

// ---------------------------------------------------------------------------------------------
// Control laws.

TEST(ThrustLaw, Eq27GivesCommandedVerticalAcceleration) {
  const VehicleParams vp;
  const double Kw = 0.9019;
  std::mt19937 rng(81);
  std::uniform_real_distribution<double> ang(-0.8, 0.8), psi(-3.0, 3.0), wdd(-3.0, 3.0), ew(-2.0, 2.0);
  for (int n = 0; n < 200; ++n) {
    const Vec3 Phi(ang(rng), ang(rng), psi(rng));
    const double w_d_dot = wdd(rng), e_w = ew(rng);
    const double cc = std::cos(Phi.x()) * std::cos(Phi.y());
    const auto terms = awquad::control::thrust_law_eq27(vp.mass_kg, vp.gravity, w_d_dot, e_w, cc, Kw);
    const Vec3 a = awquad::model::translational_acceleration_eq3(
        vp, awquad::rotation_from_euler(Phi), terms.T_beta + terms.T_C, Vec3::Zero());
    EXPECT_NEAR(a.z(), w_d_dot - Kw * e_w, 1e-12);  // so e_w_dot = -K_w e_w (eq. 30, Dz = 0)
    EXPECT_NEAR(terms.T_beta, vp.mass_kg * (vp.gravity - w_d_dot) / cc, 1e-12);
  }
}

TEST(ThrustLaw, JetDerivativeMatchesFiniteDifferences) {
  const VehicleParams vp;
  auto wdd = [](double t) { return Jet2(0.5 * std::sin(2 * t), std::cos(2 * t), -2 * std::sin(2 * t)); };
  auto ew = [](double t) { return Jet2(0.3 - t * t, -2 * t, -2.0); };
  auto cc = [](double t) { return Jet2(std::cos(0.4 * t), -0.4 * std::sin(0.4 * t), -0.16 * std::cos(0.4 * t)); };
  auto T = [&](double t) {
    const auto r = awquad::control::thrust_law_eq27<double>(vp.mass_kg, vp.gravity, wdd(t).v, ew(t).v, cc(t).v, 0.9);
    return r.T_beta + r.T_C;
  };
  const double h = 1e-4;
  for (double t : {0.1, 0.6, 1.3}) {
    const auto j = awquad::control::thrust_law_eq27<Jet2>(vp.mass_kg, vp.gravity, wdd(t), ew(t), cc(t), 0.9);
    const Jet2 Tj = j.T_beta + j.T_C;
    EXPECT_NEAR(Tj.v, T(t), 1e-13);
    EXPECT_NEAR(Tj.d1, (T(t + h) - T(t - h)) / (2 * h), 1e-6);
    EXPECT_NEAR(Tj.d2, (T(t + h) - 2 * T(t) + T(t - h)) / (h * h), 1e-4);
  }
}

TEST(AttitudeLaw, Eq9GivesExponentialRateErrorEq12) {
  // Closed loop I omega_dot + omega x I omega = tau_beta + tau_C with omega_d constant and
  // omega_d_dot = 0; eq. (12) without deadzone: I_i e_dot_i = -K_i e_i, e_i = e0_i exp(-K_i t/I_i).
  // The torque is a state feedback, so it is evaluated at every RK4 stage (continuous law).
  const VehicleParams vp;
  const Vec3 I = vp.inertia_diag, K(0.9605, 0.7, 1.3), omega_d(1.0, -2.0, 0.5), e0(0.8, -0.5, 1.2);
  auto rhs = [&](const Vec3& w) {
    const auto t = awquad::control::attitude_law_eq9(I, w, omega_d, Vec3::Zero(), K);
    return awquad::model::angular_acceleration_eq4(vp, w, t.tau_beta + t.tau_C);
  };
  Vec3 w = omega_d + e0;
  const double h = 1e-4;
  double worst = 0.0;
  for (int k = 1; k <= 500; ++k) {
    const Vec3 k1 = rhs(w), k2 = rhs(w + h / 2 * k1), k3 = rhs(w + h / 2 * k2), k4 = rhs(w + h * k3);
    w += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    const double t = k * h;
    for (int i = 0; i < 3; ++i) {
      const double expect = e0[i] * std::exp(-K[i] * t / I[i]);
      worst = std::max(worst, std::abs((w[i] - omega_d[i]) - expect) / std::abs(expect));
    }
  }
  EXPECT_LT(worst, 1e-6);
  // The gyroscopic term really mattered: without tau_beta the error would not decay like that.
  const auto t0 = awquad::control::attitude_law_eq9(I, omega_d + e0, omega_d, Vec3::Zero(), K);
  EXPECT_GT(t0.tau_beta.cwiseAbs().maxCoeff(), 1e-3);
}

TEST(AttitudeLaw, Eq9Terms) {
  const Vec3 I(0.00585, 0.0054, 0.007), w(1.0, 2.0, 3.0), wd(0.5, -1.0, 0.0), wdd(2.0, 0.0, -1.0);
  const Vec3 K(0.9, 1.0, 1.1);
  const auto t = awquad::control::attitude_law_eq9(I, w, wd, wdd, K);
  // tau_beta = -Omega + I omega_d_dot = (omega x I omega) + I omega_d_dot
  const Vec3 expect_beta = w.cross(I.cwiseProduct(w)) + I.cwiseProduct(wdd);
  EXPECT_LT((t.tau_beta - expect_beta).norm(), 1e-15);
  EXPECT_LT((t.tau_C - Vec3(-0.9 * 0.5, -1.0 * 3.0, -1.1 * 3.0)).norm(), 1e-15);
}

TEST(DesiredAttitude, Eq51ThrustDirectionReproducesDesiredAcceleration) {
  // eq. (3): m a = m g e3 - T R e3, so a = alpha needs R(phi_d, theta_d, psi) e3 || g e3 - alpha.
  const double g = 9.81;
  std::mt19937 rng(82);
  std::uniform_real_distribution<double> axy(-6.0, 6.0), az(-8.0, 7.0), psi(-3.1, 3.1);
  for (int n = 0; n < 300; ++n) {
    const Vec3 alpha(axy(rng), axy(rng), az(rng));
    const double ps = psi(rng);
    const auto rp = awquad::control::desired_roll_pitch_eq51(alpha.x(), alpha.y(), alpha.z(), ps, g);
    const Vec3 b3 = awquad::rotation_from_euler(Vec3(rp.phi_d, rp.theta_d, ps)) * Vec3::UnitZ();
    const Vec3 want = (g * Vec3::UnitZ() - alpha).normalized();
    EXPECT_LT((b3 - want).norm(), 1e-12) << "alpha = " << alpha.transpose() << " psi = " << ps;
  }
}

TEST(DesiredAttitude, Eq51JetDerivativesMatchFiniteDifferences) {
  const double g = 9.81;
  auto ax = [](double t) { return Jet2(2.0 * std::sin(1.3 * t), 2.6 * std::cos(1.3 * t), -3.38 * std::sin(1.3 * t)); };
  auto ay = [](double t) { return Jet2(-1.0 + t * t, 2 * t, 2.0); };
  auto az = [](double t) { return Jet2(0.5 * std::cos(2 * t), -std::sin(2 * t), -2 * std::cos(2 * t)); };
  auto ps = [](double t) { return Jet2(0.3 + 0.4 * t + 0.2 * t * t, 0.4 + 0.4 * t, 0.4); };
  auto ang = [&](double t, int which) {
    const auto rp = awquad::control::desired_roll_pitch_eq51(ax(t).v, ay(t).v, az(t).v, ps(t).v, g);
    return which == 0 ? rp.phi_d : rp.theta_d;
  };
  const double h = 1e-4;
  for (double t = -1.0; t <= 1.0; t += 0.25) {
    const auto rp = awquad::control::desired_roll_pitch_eq51<Jet2>(ax(t), ay(t), az(t), ps(t), g);
    for (int w = 0; w < 2; ++w) {
      const Jet2 j = w == 0 ? rp.phi_d : rp.theta_d;
      const double f0 = ang(t, w), fp = ang(t + h, w), fm = ang(t - h, w);
      EXPECT_NEAR(j.v, f0, 1e-15);
      EXPECT_NEAR(j.d1, (fp - fm) / (2 * h), 1e-7) << "t = " << t << " angle " << w;
      EXPECT_NEAR(j.d2, (fp - 2 * f0 + fm) / (h * h), 1e-5) << "t = " << t << " angle " << w;
    }
  }
}

// desired_roll_pitch_eq51 calls libm on the values first and builds the jets after (fewer
// registers saved around the calls): the bits must be those of the plain jet expression of
// (51), typed in here with Jet2's sin, cos and atan.
TEST(DesiredAttitude, Eq51ValuesFirstEqualsThePlainJetExpressionBitForBit) {
  const double g = 9.81;
  std::mt19937_64 rng(51);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const auto same = [](const Jet2& a, const Jet2& b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  for (int k = 0; k < 20000; ++k) {
    const Jet2 ax(6.0 * U(rng), 20.0 * U(rng), 200.0 * U(rng));
    const Jet2 ay(6.0 * U(rng), 20.0 * U(rng), 200.0 * U(rng));
    const Jet2 az(7.0 * U(rng), 20.0 * U(rng), 200.0 * U(rng));
    const Jet2 psi(3.1 * U(rng), 2.0 * U(rng), 20.0 * U(rng));
    const Jet2 c_psi = awquad::cos(psi), s_psi = awquad::sin(psi);
    const Jet2 den = az - Jet2(g);
    const Jet2 theta_d = awquad::atan((ax * c_psi + ay * s_psi) / den);
    const Jet2 phi_d = awquad::atan((ax * s_psi - ay * c_psi) * awquad::cos(theta_d) / den);
    const auto rp = awquad::control::desired_roll_pitch_eq51(ax, ay, az, c_psi, s_psi, g);
    ASSERT_TRUE(same(rp.theta_d, theta_d)) << k;
    ASSERT_TRUE(same(rp.phi_d, phi_d)) << k;
    const auto rv = awquad::control::desired_roll_pitch_eq51(ax.v, ay.v, az.v, psi.v, g);
    ASSERT_EQ(rv.theta_d, theta_d.v) << k;
    ASSERT_EQ(rv.phi_d, phi_d.v) << k;
  }
}

TEST(DesiredAttitude, Eq52AccelerationMatchesFiniteDifferences) {
  const Vec3 K_Phi(1.0, 2.0, 0.5);
  // Phi(t), Phi_d(t) smooth, with analytic first and second derivatives.
  auto Phi = [](double t) { return Vec3(0.3 * std::sin(t), -0.2 + 0.4 * std::cos(1.5 * t), 0.1 * t); };
  auto Phi_dot = [](double t) { return Vec3(0.3 * std::cos(t), -0.6 * std::sin(1.5 * t), 0.1); };
  auto Pd = [](double t) { return Vec3(0.5 * std::sin(2 * t), 0.2 * t * t, -0.3 * std::cos(t)); };
  auto Pd_dot = [](double t) { return Vec3(std::cos(2 * t), 0.4 * t, 0.3 * std::sin(t)); };
  auto Pd_ddot = [](double t) { return Vec3(-2 * std::sin(2 * t), 0.4, 0.3 * std::cos(t)); };
  auto omega_d = [&](double t) {
    return awquad::control::desired_angular_velocity_eq52(Phi(t), Pd(t), Pd_dot(t), K_Phi);
  };
  const double h = 1e-5;
  for (double t = 0.0; t <= 2.0; t += 0.2) {
    const Vec3 fd = (omega_d(t + h) - omega_d(t - h)) / (2 * h);
    const Vec3 an = awquad::control::desired_angular_acceleration_eq52(Phi(t), Phi_dot(t), Pd(t),
                                                                       Pd_dot(t), Pd_ddot(t), K_Phi);
    EXPECT_LT((an - fd).norm(), 1e-8) << "t = " << t;
  }
  // eq. (52) value: Q (Phi_d_dot - K_Phi (Phi - Phi_d)) with Q typed in from eq. (7).
  const Vec3 P = Phi(0.7), e = P - Pd(0.7), v = Pd_dot(0.7) - K_Phi.cwiseProduct(e);
  const double cf = std::cos(P.x()), sf = std::sin(P.x()), ct = std::cos(P.y()), st = std::sin(P.y());
  const Vec3 expect(v.x() - st * v.z(), cf * v.y() + sf * ct * v.z(), -sf * v.y() + cf * ct * v.z());
  EXPECT_LT((omega_d(0.7) - expect).norm(), 1e-15);
}

// ---------------------------------------------------------------------------------------------
// Controller end to end.

// The eq. (52) functions write their products out (mat3_times) and inline: they must give the
// bits of the Eigen expressions they replaced, typed in here.
TEST(DesiredAttitude, Eq52WrittenOutEqualsTheEigenProductsBitForBit) {
  std::mt19937_64 rng(52);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const auto same = [](const Vec3& a, const Vec3& b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  for (int k = 0; k < 20000; ++k) {
    const Vec3 Phi(3.0 * U(rng), 1.5 * U(rng), 3.0 * U(rng));
    const Vec3 Phi_dot(5.0 * U(rng), 5.0 * U(rng), 5.0 * U(rng));
    const Vec3 Pd(U(rng), U(rng), U(rng)), Pd_dot(4.0 * U(rng), 4.0 * U(rng), 0.0),
        Pd_ddot(40.0 * U(rng), 40.0 * U(rng), 0.0), K(1.0 + U(rng), 1.0, 2.0 + U(rng));
    const awquad::EulerTrig trig(Phi);
    const Mat3 Q = awquad::euler_rate_map_Q(Phi), Qd = awquad::euler_rate_map_Q_dot(Phi, Phi_dot);
    const Vec3 w_eigen = Q * (Pd_dot - K.cwiseProduct(Phi - Pd));
    const Vec3 wd_eigen = Qd * (Pd_dot - K.cwiseProduct(Phi - Pd)) +
                          Q * (Pd_ddot - K.cwiseProduct(Phi_dot - Pd_dot));
    ASSERT_TRUE(same(awquad::control::desired_angular_velocity_eq52(Phi, trig, Pd, Pd_dot, K),
                     w_eigen))
        << k;
    ASSERT_TRUE(same(awquad::control::desired_angular_acceleration_eq52(Phi, trig, Phi_dot, Pd,
                                                                        Pd_dot, Pd_ddot, K),
                     wd_eigen))
        << k;
  }
}

TEST(Controller, HoverAtRestGivesWeightAndNoTorque) {
  const VehicleParams vp;
  for (auto deriv : {awquad::control::AttitudeDerivatives::Analytic,
                     awquad::control::AttitudeDerivatives::CommandFilter}) {
    awquad::control::ControllerConfig cfg;
    cfg.derivatives = deriv;
    awquad::control::AwcController c(vp, cfg, 1e-3, true, true);
    awquad::model::RigidBodyState x;
    x.p_W = Vec3(0.0, 1.5, 3.0);
    c.reset(x);
    for (int k = 0; k < 10; ++k) {
      const auto& o = step_at(c, x, Vec3::Zero());
      EXPECT_NEAR(o.u_cmd[0], vp.mass_kg * vp.gravity, 1e-12);
      EXPECT_LT(o.u_cmd.tail<3>().cwiseAbs().maxCoeff(), 1e-15);
      EXPECT_LT(signal_vec3(o, ps::omega1_d).norm() + signal_vec3(o, ps::omega1_d_dot).norm() +
                    signal_vec3(o, ps::phi_d).norm(),
                1e-15);
      EXPECT_EQ(c.last_awc_loop_solution(), AwcLoopSolution::Unsaturated);
      c.commit(c.mixer().apply(o.u_cmd, true));
    }
  }
}

struct Trace {
  std::vector<Vec3> omega_d, omega_d_dot;
  double max_tilt = 0.0;
  Vec3 v_end = Vec3::Zero();
};

Trace closed_loop(awquad::control::AttitudeDerivatives deriv, double dt = 1e-3, double yaw0 = 0.0) {
  const VehicleParams vp;
  awquad::control::ControllerConfig cfg;
  cfg.derivatives = deriv;
  awquad::control::AwcController c(vp, cfg, dt, false, false);
  const Mixer mixer(vp);
  awquad::model::RigidBodyState x;
  x.p_W = Vec3(0.0, 1.5, 3.0);
  x.q_WB = awquad::quaternion_from_euler(Vec3(0.0, 0.0, yaw0));
  c.reset(x);
  const Vec3 vel_c(1.0, -0.5, -0.3);
  Trace tr;
  const int steps = static_cast<int>(std::lround(3.0 / dt));
  for (int k = 0; k < steps; ++k) {
    const auto& o = step_at(c, x, vel_c);
    tr.omega_d.push_back(signal_vec3(o, ps::omega1_d));
    tr.omega_d_dot.push_back(signal_vec3(o, ps::omega1_d_dot));
    const auto act = mixer.apply(o.u_cmd, false);
    c.commit(act);
    awquad::model::PlantInput u;
    u.thrust_N = act.u_app[0];
    u.tau_B = act.u_app.tail<3>();
    x = awquad::model::rk4_step(vp, x, u, dt);
    const Vec3 Phi = x.euler();
    tr.max_tilt = std::max(tr.max_tilt, std::max(std::abs(Phi.x()), std::abs(Phi.y())));
  }
  tr.v_end = x.v_W;
  return tr;
}

// max_k |central difference of omega_d - omega_d_dot| / max_k |omega_d_dot| over interior steps.
double omega_d_dot_mismatch(const Trace& tr, double dt, double* max_dot_out = nullptr) {
  double max_dot = 0.0, worst = 0.0;
  for (const Vec3& v : tr.omega_d_dot) max_dot = std::max(max_dot, v.cwiseAbs().maxCoeff());
  for (std::size_t k = 1; k + 1 < tr.omega_d.size(); ++k) {
    const Vec3 fd = (tr.omega_d[k + 1] - tr.omega_d[k - 1]) / (2 * dt);
    worst = std::max(worst, (fd - tr.omega_d_dot[k]).cwiseAbs().maxCoeff());
  }
  if (max_dot_out) *max_dot_out = max_dot;
  return worst / max_dot;
}

TEST(Controller, OmegaDDotIsDerivativeOfOmegaDAnalytic) {
  const Trace tr = closed_loop(awquad::control::AttitudeDerivatives::Analytic);
  double max_dot = 0.0;
  const double rel = omega_d_dot_mismatch(tr, 1e-3, &max_dot);
  EXPECT_GT(max_dot, 0.1);  // the manoeuvre is not trivial
  EXPECT_LT(rel, 1e-3) << "max |omega_d_dot| = " << max_dot;
  ::testing::Test::RecordProperty("rel_mismatch", std::to_string(rel));
  EXPECT_LT((tr.v_end - Vec3(1.0, -0.5, -0.3)).norm(), 0.05);  // it tracks the command
  EXPECT_GT(tr.max_tilt, 0.02);
  // The residual mismatch is the central difference's own O(dt^2) error: halving the control
  // period divides it by about 4 (a missing term in omega_d_dot would leave an O(1) floor).
  const double rel_half =
      omega_d_dot_mismatch(closed_loop(awquad::control::AttitudeDerivatives::Analytic, 5e-4), 5e-4);
  EXPECT_NEAR(rel / rel_half, 4.0, 0.6);
}

TEST(Controller, OmegaDDotWithYawMotionAnalytic) {
  // Start yawed 0.3 rad away from psi_d = 0, so psi moves. The jets of eq. (51) carry the
  // measured psi_dot and psi_ddot from the model (docs/paper_map.md); with psi_ddot = 0 the
  // mismatch had a floor of about 3e-3 of max |omega_d_dot| that did not shrink with dt, and
  // dropping psi_dot as well gave about 2e-2.
  const Trace tr = closed_loop(awquad::control::AttitudeDerivatives::Analytic, 1e-3, 0.3);
  double max_dot = 0.0;
  const double rel = omega_d_dot_mismatch(tr, 1e-3, &max_dot);
  EXPECT_GT(max_dot, 0.1);
  EXPECT_LT(rel, 1.5e-3) << "max |omega_d_dot| = " << max_dot;
  ::testing::Test::RecordProperty("rel_mismatch", std::to_string(rel));
}

TEST(Controller, OmegaDDotIsDerivativeOfOmegaDCommandFilter) {
  // The Phi_d command filter (40 rad/s) is driven by a staircase (raw Phi_d held per control
  // step), so its Phi_d_ddot is the right-hand derivative at t_k and a central difference
  // differs by O(w_n dt). Check that the mismatch is that discretisation effect: it falls in
  // proportion to the control period (a wrong or missing term would not).
  const Trace coarse = closed_loop(awquad::control::AttitudeDerivatives::CommandFilter, 1e-3);
  const Trace fine = closed_loop(awquad::control::AttitudeDerivatives::CommandFilter, 2.5e-4);
  double max_dot = 0.0;
  const double rel_coarse = omega_d_dot_mismatch(coarse, 1e-3, &max_dot);
  const double rel_fine = omega_d_dot_mismatch(fine, 2.5e-4);
  EXPECT_GT(max_dot, 0.1);
  EXPECT_LT(rel_coarse, 0.15);
  EXPECT_LT(rel_fine, 0.03);
  EXPECT_NEAR(rel_coarse / rel_fine, 4.0, 1.0);  // first order in dt
  ::testing::Test::RecordProperty("rel_mismatch_1ms", std::to_string(rel_coarse));
  ::testing::Test::RecordProperty("rel_mismatch_250us", std::to_string(rel_fine));
  EXPECT_LT((coarse.v_end - Vec3(1.0, -0.5, -0.3)).norm(), 0.05);
}

TEST(Controller, EqualGainAwcLeavesAchievedChannelsUnchanged) {
  // Cases 2 and 3 at the same controller state: with the exact loop and equal gains the
  // rotors receive the same (paper_notes §5). A hard command saturates the rotors.
  const VehicleParams vp;
  awquad::control::ControllerConfig cfg;
  awquad::control::AwcController c3(vp, cfg, 1e-3, true, true);
  awquad::control::AwcController c2(vp, cfg, 1e-3, false, true);
  const LoopOracle o(vp);
  awquad::model::RigidBodyState x;
  x.q_WB = awquad::quaternion_from_euler(Vec3(0.3, -0.2, 0.1));
  x.omega_B = Vec3(2.0, -1.5, 0.5);
  x.v_W = Vec3(0.0, 0.0, 1.0);
  c3.reset(x);
  c2.reset(x);
  int saturated = 0;
  for (int k = 0; k < 20; ++k) {
    const auto o3 = step_at(c3, x, Vec3(5.0, 0.0, -3.0));
    const auto o2 = step_at(c2, x, Vec3(5.0, 0.0, -3.0));
    const Vec4 u0_3 = signal_vec4(o3, ps::T_nom), u0_2 = signal_vec4(o2, ps::T_nom);
    const Vec4 u_awc_3 = signal_vec4(o3, ps::T_A);
    EXPECT_LT((u0_3 - u0_2).cwiseAbs().maxCoeff(), 1e-12);
    if (o.saturated(u0_3)) {
      ++saturated;
      EXPECT_EQ(c3.last_awc_loop_solution(), AwcLoopSolution::ClosedForm);
      EXPECT_GT(u_awc_3.cwiseAbs().maxCoeff(), 1e-6);
    }
    EXPECT_LT((o.sat(o3.u_cmd) - o.sat(o2.u_cmd)).cwiseAbs().maxCoeff(), 1e-11);
    EXPECT_LT((o3.u_cmd - u0_3 - u_awc_3).cwiseAbs().maxCoeff(), 1e-15);
    // Do not commit: both controllers keep the same model thrust history (none).
  }
  EXPECT_GT(saturated, 0);
}

TEST(Controller, OneSampleDelayUsesLastDeadzone) {
  const VehicleParams vp;
  awquad::control::ControllerConfig cfg;
  cfg.awc_loop = awquad::control::AwcLoop::OneSampleDelay;
  cfg.gains.K_a = Vec3(0.5, 2.0, 1.0);
  cfg.gains.K_abar = 1.5;
  awquad::control::AwcController c(vp, cfg, 1e-3, true, true);
  awquad::model::RigidBodyState x;
  x.omega_B = Vec3(3.0, 0.0, 0.0);
  c.reset(x);
  const auto o1 = step_at(c, x, Vec3(4.0, 0.0, -2.0));
  EXPECT_EQ(o1.u_cmd, signal_vec4(o1, ps::T_nom));  // no deadzone known yet
  const auto act = c.mixer().apply(o1.u_cmd, true);
  ASSERT_TRUE(act.any_rotor_saturated);
  c.commit(act);
  const auto o2 = step_at(c, x, Vec3(4.0, 0.0, -2.0));
  const Vec4 KA(1.5, 0.5, 2.0, 1.0);
  EXPECT_LT((o2.u_cmd - (signal_vec4(o2, ps::T_nom) - KA.cwiseProduct(act.deadzone)))
                .cwiseAbs()
                .maxCoeff(),
            1e-15);
}

TEST(Controller, ConfigValidation) {
  awquad::control::ControllerConfig cfg;
  EXPECT_NO_THROW(cfg.validate());
  cfg.reference_order = 2;  // analytic derivatives need the third derivative
  EXPECT_THROW(cfg.validate(), awquad::InputError);
  cfg.derivatives = awquad::control::AttitudeDerivatives::CommandFilter;
  EXPECT_NO_THROW(cfg.validate());
  cfg.gains.K_omega.y() = 0.0;
  EXPECT_THROW(cfg.validate(), awquad::InputError);
  const awquad::control::Gains g;
  EXPECT_EQ(g.K_A(), Vec4(1.0, 1.0, 1.0, 1.0));
}

// ClosedLoop passes the attitude it has converted (ControlInput::R_WB, ::Phi): the controller
// must return exactly what it returns when it converts x.q_WB itself.
TEST(Controller, GivenAttitudeGivesTheSameOutputBitForBit) {
  const VehicleParams vp;
  std::mt19937_64 rng(15);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (auto deriv : {awquad::control::AttitudeDerivatives::Analytic,
                     awquad::control::AttitudeDerivatives::CommandFilter}) {
    awquad::control::ControllerConfig cfg;
    cfg.derivatives = deriv;
    awquad::control::AwcController a(vp, cfg, 1e-3, true, true), b(vp, cfg, 1e-3, true, true);
    awquad::model::RigidBodyState x;
    a.reset(x);
    b.reset(x);
    for (int k = 0; k < 500; ++k) {
      x.v_W = Vec3(U(rng), U(rng), U(rng));
      x.q_WB = awquad::quaternion_from_euler(Vec3(0.6 * U(rng), 0.6 * U(rng), 3.0 * U(rng)));
      x.omega_B = Vec3(U(rng), U(rng), U(rng));
      awquad::control::ControlInput in;
      in.x = x;
      in.vel_c_W = Vec3(2.0 * U(rng), 2.0 * U(rng), U(rng));
      in.accel_meas_W = Vec3(U(rng), U(rng), 9.0 + U(rng));
      const awquad::control::ControlOutput oa = awquad::control::step(a, in);
      const awquad::Mat3 R = x.R_WB();
      const Vec3 Phi = awquad::euler_from_rotation(R);
      in.R_WB = &R;
      in.Phi = &Phi;
      const awquad::control::ControlOutput ob = awquad::control::step(b, in);
      ASSERT_EQ(oa.u_cmd, ob.u_cmd) << k;
      for (std::size_t i = 0; i < ps::count; ++i)
        ASSERT_EQ(oa.signal[i], ob.signal[i])
            << k << " " << awquad::control::paper_signals()[i].name;
      const auto act = a.mixer().apply(oa.u_cmd, true);
      a.commit(act);
      b.commit(act);
    }
  }
}

}  // namespace
