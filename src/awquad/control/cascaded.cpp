#include "awquad/control/cascaded.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "awquad/control/awc.hpp"
#include "awquad/control/awc_controller.hpp"
#include "awquad/math/error.hpp"

namespace awquad::control {

const char* antiwindup_name(AntiWindup a) {
  switch (a) {
    case AntiWindup::None: return "none";
    case AntiWindup::Clamping: return "clamping";
    case AntiWindup::BackCalculation: return "back_calculation";
    case AntiWindup::StaticAwc: return "static_awc";
    case AntiWindup::Mraw: return "mraw";
  }
  return "?";
}

double integrate_conditional(double I, double ki_e, double d, double I_max, double dt) {
  const bool pushes_further = d != 0.0 && ki_e * d > 0.0;
  const double next = pushes_further ? I : I + dt * ki_e;
  return std::clamp(next, -I_max, I_max);
}

CascadeLimits cascade_limits(const actuation::Mixer& mixer, double mass_kg, double gravity,
                             double thrust_limit) {
  CascadeLimits lim;
  const int n = mixer.rotor_count();
  RotorVec s_full = RotorVec::Zero();
  s_full.head(n).setConstant(mixer.s_max());
  lim.thrust_max_N = thrust_limit * mixer.channels(s_full)[0];
  // Per torque axis: s = s_hover + tau c_i must stay in [0, s_max] for both signs of tau.
  const RotorVec s_hover = mixer.mix(Vec4(mass_kg * gravity, 0.0, 0.0, 0.0));
  for (int i = 0; i < 3; ++i) {
    const RotorVec c = mixer.effectiveness_inverse().col(i + 1);
    double l = std::numeric_limits<double>::infinity();
    for (int j = 0; j < n; ++j) {
      if (c[j] == 0.0) continue;
      l = std::min(l, std::min(mixer.s_max() - s_hover[j], s_hover[j]) / std::abs(c[j]));
    }
    lim.torque_max_Nm[i] = std::max(l, 0.0);
  }
  return lim;
}

Vec3 specific_force_limited(const Vec3& a_W, double gravity, double tilt_max_rad,
                            double min_up_fraction) {
  Vec3 f = Vec3(0.0, 0.0, gravity) - a_W;  // T/m b3 (b3 = body z, down): f.z() > 0 lifts
  f.z() = std::max(f.z(), min_up_fraction * gravity);
  const double horiz = std::hypot(f.x(), f.y());
  const double horiz_max = f.z() * std::tan(tilt_max_rad);
  if (horiz > horiz_max) {
    f.x() *= horiz_max / horiz;
    f.y() *= horiz_max / horiz;
  }
  return f;
}

Mat3 desired_attitude(const Vec3& b3_d_W) {
  const Vec3 b1_c(1.0, 0.0, 0.0);
  const Vec3 b2_d = b3_d_W.cross(b1_c).normalized();
  const Vec3 b1_d = b2_d.cross(b3_d_W);
  Mat3 R_d;
  R_d.col(0) = b1_d;
  R_d.col(1) = b2_d;
  R_d.col(2) = b3_d_W;
  return R_d;
}

Vec3 attitude_rate_command(const Mat3& R_WB, const Vec3& b3_d_W, double kp_att, double rate_max) {
  const Mat3 R_d = desired_attitude(b3_d_W);
  const Quat q_err = Quat(R_WB.transpose() * R_d).normalized();  // body -> desired
  const double sgn = q_err.w() >= 0.0 ? 1.0 : -1.0;
  const Vec3 omega_d = 2.0 * kp_att * sgn * q_err.vec();
  return omega_d.cwiseMax(-rate_max).cwiseMin(rate_max);
}

PartSchema cascaded_schema() {
  return {
      {"kp_vel", 3.0, 0.0, 50.0, "1/s", "velocity P gain: acceleration per velocity error"},
      {"ki_vel", 1.0, 0.0, 50.0, "1/s^2", "velocity I gain (wind rejection)"},
      {"tilt_max_deg", 35.0, 1.0, 80.0, "deg", "largest tilt the velocity loop asks for"},
      {"thrust_limit", 1.0, 0.1, 1.0, "1", "largest thrust as a fraction of 4 k w_max^2 (saturating rotors only)"},
      {"kp_att", 6.0, 0.0, 100.0, "1/s", "attitude P gain: body rate per attitude error"},
      {"rate_max", 6.0, 0.1, 50.0, "rad/s", "largest commanded body rate"},
      {"kp_rate", 20.0, 0.0, 1000.0, "1/s", "rate P gain: angular acceleration per rate error"},
      {"ki_rate", 10.0, 0.0, 1000.0, "1/s^2", "rate I gain"},
      {"kd_rate", 0.05, 0.0, 10.0, "1", "rate D gain (on the rate error)"},
      {"vel_i_max", 3.0, 0.0, 50.0, "m/s^2", "clamping: velocity integrator limit"},
      {"rate_i_max", 5.0, 0.0, 1000.0, "rad/s^2", "clamping: rate integrator limit"},
      {"kt_vel", 1.0, 0.0, 1000.0, "1/s", "back_calculation: tracking gain of the velocity integrator"},
      {"kt_rate", 10.0, 0.0, 1000.0, "1/s", "back_calculation: tracking gain of the rate integrator"},
      {"mraw_decay_rate", 1.0, 0.0, 1000.0, "1/s", "mraw design: certified decay of the rate AW loop"},
      {"mraw_region_rate", 2.0, 1e-3, 1e4, "rad/s", "mraw design: certified region |x_aw| of the rate AW loop"},
      {"mraw_decay_vel", 0.5, 0.0, 1000.0, "1/s", "mraw design: certified decay of the velocity AW loop"},
      {"mraw_region_vel", 5.0, 1e-3, 1e4, "m/s", "mraw design: certified region |x_aw| of the velocity AW loop"},
      {"mraw_k_rate_1", 0.0, 0.0, 1e6, "N m s/rad", "mraw gain, roll axis (0: designed by the LMI)"},
      {"mraw_k_rate_2", 0.0, 0.0, 1e6, "N m s/rad", "mraw gain, pitch axis (0: designed by the LMI)"},
      {"mraw_k_rate_3", 0.0, 0.0, 1e6, "N m s/rad", "mraw gain, yaw axis (0: designed by the LMI)"},
      {"mraw_k_vel", 0.0, 0.0, 1e6, "1/s", "mraw gain, velocity model (0: designed by the LMI)"},
  };
}

namespace {
// clang-format off
#define AWQUAD_CASCADED_SIGNALS(X) \
  X(T_nom, "N") X(tau1_nom, "N*m") X(tau2_nom, "N*m") X(tau3_nom, "N*m") \
  X(T_A, "N") X(tau1_A, "N*m") X(tau2_A, "N*m") X(tau3_A, "N*m") \
  X(omega1_d, "rad/s") X(omega2_d, "rad/s") X(omega3_d, "rad/s") \
  X(u_d, "m/s") X(v_d, "m/s") X(w_d, "m/s") \
  X(e_w, "m/s") X(e_omega1, "rad/s") X(e_omega2, "rad/s") X(e_omega3, "rad/s") \
  X(vel_i_x, "m/s^2") X(vel_i_y, "m/s^2") X(vel_i_z, "m/s^2") \
  X(rate_i_1, "rad/s^2") X(rate_i_2, "rad/s^2") X(rate_i_3, "rad/s^2")
// clang-format on
namespace sig {
#define AWQUAD_CASCADED_SIGNAL_INDEX(name, unit) name,
enum : std::size_t { AWQUAD_CASCADED_SIGNALS(AWQUAD_CASCADED_SIGNAL_INDEX) count };
#undef AWQUAD_CASCADED_SIGNAL_INDEX
}  // namespace sig
}  // namespace

std::span<const SignalSpec> CascadedController::signals() const {
#define AWQUAD_CASCADED_SIGNAL_SPEC(name, unit) SignalSpec{#name, unit},
  static constexpr SignalSpec kSignals[] = {AWQUAD_CASCADED_SIGNALS(AWQUAD_CASCADED_SIGNAL_SPEC)};
#undef AWQUAD_CASCADED_SIGNAL_SPEC
  static_assert(std::size(kSignals) == sig::count && sig::count <= kMaxControlSignals);
  return kSignals;
}

CascadedController::CascadedController(const ControllerContext& ctx, const ControllerConfig& awc,
                                       const PartParams& p)
    : kp_vel_(p.get("kp_vel")),
      ki_vel_(p.get("ki_vel")),
      vel_i_max_(p.get("vel_i_max")),
      tilt_max_rad_(p.get("tilt_max_deg") * M_PI / 180.0),
      kp_att_(p.get("kp_att")),
      rate_max_(p.get("rate_max")),
      kp_rate_(p.get("kp_rate")),
      ki_rate_(p.get("ki_rate")),
      kd_rate_(p.get("kd_rate")),
      rate_i_max_(p.get("rate_i_max")),
      kt_vel_(p.get("kt_vel")),
      kt_rate_(p.get("kt_rate")),
      mass_kg_(ctx.vehicle.mass_kg),
      g_(ctx.vehicle.gravity),
      dt_s_(ctx.control_dt_s),
      inertia_(ctx.vehicle.inertia_diag),
      lim_(cascade_limits(ctx.mixer, ctx.vehicle.mass_kg, ctx.vehicle.gravity,
                          p.get("thrust_limit"))),
      saturation_(ctx.saturation),
      scheme_(ctx.antiwindup),
      exact_awc_loop_(ctx.exact_awc_loop && ctx.mixer.rotor_count() == model::kQuadRotorCount),
      K_A_(awc.gains.K_A()),
      mixer_(ctx.mixer) {
  mraw_.rate_Nms = Vec3(p.get("mraw_k_rate_1"), p.get("mraw_k_rate_2"), p.get("mraw_k_rate_3"));
  mraw_.vel_per_s = p.get("mraw_k_vel");
  if (scheme_ == AntiWindup::Mraw && !mraw_.designed())
    throw InputError(fmt::format(
        "controller.params.mraw_k_rate_1..3, mraw_k_vel = {}, {}, {}, {}: antiwindup \"mraw\" needs "
        "all four gains > 0: give them, or let the run design them (sim::resolve_gains solves the "
        "MRAW LMI; awquad run/paper/compare/sweep do)",
        mraw_.rate_Nms.x(), mraw_.rate_Nms.y(), mraw_.rate_Nms.z(), mraw_.vel_per_s));
}

void CascadedController::reset(const model::RigidBodyState&) {
  st_ = CascadedState{};
  e_rate_last_B_.setZero();
  have_last_ = false;
  dz_last_.setZero();
}

void CascadedController::step(const ControlInput& in, ControlOutput& out) {
  const model::RigidBodyState& x = in.x;
  const Mat3 R = x.R_WB();
  const bool mraw = scheme_ == AntiWindup::Mraw;

  // 1. Velocity PI in W (z down); with MRAW it sees the model's velocity v - x_aw and its
  //    output gets the AW term -k x_aw.
  const Vec3 v_seen = mraw ? Vec3(x.v_W - st_.mraw_vel_W) : x.v_W;
  e_vel_W_ = in.vel_c_W - v_seen;
  const Vec3 a_c = kp_vel_ * e_vel_W_ + st_.vel_i_W;
  const Vec3 a_cmd = mraw ? Vec3(a_c - mraw_.vel_per_s * st_.mraw_vel_W) : a_c;

  // 2. Specific force with the tilt limit, thrust along the current body z axis, limited to
  //    what the rotors can give when they saturate.
  f_req_ = Vec3(0.0, 0.0, g_) - a_cmd;
  f_lim_ = specific_force_limited(a_cmd, g_, tilt_max_rad_, 0.2);
  b3_d_ = f_lim_.normalized();
  T_unlimited_ = mass_kg_ * f_lim_.dot(R.col(2));
  const double T = saturation_ ? std::clamp(T_unlimited_, 0.0, lim_.thrust_max_N) : T_unlimited_;

  // 3. Attitude P.
  const Vec3 omega_d = attitude_rate_command(R, b3_d_, kp_att_, rate_max_);

  // 4. Rate PID in B; with MRAW on the model's rate omega - x_aw, AW term -k x_aw.
  const Vec3 w_seen = mraw ? Vec3(x.omega_B - st_.mraw_rate_B) : x.omega_B;
  e_rate_B_ = omega_d - w_seen;
  const Vec3 d_rate = have_last_ ? Vec3((e_rate_B_ - e_rate_last_B_) / dt_s_) : Vec3::Zero();
  e_rate_last_B_ = e_rate_B_;
  have_last_ = true;
  const Vec3 alpha_d = kp_rate_ * e_rate_B_ + st_.rate_i_B + kd_rate_ * d_rate;  // [rad/s^2]
  const Vec3 tau_c = inertia_.cwiseProduct(alpha_d) + x.omega_B.cross(inertia_.cwiseProduct(x.omega_B));
  const Vec3 tau = mraw ? Vec3(tau_c - mraw_.rate_Nms.cwiseProduct(st_.mraw_rate_B)) : tau_c;

  y_c_ << T, tau_c;
  Vec4 u0;
  u0 << T, tau;
  Vec4 u = u0;
  if (scheme_ == AntiWindup::StaticAwc && saturation_) {
    // Eqs. (9) and (27) with u0 this controller's output: u = u0 - K_A Dz(u).
    if (exact_awc_loop_) {
      const AwcLoopResult r = solve_awc_loop(mixer_, K_A_, u0);
      u = r.u;
    } else {
      u = u0 - K_A_.cwiseProduct(dz_last_);
    }
  }

  out.u_cmd = u;
  set_signal_vec4(out, sig::T_nom, y_c_);
  set_signal_vec4(out, sig::T_A, u - y_c_);
  set_signal_vec3(out, sig::omega1_d, omega_d);
  set_signal_vec3(out, sig::u_d, in.vel_c_W);
  out.signal[sig::e_w] = -e_vel_W_.z();
  set_signal_vec3(out, sig::e_omega1, -e_rate_B_);
  set_signal_vec3(out, sig::vel_i_x, st_.vel_i_W);
  set_signal_vec3(out, sig::rate_i_1, st_.rate_i_B);
}

void CascadedController::commit(const actuation::ActuatorOutput& act) {
  // The rotors' deadzone (zero unless a rotor was clipped: no rounding noise from M M^-1).
  const Vec4 dz_rotor = (saturation_ && act.any_rotor_saturated) ? act.deadzone : Vec4::Zero();
  dz_last_ = dz_rotor;
  // Velocity loop: asked-for minus achieved acceleration, a_cmd - a_ach = f_ach - f_req, with
  // the tilt limit (f_lim - f_req) and the thrust shortfall along b3_d (own limit + rotors).
  const double T_app = act.u_cmd[0] - dz_rotor[0];
  const double T_short = T_unlimited_ - T_app;
  const Vec3 d_vel = (f_lim_ - f_req_) - (T_short / mass_kg_) * b3_d_;           // [m/s^2]
  const Vec3 d_rate = dz_rotor.tail<3>().cwiseQuotient(inertia_);                 // [rad/s^2]
  if (!d_vel.isZero(0.0) || !d_rate.isZero(0.0)) ++st_.saturated_steps;

  const Vec3 ki_e_v = ki_vel_ * e_vel_W_;
  const Vec3 ki_e_r = ki_rate_ * e_rate_B_;
  for (int j = 0; j < 3; ++j) {
    double& Iv = st_.vel_i_W[j];
    double& Ir = st_.rate_i_B[j];
    switch (scheme_) {
      case AntiWindup::None:
      case AntiWindup::StaticAwc:  // (9), (27) act on the command only
        Iv = integrate_plain(Iv, ki_e_v[j], dt_s_);
        Ir = integrate_plain(Ir, ki_e_r[j], dt_s_);
        break;
      case AntiWindup::Clamping:
        Iv = integrate_conditional(Iv, ki_e_v[j], d_vel[j], vel_i_max_, dt_s_);
        Ir = integrate_conditional(Ir, ki_e_r[j], d_rate[j], rate_i_max_, dt_s_);
        break;
      case AntiWindup::BackCalculation:
        Iv = integrate_back_calculation(Iv, ki_e_v[j], d_vel[j], kt_vel_, dt_s_);
        Ir = integrate_back_calculation(Ir, ki_e_r[j], d_rate[j], kt_rate_, dt_s_);
        break;
      case AntiWindup::Mraw:
        Iv = integrate_plain(Iv, ki_e_v[j], dt_s_);
        Ir = integrate_plain(Ir, ki_e_r[j], dt_s_);
        st_.mraw_vel_W[j] = mraw_state_step(st_.mraw_vel_W[j], 1.0, mraw_.vel_per_s, d_vel[j], dt_s_);
        st_.mraw_rate_B[j] = mraw_state_step(st_.mraw_rate_B[j], 1.0 / inertia_[j],
                                             mraw_.rate_Nms[j], dz_rotor[j + 1], dt_s_);
        break;
    }
  }
}

}  // namespace awquad::control
