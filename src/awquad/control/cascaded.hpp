#pragma once
/// @file The cascaded controller flight stacks fly (PX4's velocity -> attitude -> rate cascade,
/// in spirit), built in and registered as "cascaded", with the anti-windup schemes of
/// control/antiwindup.hpp applied to its integrators (docs/antiwindup.md).
///
///   velocity PI (W)  ->  specific-force vector, tilt limit  ->  attitude P (quaternion error)
///   ->  rate PID (B)  ->  u = [T, tau]  ->  (allocator, rotors)
///
/// Limits from the mixer: with saturating rotors (ctx.saturation) the thrust is limited to
/// [0, thrust_limit 4 k w_max^2] (M s with every rotor at w_max^2) and the torques by the
/// rotors themselves (the allocator's deadzone); cascade_limits() also gives the per-axis
/// torque the rotors can give at hover, the limit of the MRAW design. Without saturation
/// (case 1) only the tilt limit and the rate limit remain, both setpoint limits.
#include <string>

#include "awquad/control/antiwindup.hpp"
#include "awquad/control/awc_controller.hpp"
#include "awquad/control/controller.hpp"
#include "awquad/math/params.hpp"

namespace awquad::control {

/// The scenario name of the built-in cascaded controller.
inline constexpr const char* kCascadedControllerKind = "cascaded";

/// Thrust and torque limits of an airframe, from its mixer (eqs. 54-55).
struct CascadeLimits {
  double thrust_max_N = 0.0;         ///< thrust_limit x (M s_max)[0], s_max = w_max^2 on every rotor
  Vec3 torque_max_Nm = Vec3::Zero(); ///< per axis, the largest |tau_i| with the rotors at hover
                                     ///< thrust and the other torques zero, s within [0, w_max^2]
};
CascadeLimits cascade_limits(const actuation::Mixer& mixer, double mass_kg, double gravity,
                             double thrust_limit);

/// The specific-force vector f = T/m b3 [m/s^2] (W, z down) that gives the acceleration a_W
/// (eq. 3 without wind: a = g e3 - f), its horizontal part limited to the tilt tilt_max [rad]
/// and its vertical part to at least min_up_fraction g.
Vec3 specific_force_limited(const Vec3& a_W, double gravity, double tilt_max_rad,
                            double min_up_fraction);

/// The desired attitude R_d for a desired body z axis b3_d_W (unit): yaw 0, its x axis as close
/// to W x as b3_d allows (third column b3_d, second b3_d x W x normalised).
Mat3 desired_attitude(const Vec3& b3_d_W);

/// Attitude P on the quaternion error: the body rate [rad/s] that turns the body z axis of
/// R_WB towards b3_d_W (yaw 0, x axis as close to W x as b3_d allows), 2 kp q_err.vec, each
/// component limited to +-rate_max.
Vec3 attitude_rate_command(const Mat3& R_WB, const Vec3& b3_d_W, double kp_att, double rate_max);

/// [controller.params] of "cascaded" (defaults and how they were chosen: docs/antiwindup.md).
PartSchema cascaded_schema();

/// The gains of the MRAW AW loops, k >= 0 with u_aw = -k x_aw: per body axis for the rate model
/// J_i omega_i' = tau_i [N m s/rad], one for the velocity model v' = a of each W axis [1/s].
struct MrawGains {
  Vec3 rate_Nms = Vec3::Zero();
  double vel_per_s = 0.0;
  bool designed() const { return (rate_Nms.array() > 0.0).all() && vel_per_s > 0.0; }
};

/// The state of the controller (for tests and traces).
struct CascadedState {
  Vec3 vel_i_W = Vec3::Zero();   ///< velocity-loop integrator [m/s^2]
  Vec3 rate_i_B = Vec3::Zero();  ///< rate-loop integrator [rad/s^2]
  Vec3 mraw_vel_W = Vec3::Zero();   ///< MRAW state of the velocity model [m/s]
  Vec3 mraw_rate_B = Vec3::Zero();  ///< MRAW state of the rate model [rad/s]
  long saturated_steps = 0;      ///< control steps with a non-zero deadzone in some channel
};

class CascadedController final : public Controller {
 public:
  /// ctx.antiwindup selects the scheme; static_awc takes K_A from awc.gains (eqs. 9, 27) and
  /// closes its loop like the paper's controller (exact with the clip allocator, else with the
  /// one-sample delay); mraw needs designed gains in the params (sim::resolve_gains). Throws
  /// InputError when mraw is chosen and its gains are not set.
  CascadedController(const ControllerContext& ctx, const ControllerConfig& awc, const PartParams& p);

  void reset(const model::RigidBodyState& x0) override;
  void step(const ControlInput& in, ControlOutput& out) override;
  void commit(const actuation::ActuatorOutput& act) override;
  /// Its signals: T_nom..tau3_nom (the output without the AW terms) and T_A..tau3_A (the AW
  /// terms), omega1_d..omega3_d, u_d, v_d, w_d (the velocity command), the errors e_w and
  /// e_omega1..3 (named as the paper controller's, so the same trace columns and regime
  /// checks read them), and the integrator states vel_i_x..z [m/s^2] and rate_i_1..3
  /// [rad/s^2] used by the step.
  std::span<const SignalSpec> signals() const override;

  AntiWindup scheme() const { return scheme_; }
  AntiWindup antiwindup_applied() const override { return scheme_; }
  const CascadedState& state() const { return st_; }
  const CascadeLimits& limits() const { return lim_; }
  const MrawGains& mraw_gains() const { return mraw_; }

 private:
  // Parameters.
  double kp_vel_, ki_vel_, vel_i_max_, tilt_max_rad_;
  double kp_att_, rate_max_;
  double kp_rate_, ki_rate_, kd_rate_, rate_i_max_;
  double kt_vel_, kt_rate_;
  // Vehicle, limits, case.
  double mass_kg_, g_, dt_s_;
  Vec3 inertia_;
  CascadeLimits lim_;
  bool saturation_;
  AntiWindup scheme_;
  bool exact_awc_loop_;
  Vec4 K_A_;
  const actuation::Mixer mixer_;
  MrawGains mraw_;
  // State.
  CascadedState st_;
  Vec3 e_rate_last_B_ = Vec3::Zero();
  bool have_last_ = false;
  Vec4 dz_last_ = Vec4::Zero();  ///< Dz = u_cmd - u_app of the last step (one-sample delay)
  // Signals of the current step, kept for commit().
  Vec3 e_vel_W_ = Vec3::Zero(), e_rate_B_ = Vec3::Zero();
  Vec3 f_req_ = Vec3::Zero(), f_lim_ = Vec3::Zero(), b3_d_ = Vec3::UnitZ();
  double T_unlimited_ = 0.0;
  Vec4 y_c_ = Vec4::Zero();  ///< the controller's output without the AW output terms
};

}  // namespace awquad::control
