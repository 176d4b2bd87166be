#pragma once
/// @file The observers a run records with (sim/step_view.hpp): the figures of merit, the
/// Remark 1/2 regime occupancy, the figures that see windup (WindupObserver) and the in-memory
/// trace. ClosedLoop always runs a
/// MetricsObserver and a RegimeObserver (ClosedLoop::metrics() reads them); a TraceRecorder is
/// attached when a trace is wanted. None allocates in on_step() (TraceRecorder reserves its
/// rows in on_start()).
#include "awquad/sim/step_view.hpp"
#include "awquad/sim/trace.hpp"

namespace awquad::control {
class CascadedController;
}

namespace awquad::sim {

/// Table I figures: distance, arrival, clearance, rotor peaks, saturated share, end time.
/// The outcome is set by the loop (ClosedLoop::outcome()).
class MetricsObserver final : public StepObserver {
 public:
  void on_start(const RunInfo& info) override;
  void on_step(const StepView& v) override;
  /// The figures so far (outcome left at its default: the loop sets it). The per-step work is
  /// only comparisons and counts; the derived figures (the saturated share, the commanded
  /// rotor-speed peak as the square root of the largest |s_cmd|) are formed here, with the
  /// values the per-step formulas would give (sqrt is monotone and correctly rounded).
  RunMetrics metrics() const;
  /// First time within the arrival radius, if any [s].
  const std::optional<double>& arrival_time_s() const { return m_.arrival_time_s; }

 private:
  RunMetrics m_;
  double arrival_radius_m_ = 0.0;
  // Running maxima per rotor (two rotors per vector; the largest over the rotors is formed in
  // metrics(): max is exact in any order on these non-negative, never-NaN values). A
  // quadrotor's step reads rotors 0..3 only; more rotors, all kMaxRotors entries (zero beyond N).
  RotorVec peak_abs_w_app_ = RotorVec::Zero();  ///< max |w_app,i| so far [rad/s]
  RotorVec peak_abs_s_cmd_ = RotorVec::Zero();  ///< max |s_cmd,i| so far [rad^2/s^2]
  long saturated_steps_ = 0;
  bool wide_ = false;  ///< the vehicle has more than four rotors
};

/// Time spent per channel in the regimes of Section III-A (unsaturated, sector condition
/// (16)/(34), Remark 1/2), and in failures of the online conditions; counts each control
/// interval [t_k, t_k+1) once (StepView::opens_interval).
class RegimeObserver final : public StepObserver {
 public:
  void on_start(const RunInfo& info) override;
  void on_step(const StepView& v) override;
  /// Occupancy so far, in seconds: each step count times the control period.
  RegimeStats stats() const;

 private:
  // Step counts behind RegimeStats (exact; converted to seconds with the control period).
  // all_unsat_ counts the intervals with every channel unsaturated and every online condition
  // met (the common row, counted with one comparison); unsat_ counts the other ones.
  long unsat_[4] = {}, sector_[4] = {}, remark_[4] = {}, failed_[4] = {}, any_remark_ = 0;
  long all_unsat_ = 0;
  double dt_c_ = 0.0;
  std::optional<double> first_remark_s_, first_online_failure_s_;
};

/// The stall rule of StallSettings (docs/scenario.md, [stall]): a reference distance to the goal
/// (the nearest so far) and an anchor position, both set when the window starts. The window
/// restarts when the vehicle comes nearer the goal than the reference by the progress asked
/// for, min(min_progress, (reference - arrival radius) / 2) (near the goal a slow last approach
/// is progress), or when it is more than roam_radius from the anchor (it is going somewhere: a
/// detour round an obstacle, or the excursions of a wound-up integrator, is not a trap). Stalled
/// once the window is window_s old: the vehicle stayed within roam_radius of one place without
/// getting nearer the goal. update(t, d, p) at each control step t with |p - goal| = d returns
/// true when stalled at t.
class StallDetector {
 public:
  void reset() { *this = StallDetector{}; }
  /// Out of line: the loop calls it only with [stall] enabled, and the step stays as small.
  bool update(double t_s, double goal_distance_m, const Vec3& p_W, const StallSettings& s,
              double arrival_radius_m);
  /// When the window last started [s].
  double reference_time_s() const { return ref_t_s_; }

 private:
  void restart(double t_s, const Vec3& p_W) {
    ref_t_s_ = t_s;
    anchor_W_ = p_W;
  }
  bool started_ = false;
  double ref_m_ = 0.0, ref_t_s_ = 0.0;
  Vec3 anchor_W_ = Vec3::Zero();
};

/// The figures that see windup (docs/course.md, "Metrics that see windup"): the last approach
/// (first time within MetricSettings::convergence_radius_m of the goal), the integral of the
/// velocity-tracking error, the time saturated, the rotor energy, and, for a controller with
/// integrators (control::CascadedController), the peak and RMS of its integrator states. Not
/// part of every run: run_case() attaches one when RunOptions::windup_metrics (the sweeps and
/// courses do). Each control interval [t_k, t_k+1) counts once (StepView::opens_interval).
class WindupObserver final : public StepObserver {
 public:
  /// controller: the loop's (ClosedLoop::controller()), or null; its integrators are read
  /// after each step when it is a control::CascadedController (CascadedController::state()).
  explicit WindupObserver(const control::Controller* controller = nullptr);
  void on_start(const RunInfo& info) override;
  void on_step(const StepView& v) override;
  /// The figures so far; convergence_time_s = arrival_time_s - convergence_start_s when both
  /// are set.
  WindupMetrics metrics(const std::optional<double>& arrival_time_s) const;

 private:
  const control::CascadedController* cascaded_ = nullptr;
  double radius_m_ = 0.0, dt_c_ = 0.0, drag_coeff_ = 0.0;
  std::optional<double> convergence_start_s_;
  double tracking_sum_m_s_ = 0.0;  ///< sum of |vel_c_W - v_W| over the intervals [m/s]
  double power_sum_ = 0.0;         ///< sum of sum_i |w_i|^3 over the intervals [rad^3/s^3]
  long saturated_ = 0, intervals_ = 0;
  bool wide_ = false;  ///< the vehicle has more than four rotors
  double vel_peak2_ = 0.0, vel_sum2_ = 0.0, rate_peak2_ = 0.0, rate_sum2_ = 0.0;
};

/// Keeps every row in memory (one TraceRow per step, fill_trace_row()).
class TraceRecorder final : public StepObserver {
 public:
  explicit TraceRecorder(Trace& out) : out_(out) {}
  void on_start(const RunInfo& info) override;
  void on_step(const StepView& v) override;

 private:
  Trace& out_;
};

}  // namespace awquad::sim
