#include "awquad/control/awc_controller.hpp"

#include <cmath>

#include "awquad/control/laws.hpp"
#include "awquad/math/error.hpp"
#include "awquad/math/small_products.hpp"

namespace awquad::control {

void Gains::validate(const std::string& p) const { validate_fields(*this, p); }

void ControllerConfig::validate(const std::string& p) const {
  gains.validate("gains");
  validate_fields(*this, p);
  if (derivatives == AttitudeDerivatives::Analytic && reference_order < 3)
    throw InputError(p + ".reference_order = " + std::to_string(reference_order) +
                     ": the analytic attitude derivatives need the third derivative of the "
                     "reference velocity, so expected an order >= 3 (or derivatives = "
                     "\"command_filter\")");
}

std::span<const SignalSpec> paper_signals() {
#define AWQUAD_PAPER_SIGNAL_SPEC(name, unit) SignalSpec{#name, unit},
  static constexpr SignalSpec kSignals[] = {AWQUAD_PAPER_SIGNALS(AWQUAD_PAPER_SIGNAL_SPEC)};
#undef AWQUAD_PAPER_SIGNAL_SPEC
  static_assert(std::size(kSignals) == paper_signal::count &&
                paper_signal::count <= kMaxControlSignals);
  return kSignals;
}

namespace {
ControllerConfig config_for_case(const ControllerConfig& cfg, bool exact_awc_loop) {
  ControllerConfig c = cfg;
  // The exact solve assumes rotor-by-rotor clipping: another allocator closes the loop with
  // the one-sample delay (docs/models.md).
  if (!exact_awc_loop) c.awc_loop = AwcLoop::OneSampleDelay;
  return c;
}
}  // namespace

AwcController::AwcController(const ControllerContext& ctx, const ControllerConfig& cfg)
    : vp_(ctx.vehicle),
      cfg_(config_for_case(
          cfg, ctx.exact_awc_loop && ctx.mixer.rotor_count() == model::kQuadRotorCount)),
      mixer_(ctx.mixer),
      awc_active_(ctx.awc),
      saturation_(ctx.saturation) {
  for (int i = 0; i < 3; ++i) {
    ref_[i] = CompanionFilter::repeated_pole(cfg_.reference_order, cfg_.reference_pole,
                                             ctx.control_dt_s);
    att_filter_[i] = CompanionFilter::second_order(cfg_.command_filter_wn,
                                                   cfg_.command_filter_zeta, ctx.control_dt_s);
  }
}

AwcController::AwcController(const model::VehicleParams& vp, const ControllerConfig& cfg,
                             double dt_control_s, bool awc_active, bool saturation)
    : AwcController(ControllerContext{vp, actuation::Mixer(vp), dt_control_s, saturation,
                                      awc_active, /*exact_awc_loop=*/true},
                    cfg) {}

void AwcController::reset(const model::RigidBodyState& x0) {
  const Vec3 Phi = x0.euler();
  for (int i = 0; i < 3; ++i) {
    ref_[i].reset(x0.v_W[i]);
    att_filter_[i].reset(i == 2 ? cfg_.psi_d : Phi[i]);
  }
  have_last_ = false;
  T_app_last_ = T_A_last_ = 0.0;
  tau_app_last_.setZero();
  dz_last_.setZero();
  T_A_step_ = 0.0;
  awc_how_ = AwcLoopSolution::Unsaturated;
}

void AwcController::commit(const actuation::ActuatorOutput& act) {
  have_last_ = true;
  T_app_last_ = act.u_app[0];
  T_A_last_ = T_A_step_;
  tau_app_last_ = act.u_app.tail<3>();
  dz_last_ = act.deadzone;
}

void AwcController::step(const ControlInput& in, ControlOutput& o) {
  // The attitude of in.x: the caller's conversion when given (ClosedLoop's), else our own.
  Mat3 R_own;
  Vec3 Phi_own;
  const bool given = in.R_WB && in.Phi;
  if (!given) {
    R_own = in.x.R_WB();
    Phi_own = euler_from_rotation(R_own);
  }
  const Mat3& R = given ? *in.R_WB : R_own;
  const Vec3& Phi = given ? *in.Phi : Phi_own;
  const model::RigidBodyState& x = in.x;
  const Vec3& vel_c_W = in.vel_c_W;
  const Vec3& accel_meas_W = in.accel_meas_W;
  const Gains& G = cfg_.gains;
  const double m = vp_.mass_kg, g = vp_.gravity;
  // The trigonometry of Phi (psi's read off R), shared by every Q, Q^-1, Q_dot and by (27),
  // (51) below.
  const EulerTrig trig = EulerTrig::of_rotation(R, Phi);
  const Mat3 Q_inv = euler_rate_map_Q_inv(trig);
  const Vec3 Phi_dot = mat3_times(Q_inv, x.omega_B);  // eq. (8)

  // Reference model outputs (u_d, v_d, w_d) and derivatives at t_k (Section III-C, [14]).
  double yd[3][4];
  const int n_der = std::min(cfg_.reference_order, 3);
  if (n_der == 3) {  // every order >= 3 (the analytic derivatives): read the states directly
    for (int i = 0; i < 3; ++i) ref_[i].derivatives(vel_c_W[i], yd[i]);
  } else {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 4; ++j) yd[i][j] = j <= n_der ? ref_[i].derivative(j, vel_c_W[i]) : 0.0;
  }
  Vec3 vel_d_W, vel_d_dot_W;
  for (int i = 0; i < 3; ++i) {
    vel_d_W[i] = yd[i][0];
    vel_d_dot_W[i] = yd[i][1];
  }
  set_signal_vec3(o, paper_signal::u_d, vel_d_W);
  set_signal_vec3(o, paper_signal::u_d_dot, vel_d_dot_W);
  const Vec3 e_v = x.v_W - vel_d_W;
  const double e_w = e_v.z();
  o.signal[paper_signal::e_w] = e_w;

