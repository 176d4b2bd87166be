#pragma once
/// @file A body-mounted range sensor (all-round lidar or forward depth camera) that ray-casts
/// into a World.
///
/// Body frame B: x forward, y right, z down. The sensor sits at the body origin. Ray directions
/// are fixed unit vectors in B; a scan at pose (p_W, R_WB) casts origin p_W, direction
/// R_WB * dir_B, and reports the hit points in B.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "awquad/math/params.hpp"
#include "awquad/math/rotation.hpp"
#include "awquad/world/world.hpp"

namespace awquad::world {

struct RangeSensorConfig {
  enum class Kind { Omni, DepthCamera };
  Kind kind = Kind::Omni;

  double range_min_m = 0.05;  ///< closest reported hit [m], in [0, 10000], < range_max_m
  double range_max_m = 4.0;   ///< farthest reported hit [m], in (0, 10000]
  double rate_hz = 50.0;      ///< scan rate [Hz], in (0, 10000] (used by the simulator loop)

  // Omni (all-round, lidar-like). Azimuth is measured in the body x-y plane from +x towards +y
  // (to the right), taking the values 0, step, 2 step, ... < 360. Elevation is positive upwards
  // (towards body -z); rows run from elevation_min_deg to elevation_max_deg inclusive
  // (the last row is the largest min + k * step <= max). dir_B = (cos el cos az, cos el sin az,
  // -sin el).
  double azimuth_step_deg = 5.0;     ///< [deg], in (0, 360]
  double elevation_min_deg = -30.0;  ///< [deg], in [-90, 90]
  double elevation_max_deg = 30.0;   ///< [deg], in [-90, 90], >= elevation_min_deg
  double elevation_step_deg = 10.0;  ///< [deg], in (0, 180]

  // DepthCamera looking along body +x. Pixel centres are evenly spaced in angle across the field
  // of view: column j has azimuth az_j = -fov_h/2 + (j + 1/2) fov_h / columns (negative = left),
  // row i has up-angle el_i = fov_v/2 - (i + 1/2) fov_v / rows (row 0 is the top), and
  // dir_B = normalize(1, tan az_j, -tan el_i), so a pixel above the centre has negative z in B.
  // (Kirven & Hoagg's camera: 56 x 43 deg, 0.7 - 3.5 m are typical values a scenario will set.)
  double fov_h_deg = 56.0;  ///< horizontal field of view [deg], in (0, 180)
  double fov_v_deg = 43.0;  ///< vertical field of view [deg], in (0, 180)
  int columns = 32;         ///< pixels across, in [1, 4096]
  int rows = 24;            ///< pixels down, in [1, 4096]

  /// The [sensor] keys (math/params.hpp).
  static constexpr auto fields() {
    using C = RangeSensorConfig;
    return std::tuple{
        choice("kind", &C::kind, "omni (all-round) or depth_camera (along body +x)",
               {{"omni", Kind::Omni}, {"depth_camera", Kind::DepthCamera}}),
        field("range_min_m", &C::range_min_m, "m", Range::closed(0.0, 1e4), "closest reported hit"),
        field("range_max_m", &C::range_max_m, "m", Range::half_open(0.0, 1e4),
              "farthest reported hit"),
        field("rate_hz", &C::rate_hz, "Hz", Range::half_open(0.0, 1e4), "scan rate"),
        field("azimuth_step_deg", &C::azimuth_step_deg, "deg", Range::half_open(0.0, 360.0),
              "omni: azimuth step"),
        field("elevation_min_deg", &C::elevation_min_deg, "deg", Range::closed(-90.0, 90.0),
              "omni: lowest row"),
        field("elevation_max_deg", &C::elevation_max_deg, "deg", Range::closed(-90.0, 90.0),
              "omni: highest row"),
        field("elevation_step_deg", &C::elevation_step_deg, "deg", Range::half_open(0.0, 180.0),
              "omni: row spacing"),
        field("fov_h_deg", &C::fov_h_deg, "deg", Range::open(0.0, 180.0),
              "depth camera: horizontal field of view"),
        field("fov_v_deg", &C::fov_v_deg, "deg", Range::open(0.0, 180.0),
              "depth camera: vertical field of view"),
        field("columns", &C::columns, "1", Range::closed(1.0, 4096.0),
              "depth camera: pixels across"),
        field("rows", &C::rows, "1", Range::closed(1.0, 4096.0), "depth camera: pixels down"),
    };
  }

  /// Throws awquad::InputError "sensor.<field> = <value>: expected ..." for the first field out of
  /// range. All fields are checked whatever the kind. The omni grid may hold at most
  /// max_ray_count rays.
  void validate() const;
  /// The rays of a scan: columns x rows, or the omni grid's azimuths x elevations. The config
  /// must be valid.
  std::size_t ray_count() const;

