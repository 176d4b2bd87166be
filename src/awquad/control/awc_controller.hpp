#pragma once
/// @file The paper's controller (Section III-A and III-C): the AWC-based guidance-to-torque
/// controller, one implementation of control::Controller (registered as "awc", the default).
///
/// One call to step() takes the measured state and the guidance velocity command (eq. 45) and
/// returns the commanded thrust and torques (eqs. 9 and 27) with every intermediate signal
/// (for the trace). The controller runs at a fixed rate; its outputs are held (zero-order
/// hold) by the simulation until the next call.
#include <numbers>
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
  /// (eq. 45). Advances the internal filters by one control period. in.accel_meas_W is used
  /// only with measured_acceleration.
  const ControlOutput& step(const ControlInput& in) override;
  /// step(in) into out, without the copy (every field of out written).
  void step_into(const ControlInput& in, ControlOutput& out) override;
  /// step() without a time (the law does not use it).
  const ControlOutput& step(const model::RigidBodyState& x, const Vec3& vel_c_W,
                            const Vec3& accel_meas_W = Vec3::Zero());
  /// The same with the attitude of x given: R = x.R_WB(), Phi = euler_from_rotation(R)
  /// (ControlInput::R_WB, ::Phi; the same result as step(x, ...)).
  const ControlOutput& step_at(const model::RigidBodyState& x, const Mat3& R, const Vec3& Phi,
                               const Vec3& vel_c_W, const Vec3& accel_meas_W);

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
  ControlOutput out_;      ///< what step() returns

  /// The control law: one step at (x, R, Phi) into o.
  void step_at_into(const model::RigidBodyState& x, const Mat3& R, const Vec3& Phi,
                    const Vec3& vel_c_W, const Vec3& accel_meas_W, ControlOutput& o);
};

const char* to_string(AttitudeDerivatives d);
const char* to_string(ModelThrust t);
const char* to_string(AwcLoop l);
const char* to_string(AwcLoopSolution s);

}  // namespace awquad::control
