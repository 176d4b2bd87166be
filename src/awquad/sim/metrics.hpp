#pragma once
/// @file What a run measures: its outcome, the figures of merit of Table I and the occupancy of
/// the regimes of Section III-A (filled by the metrics and regime observers, sim/observers.hpp).
#include <array>
#include <optional>
#include <string>

#include "awquad/control/antiwindup.hpp"
#include "awquad/math/params.hpp"

namespace awquad::sim {

enum class Outcome {
  Arrived,    ///< reached within arrival_radius of the goal, no fault afterwards
  Timeout,    ///< never arrived within the duration
  Collision,  ///< clearance fell below the collision radius
  Diverged,   ///< non-finite or runaway state (speed, rate, distance bounds)
  Flipped,    ///< |phi| or |theta| >= 90 deg: Assumption 1 violated
  Stalled,    ///< no progress toward the goal for the stall window (Scenario::stall): a
              ///< potential-field equilibrium or limit cycle
  Interrupted,  ///< stopped by a request (SIGINT/SIGTERM); the run is incomplete
};
const char* to_string(Outcome o);

/// Occupancy of the regimes of Section III-A per channel, in channel order
/// [T, tau1, tau2, tau3] (docs/design.md): unsaturated (Dz = 0), sector condition
/// (16)/(34) holding, or the Remark 1/2 regime where the online conditions (25)-(26) /
/// (43)-(44) must hold. The paper assumes the Remark regime never occurs.
struct RegimeStats {
  std::array<double, 4> unsaturated_s{};    ///< time unsaturated [s]
  std::array<double, 4> sector_s{};         ///< time with the sector condition holding [s]
  std::array<double, 4> remark_s{};         ///< time in the Remark 1/2 regime [s]
  std::array<double, 4> online_failed_s{};  ///< time with the online condition failing [s]
  double any_remark_s = 0.0;                ///< time with some channel in the Remark regime [s]
  std::optional<double> first_remark_s;     ///< first time some channel entered it [s]
  std::optional<double> first_online_failure_s;  ///< first failure of an online condition [s]
  bool online_ever_failed() const { return first_online_failure_s.has_value(); }
};

/// [metrics] (docs/scenario.md): the settings of the figures WindupObserver records.
struct MetricSettings {
  /// The last approach starts at the first time within this distance of the goal; the
  /// convergence time runs from there to arrival [m] (a radius below simulation.arrival_radius
  /// counts as that radius).
  double convergence_radius_m = 0.5;

  /// The [metrics] keys (math/params.hpp).
  static constexpr auto fields() {
    using S = MetricSettings;
    return std::tuple{
        field("convergence_radius", &S::convergence_radius_m, "m", Range::closed(1e-3, 1e3),
              "the last approach starts within this distance of the goal"),
    };
  }

  /// Throws InputError "<prefix>.convergence_radius = ...: expected ..." out of [1e-3, 1e3].
  void validate(const std::string& prefix = "metrics") const;
};

/// The figures that see windup (docs/course.md, "Metrics that see windup"; WindupObserver).
/// Integrals are sums over the control intervals [t_k, t_k+1) times the control period.
struct WindupMetrics {
  /// First t_k with |p - goal| <= MetricSettings::convergence_radius_m [s].
  std::optional<double> convergence_start_s;
  /// arrival_time_s - convergence_start_s: the time the last approach took [s] (arrived runs).
  std::optional<double> convergence_time_s;
  double tracking_error_m = 0.0;  ///< integral of |vel_c_W - v_W| (command vs true velocity) [m]
  double saturated_time_s = 0.0;  ///< time with some rotor clipped [s]
  /// Integral of the rotors' shaft power of the drag model, b sum_i |w_app,i|^3 (yaw torque
  /// b w^2 times w; vehicle.drag_coeff) [J]: a proxy of the energy the rotors spend.
  double rotor_energy_J = 0.0;
  /// Peak and RMS over the intervals of |vel_i_W| [m/s^2] and |rate_i_B| [rad/s^2], the
  /// integrator states of control::CascadedController; unset for a controller without them.
  std::optional<double> vel_integrator_peak, vel_integrator_rms;
  std::optional<double> rate_integrator_peak, rate_integrator_rms;
};

/// Per-case figures of merit (Table I and beyond).
struct RunMetrics {
  Outcome outcome = Outcome::Timeout;
  double end_time_s = 0.0;                   ///< time the run ended [s]
  double distance_m = 0.0;                   ///< integral of |v| over the run [m]
  std::optional<double> arrival_time_s;      ///< first time within arrival_radius [s]
  std::optional<double> distance_at_arrival_m;
  double min_clearance_m = 0.0;              ///< min distance to an obstacle surface [m]
  double peak_rotor_speed = 0.0;             ///< max |w_i| applied [rad/s]
  double peak_rotor_speed_cmd = 0.0;         ///< max |w_i| commanded [rad/s]
  double saturated_percent = 0.0;            ///< % of control steps with some rotor clipped
  double final_goal_distance_m = 0.0;        ///< |p - goal| at the end [m]
  long control_steps = 0;
  RegimeStats regimes;
  /// The anti-windup the controller that flew applied (Controller::antiwindup_applied); unset
  /// (metrics not from a run): the case's scheme (CaseSpec::antiwindup_scheme).
  std::optional<control::AntiWindup> antiwindup;
  /// The paper's controller flew (control::AwcController): Table I's comparison and the
  /// Remark 1/2 regime figures describe it; another controller's regimes are not reported.
  bool paper_controller = true;
  /// Set when the run had a WindupObserver (RunOptions::windup_metrics: sweeps and courses).
  std::optional<WindupMetrics> windup;
};

}  // namespace awquad::sim
