#include "awquad/sim/vary.hpp"

#include <fmt/format.h>

#include <cmath>
#include <random>

#include "awquad/math/assert.hpp"
#include "awquad/math/error.hpp"
#include "awquad/math/random.hpp"
#include "awquad/sim/scenario.hpp"

namespace awquad::sim {

namespace {

/// Salt of the draws' seeds: a vehicle draw never reuses a layout generator's seed.
constexpr std::uint64_t kVarySalt = 0x7661727976617279ull;  // "varyvary"

/// The least probability a normal's truncation interval must hold: rejection then needs on
/// average at most 1000 draws, and kMaxRejections draws fail with probability < e^-1000.
constexpr double kMinTruncatedMass = 1e-3;
constexpr int kMaxRejections = 1000000;

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

}  // namespace

const std::array<VaryParamInfo, kVaryParamCount>& vary_params() {
  static const std::array<VaryParamInfo, kVaryParamCount> p = {{
      {"w_max", "rad/s", "vehicle.rotor_speed_max", Range::closed(1.0, 1e5), true, true},
      {"mass", "kg", "vehicle.mass", Range::closed(1e-3, 1e4), true, true},
      {"inertia", "1", "vehicle.inertia (each element scaled)", Range::closed(1e-3, 1e3), true,
       false},
      {"rotor_tau", "s", "rotor.time_constant", Range::closed(0.0, 10.0), true, true},
      {"position_sigma", "m", "noise.state.position_sigma", Range::closed(0.0, 100.0), true, true},
      {"velocity_sigma", "m/s", "noise.state.velocity_sigma", Range::closed(0.0, 100.0), true,
       true},
      {"attitude_sigma", "rad", "noise.state.attitude_sigma", Range::closed(0.0, 1.0), true, true},
      {"rate_sigma", "rad/s", "noise.state.rate_sigma", Range::closed(0.0, 100.0), true, true},
      {"payload_mass", "kg", "an added point mass", Range::closed(0.0, 1e4), false, true},
      {"payload_x", "m", "the payload's offset along x_B", Range::closed(-10.0, 10.0), false, true},
      {"payload_y", "m", "the payload's offset along y_B", Range::closed(-10.0, 10.0), false, true},
  }};
  return p;
}

bool CourseVary::any() const {
  for (const auto& e : entries)
    if (e) return true;
  return false;
}

std::uint64_t vary_seed(std::uint64_t course_seed, std::uint64_t layout, std::uint64_t trial,
                        std::size_t param) {
  return item_seed(item_seed(item_seed(course_seed ^ kVarySalt, layout), trial), param);
}

double draw_vary(const VaryDistribution& d, std::uint64_t seed) {
  AWQUAD_ASSERT(d.low && d.high && *d.low <= *d.high, "draw_vary: a validated distribution");
  std::mt19937_64 rng(seed);
  if (d.dist == VaryDist::Uniform)
    return *d.low == *d.high ? *d.low : uniform(rng, *d.low, *d.high);
  AWQUAD_ASSERT(d.mean && d.std_dev && *d.std_dev > 0.0, "draw_vary: a validated normal");
  for (int i = 0; i < kMaxRejections; ++i) {
    // Box-Muller (the cosine branch) from two portable uniforms; 1 - u in (0, 1] for the log.
    const double u1 = 1.0 - uniform01(rng), u2 = uniform01(rng);
    const double z = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
    const double x = *d.mean + *d.std_dev * z;
    if (x >= *d.low && x <= *d.high) return x;
  }
  AWQUAD_ASSERT(false, "draw_vary: a truncation interval validated to hold >= 0.1 %");
  return *d.low;
}

namespace {

/// The scenario's own value of parameter p (what a relative draw multiplies).
double nominal_value(const Scenario& sc, VaryParam p) {
  switch (p) {
    case VaryParam::WMax:
      return sc.vehicle.rotor_speed_max;
    case VaryParam::Mass:
      return sc.vehicle.mass_kg;
    case VaryParam::Inertia:
      return 1.0;
    case VaryParam::RotorTau:
      return sc.rotor.time_constant_s;
    case VaryParam::PositionSigma:
      return sc.state_noise.position_sigma_m;
    case VaryParam::VelocitySigma:
      return sc.state_noise.velocity_sigma_m_s;
    case VaryParam::AttitudeSigma:
      return sc.state_noise.attitude_sigma_rad;
    case VaryParam::RateSigma:
      return sc.state_noise.rate_sigma_rad_s;
    case VaryParam::PayloadMass:
    case VaryParam::PayloadX:
    case VaryParam::PayloadY:
      return 0.0;
  }
  return 0.0;
}

}  // namespace

void validate_course_vary(const Scenario& sc) {
  const CourseVary& v = sc.course_vary;
  validate_fields(v, "course.vary");
  if (v.trials > 1 && !v.any())
    throw InputError(
        fmt::format("course.vary.trials = {}: expected an entry in [course.vary] to "
                    "draw (without one every trial flies the same vehicle, and the "
                    "statistics would count each run {} times)",
                    v.trials, v.trials));
  if (sc.course.trial >= v.trials)
    throw InputError(
        fmt::format("course.trial = {}: expected a trial in 0 .. course.vary.trials "
                    "- 1 = {}",
                    sc.course.trial, v.trials - 1));
  for (std::size_t i = 0; i < kVaryParamCount; ++i) {
    if (!v.entries[i]) continue;
    const VaryDistribution& d = *v.entries[i];
    const VaryParamInfo& info = vary_params()[i];
    const std::string key = fmt::format("course.vary.{}", info.key);
    validate_fields(d, key);
    if (d.relative && !info.relative_ok)
      throw InputError(
          fmt::format("{}.relative = true: expected relative = false ({} has no "
                      "scenario value to scale: give its value in {})",
                      key, info.key, info.unit));
    if (!d.relative && !info.absolute_ok)
      throw InputError(
          fmt::format("{}.relative = false: expected relative = true ({} is a "
                      "factor on {})",
                      key, info.key, info.target));
    const char* dist = d.dist == VaryDist::Uniform ? "uniform" : "normal";
    if (!d.low || !d.high)
      throw InputError(
          fmt::format("{}: expected both low and high (the {} support{}), e.g. "
                      "{{ dist = \"{}\", low = 0.9, high = 1.1, relative = true }}",
                      key, dist, d.dist == VaryDist::Normal ? ": its truncation" : "", dist));
    if (*d.low > *d.high)
      throw InputError(fmt::format("{}.low = {}: expected low <= high = {}", key,
                                   format_value(*d.low), format_value(*d.high)));
    if (d.dist == VaryDist::Uniform) {
      if (d.mean || d.std_dev)
        throw InputError(
            fmt::format("{}.{}: not a key of dist = \"uniform\" (low and high "
                        "only; mean and std are a normal's)",
                        key, d.mean ? "mean" : "std"));
    } else {
      if (!d.mean || !d.std_dev)
        throw InputError(fmt::format("{}: expected mean and std with dist = \"normal\"", key));
      const double mass = normal_cdf((*d.high - *d.mean) / *d.std_dev) -
                          normal_cdf((*d.low - *d.mean) / *d.std_dev);
      if (!(mass >= kMinTruncatedMass))
        throw InputError(fmt::format(
            "{}.low = {}, high = {}: the truncation interval holds {} of normal(mean = {}, std = "
            "{}); expected at least {} (an interval nearer the mean, or a wider one)",
            key, format_value(*d.low), format_value(*d.high), format_value(mass),
            format_value(*d.mean), format_value(*d.std_dev), format_value(kMinTruncatedMass)));
    }
    // Every draw must give a value in the parameter's range.
    const double nominal = d.relative ? nominal_value(sc, static_cast<VaryParam>(i)) : 1.0;
    for (const auto& [end, x] : {std::pair{"low", *d.low}, std::pair{"high", *d.high}}) {
      const double value = nominal * x;
      if (!info.range.contains(value))
        throw InputError(fmt::format(
            "{}.{} = {}: gives {} = {}{}; expected draws {} ({} in {})", key, end, format_value(x),
            info.target, format_value(value),
            d.relative
                ? fmt::format(" ({} x the scenario's {})", format_value(x), format_value(nominal))
                : "",
            info.range.text(), info.key, info.unit));
    }
  }
  const auto has = [&](VaryParam p) { return v.entries[static_cast<std::size_t>(p)].has_value(); };
  if ((has(VaryParam::PayloadX) || has(VaryParam::PayloadY)) && !has(VaryParam::PayloadMass))
    throw InputError(
        fmt::format("course.vary.{}: a payload offset without a payload: expected a "
                    "course.vary.payload_mass entry too",
                    has(VaryParam::PayloadX) ? "payload_x" : "payload_y"));
}

void apply_course_vary(Scenario& sc) {
  if (!sc.course.enabled || !sc.course_vary.any() || sc.vary_applied) return;
  VaryApplied applied{sc.vehicle, sc.rotor, sc.state_noise, {}};
  std::array<double, kVaryParamCount> value{};
  std::array<bool, kVaryParamCount> set{};
  for (std::size_t i = 0; i < kVaryParamCount; ++i) {
    const auto& d = sc.course_vary.entries[i];
    if (!d) continue;
    const double x = draw_vary(*d, vary_seed(sc.course.seed, sc.course.layout,
                                             static_cast<std::uint64_t>(sc.course.trial), i));
    value[i] = d->relative ? x * nominal_value(sc, static_cast<VaryParam>(i)) : x;
    set[i] = true;
    applied.drawn.emplace_back(std::string("vary.") + vary_params()[i].key, value[i]);
  }
  const auto at = [&](VaryParam p) { return static_cast<std::size_t>(p); };
  const auto get = [&](VaryParam p, double fallback) {
    return set[at(p)] ? value[at(p)] : fallback;
  };
  model::VehicleParams& v = sc.vehicle;
  v.rotor_speed_max = get(VaryParam::WMax, v.rotor_speed_max);
  v.mass_kg = get(VaryParam::Mass, v.mass_kg);
  v.inertia_diag *= get(VaryParam::Inertia, 1.0);
  sc.rotor.time_constant_s = get(VaryParam::RotorTau, sc.rotor.time_constant_s);
  sc.state_noise.position_sigma_m = get(VaryParam::PositionSigma, sc.state_noise.position_sigma_m);
  sc.state_noise.velocity_sigma_m_s =
      get(VaryParam::VelocitySigma, sc.state_noise.velocity_sigma_m_s);
  sc.state_noise.attitude_sigma_rad =
      get(VaryParam::AttitudeSigma, sc.state_noise.attitude_sigma_rad);
  sc.state_noise.rate_sigma_rad_s = get(VaryParam::RateSigma, sc.state_noise.rate_sigma_rad_s);
  // A payload: a point mass m_p at r = (x, y, 0) from the body's centre of mass. The vehicle's
  // mass becomes m + m_p, its centre of mass moves by c = m_p r / (m + m_p) (the rotors, placed
  // relative to it, move by -c), and its inertia about the new centre gains the reduced mass
  // mu = m m_p / (m + m_p) times (|r|^2 1 - r r^T), of which the diagonal is kept (the model's
  // inertia is diagonal: the product of inertia mu x y is dropped).
  const double mp = get(VaryParam::PayloadMass, 0.0);
  const double px = get(VaryParam::PayloadX, 0.0), py = get(VaryParam::PayloadY, 0.0);
  if (mp > 0.0) {
    const double m = v.mass_kg, total = m + mp, mu = m * mp / total;
    v.inertia_diag += mu * Vec3(py * py, px * px, px * px + py * py);
    if (px != 0.0 || py != 0.0) {
      const Vec3 c_B = (mp / total) * Vec3(px, py, 0.0);
      const auto layout = v.rotor_layout();
      v.rotors.assign(layout.begin(), layout.end());
      for (model::Rotor& r : v.rotors) r.position_B -= c_B;
    }
    v.mass_kg = total;
  }
  try {
    sc.vehicle.validate("vehicle");
    sc.rotor.validate("rotor");
    sc.state_noise.validate("noise.state");
  } catch (const InputError& e) {
    throw InputError(fmt::format("course.vary (layout {}, trial {}): the drawn vehicle: {}",
                                 sc.course.layout, sc.course.trial, e.what()));
  }
  sc.vary_applied = std::move(applied);
}

}  // namespace awquad::sim
