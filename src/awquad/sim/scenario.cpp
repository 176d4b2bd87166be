#include "awquad/sim/scenario.hpp"

#include <cmath>

#include <fmt/format.h>

#include "awquad/design/conditions.hpp"
#include "awquad/math/error.hpp"
#include "awquad/math/names.hpp"
#include "awquad/math/user_text.hpp"

namespace awquad::sim {

void SimulationSettings::validate(const std::string& p) const {
  validate_fields(*this, p);
  const double ratio = control_dt() / dt_s;
  if (std::abs(ratio - std::round(ratio)) > 1e-9 * ratio || std::round(ratio) < 1.0)
    throw InputError(p + ".control_rate_hz = " + format_value(control_rate_hz) +
                     ": expected the control period 1/rate = " + format_value(control_dt()) +
                     " s to be a whole multiple (>= 1) of dt = " + format_value(dt_s) + " s");
}

void GainDesignSettings::validate(const std::string& p) const { validate_fields(*this, p); }

void StallSettings::validate(const std::string& p) const { validate_fields(*this, p); }

void MetricSettings::validate(const std::string& p) const { validate_fields(*this, p); }

int SimulationSettings::substeps() const {
  return static_cast<int>(std::lround(control_dt() / dt_s));
}

long SimulationSettings::control_steps() const {
  return std::lround(std::floor(duration_s / control_dt() + 1e-9));
}

std::vector<CaseSpec> paper_cases() {
  return {{"case1_no_saturation", false, false, std::nullopt},
          {"case2_saturation_no_awc", true, false, std::nullopt},
          {"case3_saturation_awc", true, true, std::nullopt}};
}

void Scenario::validate() const {
  require_safe_name("scenario.name", name);  // may name files and folders (docs/scenario.md)
  vehicle.validate("vehicle");
  controller.validate("controller");
  guidance.validate("guidance");
  (void)controller_params();
  (void)guidance_params();
  sensor.validate();
  wind.validate("wind");
  simulation.validate("simulation");
  {
    // The guidance is built once, so its own checks (e.g. the planner's grid size) fail here,
    // before any run.
    const PartParams gparams = guidance_params();
    const auto& e = guidance::guidance_registry().find("guidance.kind", guidance_choice.kind);
    (void)e.make({guidance, simulation.control_dt(), gparams, start_W, goal_W, vehicle.gravity,
                  simulation.collision_radius_m});
  }
  ground.validate("ground");
  stall.validate("stall");
  metrics.validate("metrics");
  actuation::AllocationConfig{actuation::AllocationStrategy::Clip, px4_yaw_headroom}.validate("actuation");
  rotor.validate("rotor");
  drag.validate("drag");
  turbulence.validate("turbulence");
  gust_1cos.validate("gust_1cos");
  course.validate("course");
  validate_course_vary(*this);
  range_noise.validate("noise.range");
  state_noise.validate("noise.state");
  for (std::size_t i = 0; i < faults.size(); ++i)
    faults[i].validate("faults[" + std::to_string(i) + "]", vehicle.rotor_count());
  // The design's own bounds on K_omega (design::VariableBounds): a value outside them has no
  // solution (and far outside it, e.g. 1e6, the solver diverges).
  gain_design.validate("design");
  for (int i = 0; i < 3; ++i) {
    require_in_range("mission.start[" + std::to_string(i) + "]", start_W[i],
                     -world::kMaxCoordinate_m, world::kMaxCoordinate_m);
    require_in_range("mission.goal[" + std::to_string(i) + "]", goal_W[i],
                     -world::kMaxCoordinate_m, world::kMaxCoordinate_m);
    require_in_range("mission.start_euler[" + std::to_string(i) + "]", start_euler[i], -M_PI / 2 + 1e-6,
                     M_PI / 2 - 1e-6);
  }
  // The start's velocity and rates inside the runaway bounds (else step 0 ends diverged).
  if (!(start_v_W.norm() < simulation.max_speed_m_s))
    throw InputError("mission.start_velocity = (" + format_value(start_v_W.x()) + ", " +
                     format_value(start_v_W.y()) + ", " + format_value(start_v_W.z()) +
                     ") m/s: expected a speed below simulation.max_speed = " +
                     format_value(simulation.max_speed_m_s) + " m/s");
  if (!(start_omega_B.norm() < simulation.max_rate_rad_s))
    throw InputError("mission.start_rates = (" + format_value(start_omega_B.x()) + ", " +
                     format_value(start_omega_B.y()) + ", " + format_value(start_omega_B.z()) +
                     ") rad/s: expected a rate below simulation.max_rate = " +
                     format_value(simulation.max_rate_rad_s) + " rad/s");
  for (std::size_t i = 0; i < obstacles.size(); ++i)
    world::validate(obstacles[i], "obstacles[" + std::to_string(i) + "]");
  // Start and goal clear of every obstacle; the message names the first one too near (its
  // index and type), so the reader can point at either line.
  const double rc = simulation.collision_radius_m;
  const auto require_clear = [&](const char* key, const Vec3& p_W) {
    for (std::size_t i = 0; i < obstacles.size(); ++i) {
      const double d = world::signed_distance(obstacles[i], p_W);
      if (d >= rc) continue;
      throw InputError(std::string(key) + " = (" + format_value(p_W.x()) + ", " +
                       format_value(p_W.y()) + ", " + format_value(p_W.z()) + "): " +
                       (d < 0 ? "inside" : "within " + format_value(d) + " m of") + " obstacles[" +
                       std::to_string(i) + "] (" + world::describe(obstacles[i]) +
                       "); expected a point at least simulation.collision_radius = " +
                       format_value(rc) + " m from every obstacle");
    }
  };
  require_clear("mission.start", start_W);
  require_clear("mission.goal", goal_W);
  if (ground.enabled)
    for (const auto& [key, p_W] : {std::pair{"mission.start", start_W}, std::pair{"mission.goal", goal_W}})
      if (ground.clearance_m(p_W) < rc)
        throw InputError(std::string(key) + "[2] = " + format_value(p_W.z()) +
                         ": expected a point at least simulation.collision_radius = " +
                         format_value(rc) + " m above the ground (ground.z = " +
                         format_value(ground.z_m) + ", z down): at most " +
                         format_value(ground.z_m - rc));
  if (cases.empty()) throw InputError("cases: expected at least one case");
  for (std::size_t i = 0; i < cases.size(); ++i) {
    // A case name becomes a directory name (<case>/trace.csv, docs/scenario.md "Names").
    require_safe_name("cases[" + std::to_string(i) + "].name", cases[i].name);
    (void)actuation::allocator_registry().find("cases[" + std::to_string(i) + "].allocation",
                                               cases[i].allocation);
    for (std::size_t j = 0; j < i; ++j)
      if (cases[j].name == cases[i].name)
        throw InputError("cases[" + std::to_string(i) + "].name = \"" + user_text(cases[i].name) +
                         "\": expected a unique name (also cases[" + std::to_string(j) + "])");
    if (const auto& aw = cases[i].antiwindup) {
      const std::string key = "cases[" + std::to_string(i) + "].antiwindup";
      if (cases[i].awc != (*aw == control::AntiWindup::StaticAwc))
        throw InputError(key + " = \"" + control::antiwindup_name(*aw) + "\": contradicts awc = " +
                         (cases[i].awc ? "true" : "false") +
                         " (antiwindup decides: awc must be true exactly for \"static_awc\")");
      if (controller_choice.kind == control::kPaperControllerKind &&
          *aw != control::AntiWindup::None && *aw != control::AntiWindup::StaticAwc)
        throw InputError(key + " = \"" + control::antiwindup_name(*aw) +
                         "\": expected \"none\" or \"static_awc\" with the paper's controller "
                         "(controller.kind = \"awc\" has no integrators; \"cascaded\" takes every scheme)");
    }
  }
}

std::vector<std::string> Scenario::warnings() const {
  std::vector<std::string> w;
  const double weight = vehicle.mass_kg * vehicle.gravity;
  if (vehicle.thrust_max() < weight)
    w.push_back("vehicle: the largest thrust N k w_max^2 = " + format_value(vehicle.thrust_max()) +
                " N is below the weight m g = " + format_value(weight) +
                " N: the vehicle cannot hover");
  if (vehicle.rotor_count() != model::kQuadRotorCount &&
      controller.awc_loop == control::AwcLoop::Exact)
    w.push_back("controller.awc_loop = \"exact\": the exact AWC loop inverts the 4x4 M of a "
                "quadrotor and this vehicle has " + std::to_string(vehicle.rotor_count()) +
                " rotors; the cases close the loop with the one-sample delay (set awc_loop = "
                "\"one_sample_delay\")");
  if (wind.enabled && wind.t_start_s >= simulation.duration_s)
    w.push_back("wind.t_start = " + format_value(wind.t_start_s) +
                " s is after the end of the run (simulation.duration = " +
                format_value(simulation.duration_s) + " s): the gust never acts");
  if ((turbulence.enabled || (gust_1cos.enabled &&
                              gust_1cos.acts_as == world::OneCosineGust::ActsAs::WindVelocity)) &&
      !drag.enabled())
    w.push_back("turbulence / gust_1cos act as a wind velocity, which reaches the vehicle only "
                "through drag, and [drag] is off: they have no effect");
  if (sensor.range_max_m < guidance.outer_axes_m.maxCoeff())
    w.push_back("sensor.range_max_m = " + format_value(sensor.range_max_m) +
                " m is shorter than the outer ellipsoid (" +
                format_value(guidance.outer_axes_m.maxCoeff()) +
                " m): obstacles are seen only once inside E_o");
  return w;
}

PartParams Scenario::controller_params() const {
  const auto& e = control::controller_registry().find("controller.kind", controller_choice.kind);
  return PartParams::resolve(e.params, controller_choice.params, "controller.params", e.name);
}

PartParams Scenario::guidance_params() const {
  const auto& e = guidance::guidance_registry().find("guidance.kind", guidance_choice.kind);
  return PartParams::resolve(e.params, guidance_choice.params, "guidance.params", e.name);
}

const CaseSpec& Scenario::find_case(const std::string& key) const {
  for (std::size_t i = 0; i < cases.size(); ++i)
    if (cases[i].name == key || std::to_string(i + 1) == key) return cases[i];
  std::string names;
  for (std::size_t i = 0; i < cases.size(); ++i)
    names += (i ? ", " : "") + std::to_string(i + 1) + " (" + cases[i].name + ")";
  throw InputError("case \"" + user_text(key) + "\": expected one of " + names + " or all");
}

void expand_course(Scenario& sc) {
  if (!sc.course.enabled || sc.course_obstacle_count > 0) return;
  const world::CourseLayout L =
      world::generate_course(sc.course.config, sc.start_W, sc.goal_W, sc.course.seed, sc.course.layout);
  if (L.status == world::CourseStatus::TooManyObstacles) throw InputError(L.message);  // names its key
  if (L.status != world::CourseStatus::Ok)
    throw InputError(fmt::format("course.family = \"{}\": {}",
                                 world::course_family_name(sc.course.config.family), L.message));
  sc.obstacles.insert(sc.obstacles.end(), L.obstacles.begin(), L.obstacles.end());
  sc.course_obstacle_count = L.obstacles.size();
}

}  // namespace awquad::sim
