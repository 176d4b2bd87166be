#pragma once
/// @file Regional static anti-windup synthesis with the generalized sector condition
/// (Gomes da Silva & Tarbouriech, IEEE TAC 50(1), 2005; Tarbouriech, Garcia, Gomes da Silva &
/// Queinnec, "Stability and Stabilization of Linear Systems with Saturating Actuators",
/// Springer 2011, ch. 3 and 7). docs/design.md, "Regional anti-windup synthesis".
///
/// The loop is a linear system in feedback with the deadzone of its saturated input:
///     x+ = A x + (B_psi + R E) psi(u)   (discrete)   or   x' = ... (continuous),
///     u = K x,  psi(u) = u - clip(u, u_lower, u_upper)   (per input, u_lower < 0 < u_upper),
/// with E (R's columns x inputs) the static anti-windup gain to design (or E = 0 for an
/// analysis). The generalized sector condition psi' T (psi - G x) <= 0 holds (T diagonal > 0)
/// wherever u_lower <= (K - G) x <= u_upper (the polytope of the box, asymmetric). With W = P^-1, S
/// = T^-1, Y = G W, X = E S and u0_i = min(-u_lower_i, u_upper_i) (the centred ellipsoid sees the
/// nearer face of the asymmetric box):
///   decrease (discrete)   [[W, -Y', W A'], [-Y, 2S, S B_psi' + X' R'], [A W, B_psi S + R X, W]] >
///   0 decrease (continuous) [[A W + W A', B_psi S + R X + Y'], [*, -2S]] < 0 inclusion, each i
///   [[W, W K_i' - Y_i'], [*, u0_i^2]] >= 0   (E(P) inside the polytope) shape                 W >=
///   eta W0
/// and V = x'Px decreases along every trajectory in E(P) = {x'Px <= 1}, which is therefore a
/// region of attraction estimate containing {x' W0^-1 x <= eta} (in the scaled coordinates
/// below); maximise eta. No exponential stability of the plant is needed (only of the
/// unsaturated loop A + ... : A itself here).
///
/// Scaling: the problem is posed in x~ = D^-1 x and psi~ = psi / u0 (D = diag(state_scale)),
/// so that entries are of order one; the results are mapped back to physical units.
/// The solution is checked twice: by the LMI layer (eigenvalues of each LMI at SDPA's point)
/// and by check_region_certificate(), which rebuilds the Lyapunov decrease and the inclusion
/// from P, E, G, T in physical units (no Schur complement, no LMI variable).
#include <Eigen/Core>
#include <optional>
#include <string>

#include "awquad/design/lmi.hpp"

