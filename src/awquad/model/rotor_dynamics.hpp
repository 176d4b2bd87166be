#pragma once
/// @file First-order rotor (motor + propeller) speed dynamics with an optional acceleration
/// limit (docs/models.md, "Rotor dynamics").
///
///   w_dot = sat_R((w_cmd - w) / tau),   sat_R(x) = clamp(x, -R, R)
///
/// per rotor, w [rad/s], time constant tau [s], rate limit R [rad/s^2]. This is the usual
/// lumped model of a speed-controlled brushless motor: RotorS' gazebo_motor_model and
/// gz-sim's MulticopterMotorModel (used by PX4 SITL) filter the commanded rotor speed with a
/// first-order lag (timeConstantUp 0.0125 s / timeConstantDown 0.025 s in their examples; one
/// tau for both directions here). The rate limit stands for the motor's current limit.
/// With w_cmd held over a step, the solution is exact, not a numerical integration:
///  - while |w_cmd - w| > tau R the rate limit is active and w ramps at +-R;
///  - afterwards w_cmd - w decays as exp(-t / tau) (the exact discretisation
///    w(t + dt) = w_cmd + (w(t) - w_cmd) exp(-dt / tau) of the linear part).
/// tau = 0 with no rate limit is an ideal rotor (w = w_cmd); tau = 0 with a rate limit is a
/// pure slew-rate limiter. Thrust and torques then follow from the achieved speeds,
/// u_app = M w.^2 (eq. 55), so the lag sits between the allocator and the rigid body.
#include <optional>
#include <string>

#include "awquad/math/rotation.hpp"

namespace awquad::model {

struct RotorDynamicsConfig {
  /// tau [s], in [0, 10]. 0 (default) = ideal rotors.
  double time_constant_s = 0.0;
  /// R [rad/s^2], > 0 and finite when set; unset (default) = no rate limit.
  std::optional<double> rate_limit_rad_s2;

  /// True unless the rotors are ideal (tau = 0 and no rate limit).
  bool enabled() const { return time_constant_s > 0.0 || rate_limit_rad_s2.has_value(); }
  /// Throws InputError "<prefix>.<field> = <value>: expected ..." for a value out of range.
  void validate(const std::string& prefix = "rotor") const;
};

/// Exact step of one rotor: speed after dt_s [s] starting at w [rad/s] with w_cmd [rad/s] held.
double rotor_speed_step(const RotorDynamicsConfig& config, double w_rad_s, double w_cmd_rad_s,
                        double dt_s);

/// State of the N rotors (entries N.. of the rotor vectors stay zero). Allocates nothing.
class RotorDynamics {
 public:
  /// Validates the config (throws InputError). The first rotor_count speeds start at w0_rad_s
  /// (e.g. the hover speed), the rest at zero; 1 <= rotor_count <= kMaxRotors.
  RotorDynamics(const RotorDynamicsConfig& config, int rotor_count, double w0_rad_s = 0.0);

  /// Sets the speeds [rad/s] (entries N.. must be zero).
  void reset(const RotorVec& w_rad_s) { w_ = w_rad_s; }
  /// Advances all rotors by dt_s [s] (>= 0) with w_cmd_rad_s [rad/s] held; returns the speeds.
  const RotorVec& step(const RotorVec& w_cmd_rad_s, double dt_s);
  /// Achieved speeds [rad/s].
  const RotorVec& w_rad_s() const { return w_; }
  /// Achieved signed squared speeds s = w |w| [rad^2/s^2], for u_app = M s (eq. 55). The
  /// sign matters only without saturation (case 1), where the mixer's signed square root
  /// (eq. 54) can command a negative speed; s then stays the commanded s, as without lag.
  RotorVec s_rad2_s2() const { return w_.cwiseAbs().cwiseProduct(w_); }
  int rotor_count() const { return n_; }
  const RotorDynamicsConfig& config() const { return config_; }

 private:
  RotorDynamicsConfig config_;
  int n_;
  RotorVec w_;
};

}  // namespace awquad::model
