#include "awquad/sim/observers.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "awquad/control/cascaded.hpp"
#include "awquad/math/small_products.hpp"

namespace awquad::sim {

namespace {

typedef long long Long2 __attribute__((vector_size(16)));

/// peak = max(peak, |x|) per entry, two entries per vector: the bits of
/// peak_i = std::max(peak_i, std::abs(x_i)), i.e. (peak_i < |x_i|) ? |x_i| : peak_i (a NaN
/// x_i leaves peak_i).
template <int N>
[[gnu::always_inline]] inline void running_max_abs(RotorVec& peak, const RotorVec& x) {
  const Long2 magnitude = {0x7fffffffffffffffLL, 0x7fffffffffffffffLL};
  for (int h = 0; h < N; h += 2) {
    Double2 p, v;
    std::memcpy(&p, peak.data() + h, sizeof p);
    std::memcpy(&v, x.data() + h, sizeof v);
    const Double2 a = reinterpret_cast<Double2>(reinterpret_cast<Long2>(v) & magnitude);
    const Double2 m = p < a ? a : p;
    std::memcpy(peak.data() + h, &m, sizeof m);
  }
}

/// The regimes of a row with every channel unsaturated and every online condition met.
constexpr StepRegimes kAllUnsaturated{};

/// The largest entry of a running maximum (std::max in rotor order; any order is the same).
double largest(const RotorVec& peak) {
  double m = 0.0;
  for (int i = 0; i < kMaxRotors; ++i) m = std::max(m, peak[i]);
  return m;
}

}  // namespace

void MetricsObserver::on_start(const RunInfo& info) {
  m_ = RunMetrics{};
  m_.min_clearance_m = INFINITY;
  arrival_radius_m_ = info.scenario->simulation.arrival_radius_m;
  peak_abs_w_app_.setZero();
  peak_abs_s_cmd_.setZero();
  saturated_steps_ = 0;
  wide_ = info.scenario->vehicle.rotor_count() > model::kQuadRotorCount;
}

void MetricsObserver::on_step(const StepView& v) {
  m_.min_clearance_m = std::min(m_.min_clearance_m, v.clearance_m);
  if (!m_.arrival_time_s && v.goal_distance_m <= arrival_radius_m_) {
    m_.arrival_time_s = v.t;
    m_.distance_at_arrival_m = v.distance_m;
  }
  const actuation::ActuatorOutput& act = v.actuators;
  if (act.any_rotor_saturated) ++saturated_steps_;
  if (wide_) [[unlikely]] {
    running_max_abs<kMaxRotors>(peak_abs_w_app_, act.w_app);
    running_max_abs<kMaxRotors>(peak_abs_s_cmd_, act.s_cmd);
  } else {
    running_max_abs<4>(peak_abs_w_app_, act.w_app);
    running_max_abs<4>(peak_abs_s_cmd_, act.s_cmd);
  }
  m_.control_steps = v.k + 1;
  m_.end_time_s = v.t;
  m_.final_goal_distance_m = v.goal_distance_m;
  m_.distance_m = v.distance_m;
}

RunMetrics MetricsObserver::metrics() const {
  RunMetrics m = m_;
  m.peak_rotor_speed = largest(peak_abs_w_app_);
  // |signed_sqrt(s)| = sqrt(|s|), and the largest square root is the root of the largest.
  m.peak_rotor_speed_cmd = std::sqrt(largest(peak_abs_s_cmd_));
  m.saturated_percent = 100.0 * static_cast<double>(saturated_steps_) /
                        static_cast<double>(std::max<long>(m.control_steps, 1));
  return m;
}

void RegimeObserver::on_start(const RunInfo& info) {
  *this = RegimeObserver{};
  dt_c_ = info.control_dt_s;
}

void RegimeObserver::on_step(const StepView& v) {
  if (!v.opens_interval) return;
  static_assert(sizeof(StepRegimes) == 4 * sizeof(design::Regime) + 4 * sizeof(bool),
                "StepRegimes has padding: compare it member by member");
  if (std::memcmp(&v.regimes, &kAllUnsaturated, sizeof kAllUnsaturated) == 0) {
    ++all_unsat_;
    return;
  }
  bool any_remark = false, any_fail = false;
  for (int ch = 0; ch < 4; ++ch) {
    switch (v.regimes.regime[ch]) {
      case design::Regime::Unsaturated: ++unsat_[ch]; break;
      case design::Regime::Sector: ++sector_[ch]; break;
      case design::Regime::Remark:
        ++remark_[ch];
        any_remark = true;
        break;
    }
    if (!v.regimes.online_ok[ch]) {
      ++failed_[ch];
      any_fail = true;
    }
  }
  if (any_remark) {
    ++any_remark_;
    if (!first_remark_s_) first_remark_s_ = v.t;
  }
  if (any_fail && !first_online_failure_s_) first_online_failure_s_ = v.t;
}

RegimeStats RegimeObserver::stats() const {
  const auto seconds = [&](long count) { return static_cast<double>(count) * dt_c_; };
  RegimeStats s;
  for (int ch = 0; ch < 4; ++ch) {
    s.unsaturated_s[ch] = seconds(all_unsat_ + unsat_[ch]);
    s.sector_s[ch] = seconds(sector_[ch]);
    s.remark_s[ch] = seconds(remark_[ch]);
    s.online_failed_s[ch] = seconds(failed_[ch]);
  }
  s.any_remark_s = seconds(any_remark_);
  s.first_remark_s = first_remark_s_;
  s.first_online_failure_s = first_online_failure_s_;
  return s;
}

bool StallDetector::update(double t_s, double goal_distance_m, const Vec3& p_W,
                           const StallSettings& s, double arrival_radius_m) {
  const double progress = std::min(s.min_progress_m, 0.5 * (ref_m_ - arrival_radius_m));
  if (!started_ || goal_distance_m <= ref_m_ - progress) {
    started_ = true;
    ref_m_ = goal_distance_m;
    restart(t_s, p_W);
    return false;
  }
  if ((p_W - anchor_W_).squaredNorm() > s.roam_radius_m * s.roam_radius_m) {
    restart(t_s, p_W);  // the reference distance stays: only nearer than it is progress
    return false;
  }
  // The tolerance keeps k * dt_c == window (e.g. 2000 * 0.001 s vs 2 s) a stall at step k.
  return t_s - ref_t_s_ >= s.window_s - 1e-9;
}

WindupObserver::WindupObserver(const control::Controller* controller)
    : cascaded_(dynamic_cast<const control::CascadedController*>(controller)) {}

void WindupObserver::on_start(const RunInfo& info) {
  const control::CascadedController* c = cascaded_;
  *this = WindupObserver{};
  cascaded_ = c;
  radius_m_ = std::max(info.scenario->metrics.convergence_radius_m,
                       info.scenario->simulation.arrival_radius_m);
  dt_c_ = info.control_dt_s;
  drag_coeff_ = info.scenario->vehicle.drag_coeff;
  wide_ = info.scenario->vehicle.rotor_count() > model::kQuadRotorCount;
}

void WindupObserver::on_step(const StepView& v) {
  if (!convergence_start_s_ && v.goal_distance_m <= radius_m_) convergence_start_s_ = v.t;
  if (!v.opens_interval) return;
  ++intervals_;
  tracking_sum_m_s_ += (v.guidance.vel_c_W - v.x.v_W).norm();
  if (wide_) {
    const RotorVec w = v.actuators.w_app.cwiseAbs();
    power_sum_ += w.cwiseProduct(w).cwiseProduct(w).sum();
  } else {
    const Vec4 w = v.actuators.w_app.head<4>().cwiseAbs();
    power_sum_ += w.cwiseProduct(w).cwiseProduct(w).sum();
  }
  if (v.actuators.any_rotor_saturated) ++saturated_;
  if (cascaded_) {
    const control::CascadedState& st = cascaded_->state();
    const double a = st.vel_i_W.squaredNorm(), b = st.rate_i_B.squaredNorm();
    vel_peak2_ = std::max(vel_peak2_, a);
    rate_peak2_ = std::max(rate_peak2_, b);
    vel_sum2_ += a;
    rate_sum2_ += b;
  }
}

WindupMetrics WindupObserver::metrics(const std::optional<double>& arrival_time_s) const {
  WindupMetrics m;
  m.convergence_start_s = convergence_start_s_;
  if (arrival_time_s && convergence_start_s_)
    m.convergence_time_s = *arrival_time_s - *convergence_start_s_;
  const double dt = dt_c_;
  m.tracking_error_m = tracking_sum_m_s_ * dt;
  m.saturated_time_s = static_cast<double>(saturated_) * dt;
  // Shaft power of a rotor of the drag model: yaw torque b w^2 times w (docs/course.md).
  m.rotor_energy_J = drag_coeff_ * power_sum_ * dt;
  if (cascaded_) {
    const double n = static_cast<double>(std::max<long>(intervals_, 1));
    m.vel_integrator_peak = std::sqrt(vel_peak2_);
    m.vel_integrator_rms = std::sqrt(vel_sum2_ / n);
    m.rate_integrator_peak = std::sqrt(rate_peak2_);
    m.rate_integrator_rms = std::sqrt(rate_sum2_ / n);
  }
  return m;
}

void TraceRecorder::on_start(const RunInfo& info) {
  out_.clear();
  out_.reserve(static_cast<std::size_t>(info.max_rows));
}

void TraceRecorder::on_step(const StepView& v) {
  out_.emplace_back();
  fill_trace_row(out_.back(), v);
}

}  // namespace awquad::sim
