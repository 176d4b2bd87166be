#include "awquad/world/range_sensor.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <string>

#include "awquad/math/assert.hpp"
#include "awquad/math/error.hpp"

namespace awquad::world {
namespace {

// Relative slack when counting grid steps, so 360 / 5 gives exactly 72 azimuths despite rounding.
constexpr double kGridSlack = 1e-9;

/// Throws unless lo < value <= hi and finite.
void require_in_half_open(const std::string& field, double value, double lo, double hi) {
  require_finite(field, value);
  if (!(value > lo && value <= hi))
    throw InputError(fmt::format("{} = {}: expected a value in ({}, {}]", field,
                                 format_value(value), format_value(lo), format_value(hi)));
}

/// Throws unless lo < value < hi and finite.
void require_in_open(const std::string& field, double value, double lo, double hi) {
  require_finite(field, value);
  if (!(value > lo && value < hi))
    throw InputError(fmt::format("{} = {}: expected a value in ({}, {})", field,
                                 format_value(value), format_value(lo), format_value(hi)));
}

/// Number of azimuths k * step in [0, 360).
double omni_azimuth_count(double step_deg) {
  return std::ceil(360.0 / step_deg * (1.0 - kGridSlack));
}
/// Number of elevations min + k * step in [min, max].
double omni_elevation_count(double min_deg, double max_deg, double step_deg) {
  return std::floor((max_deg - min_deg) / step_deg * (1.0 + kGridSlack) + kGridSlack) + 1.0;
}

}  // namespace

void RangeSensorConfig::validate() const {
  if (kind != Kind::Omni && kind != Kind::DepthCamera)
    throw InputError(
        fmt::format("sensor.kind = {}: expected omni or depth_camera", static_cast<int>(kind)));
  require_in_range("sensor.range_min_m", range_min_m, 0.0, 1e4);
  require_in_half_open("sensor.range_max_m", range_max_m, 0.0, 1e4);
  if (!(range_min_m < range_max_m))
    throw InputError(
        fmt::format("sensor.range_max_m = {}: expected a value > sensor.range_min_m = {}",
                    format_value(range_max_m), format_value(range_min_m)));
  require_in_half_open("sensor.rate_hz", rate_hz, 0.0, 1e4);

  require_in_half_open("sensor.azimuth_step_deg", azimuth_step_deg, 0.0, 360.0);
  require_in_range("sensor.elevation_min_deg", elevation_min_deg, -90.0, 90.0);
  require_in_range("sensor.elevation_max_deg", elevation_max_deg, -90.0, 90.0);
  if (elevation_max_deg < elevation_min_deg)
    throw InputError(fmt::format(
        "sensor.elevation_max_deg = {}: expected a value >= sensor.elevation_min_deg = {}",
        format_value(elevation_max_deg), format_value(elevation_min_deg)));
  require_in_half_open("sensor.elevation_step_deg", elevation_step_deg, 0.0, 180.0);
  const double omni_rays =
      omni_azimuth_count(azimuth_step_deg) *
      omni_elevation_count(elevation_min_deg, elevation_max_deg, elevation_step_deg);
  if (omni_rays > static_cast<double>(max_ray_count))
    throw InputError(fmt::format(
        "sensor.azimuth_step_deg = {}, sensor.elevation_step_deg = {}: expected at most {} omni "
        "rays, got {}",
        format_value(azimuth_step_deg), format_value(elevation_step_deg), max_ray_count,
        format_value(omni_rays)));

  require_in_open("sensor.fov_h_deg", fov_h_deg, 0.0, 180.0);
  require_in_open("sensor.fov_v_deg", fov_v_deg, 0.0, 180.0);
  require_in_range("sensor.columns", columns, 1.0, 4096.0);
  require_in_range("sensor.rows", rows, 1.0, 4096.0);
}

RangeSensor::RangeSensor(const RangeSensorConfig& config) : config_(config) {
  config_.validate();
  if (config_.kind == RangeSensorConfig::Kind::Omni) {
    const auto n_az = static_cast<std::size_t>(omni_azimuth_count(config_.azimuth_step_deg));
    const auto n_el = static_cast<std::size_t>(omni_elevation_count(
        config_.elevation_min_deg, config_.elevation_max_deg, config_.elevation_step_deg));
    dirs_B_.reserve(n_az * n_el);
    for (std::size_t i = 0; i < n_el; ++i) {
      const double el =
          (config_.elevation_min_deg + static_cast<double>(i) * config_.elevation_step_deg) *
          kDegToRad;
      for (std::size_t j = 0; j < n_az; ++j) {
        const double az = static_cast<double>(j) * config_.azimuth_step_deg * kDegToRad;
        // Elevation is positive up, i.e. towards body -z.
        dirs_B_.emplace_back(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                             -std::sin(el));
      }
    }
  } else {
    const auto n_col = static_cast<std::size_t>(config_.columns);
    const auto n_row = static_cast<std::size_t>(config_.rows);
    const double fov_h = config_.fov_h_deg * kDegToRad;
    const double fov_v = config_.fov_v_deg * kDegToRad;
    dirs_B_.reserve(n_col * n_row);
    for (std::size_t i = 0; i < n_row; ++i) {
      // Up-angle of the pixel centre: row 0 is the top row.
      const double el =
          0.5 * fov_v - (static_cast<double>(i) + 0.5) * fov_v / static_cast<double>(n_row);
      for (std::size_t j = 0; j < n_col; ++j) {
        // Azimuth of the pixel centre: negative = left (body -y).
        const double az =
            -0.5 * fov_h + (static_cast<double>(j) + 0.5) * fov_h / static_cast<double>(n_col);
        dirs_B_.push_back(Vec3(1.0, std::tan(az), -std::tan(el)).normalized());
      }
    }
  }
  AWQUAD_ASSERT(!dirs_B_.empty() && dirs_B_.size() <= RangeSensorConfig::max_ray_count,
                "RangeSensor: ray count out of range after validation");
}

void RangeSensor::scan(const World& world, const Vec3& p_W, const Mat3& R_WB,
                       std::vector<Vec3>& hits_B) const {
  hits_B.clear();
  for (const Vec3& dir_B : dirs_B_) {
    const Vec3 dir_W = R_WB * dir_B;
    const std::optional<double> range_m = world.raycast(p_W, dir_W, config_.range_max_m);
    if (range_m && *range_m >= config_.range_min_m) hits_B.push_back(*range_m * dir_B);
  }
}

}  // namespace awquad::world
