#include "awquad/model/rotor_dynamics.hpp"

#include <cmath>

#include "awquad/math/assert.hpp"
#include "awquad/math/error.hpp"

namespace awquad::model {

void RotorDynamicsConfig::validate(const std::string& prefix) const {
  require_in_range(prefix + ".time_constant", time_constant_s, 0.0, 10.0);
  if (rate_limit_rad_s2) require_greater(prefix + ".rate_limit", *rate_limit_rad_s2, 0.0);
}

double rotor_speed_step(const RotorDynamicsConfig& config, double w_rad_s, double w_cmd_rad_s,
                        double dt_s) {
  AWQUAD_ASSERT(dt_s >= 0.0, "rotor step with negative dt");
  const double e = w_cmd_rad_s - w_rad_s;  // error; w_dot = sat_R(e / tau)
  const double sign = e >= 0.0 ? 1.0 : -1.0;
  const double tau = config.time_constant_s;
  if (config.rate_limit_rad_s2) {
    const double R = *config.rate_limit_rad_s2;
    // The limit is active while |e| > tau R; it takes t_ramp to get there at rate R.
    const double t_ramp = (std::abs(e) - tau * R) / R;
    if (t_ramp > 0.0) {
      if (dt_s <= t_ramp) return w_rad_s + sign * R * dt_s;
      if (tau == 0.0) return w_cmd_rad_s;  // pure slew limiter: arrived
      // Ramp to |e| = tau R, then the exponential for the rest of the step.
      return w_cmd_rad_s - sign * tau * R * std::exp(-(dt_s - t_ramp) / tau);
    }
  }
  if (tau == 0.0) return w_cmd_rad_s;
  return w_cmd_rad_s - e * std::exp(-dt_s / tau);
}

RotorDynamics::RotorDynamics(const RotorDynamicsConfig& config, int rotor_count, double w0_rad_s)
    : config_(config), n_(rotor_count), w_(RotorVec::Zero()) {
  config_.validate();
  AWQUAD_ASSERT(rotor_count >= 1 && rotor_count <= kMaxRotors, "rotor count out of range");
  w_.head(n_).setConstant(w0_rad_s);
}

const RotorVec& RotorDynamics::step(const RotorVec& w_cmd_rad_s, double dt_s) {
  for (int i = 0; i < n_; ++i) w_[i] = rotor_speed_step(config_, w_[i], w_cmd_rad_s[i], dt_s);
  return w_;
}

}  // namespace awquad::model