  // Thrust law (27), nominal terms, with its exact time derivative (for the model jerk).
  const double cf = trig.cos_phi, sf = trig.sin_phi;
  const double ct = trig.cos_theta, st = trig.sin_theta;
  const double cc = cf * ct;
  const ThrustLawTerms<double> T_terms = thrust_law_eq27(m, g, yd[2][1], e_w, cc, G.K_w);
  const double T_nom = T_terms.T_beta + T_terms.T_C;

  // Model thrust and acceleration/jerk (paper_notes §4; docs/paper_map.md).
  double T_model = T_nom;
  if (have_last_)
    T_model = cfg_.model_thrust == ModelThrust::Commanded ? T_nom + T_A_last_ : T_app_last_;
  o.signal[paper_signal::T_model] = T_model;
  const Vec3 b3_W = R.col(2);  // body z axis in W
  const Vec3 a_model = cfg_.measured_acceleration && have_last_
                           ? accel_meas_W
                           : Vec3(Vec3(0, 0, g) - (T_model / m) * b3_W);
  const Jet2 cc_jet(cc, -sf * ct * Phi_dot.x() - cf * st * Phi_dot.y());
  const Jet2 e_w_jet(e_w, a_model.z() - yd[2][1]);
  const Jet2 wdd_jet(yd[2][1], yd[2][2]);
  const ThrustLawTerms<Jet2> T_jet = thrust_law_eq27<Jet2>(m, g, wdd_jet, e_w_jet, cc_jet, G.K_w);
  const double T_dot = (T_jet.T_beta + T_jet.T_C).d1;  // d/dt of the nominal law, as in [14]
  // d/dt (R e3) = R (omega x e3) = R (omega_y, -omega_x, 0): the two columns that meet the
  // nonzero entries (the third adds a zero product: the same value, up to the sign of a zero).
  const Vec3 b3_dot_W = R.col(0) * x.omega_B.y() - R.col(1) * x.omega_B.x();
  const Vec3 j_model = -(T_dot * b3_W + T_model * b3_dot_W) / m;

