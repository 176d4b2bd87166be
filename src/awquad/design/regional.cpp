#include "awquad/design/regional.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <chrono>
#include <ctime>
#include <cmath>
#include <vector>

#include "awquad/design/paper_lmis.hpp"
#include "awquad/math/error.hpp"

namespace awquad::design {

namespace {

using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;

/// Bounds of the scaled W, Y, S entries: they only keep the SDP compact (the scaled problem
/// has entries of order one; a certificate needing more is reported as infeasible here).
constexpr double kBound = 1e4;

void require_shape(const std::string& field, const Mat& m, Eigen::Index rows, Eigen::Index cols) {
  if (m.rows() != rows || m.cols() != cols)
    throw InputError(fmt::format("{}: expected a {}x{} matrix, got {}x{}", field, rows, cols,
                                 m.rows(), m.cols()));
  if (!m.allFinite()) throw InputError(fmt::format("{}: has non-finite entries", field));
}

void require_vector(const std::string& field, const Vec& v, Eigen::Index n) {
  if (v.size() != n)
    throw InputError(fmt::format("{}: expected {} entries, got {}", field, n, v.size()));
  if (!v.allFinite()) throw InputError(fmt::format("{}: has non-finite entries", field));
}

/// The request in scaled coordinates x~ = D^-1 x, psi~ = psi / u0.
struct Scaled {
  Mat A, B0, R, K, W0;
  Vec D, u0;
  int n = 0, m = 0, r = 0;
};

Scaled scale(const RegionalAwRequest& q) {
  Scaled s;
  s.n = static_cast<int>(q.A.rows());
  s.m = static_cast<int>(q.K.rows());
  s.r = q.synthesise ? static_cast<int>(q.R.cols()) : 0;
  s.D = q.state_scale.size() ? q.state_scale : Vec(Vec::Ones(s.n));
  s.u0 = q.u_upper.cwiseMin(-q.u_lower);
  const Mat Di = s.D.cwiseInverse().asDiagonal();
  s.A = Di * q.A * s.D.asDiagonal();
  s.B0 = Di * q.B_psi * s.u0.asDiagonal();
  s.R = s.r ? Mat(Di * q.R) : Mat::Zero(s.n, 0);
  s.K = s.u0.cwiseInverse().asDiagonal() * q.K * s.D.asDiagonal();
  s.W0 = q.shape.size() ? q.shape : Mat(Mat::Identity(s.n, s.n));
  return s;
}

/// Values of the matrix variables.
struct Vals {
  Mat W, Y, X;
  Vec S;
  double eta = 0.0;
};

/// Variable layout in the LmiProblem.
struct Layout {
  std::vector<std::pair<int, int>> w;  // (i, j), i <= j
  std::vector<std::pair<int, int>> y;  // (i, j) of Y (m x n), empty when global
  std::vector<std::pair<int, int>> x;  // (i, j) of X (r x m)
  int s0 = 0, eta = 0, count = 0;
};

Layout layout(const Scaled& s, bool global) {
  Layout L;
  for (int i = 0; i < s.n; ++i)
    for (int j = i; j < s.n; ++j) L.w.emplace_back(i, j);
  if (!global)
    for (int i = 0; i < s.m; ++i)
      for (int j = 0; j < s.n; ++j) L.y.emplace_back(i, j);
  for (int i = 0; i < s.r; ++i)
    for (int j = 0; j < s.m; ++j) L.x.emplace_back(i, j);
  L.s0 = static_cast<int>(L.w.size() + L.y.size() + L.x.size());
  L.eta = L.s0 + s.m;
  L.count = L.eta + 1;
  return L;
}

Vals decode(const Scaled& s, const Layout& L, const Vec& x, bool global) {
  Vals v;
  v.W = Mat::Zero(s.n, s.n);
  std::size_t k = 0;
  for (const auto& [i, j] : L.w) v.W(i, j) = v.W(j, i) = x[static_cast<Eigen::Index>(k++)];
  v.Y = Mat::Zero(s.m, s.n);
  for (const auto& [i, j] : L.y) v.Y(i, j) = x[static_cast<Eigen::Index>(k++)];
  if (global) v.Y = s.K * v.W;  // G = K
  v.X = Mat::Zero(s.r, s.m);
  for (const auto& [i, j] : L.x) v.X(i, j) = x[static_cast<Eigen::Index>(k++)];
  v.S = x.segment(L.s0, s.m);
  v.eta = x[L.eta];
  return v;
}

/// The LMIs as F(v) <= -eps I; with_constant false gives the linear part only.
std::vector<Mat> build(const RegionalAwRequest& q, const Scaled& s, const Vals& v,
                       bool with_constant) {
  std::vector<Mat> out;
  const Mat S = v.S.asDiagonal();
  const Mat BS = s.B0 * S + s.R * v.X;  // (B_psi + R E) S
  if (q.domain == TimeDomain::Discrete) {
    const int N = 2 * s.n + s.m;
    Mat F = Mat::Zero(N, N);
    F.block(0, 0, s.n, s.n) = v.W;
    F.block(s.n, 0, s.m, s.n) = -v.Y;
    F.block(0, s.n, s.n, s.m) = -v.Y.transpose();
    F.block(s.n, s.n, s.m, s.m) = 2.0 * S;
    F.block(s.n + s.m, 0, s.n, s.n) = s.A * v.W;
    F.block(0, s.n + s.m, s.n, s.n) = (s.A * v.W).transpose();
    F.block(s.n + s.m, s.n, s.n, s.m) = BS;
    F.block(s.n, s.n + s.m, s.m, s.n) = BS.transpose();
    F.block(s.n + s.m, s.n + s.m, s.n, s.n) = v.W;
    out.push_back(-F);
  } else {
    const int N = s.n + s.m;
    Mat F = Mat::Zero(N, N);
    F.block(0, 0, s.n, s.n) = s.A * v.W + v.W * s.A.transpose();
    const Mat off = BS + v.Y.transpose();
    F.block(0, s.n, s.n, s.m) = off;
    F.block(s.n, 0, s.m, s.n) = off.transpose();
    F.block(s.n, s.n, s.m, s.m) = -2.0 * S;
    out.push_back(F);
  }
  if (!q.global)
    for (int i = 0; i < s.m; ++i) {
      Mat F = Mat::Zero(s.n + 1, s.n + 1);
      F.block(0, 0, s.n, s.n) = v.W;
      const Vec c = v.W * s.K.row(i).transpose() - v.Y.row(i).transpose();
      F.block(0, s.n, s.n, 1) = c;
      F.block(s.n, 0, 1, s.n) = c.transpose();
      F(s.n, s.n) = with_constant ? 1.0 : 0.0;  // u0~ = 1
      out.push_back(-F);
    }
  out.push_back(v.eta * s.W0 - v.W);
  return out;
}

Mat inv_spd(const Mat& m) { return m.llt().solve(Mat::Identity(m.rows(), m.cols())); }

double max_sym_eigenvalue(const Mat& m) {
  return Eigen::SelfAdjointEigenSolver<Mat>(0.5 * (m + m.transpose()), Eigen::EigenvaluesOnly)
      .eigenvalues()
      .maxCoeff();
}
double min_sym_eigenvalue(const Mat& m) {
  return Eigen::SelfAdjointEigenSolver<Mat>(0.5 * (m + m.transpose()), Eigen::EigenvaluesOnly)
      .eigenvalues()
      .minCoeff();
}

double loop_stability(const Mat& A, TimeDomain d) {
  const Eigen::VectorXcd ev = A.eigenvalues();
  double r = d == TimeDomain::Discrete ? 0.0 : -1e300;
  for (Eigen::Index i = 0; i < ev.size(); ++i)
    r = std::max(r, d == TimeDomain::Discrete ? std::abs(ev[i]) : ev[i].real());
  return r;
}

}  // namespace

RegionalAwRequest::RegionalAwRequest() : sdpa(design_sdpa_options()) {
  sdpa.lower_bound = -1e12;
  sdpa.upper_bound = 1e12;
  sdpa.lambda_star = 1e5;
  sdpa.epsilon_star = 1e-6;
  sdpa.epsilon_dash = 1e-6;
}

void RegionalAwRequest::validate() const {
  const std::string p = "RegionalAwRequest";
  if (A.rows() == 0) throw InputError(p + ".A: expected a non-empty square matrix");
  const Eigen::Index n = A.rows();
  require_shape(p + ".A", A, n, n);
  const Eigen::Index m = K.rows();
  if (m == 0) throw InputError(p + ".K: expected at least one saturated input (a row)");
  require_shape(p + ".K", K, m, n);
  require_shape(p + ".B_psi", B_psi, n, m);
  if (synthesise) {
    if (R.cols() == 0)
      throw InputError(p +
                       ".R: a synthesis needs at least one column (where E injects); set "
                       "synthesise = false for an analysis");
    require_shape(p + ".R", R, n, R.cols());
  }
  require_vector(p + ".u_lower", u_lower, m);
  require_vector(p + ".u_upper", u_upper, m);
  for (Eigen::Index i = 0; i < m; ++i) {
    if (!(u_lower[i] < 0.0))
      throw InputError(
          fmt::format("{}.u_lower[{}] = {}: expected a value < 0 (the operating "
                      "point must lie strictly inside the box; a limit of zero "
                      "leaves no region)",
                      p, i, format_value(u_lower[i])));
    if (!(u_upper[i] > 0.0))
      throw InputError(
          fmt::format("{}.u_upper[{}] = {}: expected a value > 0 (the operating "
                      "point must lie strictly inside the box; a limit of zero "
                      "leaves no region)",
                      p, i, format_value(u_upper[i])));
  }
  if (state_scale.size()) {
    require_vector(p + ".state_scale", state_scale, n);
    if (!(state_scale.array() > 0.0).all())
      throw InputError(p + ".state_scale: expected every entry > 0");
  }
  if (state_bound.size()) {
    require_vector(p + ".state_bound", state_bound, n);
    if (!(state_bound.array() > 0.0).all())
      throw InputError(p + ".state_bound: expected every entry > 0");
  }
  if (shape.size()) {
    require_shape(p + ".shape", shape, n, n);
    if ((shape - shape.transpose()).cwiseAbs().maxCoeff() > 1e-12 * (1 + shape.norm()) ||
        min_sym_eigenvalue(shape) <= 0.0)
      throw InputError(p + ".shape: expected a symmetric positive definite matrix");
  }
  require_in_range(p + ".margin", margin, 0.0, 1.0);
  require_in_range(p + ".eta_max", eta_max, 1e-6, 1e12);
  require_in_range(p + ".gain_bound", gain_bound, 1e-6, 1e12);
  require_in_range(p + ".backoff", backoff, 0.0, 0.5);
  sdpa.validate();
}

const char* to_string(RegionalAwResult::Status s) {
  switch (s) {
    case RegionalAwResult::Status::Designed:
      return "Designed";
    case RegionalAwResult::Status::Infeasible:
      return "Infeasible";
    case RegionalAwResult::Status::SolverFailure:
      return "SolverFailure";
    case RegionalAwResult::Status::InvalidInput:
      return "InvalidInput";
  }
  return "?";
}

LmiProblem regional_aw_lmi(const RegionalAwRequest& q, std::optional<double> fixed_eta) {
  q.validate();
  const Scaled s = scale(q);
  const Layout L = layout(s, q.global);
  LmiProblem p;
  std::vector<VarId> ids;
  for (const auto& [i, j] : L.w)
    ids.push_back(
        i == j ? p.add_variable(fmt::format("W[{},{}]", i, j), 0.0,
                                q.state_bound.size()
                                    ? std::min(kBound, std::pow(q.state_bound[i] / s.D[i], 2))
                                    : kBound)
               : p.add_variable(fmt::format("W[{},{}]", i, j), -kBound, kBound));
  for (const auto& [i, j] : L.y)
    ids.push_back(p.add_variable(fmt::format("Y[{},{}]", i, j), -kBound, kBound));
  for (const auto& [i, j] : L.x)
    ids.push_back(p.add_variable(fmt::format("X[{},{}]", i, j), -q.gain_bound, q.gain_bound));
  for (int i = 0; i < s.m; ++i)
    ids.push_back(p.add_variable(fmt::format("S[{}]", i), 1e-6, kBound));
  ids.push_back(p.add_variable("eta", 0.0, q.eta_max));
  if (fixed_eta)
    p.fix_variable(ids.back(), *fixed_eta);
  else
    p.set_objective(ids.back(), -1.0);

  const Vec zero = Vec::Zero(L.count);
  const std::vector<Mat> constants = build(q, s, decode(s, L, zero, q.global), true);
  std::vector<LmiId> lmis;
  std::vector<std::string> names{"decrease"};
  if (!q.global)
    for (int i = 0; i < s.m; ++i) names.push_back(fmt::format("inclusion[{}]", i));
  names.push_back("shape");
  for (std::size_t j = 0; j < constants.size(); ++j)
    lmis.push_back(p.add_lmi(names[j], constants[j], j == 0 ? q.margin : 0.0));
  for (int k = 0; k < L.count; ++k) {
    Vec e = zero;
    e[k] = 1.0;
    const std::vector<Mat> coeff = build(q, s, decode(s, L, e, q.global), false);
    for (std::size_t j = 0; j < coeff.size(); ++j)
      if (!coeff[j].isZero(0.0)) p.add_term(lmis[j], ids[static_cast<std::size_t>(k)], coeff[j]);
  }
  return p;
}

RegionCheck check_region_certificate(const RegionalAwRequest& q, const Mat& P, const Mat& E,
                                     const Mat& G, const Vec& T, double eta) {
  const Scaled s = scale(q);
  RegionCheck c;
  const Mat Bpsi = q.synthesise && E.size() ? Mat(q.B_psi + q.R * E) : q.B_psi;
  const Mat Tm = T.asDiagonal();
  const int n = s.n, m = s.m;
  Mat M(n + m, n + m);
  if (q.domain == TimeDomain::Discrete) {
    Mat AB(n, n + m);
    AB << q.A, Bpsi;
    M = AB.transpose() * P * AB;
    M.topLeftCorner(n, n) -= P;
    M.topRightCorner(n, m) += G.transpose() * Tm;
    M.bottomLeftCorner(m, n) += Tm * G;
    M.bottomRightCorner(m, m) -= 2.0 * Tm;
  } else {
    M.topLeftCorner(n, n) = q.A.transpose() * P + P * q.A;
    M.topRightCorner(n, m) = P * Bpsi + G.transpose() * Tm;
    M.bottomLeftCorner(m, n) = M.topRightCorner(n, m).transpose();
    M.bottomRightCorner(m, m) = -2.0 * Tm;
  }
  Vec C(n + m);
  C << s.D, s.u0;
  c.decrease_max_eigenvalue = max_sym_eigenvalue(C.asDiagonal() * M * C.asDiagonal());
  c.P_min_eigenvalue = min_sym_eigenvalue(s.D.asDiagonal() * P * s.D.asDiagonal());
  const Mat Pinv = inv_spd(P);
  c.inclusion_worst = -1.0;
  if (!q.global)
    for (int i = 0; i < m; ++i) {
      const Mat r = q.K.row(i) - G.row(i);
      const double v = (r * Pinv * r.transpose())(0, 0) / (s.u0[i] * s.u0[i]) - 1.0;
      c.inclusion_worst = std::max(c.inclusion_worst, v);
    }
  c.state_bound_worst = -1.0;
  if (q.state_bound.size())
    for (int i = 0; i < n; ++i)
      c.state_bound_worst =
          std::max(c.state_bound_worst, std::sqrt(Pinv(i, i)) / q.state_bound[i] - 1.0);
  const Mat Wt = s.D.cwiseInverse().asDiagonal() * Pinv * s.D.cwiseInverse().asDiagonal();
  c.shape_min_eigenvalue = min_sym_eigenvalue(Wt - eta * s.W0);
  {
    const Eigen::LLT<Mat> l0(s.W0);
    const Mat Li = l0.matrixL().solve(Mat::Identity(n, n));
    c.eta_certified = std::max(0.0, min_sym_eigenvalue(Li * Wt * Li.transpose()));
  }
  const double tol = 1e-9;
  c.passed = c.P_min_eigenvalue > 0.0 && c.decrease_max_eigenvalue < 0.0 &&
             c.inclusion_worst <= tol && c.state_bound_worst <= 1e-6 &&
             c.shape_min_eigenvalue >= -tol * (1.0 + eta);
  c.message = fmt::format(
      "{}: P > 0 (min eig {}), decrease form < 0 (max eig {}), inclusion in the sector "
      "polytope (worst {} <= 0), inside the state bounds (worst {} <= 0), certified eta {} "
      "from P",
      c.passed ? "passed" : "FAILED", format_value(c.P_min_eigenvalue),
      format_value(c.decrease_max_eigenvalue), format_value(c.inclusion_worst),
      format_value(c.state_bound_worst), format_value(c.eta_certified));
  return c;
}

RegionalAwResult design_regional_aw(const RegionalAwRequest& q) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  RegionalAwResult r;
  using St = RegionalAwResult::Status;
  try {
    q.validate();
  } catch (const InputError& e) {
    r.status = St::InvalidInput;
    r.message = e.what();
    return r;
  }
  const double stab = loop_stability(q.A, q.domain);
  if (q.domain == TimeDomain::Discrete ? stab >= 1.0 : stab >= 0.0) {
    r.status = St::Infeasible;
    r.message = fmt::format(
        "the loop without saturation is not asymptotically stable ({} {}): no region of "
        "attraction around the operating point exists, whatever the anti-windup",
        q.domain == TimeDomain::Discrete ? "spectral radius" : "largest real part",
        format_value(stab));
    return r;
  }
  const std::string global_hint =
      "a global design (G = K) needs a loop that stays exponentially stable with its input cut "
      "off (a plant with integrators, like the quadrotor, is not); use the regional design";
  if (q.global && !q.synthesise) {
    const double cut = loop_stability(q.A + q.B_psi * q.K, q.domain);
    if (q.domain == TimeDomain::Discrete ? cut >= 1.0 : cut >= 0.0) {
      r.status = St::Infeasible;
      r.message =
          fmt::format("{}: with the input cut off (A + B_psi K) the {} is {}", global_hint,
                      q.domain == TimeDomain::Discrete ? "spectral radius" : "largest real part",
                      format_value(cut));
      return r;
    }
  }
  const Scaled s = scale(q);
  const Layout L = layout(s, q.global);
  const SdpaBackend backend(q.sdpa);
  using LS = LmiResult::Status;
  r.optimum = backend.solve(regional_aw_lmi(q));
  if (!r.optimum.found_point()) {
    r.status = r.optimum.status == LS::Infeasible ? St::Infeasible : St::SolverFailure;
    r.message = r.optimum.message;
    if (q.global && r.status == St::Infeasible) r.message = global_hint + ". " + r.message;
    return r;
  }
  r.eta_optimum = r.optimum.value("eta");
  // The optimum itself is a certificate when the independent check accepts it (the shape and
  // inclusion LMIs are non-strict by nature; the decrease must hold strictly). Otherwise the
  // problem is solved again at a backed-off eta for an interior point.
  auto extract = [&](const LmiResult& res) {
    const Vals v = decode(s, L, res.x, q.global);
    const Mat Pt = inv_spd(v.W);
    const Mat Di = s.D.cwiseInverse().asDiagonal();
    r.P = Di * Pt * Di;
    r.G = s.u0.asDiagonal() * (v.Y * Pt) * Di;
    r.T = (v.S.cwiseInverse().array() / (s.u0.array() * s.u0.array())).matrix();
    r.E = s.r ? Mat(v.X * v.S.cwiseInverse().asDiagonal() * s.u0.cwiseInverse().asDiagonal())
              : Mat(Mat::Zero(q.R.cols(), s.m));
    r.check = check_region_certificate(q, r.P, r.E, r.G, r.T, 0.0);
    r.eta = r.check.eta_certified;
    r.check.shape_min_eigenvalue = 0.0;
  };
  extract(r.optimum);
  const LmiResult* used = &r.optimum;
  if (!r.check.passed) {
    r.certificate = backend.solve(regional_aw_lmi(q, (1.0 - q.backoff) * r.eta_optimum));
    if (!r.certificate.found_point()) {
      r.status = St::SolverFailure;
      r.message = "the certificate stage gave no usable point: " + r.certificate.message;
      return r;
    }
    extract(r.certificate);
    used = &r.certificate;
  }
  r.radius = std::sqrt(r.eta);
  r.solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.solve_cpu_seconds = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  if (!r.check.passed) {
    r.status = q.global ? St::Infeasible : St::SolverFailure;
    r.message = (q.global ? global_hint + ". " : std::string()) +
                "The independent check rejects the solver's best point: " + r.check.message;
    return r;
  }
  r.status = St::Designed;
  r.message = fmt::format(
      "{}: eta = {} (radius {} in scaled units; SDP optimum {}), LMI check {}, "
      "independent check {}",
      q.synthesise ? "anti-windup gain designed" : "region certified (no anti-windup)",
      format_value(r.eta), format_value(r.radius), format_value(r.eta_optimum),
      to_string(used->status), r.check.message);
  return r;
}

}  // namespace awquad::design
