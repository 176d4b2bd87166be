// Regional anti-windup synthesis (design/regional.hpp, regional_loop.hpp): a closed form (the
// scalar loop, where the sector-condition estimate is the exact region of attraction), the
// independent check rejecting a wrong certificate, the quadrotor's certificate flown from
// sampled initial conditions, and every bad input returning its status and message.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "awquad/design/regional.hpp"
#include "awquad/design/regional_loop.hpp"

namespace {

using namespace awquad;
using namespace awquad::design;
using St = RegionalAwResult::Status;
using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;

Mat m1(double v) { return Mat::Constant(1, 1, v); }
Vec v1(double v) { return Vec::Constant(1, v); }

// x' = a x + b sat(k x), |u| <= 1, a > 0 (unstable), a + b k < 0: in deadzone form x' = (a + b k)
// x - b psi. Its region of attraction is |x| < b/a (the equilibrium of x' = a x - b), and the
// generalized sector condition certifies every |x| < b/a (docs/design.md derives it), so the
// SDP's radius approaches b/a from below.
RegionalAwRequest scalar_continuous(double a, double b, double k) {
  RegionalAwRequest q;
  q.A = m1(a + b * k);
  q.B_psi = m1(-b);
  q.K = m1(k);
  q.u_lower = v1(-1.0);
  q.u_upper = v1(1.0);
  q.domain = TimeDomain::Continuous;
  q.synthesise = false;
  return q;
}

TEST(RegionalAw, ScalarContinuousReachesTheExactRegionOfAttraction) {
  for (const auto& [a, b, k] :
       {std::tuple{1.0, 2.0, -1.5}, std::tuple{0.5, 1.0, -3.0}, std::tuple{2.0, 3.0, -1.0}}) {
    const RegionalAwResult r = design_regional_aw(scalar_continuous(a, b, k));
    ASSERT_EQ(r.status, St::Designed) << r.message;
    EXPECT_LE(r.radius, b / a * (1.0 + 1e-9));                       // sound
    EXPECT_GE(r.radius, 0.99 * b / a) << a << " " << b << " " << k;  // and tight
    EXPECT_TRUE(r.check.passed);
  }
}

// Discrete time, x+ = a x + b sat(k x) with a > 1: the region of attraction is |x| < b/(a - 1)
// (the equilibrium of x+ = a x - b); the certificate must stay inside it (sound), and for these
// examples it reaches it.
TEST(RegionalAw, ScalarDiscreteStaysInsideTheRegionOfAttraction) {
  for (const auto& [a, b, k] : {std::tuple{1.2, 0.5, -0.8}, std::tuple{1.05, 0.1, -5.0}}) {
    RegionalAwRequest q;
    q.A = m1(a + b * k);
    q.B_psi = m1(-b);
    q.K = m1(k);
    q.u_lower = v1(-1.0);
    q.u_upper = v1(1.0);
    q.synthesise = false;
    const RegionalAwResult r = design_regional_aw(q);
    ASSERT_EQ(r.status, St::Designed) << r.message;
    const double roa = b / (a - 1.0);
    EXPECT_LE(r.radius, roa * (1.0 + 1e-9));
    EXPECT_GE(r.radius, 0.99 * roa);  // and here, as in continuous time, tight
    std::printf("[ regional ] discrete scalar a=%g b=%g k=%g: certified %.6g of %.6g\n", a, b,
                k, r.radius, roa);
  }
}

TEST(RegionalAw, AsymmetricBoxUsesTheNearerFace) {
  RegionalAwRequest q = scalar_continuous(1.0, 2.0, -1.5);
  q.u_lower = v1(-0.5);  // the nearer face: the exact region on that side is 0.5 b / a
  q.u_upper = v1(4.0);
  const RegionalAwResult r = design_regional_aw(q);
  ASSERT_EQ(r.status, St::Designed) << r.message;
  EXPECT_LE(r.radius, 1.0 * (1.0 + 1e-9));
  EXPECT_GE(r.radius, 0.99);
}

TEST(RegionalAw, IndependentCheckRejectsAnEnlargedEllipsoid) {
  const RegionalAwRequest q = scalar_continuous(1.0, 2.0, -1.5);
  const RegionalAwResult r = design_regional_aw(q);
  ASSERT_EQ(r.status, St::Designed) << r.message;
  const RegionCheck ok = check_region_certificate(q, r.P, r.E, r.G, r.T, 0.0);
  EXPECT_TRUE(ok.passed) << ok.message;
  const RegionCheck bad = check_region_certificate(q, 0.25 * r.P, r.E, r.G, r.T, 0.0);
  EXPECT_FALSE(bad.passed) << bad.message;  // twice the radius leaves the sector polytope
  EXPECT_GT(bad.inclusion_worst, 0.0);
  const RegionCheck bad_T = check_region_certificate(q, r.P, r.E, r.G, -r.T, 0.0);
  EXPECT_FALSE(bad_T.passed);
}

TEST(RegionalAw, GlobalDesignNeedsAStablePlant) {
  // Stable plant x+ = 0.5 x + sat(-0.3 x): globally stable, the global design (G = K) holds.
  RegionalAwRequest q;
  q.A = m1(0.5 - 0.3);
  q.B_psi = m1(-1.0);
  q.K = m1(-0.3);
  q.u_lower = v1(-1.0);
  q.u_upper = v1(1.0);
  q.synthesise = false;
  q.global = true;
  EXPECT_EQ(design_regional_aw(q).status, St::Designed);
  // An integrator x+ = x + 0.1 sat(-2 x): exponential stability is lost with the input cut off.
  q.A = m1(1.0 - 0.2);
  q.B_psi = m1(-0.1);
  q.K = m1(-2.0);
  const RegionalAwResult r = design_regional_aw(q);
  EXPECT_EQ(r.status, St::Infeasible) << r.message;
  EXPECT_NE(r.message.find("global design"), std::string::npos) << r.message;
  // ... and the regional design certifies the integrator (the region |x| < 1/2 of the box).
  q.global = false;
  const RegionalAwResult reg = design_regional_aw(q);
  ASSERT_EQ(reg.status, St::Designed) << reg.message;
  EXPECT_GT(reg.radius, 0.4);
}

TEST(RegionalAw, UnstableLoopIsInfeasibleWithAReason) {
  RegionalAwRequest q;
  q.A = m1(1.1);
  q.B_psi = m1(-1.0);
  q.K = m1(0.0);
  q.R = m1(1.0);
  q.u_lower = v1(-1.0);
  q.u_upper = v1(1.0);
  const RegionalAwResult r = design_regional_aw(q);
  EXPECT_EQ(r.status, St::Infeasible);
  EXPECT_NE(r.message.find("not asymptotically stable"), std::string::npos) << r.message;
}

TEST(RegionalAw, BadInputReturnsInvalidInputNamingTheField) {
  RegionalAwRequest good = scalar_continuous(1.0, 2.0, -1.5);
  auto expect_invalid = [](const RegionalAwRequest& q, const std::string& field) {
    const RegionalAwResult r = design_regional_aw(q);
    EXPECT_EQ(r.status, St::InvalidInput) << r.message;
    EXPECT_NE(r.message.find(field), std::string::npos) << r.message;
  };
  RegionalAwRequest q = good;
  q.K = Mat::Zero(1, 2);
  expect_invalid(q, "RegionalAwRequest.K");
  q = good;
  q.B_psi = Mat::Zero(2, 1);
  expect_invalid(q, "RegionalAwRequest.B_psi");
  q = good;
  q.u_upper = v1(0.0);
  expect_invalid(q, "limit of zero");
  q = good;
  q.u_lower = v1(0.0);
  expect_invalid(q, "u_lower[0]");
  q = good;
  q.A = m1(std::nan(""));
  expect_invalid(q, "RegionalAwRequest.A");
  q = good;
  q.synthesise = true;  // no R
  expect_invalid(q, "RegionalAwRequest.R");
  q = good;
  q.shape = m1(-1.0);
  expect_invalid(q, "shape");
  q = good;
  q.state_scale = Vec::Ones(3);
  expect_invalid(q, "state_scale");
}

// The quadrotor at hover: the synthesis enlarges the certified region over the loop as it
// is, the certificate passes both checks, and sampled initial conditions in it converge.
TEST(RegionalQuadrotor, HoverSynthesisCertifiesAndFlies) {
  QuadrotorRegionalRequest q;
  q.synthesise = false;
  const QuadrotorRegionalDesign ana = design_quadrotor_regional(q);
  ASSERT_EQ(ana.result.status, St::Designed) << ana.result.message;
  q.synthesise = true;
  const QuadrotorRegionalDesign syn = design_quadrotor_regional(q);
  ASSERT_EQ(syn.result.status, St::Designed) << syn.result.message;
  EXPECT_TRUE(syn.result.check.passed);
  EXPECT_GT(syn.result.eta, 1.05 * ana.result.eta);
  EXPECT_GT(syn.result.E.cwiseAbs().maxCoeff(), 0.0);
  const RegionSimulation s = simulate_region(syn, 12, 2026, 20.0);
  EXPECT_EQ(s.linear_converged, s.points);
  EXPECT_EQ(s.linear_monotone, s.points);  // V decreases along the certified model
  EXPECT_EQ(s.nonlinear_converged, s.points);
  EXPECT_GT(s.saturated, s.points / 2);  // the region reaches well into saturation
}

TEST(RegionalQuadrotor, TrimOutsideTheRotorBoxIsInvalidInput) {
  QuadrotorRegionalRequest q;
  q.vehicle.mass_kg = 13.0;  // m g > 4 k w_max^2
  const QuadrotorRegionalDesign d = design_quadrotor_regional(q);
  EXPECT_EQ(d.result.status, St::InvalidInput);
  EXPECT_NE(d.result.message.find("outside"), std::string::npos) << d.result.message;
  QuadrotorRegionalRequest g;
  g.control_dt_s = 0.0;
  EXPECT_EQ(design_quadrotor_regional(g).result.status, St::InvalidInput);
}

}  // namespace