  static constexpr std::size_t max_ray_count = 4096u * 4096u;
};

class RangeSensor {
 public:
  /// Validates the config (throws awquad::InputError) and precomputes the unit ray directions
  /// in B. Omni order: elevation rows from min to max, azimuth increasing within a row.
  /// DepthCamera order: row-major, top row first, left to right.
  explicit RangeSensor(const RangeSensorConfig& config);

  std::size_t ray_count() const { return dirs_B_.size(); }
  /// Unit ray directions in B, in the order described at the constructor.
  const std::vector<Vec3>& ray_directions_B() const { return dirs_B_; }
  const RangeSensorConfig& config() const { return config_; }

  /// One scan from pose (p_W [m], R_WB): clears hits_B and appends, for every ray whose first
  /// surface hit lies at a range in [range_min_m, range_max_m], the body-frame hit point
  /// range * dir_B [m] (in ray order). A ray whose first hit is closer than range_min_m reports
  /// nothing (blind zone). The ranges are those of world.raycast(p_W, R_WB * dir_B,
  /// range_max_m), bit for bit, found by batches: only the obstacles within range
  /// (World::obstacles_near), each tested only against the groups of rays whose cone can
  /// meet its bounding ball and lies on the inner side of the planes through the sensor that
  /// bound the obstacle's directions (a vertical cylinder's two tangent planes, the planes of
  /// the faces the sensor is outside of), in vectorised loops (ray_batch.hpp). A group's rays
  /// are rotated to W only when some obstacle's test reaches the group. Does not allocate
  /// once hits_B.capacity() >= ray_count() (call hits_B.reserve(ray_count()) at start-up) and
  /// this thread has scanned once with as many rays and a world of at least as many obstacles
  /// (or at most 256; the per-thread work arrays then have their size).
  void scan(const World& world, const Vec3& p_W, const Mat3& R_WB, std::vector<Vec3>& hits_B) const;

  /// The work arrays of a scan (rotated ray directions, best ranges, the obstacles in range,
  /// which groups of rays this scan has rotated, the rays with a hit). May be shared by
  /// sensors of different sizes (one scan at a time).
  struct Workspace {
    std::vector<double> dx, dy, dz, best;
    std::vector<std::uint32_t> near;
    std::vector<std::uint32_t> leaf_scan;  ///< per cone node: the scan that rotated its rays
    std::vector<std::uint32_t> touched;    ///< the leaves rotated by this scan, in that order
    std::vector<std::uint64_t> hit_mask;   ///< bit i: ray i reports a hit (original order)
    std::size_t n_touched = 0;             ///< entries of `touched` used by this scan
    std::uint32_t scan_id = 0;             ///< counts scans (0 is never a scan's id)
    /// Sizes the arrays for `rays` rays and a world of `obstacles` obstacles.
    void reserve(std::size_t rays, std::size_t obstacles);
  };
  /// The same scan with caller-owned work arrays: it does not allocate once w.reserve(
  /// ray_count(), world.obstacles().size()) and hits_B.reserve(ray_count()) were called (a
  /// ClosedLoop does both at start-up). The overload above uses a per-thread Workspace.
  void scan(const World& world, const Vec3& p_W, const Mat3& R_WB, std::vector<Vec3>& hits_B,
            Workspace& w) const;

 private:
  /// A node of a tree over the rays: rays perm_[begin, end) (contiguous), all within the cone
  /// of half-angle acos(cos_half) about axis_B; a leaf (right == 0) or children this + 1 and
  /// `right`.
  struct ConeNode {
    Vec3 axis_B = Vec3::UnitX();
    double cos_half = -1.0, sin_half = 0.0;
    std::uint32_t begin = 0, end = 0, right = 0;
  };
  std::uint32_t build_cones(std::uint32_t begin, std::uint32_t end);
  /// Whether the cone of node c can hold a ray d with d . n_B >= 0 for each of the np unit
  /// normals (with slack), i.e. a ray on the inner side of every plane.
  static inline bool cone_meets_half_spaces(const ConeNode& c, const Vec3* n_B, int np);

  RangeSensorConfig config_;
  std::vector<Vec3> dirs_B_;
  std::vector<std::uint32_t> perm_;  ///< ray index at each position of the tree order
  std::vector<std::uint32_t> pos_;   ///< position in the tree order of each ray index
  std::vector<double> bx_, by_, bz_;  ///< dirs_B_ in tree order, one array per coordinate
  std::vector<ConeNode> cones_;
  std::vector<std::uint32_t> leaves_;  ///< the leaves of the cone tree, in tree order
};

}  // namespace awquad::world
