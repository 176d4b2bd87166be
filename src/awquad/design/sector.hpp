#pragma once
/// @file The online conditions of Remarks 1 and 2 posed as small SDPs through the LMI layer, for
/// cross-checking the closed forms of design/conditions.hpp (docs/design.md). Part of
/// awquad::design (links the SDP solver).
#include <Eigen/Core>

#include "awquad/design/conditions.hpp"
#include "awquad/design/lmi.hpp"

namespace awquad::design {

// ---------------------------------------------------------------------------------------------
// Online conditions as SDPs (cross-check)

/// The matrix of (25): [[-K_omega, -(K_a + 1 - lambda_bar)/2], [*, -W]].
Eigen::Matrix2d lmi25_matrix(double K_omega, double K_a, double lambda_bar, double W);
/// The left-hand side of (26): lambda_bar e Dz - W Dz^2 (required >= 0).
double condition26(double e_omega, double dz, double lambda_bar, double W);
/// The matrix of (43): [[-K_omega, ((1 + K_abar)/m + sigma_bar)/2], [*, -W]].
Eigen::Matrix2d lmi43_matrix(double K_omega, double K_abar, double mass_kg, double sigma_bar,
                             double W);
/// The left-hand side of (44): sigma_bar e d - W d^2 (required >= 0; the paper prints > 0, taken
/// non-strict like (26)).
double condition44(double e_w, double d, double sigma_bar, double W);

/// How (25) / (43) are read.
enum class OnlineForm {
  /// The 2x2 matrix of (25)/(43) <= 0 (an LMI in (lambda_bar, W)), plus (26)/(44) as a 1x1 LMI.
  MatrixLmi,
  /// eta^T M eta <= 0 at this instant's eta (a scalar, linear in the variables), plus (26)/(44).
  InstantQuadratic,
};

/// Verdict of a numerical online condition.
enum class OnlineVerdict { Feasible, Infeasible, Undecided };
const char* to_string(OnlineVerdict v);

/// Result of a numerical online condition.
struct OnlineSdpResult {
  OnlineVerdict verdict = OnlineVerdict::Undecided;  ///< from lmi.status
  LmiResult lmi;  ///< variables "lambda_bar" (resp. "sigma_bar") and "W"
};

/// (25)-(26) as an LmiProblem in (lambda_bar, W >= 0), with the LMIs "matrix" (MatrixLmi) or
/// "quadratic" (InstantQuadratic), and "scalar" (26). The pair (e, Dz) is scaled to unit norm
/// (both conditions are homogeneous in it; e = Dz = 0 is left as is), so the problem is well
/// scaled for any magnitude. Bounds keep it compact without changing the verdict (sector.cpp).
/// Throws InputError on non-finite input or bad gains.
LmiProblem online_problem_attitude(double e_omega, double dz, double K_omega, double K_a,
                                   OnlineForm form = OnlineForm::MatrixLmi);
/// (43)-(44) as an LmiProblem in (sigma_bar, W >= 0), scaled likewise.
LmiProblem online_problem_thrust(double e_w, double d, double K_omega, double K_abar,
                                 double mass_kg, OnlineForm form = OnlineForm::MatrixLmi);

/// Solves online_problem_attitude(); Feasible/MarginallyFeasible -> Feasible, Infeasible ->
/// Infeasible, SolverFailure -> Undecided.
OnlineSdpResult online_condition_attitude_sdp(double e_omega, double dz, double K_omega,
                                              double K_a, const SdpBackend& backend,
                                              OnlineForm form = OnlineForm::MatrixLmi);
/// Solves online_problem_thrust() likewise.
OnlineSdpResult online_condition_thrust_sdp(double e_w, double d, double K_omega, double K_abar,
                                            double mass_kg, const SdpBackend& backend,
                                            OnlineForm form = OnlineForm::MatrixLmi);

}  // namespace awquad::design
