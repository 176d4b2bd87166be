#pragma once
/// @file A course over a family of vehicles: `[course.vary]` (docs/course.md, "A family of
/// vehicles"). Each entry draws one vehicle parameter per (layout, trial) of a course from a
/// seeded distribution, so a finding is checked on many vehicles instead of one.
///
/// The draw of entry p for layout L, trial T of the course seeded with S is a pure function of
/// (S, L, T, p): its generator is seeded with vary_seed(S, L, T, p), one generator per entry,
/// so a draw does not depend on which other entries exist, on the case, on -j or on the shard.
/// Every case of one (layout, trial) flies the same vehicle: the comparisons stay paired.
///
/// The drawn vehicle is the vehicle: the plant and the controller (its model-based terms, the
/// mixer, designed gains) are built from the same drawn parameters.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "awquad/math/params.hpp"
#include "awquad/model/rotor_dynamics.hpp"
#include "awquad/model/vehicle_params.hpp"
#include "awquad/world/noise.hpp"

namespace awquad::sim {

struct Scenario;

enum class VaryDist {
  Uniform,  ///< uniform in [low, high]
  Normal,   ///< normal(mean, std) truncated to [low, high] (rejection)
};

/// One entry of [course.vary], e.g. `mass = { dist = "uniform", low = 0.9, high = 1.1,
/// relative = true }`. relative: the draw multiplies the scenario's own (nominal) value;
/// otherwise it is the value. The unit of low, high, mean and std is the parameter's (1 when
/// relative).
struct VaryDistribution {
  VaryDist dist = VaryDist::Uniform;
  std::optional<double> low;      ///< uniform: lower bound; normal: lower truncation bound
  std::optional<double> high;     ///< uniform: upper bound; normal: upper truncation bound
  std::optional<double> mean;     ///< normal only
  std::optional<double> std_dev;  ///< normal only, > 0
  bool relative = false;

  /// The keys of a [course.vary.<name>] table (math/params.hpp).
  static constexpr auto fields() {
    using D = VaryDistribution;
    return std::tuple{
        choice("dist", &D::dist, "the distribution",
               {{"uniform", VaryDist::Uniform}, {"normal", VaryDist::Normal}}),
        field("low", &D::low, "param", Range::finite(),
              "lower bound (uniform) or truncation bound (normal); required"),
        field("high", &D::high, "param", Range::finite(),
              "upper bound (uniform) or truncation bound (normal); required, >= low"),
        field("mean", &D::mean, "param", Range::finite(), "mean of a normal"),
        field("std", &D::std_dev, "param", Range::positive(), "standard deviation of a normal"),
        field("relative", &D::relative, "the draw multiplies the scenario's value"),
    };
  }
};

/// The parameters a course can vary, in a fixed order (the index is part of the draw's seed:
/// new parameters are appended, never inserted).
enum class VaryParam : std::size_t {
  WMax,           ///< vehicle.rotor_speed_max [rad/s]
  Mass,           ///< vehicle.mass [kg] (the body, before a payload)
  Inertia,        ///< vehicle.inertia, all three scaled by one factor (relative only)
  RotorTau,       ///< rotor.time_constant, the motor lag [s]
  PositionSigma,  ///< noise.state.position_sigma [m]
  VelocitySigma,  ///< noise.state.velocity_sigma [m/s]
  AttitudeSigma,  ///< noise.state.attitude_sigma [rad]
  RateSigma,      ///< noise.state.rate_sigma [rad/s]
  PayloadMass,    ///< an added point mass [kg] (absolute only)
  PayloadX,       ///< its offset along x_B from the body's centre of mass [m] (absolute only)
  PayloadY,       ///< its offset along y_B [m] (absolute only)
};
inline constexpr std::size_t kVaryParamCount = 11;

/// The [course.vary] key, unit and target of each VaryParam.
struct VaryParamInfo {
  const char* key;   ///< "w_max", ... (the key in [course.vary], the results.csv column vary.<key>)
  const char* unit;  ///< of the drawn value
  const char* target;  ///< the scenario key it replaces ("vehicle.rotor_speed_max"), or a note
  Range range;         ///< the values the parameter may take
  bool relative_ok, absolute_ok;
};
const std::array<VaryParamInfo, kVaryParamCount>& vary_params();

/// [course.vary]: the trials per layout and the entries (unset: not varied).
struct CourseVary {
  int trials = 1;  ///< trials per layout (awquad course sweeps course.trial over 0 .. trials-1)
  std::array<std::optional<VaryDistribution>, kVaryParamCount> entries{};

  static constexpr auto fields() {
    using C = CourseVary;
    return std::tuple{field("trials", &C::trials, "1", Range::closed(1.0, 10000.0),
                            "trials (vehicle draws) per layout")};
  }
  /// Some entry is set.
  bool any() const;
  /// Some entry is set or trials > 1 (the table is written).
  bool active() const { return any() || trials > 1; }
};

/// The scenario's own values a vary replaced (so that a written scenario keeps them, and
/// reading it back draws again), and the drawn values (results.csv columns vary.<key>).
struct VaryApplied {
  model::VehicleParams vehicle;
  model::RotorDynamicsConfig rotor;
  world::StateNoiseConfig state_noise;
  std::vector<std::pair<std::string, double>> drawn;  ///< ("vary.<key>", value), in VaryParam order
};

/// The seed of the draw of parameter `param` for (layout, trial) of the course seeded with
/// `course_seed`: item_seed chained over the course seed (salted, so that a draw is not a
/// layout's generator), the layout, the trial and the parameter index.
std::uint64_t vary_seed(std::uint64_t course_seed, std::uint64_t layout, std::uint64_t trial,
                        std::size_t param);

/// One draw of d (valid: validate_course_vary) from a generator seeded with `seed`; within
/// [low, high].
double draw_vary(const VaryDistribution& d, std::uint64_t seed);

/// Throws InputError "course.vary.<key>...: expected ..." for an entry that is not a complete,
/// valid distribution, or whose draws (times the scenario's value when relative) can leave the
/// parameter's range; and for course.trial >= course.vary.trials.
void validate_course_vary(const Scenario& sc);

/// Draws the vehicle of the scenario's (course.seed, course.layout, course.trial) when
/// course.enabled and [course.vary] has entries (once: sc.vary_applied is set). The scenario
/// must be valid. Throws InputError "course.vary (layout L, trial T): ..." when the drawn
/// vehicle is not one (e.g. a payload offset whose mixer cannot hover).
void apply_course_vary(Scenario& sc);

}  // namespace awquad::sim
