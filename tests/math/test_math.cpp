// Tests for awquad::math: rotations, Euler-rate maps (eqs. 6-8, 49), jets, sat/deadzone (eqs. 1-2).
// Every check compares against an independent oracle: elementary rotation matrices written
// here, the definition [omega]x = R^T R_dot by finite differences, finite differences of the
// functions themselves, or hand-computed values.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <random>

#include "awquad/math/jet.hpp"
#include "awquad/math/rotation.hpp"
#include "awquad/math/saturation.hpp"
#include "awquad/math/small_products.hpp"

namespace {

using awquad::Jet2;
using awquad::Mat3;
using awquad::Vec3;

constexpr double kPi = std::numbers::pi;

// Elementary rotations written out by hand (the oracle for the Z-Y-X convention).
Mat3 Rx(double a) {
  Mat3 R;
  R << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return R;
}
Mat3 Ry(double a) {
  Mat3 R;
  R << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return R;
}
Mat3 Rz(double a) {
  Mat3 R;
  R << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return R;
}

// Random Euler angles inside Assumption 1 margins: |theta| < pi/2 - margin.
Vec3 random_euler(std::mt19937& rng, double theta_max = 1.4) {
  std::uniform_real_distribution<double> ang(-kPi + 1e-3, kPi - 1e-3);
  std::uniform_real_distribution<double> th(-theta_max, theta_max);
  return {ang(rng), th(rng), ang(rng)};
}

double max_abs(const Mat3& A) { return A.cwiseAbs().maxCoeff(); }

Vec3 vee(const Mat3& S) { return {S(2, 1), S(0, 2), S(1, 0)}; }

TEST(Rotation, RotationFromEulerIsTransposeOfEq49) {
  std::mt19937 rng(12345);
  for (int n = 0; n < 200; ++n) {
    const Vec3 Phi = random_euler(rng);
    const Mat3 R = awquad::rotation_from_euler(Phi);
    const Mat3 O = awquad::orientation_matrix_eq49(Phi);
    EXPECT_LT(max_abs(R - O.transpose()), 1e-14) << "Phi = " << Phi.transpose();
    // And both against the hand-written Z-Y-X product.
    EXPECT_LT(max_abs(R - Rz(Phi.z()) * Ry(Phi.y()) * Rx(Phi.x())), 1e-14);
    // O is a proper rotation.
    EXPECT_LT(max_abs(O * O.transpose() - Mat3::Identity()), 1e-14);
    EXPECT_NEAR(O.determinant(), 1.0, 1e-14);
  }
}

TEST(Rotation, KnownAnglesAndBodyAxes) {
  // Pure yaw of +90 deg maps body x to world y (z-down, right-handed frame).
  const Mat3 R = awquad::rotation_from_euler(Vec3(0.0, 0.0, kPi / 2));
  EXPECT_LT((R * Vec3::UnitX() - Vec3::UnitY()).norm(), 1e-15);
  // Positive pitch tilts the thrust axis (-b3) toward +x: R e3 has x-component -sin(theta)...
  const double th = 0.3;
  const Mat3 Rp = awquad::rotation_from_euler(Vec3(0.0, th, 0.0));
  EXPECT_NEAR((Rp * Vec3::UnitZ()).x(), std::sin(th), 1e-15);
  EXPECT_NEAR((Rp * Vec3::UnitZ()).z(), std::cos(th), 1e-15);
  // Positive roll: body z goes toward -y.
  const double ph = 0.4;
  const Mat3 Rr = awquad::rotation_from_euler(Vec3(ph, 0.0, 0.0));
  EXPECT_NEAR((Rr * Vec3::UnitZ()).y(), -std::sin(ph), 1e-15);
}

TEST(Rotation, QuaternionFromEulerMatchesMatrix) {
  std::mt19937 rng(7);
  for (int n = 0; n < 200; ++n) {
    const Vec3 Phi = random_euler(rng);
    const awquad::Quat q = awquad::quaternion_from_euler(Phi);
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
    EXPECT_LT(max_abs(q.toRotationMatrix() - Rz(Phi.z()) * Ry(Phi.y()) * Rx(Phi.x())), 1e-14);
  }
}

TEST(Rotation, EulerFromRotationRoundTrip) {
  std::mt19937 rng(99);
  for (int n = 0; n < 500; ++n) {
    const Vec3 Phi = random_euler(rng, 1.55);
    const Vec3 back = awquad::euler_from_rotation(Rz(Phi.z()) * Ry(Phi.y()) * Rx(Phi.x()));
    // Near theta = 90 deg the split of phi/psi is ill-conditioned: scale the tolerance.
    const double tol = 1e-13 / std::cos(Phi.y());
    EXPECT_NEAR(back.x(), Phi.x(), tol) << Phi.transpose();
    EXPECT_NEAR(back.y(), Phi.y(), 1e-12) << Phi.transpose();
    EXPECT_NEAR(back.z(), Phi.z(), tol) << Phi.transpose();
  }
}

TEST(Rotation, EulerFromRotationRanges) {
  // A rotation whose Euler angles are outside the principal ranges maps back into them and
  // reproduces the same matrix: roll of 200 deg.
  const Mat3 R = Rx(200.0 * kPi / 180.0);
  const Vec3 e = awquad::euler_from_rotation(R);
  EXPECT_GT(e.x(), -kPi);
  EXPECT_LE(e.x(), kPi);
  EXPECT_NEAR(e.x(), -160.0 * kPi / 180.0, 1e-14);
  EXPECT_LT(max_abs(awquad::rotation_from_euler(e) - R), 1e-14);
}

TEST(EulerRates, QTimesQinvIsIdentity) {
  std::mt19937 rng(2024);
  for (int n = 0; n < 200; ++n) {
    const Vec3 Phi = random_euler(rng, 1.3);
    const Mat3 Q = awquad::euler_rate_map_Q(Phi);
    const Mat3 Qi = awquad::euler_rate_map_Q_inv(Phi);
    const double tol = 1e-14 / std::cos(Phi.y());
    EXPECT_LT(max_abs(Q * Qi - Mat3::Identity()), tol) << Phi.transpose();
    EXPECT_LT(max_abs(Qi * Q - Mat3::Identity()), tol) << Phi.transpose();
  }
}

TEST(EulerRates, QMatchesBodyRateDefinition) {
  // Oracle: omega_B is defined by [omega_B]x = R^T R_dot. Central differences of R along
  // Phi(t) = Phi0 + Phi_dot t give omega_B; eq. (6) says omega_B = Q Phi_dot.
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> rate(-2.0, 2.0);
  const double h = 1e-6;
  for (int n = 0; n < 100; ++n) {
    const Vec3 Phi = random_euler(rng, 1.3);
    const Vec3 Phi_dot(rate(rng), rate(rng), rate(rng));
    const Mat3 Rdot = (Rz(Phi.z() + h * Phi_dot.z()) * Ry(Phi.y() + h * Phi_dot.y()) *
                           Rx(Phi.x() + h * Phi_dot.x()) -
                       Rz(Phi.z() - h * Phi_dot.z()) * Ry(Phi.y() - h * Phi_dot.y()) *
                           Rx(Phi.x() - h * Phi_dot.x())) /
                      (2.0 * h);
    const Mat3 W = (Rz(Phi.z()) * Ry(Phi.y()) * Rx(Phi.x())).transpose() * Rdot;
    EXPECT_LT(max_abs(W + W.transpose()), 1e-8);  // skew-symmetric
    const Vec3 omega_fd = vee(W);
    const Vec3 omega = awquad::euler_rate_map_Q(Phi) * Phi_dot;
    EXPECT_LT((omega - omega_fd).norm(), 1e-8) << Phi.transpose();
    // eq. (8)
    EXPECT_LT((awquad::euler_rate_map_Q_inv(Phi) * omega_fd - Phi_dot).norm(),
              1e-8 / std::cos(Phi.y()));
  }
}

TEST(EulerRates, QdotMatchesCentralDifferences) {
  std::mt19937 rng(4242);
  std::uniform_real_distribution<double> rate(-3.0, 3.0);
  const double h = 1e-5;
  for (int n = 0; n < 200; ++n) {
    const Vec3 Phi0 = random_euler(rng, 1.3);
    const Vec3 Phi_dot(rate(rng), rate(rng), rate(rng));
    const Mat3 fd = (awquad::euler_rate_map_Q(Phi0 + h * Phi_dot) -
                     awquad::euler_rate_map_Q(Phi0 - h * Phi_dot)) /
                    (2.0 * h);
    const Mat3 Qd = awquad::euler_rate_map_Q_dot(Phi0, Phi_dot);
    EXPECT_LT(max_abs(Qd - fd), 1e-8) << Phi0.transpose() << " / " << Phi_dot.transpose();
  }
}

TEST(EulerRates, SkewIsCrossProduct) {
  std::mt19937 rng(5);
  std::normal_distribution<double> nd;
  for (int n = 0; n < 50; ++n) {
    const Vec3 a(nd(rng), nd(rng), nd(rng)), b(nd(rng), nd(rng), nd(rng));
    EXPECT_LT((awquad::skew(a) * b - a.cross(b)).norm(), 1e-14);
    EXPECT_EQ(max_abs(awquad::skew(a) + awquad::skew(a).transpose()), 0.0);
  }
}

// ---------------------------------------------------------------------------------------------
// Jet2: first and second time derivatives through arithmetic, sin, cos, atan.

// A smooth composite function of t, templated so that it runs on double and on Jet2.
template <class S>
S composite(const S& x, const S& y) {
  using std::atan, std::cos, std::sin;
  const S num = sin(x) * y - S(0.5) * x * x + S(1.0);
  const S den = cos(y) + S(2.5) + x * y;
  return atan(num / den) - (-cos(x * y)) + S(3.0) * y - x;
}

struct Path {
  // x(t) = 0.3 + 1.2 t - 0.7 t^2, y(t) = -0.4 + 0.5 sin(2 t)
  static double x(double t) { return 0.3 + 1.2 * t - 0.7 * t * t; }
  static double y(double t) { return -0.4 + 0.5 * std::sin(2.0 * t); }
  static Jet2 xj(double t) { return {x(t), 1.2 - 1.4 * t, -1.4}; }
  static Jet2 yj(double t) {
    return {y(t), 1.0 * std::cos(2.0 * t), -2.0 * std::sin(2.0 * t)};
  }
};

TEST(Jet2, CompositeDerivativesMatchFiniteDifferences) {
  const double h = 1e-4;
  for (double t = -0.8; t <= 0.8; t += 0.1) {
    const Jet2 f = composite<Jet2>(Path::xj(t), Path::yj(t));
    auto fv = [](double s) { return composite<double>(Path::x(s), Path::y(s)); };
    const double f0 = fv(t), fp = fv(t + h), fm = fv(t - h);
    EXPECT_NEAR(f.v, f0, 1e-15);
    EXPECT_NEAR(f.d1, (fp - fm) / (2.0 * h), 1e-7) << "t = " << t;
    EXPECT_NEAR(f.d2, (fp - 2.0 * f0 + fm) / (h * h), 2e-5) << "t = " << t;
  }
}

TEST(Jet2, ElementaryRulesExact) {
  // Hand-computed: x = 2 + 3t + 5t^2 at t = 0 -> (2, 3, 10); y = (4, -1, 2).
  const Jet2 x(2.0, 3.0, 10.0), y(4.0, -1.0, 2.0);
  const Jet2 p = x * y;  // (xy)' = x'y + xy', (xy)'' = x''y + 2x'y' + xy''
  EXPECT_DOUBLE_EQ(p.v, 8.0);
  EXPECT_DOUBLE_EQ(p.d1, 3.0 * 4.0 + 2.0 * -1.0);
  EXPECT_DOUBLE_EQ(p.d2, 10.0 * 4.0 + 2.0 * 3.0 * -1.0 + 2.0 * 2.0);
  const Jet2 q = x / y;  // q' = (x'y - xy')/y^2
  EXPECT_DOUBLE_EQ(q.v, 0.5);
  EXPECT_NEAR(q.d1, (3.0 * 4.0 - 2.0 * -1.0) / 16.0, 1e-15);
  // q'' = (x'' y^2 - 2 x' y y' - x y y'' + 2 x y'^2) / y^3   (quotient rule applied twice)
  const double q2 = (10.0 * 16.0 - 2.0 * 3.0 * 4.0 * -1.0 - 2.0 * 4.0 * 2.0 + 2.0 * 2.0 * 1.0) / 64.0;
  EXPECT_NEAR(q.d2, q2, 1e-14);
  const Jet2 s = x + y, d = x - y, n = -x;
  EXPECT_DOUBLE_EQ(s.d2, 12.0);
  EXPECT_DOUBLE_EQ(d.d1, 4.0);
  EXPECT_DOUBLE_EQ(n.d2, -10.0);
  // atan(u) with u = (0.5, 2, 1): d1 = u'/(1+u^2), d2 = u''/(1+u^2) - 2 u u'^2/(1+u^2)^2
  const Jet2 a = awquad::atan(Jet2(0.5, 2.0, 1.0));
  EXPECT_NEAR(a.v, std::atan(0.5), 1e-15);
  EXPECT_NEAR(a.d1, 2.0 / 1.25, 1e-15);
  EXPECT_NEAR(a.d2, 1.0 / 1.25 - 2.0 * 0.5 * 4.0 / (1.25 * 1.25), 1e-15);
  // sin, cos of (0.7, 1.5, -0.3)
  const Jet2 sn = awquad::sin(Jet2(0.7, 1.5, -0.3)), cs = awquad::cos(Jet2(0.7, 1.5, -0.3));
  EXPECT_NEAR(sn.d1, std::cos(0.7) * 1.5, 1e-15);
  EXPECT_NEAR(sn.d2, -std::sin(0.7) * 2.25 + std::cos(0.7) * -0.3, 1e-15);
  EXPECT_NEAR(cs.d1, -std::sin(0.7) * 1.5, 1e-15);
  EXPECT_NEAR(cs.d2, -std::cos(0.7) * 2.25 - std::sin(0.7) * -0.3, 1e-15);
  EXPECT_EQ(awquad::value_of(a), a.v);
  EXPECT_EQ(awquad::value_of(1.25), 1.25);
}

// ---------------------------------------------------------------------------------------------
// Definitions 1 and 2.

TEST(Saturation, SatAndDeadzoneSmallCases) {
  EXPECT_EQ(awquad::sat(0.5, -1.0, 2.0), 0.5);
  EXPECT_EQ(awquad::sat(3.0, -1.0, 2.0), 2.0);
  EXPECT_EQ(awquad::sat(-4.0, -1.0, 2.0), -1.0);
  EXPECT_EQ(awquad::sat(2.0, -1.0, 2.0), 2.0);    // on the limit
  EXPECT_EQ(awquad::sat(-1.0, -1.0, 2.0), -1.0);
  EXPECT_EQ(awquad::sat(7.0, 1.0, 1.0), 1.0);     // degenerate interval
  EXPECT_EQ(awquad::deadzone(0.5, -1.0, 2.0), 0.0);
  EXPECT_EQ(awquad::deadzone(3.5, -1.0, 2.0), 1.5);
  EXPECT_EQ(awquad::deadzone(-4.0, -1.0, 2.0), -3.0);
  EXPECT_EQ(awquad::deadzone(2.0, -1.0, 2.0), 0.0);
  // Limits of either sign (the revised saturation of Fig. 1(b) has shifted limits).
  EXPECT_EQ(awquad::sat(0.0, 0.5, 2.0), 0.5);
  EXPECT_EQ(awquad::deadzone(0.0, 0.5, 2.0), -0.5);
  EXPECT_EQ(awquad::sat(0.0, -3.0, -1.0), -1.0);
  EXPECT_EQ(awquad::deadzone(0.0, -3.0, -1.0), 1.0);
  // sat + Dz = identity on a grid (eq. 2)
  for (double u = -5.0; u <= 5.0; u += 0.25)
    EXPECT_DOUBLE_EQ(awquad::sat(u, -1.0, 2.0) + awquad::deadzone(u, -1.0, 2.0), u);
}

TEST(SaturationDeathTest, InvertedLimitsAbort) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_DEATH((void)awquad::sat(0.0, 1.0, -1.0), "lower limit above upper limit");
}

}  // namespace

