#include "awquad/world/gusts.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "awquad/math/error.hpp"

namespace awquad::world {

void OneCosineGust::validate(const std::string& p) const { validate_fields(*this, p); }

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
