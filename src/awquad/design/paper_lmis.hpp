#pragma once
/// @file The paper's gain-design LMIs: (19)-(21) for the attitude loop, (38)-(40) for the
/// z-velocity (thrust) loop, their solution through the LMI layer, and the structure of their
/// feasible sets (paper_notes §5, docs/design.md).
///
/// Facts used throughout (derived in docs/design.md):
///   - det of (21) = -(Y + V - K_omega)^2 / 4 <= 0, so (21) holds exactly on the face
///     Y + V = K_omega (K_omega >= 0) and nowhere strictly;
///   - det of (40) = -((Yhat + Vhat)/m - m K_omega)^2 / 4, so (40) holds exactly on the face
///     Yhat + Vhat = m^2 K_omega;
///   - on the face any K_a = Y/V > 0 is admissible (W = 1/V = (1 + K_a)/K_omega resp.
///     (1 + K_abar)/(m^2 K_omega)); the LMI does not pin K_a.
#include "awquad/design/conditions.hpp"
#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>

#include "awquad/design/lmi.hpp"

namespace awquad::design {

// ---------------------------------------------------------------------------------------------
// The matrices, one function per equation.

/// Upsilon_i of eq. (19): [[-K_omega, -(K_a + 1 + K_omega W)/2], [*, -(K_a + 1) W]].
Eigen::Matrix2d upsilon_eq19(double K_omega, double K_a, double W);
/// The matrix of eq. (20): diag(1, 1/W) Upsilon_i diag(1, 1/W), requires W != 0.
Eigen::Matrix2d lmi_eq20(double K_omega, double K_a, double W);
/// The matrix of LMI (21): [[-K_omega, -(Y + V + K_omega)/2], [*, -(Y + V)]], V = 1/W, Y = K_a/W.
Eigen::Matrix2d lmi21_matrix(double K_omega, double Y, double V);

/// Pi of eq. (38): [[-K_omega, ((1 + K_abar)/m + m K_omega W)/2], [*, -(1 + K_abar) W]].
Eigen::Matrix2d pi_eq38(double mass_kg, double K_omega, double K_abar, double W);
/// The matrix of eq. (39): diag(1, 1/W) Pi diag(1, 1/W), requires W != 0.
Eigen::Matrix2d lmi_eq39(double mass_kg, double K_omega, double K_abar, double W);
/// The matrix of LMI (40): [[-K_omega, ((Vhat + Yhat)/m + m K_omega)/2], [*, -(Vhat + Yhat)]].
Eigen::Matrix2d lmi40_matrix(double mass_kg, double K_omega, double Yhat, double Vhat);

/// det of (21) in closed form, -(Y + V - K_omega)^2 / 4 (paper_notes §5).
double lmi21_determinant(double K_omega, double Y, double V);
/// det of (40) in closed form, -((Yhat + Vhat)/m - m K_omega)^2 / 4.
double lmi40_determinant(double mass_kg, double K_omega, double Yhat, double Vhat);
/// Distance from the face of (21): Y + V - K_omega.
double face21_residual(double K_omega, double Y, double V);
/// Distance from the face of (40): Yhat + Vhat - m^2 K_omega.
double face40_residual(double mass_kg, double K_omega, double Yhat, double Vhat);

// ---------------------------------------------------------------------------------------------
// The design problems.

/// Optional bounds of one design variable.
struct VariableBounds {
  std::optional<double> lower = kDesignVariableLower;
  std::optional<double> upper = kDesignVariableUpper;
};

/// What the design SDP minimises. The LMIs only say "on the face"; the objective (or, for
/// Feasibility, where the interior-point solver stops) picks K_omega.
enum class DesignObjective {
  Feasibility,     ///< c = 0: K_omega is wherever the solver stops
  MinimiseKomega,  ///< minimise K_omega (drives every variable to its lower bound)
  MaximiseKomega,  ///< maximise K_omega (drives it to its upper bound or to the bounds on Y, V)
};

/// Largest margin eps accepted (the LMIs' entries are of order one; any eps > 0 is infeasible).
inline constexpr double kMaxDesignMargin = 100.0;

/// Options of lmi21_attitude() / lmi40_thrust().
struct PaperLmiOptions {
  /// Fix K_omega (e.g. the paper's 0.9605 for (21), 0.9019 for (40)) or leave it free.
  std::optional<double> fixed_K_omega;
  VariableBounds K_omega;  ///< bounds of K_omega when it is free (also checked when fixed)
  VariableBounds Y;        ///< bounds of Y (21) resp. Yhat (40)
  VariableBounds V;        ///< bounds of V (21) resp. Vhat (40)
  double margin = 0.0;     ///< eps >= 0: LMI <= -eps I (any eps > 0 is infeasible)
  DesignObjective objective = DesignObjective::Feasibility;
  /// Throws InputError on non-finite or inverted bounds, a margin outside [0, kMaxDesignMargin],
  /// a non-positive fixed K_omega or one outside the K_omega bounds.
  void validate(const std::string& prefix) const;
};

/// LMI (21) as an LmiProblem in the variables "K_omega", "Y", "V"; the LMI is named "eq21".
LmiProblem lmi21_attitude(const PaperLmiOptions& options = {});
/// LMI (40) as an LmiProblem in the variables "K_omega", "Yhat", "Vhat"; the LMI is "eq40".
LmiProblem lmi40_thrust(double mass_kg, const PaperLmiOptions& options = {});

/// SDPA settings for the design LMIs: tighter than SDPA's defaults (epsilonStar = epsilonDash =
/// 1e-10, lambdaStar = 10). On a face without interior the distance to the face goes like the
/// square root of SDPA's feasibility error, so the defaults (1e-7, 100) leave |Y + V - K_omega| up
/// to ~5e-4 when K_omega is fixed; these settings bring it below ~1e-8 (docs/design.md).
SdpaOptions design_sdpa_options();

/// Input of design_gains().
struct GainDesignRequest {
  double mass_kg = 1.01;      ///< m of eq. (40) [kg]; the paper's vehicle by default
  PaperLmiOptions attitude;   ///< options of (21)
  PaperLmiOptions thrust;     ///< options of (40)
  /// Settings of the SdpaBackend used by the overloads that take no backend.
  SdpaOptions sdpa = design_sdpa_options();
  void validate() const;
};

/// One solved design LMI, (21) or (40).
struct LmiDesign {
  LmiResult result;          ///< the checked solver result
  double K_omega = 0.0;      ///< K_omega_i (21) resp. K_omega of the z loop (40)
  double Y = 0.0;            ///< Y (21) resp. Yhat (40)
  double V = 0.0;            ///< V (21) resp. Vhat (40)
  double K_a = 0.0;          ///< Y/V: K_a_i (21) resp. K_abar (40)
  double W = 0.0;            ///< 1/V, the sector-condition multiplier
  Eigen::Vector2d eigenvalues = Eigen::Vector2d::Zero();  ///< of the LMI matrix, ascending
  double face_residual = 0.0;  ///< Y + V - K_omega resp. Yhat + Vhat - m^2 K_omega
  double determinant = 0.0;    ///< closed form, = -(face residual scaled)^2/4 <= 0
};

/// Output of design_gains().
struct GainDesignReport {
  /// Designed: both LMIs hold (Feasible or MarginallyFeasible) and V, Vhat > 0, so the gains
  /// are defined. Failed: otherwise (see message).
  enum class Status { Designed, Failed };
  Status status = Status::Failed;
  LmiDesign attitude;  ///< LMI (21), solved once: it does not depend on I_i, same for i = 1, 2, 3
  LmiDesign thrust;    ///< LMI (40)
  std::array<double, 3> K_omega_i{};  ///< attitude rate gains (all equal to attitude.K_omega)
  std::array<double, 3> K_a_i{};      ///< attitude AWC gains (all equal to attitude.K_a)
  double K_omega_z = 0.0;             ///< z-velocity gain (thrust.K_omega)
  double K_abar = 0.0;                ///< thrust AWC gain (thrust.K_a)
  double W_attitude = 0.0;            ///< 1/V
  double W_thrust = 0.0;              ///< 1/Vhat
  std::string structure;  ///< plain-language statement of what the LMIs do and do not fix
  std::string message;    ///< why Failed, or a one-line summary
};

/// Solves (21) once (same for the three axes) and (40) with the given backend.
GainDesignReport design_gains(const GainDesignRequest& request, const SdpBackend& backend);
/// The same with an SdpaBackend(request.sdpa).
GainDesignReport design_gains(const GainDesignRequest& request);

/// Output of check_margin_infeasible().
struct MarginCheck {
  /// ConfirmedInfeasible: the backend reports both margin LMIs infeasible, as the determinant
  /// argument predicts for every eps > 0. UnexpectedlyFeasible: the backend returned a point that
  /// passes the eigenvalue check (would contradict the analysis). Inconclusive: anything else.
  enum class Status { ConfirmedInfeasible, UnexpectedlyFeasible, Inconclusive };
  Status status = Status::Inconclusive;
  double margin = 0.0;   ///< the eps tested
  LmiResult attitude;    ///< (21) with <= -eps I
  LmiResult thrust;      ///< (40) with <= -eps I
  /// Best achievable margin: -min t s.t. LMI <= t I over the same bounds (analytically 0: one
  /// eigenvalue of (21)/(40) is >= 0 everywhere since det <= 0).
  double best_margin_attitude = 0.0;
  double best_margin_thrust = 0.0;
  LmiResult best_margin_attitude_result;
  LmiResult best_margin_thrust_result;
  std::string message;
};

/// Poses (21) and (40) with margin eps (other options from the request, K_omega free or fixed as
/// requested) and checks that both are infeasible; also computes the best margin. Throws
/// InputError unless eps >= 1e-4: smaller margins are within the classification tolerances
/// (LmiTolerances), where "violated by eps" cannot be told from "on the boundary"; the
/// determinant argument covers every eps > 0 anyway.
MarginCheck check_margin_infeasible(const GainDesignRequest& request, double eps,
                                    const SdpBackend& backend);
/// The same with an SdpaBackend(request.sdpa).
MarginCheck check_margin_infeasible(const GainDesignRequest& request, double eps);

const char* to_string(GainDesignReport::Status s);
const char* to_string(MarginCheck::Status s);

}  // namespace awquad::design
