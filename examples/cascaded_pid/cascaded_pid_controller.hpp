#pragma once
/// @file A worked example of a user's controller: the cascade flight stacks fly (PX4's
/// mc_pos_control -> mc_att_control -> mc_rate_control, in spirit), written against awquad's
/// control::Controller interface and registered as "cascaded_pid".
///
///   velocity PI (W)  ->  thrust vector, tilt limit  ->  attitude P (quaternion error)
///   ->  rate PID (B) with integrator clamping  ->  u_cmd = [T, tau]   clamped to the mixer's limits
///
/// The thrust and torque limits come from the mixer: T in [0, thrust_limit x T_max] with
/// T_max = 4 k w_max^2 (M s with every rotor at w_max^2), and per axis the torque the rotors
/// can give at hover thrust without leaving [0, w_max^2].
#include <string>

#include "awquad/control/controller.hpp"
#include "awquad/math/params.hpp"

namespace example {

/// The example's parameters ([controller.params] keys; defaults fly the paper scenario).
awquad::PartSchema cascaded_pid_schema();

class CascadedPidController final : public awquad::control::Controller {
 public:
  CascadedPidController(const awquad::control::ControllerContext& ctx, const awquad::PartParams& p);

  void reset(const awquad::model::RigidBodyState& x0) override;
  void step(const awquad::control::ControlInput& in, awquad::control::ControlOutput& out) override;
  void commit(const awquad::actuation::ActuatorOutput& act) override;
  /// Its signals, traced and seen by observers: T_nom..tau3_nom, omega1_d..3, u_d, v_d, w_d,
  /// e_w, e_omega1..3 (named as the paper controller's, so the same trace columns and regime
  /// checks read them) and its integrators vel_i_x..z [m/s^2], rate_i_1..3 [rad/s^2].
  std::span<const awquad::control::SignalSpec> signals() const override;

  /// The limits derived from the mixer (for tests).
  double thrust_max_N() const { return T_max_N_; }
  const awquad::Vec3& torque_max_Nm() const { return tau_max_Nm_; }

 private:
  // Parameters.
  double kp_vel_, ki_vel_, vel_i_max_;      // [1/s], [1/s^2], [m/s^2]
  double tilt_max_rad_, thrust_limit_;      // [rad], [-]
  double kp_att_, rate_max_;                // [1/s], [rad/s]
  double kp_rate_, ki_rate_, kd_rate_;      // [1/s], [1/s^2], [-]
  double rate_i_max_;                       // [rad/s^2]
  // Vehicle and limits.
  double mass_kg_, g_, dt_s_;
  awquad::Vec3 inertia_;
  double T_max_N_;
  awquad::Vec3 tau_max_Nm_;
  // State.
  awquad::Vec3 vel_i_W_ = awquad::Vec3::Zero();    // velocity-loop integral [m/s^2]
  awquad::Vec3 rate_i_B_ = awquad::Vec3::Zero();   // rate-loop integral [rad/s^2]
  awquad::Vec3 e_rate_last_B_ = awquad::Vec3::Zero();
  bool have_last_ = false;
  bool saturated_last_ = false;  // the allocator clipped the last command: do not integrate
};

/// Registers "cascaded_pid" in awquad's controller registry (call once, before reading a
/// scenario that names it).
void register_cascaded_pid();

}  // namespace example
