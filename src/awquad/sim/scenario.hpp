#pragma once
/// @file A scenario: everything one simulation needs, as plain values with defaults.
///
/// The defaults reproduce the paper's Section IV (scenarios/paper.toml sets the same values
/// explicitly, plus the obstacle layout). io/scenario_file reads and writes it as TOML.
#include <optional>
#include <string>
#include <vector>

#include "awquad/actuation/allocator.hpp"
#include "awquad/control/awc_controller.hpp"
#include "awquad/control/controller_registry.hpp"
#include "awquad/design/conditions.hpp"
#include "awquad/guidance/guidance.hpp"
#include "awquad/model/aerodynamics.hpp"
#include "awquad/model/rotor_dynamics.hpp"
#include "awquad/model/rotor_faults.hpp"
#include "awquad/model/vehicle_params.hpp"
#include "awquad/sim/metrics.hpp"
#include "awquad/sim/vary.hpp"
#include "awquad/world/course.hpp"
#include "awquad/world/gusts.hpp"
#include "awquad/world/noise.hpp"
#include "awquad/world/range_sensor.hpp"
#include "awquad/world/turbulence.hpp"
#include "awquad/world/wind.hpp"
#include "awquad/world/world.hpp"

namespace awquad::sim {

struct SimulationSettings {
  double dt_s = 0.001;              ///< RK4 step [s]
  double control_rate_hz = 1000.0;  ///< controller rate [Hz]; 1/rate must be a multiple of dt
  double duration_s = 30.0;         ///< simulated time [s]
  double arrival_radius_m = 0.1;    ///< arrived when |p - goal| <= this [m]
  bool stop_at_arrival = false;     ///< end the run at arrival (default: run the full duration)
  double collision_radius_m = 0.15; ///< collision when clearance < this [m] (vehicle radius)
  double max_speed_m_s = 100.0;     ///< runaway bound on |v| [m/s] -> outcome diverged
  double max_rate_rad_s = 200.0;    ///< runaway bound on |omega| [rad/s] -> outcome diverged
  double max_distance_m = 1000.0;   ///< runaway bound on |p - start| [m] -> outcome diverged

  /// The [simulation] keys (math/params.hpp).
  static constexpr auto fields() {
    using S = SimulationSettings;
    return std::tuple{
        field("dt", &S::dt_s, "s", Range::closed(1e-6, 0.1), "RK4 step of the plant"),
        field("control_rate_hz", &S::control_rate_hz, "Hz", Range::closed(1.0, 1e6),
              "rate of guidance, controller and actuators"),
        field("duration", &S::duration_s, "s", Range::closed(1e-6, 1e5), "simulated time"),
        field("arrival_radius", &S::arrival_radius_m, "m", Range::closed(0.0, 1e3),
              "arrived when |p - goal| <= this"),
        field("stop_at_arrival", &S::stop_at_arrival, "end the run at arrival"),
        field("collision_radius", &S::collision_radius_m, "m", Range::closed(0.0, 1e3),
              "the vehicle radius"),
        field("max_speed", &S::max_speed_m_s, "m/s", Range::half_open(0.0, 1e6),
              "runaway bound on |v|"),
        field("max_rate", &S::max_rate_rad_s, "rad/s", Range::half_open(0.0, 1e6),
              "runaway bound on |omega|"),
        field("max_distance", &S::max_distance_m, "m",
              Range::half_open(0.0, 10.0 * world::kMaxCoordinate_m),
              "runaway bound on |p - start|"),
    };
  }

  void validate(const std::string& prefix = "simulation") const;
  /// Number of RK4 steps per control period.
  int substeps() const;
  double control_dt() const { return 1.0 / control_rate_hz; }
  /// Number of control steps in the run.
  long control_steps() const;
};

/// The stalled outcome ([stall], docs/scenario.md): a run that for `window_s` neither came
/// nearer the goal than its nearest-so-far reference (by min(min_progress_m, half the rest of
/// the way to the arrival radius)) nor left the ball of `roam_radius_m` round where the window
/// began ends as Outcome::Stalled (StallDetector, sim/observers.hpp), instead of flying on to a
/// timeout. Checked only before arrival.
struct StallSettings {
  bool enabled = false;
  double window_s = 10.0;        ///< time allowed without progress [s] (docs/course.md: why 10)
  double min_progress_m = 0.25;  ///< what counts as progress toward the goal [m]
  /// Moving farther than this from where the window began restarts it: a detour is not a
  /// stall [m] (docs/course.md, "Choosing the stall rule").
  double roam_radius_m = 1.0;