namespace awquad::design {

enum class TimeDomain { Discrete, Continuous };

struct RegionalAwRequest {
  Eigen::MatrixXd A;            ///< n x n, the unsaturated loop
  Eigen::MatrixXd B_psi;        ///< n x m, how the deadzone enters without anti-windup
  Eigen::MatrixXd K;            ///< m x n, u = K x
  Eigen::MatrixXd R;            ///< n x r, where the anti-windup injects (empty: no E, analysis)
  Eigen::VectorXd u_lower;      ///< m, < 0: the box of u about the operating point
  Eigen::VectorXd u_upper;      ///< m, > 0
  Eigen::VectorXd state_scale;  ///< n, > 0 (empty: ones); the shape W0 is in these units
  Eigen::MatrixXd shape;        ///< n x n SPD W0 (empty: identity, a ball in scaled units)
  /// n, > 0 (empty: none): E(P) must lie in |x_i| <= state_bound_i (W_ii <= bound_i^2), e.g.
  /// where a linearisation is valid. In physical units.
  Eigen::VectorXd state_bound;
  TimeDomain domain = TimeDomain::Discrete;
  bool synthesise = true;  ///< false: E = 0 (analysis of the loop as it is)
  /// Global design: G = K (the sector condition everywhere, no inclusion); needs a plant that
  /// stays stable with its input cut off. Infeasible for the quadrotor.
  bool global = false;
  double margin = 1e-9;     ///< eps of the decrease LMI (scaled units)
  double eta_max = 1e4;     ///< cap on eta (bounded problem when the region is unbounded)
  double gain_bound = 1e2;  ///< |X_ij| <= gain_bound (scaled units)
  double backoff = 1e-3;    ///< the certificate is re-solved at eta = (1 - backoff) eta*
  SdpaOptions sdpa;         ///< defaults: design_sdpa_options()
  /// Throws InputError naming the field: shapes, finite entries, u_lower < 0 < u_upper, scales
  /// > 0, W0 symmetric positive definite, margin, eta_max, gain_bound, backoff in range.
  void validate() const;
  RegionalAwRequest();
};

/// The independent check of a certificate, in physical units.
struct RegionCheck {
  bool passed = false;
  double P_min_eigenvalue = 0.0;  ///< of D P D (> 0)
  /// Largest eigenvalue of the decrease form (diag(D, U) congruence, so scaled): < 0.
  double decrease_max_eigenvalue = 0.0;
  /// max_i (K_i - G_i) P^-1 (K_i - G_i)' / u0_i^2 - 1: <= 0 (E(P) inside the polytope).
  double inclusion_worst = 0.0;
  /// max_i sqrt((P^-1)_ii) / state_bound_i - 1: <= 0 (-1 without state bounds).
  double state_bound_worst = -1.0;
  /// Smallest eigenvalue of W~ - eta W0 (W~ = D^-1 P^-1 D^-1) for the eta passed (>= 0).
  double shape_min_eigenvalue = 0.0;
  /// The largest eta with {x~' W0^-1 x~ <= eta} inside E(P): lambda_min(W0^-1/2 W~ W0^-1/2).
  double eta_certified = 0.0;
  std::string message;
};

struct RegionalAwResult {
  enum class Status {
    Designed,       ///< a certificate that passed both checks
    Infeasible,     ///< no certificate of this form (message says why)
    SolverFailure,  ///< SDPA gave no usable point
    InvalidInput,   ///< the request failed validate() (message names the field)
  };
  Status status = Status::SolverFailure;
  Eigen::MatrixXd P;  ///< n x n: the region E(P) = {x'Px <= 1} (physical units)
  Eigen::MatrixXd E;  ///< r x m: anti-windup gain (zeros for an analysis)
  Eigen::MatrixXd G;  ///< m x n: the sector condition's G
  Eigen::VectorXd T;  ///< m: the sector condition's diagonal multiplier
  double eta =
      0.0;  ///< certified (from P, RegionCheck::eta_certified): E(P) contains {x~' W0^-1 x~ <= eta}
  double eta_optimum = 0.0;  ///< the SDP's optimum
  double radius = 0.0;       ///< sqrt(eta): the radius of the scaled ball inside E(P) (W0 = I)
  LmiResult optimum;         ///< stage 1: maximise eta (the certificate when it passes the check)
  /// stage 2, only when the optimum fails the independent check: feasibility at eta =
  /// (1 - backoff) eta_optimum (status SolverFailure with no message when not run)
  LmiResult certificate;
  RegionCheck check;
  double solve_seconds = 0.0;      ///< wall time of design_regional_aw() [s]
  double solve_cpu_seconds = 0.0;  ///< process CPU time over the same call [s]
  std::string message;
};

const char* to_string(RegionalAwResult::Status s);

/// Builds the LMI problem (scaled) for a given eta (fixed) or with eta free (maximised).
LmiProblem regional_aw_lmi(const RegionalAwRequest& request,
                           std::optional<double> fixed_eta = std::nullopt);

/// Solves the synthesis (or analysis) and checks it. Never throws for bad input: returns
/// InvalidInput with the message.
RegionalAwResult design_regional_aw(const RegionalAwRequest& request);

/// The independent check of (P, E, G, T, eta) against the request (physical units).
RegionCheck check_region_certificate(const RegionalAwRequest& request, const Eigen::MatrixXd& P,
                                     const Eigen::MatrixXd& E, const Eigen::MatrixXd& G,
                                     const Eigen::VectorXd& T, double eta);

}  // namespace awquad::design
