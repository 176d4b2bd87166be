#include "awquad/world/range_sensor.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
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

/// An upper bound on the nodes of the cone tree over n rays: a node of more than kRaysPerLeaf
/// rays splits in two halves, so every leaf holds at least kRaysPerLeaf / 2 rays (or is the
/// root) and there are at most 2 n / (kRaysPerLeaf / 2) - 1 nodes.
std::size_t cone_capacity(std::size_t rays) { return rays / (kRaysPerLeaf / 4) + 2; }

/// The half-space tests are used for an obstacle whose bounding ball is seen under a half-angle
/// of more than asin(kPlanesMinSinBall) (or holds the sensor).
constexpr double kPlanesMinSinBall = 0.5;
/// Up to this many obstacles in range, the rays are rotated leaf by leaf as the tests reach
/// them; beyond, all at once (nearly every leaf is reached).
constexpr std::size_t kLazyMaxObstacles = 8;

/// Relative and absolute widening of sin^2 of a cylinder's tangent half-angle: far above the
/// rounding of the kernel's discriminant (about 1e-15 in sin^2), so a ray the kernel finds
/// grazing the side is inside the wedge.
constexpr double kWedgeRel = 1e-6;
constexpr double kWedgeAbs = 1e-10;
/// Above this sin^2 (the sensor within about 1.01 radii of the axis) the wedge is not used.
constexpr double kWedgeMaxSin2 = 0.98;

/// Unit normals n_W of planes through the sensor at p_W such that a ray of direction d_W can
/// hit the obstacle (by the kernel's arithmetic in ray_batch.cpp) only if d_W . n_W >= 0 for
/// every one; returns how many (at most 4). Cylinder: the two vertical planes tangent to it
/// (if the sensor is outside the infinite cylinder, not too close to it) and the plane of the
/// cap facing the sensor (if the sensor is above or below it). Box: the plane of each face
/// whose outside the sensor is in. Sphere: none (its bounding ball is tight).
int direction_half_spaces(const FlatObstacle& f, const Vec3& p_W, Vec3* n_W) {
  int np = 0;
  const Vec3 m = p_W - f.center_W;  // the kernels' m = origin - centre, same bits
  switch (f.kind) {
    case FlatObstacle::Kind::Cylinder: {
      // The kernel's c (same operations): c <= 0 (inside the infinite cylinder) may hit with
      // any direction. Outside, a hit needs b < 0 and a discriminant >= 0: the angle theta
      // between d_xy and -m_xy has sin^2 theta <= r^2 / |m_xy|^2 (up to rounding) and cos
      // theta > 0, the wedge between the two tangent planes.
      const double d2 = m.x() * m.x() + m.y() * m.y();
      const double c = d2 - f.radius_sq_m2;
      const double s2 = f.radius_sq_m2 / d2 * (1.0 + kWedgeRel) + kWedgeAbs;
      if (c > 0.0 && s2 < kWedgeMaxSin2) {
        const double s = std::sqrt(s2), cg = std::sqrt(1.0 - s2), d = std::sqrt(d2);
        const double ux = -m.x() / d, uy = -m.y() / d;  // towards the axis
        n_W[np++] = Vec3(s * ux + cg * uy, -cg * ux + s * uy, 0.0);
        n_W[np++] = Vec3(s * ux - cg * uy, cg * ux + s * uy, 0.0);
      }
      // Above the top (W z down) a hit needs d_z > 0; below the bottom d_z < 0 (the slab).
      if (m.z() < -f.half_height_m) n_W[np++] = Vec3(0.0, 0.0, 1.0);
      if (m.z() > f.half_height_m) n_W[np++] = Vec3(0.0, 0.0, -1.0);
      break;
    }
    case FlatObstacle::Kind::Box:
      // Outside a slab, the kernel's slab is empty unless d moves towards it (d != 0).
      for (int k = 0; k < 3; ++k) {
        if (p_W[k] < f.lo_W[k]) n_W[np++] = Vec3::Unit(k);
        if (p_W[k] > f.hi_W[k]) n_W[np++] = -Vec3::Unit(k);
      }
      break;
    case FlatObstacle::Kind::Sphere: break;
  }
  return np;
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
  validate_fields(*this, "sensor");
  if (!(range_min_m < range_max_m))
    throw InputError(
        fmt::format("sensor.range_max_m = {}: expected a value > sensor.range_min_m = {}",
                    format_value(range_max_m), format_value(range_min_m)));
  if (elevation_max_deg < elevation_min_deg)
    throw InputError(fmt::format(
        "sensor.elevation_max_deg = {}: expected a value >= sensor.elevation_min_deg = {}",
        format_value(elevation_max_deg), format_value(elevation_min_deg)));
  const double omni_rays =
      omni_azimuth_count(azimuth_step_deg) *
      omni_elevation_count(elevation_min_deg, elevation_max_deg, elevation_step_deg);
  if (omni_rays > static_cast<double>(max_ray_count))
    throw InputError(fmt::format(
        "sensor.azimuth_step_deg = {}, sensor.elevation_step_deg = {}: expected at most {} omni "
        "rays, got {}",
        format_value(azimuth_step_deg), format_value(elevation_step_deg), max_ray_count,
        format_value(omni_rays)));
}

