#pragma once
/// @file The static anti-windup terms of eqs. (9) and (27) and their algebraic loop.
///
/// tau_A = -K_a Dz(tau_C + tau_A) and T_A = -K_abar Dz(T_C + T_A) contain the AWC term on
/// both sides (paper_notes §5). With u0 = [T_beta + T_C, tau_beta + tau_C] and
/// K_A = diag(K_abar, K_a1, K_a2, K_a3) the commanded channels u solve
///     u = u0 - K_A Dz(u),   Dz(u) = u - M clip(M^-1 u),
/// i.e. (I + K_A) u - K_A sat(u) = u0, which is piecewise linear in u.
#include "awquad/actuation/mixer.hpp"

namespace awquad::control {

enum class AwcLoopSolution {
  Unsaturated,   ///< M^-1 u0 within the limits: u = u0
  ClosedForm,    ///< equal gains: per-rotor closed form
  ActiveSet,     ///< unequal gains: exact piecewise-linear solve, found by active-set iteration
  Enumerated,    ///< unequal gains: exact solve found by enumerating the 81 clip patterns
  NoSolution,    ///< no consistent pattern (not expected for K_A > 0); u = u0 returned
};

struct AwcLoopResult {
  Vec4 u = Vec4::Zero();  ///< commanded channels [T, tau1, tau2, tau3]
  AwcLoopSolution how = AwcLoopSolution::Unsaturated;
  int iterations = 0;
  double residual = 0.0;  ///< |(I + K_A) u - K_A sat(u) - u0|_inf
};

/// Residual of the loop equation at u.
double awc_loop_residual(const actuation::Mixer& mixer, const Vec4& K_A, const Vec4& u0,
                         const Vec4& u);

/// Exact solution of the AWC algebraic loop (closed form for equal gains).
AwcLoopResult solve_awc_loop(const actuation::Mixer& mixer, const Vec4& K_A, const Vec4& u0);

/// Closed form for equal gains K: in rotor coordinates s = M^-1 u each rotor solves
/// (1 + K) s_i - K clip(s_i) = s0_i (paper_notes §5).
Vec4 solve_awc_loop_equal_gains(const actuation::Mixer& mixer, double K, const Vec4& u0);

}  // namespace awquad::control
