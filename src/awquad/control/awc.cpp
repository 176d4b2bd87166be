#include "awquad/control/awc.hpp"

#include <Eigen/LU>
#include <cmath>

#include "awquad/math/assert.hpp"
#include "awquad/math/small_products.hpp"

namespace awquad::control {

double awc_loop_residual(const actuation::Mixer& mixer, const Vec4& K_A, const Vec4& u0,
                         const Vec4& u) {
  const Vec4 r = u + K_A.cwiseProduct(u - mixer.saturate(u)) - u0;
  return r.cwiseAbs().maxCoeff();
}

Vec4 solve_awc_loop_equal_gains(const actuation::Mixer& mixer, double K, const Vec4& u0) {
  const Vec4 s0 = mat4_times(mixer.M_inv(), u0);
  const double smax = mixer.s_max();
  Vec4 s;
  for (int i = 0; i < 4; ++i) {
    if (s0[i] > smax)
      s[i] = (s0[i] + K * smax) / (1.0 + K);
    else if (s0[i] < 0.0)
      s[i] = s0[i] / (1.0 + K);
    else
      s[i] = s0[i];
  }
  return mat4_times(mixer.M(), s);
}

namespace {

// Clip pattern per rotor: 0 below (clip = 0), 1 inside, 2 above (clip = s_max).
using Pattern = Eigen::Vector4i;

Pattern pattern_of(const Vec4& s, double smax) {
  Pattern p;
  for (int i = 0; i < 4; ++i) p[i] = s[i] < 0.0 ? 0 : (s[i] > smax ? 2 : 1);
  return p;
}

// Solves [(I + K_A) M - K_A M P] s = u0 + K_A M c for a fixed pattern; false if singular.
bool solve_pattern(const actuation::Mixer& mixer, const Vec4& K_A, const Vec4& u0,
                   const Pattern& pat, Vec4& s) {
  Vec4 P = Vec4::Zero(), c = Vec4::Zero();
  for (int i = 0; i < 4; ++i) {
    if (pat[i] == 1) P[i] = 1.0;
    if (pat[i] == 2) c[i] = mixer.s_max();
  }
  const Mat4 KM = K_A.asDiagonal() * mixer.M();
  const Mat4 A = mixer.M() + KM - KM * P.asDiagonal();
  Eigen::PartialPivLU<Mat4> lu(A);
  if (std::abs(lu.determinant()) < 1e-300) return false;
  s = lu.solve(u0 + KM * c);
  return true;
}

// Is s consistent with the pattern (within a relative tolerance on the boundaries)?
bool consistent(const Vec4& s, const Pattern& pat, double smax) {
  const double tol = 1e-12 * smax;
  for (int i = 0; i < 4; ++i) {
    if (pat[i] == 0 && s[i] > tol) return false;
    if (pat[i] == 1 && (s[i] < -tol || s[i] > smax + tol)) return false;
    if (pat[i] == 2 && s[i] < smax - tol) return false;
  }
  return true;
}

}  // namespace

AwcLoopResult solve_awc_loop(const actuation::Mixer& mixer, const Vec4& K_A, const Vec4& u0) {
  AWQUAD_ASSERT(K_A.minCoeff() >= 0.0, "AWC gains must be non-negative");
  AwcLoopResult r;
  const double smax = mixer.s_max();
  const Vec4 s0 = mat4_times(mixer.M_inv(), u0);  // Eigen's bits, inline (small_products.hpp)
  if (s0.minCoeff() >= 0.0 && s0.maxCoeff() <= smax) {
    r.u = u0;
    r.how = AwcLoopSolution::Unsaturated;
    return r;
  }
  if (K_A.maxCoeff() - K_A.minCoeff() == 0.0) {
    r.u = solve_awc_loop_equal_gains(mixer, K_A[0], u0);
    r.how = AwcLoopSolution::ClosedForm;
    r.residual = awc_loop_residual(mixer, K_A, u0, r.u);
    return r;
  }
  // Active set: guess the pattern, solve the linear system, update the pattern.
  Pattern pat = pattern_of(s0, smax);
  Vec4 s;
  for (int it = 1; it <= 16; ++it) {
    r.iterations = it;
    if (!solve_pattern(mixer, K_A, u0, pat, s)) break;
    const Pattern next = pattern_of(s, smax);
    if (consistent(s, pat, smax)) {
      r.u = mixer.M() * s;
      r.how = AwcLoopSolution::ActiveSet;
      r.residual = awc_loop_residual(mixer, K_A, u0, r.u);
      return r;
    }
    pat = next;
  }
  // Fallback: enumerate all 3^4 patterns, keep the consistent solution nearest to u0.
  double best = INFINITY;
  for (int code = 0; code < 81; ++code) {
    Pattern p;
    int c = code;
    for (int i = 0; i < 4; ++i) {
      p[i] = c % 3;
      c /= 3;
    }
    if (!solve_pattern(mixer, K_A, u0, p, s) || !consistent(s, p, smax)) continue;
    const Vec4 u = mixer.M() * s;
    const double d = (u - u0).norm();
    if (d < best) {
      best = d;
      r.u = u;
      r.how = AwcLoopSolution::Enumerated;
    }
  }
  if (r.how != AwcLoopSolution::Enumerated) {
    r.u = u0;
    r.how = AwcLoopSolution::NoSolution;
  }
  r.residual = awc_loop_residual(mixer, K_A, u0, r.u);
  return r;
}

}  // namespace awquad::control