  /// The [stall] keys (math/params.hpp).
  static constexpr auto fields() {
    using S = StallSettings;
    return std::tuple{
        field("enabled", &S::enabled, "detect stalls"),
        field("window", &S::window_s, "s", Range::closed(1e-3, 1e5),
              "time allowed without progress"),
        field("min_progress", &S::min_progress_m, "m", Range::closed(0.0, 1e3),
              "how much nearer the goal counts as progress"),
        field("roam_radius", &S::roam_radius_m, "m", Range::closed(1e-3, 1e5),
              "moving farther than this from where the window began restarts it"),
    };
  }

  /// Throws InputError "<prefix>.window = ...: expected ..." for a value out of range.
  void validate(const std::string& prefix = "stall") const;
};

/// One case of the comparison (Section IV): saturation on/off, allocation strategy, AWC on/off
/// (a case is such a combination; the gains are the scenario's).
struct CaseSpec {
  std::string name;
  bool saturation = true;
  bool awc = true;
  std::optional<double> paper_distance_m;  ///< Table I value, when the case is the paper's
  /// How a saturated command is allocated to the rotors: a registered allocator's name
  /// (actuation::allocator_registry(): clip, px4, px4_airmode, uniform, or a user's; docs/models.md);
  /// "clip" = the paper's.
  std::string allocation = actuation::kPaperAllocation;
  /// The anti-windup scheme of a controller with integrators (docs/antiwindup.md). When set it
  /// decides, and `awc` must equal (antiwindup == static_awc) (the reader sets it so); unset:
  /// static_awc when awc is on, else none.
  std::optional<control::AntiWindup> antiwindup = std::nullopt;
  control::AntiWindup antiwindup_scheme() const {
    return antiwindup.value_or(awc ? control::AntiWindup::StaticAwc : control::AntiWindup::None);
  }
};

/// The paper's three cases (the default list), without their Table I distances: only the
/// paper scenario (scenarios/paper.toml) gives those, so a scenario that keeps the default
/// cases is not shown beside the paper's numbers.
std::vector<CaseSpec> paper_cases();

/// Where the controller and AWC gains come from (docs/design.md).
enum class GainSource {
  Scenario,  ///< the [gains] section (default: the paper's values)
  Design,    ///< solve LMIs (21) and (40) for this vehicle (awquad design) and use the result
};

struct GainDesignSettings {
  GainSource source = GainSource::Scenario;
  std::optional<double> fixed_K_omega_attitude;  ///< fix K_omega_i in (21), e.g. 0.9605
  std::optional<double> fixed_K_omega_thrust;    ///< fix K_omega (z) in (40), e.g. 0.9019