std::size_t RangeSensorConfig::ray_count() const {
  if (kind == Kind::DepthCamera)
    return static_cast<std::size_t>(std::max(columns, 0)) * static_cast<std::size_t>(std::max(rows, 0));
  return static_cast<std::size_t>(
      omni_azimuth_count(azimuth_step_deg) *
      omni_elevation_count(elevation_min_deg, elevation_max_deg, elevation_step_deg));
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
  AWQUAD_ASSERT(dirs_B_.size() == config_.ray_count(), "RangeSensor: ray count differs from ray_count()");
  AWQUAD_ASSERT(!dirs_B_.empty() && dirs_B_.size() <= RangeSensorConfig::max_ray_count,
                "RangeSensor: ray count out of range after validation");
  const auto n = static_cast<std::uint32_t>(dirs_B_.size());
  perm_.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) perm_[i] = i;
  cones_.reserve(2 * (n / kRaysPerLeaf + 1));
  build_cones(0, n);
  AWQUAD_ASSERT(cones_.size() <= cone_capacity(n), "RangeSensor: cone tree larger than its bound");
  for (std::uint32_t i = 0; i < cones_.size(); ++i)
    if (cones_[i].right == 0) leaves_.push_back(i);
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
  const std::size_t cones = cone_capacity(rays);
  if (leaf_scan.size() < cones) {
    leaf_scan.resize(cones, 0u);  // ids of earlier scans are < scan_id: new entries are 0
    touched.resize(cones);
  }
  if (hit_mask.size() < (rays + 63) / 64) hit_mask.resize((rays + 63) / 64);
}

