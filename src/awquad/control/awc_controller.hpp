#pragma once
/// @file The paper's controller (Section III-A and III-C): the AWC-based guidance-to-torque
/// controller, one implementation of control::Controller (registered as "awc", the default).
///
/// One call to step() takes the measured state and the guidance velocity command (eq. 45) and
/// writes the commanded thrust and torques (eqs. 9 and 27) with every intermediate signal
/// (for the trace). The controller runs at a fixed rate; its outputs are held (zero-order
/// hold) by the simulation until the next call.
#include <cstddef>
#include <numbers>
#include <span>
#include <string>

#include "awquad/actuation/mixer.hpp"
#include "awquad/control/awc.hpp"
#include "awquad/control/controller.hpp"
#include "awquad/control/linear_filter.hpp"
#include "awquad/math/params.hpp"
#include "awquad/model/rigid_body.hpp"

namespace awquad::control {

/// Gains of Section IV (paper_notes §3). K_w of eq. (51) is read as K_omega of eq. (27).
struct Gains {
  Vec3 K_omega{0.9605, 0.9605, 0.9605};  ///< attitude-rate gains K_omega_i of eq. (9) [N m s/rad]
  Vec3 K_a{1.0, 1.0, 1.0};               ///< attitude AWC gains K_a_i of eq. (9) [-]
  double K_w = 0.9019;                   ///< z-velocity gain K_omega of eq. (27) and K_w of (51) [1/s]
  double K_abar = 1.0;                   ///< thrust AWC gain of eq. (27) [-]
  double K_u = 1.0;                      ///< x-velocity gain of eq. (51) [1/s]
  double K_v = 1.0;                      ///< y-velocity gain of eq. (51) [1/s]
  Vec3 K_Phi{1.0, 1.0, 1.0};             ///< attitude-angle gains K_Phi of eq. (52) [1/s]

  /// The [gains] keys (math/params.hpp).
  static constexpr auto fields() {
    using G = Gains;
    return std::tuple{
        field("K_omega", &G::K_omega, "N m s/rad", Range::closed(1e-9, 1e6),
              "attitude-rate gains of eq. (9)"),
        field("K_a", &G::K_a, "1", Range::closed(0.0, 1e6), "attitude AWC gains of eq. (9)"),
        field("K_w", &G::K_w, "1/s", Range::closed(1e-9, 1e6),
              "z-velocity gain: K_omega of eq. (27), K_w of eq. (51)"),
        field("K_abar", &G::K_abar, "1", Range::closed(0.0, 1e6), "thrust AWC gain of eq. (27)"),
        field("K_u", &G::K_u, "1/s", Range::closed(0.0, 1e6), "x-velocity gain of eq. (51)"),
        field("K_v", &G::K_v, "1/s", Range::closed(0.0, 1e6), "y-velocity gain of eq. (51)"),
        field("K_Phi", &G::K_Phi, "1/s", Range::closed(0.0, 1e6),
              "attitude-angle gains of eq. (52)"),
    };
  }

  void validate(const std::string& prefix = "gains") const;
  /// K_A = diag(K_abar, K_a1, K_a2, K_a3) in channel order [T, tau1, tau2, tau3].
  Vec4 K_A() const { return {K_abar, K_a.x(), K_a.y(), K_a.z()}; }
};

/// Where Phi_d_dot and Phi_d_ddot come from (paper_notes §4).
enum class AttitudeDerivatives {
  Analytic,       ///< differentiate eq. (51) through the reference model, as in [14]
  CommandFilter,  ///< second-order command filter on Phi_d
};

/// Which thrust drives the model acceleration/jerk used by the analytic derivatives.
enum class ModelThrust {
  Commanded,  ///< T_beta + T_C of this step plus the AWC term T_A held from the last step
  Achieved,   ///< the thrust achieved by the rotors over the last step
};

/// How the AWC algebraic loop is closed (paper_notes §5).
enum class AwcLoop {
  Exact,           ///< solve u = u0 - K_A Dz(u) exactly
  OneSampleDelay,  ///< u = u0 - K_A Dz_{k-1}, Dz of the previous control step
};

struct ControllerConfig {
  Gains gains;
  int reference_order = 4;            ///< order n of the reference model a^n/(s+a)^n [-]
  double reference_pole = 10.0;       ///< a [rad/s]; default chosen from case 1 (docs/reproduction.md)
  AttitudeDerivatives derivatives = AttitudeDerivatives::Analytic;
  ModelThrust model_thrust = ModelThrust::Commanded;
  double command_filter_wn = 40.0;    ///< natural frequency of the Phi_d command filter [rad/s]
  double command_filter_zeta = 1.0;   ///< damping of the Phi_d command filter [-]
  double psi_d = 0.0;                 ///< desired yaw [rad] (the paper: 0)
  AwcLoop awc_loop = AwcLoop::Exact;
  /// Analytic derivatives only: take the acceleration from an ideal accelerometer (the
  /// plant's true acceleration, wind included: what [14]'s EKF supplies) instead of the thrust
  /// model; the jerk still comes from the model. Default false (the paper read literally).
  bool measured_acceleration = false;

