#include "awquad/design/sector.hpp"

#include <fmt/format.h>

#include <cmath>

#include "awquad/math/error.hpp"
#include "awquad/math/saturation.hpp"

namespace awquad::design {

const char* to_string(OnlineVerdict v) {
  switch (v) {
    case OnlineVerdict::Feasible: return "Feasible";
    case OnlineVerdict::Infeasible: return "Infeasible";
    case OnlineVerdict::Undecided: return "Undecided";
  }
  return "?";
}

// ---------------------------------------------------------------------------------------------
// Numerical versions

// Eq. (25): the matrix of the quadratic form in eta = (e_omega, Dz).
Eigen::Matrix2d lmi25_matrix(double K_omega, double K_a, double lambda_bar, double W) {
  Eigen::Matrix2d m;
  const double off = -0.5 * (K_a + 1.0 - lambda_bar);
  m << -K_omega, off, off, -W;
  return m;
}

// Eq. (26): lambda_bar e Dz - W Dz^2 >= 0.
double condition26(double e_omega, double dz, double lambda_bar, double W) {
  return lambda_bar * e_omega * dz - W * dz * dz;
}

// Eq. (43): the matrix of the quadratic form in xi = (e_omega, c_phi c_theta Dz).
Eigen::Matrix2d lmi43_matrix(double K_omega, double K_abar, double mass_kg, double sigma_bar,
                             double W) {
  Eigen::Matrix2d m;
  const double off = 0.5 * ((1.0 + K_abar) / mass_kg + sigma_bar);
  m << -K_omega, off, off, -W;
  return m;
}

// Eq. (44): sigma_bar e d - W d^2 >= 0 (printed "> 0"; non-strict here, like (26)).
double condition44(double e_w, double d, double sigma_bar, double W) {
  return sigma_bar * e_w * d - W * d * d;
}

namespace {

/// Builds the online problem from an affine matrix function M(mult, W) (eq. 25 or 43) and the
/// scalar condition c(e, s, mult, W) (eq. 26 or 44), both affine in (mult, W), by evaluation at 0
/// and at the unit vectors.
///
/// Bounds: |mult| <= 10 (1 + c) and 0 <= W <= 10 (1 + c^2 / K), c the deadzone coefficient
/// (1 + K_a resp. (1 + K_abar)/m). They keep the SDP compact and never remove the verdict: when a
/// solution exists, one exists with |mult| <= c and W <= c^2/K (MatrixLmi; see docs/design.md)
/// resp. mult = W = 0 (InstantQuadratic).
template <class MatrixFn, class ScalarFn>
LmiProblem build_online(const char* mult_name, double e, double s, double K_omega, double c,
                        OnlineForm form, MatrixFn matrix, ScalarFn scalar) {
  const double norm = std::hypot(e, s);
  const double en = norm > 0.0 ? e / norm : e;
  const double sn = norm > 0.0 ? s / norm : s;

  LmiProblem p;
  const double mult_bound = 10.0 * (1.0 + c);
  const VarId mult = p.add_variable(mult_name, -mult_bound, mult_bound);
  const VarId w = p.add_variable("W", 0.0, 10.0 * (1.0 + c * c / K_omega));

  if (form == OnlineForm::MatrixLmi) {
    const Eigen::Matrix2d m0 = matrix(0.0, 0.0);
    const LmiId l = p.add_lmi("matrix", m0);
    p.add_term(l, mult, matrix(1.0, 0.0) - m0);
    p.add_term(l, w, matrix(0.0, 1.0) - m0);
  } else {
    Eigen::Vector2d eta(en, sn);
    auto q = [&](double a, double b) {
      return Eigen::MatrixXd::Constant(1, 1, eta.dot(matrix(a, b) * eta));
    };
    const Eigen::MatrixXd q0 = q(0.0, 0.0);
    const LmiId l = p.add_lmi("quadratic", q0);
    p.add_term(l, mult, q(1.0, 0.0) - q0);
    p.add_term(l, w, q(0.0, 1.0) - q0);
  }
  // scalar >= 0  <=>  -scalar <= 0 (1x1 LMI).
  auto neg = [&](double a, double b) {
    return Eigen::MatrixXd::Constant(1, 1, -scalar(en, sn, a, b));
  };
  const Eigen::MatrixXd c0 = neg(0.0, 0.0);
  const LmiId l2 = p.add_lmi("scalar", c0);
  p.add_term(l2, mult, neg(1.0, 0.0) - c0);
  p.add_term(l2, w, neg(0.0, 1.0) - c0);
  return p;
}

OnlineSdpResult verdict_of(LmiResult r) {
  OnlineSdpResult out;
  switch (r.status) {
    case LmiResult::Status::Feasible:
    case LmiResult::Status::MarginallyFeasible: out.verdict = OnlineVerdict::Feasible; break;
    case LmiResult::Status::Infeasible: out.verdict = OnlineVerdict::Infeasible; break;
    case LmiResult::Status::SolverFailure: out.verdict = OnlineVerdict::Undecided; break;
  }
  out.lmi = std::move(r);
  return out;
}

}  // namespace

LmiProblem online_problem_attitude(double e_omega, double dz, double K_omega, double K_a,
                                   OnlineForm form) {
  check_online_inputs("online_problem_attitude", e_omega, dz, K_omega, K_a);
  return build_online(
      "lambda_bar", e_omega, dz, K_omega, 1.0 + K_a, form,
      [&](double lambda_bar, double W) { return lmi25_matrix(K_omega, K_a, lambda_bar, W); },
      [](double e, double s, double lambda_bar, double W) {
        return condition26(e, s, lambda_bar, W);
      });
}

LmiProblem online_problem_thrust(double e_w, double d, double K_omega, double K_abar,
                                 double mass_kg, OnlineForm form) {
  check_online_inputs("online_problem_thrust", e_w, d, K_omega, K_abar);
  require_greater("online_problem_thrust mass_kg", mass_kg, 0.0);
  return build_online(
      "sigma_bar", e_w, d, K_omega, (1.0 + K_abar) / mass_kg, form,
      [&](double sigma_bar, double W) {
        return lmi43_matrix(K_omega, K_abar, mass_kg, sigma_bar, W);
      },
      [](double e, double s, double sigma_bar, double W) {
        return condition44(e, s, sigma_bar, W);
      });
}

OnlineSdpResult online_condition_attitude_sdp(double e_omega, double dz, double K_omega,
                                              double K_a, const SdpBackend& backend,
                                              OnlineForm form) {
  return verdict_of(backend.solve(online_problem_attitude(e_omega, dz, K_omega, K_a, form)));
}

OnlineSdpResult online_condition_thrust_sdp(double e_w, double d, double K_omega, double K_abar,
                                            double mass_kg, const SdpBackend& backend,
                                            OnlineForm form) {
  return verdict_of(
      backend.solve(online_problem_thrust(e_w, d, K_omega, K_abar, mass_kg, form)));
}

}  // namespace awquad::design
