#include "awquad/design/conditions.hpp"

#include <fmt/format.h>

#include <cmath>

#include "awquad/math/error.hpp"
#include "awquad/math/saturation.hpp"

namespace awquad::design {

const char* to_string(Regime r) {
  switch (r) {
    case Regime::Unsaturated: return "Unsaturated";
    case Regime::Sector: return "Sector";
    case Regime::Remark: return "Remark";
  }
  return "?";
}

// Condition (16) / (34): sat(.) W Dz(.) > 0 with W > 0, i.e. sat(.) Dz(.) > 0.
Regime classify_sector(double achieved_minus_beta, double deadzone) {
  require_finite("classify_sector achieved_minus_beta", achieved_minus_beta);
  require_finite("classify_sector deadzone", deadzone);
  if (deadzone == 0.0) return Regime::Unsaturated;
  return achieved_minus_beta * deadzone > 0.0 ? Regime::Sector : Regime::Remark;
}

Regime classify_sector_command(double command_n, double lower_n, double upper_n) {
  require_finite("classify_sector_command command_n", command_n);
  require_finite("classify_sector_command lower_n", lower_n);
  require_finite("classify_sector_command upper_n", upper_n);
  if (lower_n > upper_n)
    throw InputError(fmt::format("classify_sector_command: lower_n = {} above upper_n = {}",
                                 format_value(lower_n), format_value(upper_n)));
  return classify_sector(sat(command_n, lower_n, upper_n), deadzone(command_n, lower_n, upper_n));
}

// Eq. (14): Vdot = e_omega [-K_omega e_omega - (K_a + 1) Dz].
double vdot_eq14(double e_omega, double dz, double K_omega, double K_a) {
  return e_omega * (-K_omega * e_omega - (K_a + 1.0) * dz);
}

// Eq. (32): Vdot = e_w [-K_omega e_w + ((1 + K_abar)/m) c_phi c_theta Dz].
double vdot_eq32(double e_w, double d, double K_omega, double K_abar, double mass_kg) {
  return e_w * (-K_omega * e_w + (1.0 + K_abar) / mass_kg * d);
}

void check_online_inputs(const char* who, double e, double dz, double K_omega, double K_a) {
  // Checked first without building any string: this runs at every saturated control step.
  if (std::isfinite(e) && std::isfinite(dz) && std::isfinite(K_omega) && K_omega > 0.0 &&
      std::isfinite(K_a) && K_a >= 0.0)
    return;
  require_finite(fmt::format("{} error", who), e);
  require_finite(fmt::format("{} deadzone", who), dz);
  require_greater(fmt::format("{} K_omega", who), K_omega, 0.0);
  require_at_least(fmt::format("{} AWC gain", who), K_a, 0.0);
}

namespace {

/// Shared closed form: with c > 0 the deadzone coefficient in Vdot = -K e^2 - c e s (s = Dz for
/// (14), s = -d for (32)), feasible iff K e^2 + c e s >= 0.
OnlineCondition closed_form(double e, double s, double K_omega, double c, double vdot) {
  OnlineCondition r;
  r.vdot = vdot;
  r.slack = -vdot;
  const double scale = K_omega * e * e + c * std::abs(e * s);
  r.relative_slack = scale > 0.0 ? r.slack / scale : 1.0;
  if (s == 0.0)
    r.sign_case = OnlineCondition::Case::NoDeadzone;
  else if (e * s >= 0.0)
    r.sign_case = OnlineCondition::Case::Aiding;
  else
    r.sign_case = OnlineCondition::Case::Opposing;
  // Aiding/NoDeadzone: slack = K e^2 + c |e s| >= 0 always. Opposing: slack = |e| (K|e| - c|s|).
  r.status = r.slack >= 0.0 ? OnlineCondition::Status::Feasible
                            : OnlineCondition::Status::Infeasible;
  return r;
}

}  // namespace

// Remark 1: (25)-(26) admit (lambda_bar, W) iff Vdot (14) <= 0 (docs/design.md).
OnlineCondition online_condition_attitude(double e_omega, double dz, double K_omega, double K_a) {
  check_online_inputs("online_condition_attitude", e_omega, dz, K_omega, K_a);
  return closed_form(e_omega, dz, K_omega, 1.0 + K_a, vdot_eq14(e_omega, dz, K_omega, K_a));
}

// Remark 2: (43)-(44) admit (sigma_bar, W) iff Vdot (32) <= 0; the sign of the deadzone term is
// reversed with respect to (14) because (30) has +Dz.
OnlineCondition online_condition_thrust(double e_w, double d, double K_omega, double K_abar,
                                        double mass_kg) {
  check_online_inputs("online_condition_thrust", e_w, d, K_omega, K_abar);
  require_greater("online_condition_thrust mass_kg", mass_kg, 0.0);
  return closed_form(e_w, -d, K_omega, (1.0 + K_abar) / mass_kg,
                     vdot_eq32(e_w, d, K_omega, K_abar, mass_kg));
}

}  // namespace awquad::design
