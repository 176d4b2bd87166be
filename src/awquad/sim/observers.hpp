#pragma once
/// @file The observers a run records with (sim/step_view.hpp): the figures of merit, the
/// Remark 1/2 regime occupancy and the in-memory trace. ClosedLoop always runs a
/// MetricsObserver and a RegimeObserver (ClosedLoop::metrics() reads them); a TraceRecorder is
/// attached when a trace is wanted. None allocates in on_step() (TraceRecorder reserves its
/// rows in on_start()).
#include "awquad/sim/step_view.hpp"
#include "awquad/sim/trace.hpp"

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
  // metrics(): max is exact in any order on these non-negative, never-NaN values).
  Vec4 peak_abs_w_app_ = Vec4::Zero();  ///< max |w_app,i| so far [rad/s]
  Vec4 peak_abs_s_cmd_ = Vec4::Zero();  ///< max |s_cmd,i| so far [rad^2/s^2]
  long saturated_steps_ = 0;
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

/// The stall rule of StallSettings: a reference distance to the goal, lowered whenever the
/// vehicle comes at least min_progress nearer than it; stalled once the reference is window old.
/// update(t, d) at each control step t with |p - goal| = d returns true when stalled at t.
class StallDetector {
 public:
  void reset() { *this = StallDetector{}; }
  bool update(double t_s, double goal_distance_m, double window_s, double min_progress_m) {
    if (!started_ || goal_distance_m <= ref_m_ - min_progress_m) {
      started_ = true;
      ref_m_ = goal_distance_m;
      ref_t_s_ = t_s;
      return false;
    }
    // The tolerance keeps k * dt_c == window (e.g. 2000 * 0.001 s vs 2 s) a stall at step k.
    return t_s - ref_t_s_ >= window_s - 1e-9;
  }
  /// When the reference was last set [s].
  double reference_time_s() const { return ref_t_s_; }

 private:
  bool started_ = false;
  double ref_m_ = 0.0, ref_t_s_ = 0.0;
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
