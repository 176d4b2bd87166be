#include "awquad/world/gusts.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "awquad/math/error.hpp"

namespace awquad::world {

void OneCosineGust::validate(const std::string& p) const {
  if (shape != Shape::FullCycle && shape != Shape::Ramp)
    throw InputError(
        fmt::format("{}.shape = {}: expected full_cycle or ramp", p, static_cast<int>(shape)));
  if (acts_as != ActsAs::WindVelocity && acts_as != ActsAs::Force)
    throw InputError(fmt::format("{}.acts_as = {}: expected wind_velocity or force", p,
                                 static_cast<int>(acts_as)));
  require_in_range(p + ".amplitude_m_s", amplitude_m_s, 0.0, 100.0);
  require_in_range(p + ".amplitude_N", amplitude_N, 0.0, 1e4);
  require_greater(p + ".length", length_m, 0.0);
  require_in_range(p + ".length", length_m, 0.0, 1e5);
  require_greater(p + ".speed", speed_m_s, 0.0);
  require_in_range(p + ".speed", speed_m_s, 0.0, 1000.0);
  require_at_least(p + ".t_start", t_start_s, 0.0);
  require_in_range(p + ".azimuth_deg", azimuth_deg, -720.0, 720.0);
  require_in_range(p + ".elevation_deg", elevation_deg, -90.0, 90.0);
}

Vec3 OneCosineGust::direction_W() const {
  return direction_from_azimuth_elevation_deg(azimuth_deg, elevation_deg);
}

double OneCosineGust::profile(double t_s) const {
  const double x = speed_m_s * (t_s - t_start_s);  // distance into the gust [m]
  if (x < 0.0) return 0.0;
  const double x_end = shape == Shape::Ramp ? length_m : 2.0 * length_m;
  if (x > x_end) return shape == Shape::Ramp ? 1.0 : 0.0;
  return 0.5 * (1.0 - std::cos(std::numbers::pi * x / length_m));
}

Vec3 OneCosineGust::velocity_W(double t_s) const {
  if (!enabled || acts_as != ActsAs::WindVelocity) return Vec3::Zero();
  return amplitude_m_s * profile(t_s) * direction_W();
}

Vec3 OneCosineGust::force_W(double t_s) const {
  if (!enabled || acts_as != ActsAs::Force) return Vec3::Zero();
  return amplitude_N * profile(t_s) * direction_W();
}

}  // namespace awquad::world
