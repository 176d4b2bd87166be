#include "cascaded_pid_controller.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "awquad/control/controller_registry.hpp"

namespace example {

using awquad::Mat3;
using awquad::Vec3;
using awquad::Vec4;

awquad::PartSchema cascaded_pid_schema() {
  return {
      {"kp_vel", 2.0, 0.0, 50.0, "1/s", "velocity P gain: acceleration per velocity error"},
      {"ki_vel", 0.5, 0.0, 50.0, "1/s^2", "velocity I gain"},
      {"vel_i_max", 2.0, 0.0, 20.0, "m/s^2", "velocity integrator clamp"},
      {"tilt_max_deg", 30.0, 1.0, 80.0, "deg", "largest tilt the velocity loop asks for"},
      {"thrust_limit", 0.9, 0.1, 1.0, "1", "largest thrust as a fraction of 4 k w_max^2"},
      {"kp_att", 6.0, 0.0, 100.0, "1/s", "attitude P gain: body rate per attitude error"},
      {"rate_max", 6.0, 0.1, 50.0, "rad/s", "largest commanded body rate"},
      {"kp_rate", 20.0, 0.0, 1000.0, "1/s", "rate P gain: angular acceleration per rate error"},
      {"ki_rate", 10.0, 0.0, 1000.0, "1/s^2", "rate I gain"},
      {"kd_rate", 0.05, 0.0, 10.0, "1", "rate D gain (on the rate error)"},
      {"rate_i_max", 5.0, 0.0, 100.0, "rad/s^2", "rate integrator clamp"},
  };
}

CascadedPidController::CascadedPidController(const awquad::control::ControllerContext& ctx,
                                             const awquad::PartParams& p)
    : kp_vel_(p.get("kp_vel")), ki_vel_(p.get("ki_vel")), vel_i_max_(p.get("vel_i_max")),
      tilt_max_rad_(p.get("tilt_max_deg") * M_PI / 180.0), thrust_limit_(p.get("thrust_limit")),
      kp_att_(p.get("kp_att")), rate_max_(p.get("rate_max")), kp_rate_(p.get("kp_rate")),
      ki_rate_(p.get("ki_rate")), kd_rate_(p.get("kd_rate")), rate_i_max_(p.get("rate_i_max")),
      mass_kg_(ctx.vehicle.mass_kg), g_(ctx.vehicle.gravity), dt_s_(ctx.control_dt_s),
      inertia_(ctx.vehicle.inertia_diag) {
  // Limits from the mixer: u = M s with s in [0, w_max^2] per rotor.
  const Vec4 s_full = Vec4::Constant(ctx.mixer.s_max());
  T_max_N_ = thrust_limit_ * (ctx.mixer.M() * s_full)[0];
  // Per torque axis, the largest |tau| with the rotors at hover: s = s_h + tau c_i in range.
  const Vec4 s_hover = ctx.mixer.M_inv() * Vec4(mass_kg_ * g_, 0.0, 0.0, 0.0);
  for (int i = 0; i < 3; ++i) {
    const Vec4 c = ctx.mixer.M_inv().col(i + 1);
    double lim = std::numeric_limits<double>::infinity();
    for (int j = 0; j < 4; ++j) {
      if (c[j] == 0.0) continue;
      // |tau| c_j must keep s_h,j within [0, s_max] for both signs of tau.
      lim = std::min(lim, std::min(ctx.mixer.s_max() - s_hover[j], s_hover[j]) / std::abs(c[j]));
    }
    tau_max_Nm_[i] = std::max(lim, 0.0);
  }
}

void CascadedPidController::reset(const awquad::model::RigidBodyState&) {
  vel_i_W_.setZero();
  rate_i_B_.setZero();
  e_rate_last_B_.setZero();
  have_last_ = false;
  saturated_last_ = false;
  out_ = awquad::control::ControlOutput{};
}

void CascadedPidController::commit(const awquad::actuation::ActuatorOutput& act) {
  saturated_last_ = act.any_rotor_saturated;
}

const awquad::control::ControlOutput& CascadedPidController::step(
    const awquad::control::ControlInput& in) {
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

  // 2. Thrust vector: m (g e3 - a_d) = T b3 (eq. 3 without wind). Limit the tilt by scaling
  //    the horizontal part, keep at least some upward thrust.
  Vec3 f = Vec3(0.0, 0.0, g_) - a_d;  // T/m b3: along the body z axis (down), f.z() > 0
  f.z() = std::max(f.z(), 0.2 * g_);
  const double horiz = std::hypot(f.x(), f.y());
  const double horiz_max = f.z() * std::tan(tilt_max_rad_);
  if (horiz > horiz_max) {
    f.x() *= horiz_max / horiz;
    f.y() *= horiz_max / horiz;
  }
  // b3 is the body z axis in W (down through the rotors' thrust reversed): thrust acts along -b3.
  const Vec3 b3_d = f.normalized();
  // Collective thrust: the component of the required force along the current body axis.
  double T = mass_kg_ * f.dot(R.col(2));
  T = std::clamp(T, 0.0, T_max_N_);

  // 3. Attitude P: desired attitude from b3_d and yaw 0, error as a quaternion.
  const Vec3 b1_c(1.0, 0.0, 0.0);
  const Vec3 b2_d = b3_d.cross(b1_c).normalized();
  const Vec3 b1_d = b2_d.cross(b3_d);
  Mat3 R_d;
  R_d.col(0) = b1_d;
  R_d.col(1) = b2_d;
  R_d.col(2) = b3_d;
  const awquad::Quat q_err = awquad::Quat(R.transpose() * R_d).normalized();  // body -> desired
  const double sgn = q_err.w() >= 0.0 ? 1.0 : -1.0;
  Vec3 omega_d = 2.0 * kp_att_ * sgn * q_err.vec();
  omega_d = omega_d.cwiseMax(-rate_max_).cwiseMin(rate_max_);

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

  out_.u_cmd << T, tau;
  out_.u_nominal = out_.u_cmd;
  out_.omega_d_B = omega_d;
  out_.e_omega_B = -e_rate;
  out_.vel_d_W = in.vel_c_W;
  out_.e_w = -e_v.z();
  return out_;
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
