#pragma once
/// @file What one control step of the closed loop computed (StepView), and the observer
/// interface through which a run records it (StepObserver).
///
/// A StepView is a plain read-only record, valid during StepObserver::on_step() (and until the
/// next ClosedLoop::step()). Row k of a trace is exactly one StepView: the state at t_k and the
/// inputs computed from it, held over [t_k, t_k + 1/control_rate). Units SI, W z down.
#include <array>
#include <cstddef>
#include <optional>
#include <span>

#include "awquad/actuation/mixer.hpp"
#include "awquad/control/awc_controller.hpp"
#include "awquad/control/controller.hpp"
#include "awquad/design/conditions.hpp"
#include "awquad/guidance/guidance.hpp"
#include "awquad/model/rigid_body.hpp"
#include "awquad/sim/metrics.hpp"
#include "awquad/sim/scenario.hpp"

namespace awquad::sim {

/// Regimes and online conditions of one control step, per channel [T, tau1, tau2, tau3]
/// (sector condition (16)/(34), Remarks 1-2; design/conditions.hpp).
struct StepRegimes {
  design::Regime regime[4] = {design::Regime::Unsaturated, design::Regime::Unsaturated,
                              design::Regime::Unsaturated, design::Regime::Unsaturated};
  bool online_ok[4] = {true, true, true, true};  ///< online condition holds or is not needed
};

/// Where the paper controller's signals (control::paper_signals()) are among a controller's
/// declared signals: slot[i] is the index in ControlOutput::signal of the controller's signal
/// named paper_signals()[i], or -1 when it declares none of that name.
struct PaperSignalSlots {
  std::array<int, control::paper_signal::count> slot{};
  /// Matched by name (the unit must agree too: an internal invariant, asserted).
  static PaperSignalSlots of(std::span<const control::SignalSpec> declared);
};

/// One control step k, as the observers see it.
struct StepView {
  long k = 0;                       ///< control step index
  double t = 0.0;                   ///< t_k = k / control_rate [s]
  model::RigidBodyState x;          ///< true state at t_k
  Vec3 Phi = Vec3::Zero();          ///< Euler angles (phi, theta, psi) of x [rad]
  double clearance_m = 0.0;         ///< signed distance of p to the nearest obstacle [m]
  double goal_distance_m = 0.0;     ///< |p - goal| [m]
  double distance_m = 0.0;          ///< distance travelled up to t_k [m]
  Vec3 f_ext_W = Vec3::Zero();      ///< external force held over the period (wind) [N]
  Vec3 wind_velocity_W = Vec3::Zero();  ///< wind velocity held over the period [m/s]
  Vec3 accel_meas_W = Vec3::Zero(); ///< ideal accelerometer: the plant's acceleration at t_k [m/s^2]
  /// Guidance, controller and actuators of this step; all zero in a fault row (they are not run).
  guidance::GuidanceCommand guidance;
  control::ControlOutput control;
  actuation::ActuatorOutput actuators;
  StepRegimes regimes;
  /// Set when a fault (or a stop request) is detected at t_k: the run ends with this row.
  std::optional<Outcome> fault;
  /// This row opens a control interval [t_k, t_k+1) (not the final row, not a fault row): the
  /// regime statistics count it.
  bool opens_interval = false;
  /// The signals the controller declares (Controller::signals()): signals[i] has the value
  /// control.signal[i].
  std::span<const control::SignalSpec> signals;
  /// The paper controller's signals among them (set by the loop; nullptr: none).
  const PaperSignalSlots* paper_slots = nullptr;

  /// The value of the paper controller's signal i (control::paper_signal::T_beta, ...) in
  /// this step, from the controller's signal of that name; 0 when it declares none.
  double paper_signal(std::size_t i) const {
    const int s = paper_slots ? paper_slots->slot[i] : -1;
    return s < 0 ? 0.0 : control.signal[static_cast<std::size_t>(s)];
  }
};

/// What an observer learns when a run (re)starts.
struct RunInfo {
  const Scenario* scenario = nullptr;  ///< the loop's own copy (valid while the loop lives)
  const CaseSpec* case_spec = nullptr;
  long max_rows = 0;                   ///< at most this many steps (control_steps() + 1)
  double control_dt_s = 0.0;           ///< control period [s]
};

/// Called by ClosedLoop after each step with a read-only view; attach with
/// ClosedLoop::add_observer (not owned; must outlive the loop's use of it).
/// Order of calls: on_start() once per reset (after the initial state is set), on_step() once
/// per step, on_finish() once when the run is done (done() became true).
class StepObserver {
 public:
  virtual ~StepObserver() = default;
  virtual void on_start(const RunInfo& /*info*/) {}
  virtual void on_step(const StepView& v) = 0;
  virtual void on_finish(const RunMetrics& /*final_metrics*/) {}
};

}  // namespace awquad::sim