  /// The [controller] keys of the paper controller (math/params.hpp); `gains` is [gains].
  static constexpr auto fields() {
    using C = ControllerConfig;
    using D = AttitudeDerivatives;
    return std::tuple{
        field("reference_order", &C::reference_order, "1",
              Range::closed(1.0, static_cast<double>(kMaxFilterOrder)),
              "order n of the velocity reference model a^n/(s+a)^n"),
        field("reference_pole", &C::reference_pole, "rad/s", Range::closed(1e-3, 1e4),
              "a: all n poles at -a"),
        choice("derivatives", &C::derivatives, "how Phi_d_dot and Phi_d_ddot are obtained",
               {{"analytic", D::Analytic}, {"command_filter", D::CommandFilter}}),
        choice("model_thrust", &C::model_thrust, "the thrust of the model acceleration and jerk",
               {{"commanded", ModelThrust::Commanded}, {"achieved", ModelThrust::Achieved}}),
        field("command_filter_wn", &C::command_filter_wn, "rad/s", Range::closed(1e-3, 1e4),
              "natural frequency of the Phi_d command filter"),
        field("command_filter_zeta", &C::command_filter_zeta, "1", Range::closed(0.05, 10.0),
              "damping of the Phi_d command filter"),
        field("psi_d", &C::psi_d, "rad", Range::closed(-std::numbers::pi, std::numbers::pi),
              "desired yaw of eq. (52)"),
        choice("awc_loop", &C::awc_loop, "how the AWC algebraic loop is closed",
               {{"exact", AwcLoop::Exact}, {"one_sample_delay", AwcLoop::OneSampleDelay}}),
        field("measured_acceleration", &C::measured_acceleration,
              "analytic derivatives: the acceleration from an ideal accelerometer"),
    };
  }