  // Desired attitude (51) and its derivatives.
  const double K_vel[3] = {G.K_u, G.K_v, G.K_w};
  Vec3 Phi_d, Phi_d_dot, Phi_d_ddot;
  if (cfg_.derivatives == AttitudeDerivatives::Analytic) {
    Jet2 alpha[3];
    for (int i = 0; i < 3; ++i)
      alpha[i] = Jet2(yd[i][1] - K_vel[i] * e_v[i], yd[i][2] - K_vel[i] * (a_model[i] - yd[i][1]),
                      yd[i][3] - K_vel[i] * (j_model[i] - yd[i][2]));
    // psi_ddot from the rigid-body model with the torques applied over the last step:
    // Phi_ddot = Q^-1 (omega_dot - Q_dot Phi_dot), omega_dot from eq. (4).
    double psi_ddot = 0.0;
    if (have_last_) {
      const Vec3 omega_dot = model::angular_acceleration_eq4(vp_, x.omega_B, tau_app_last_);
      const Mat3 Q_dot = euler_rate_map_Q_dot(trig, Phi_dot);
      psi_ddot = mat3_times(Q_inv, omega_dot - mat3_times(Q_dot, Phi_dot)).z();
    }
    const Jet2 psi(Phi.z(), Phi_dot.z(), psi_ddot);
    const RollPitch<Jet2> rp = desired_roll_pitch_eq51(
        alpha[0], alpha[1], alpha[2], cos_given(psi, trig.sin_psi, trig.cos_psi),
        sin_given(psi, trig.sin_psi, trig.cos_psi), g);
    Phi_d = Vec3(rp.phi_d.v, rp.theta_d.v, cfg_.psi_d);
    Phi_d_dot = Vec3(rp.phi_d.d1, rp.theta_d.d1, 0.0);
    Phi_d_ddot = Vec3(rp.phi_d.d2, rp.theta_d.d2, 0.0);
  } else {
    double alpha[3];
    for (int i = 0; i < 3; ++i) alpha[i] = yd[i][1] - K_vel[i] * e_v[i];
    const RollPitch<double> rp =
        desired_roll_pitch_eq51(alpha[0], alpha[1], alpha[2], trig.cos_psi, trig.sin_psi, g);
    const Vec3 raw(rp.phi_d, rp.theta_d, cfg_.psi_d);
    for (int i = 0; i < 3; ++i) {
      Phi_d[i] = att_filter_[i].derivative(0, raw[i]);
      Phi_d_dot[i] = att_filter_[i].derivative(1, raw[i]);
      Phi_d_ddot[i] = att_filter_[i].derivative(2, raw[i]);
      att_filter_[i].advance(raw[i]);
    }
  }

  // Desired angular velocity (52) and its true derivative.
  set_signal_vec3(o, paper_signal::phi_d, Phi_d);
  set_signal_vec3(o, paper_signal::phi_d_dot, Phi_d_dot);
  set_signal_vec3(o, paper_signal::phi_d_ddot, Phi_d_ddot);
  const Vec3 omega_d_B = desired_angular_velocity_eq52(Phi, trig, Phi_d, Phi_d_dot, G.K_Phi);
  const Vec3 omega_d_dot_B =
      desired_angular_acceleration_eq52(Phi, trig, Phi_dot, Phi_d, Phi_d_dot, Phi_d_ddot, G.K_Phi);
  set_signal_vec3(o, paper_signal::omega1_d, omega_d_B);
  set_signal_vec3(o, paper_signal::omega1_d_dot, omega_d_dot_B);
  set_signal_vec3(o, paper_signal::e_omega1, x.omega_B - omega_d_B);

  // Attitude law (9), nominal terms.
  const AttitudeLawTerms tau =
      attitude_law_eq9(vp_.inertia_diag, x.omega_B, omega_d_B, omega_d_dot_B, G.K_omega);
  Vec4 beta, u_nominal;
  beta << T_terms.T_beta, tau.tau_beta;
  u_nominal << T_nom, tau.tau_beta + tau.tau_C;
  set_signal_vec4(o, paper_signal::T_beta, beta);
  set_signal_vec4(o, paper_signal::T_nom, u_nominal);

  // AWC terms T_A, tau_A (eqs. 9, 27): an algebraic loop.
  awc_how_ = AwcLoopSolution::Unsaturated;
  if (awc_active_ && saturation_) {
    const Vec4 K_A = G.K_A();
    if (cfg_.awc_loop == AwcLoop::Exact) {
      const AwcLoopResult r = solve_awc_loop(mixer_, K_A, u_nominal);
      o.u_cmd = r.u;
      awc_how_ = r.how;
    } else {
      o.u_cmd = u_nominal - K_A.cwiseProduct(dz_last_);
    }
  } else {
    o.u_cmd = u_nominal;
  }
  const Vec4 u_awc = o.u_cmd - u_nominal;
  set_signal_vec4(o, paper_signal::T_A, u_awc);
  T_A_step_ = u_awc[0];

  for (int i = 0; i < 3; ++i) ref_[i].advance(vel_c_W[i]);
}

const char* to_string(AttitudeDerivatives d) {
  return d == AttitudeDerivatives::Analytic ? "analytic" : "command_filter";
}
const char* to_string(ModelThrust t) { return t == ModelThrust::Commanded ? "commanded" : "achieved"; }
const char* to_string(AwcLoop l) { return l == AwcLoop::Exact ? "exact" : "one_sample_delay"; }
const char* to_string(AwcLoopSolution s) {
  switch (s) {
    case AwcLoopSolution::Unsaturated: return "unsaturated";
    case AwcLoopSolution::ClosedForm: return "closed_form";
    case AwcLoopSolution::ActiveSet: return "active_set";
    case AwcLoopSolution::Enumerated: return "enumerated";
    case AwcLoopSolution::NoSolution: return "no_solution";
  }
  return "?";
}

}  // namespace awquad::control
