#include "awquad/world/world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "awquad/math/assert.hpp"
#include "awquad/math/error.hpp"

namespace awquad::world {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kMaxDepth = 64;  // a median split halves the count: depth <= log2(n) + 1

/// Squared Euclidean distance from p to the box [lo, hi] (0 inside).
[[gnu::always_inline]] inline double box_distance_sq(const Vec3& p, const Vec3& lo,
                                                     const Vec3& hi) {
  double d2 = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double e = std::max({lo[i] - p[i], 0.0, p[i] - hi[i]});
    d2 += e * e;
  }
  return d2;
}

}  // namespace

void GroundPlane::validate(const std::string& prefix) const { validate_fields(*this, prefix); }

World::World(std::vector<Obstacle> obstacles) : obstacles_(std::move(obstacles)) {
  for (std::size_t i = 0; i < obstacles_.size(); ++i)
    validate(obstacles_[i], "obstacles[" + std::to_string(i) + "]");
  AWQUAD_ASSERT(obstacles_.size() < (std::size_t{1} << 31), "World: too many obstacles");
  flat_.reserve(obstacles_.size());
  for (const Obstacle& o : obstacles_) flat_.push_back(flatten(o));
  order_.resize(obstacles_.size());
  for (std::uint32_t i = 0; i < order_.size(); ++i) order_[i] = i;
  if (!order_.empty()) {
    nodes_.reserve(2 * order_.size() / kLeafSize + 2);
    build(0, static_cast<std::uint32_t>(order_.size()));
  }
}

std::uint32_t World::build(std::uint32_t first, std::uint32_t count) {
  const auto index = static_cast<std::uint32_t>(nodes_.size());
  nodes_.emplace_back();
  Vec3 lo = Vec3::Constant(kInf), hi = Vec3::Constant(-kInf);
  Vec3 clo = Vec3::Constant(kInf), chi = Vec3::Constant(-kInf);
  for (std::uint32_t k = first; k < first + count; ++k) {
    const FlatObstacle& f = flat_[order_[k]];
    lo = lo.cwiseMin(f.bound_lo_W);
    hi = hi.cwiseMax(f.bound_hi_W);
    clo = clo.cwiseMin(f.center_W);
    chi = chi.cwiseMax(f.center_W);
  }
  nodes_[index].lo_W = lo;
  nodes_[index].hi_W = hi;
  if (count <= kLeafSize) {
    nodes_[index].first = first;
    nodes_[index].count = count;
    return index;
  }
  // Median split along the widest spread of the centres (ties by index: deterministic).
  int axis = 0;
  (chi - clo).maxCoeff(&axis);
  const std::uint32_t half = count / 2;
  const auto begin = order_.begin() + first;
  std::nth_element(begin, begin + half, begin + count, [&](std::uint32_t a, std::uint32_t b) {
    const double ca = flat_[a].center_W[axis], cb = flat_[b].center_W[axis];
    return ca < cb || (ca == cb && a < b);
  });
  build(first, half);
  const std::uint32_t right = build(first + half, count - half);
  nodes_[index].right = right;
  return index;
}

double World::signed_distance_all(const Vec3& p_W) const {
  double d = kInf;
  for (const Obstacle& o : obstacles_) d = std::min(d, world::signed_distance(o, p_W));
  return d;
}

double World::signed_distance(const Vec3& p_W) const {
  // A world of one leaf: the loop, which the traversal below would repeat (same order).
  if (obstacles_.size() <= kLeafSize) return signed_distance_all(p_W);
  if (!p_W.allFinite()) return signed_distance_all(p_W);
  // A primitive's signed distance is at least the distance to its (padded) box when p_W is
  // outside the box; a node or a primitive is skipped when that bound exceeds the best found
  // so far by a margin far above rounding (compared squared: the margin covers the rounding
  // of the square). Skipped primitives are farther than the minimum, so it keeps its bits;
  // equal minima have equal bits, except +0 and -0: those (p_W exactly on a surface) take
  // the loop in index order.
  const double margin = 1e-9 * (1.0 + p_W.cwiseAbs().maxCoeff());
  double best = kInf;
  // Whether a box at squared distance d2 (0 inside) may hold something nearer than `best`.
  const auto may_be_nearer = [&](double d2) {
    if (!(d2 > 0.0)) return true;
    const double bound = best + margin * (1.0 + std::abs(best));
    return bound >= 0.0 && d2 <= bound * bound;
  };
  struct Entry {
    std::uint32_t node;
    double d2;  ///< squared distance from p_W to the node's box
  };
  Entry stack[kMaxDepth];
  int top = 0;
  stack[top++] = {0, box_distance_sq(p_W, nodes_[0].lo_W, nodes_[0].hi_W)};
  while (top > 0) {
    const Entry e = stack[--top];
    if (!may_be_nearer(e.d2)) continue;
    const Node& n = nodes_[e.node];
    if (n.count > 0) {
      for (std::uint32_t k = n.first; k < n.first + n.count; ++k) {
        const std::uint32_t o = order_[k];
        if (!may_be_nearer(box_distance_sq(p_W, flat_[o].bound_lo_W, flat_[o].bound_hi_W)))
          continue;
        best = std::min(best, world::signed_distance(obstacles_[o], p_W));
      }
      continue;
    }
    const std::uint32_t left = e.node + 1;
    const double dl = box_distance_sq(p_W, nodes_[left].lo_W, nodes_[left].hi_W);
    const double dr = box_distance_sq(p_W, nodes_[n.right].lo_W, nodes_[n.right].hi_W);
    AWQUAD_ASSERT(top + 2 <= kMaxDepth, "World::signed_distance: hierarchy too deep");
    // The nearer child on top: it is visited first and tightens `best` soonest.
    if (dl <= dr) {
      stack[top++] = {n.right, dr};
      stack[top++] = {left, dl};
    } else {
      stack[top++] = {left, dl};
      stack[top++] = {n.right, dr};
    }
  }
  if (best == 0.0) return signed_distance_all(p_W);
  return best;
}

