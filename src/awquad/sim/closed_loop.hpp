#pragma once
/// @file The closed loop: sensing -> guidance -> reference filters -> control -> rotors -> plant,
/// as an object that steps one control period at a time (ClosedLoop), and run_case(), the loop
/// over it that every command uses.
///
/// Timing: the controller, the guidance and the actuator command run every control period
/// (zero-order hold); the plant is integrated with RK4 at dt; the range sensor scans at its
/// own rate, and its hits are kept in W (the vehicle knows its own pose, as [14] carries
/// points by odometry) and re-expressed in B at every control step.
///
/// Data flow of one ClosedLoop::step() at t_k (docs/architecture.md):
///   1. detect_fault: stop request, divergence, collision, flip, stall at t_k; a fault row
///      runs no guidance, control or allocation (zero commands);
///   2. sense: the state the vehicle knows (true or noisy), a range scan when one is due;
///   3. disturb: wind force, turbulence and gust held over the period;
///   4. guide: velocity command (45) from the goal and the obstacle points;
///   5. control: accelerometer (3), thrust and torques (9), (27) from command and state;
///   6. allocate: rotor speeds (54)-(55) through the allocator; the controller is told the result
///      (with [[faults]] the plant's rotors give only their effectiveness of it);
///   7. observe: regimes (16)/(34), metrics and any attached observers see the StepView;
///   8. integrate: RK4 substeps of (3)-(8) to t_k+1, inputs held (unless the run ends here).
#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "awquad/actuation/mixer.hpp"
#include "awquad/control/controller.hpp"
#include "awquad/guidance/guidance.hpp"
#include "awquad/sim/metrics.hpp"
#include "awquad/sim/observers.hpp"
#include "awquad/sim/scenario.hpp"
#include "awquad/sim/step_view.hpp"
#include "awquad/sim/trace.hpp"
#include "awquad/world/world.hpp"

namespace awquad::sim {

struct LoopOptions {
  /// When set and true, the run stops at the next control step with outcome Interrupted
  /// (checked every 256 steps).
  const std::atomic<bool>* stop_requested = nullptr;
  /// When set, 256 is added every 256 control steps (at the stop poll): progress of a run.
  std::atomic<std::size_t>* steps_done = nullptr;
};

/// One case of a validated scenario, steppable. The model part (scenario copy, world, sensor,
/// mixer, the parts chosen for the case) is fixed at construction; the state (plant, filters,
/// noise generators, metrics) is reset by reset(). step() allocates nothing.
class ClosedLoop {
 public:
  /// sc must be validated (Scenario::validate()); the loop keeps its own copy of sc and cs.
  /// The controller is the scenario's ([controller] kind: the paper's AWC controller by
  /// default), built through control::controller_registry() and owned by the loop; so is the
  /// guidance ([guidance] kind).
  ClosedLoop(const Scenario& sc, const CaseSpec& cs, const LoopOptions& opt = {});
  /// The same with a controller of the caller's (not owned: it must outlive the loop); the
  /// loop calls its reset() on every reset() of the loop, then step() and commit() per step.
  ClosedLoop(const Scenario& sc, const CaseSpec& cs, control::Controller& controller,
             const LoopOptions& opt = {});
  ~ClosedLoop();
  ClosedLoop(const ClosedLoop&) = delete;
  ClosedLoop& operator=(const ClosedLoop&) = delete;

  /// Attaches an observer (not owned). Observers attached before the first step of a run see
  /// its on_start(); add them before stepping.
  void add_observer(StepObserver& obs);

  /// Back to the initial state of the scenario (the [mission] start pose, velocity and rates:
  /// at rest by default; rotors at hover, filters at rest, every random generator at its
  /// seed); the next step() is step 0 of a new run.
  void reset();
  /// A new run from the state x0 [SI, W z down] (q_WB a unit quaternion) and the rotor speeds
  /// w0_rad_s [rad/s] of the vehicle's N rotors (entries N.. zero; unset: hover): reset(),
  /// with x0 in place of the scenario's start. The
  /// controller's reset() sees x0; the rotor speeds are the rotors' state with [rotor]
  /// dynamics and the thrust the accelerometer sees at step 0 without (u = M w^2, eq. 55).
  void set_state(const model::RigidBodyState& x0,
                 const std::optional<RotorVec>& w0_rad_s = std::nullopt);
  /// One control period (see the file comment). Precondition: !done().
  const StepView& step();
  /// Steps until done(); returns the final metrics.
  const RunMetrics& run();

  /// The run has ended: a fault, the last step of the duration, or arrival with
  /// stop_at_arrival.
  bool done() const { return done_; }
  /// The outcome so far: a fault, else Arrived once the goal was reached, else Timeout.
  Outcome outcome() const { return outcome_; }

