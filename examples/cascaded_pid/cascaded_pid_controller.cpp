#include "cascaded_pid_controller.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <utility>

#include "awquad/control/cascaded.hpp"
#include "awquad/control/controller_registry.hpp"

namespace example {

using awquad::Mat3;
using awquad::Vec3;

awquad::PartSchema cascaded_pid_schema() {
  // The parameters it shares with awquad's built-in "cascaded" (names, ranges, units, docs from
  // awquad::control::cascaded_schema()), with the example's own defaults.
  const std::map<std::string, double> defaults{
      {"kp_vel", 2.0},   {"ki_vel", 0.5},  {"vel_i_max", 2.0}, {"tilt_max_deg", 30.0},
      {"thrust_limit", 0.9}, {"kp_att", 6.0}, {"rate_max", 6.0}, {"kp_rate", 20.0},
      {"ki_rate", 10.0}, {"kd_rate", 0.05}, {"rate_i_max", 5.0}};
  awquad::PartSchema schema;
  for (awquad::PartParam p : awquad::control::cascaded_schema()) {
    const auto it = defaults.find(p.name);
    if (it == defaults.end()) continue;
    p.default_value = it->second;
    schema.push_back(std::move(p));
  }
  return schema;
}

CascadedPidController::CascadedPidController(const awquad::control::ControllerContext& ctx,
                                             const awquad::PartParams& p)
    : kp_vel_(p.get("kp_vel")), ki_vel_(p.get("ki_vel")), vel_i_max_(p.get("vel_i_max")),
      tilt_max_rad_(p.get("tilt_max_deg") * M_PI / 180.0), thrust_limit_(p.get("thrust_limit")),
      kp_att_(p.get("kp_att")), rate_max_(p.get("rate_max")), kp_rate_(p.get("kp_rate")),
      ki_rate_(p.get("ki_rate")), kd_rate_(p.get("kd_rate")), rate_i_max_(p.get("rate_i_max")),
      mass_kg_(ctx.vehicle.mass_kg), g_(ctx.vehicle.gravity), dt_s_(ctx.control_dt_s),
      inertia_(ctx.vehicle.inertia_diag) {
  // Limits from the mixer (awquad's helper, shared with the built-in "cascaded").
  const awquad::control::CascadeLimits lim =
      awquad::control::cascade_limits(ctx.mixer, mass_kg_, g_, thrust_limit_);
  T_max_N_ = lim.thrust_max_N;
  tau_max_Nm_ = lim.torque_max_Nm;
}

namespace {
// Indices of the signals (signals()) in ControlOutput::signal.
enum : std::size_t {
  kTNom = 0,      // T_nom, tau1_nom, tau2_nom, tau3_nom
  kOmega1D = 4,   // omega1_d..3
  kUD = 7,        // u_d, v_d, w_d
  kEW = 10,       // e_w
  kEOmega1 = 11,  // e_omega1..3
  kVelI = 14,     // vel_i_x..z
  kRateI = 17,    // rate_i_1..3
  kSignalCount = 20
};
}  // namespace

void CascadedPidController::reset(const awquad::model::RigidBodyState&) {
  vel_i_W_.setZero();
  rate_i_B_.setZero();
  e_rate_last_B_.setZero();
  have_last_ = false;
  saturated_last_ = false;
}

void CascadedPidController::commit(const awquad::actuation::ActuatorOutput& act) {
  saturated_last_ = act.any_rotor_saturated;
}

void CascadedPidController::step(const awquad::control::ControlInput& in,
                                 awquad::control::ControlOutput& out) {
  const awquad::model::RigidBodyState& x = in.x;
  const Mat3 R = x.R_WB();

  // 1. Velocity PI in W (z down) -> desired acceleration; the integrator is clamped and
  //    frozen while the rotors saturate (conditional integration).
  const Vec3 e_v = in.vel_c_W - x.v_W;
  if (!saturated_last_) {
    vel_i_W_ += ki_vel_ * e_v * dt_s_;
    vel_i_W_ = vel_i_W_.cwiseMax(-vel_i_max_).cwiseMin(vel_i_max_);
  }
  Vec3 a_d = kp_vel_ * e_v + vel_i_W_;

  // 2. Thrust vector: m (g e3 - a_d) = T b3 (eq. 3 without wind), the tilt limited and at
  //    least some upward thrust kept; the collective thrust is its component along the current
  //    body axis.
  const Vec3 f = awquad::control::specific_force_limited(a_d, g_, tilt_max_rad_, 0.2);
  const Vec3 b3_d = f.normalized();
  double T = mass_kg_ * f.dot(R.col(2));
  T = std::clamp(T, 0.0, T_max_N_);

  // 3. Attitude P: desired attitude from b3_d and yaw 0, error as a quaternion.
  const Vec3 omega_d = awquad::control::attitude_rate_command(R, b3_d, kp_att_, rate_max_);

  // 4. Rate PID in B with a clamped integrator, frozen while saturated.
  const Vec3 e_rate = omega_d - x.omega_B;
  if (!saturated_last_) {
    rate_i_B_ += ki_rate_ * e_rate * dt_s_;
    rate_i_B_ = rate_i_B_.cwiseMax(-rate_i_max_).cwiseMin(rate_i_max_);
  }
  const Vec3 d_rate = have_last_ ? Vec3((e_rate - e_rate_last_B_) / dt_s_) : Vec3::Zero();
  e_rate_last_B_ = e_rate;
  have_last_ = true;
  const Vec3 alpha_d = kp_rate_ * e_rate + rate_i_B_ + kd_rate_ * d_rate;  // [rad/s^2]
  Vec3 tau = inertia_.cwiseProduct(alpha_d) + x.omega_B.cross(inertia_.cwiseProduct(x.omega_B));
  tau = tau.cwiseMax(-tau_max_Nm_).cwiseMin(tau_max_Nm_);

  out.u_cmd << T, tau;
  using awquad::control::set_signal_vec3;
  awquad::control::set_signal_vec4(out, kTNom, out.u_cmd);
  set_signal_vec3(out, kOmega1D, omega_d);
  set_signal_vec3(out, kUD, in.vel_c_W);
  out.signal[kEW] = -e_v.z();
  set_signal_vec3(out, kEOmega1, -e_rate);
  set_signal_vec3(out, kVelI, vel_i_W_);
  set_signal_vec3(out, kRateI, rate_i_B_);
}

std::span<const awquad::control::SignalSpec> CascadedPidController::signals() const {
  static constexpr awquad::control::SignalSpec kSignals[] = {
      {"T_nom", "N"},          {"tau1_nom", "N*m"},    {"tau2_nom", "N*m"},
      {"tau3_nom", "N*m"},     {"omega1_d", "rad/s"},  {"omega2_d", "rad/s"},
      {"omega3_d", "rad/s"},   {"u_d", "m/s"},         {"v_d", "m/s"},
      {"w_d", "m/s"},          {"e_w", "m/s"},         {"e_omega1", "rad/s"},
      {"e_omega2", "rad/s"},   {"e_omega3", "rad/s"},  {"vel_i_x", "m/s^2"},
      {"vel_i_y", "m/s^2"},    {"vel_i_z", "m/s^2"},   {"rate_i_1", "rad/s^2"},
      {"rate_i_2", "rad/s^2"}, {"rate_i_3", "rad/s^2"}};
  static_assert(std::size(kSignals) == kSignalCount);
  return kSignals;
}

void register_cascaded_pid() {
  awquad::control::register_controller(
      "cascaded_pid",
      "example: velocity PI -> attitude P -> rate PID with integrator clamping (examples/)",
      cascaded_pid_schema(),
      [](const awquad::control::ControllerContext& ctx,
         const awquad::control::ControllerSettings& s) -> std::unique_ptr<awquad::control::Controller> {
        return std::make_unique<CascadedPidController>(ctx, s.params);
      });
}

}  // namespace example