inline bool RangeSensor::cone_meets_half_spaces(const ConeNode& c, const Vec3* n_B, int np) {
  // The cone (axis a, half-angle alpha <= 90 deg) holds a d with d . n >= 0 iff
  // a . n >= -sin(alpha); a cone wider than a hemisphere meets every half-space.
  if (c.cos_half <= 0.0) return true;
  for (int k = 0; k < np; ++k)
    if (c.axis_B.dot(n_B[k]) < -c.sin_half - kConeSlack) return false;
  return true;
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
  if (++w.scan_id == 0) {  // wrapped after 2^32 scans: forget every earlier scan
    std::fill(w.leaf_scan.begin(), w.leaf_scan.end(), 0u);
    w.scan_id = 1;
  }
  w.n_touched = 0;
  const double range_max = config_.range_max_m;
  // Every obstacle with a point within range (the directions are unit up to rounding).
  world.obstacles_near(p_W, range_max * (1.0 + 1e-6) + 1e-9, w.near);
  const RaySoA rays{w.dx.data(), w.dy.data(), w.dz.data(), w.best.data()};
  // With few obstacles in range, the rays of a leaf are rotated to W (rotate_rays: the same
  // bits as all at once) when an obstacle's test first reaches the leaf, and the others are
  // neither rotated nor read; with many, nearly every leaf is reached: all at once.
  bool all_rotated = false;
  const auto rotate_all = [&] {
    rotate_rays(R_WB, bx_.data(), by_.data(), bz_.data(), n, w.dx.data(), w.dy.data(),
                w.dz.data(), w.best.data());
    all_rotated = true;
  };
  if (w.near.size() > kLazyMaxObstacles) rotate_all();
  std::uint32_t* const leaf_scan = w.leaf_scan.data();
  std::uint32_t* const touched = w.touched.data();
  const std::uint32_t scan_id = w.scan_id;
  std::size_t n_touched = 0;
  const auto touch = [&](std::uint32_t node) {
    if (all_rotated || leaf_scan[node] == scan_id) return;
    leaf_scan[node] = scan_id;
    touched[n_touched++] = node;
    const std::uint32_t b = cones_[node].begin;
    rotate_rays(R_WB, bx_.data() + b, by_.data() + b, bz_.data() + b, cones_[node].end - b,
                w.dx.data() + b, w.dy.data() + b, w.dz.data() + b, w.best.data() + b);
  };
  const std::vector<FlatObstacle>& flat = world.flat_obstacles();
  const Mat3 R_BW = R_WB.transpose();
  for (const std::uint32_t idx : w.near) {  // increasing index: World::raycast's tie rule
    const FlatObstacle& f = flat[idx];
    const Vec3 c_B = R_BW * (f.center_W - p_W);
    const double D = c_B.norm();
    const double rho = f.bound_radius_m;
    const bool in_ball = D <= rho * (1.0 + kConeSlack) + kConeSlack;
    // The planes pay where the ball is seen wide (near or large obstacles: a pillar's ball
    // is much wider than the pillar); for a small ball they would cost more than they cull.
    Vec3 n_B[4];
    int np = 0;
    if (in_ball || rho > kPlanesMinSinBall * D) {
      np = direction_half_spaces(f, p_W, n_B);
      for (int k = 0; k < np; ++k) n_B[k] = (R_BW * n_B[k]).normalized();
    }
    if (in_ball && np == 0) {  // the sensor is inside the ball: every ray
      if (!all_rotated && n_touched == 0) rotate_all();  // nothing cast yet
      for (const std::uint32_t leaf : leaves_) touch(leaf);
      cast_rays(f, p_W, rays, 0, n, range_max);
      continue;
    }
    // A ray meets the ball iff its angle to c_B is <= beta, sin(beta) = rho / D; a cone of
    // half-angle alpha holds such a ray only if angle(axis, c_B) <= alpha + beta.
    const double sin_b = in_ball ? 1.0 : rho / D;
    const double cos_b = in_ball ? 0.0 : std::sqrt(std::max(0.0, 1.0 - sin_b * sin_b));
    // Leaves met one after another (tree order) are cast as one range.
    std::uint32_t run_begin = 0, run_end = 0;
    std::uint32_t stack[kMaxConeDepth];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const std::uint32_t i = stack[--top];
      const ConeNode& c = cones_[i];
      const bool meets_ball = in_ball || c.cos_half <= -cos_b ||  // alpha + beta >= pi
                              c.axis_B.dot(c_B) >=
                                  D * (c.cos_half * cos_b - c.sin_half * sin_b - kConeSlack);
      if (!meets_ball || (np > 0 && !cone_meets_half_spaces(c, n_B, np))) continue;
      if (c.right == 0) {
        touch(i);
        if (c.begin != run_end) {
          if (run_end > run_begin) cast_rays(f, p_W, rays, run_begin, run_end, range_max);
          run_begin = c.begin;
        }
        run_end = c.end;
        continue;
      }
      AWQUAD_ASSERT(top + 2 <= kMaxConeDepth, "RangeSensor::scan: cone tree too deep");
      stack[top++] = c.right;
      stack[top++] = i + 1;
    }
    if (run_end > run_begin) cast_rays(f, p_W, rays, run_begin, run_end, range_max);
  }
  w.n_touched = n_touched;
  // The hits, in ray order.
  const double range_min = config_.range_min_m;
  const double* best = w.best.data();
  if (all_rotated) {
    for (std::size_t i = 0; i < n; ++i) {
      const double s = best[pos_[i]];
      if (s <= range_max && s >= range_min) hits_B.push_back(s * dirs_B_[i]);
    }
    return;
  }
  // Only the rays of the touched leaves can have a hit (the others met no obstacle): marked
  // in a bit set by ray index, then read in ray order.
  std::uint64_t* mask = w.hit_mask.data();
  const std::size_t words = (n + 63) / 64;
  std::fill(mask, mask + words, std::uint64_t{0});
  for (std::size_t t = 0; t < n_touched; ++t) {
    const ConeNode& c = cones_[touched[t]];
    for (std::uint32_t j = c.begin; j < c.end; ++j) {
      const double s = best[j];
      if (s <= range_max && s >= range_min) mask[perm_[j] >> 6] |= std::uint64_t{1} << (perm_[j] & 63u);
    }
  }
  for (std::size_t k = 0; k < words; ++k) {
    for (std::uint64_t bits = mask[k]; bits != 0; bits &= bits - 1) {
      const std::size_t i = 64 * k + static_cast<std::size_t>(std::countr_zero(bits));
      hits_B.push_back(best[pos_[i]] * dirs_B_[i]);
    }
  }
}

}  // namespace awquad::world
