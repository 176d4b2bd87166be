#include "awquad/design/lmi.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "awquad/math/assert.hpp"
#include "awquad/math/error.hpp"

namespace awquad::design {

namespace {

void require_symmetric_finite(const std::string& what, const Eigen::MatrixXd& m) {
  if (m.rows() == 0 || m.rows() != m.cols())
    throw InputError(fmt::format("{}: expected a non-empty square matrix, got {}x{}", what,
                                 m.rows(), m.cols()));
  if (!m.allFinite()) throw InputError(fmt::format("{}: matrix has non-finite entries", what));
  const double scale = 1.0 + m.cwiseAbs().maxCoeff();
  const double asym = (m - m.transpose()).cwiseAbs().maxCoeff();
  if (asym > 1e-12 * scale)
    throw InputError(fmt::format("{}: matrix is not symmetric (max |M - M^T| = {})", what,
                                 format_value(asym)));
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// LmiProblem

VarId LmiProblem::add_variable(const std::string& name, std::optional<double> lower,
                               std::optional<double> upper) {
  if (name.empty()) throw InputError("LMI variable: expected a non-empty name");
  if (find_variable(name))
    throw InputError(fmt::format("LMI variable '{}': a variable of that name already exists", name));
  if (lower) require_finite(fmt::format("LMI variable '{}' lower bound", name), *lower);
  if (upper) require_finite(fmt::format("LMI variable '{}' upper bound", name), *upper);
  if (lower && upper && *lower > *upper)
    throw InputError(fmt::format("LMI variable '{}': lower bound {} above upper bound {}", name,
                                 format_value(*lower), format_value(*upper)));
  variables_.push_back(LmiVariable{name, lower, upper, std::nullopt});
  objective_.push_back(0.0);
  return VarId{variables_.size() - 1};
}

void LmiProblem::fix_variable(VarId v, double value) {
  const LmiVariable& var = variable(v);
  require_finite(fmt::format("LMI variable '{}' fixed value", var.name), value);
  variables_[v.index].fixed = value;
}

LmiId LmiProblem::add_lmi(const std::string& name, const Eigen::MatrixXd& constant,
                          double margin) {
  if (name.empty()) throw InputError("LMI: expected a non-empty name");
  for (const auto& l : lmis_)
    if (l.name == name)
      throw InputError(fmt::format("LMI '{}': an LMI of that name already exists", name));
  require_symmetric_finite(fmt::format("LMI '{}' constant term", name), constant);
  require_at_least(fmt::format("LMI '{}' margin", name), margin, 0.0);
  lmis_.push_back(LmiConstraint{name, constant, {}, margin});
  return LmiId{lmis_.size() - 1};
}

void LmiProblem::add_term(LmiId l, VarId v, const Eigen::MatrixXd& coefficient) {
  const LmiConstraint& c = lmi(l);
  const LmiVariable& var = variable(v);
  const std::string what = fmt::format("LMI '{}' coefficient of '{}'", c.name, var.name);
  require_symmetric_finite(what, coefficient);
  if (coefficient.rows() != c.constant.rows())
    throw InputError(fmt::format("{}: expected a {}x{} matrix, got {}x{}", what,
                                 c.constant.rows(), c.constant.rows(), coefficient.rows(),
                                 coefficient.cols()));
  lmis_[l.index].terms.push_back(LmiTerm{v, coefficient});
}

void LmiProblem::set_objective(VarId v, double coefficient) {
  const LmiVariable& var = variable(v);
  require_finite(fmt::format("objective coefficient of '{}'", var.name), coefficient);
  objective_[v.index] = coefficient;
}

const LmiVariable& LmiProblem::variable(VarId v) const {
  if (v.index >= variables_.size())
    throw InputError(fmt::format("LMI variable #{}: no such variable (problem has {})", v.index,
                                 variables_.size()));
  return variables_[v.index];
}

const LmiConstraint& LmiProblem::lmi(LmiId l) const {
  if (l.index >= lmis_.size())
    throw InputError(
        fmt::format("LMI #{}: no such LMI (problem has {})", l.index, lmis_.size()));
  return lmis_[l.index];
}

std::optional<VarId> LmiProblem::find_variable(const std::string& name) const {
  for (std::size_t i = 0; i < variables_.size(); ++i)
    if (variables_[i].name == name) return VarId{i};
  return std::nullopt;
}

bool LmiProblem::has_objective() const {
  for (std::size_t i = 0; i < variables_.size(); ++i)
    if (!variables_[i].fixed && objective_[i] != 0.0) return true;
  return false;
}

Eigen::MatrixXd LmiProblem::evaluate(LmiId l, const Eigen::VectorXd& x) const {
  const LmiConstraint& c = lmi(l);
  AWQUAD_ASSERT(static_cast<std::size_t>(x.size()) == variables_.size(),
                "LmiProblem::evaluate: x has the wrong size");
  Eigen::MatrixXd f = c.constant;
  for (const auto& t : c.terms) {
    const LmiVariable& var = variables_[t.variable.index];
    const double xi = var.fixed ? *var.fixed : x(static_cast<Eigen::Index>(t.variable.index));
    f += xi * t.coefficient;
  }
  return f;
}

double LmiProblem::objective_value(const Eigen::VectorXd& x) const {
  AWQUAD_ASSERT(static_cast<std::size_t>(x.size()) == variables_.size(),
                "LmiProblem::objective_value: x has the wrong size");
  double v = 0.0;
  for (std::size_t i = 0; i < variables_.size(); ++i) {
    const double xi = variables_[i].fixed ? *variables_[i].fixed
                                          : x(static_cast<Eigen::Index>(i));
    v += objective_[i] * xi;
  }
  return v;
}

// ---------------------------------------------------------------------------------------------
// Tolerances, options, names

void LmiTolerances::validate() const {
  require_greater("LmiTolerances.strict", strict, 0.0);
  require_greater("LmiTolerances.feasible", feasible, 0.0);
  require_at_least("LmiTolerances.infeasible", infeasible, feasible);
}

void SdpaOptions::validate() const {
  if (max_iterations < 1)
    throw InputError(fmt::format("SdpaOptions.max_iterations = {}: expected >= 1", max_iterations));
  require_greater("SdpaOptions.epsilon_star", epsilon_star, 0.0);
  require_greater("SdpaOptions.epsilon_dash", epsilon_dash, 0.0);
  require_greater("SdpaOptions.lambda_star", lambda_star, 0.0);
  require_finite("SdpaOptions.lower_bound", lower_bound);
  require_greater("SdpaOptions.upper_bound", upper_bound, lower_bound);
  tolerances.validate();
}

const char* to_string(LmiResult::Status s) {
  switch (s) {
    case LmiResult::Status::Feasible: return "Feasible";
    case LmiResult::Status::MarginallyFeasible: return "MarginallyFeasible";
    case LmiResult::Status::Infeasible: return "Infeasible";
    case LmiResult::Status::SolverFailure: return "SolverFailure";
  }
  return "?";
}

const char* to_string(SolverClaim c) {
  switch (c) {
    case SolverClaim::Optimal: return "Optimal";
    case SolverClaim::Feasible: return "Feasible";
    case SolverClaim::PrimalInfeasible: return "PrimalInfeasible";
    case SolverClaim::PrimalUnbounded: return "PrimalUnbounded";
    case SolverClaim::Unknown: return "Unknown";
    case SolverClaim::NotRun: return "NotRun";
  }
  return "?";
}

double LmiResult::value(const std::string& name) const {
  const auto it = values.find(name);
  if (it == values.end())
    throw InputError(fmt::format("LmiResult: no variable named '{}'", name));
  return it->second;
}

const LmiEvaluation& LmiResult::lmi(const std::string& name) const {
  for (const auto& e : lmis)
    if (e.name == name) return e;
  throw InputError(fmt::format("LmiResult: no LMI named '{}'", name));
}

// ---------------------------------------------------------------------------------------------
// Independent check and classification

LmiResult assess_solution(const LmiProblem& problem, const SolverOutput& out,
                          const LmiTolerances& tol) {
  tol.validate();
  const std::size_t n = problem.variable_count();
  AWQUAD_ASSERT(static_cast<std::size_t>(out.x.size()) == n,
                "assess_solution: solver output has the wrong number of variables");

  LmiResult r;
  r.x = out.x;
  for (std::size_t i = 0; i < n; ++i) {
    const LmiVariable& v = problem.variables()[i];
    if (v.fixed) r.x(static_cast<Eigen::Index>(i)) = *v.fixed;
    r.values[v.name] = r.x(static_cast<Eigen::Index>(i));
  }

  bool any = false;
  bool eigen_failed = false;  // an F_j(x) without eigenvalues (non-finite entries)
  double worst = 0.0;
  auto account = [&](double g) {
    worst = any ? std::max(worst, g) : g;
    any = true;
  };

  for (std::size_t j = 0; j < problem.lmi_count(); ++j) {
    const LmiConstraint& c = problem.lmis()[j];
    const Eigen::MatrixXd f = problem.evaluate(LmiId{j}, r.x);
    LmiEvaluation e;
    e.name = c.name;
    e.margin = c.margin;
    // A non-finite point (a solver that diverged) gives a non-finite F, whose eigenvalues are
    // undefined (Eigen's iteration does not converge): the point is classified below from
    // x_finite, not from eigenvalues.
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es;
    if (f.allFinite()) es.compute(f, Eigen::EigenvaluesOnly);
    if (f.allFinite() && es.info() == Eigen::Success) {
      e.eigenvalues = es.eigenvalues();
      e.max_eigenvalue = e.eigenvalues.maxCoeff();
      account(e.violation());
    } else {
      e.eigenvalues = Eigen::VectorXd::Constant(f.rows(), std::numeric_limits<double>::quiet_NaN());
      e.max_eigenvalue = std::numeric_limits<double>::quiet_NaN();
      eigen_failed = true;
    }
    r.lmis.push_back(std::move(e));
  }

  r.bound_violation = 0.0;
  r.has_bounds = false;
  for (std::size_t i = 0; i < n; ++i) {
    const LmiVariable& v = problem.variables()[i];
    const double xi = r.x(static_cast<Eigen::Index>(i));
    if (v.lower) {
      const double g = *v.lower - xi;
      r.bound_violation = r.has_bounds ? std::max(r.bound_violation, g) : g;
      r.has_bounds = true;
      account(g);
    }
    if (v.upper) {
      const double g = xi - *v.upper;
      r.bound_violation = r.has_bounds ? std::max(r.bound_violation, g) : g;
      r.has_bounds = true;
      account(g);
    }
  }
  r.worst_violation = worst;
  r.objective = problem.objective_value(r.x);

  r.claim = out.claim;
  r.solver_phase = out.phase;
  r.iterations = out.iterations;
  r.primal_objective = out.primal_objective;
  r.dual_objective = out.dual_objective;
  r.primal_error = out.primal_error;
  r.dual_error = out.dual_error;

  const bool x_finite = r.x.allFinite() && !eigen_failed;
  const bool claims_point = out.claim == SolverClaim::Optimal ||
                            out.claim == SolverClaim::Feasible;
  std::string why;
  if (!x_finite) {
    r.status = out.claim == SolverClaim::PrimalInfeasible ? LmiResult::Status::Infeasible
                                                          : LmiResult::Status::SolverFailure;
    why = "the solver returned non-finite values (or an LMI matrix with non-finite entries)";
  } else if (!any) {
    r.status = LmiResult::Status::Feasible;
    why = "the problem has no LMI and no bound";
  } else if (worst <= -tol.strict) {
    r.status = LmiResult::Status::Feasible;
    why = fmt::format("strict interior point: every LMI and bound holds with slack >= {}",
                      format_value(-worst));
  } else if (worst <= tol.feasible) {
    r.status = LmiResult::Status::MarginallyFeasible;
    why = fmt::format(
        "point on the boundary: largest (lambda_max + eps) is {} (within [-{}, +{}]), so the "
        "inequalities hold only non-strictly",
        format_value(worst), format_value(tol.strict), format_value(tol.feasible));
  } else if (out.claim == SolverClaim::NotRun) {
    r.status = LmiResult::Status::Infeasible;
    why = fmt::format("nothing was free and the given point violates the LMIs (largest "
                      "lambda_max + eps = {} > {})",
                      format_value(worst), format_value(tol.feasible));
  } else if (out.claim == SolverClaim::PrimalInfeasible) {
    r.status = LmiResult::Status::Infeasible;
    why = fmt::format("the solver reports the LMIs infeasible (largest violation at its last point "
                      "{})",
                      format_value(worst));
  } else if (worst > tol.infeasible && !claims_point) {
    r.status = LmiResult::Status::Infeasible;
    why = fmt::format("the returned point violates the LMIs clearly (largest lambda_max + eps = "
                      "{} > {}) and the solver does not claim feasibility",
                      format_value(worst), format_value(tol.infeasible));
  } else {
    r.status = LmiResult::Status::SolverFailure;
    why = fmt::format("largest violation {} at the returned point contradicts or does not settle "
                      "the solver's claim '{}'",
                      format_value(worst), to_string(out.claim));
  }

  std::string worst_lmi;
  double worst_lmi_value = 0.0;
  for (const auto& e : r.lmis)
    if (worst_lmi.empty() || e.violation() > worst_lmi_value) {
      worst_lmi = e.name;
      worst_lmi_value = e.violation();
    }
  r.message = fmt::format("{}: {}.", to_string(r.status), why);
  if (!worst_lmi.empty())
    r.message += fmt::format(" Tightest LMI '{}' (lambda_max + eps = {}).", worst_lmi,
                             format_value(worst_lmi_value));
  if (out.claim == SolverClaim::NotRun)
    r.message += " No free variable: the point was only checked.";
  else
    r.message += fmt::format(" Solver phase {} after {} iterations (claim {}), primal objective {}, "
                             "dual objective {}.",
                             out.phase, out.iterations, to_string(out.claim),
                             format_value(out.primal_objective), format_value(out.dual_objective));
  return r;
}

}  // namespace awquad::design
