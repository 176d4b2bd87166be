#include "awquad/world/range_sensor.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "awquad/math/assert.hpp"
#include "awquad/math/error.hpp"

namespace awquad::world {
namespace {

// Relative slack when counting grid steps, so 360 / 5 gives exactly 72 azimuths despite rounding.
constexpr double kGridSlack = 1e-9;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::uint32_t kRaysPerLeaf = 8;
constexpr int kMaxConeDepth = 64;
/// Slack of the cone tests, in cosine (and relative distance): far above the rounding of the
/// rotations, so no ray that can hit is skipped.
constexpr double kConeSlack = 1e-9;

/// Per-thread work arrays of a scan: the directions in W in tree order, the nearest range
/// per ray, the obstacles in range.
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
  const auto n = static_cast<std::uint32_t>(dirs_B_.size());
  perm_.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) perm_[i] = i;
  cones_.reserve(2 * (n / kRaysPerLeaf + 1));
  build_cones(0, n);
  pos_.resize(n);
  bx_.resize(n);
  by_.resize(n);
  bz_.resize(n);
  for (std::uint32_t j = 0; j < n; ++j) {
    pos_[perm_[j]] = j;
    bx_[j] = dirs_B_[perm_[j]].x();
    by_[j] = dirs_B_[perm_[j]].y();
    bz_[j] = dirs_B_[perm_[j]].z();
  }
}

std::uint32_t RangeSensor::build_cones(std::uint32_t begin, std::uint32_t end) {
  const auto index = static_cast<std::uint32_t>(cones_.size());
  cones_.emplace_back();
  Vec3 sum = Vec3::Zero(), lo = Vec3::Constant(kInf), hi = Vec3::Constant(-kInf);
  for (std::uint32_t j = begin; j < end; ++j) {
    const Vec3& d = dirs_B_[perm_[j]];
    sum += d;
    lo = lo.cwiseMin(d);
    hi = hi.cwiseMax(d);
  }
  ConeNode node;
  node.begin = begin;
  node.end = end;
  node.axis_B = sum.norm() > 1e-6 ? Vec3(sum.normalized()) : dirs_B_[perm_[begin]];
  double cos_half = 1.0;
  for (std::uint32_t j = begin; j < end; ++j)
    cos_half = std::min(cos_half, node.axis_B.dot(dirs_B_[perm_[j]]));
  node.cos_half = std::max(-1.0, cos_half - kConeSlack);
  node.sin_half = std::sqrt(std::max(0.0, 1.0 - node.cos_half * node.cos_half));
  cones_[index] = node;
  if (end - begin <= kRaysPerLeaf) return index;
  // Median split along the widest spread of the directions (ties by index: deterministic).
  int axis = 0;
  (hi - lo).maxCoeff(&axis);
  const std::uint32_t mid = begin + (end - begin) / 2;
  std::nth_element(perm_.begin() + begin, perm_.begin() + mid, perm_.begin() + end,
                   [&](std::uint32_t a, std::uint32_t b) {
                     const double ca = dirs_B_[a][axis], cb = dirs_B_[b][axis];
                     return ca < cb || (ca == cb && a < b);
                   });
  build_cones(begin, mid);
  const std::uint32_t right = build_cones(mid, end);
  cones_[index].right = right;
  return index;
}

void RangeSensor::Workspace::reserve(std::size_t rays, std::size_t obstacles) {
  if (dx.size() < rays) {
    dx.resize(rays);
    dy.resize(rays);
    dz.resize(rays);
    best.resize(rays);
  }
  // Room for every obstacle of the world (at least 256): obstacles_near never grows it.
  if (near.capacity() < obstacles || near.capacity() < 256)
    near.reserve(std::max<std::size_t>(256, obstacles));
}

void RangeSensor::scan(const World& world, const Vec3& p_W, const Mat3& R_WB,
                       std::vector<Vec3>& hits_B) const {
  thread_local Workspace w;
  scan(world, p_W, R_WB, hits_B, w);
}

void RangeSensor::scan(const World& world, const Vec3& p_W, const Mat3& R_WB,
                       std::vector<Vec3>& hits_B, Workspace& w) const {
  hits_B.clear();
  const std::size_t n = dirs_B_.size();
  w.reserve(n, world.obstacles().size());
  double* dx = w.dx.data();
  double* dy = w.dy.data();
  double* dz = w.dz.data();
  double* best = w.best.data();
  rotate_rays(R_WB, bx_.data(), by_.data(), bz_.data(), n, dx, dy, dz, best);
  const RaySoA rays{dx, dy, dz, best};
  const double range_max = config_.range_max_m;
  // Every obstacle with a point within range (the directions are unit up to rounding).
  world.obstacles_near(p_W, range_max * (1.0 + 1e-6) + 1e-9, w.near);
  const std::vector<FlatObstacle>& flat = world.flat_obstacles();
  for (const std::uint32_t idx : w.near) {  // increasing index: World::raycast's tie rule
    const FlatObstacle& f = flat[idx];
    const Vec3 c_B = R_WB.transpose() * (f.center_W - p_W);
    const double D = c_B.norm();
    const double rho = f.bound_radius_m;
    if (D <= rho * (1.0 + kConeSlack) + kConeSlack) {  // the sensor is inside the ball
      cast_rays(f, p_W, rays, 0, n, range_max);
      continue;
    }
    // A ray meets the ball iff its angle to c_B is <= beta, sin(beta) = rho / D; a cone of
    // half-angle alpha holds such a ray only if angle(axis, c_B) <= alpha + beta.
    const double sin_b = rho / D;
    const double cos_b = std::sqrt(std::max(0.0, 1.0 - sin_b * sin_b));
    std::uint32_t stack[kMaxConeDepth];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const std::uint32_t i = stack[--top];
      const ConeNode& c = cones_[i];
      const bool meets = c.cos_half <= -cos_b ||  // alpha + beta >= pi
                         c.axis_B.dot(c_B) >=
                             D * (c.cos_half * cos_b - c.sin_half * sin_b - kConeSlack);
      if (!meets) continue;
      if (c.right == 0) {
        cast_rays(f, p_W, rays, c.begin, c.end, range_max);
        continue;
      }
      AWQUAD_ASSERT(top + 2 <= kMaxConeDepth, "RangeSensor::scan: cone tree too deep");
      stack[top++] = c.right;
      stack[top++] = i + 1;
    }
  }
  const double range_min = config_.range_min_m;
  for (std::size_t i = 0; i < n; ++i) {
    const double s = best[pos_[i]];
    if (s <= range_max && s >= range_min) hits_B.push_back(s * dirs_B_[i]);
  }
}

}  // namespace awquad::world
