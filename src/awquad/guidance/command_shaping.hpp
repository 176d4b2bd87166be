#pragma once
/// @file Command shaping (not from the paper; docs/guidance.md, "Commands the vehicle can
/// follow"): a velocity command limited in acceleration and, optionally, in jerk, so that the
/// tilt-limited inner loops can follow it. The potential field's command (45) jumps when a
/// point enters or leaves E_o; shaped, it turns at most as fast as the vehicle can.
#include <optional>

#include "awquad/math/rotation.hpp"

namespace awquad::guidance {

/// The shaper's limits. Unset acceleration: no shaping (the command passes unchanged).
struct CommandLimits {
  std::optional<double> max_accel_m_s2;  ///< |dv_c/dt| <= this [m/s^2]
  std::optional<double> max_jerk_m_s3;   ///< |d^2v_c/dt^2| <= this [m/s^3]; needs max_accel
};

/// Shapes a velocity command v_r into v_c, once per control period dt, in W.
///
/// Acceleration only: v_c+ = v_c + clip(v_r - v_c, a_max dt) (a rate limiter on the vector:
/// the command moves straight toward v_r at a_max, and equals it once within reach).
///
/// With jerk: a critically damped second-order filter with both limits,
///     j = clip(w^2 (v_r - v_c) - 2 w a, j_max),  a+ = clip(a + j dt, a_max),  v_c+ = v_c + a+ dt,
/// with w = j_max / a_max [rad/s] (the filter's time scale is the time the jerk limit takes to
/// reach a_max). Both limits hold on every step (clip: the vector scaled to that norm).
class CommandShaper {
 public:
  CommandShaper() = default;
  /// dt_s > 0 [s]; limits validated by the caller (GuidanceParams::validate).
  CommandShaper(double dt_s, const CommandLimits& limits);
  /// True when a limit is set.
  bool active() const { return a_max_ > 0.0; }
  /// Restarts from command v0_W with zero acceleration (a run starts at rest: v0 = 0).
  void reset(const Vec3& v0_W = Vec3::Zero());
  /// The shaped command for the raw command v_r_W [m/s], advancing the shaper one period.
  const Vec3& step(const Vec3& v_r_W);
  /// The shaped command's acceleration of the last step [m/s^2].
  const Vec3& accel_W() const { return a_W_; }

 private:
  double dt_ = 0.0;
  double a_max_ = 0.0;  // 0: inactive
  double j_max_ = 0.0;  // 0: acceleration limit only
  double w_ = 0.0;      // j_max / a_max [rad/s]
  Vec3 v_W_ = Vec3::Zero();
  Vec3 a_W_ = Vec3::Zero();
};

}  // namespace awquad::guidance
