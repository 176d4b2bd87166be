#pragma once
/// @file The cascaded controller (control/cascaded.hpp) as a discrete-time linear system about a
/// trim, and the same controller as a plain nonlinear function of its state (the reference of
/// the linearisation; it is built from control::specific_force_limited and
/// control::attitude_rate_command, the functions CascadedController::step uses).
///
/// Controller state (9): delta I_v [m/s^2] (velocity integrator minus its trim value
/// g e3 - f0), I_r [rad/s^2] (rate integrator), e_last [rad/s] (the rate error of the last
/// step, the D term's memory). Input: the 12 plant deviation states (plant_model.hpp); the
/// velocity command is the trim velocity. Output: delta s = M^-1 [delta T, delta tau]. With
/// f = g e3 - a_c the specific force, b3 = f/|f|, dt the control period:
///   e_v = -delta v,  a_c = kp_vel e_v + I_v,  delta T = m b3^T delta f,
///   delta b3 = (I - b3 b3^T) delta f / |f|,  theta_d = J_d delta b3 (the yaw convention),
///   e_r = kp_att (theta_d - theta) - omega,
///   alpha = kp_rate e_r + I_r + kd_rate (e_r - e_last)/dt,  delta tau = I alpha,
///   I_v+ = I_v + dt ki_vel e_v,  I_r+ = I_r + dt ki_rate e_r,  e_last+ = e_r.
/// The tilt, rate and thrust limits are inactive near the trim (they are setpoint limits); the
/// rotor box is the saturation of the loop (loop_model.hpp).
#include <Eigen/Core>

#include "awquad/linear/plant_model.hpp"
#include "awquad/math/params.hpp"

namespace awquad::linear {

inline constexpr int kIv = 0, kIr = 3, kElast = 6, kCascadeStates = 9;

/// The cascaded controller's parameters that enter the loop (names of cascaded_schema()).
struct CascadeGains {
  double kp_vel = 0.0, ki_vel = 0.0, tilt_max_deg = 0.0, thrust_limit = 1.0;
  double kp_att = 0.0, rate_max = 0.0;
  double kp_rate = 0.0, ki_rate = 0.0, kd_rate = 0.0;
  /// From resolved [controller.params] of "cascaded".
  static CascadeGains from_params(const PartParams& p);
  /// The defaults of control::cascaded_schema().
  static CascadeGains defaults();
};

/// The linear controller: xc+ = Ac xc + Bc dx, delta s = Cc xc + Dc dx (dx: 12 plant states).
struct CascadeLinear {
  Eigen::MatrixXd Ac, Bc, Cc, Dc;
  double dt_s = 0.0;
  Vec3 vel_i_trim_W = Vec3::Zero();  ///< the velocity integrator at the trim, g e3 - f0 [m/s^2]
};

/// Linearises the cascaded controller at the trim. Throws InputError for dt_s <= 0.
CascadeLinear linearise_cascade(const model::VehicleParams& vp, const CascadeGains& gains,
                                const Trim& trim, double dt_s);

/// Absolute state of the nonlinear cascade (what CascadedController keeps, scheme none).
struct CascadeState {
  Vec3 vel_i_W = Vec3::Zero();
  Vec3 rate_i_B = Vec3::Zero();
  Vec3 e_rate_last_B = Vec3::Zero();
  bool have_last = false;
};

/// One control step of the cascade: the channel command u = [T, tau] [N, N m] for the state x
/// and velocity command vel_c_W, and the controller state after the step with the integrator
/// increments plus the anti-windup injection aw_vel, aw_rate (added to I_v, I_r; zero for
/// scheme none). saturation: the thrust is clamped to [0, thrust_limit 4 k w_max^2].
Vec4 cascade_step_nonlinear(const model::VehicleParams& vp, const CascadeGains& gains, double dt_s,
                            bool saturation, CascadeState& state, const model::RigidBodyState& x,
                            const Vec3& vel_c_W, const Vec3& aw_vel = Vec3::Zero(),
                            const Vec3& aw_rate = Vec3::Zero());

}  // namespace awquad::linear