double World::signed_distance_cached(const Vec3& p_W, NearestCache& c) const {
  if (!p_W.allFinite()) return signed_distance(p_W);
  constexpr double kSlack = NearestCache::kSlack_m;
  if (!c.valid || !((p_W - c.anchor_W).squaredNorm() <= kSlack * kSlack)) {
    const double d_anchor = signed_distance(p_W);
    // Within kSlack of the anchor the nearest obstacle o has sd_o(p) <= d*(p) <=
    // d*(anchor) + kSlack, and its box is within sd_o(p) + kSlack of the anchor (inside o the
    // box distance is 0): so within max(d*, 0) + 2 kSlack. The margin covers the rounding.
    const double r = std::max(d_anchor, 0.0) + 2.0 * kSlack;
    obstacles_near(p_W, r + 1e-6 * (1.0 + r + p_W.cwiseAbs().maxCoeff()), c.candidates);
    c.anchor_W = p_W;
    c.valid = true;
    c.use_list = c.candidates.size() <= NearestCache::kMaxCandidates;
    return d_anchor;
  }
  if (!c.use_list) return signed_distance(p_W);
  // The minimum over a set holding every obstacle that can be nearest: the same value. Equal
  // minima have equal bits except +0 and -0 (p_W exactly on a surface): those take the loop.
  double best = kInf;
  for (const std::uint32_t o : c.candidates)
    best = std::min(best, world::signed_distance(obstacles_[o], p_W));
  if (best == 0.0) return signed_distance_all(p_W);
  return best;
}

void World::obstacles_near(const Vec3& p_W, double radius_m, std::vector<std::uint32_t>& out) const {
  out.clear();
  if (nodes_.empty()) return;
  const double r2 = radius_m * radius_m;
  std::uint32_t stack[kMaxDepth];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const std::uint32_t i = stack[--top];
    const Node& n = nodes_[i];
    if (!(box_distance_sq(p_W, n.lo_W, n.hi_W) <= r2)) continue;
    if (n.count > 0) {
      for (std::uint32_t k = n.first; k < n.first + n.count; ++k) {
        const FlatObstacle& f = flat_[order_[k]];
        if (box_distance_sq(p_W, f.bound_lo_W, f.bound_hi_W) <= r2) out.push_back(order_[k]);
      }
      continue;
    }
    AWQUAD_ASSERT(top + 2 <= kMaxDepth, "World::obstacles_near: hierarchy too deep");
    stack[top++] = n.right;
    stack[top++] = i + 1;
  }
  std::sort(out.begin(), out.end());
}

std::optional<double> World::raycast(const Vec3& origin_W, const Vec3& dir_W,
                                     double max_range_m) const {
  AWQUAD_ASSERT(max_range_m >= 0.0, "World::raycast: max_range_m must be >= 0 (and not NaN)");
  AWQUAD_ASSERT(std::abs(dir_W.squaredNorm() - 1.0) < 1e-6, "World::raycast: dir_W must be unit");
  std::optional<double> best;
  double limit = max_range_m;  // shrink the search as closer hits are found
  for (const Obstacle& o : obstacles_) {
    if (const std::optional<double> s = world::raycast(o, origin_W, dir_W, limit)) {
      best = s;
      limit = *s;
      if (limit == 0.0) break;  // starts inside: nothing can be closer
    }
  }
  return best;
}

}  // namespace awquad::world
