#pragma once
/// @file The sector conditions (16)/(34) and the online conditions of Remarks 1 and 2
/// ((25)-(26) for the attitude channels, (43)-(44) for thrust) in closed form (library
/// awquad::design_conditions: no LMI layer, no SDP solver; the simulation core uses these).
/// The same conditions posed as small SDPs for cross-checking are in design/sector.hpp.
///
/// Closed form (paper_notes §5, derived in docs/design.md): a pair (lambda_bar, W >= 0)
/// satisfying (25)-(26) exists iff  K_omega e^2 + (1 + K_a) e Dz >= 0,  i.e. iff the
/// Lyapunov derivative (14) is <= 0 at that instant: always when e Dz >= 0, and otherwise exactly
/// when K_omega |e| >= (1 + K_a)|Dz|. For (43)-(44) the sign is reversed (eq. 30 has +Dz): with
/// d = c_phi c_theta Dz, a pair (sigma_bar, W >= 0) exists iff K_omega e^2 - ((1+K_abar)/m) e d
/// >= 0: always when e d <= 0, otherwise iff K_omega |e| >= ((1 + K_abar)/m)|d|.

namespace awquad::design {

/// Default bounds of the design's LMI variables (K_omega, Y, V; paper_lmis.hpp VariableBounds),
/// here so that scenario validation can check a fixed K_omega without the SDP layer.
inline constexpr double kDesignVariableLower = 1e-3;
inline constexpr double kDesignVariableUpper = 10.0;

// ---------------------------------------------------------------------------------------------
// Sector condition (16) / (34)

/// Per channel: which condition the Lyapunov argument uses at this instant.
enum class Regime {
  Unsaturated = 0,  ///< Dz = 0: eq. (15)/(33), Vdot = -K e^2
  Sector = 1,       ///< sector condition (16)/(34) holds: sat * Dz > 0
  Remark = 2,       ///< Dz != 0 and (16)/(34) fails: Remark 1 / 2, the online conditions apply
};
const char* to_string(Regime r);

/// Condition (16) (attitude) / (34) (thrust): sat(tau_C + tau_A) W Dz > 0 with W > 0, where
/// sat(...) in the shifted coordinates of (10) is achieved_i - beta_i (achieved torque minus
/// tau_beta_i, resp. achieved thrust minus T_beta). Dz == 0 -> Unsaturated; product > 0 ->
/// Sector; otherwise (including a zero shifted limit) -> Remark. Throws InputError on non-finite
/// input.
Regime classify_sector(double achieved_minus_beta, double deadzone);

/// The same from the shifted command u_n = tau_C + tau_A and the shifted limits
/// [lower_n, upper_n] of (10) (lower_n = tau_lo - tau_beta, upper_n = tau_hi - tau_beta).
/// Throws InputError on non-finite input or lower_n > upper_n.
Regime classify_sector_command(double command_n, double lower_n, double upper_n);

// ---------------------------------------------------------------------------------------------
// Online conditions, closed form

/// Vdot of eq. (14) (= e I_i e_dot): e [-K_omega e - (K_a + 1) Dz].
double vdot_eq14(double e_omega, double dz, double K_omega, double K_a);
/// Vdot of eq. (32) (= e e_dot): e [-K_omega e + ((1 + K_abar)/m) d], d = c_phi c_theta Dz.
double vdot_eq32(double e_w, double d, double K_omega, double K_abar, double mass_kg);

/// Result of a closed-form online condition.
struct OnlineCondition {
  enum class Status { Feasible, Infeasible };
  /// NoDeadzone: Dz (resp. d) = 0. Aiding: the sign makes Vdot <= 0 whatever the size
  /// (e Dz >= 0 for (25)-(26), e d <= 0 for (43)-(44)). Opposing: the other sign; then the
  /// gain condition decides.
  enum class Case { NoDeadzone, Aiding, Opposing };
  Status status = Status::Infeasible;
  Case sign_case = Case::NoDeadzone;
  double vdot = 0.0;   ///< (14) resp. (32) at this instant
  double slack = 0.0;  ///< -vdot; Feasible iff slack >= 0 (non-strict, as (25)/(43))
  /// slack / (K_omega e^2 + c |e Dz|), c = 1 + K_a resp. (1 + K_abar)/m; in [-1, 1], 0 on the
  /// boundary K_omega |e| = c |Dz|; 1 if the denominator is 0. Use it to stay away from ties.
  double relative_slack = 1.0;
};

/// Throws InputError (naming `who`) unless e and dz are finite, K_omega > 0 and K_a >= 0 (the
/// inputs of every online condition; shared with the SDP forms in design/sector.hpp).
void check_online_inputs(const char* who, double e, double dz, double K_omega, double K_a);

/// Remark 1, (25)-(26) in closed form. Throws InputError on non-finite input or K_omega <= 0,
/// K_a < 0.
OnlineCondition online_condition_attitude(double e_omega, double dz, double K_omega, double K_a);
/// Remark 2, (43)-(44) in closed form, d = c_phi c_theta Dz. Throws InputError on non-finite
/// input, K_omega <= 0, K_abar < 0, mass_kg <= 0.
OnlineCondition online_condition_thrust(double e_w, double d, double K_omega, double K_abar,
                                        double mass_kg);

}  // namespace awquad::design