  void validate(const std::string& prefix = "controller") const;
};

// clang-format off
/// The paper controller's signals, in declaration order, as X(name, unit): the trace's
/// "reference" and "awc" columns of the same names (sim/trace.hpp) and the errors the
/// Remark 1/2 regime checks read (e_w, e_omega1..3). Section III-A and III-C.
#define AWQUAD_PAPER_SIGNALS(X) \
  X(u_d, "m/s") X(v_d, "m/s") X(w_d, "m/s")                       /* reference (u_d, v_d, w_d) */ \
  X(u_d_dot, "m/s^2") X(v_d_dot, "m/s^2") X(w_d_dot, "m/s^2")     /* their derivatives */ \
  X(phi_d, "rad") X(theta_d, "rad") X(psi_d, "rad")               /* Phi_d entering eq. (52) */ \
  X(phi_d_dot, "rad/s") X(theta_d_dot, "rad/s") X(psi_d_dot, "rad/s") \
  X(phi_d_ddot, "rad/s^2") X(theta_d_ddot, "rad/s^2") X(psi_d_ddot, "rad/s^2") \
  X(omega1_d, "rad/s") X(omega2_d, "rad/s") X(omega3_d, "rad/s")  /* omega_d_B, eq. (52) */ \
  X(omega1_d_dot, "rad/s^2") X(omega2_d_dot, "rad/s^2") X(omega3_d_dot, "rad/s^2") \
  X(T_nom, "N") X(tau1_nom, "N*m") X(tau2_nom, "N*m") X(tau3_nom, "N*m")      /* u0 */ \
  X(T_beta, "N") X(tau1_beta, "N*m") X(tau2_beta, "N*m") X(tau3_beta, "N*m")  /* beta */ \
  X(T_A, "N") X(tau1_A, "N*m") X(tau2_A, "N*m") X(tau3_A, "N*m")  /* u_cmd - u0, eqs. (9), (27) */ \
  X(T_model, "N")                         /* thrust of the model acceleration */ \
  X(e_w, "m/s")                           /* w - w_d */ \
  X(e_omega1, "rad/s") X(e_omega2, "rad/s") X(e_omega3, "rad/s")  /* omega - omega_d */
// clang-format on

/// Indices of the paper controller's signals in ControlOutput::signal (paper_signal::T_beta
/// ...; a vector quantity's components are consecutive: u_d, v_d, w_d is vel_d_W).
namespace paper_signal {
#define AWQUAD_PAPER_SIGNAL_INDEX(name, unit) name,
enum : std::size_t { AWQUAD_PAPER_SIGNALS(AWQUAD_PAPER_SIGNAL_INDEX) count };
#undef AWQUAD_PAPER_SIGNAL_INDEX
}  // namespace paper_signal

/// The paper controller's declared signals (AwcController::signals()), in index order.
std::span<const SignalSpec> paper_signals();

/// The paper's controller. Settings: the scenario's [controller] and [gains] sections.
class AwcController final : public Controller {
 public:
  /// Built for a case: ctx.awc turns the AWC terms on, ctx.saturation says a deadzone exists
  /// (without it the AWC terms are identically zero), and without ctx.exact_awc_loop (an
  /// allocator other than clip) the AWC loop is closed with the one-sample delay whatever
  /// cfg.awc_loop says (docs/models.md).
  AwcController(const ControllerContext& ctx, const ControllerConfig& cfg);
  /// The same, with the clip allocator and its own mixer for vp.
  AwcController(const model::VehicleParams& vp, const ControllerConfig& cfg, double dt_control_s,
                bool awc_active, bool saturation);

  /// Filters start at rest at the given velocity; Phi_d filter at the current attitude.
  void reset(const model::RigidBodyState& x0) override;

  /// One control step at the measured state in.x with the guidance command in.vel_c_W
  /// (eq. 45), into out (every field written). Advances the internal filters by one control
  /// period. Uses in.R_WB and in.Phi when given (else converts in.x.q_WB); in.accel_meas_W
  /// only with measured_acceleration; in.t_s not at all (the law is time-invariant).
  void step(const ControlInput& in, ControlOutput& out) override;

  /// The paper's signals (paper_signals()).
  std::span<const SignalSpec> signals() const override { return paper_signals(); }
  /// How the last step closed its AWC loop (Unsaturated when the AWC terms are off).
  AwcLoopSolution last_awc_loop_solution() const { return awc_how_; }

  /// Tells the controller what the rotors achieved for its last command (for the achieved
  /// model thrust and the one-sample-delay AWC).
  void commit(const actuation::ActuatorOutput& act) override;
  /// static_awc when the case turns the AWC terms on (ctx.awc), else none.
  AntiWindup antiwindup_applied() const override {
    return awc_active_ ? AntiWindup::StaticAwc : AntiWindup::None;
  }

  const actuation::Mixer& mixer() const { return mixer_; }
  /// The settings in force (awc_loop as closed for this case).
  const ControllerConfig& config() const { return cfg_; }

 private:
  model::VehicleParams vp_;
  ControllerConfig cfg_;
  actuation::Mixer mixer_;
  bool awc_active_;
  bool saturation_;
  CompanionFilter ref_[3];
  CompanionFilter att_filter_[3];
  bool have_last_ = false;
  double T_app_last_ = 0.0;
  double T_A_last_ = 0.0;
  Vec3 tau_app_last_ = Vec3::Zero();
  Vec4 dz_last_ = Vec4::Zero();
  double T_A_step_ = 0.0;  ///< T_A of the last step's output (commit() keeps it)
  AwcLoopSolution awc_how_ = AwcLoopSolution::Unsaturated;  ///< the last step's
};

const char* to_string(AttitudeDerivatives d);
const char* to_string(ModelThrust t);
const char* to_string(AwcLoop l);
const char* to_string(AwcLoopSolution s);

}  // namespace awquad::control