namespace {

// Bit-for-bit equality (-0 and +0 differ, a NaN equals the same NaN).
template <class A, class B>
bool same_bits(const A& a, const B& b) {
  static_assert(sizeof(a) == sizeof(b));
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// Entries of every scale and sign, with exact zeros of both signs and ones mixed in (the
// Euler-rate maps have constant 0 and 1 entries).
double random_entry(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::uniform_int_distribution<int> kind(0, 9), ex(-30, 30);
  switch (kind(rng)) {
    case 0: return 0.0;
    case 1: return -0.0;
    case 2: return 1.0;
    default: return std::ldexp(U(rng), ex(rng));
  }
}

TEST(SmallProducts, Mat3TimesEqualsEigensProductBitForBit) {
  std::mt19937_64 rng(3);
  int differs_from_left_to_right = 0;  // the inputs do tell the groupings apart
  for (int k = 0; k < 20000; ++k) {
    Mat3 A, B;  // column-major, like every Mat3 of the controller (a transposed, row-major
                // operand takes another Eigen kernel with other groupings)
    Vec3 v, w;
    for (int i = 0; i < 9; ++i) A.data()[i] = random_entry(rng), B.data()[i] = random_entry(rng);
    for (int i = 0; i < 3; ++i) v[i] = random_entry(rng), w[i] = random_entry(rng);
    const Vec3 eigen = A * v;
    ASSERT_TRUE(same_bits(awquad::mat3_times(A, v), eigen)) << k;
    // The forms the controller replaced: a product with an expression, a sum of products.
    const Vec3 eigen_expr = A * (v - w.cwiseProduct(v));
    ASSERT_TRUE(same_bits(awquad::mat3_times(A, v - w.cwiseProduct(v)), eigen_expr)) << k;
    const Vec3 eigen_sum = A * v + B * w;
    ASSERT_TRUE(same_bits(Vec3(awquad::mat3_times(A, v) + awquad::mat3_times(B, w)), eigen_sum))
        << k;
    const double z_left = A(2, 0) * v[0] + A(2, 1) * v[1] + A(2, 2) * v[2];
    differs_from_left_to_right += !same_bits(z_left, eigen[2]);
  }
  EXPECT_GT(differs_from_left_to_right, 100);
}

TEST(SmallProducts, Mat4TimesEqualsEigensProductBitForBit) {
  std::mt19937_64 rng(4);
  for (int k = 0; k < 20000; ++k) {
    awquad::Mat4 A;
    awquad::Vec4 v;
    for (int i = 0; i < 16; ++i) A.data()[i] = random_entry(rng);
    for (int i = 0; i < 4; ++i) v[i] = random_entry(rng);
    const awquad::Vec4 eigen = A * v;
    ASSERT_TRUE(same_bits(awquad::mat4_times(A, v), eigen)) << k;
  }
}

// The Euler-rate maps of an EulerTrig equal those of Phi (rotation.hpp), and their
// written-out products equal Eigen's, bit for bit.
TEST(SmallProducts, EulerRateMapProductsEqualEigensBitForBit) {
  std::mt19937 rng(5);
  std::mt19937_64 rng64(6);
  for (int k = 0; k < 5000; ++k) {
    const Vec3 Phi = random_euler(rng);
    const Vec3 Phi_dot(random_entry(rng64), random_entry(rng64), random_entry(rng64));
    const Vec3 v(random_entry(rng64), random_entry(rng64), random_entry(rng64));
    const awquad::EulerTrig trig(Phi);
    const Mat3 Q = awquad::euler_rate_map_Q(Phi), Qi = awquad::euler_rate_map_Q_inv(Phi),
               Qd = awquad::euler_rate_map_Q_dot(Phi, Phi_dot);
    ASSERT_TRUE(same_bits(awquad::euler_rate_map_Q(trig), Q));
    ASSERT_TRUE(same_bits(awquad::euler_rate_map_Q_inv(trig), Qi));
    ASSERT_TRUE(same_bits(awquad::euler_rate_map_Q_dot(trig, Phi_dot), Qd));
    ASSERT_TRUE(same_bits(awquad::mat3_times(Q, v), Vec3(Q * v))) << k;
    ASSERT_TRUE(same_bits(awquad::mat3_times(Qi, v), Vec3(Qi * v))) << k;
    ASSERT_TRUE(same_bits(awquad::mat3_times(Qd, v), Vec3(Qd * v))) << k;
  }
}

// EulerTrig::of_rotation(R, Phi): roll and pitch exactly as EulerTrig(Phi); sin(theta) exactly
// -R(2,0); psi's sine and cosine within 2.5 ulp of those of the exact yaw of R, where the
// round trip through the rounded angle is off by up to 1e5 ulp. Oracles: the identity
// sin(atan2(y, x)) = y / sqrt(x^2 + y^2) in long double (relative), and long double libm,
// sinl(atan2l(.)), which catches a wrong entry or sign (absolute).
TEST(EulerTrig, OfRotationReadsSinThetaAndPsiOffR) {
  using L = long double;
  const auto ulps = [](double x, L ref) {
    const double r = static_cast<double>(ref);
    const L ulp = static_cast<L>(std::nextafter(r, 2.0 * std::abs(r) + 1.0)) - static_cast<L>(r);
    return static_cast<double>(std::abs(static_cast<L>(x) - ref) / std::abs(ulp));
  };
  std::mt19937 rng(17);
  double worst_new = 0.0, worst_old = 0.0;
  for (int k = 0; k < 100000; ++k) {
    const Vec3 Phi0 = random_euler(rng);
    const Mat3 R = awquad::quaternion_from_euler(Phi0).toRotationMatrix();
    const Vec3 Phi = awquad::euler_from_rotation(R);
    const awquad::EulerTrig e = awquad::EulerTrig::of_rotation(R, Phi);
    const awquad::EulerTrig a(Phi);
    ASSERT_EQ(e.sin_phi, a.sin_phi) << k;
    ASSERT_EQ(e.cos_phi, a.cos_phi) << k;
    ASSERT_EQ(e.cos_theta, a.cos_theta) << k;
    ASSERT_EQ(e.tan_theta, a.tan_theta) << k;
    ASSERT_EQ(e.sin_theta, -R(2, 0)) << k;  // no rounding at all
    const L h = std::sqrt(static_cast<L>(R(1, 0)) * R(1, 0) + static_cast<L>(R(0, 0)) * R(0, 0));
    worst_new = std::max({worst_new, ulps(e.sin_psi, R(1, 0) / h), ulps(e.cos_psi, R(0, 0) / h)});
    worst_old = std::max({worst_old, ulps(a.sin_psi, R(1, 0) / h), ulps(a.cos_psi, R(0, 0) / h)});
    const L psi = std::atan2(static_cast<L>(R(1, 0)), static_cast<L>(R(0, 0)));
    ASSERT_LE(std::abs(static_cast<L>(e.sin_psi) - std::sin(psi)), 4e-16L) << k;
    ASSERT_LE(std::abs(static_cast<L>(e.cos_psi) - std::cos(psi)), 4e-16L) << k;
  }
  EXPECT_LE(worst_new, 2.5);
  EXPECT_GT(worst_old, 100.0);  // what reading psi's off R avoids (libm round trip)
}

// At the gimbal lock (theta = +-pi/2) R does not define psi: of_rotation falls back to the
// trigonometry of Phi.z(), and is finite.
TEST(EulerTrig, OfRotationAtTheGimbalLockIsThatOfTheAngles) {
  for (const double theta : {kPi / 2, -kPi / 2}) {
    Mat3 R = Rz(0.3) * Ry(theta) * Rx(0.2);
    R(2, 0) = theta > 0 ? -1.0 : 1.0;  // exactly at the lock
    R(0, 0) = R(1, 0) = R(2, 1) = R(2, 2) = 0.0;
    const Vec3 Phi = awquad::euler_from_rotation(R);
    const awquad::EulerTrig e = awquad::EulerTrig::of_rotation(R, Phi);
    const awquad::EulerTrig a(Phi);
    EXPECT_EQ(e.cos_psi, a.cos_psi);
    EXPECT_EQ(e.sin_psi, a.sin_psi);
    EXPECT_EQ(e.sin_theta, theta > 0 ? 1.0 : -1.0);
  }
}

}  // namespace
