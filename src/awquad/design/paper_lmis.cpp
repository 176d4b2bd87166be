#include "awquad/design/paper_lmis.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

#include "awquad/math/assert.hpp"
#include "awquad/math/error.hpp"

namespace awquad::design {

// ---------------------------------------------------------------------------------------------
// Matrices

// Eq. (19): Upsilon_i, the quadratic form in eta_i = (e_omega_i, Dz_i) obtained by adding the
// sector condition (18) to Vdot (14).
Eigen::Matrix2d upsilon_eq19(double K_omega, double K_a, double W) {
  Eigen::Matrix2d m;
  const double off = -0.5 * (K_a + 1.0 + K_omega * W);
  m << -K_omega, off, off, -(K_a + 1.0) * W;
  return m;
}

// Eq. (20): congruence of (19) with diag(1, W^-1).
Eigen::Matrix2d lmi_eq20(double K_omega, double K_a, double W) {
  AWQUAD_ASSERT(W != 0.0, "lmi_eq20: W must be non-zero");
  const double w_inv = 1.0 / W;
  Eigen::Matrix2d m;
  const double off = -0.5 * (K_a * w_inv + w_inv + K_omega);
  m << -K_omega, off, off, -(K_a * w_inv + w_inv);
  return m;
}

// LMI (21): (20) with V_i = W_i^-1 and Y_i = K_a_i W_i^-1.
Eigen::Matrix2d lmi21_matrix(double K_omega, double Y, double V) {
  Eigen::Matrix2d m;
  const double off = -0.5 * (Y + V + K_omega);
  m << -K_omega, off, off, -(Y + V);
  return m;
}

// Eq. (38): Pi, the quadratic form in xi = (e_omega, c_phi c_theta Dz) obtained by adding the
// sector condition (37) to Vdot (32).
Eigen::Matrix2d pi_eq38(double mass_kg, double K_omega, double K_abar, double W) {
  Eigen::Matrix2d m;
  const double off = 0.5 * ((1.0 + K_abar) / mass_kg + mass_kg * K_omega * W);
  m << -K_omega, off, off, -(1.0 + K_abar) * W;
  return m;
}

// Eq. (39): congruence of (38) with diag(1, W^-1).
Eigen::Matrix2d lmi_eq39(double mass_kg, double K_omega, double K_abar, double W) {
  AWQUAD_ASSERT(W != 0.0, "lmi_eq39: W must be non-zero");
  const double w_inv = 1.0 / W;
  Eigen::Matrix2d m;
  const double off = 0.5 * ((1.0 + K_abar) * w_inv / mass_kg + mass_kg * K_omega);
  m << -K_omega, off, off, -(1.0 + K_abar) * w_inv;
  return m;
}

// LMI (40): (39) with Vhat = W^-1 and Yhat = K_abar W^-1.
Eigen::Matrix2d lmi40_matrix(double mass_kg, double K_omega, double Yhat, double Vhat) {
  Eigen::Matrix2d m;
  const double off = 0.5 * ((Vhat + Yhat) / mass_kg + mass_kg * K_omega);
  m << -K_omega, off, off, -(Vhat + Yhat);
  return m;
}

// det (21) = K S - (S + K)^2/4 = -(S - K)^2/4 with S = Y + V.
double lmi21_determinant(double K_omega, double Y, double V) {
  const double r = face21_residual(K_omega, Y, V);
  return -0.25 * r * r;
}

// det (40) = K S - (S/m + m K)^2/4 = -(S/m - m K)^2/4 with S = Yhat + Vhat.
double lmi40_determinant(double mass_kg, double K_omega, double Yhat, double Vhat) {
  const double r = (Yhat + Vhat) / mass_kg - mass_kg * K_omega;
  return -0.25 * r * r;
}

double face21_residual(double K_omega, double Y, double V) { return Y + V - K_omega; }

double face40_residual(double mass_kg, double K_omega, double Yhat, double Vhat) {
  return Yhat + Vhat - mass_kg * mass_kg * K_omega;
}

// ---------------------------------------------------------------------------------------------
// Problems

namespace {

void validate_bounds(const std::string& field, const VariableBounds& b) {
  if (b.lower) require_finite(field + ".lower", *b.lower);
  if (b.upper) require_finite(field + ".upper", *b.upper);
  if (b.lower && b.upper && *b.lower > *b.upper)
    throw InputError(fmt::format("{}: lower bound {} above upper bound {}", field,
                                 format_value(*b.lower), format_value(*b.upper)));
}

/// Builds "minimise/feasibility s.t. matrix(K, Y, V) <= -eps I" from an affine matrix function by
/// evaluating it at 0 and at the unit vectors (exact for an affine function).
template <class MatrixFn>
LmiProblem build_design_problem(const PaperLmiOptions& o, const std::string& lmi_name,
                                const std::string& y_name, const std::string& v_name,
                                MatrixFn matrix) {
  LmiProblem p;
  const VarId k = p.add_variable("K_omega", o.K_omega.lower, o.K_omega.upper);
  const VarId y = p.add_variable(y_name, o.Y.lower, o.Y.upper);
  const VarId v = p.add_variable(v_name, o.V.lower, o.V.upper);
  const Eigen::Matrix2d f0 = matrix(0.0, 0.0, 0.0);
  const LmiId l = p.add_lmi(lmi_name, f0, o.margin);
  p.add_term(l, k, matrix(1.0, 0.0, 0.0) - f0);
  p.add_term(l, y, matrix(0.0, 1.0, 0.0) - f0);
  p.add_term(l, v, matrix(0.0, 0.0, 1.0) - f0);
  if (o.fixed_K_omega) p.fix_variable(k, *o.fixed_K_omega);
  switch (o.objective) {
    case DesignObjective::Feasibility: break;
    case DesignObjective::MinimiseKomega: p.set_objective(k, 1.0); break;
    case DesignObjective::MaximiseKomega: p.set_objective(k, -1.0); break;
  }
  return p;
}

}  // namespace

void PaperLmiOptions::validate(const std::string& prefix) const {
  if (fixed_K_omega) require_greater(prefix + ".fixed_K_omega", *fixed_K_omega, 0.0);
  validate_bounds(prefix + ".K_omega", K_omega);
  // A fixed K_omega outside its own bounds cannot be designed (and far outside, e.g. 1e6, the
  // LMI entries are so large that the solver diverges): say so before solving.
  if (fixed_K_omega)
    require_in_range(prefix + ".fixed_K_omega", *fixed_K_omega, K_omega.lower.value_or(0.0),
                     K_omega.upper.value_or(std::numeric_limits<double>::max()));
  require_in_range(prefix + ".margin", margin, 0.0, kMaxDesignMargin);
  validate_bounds(prefix + ".Y", Y);
  validate_bounds(prefix + ".V", V);
}

LmiProblem lmi21_attitude(const PaperLmiOptions& options) {
  options.validate("lmi21");
  return build_design_problem(options, "eq21", "Y", "V", [](double k, double y, double v) {
    return Eigen::MatrixXd(lmi21_matrix(k, y, v));
  });
}

LmiProblem lmi40_thrust(double mass_kg, const PaperLmiOptions& options) {
  require_greater("lmi40 mass_kg", mass_kg, 0.0);
  options.validate("lmi40");
  return build_design_problem(options, "eq40", "Yhat", "Vhat",
                              [mass_kg](double k, double y, double v) {
                                return Eigen::MatrixXd(lmi40_matrix(mass_kg, k, y, v));
                              });
}

SdpaOptions design_sdpa_options() {
  SdpaOptions o;
  o.epsilon_star = 1e-10;
  o.epsilon_dash = 1e-10;
  o.lambda_star = 10.0;
  return o;
}

void GainDesignRequest::validate() const {
  require_greater("GainDesignRequest.mass_kg", mass_kg, 0.0);
  attitude.validate("GainDesignRequest.attitude");
  thrust.validate("GainDesignRequest.thrust");
  sdpa.validate();
}

// ---------------------------------------------------------------------------------------------
// Design

namespace {

LmiDesign extract(LmiResult r, const std::string& y_name, const std::string& v_name, bool thrust,
                  double mass_kg) {
  LmiDesign d;
  d.K_omega = r.value("K_omega");
  d.Y = r.value(y_name);
  d.V = r.value(v_name);
  d.K_a = d.V > 0.0 ? d.Y / d.V : 0.0;
  d.W = d.V > 0.0 ? 1.0 / d.V : 0.0;
  const Eigen::Matrix2d m = thrust ? lmi40_matrix(mass_kg, d.K_omega, d.Y, d.V)
                                   : lmi21_matrix(d.K_omega, d.Y, d.V);
  d.eigenvalues = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(m, Eigen::EigenvaluesOnly)
                      .eigenvalues();
  d.face_residual = thrust ? face40_residual(mass_kg, d.K_omega, d.Y, d.V)
                           : face21_residual(d.K_omega, d.Y, d.V);
  d.determinant = thrust ? lmi40_determinant(mass_kg, d.K_omega, d.Y, d.V)
                         : lmi21_determinant(d.K_omega, d.Y, d.V);
  d.result = std::move(r);
  return d;
}

std::string structure_statement(const LmiDesign& a, const LmiDesign& t, double mass_kg) {
  return fmt::format(
      "LMI (21) has no strictly feasible point: its determinant is -(Y+V-K_omega)^2/4 <= 0, so it "
      "holds exactly on the face Y + V = K_omega (there the matrix is -K_omega [1 1; 1 1], "
      "eigenvalues 0 and -2 K_omega) and any margin eps > 0 is infeasible. The solution lies on "
      "that face (Y + V - K_omega = {:.3g}; eigenvalues {:.3g}, {:.3g}). LMI (40) likewise holds "
      "exactly on Yhat + Vhat = m^2 K_omega (m = {} kg; residual {:.3g}; eigenvalues {:.3g}, "
      "{:.3g}). Every K_omega > 0 is admissible, and on the face so is every K_a = Y/V > 0 "
      "(W = 1/V = (1 + K_a)/K_omega, resp. K_abar = Yhat/Vhat with W = (1 + K_abar)/(m^2 "
      "K_omega)): the LMIs do not pin the AWC gain. The value Y = V, i.e. K_a = {:.6g}, "
      "K_abar = {:.6g}, comes from the symmetry of the problem in Y and V (an interior-point "
      "solver stays on the symmetric line), and K_omega = {:.6g} resp. {:.6g} is where the "
      "solver stopped or what was fixed. The certificate is non-strict: the LMIs give no decay "
      "margin (no eps > 0 with Vdot <= -eps |eta|^2 while saturated); Vdot < 0 then rests on the "
      "strict sector inequality (16)/(34) alone. (21) does not depend on I_i, so it is solved "
      "once for the three axes.",
      a.face_residual, a.eigenvalues(0), a.eigenvalues(1), mass_kg, t.face_residual,
      t.eigenvalues(0), t.eigenvalues(1), a.K_a, t.K_a, a.K_omega, t.K_omega);
}

}  // namespace

GainDesignReport design_gains(const GainDesignRequest& request, const SdpBackend& backend) {
  request.validate();
  GainDesignReport rep;
  rep.attitude = extract(backend.solve(lmi21_attitude(request.attitude)), "Y", "V", false,
                         request.mass_kg);
  rep.thrust = extract(backend.solve(lmi40_thrust(request.mass_kg, request.thrust)), "Yhat",
                       "Vhat", true, request.mass_kg);
  for (std::size_t i = 0; i < 3; ++i) {
    rep.K_omega_i[i] = rep.attitude.K_omega;
    rep.K_a_i[i] = rep.attitude.K_a;
  }
  rep.K_omega_z = rep.thrust.K_omega;
  rep.K_abar = rep.thrust.K_a;
  rep.W_attitude = rep.attitude.W;
  rep.W_thrust = rep.thrust.W;
  rep.structure = structure_statement(rep.attitude, rep.thrust, request.mass_kg);

  const auto ok = [](const LmiDesign& d) { return d.result.found_point() && d.V > 0.0; };
  if (ok(rep.attitude) && ok(rep.thrust)) {
    rep.status = GainDesignReport::Status::Designed;
    rep.message = fmt::format(
        "Designed: K_omega_i = {:.6g}, K_a_i = {:.6g} (W = {:.6g}; LMI (21) {}), K_omega = {:.6g}, "
        "K_abar = {:.6g} (W = {:.6g}; LMI (40) {}).",
        rep.attitude.K_omega, rep.attitude.K_a, rep.W_attitude,
        to_string(rep.attitude.result.status), rep.thrust.K_omega, rep.thrust.K_a, rep.W_thrust,
        to_string(rep.thrust.result.status));
  } else {
    rep.status = GainDesignReport::Status::Failed;
    rep.message = "Failed.";
    if (!ok(rep.attitude)) rep.message += " LMI (21): " + rep.attitude.result.message;
    if (!ok(rep.thrust)) rep.message += " LMI (40): " + rep.thrust.result.message;
  }
  return rep;
}

GainDesignReport design_gains(const GainDesignRequest& request) {
  request.validate();
  return design_gains(request, SdpaBackend{request.sdpa});
}

// ---------------------------------------------------------------------------------------------
// Margin check

namespace {

/// min t s.t. LMI <= t I (the design LMI with margin 0 and the same bounds), t in [-10, 10].
LmiResult best_margin(LmiProblem p, const SdpBackend& backend) {
  const VarId t = p.add_variable("t", -10.0, 10.0);
  p.add_term(LmiId{0}, t, -Eigen::MatrixXd::Identity(2, 2));
  p.set_objective(t, 1.0);
  for (std::size_t i = 0; i + 1 < p.variable_count(); ++i) p.set_objective(VarId{i}, 0.0);
  return backend.solve(p);
}

}  // namespace

MarginCheck check_margin_infeasible(const GainDesignRequest& request, double eps,
                                    const SdpBackend& backend) {
  request.validate();
  require_at_least("margin eps", eps, 1e-4);
  MarginCheck mc;
  mc.margin = eps;
  PaperLmiOptions a = request.attitude;
  PaperLmiOptions t = request.thrust;
  a.margin = eps;
  t.margin = eps;
  mc.attitude = backend.solve(lmi21_attitude(a));
  mc.thrust = backend.solve(lmi40_thrust(request.mass_kg, t));

  a.margin = 0.0;
  t.margin = 0.0;
  mc.best_margin_attitude_result = best_margin(lmi21_attitude(a), backend);
  mc.best_margin_thrust_result = best_margin(lmi40_thrust(request.mass_kg, t), backend);
  mc.best_margin_attitude = -mc.best_margin_attitude_result.value("t");
  mc.best_margin_thrust = -mc.best_margin_thrust_result.value("t");

  using S = LmiResult::Status;
  if (mc.attitude.status == S::Infeasible && mc.thrust.status == S::Infeasible) {
    mc.status = MarginCheck::Status::ConfirmedInfeasible;
  } else if (mc.attitude.found_point() || mc.thrust.found_point()) {
    mc.status = MarginCheck::Status::UnexpectedlyFeasible;
  } else {
    mc.status = MarginCheck::Status::Inconclusive;
  }
  mc.message = fmt::format(
      "{}: with LMI <= -{} I, (21) is {} (solver phase {}) and (40) is {} (solver phase {}). "
      "Best achievable margin over the same bounds: {:.3g} for (21), {:.3g} for (40) "
      "(analytically 0: det <= 0 everywhere, so one eigenvalue is always >= 0).",
      to_string(mc.status), format_value(eps), to_string(mc.attitude.status),
      mc.attitude.solver_phase, to_string(mc.thrust.status), mc.thrust.solver_phase,
      mc.best_margin_attitude, mc.best_margin_thrust);
  return mc;
}

MarginCheck check_margin_infeasible(const GainDesignRequest& request, double eps) {
  request.validate();
  return check_margin_infeasible(request, eps, SdpaBackend{request.sdpa});
}

const char* to_string(GainDesignReport::Status s) {
  switch (s) {
    case GainDesignReport::Status::Designed: return "Designed";
    case GainDesignReport::Status::Failed: return "Failed";
  }
  return "?";
}

const char* to_string(MarginCheck::Status s) {
  switch (s) {
    case MarginCheck::Status::ConfirmedInfeasible: return "ConfirmedInfeasible";
    case MarginCheck::Status::UnexpectedlyFeasible: return "UnexpectedlyFeasible";
    case MarginCheck::Status::Inconclusive: return "Inconclusive";
  }
  return "?";
}

}  // namespace awquad::design