  /// True state at time() (after the last step's integration) [SI, W z down].
  const model::RigidBodyState& state() const { return views_[state_i_].x; }
  /// Time of the state() [s]: k_next / control_rate.
  double time() const;
  /// Number of steps taken in this run.
  long steps_taken() const { return k_; }
  /// The last step's view (commands, actuator output, regimes...); before any step, zeros.
  const StepView& last_step() const { return views_[view_i_]; }
  /// Figures of merit so far (final once done()); formed from the observers when asked (the
  /// reference stays valid until the next call or step).
  const RunMetrics& metrics() const;

  const Scenario& scenario() const;
  const CaseSpec& case_spec() const;
  /// The controller the loop steps (its own or the caller's).
  control::Controller& controller() { return *ctrl_; }
  /// The mixer of the scenario's vehicle (eqs. 54-55), shared by controller and allocator.
  const actuation::Mixer& mixer() const;

 private:
  struct Model;  // immutable: scenario copy, world, sensor, parts
  struct State;  // mutable: rotors, noise, buffers (the controller resets itself)
  /// What the vehicle knows of itself at t_k (sense()): the true state or its measurement.
  struct Sensed {
    const model::RigidBodyState& x;  ///< the measured state [SI, W z down]
    const Mat3& R_WB;                ///< its attitude (body to world)
  };
  void start_observers();
  // The phases of step(), in order (each defined, and used, in closed_loop.cpp only). The
  // model, state, t_k [s], attitude and step index are passed in, so the step keeps them at
  // hand (not reloaded after every call).
  inline std::optional<Outcome> detect_fault(const Model& md, State& s, StepView& v, long k,
                                             double t, const Mat3& R_WB, const Vec3& Phi);
  inline Sensed sense(const Model& md, State& s, const StepView& v, double t, const Mat3& R_WB);
  inline void disturb(const Model& md, State& s, StepView& v, double t);
  inline void guide(const Model& md, State& s, StepView& v, double t, const Sensed& m);
  inline void control(const Model& md, State& s, StepView& v, double t, const Sensed& m,
                      const Mat3& R_WB, const Vec3& Phi);
  inline void allocate(const Model& md, State& s, StepView& v);
  inline bool observe(const Model& md, StepView& v, long k, const std::optional<Outcome>& fault);
  inline void integrate(const Model& md, State& s, const StepView& v);
  std::unique_ptr<Model> model_;
  std::unique_ptr<State> st_;
  std::unique_ptr<control::Controller> owned_ctrl_;  ///< null when the caller's is used
  control::Controller* ctrl_ = nullptr;
  std::unique_ptr<guidance::Guidance> guidance_;      ///< the scenario's [guidance] kind
  LoopOptions opt_;
  std::vector<StepObserver*> observers_;
  // Two step records, used in turn: the true state lives in the x of views_[state_i_] (the
  // record the next step fills, so StepView::x is not a copy); the plant writes the next
  // state into the other record's x. views_[view_i_] is the last step's record.
  StepView views_[2];
  int view_i_ = 0;
  int state_i_ = 0;
  PaperSignalSlots paper_slots_;  ///< the paper's signals among the controller's (StepView)
  MetricsObserver metrics_obs_;
  RegimeObserver regime_obs_;
  Outcome outcome_ = Outcome::Timeout;
  mutable RunMetrics metrics_;  ///< what metrics() last formed
  long k_ = 0;
  bool started_ = false;
  bool done_ = false;
};

/// The case closes an AWC loop exactly (ControllerContext::exact_awc_loop): its deadzone is
/// the rotor-by-rotor clip's, M clip(M^-1 u), with the square M of a quadrotor, that
/// control::solve_awc_loop assumes, i.e. the vehicle has rotor_count == 4 rotors and the
/// allocation is "clip" or the rotors do not saturate. With N != 4 rotors the paper's exact
/// loop (a 4x4 M^-1) does not exist: the AWC controllers close their loop with the one-sample
/// delay, u_k = u0_k - K_A Dz_(k-1) (docs/models.md, "N rotors"). Decided from the case, not
/// asked of the allocator.
bool exact_awc_loop_applies(const CaseSpec& cs, int rotor_count);

struct RunResult {
  CaseSpec case_spec;
  RunMetrics metrics;
  Trace trace;  ///< empty unless recorded
};

struct RunOptions {
  bool record_trace = true;
  /// When set, called with every step's trace row as soon as it is filled (whether or not
  /// record_trace): a trace writer streams it to a file without holding the trace.
  std::function<void(const TraceRow&)> on_row;
  /// When set and true, the run stops at the next control step with outcome Interrupted.
  const std::atomic<bool>* stop_requested = nullptr;
  /// When set, counts control steps done (in blocks of 256; LoopOptions::steps_done).
  std::atomic<std::size_t>* steps_done = nullptr;
  /// Attach a WindupObserver and fill RunMetrics::windup (the sweeps and courses do).
  bool windup_metrics = false;
};

/// Runs one case of a validated scenario: a ClosedLoop stepped to the end, with a
/// TraceRecorder attached when opt.record_trace and a WindupObserver when opt.windup_metrics.
RunResult run_case(const Scenario& sc, const CaseSpec& cs, const RunOptions& opt = {});

}  // namespace awquad::sim