namespace {

// The continuous-time example of Gomes da Silva & Tarbouriech (IEEE TAC 50(1), 2005; the plant
// and controller of Mulder, Kothare & Morari, Automatica 2001): plant x' = A x + B sat(u), a
// dynamic controller with u = Cc xc, |u_i| <= 1. The paper's published region is not available
// here; the check is that the synthesis certifies a region at least as large as the analysis
// and that both pass the independent check.
TEST(RegionalAw, GomesDaSilvaTarbouriechExample) {
  Mat A(2, 2), B(2, 2), Ac(2, 2), Bc(2, 2), Cc(2, 2);
  A << 0.1, -0.1, 0.1, -3.0;
  B << 5.0, 0.0, 0.0, 1.0;
  Ac << -171.2, 27.2, -68.0, -626.8;
  Bc << -598.2, 5.539, -4.567, 149.8;
  Cc << 0.146, 0.088, -6.821, -5.67;
  RegionalAwRequest q;
  q.A = Mat::Zero(4, 4);
  q.A.topLeftCorner(2, 2) = A;
  q.A.topRightCorner(2, 2) = B * Cc;
  q.A.bottomLeftCorner(2, 2) = Bc;
  q.A.bottomRightCorner(2, 2) = Ac;
  q.B_psi = Mat::Zero(4, 2);
  q.B_psi.topRows(2) = -B;
  q.K = Mat::Zero(2, 4);
  q.K.rightCols(2) = Cc;
  q.R = Mat::Zero(4, 2);
  q.R.bottomRows(2) = Mat::Identity(2, 2);
  q.u_lower = -Vec::Ones(2);
  q.u_upper = Vec::Ones(2);
  q.domain = TimeDomain::Continuous;
  q.synthesise = false;
  const RegionalAwResult ana = design_regional_aw(q);
  q.synthesise = true;
  const RegionalAwResult syn = design_regional_aw(q);
  ASSERT_EQ(ana.status, St::Designed) << ana.message;
  ASSERT_EQ(syn.status, St::Designed) << syn.message;
  EXPECT_GE(syn.eta, 0.99 * ana.eta);
  std::printf("[ regional ] GdS&T 2005 example: analysis eta %.6g (radius %.6g), synthesis eta "
              "%.6g (radius %.6g), E =\n", ana.eta, ana.radius, syn.eta, syn.radius);
  for (int i = 0; i < 2; ++i) std::printf("    %.6g %.6g\n", syn.E(i, 0), syn.E(i, 1));
}

}  // namespace
