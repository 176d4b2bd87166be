#pragma once
/// @file The static obstacle world: a list of primitives (see obstacle.hpp) with signed-distance
/// and ray queries over their union. World frame W is z-down (NED-like), lengths in metres.
///
/// A bounding-volume hierarchy over the primitives' (padded) bounding boxes answers the
/// queries a step makes without visiting every primitive: the signed distance (nearest first,
/// pruned by box distance) and the primitives within the sensor range of a scan. Both return
/// exactly what the loop over every primitive returns (docs/performance.md).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "awquad/math/params.hpp"
#include "awquad/math/rotation.hpp"
#include "awquad/world/obstacle.hpp"
#include "awquad/world/ray_batch.hpp"

namespace awquad::world {

/// An optional horizontal ground plane at z_W = z_m (W is z down, so the ground lies where
/// z_W > z_m). It counts in the clearance like an obstacle surface (a vehicle within the
/// collision radius of it has collided) but is not seen by the range sensor: the guidance does
/// not avoid it (docs/scenario.md, [ground]).
struct GroundPlane {
  bool enabled = false;
  double z_m = 5.0;  ///< height of the ground in W [m, z down]

  /// The [ground] keys (math/params.hpp).
  static constexpr auto fields() {
    using G = GroundPlane;
    return std::tuple{
        field("enabled", &G::enabled, "add the ground"),
        field("z", &G::z_m, "m", Range::closed(-kMaxCoordinate_m, kMaxCoordinate_m),
              "height of the ground in W, z down"),
    };
  }

  /// Signed distance [m] from p_W to the ground (negative below it): z_m - p_W.z.
  double clearance_m(const Vec3& p_W) const { return z_m - p_W.z(); }
  /// Throws InputError "<prefix>.z = ...: expected ..." for a value out of range.
  void validate(const std::string& prefix = "ground") const;
};

class World {
 public:
  /// An empty world (free space everywhere).
  World() = default;
  /// Takes the obstacles; validates each one (throws awquad::InputError naming
  /// "obstacles[i].<field>" for a bad size, radius, height or non-finite centre).
  explicit World(std::vector<Obstacle> obstacles);

  const std::vector<Obstacle>& obstacles() const { return obstacles_; }
  /// The obstacles in flat form (ray_batch.hpp), same order.
  const std::vector<FlatObstacle>& flat_obstacles() const { return flat_; }

  /// Euclidean signed distance [m] from p_W to the nearest obstacle surface (negative inside);
  /// +infinity if there are no obstacles. This is the minimum of the exact per-primitive signed
  /// distances, so it is exact everywhere outside the obstacles and inside any single obstacle;
  /// inside a region where obstacles overlap its magnitude is a lower bound on the depth.
  /// Visits only the primitives whose bounding boxes could be nearer than the nearest found
  /// so far; the result has the bits of the minimum over every primitive in index order.
  double signed_distance(const Vec3& p_W) const;

  /// What signed_distance(p_W, cache) keeps between calls (one per caller, e.g. per closed
  /// loop): the obstacles that can be nearest anywhere within kSlack_m of the anchor where
  /// they were picked. The distance is 1-Lipschitz, so from d* at the anchor every obstacle
  /// nearest at a point within the slack has its box within d* + 2 slack of the anchor.
  struct NearestCache {
    static constexpr double kSlack_m = 0.25;
    /// Above this many candidates the list is not kept (a point far from every obstacle):
    /// the hierarchy answers instead.
    static constexpr std::size_t kMaxCandidates = 48;
    std::vector<std::uint32_t> candidates;  ///< increasing index
    Vec3 anchor_W = Vec3::Zero();
    bool valid = false;      ///< anchor_W is set
    bool use_list = false;   ///< candidates is the list (else: too many, use the hierarchy)
  };
  /// signed_distance(p_W), bit for bit, from the cache's candidates while p_W stays within
  /// NearestCache::kSlack_m of its anchor (a vehicle moves a few millimetres per control
  /// step); else one hierarchy query, which also picks the new candidates. Allocates only
  /// when the cache's list first grows (reserve kMaxCandidates to avoid even that).
  double signed_distance(const Vec3& p_W, NearestCache& cache) const {
    // A world of one leaf of the hierarchy: the loop over every obstacle, as signed_distance().
    if (obstacles_.size() <= kLeafSize) return signed_distance_all(p_W);
    return signed_distance_cached(p_W, cache);
  }

  /// Replaces `out` with the indices, in increasing order, of the obstacles whose padded
  /// bounding box meets the closed ball of radius_m about p_W: a superset of the obstacles
  /// with a point within radius_m of p_W. Does not allocate once out.capacity() >= the
  /// number of obstacles.
  void obstacles_near(const Vec3& p_W, double radius_m, std::vector<std::uint32_t>& out) const;

  /// Distance [m] along the ray origin_W + s * dir_W (dir_W a unit vector in W),
  /// 0 <= s <= max_range_m, to the first obstacle surface hit; std::nullopt if none.
  /// A ray starting inside (or on the surface of) an obstacle returns 0. Does not allocate.
  /// Tests every obstacle in index order: the reference that RangeSensor::scan's batched
  /// casting reproduces bit for bit.
  std::optional<double> raycast(const Vec3& origin_W, const Vec3& dir_W, double max_range_m) const;

 private:
  /// A node of the hierarchy: a padded box holding obstacles order_[first, first + count)
  /// (a leaf, count > 0) or two children, this node + 1 and `right` (count == 0).
  struct Node {
    Vec3 lo_W, hi_W;
    std::uint32_t first = 0, count = 0, right = 0;
  };
  std::uint32_t build(std::uint32_t first, std::uint32_t count);
  double signed_distance_all(const Vec3& p_W) const;
  double signed_distance_cached(const Vec3& p_W, NearestCache& cache) const;
  /// Obstacles per leaf of the hierarchy (at most).
  static constexpr std::uint32_t kLeafSize = 4;

  std::vector<Obstacle> obstacles_;
  std::vector<FlatObstacle> flat_;
  std::vector<Node> nodes_;
  std::vector<std::uint32_t> order_;  ///< obstacle indices, grouped by leaf
};

}  // namespace awquad::world