  /// The [design] keys (math/params.hpp); the K_omega ranges are the design's own bounds
  /// (design::VariableBounds): outside them (21) and (40) have no solution.
  static constexpr auto fields() {
    using G = GainDesignSettings;
    constexpr Range bounds =
        Range::closed(design::kDesignVariableLower, design::kDesignVariableUpper);
    return std::tuple{
        choice("gains", &G::source, "the [gains] section, or designed by LMIs (21) and (40)",
               {{"scenario", GainSource::Scenario}, {"design", GainSource::Design}}),
        field("fixed_K_omega_attitude", &G::fixed_K_omega_attitude, "N m s/rad", bounds,
              "fix K_omega_i in (21)"),
        field("fixed_K_omega_thrust", &G::fixed_K_omega_thrust, "1/s", bounds,
              "fix K_omega of (40)"),
    };
  }
  /// Throws InputError "<prefix>.<field> = <value>: expected ..." for a value out of range.
  void validate(const std::string& prefix = "design") const;
};

/// A pluggable part named by a scenario: `[controller] kind = "..."` with `[controller.params]`
/// (the same for [guidance]); the kind is looked up in the part's registry.
struct PartChoice {
  std::string kind;
  PartParamValues params;  ///< as given (checked against the kind's schema by validate())
};

struct Scenario {
  std::string name = "paper";
  std::string description;
  model::VehicleParams vehicle;
  control::ControllerConfig controller;  ///< [controller] and [gains]: the paper controller's
  guidance::GuidanceParams guidance;     ///< [guidance]: the potential field's
  PartChoice controller_choice{control::kPaperControllerKind, {}};  ///< [controller] kind, params
  PartChoice guidance_choice{guidance::kPaperGuidanceKind, {}};     ///< [guidance] kind, params
  world::RangeSensorConfig sensor;
  world::RectangularGust wind;
  std::vector<world::Obstacle> obstacles;
  Vec3 start_W{0.0, 1.5, 3.0};      ///< [m], z down
  Vec3 goal_W{4.0, 0.0, 1.1};       ///< [m], z down
  Vec3 start_euler{0.0, 0.0, 0.0};  ///< initial (phi, theta, psi) [rad]
  Vec3 start_v_W{0.0, 0.0, 0.0};    ///< initial velocity in W [m/s] ([mission] start_velocity)
  Vec3 start_omega_B{0.0, 0.0, 0.0};  ///< initial body rates [rad/s] ([mission] start_rates)
  SimulationSettings simulation;
  world::GroundPlane ground;  ///< [ground]: off by default
  StallSettings stall;        ///< [stall]: off by default
  MetricSettings metrics;     ///< [metrics]: settings of the figures that see windup
  GainDesignSettings gain_design;
  // Non-ideal parts and disturbances beyond the paper (docs/models.md), all off by default.
  double px4_yaw_headroom = 0.15;          ///< allocation px4/px4_airmode (docs/models.md)
  model::RotorDynamicsConfig rotor;        ///< first-order rotor lag, rate limit
  model::DragConfig drag;                  ///< body-axis drag on the air-relative velocity
  world::DrydenConfig turbulence;          ///< Dryden turbulence (wind velocity)
  world::OneCosineGust gust_1cos;          ///< 1-cosine discrete gust (wind velocity or force)
  world::RangeNoiseConfig range_noise;     ///< range-sensor noise and dropout
  world::StateNoiseConfig state_noise;     ///< noise on the state the controller sees
  /// [[faults]]: rotors that lose effectiveness during the run, in the plant only (the
  /// controller and the allocator do not know; model/rotor_faults.hpp). Empty by default.
  std::vector<model::RotorFault> faults;
  std::vector<CaseSpec> cases = paper_cases();
  /// An obstacle course (docs/course.md): when enabled, expand_course() appends the layout's
  /// obstacles to `obstacles`.
  world::CourseSettings course;
  /// How many of the last `obstacles` expand_course() generated (a written scenario keeps only
  /// the others and the [course] table, so reading it back generates them again).
  std::size_t course_obstacle_count = 0;
  /// [course.vary]: the vehicle drawn per (layout, trial) of a course (sim/vary.hpp).
  CourseVary course_vary;
  /// Set by apply_course_vary(): the scenario's own values it replaced and the drawn values (a
  /// written scenario keeps the former, so reading it back draws again).
  std::optional<VaryApplied> vary_applied;

  /// Validates every part; also geometry (start/goal outside obstacles).
  void validate() const;
  /// Legal but suspicious settings (e.g. a vehicle that cannot hover); the run still goes on.
  std::vector<std::string> warnings() const;
  /// The chosen parts' parameters resolved against their schemas (throw InputError as
  /// validate() does).
  PartParams controller_params() const;
  PartParams guidance_params() const;
  /// Finds a case by name or 1-based index ("1", "2", "3"); throws InputError if absent.
  const CaseSpec& find_case(const std::string& key) const;
};

/// Appends the obstacles of the scenario's course layout (when course.enabled and not yet
/// expanded) and sets course_obstacle_count. sc.course must be valid. Throws InputError
/// "course.family = ...: ..." when the family does not fit between the start and the goal.
void expand_course(Scenario& sc);

}  // namespace awquad::sim
