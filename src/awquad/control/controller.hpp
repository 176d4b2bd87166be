#pragma once
/// @file The controller interface: what the closed loop asks of any controller (the paper's
/// AWC controller, control::AwcController, is one implementation; docs/architecture.md,
/// "Extending awquad", shows how to write and register another).
///
/// Once per control period the loop calls step() with the measured state and the guidance
/// velocity command, applies the u_cmd = [T, tau1, tau2, tau3] it wrote through the allocator
/// and the rotors (held over the period: zero-order hold), then tells the controller what the
/// rotors achieved with commit(). reset() starts a new run. step() and commit() must not
/// allocate (the loop is allocation-free per step; Stepping.StepAllocatesNothing).
#include <array>
#include <cstddef>
#include <span>

#include "awquad/actuation/mixer.hpp"
#include "awquad/control/antiwindup.hpp"
#include "awquad/control/awc.hpp"
#include "awquad/model/rigid_body.hpp"
#include "awquad/model/vehicle_params.hpp"

namespace awquad::control {

/// What a controller is given at control step k. SI units, W z down.
struct ControlInput {
  double t_s = 0.0;                  ///< t_k = k / control_rate [s]
  model::RigidBodyState x;           ///< the state the vehicle knows (true or noisy) at t_k
  Vec3 vel_c_W = Vec3::Zero();       ///< guidance velocity command, e.g. eq. (45) [m/s]
  Vec3 accel_meas_W = Vec3::Zero();  ///< ideal accelerometer: the plant's acceleration [m/s^2]
  /// Optional, both or neither: the attitude of x as R_WB = x.q_WB.toRotationMatrix() and
  /// Phi = euler_from_rotation(*R_WB), when the caller has computed them (ClosedLoop does, once
  /// per step), valid during step(). A controller may use them instead of converting x.q_WB
  /// again (the same values); nullptr: convert x itself.
  const Mat3* R_WB = nullptr;
  const Vec3* Phi = nullptr;
};

/// A signal a controller declares, in the spirit of an output port: one value per control
/// step, with a name and a unit. The loop's observers see every declared signal
/// (sim::StepView::signal); the trace's "reference" and "awc" columns and the Remark 1/2
/// regime checks read the paper controller's signals by name (control::paper_signals()).
struct SignalSpec {
  const char* name;  ///< a safe name, unique among the controller's signals
  const char* unit;  ///< SI unit ("m/s", "N*m", ...); "1" for dimensionless
};

/// The most signals one controller may declare.
inline constexpr std::size_t kMaxControlSignals = 48;

/// What a controller returns for one control step: the command, which drives the vehicle,
/// and the values of the signals it declares (Controller::signals()), nothing else.
struct ControlOutput {
  Vec4 u_cmd = Vec4::Zero();  ///< commanded [T, tau1, tau2, tau3] incl. AWC terms [N, N m]
  /// signal[i] is the value of the controller's signals()[i] at this step; the entries past
  /// the declared ones are unused (0).
  std::array<double, kMaxControlSignals> signal{};
};

/// Signals first .. first + 2 of out as a vector (e.g. three components of one quantity).
inline Vec3 signal_vec3(const ControlOutput& out, std::size_t first) {
  return {out.signal[first], out.signal[first + 1], out.signal[first + 2]};
}
/// Signals first .. first + 3 of out as a vector.
inline Vec4 signal_vec4(const ControlOutput& out, std::size_t first) {
  return {out.signal[first], out.signal[first + 1], out.signal[first + 2], out.signal[first + 3]};
}
/// Writes v into signals first .. first + 2 of out.
inline void set_signal_vec3(ControlOutput& out, std::size_t first, const Vec3& v) {
  for (int i = 0; i < 3; ++i) out.signal[first + static_cast<std::size_t>(i)] = v[i];
}
/// Writes v into signals first .. first + 3 of out.
inline void set_signal_vec4(ControlOutput& out, std::size_t first, const Vec4& v) {
  for (int i = 0; i < 4; ++i) out.signal[first + static_cast<std::size_t>(i)] = v[i];
}

/// What a controller is built from for one case of a scenario. The references are valid only
/// during construction: a controller copies what it keeps.
struct ControllerContext {
  const model::VehicleParams& vehicle;  ///< mass, inertia, rotor limits
  const actuation::Mixer& mixer;        ///< M, M^-1 and w_max^2 of the airframe (eqs. 54-55)
  double control_dt_s;                  ///< control period [s]
  bool saturation;  ///< the rotors saturate (cases 2, 3): a deadzone Dz = u_cmd - u_app exists
  bool awc;         ///< the case asks for anti-windup compensation (case 3)
  /// The case's deadzone is the one the exact AWC loop solve assumes (solve_awc_loop):
  /// M clip(M^-1 u), rotor by rotor, with a square M (a quadrotor, N = 4), i.e. the case's
  /// allocator is "clip" (or nothing saturates) and the vehicle has four rotors. The case
  /// decides it when its loop is built (sim::exact_awc_loop_applies); when false an AWC
  /// controller closes its loop otherwise (the paper's: with the one-sample delay). The
  /// paper's controllers also fall back to that when the mixer has N != 4 rotors.
  bool exact_awc_loop;
  /// The case's anti-windup scheme (`[[cases]] antiwindup`; unset: static_awc when awc is on,
  /// else none). A controller with integrators applies it (docs/antiwindup.md); the paper's
  /// controller has none and reads only `awc`.
  AntiWindup antiwindup = AntiWindup::None;
};

/// The controller interface (abstract). One instance per run; the loop owns or borrows it.
class Controller {
 public:
  virtual ~Controller() = default;
  /// A new run starts at x0 (at rest at the start pose in a scenario run): forget all state.
  virtual void reset(const model::RigidBodyState& x0) = 0;
  /// One control step: the command for [t_k, t_k+1), written into out (ClosedLoop passes its
  /// step record, filled in place). out holds an older step's output on entry: write u_cmd
  /// and every declared signal. Must not allocate.
  virtual void step(const ControlInput& in, ControlOutput& out) = 0;
  /// What the allocator and rotors made of the last step's u_cmd (u_app, deadzone...), before
  /// the plant is integrated. Default: ignored.
  virtual void commit(const actuation::ActuatorOutput& /*act*/) {}
  /// The signals this controller declares, in the order of ControlOutput::signal (fixed for
  /// the controller's life; at most kMaxControlSignals). Default: none, only the command.
  virtual std::span<const SignalSpec> signals() const { return {}; }
  /// The anti-windup this controller applies in its case (what the table's AWC column and
  /// summary.json's "awc" report). Default: none (a controller that ignores ctx.antiwindup).
  virtual AntiWindup antiwindup_applied() const { return AntiWindup::None; }
};

/// c.step(in, out) into a fresh record, returned (a convenience for tests and scripts; the
/// loop fills its own record).
inline ControlOutput step(Controller& c, const ControlInput& in) {
  ControlOutput out;
  c.step(in, out);
  return out;
}

}  // namespace awquad::control
