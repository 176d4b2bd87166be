// The accelerated queries against brute force, hit by hit and bit by bit: RangeSensor::scan
// (culling, cone tree, batched SoA kernels) against a ray-by-ray World::raycast over every
// obstacle in index order; World::signed_distance (hierarchy) against the minimum over every
// obstacle; World::obstacles_near against the distances. Seeded random scenes with duplicated
// and face-sharing obstacles (ties), axis-aligned poses (rays parallel to faces and axes, grazing
// rays), and poses on, just off and inside surfaces; forests of pillars seen from beside, above
// and below (the tangent-plane culling), rays tangent to a pillar, boxes seen from outside their
// faces, tilted attitudes up to the flip limit.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "awquad/math/rotation.hpp"
#include "awquad/world/range_sensor.hpp"
#include "awquad/world/world.hpp"

namespace {

using awquad::Mat3;
using awquad::Vec3;
using awquad::world::Box;
using awquad::world::Cylinder;
using awquad::world::Obstacle;
using awquad::world::RangeSensor;
using awquad::world::RangeSensorConfig;
using awquad::world::Sphere;
using awquad::world::World;

/// The scan as it was: every ray through World::raycast (every obstacle, index order).
std::vector<Vec3> reference_scan(const RangeSensor& sensor, const World& world, const Vec3& p_W,
                                 const Mat3& R_WB) {
  std::vector<Vec3> hits;
  for (const Vec3& dir_B : sensor.ray_directions_B()) {
    const Vec3 dir_W = R_WB * dir_B;
    const std::optional<double> r = world.raycast(p_W, dir_W, sensor.config().range_max_m);
    if (r && *r >= sensor.config().range_min_m) hits.push_back(*r * dir_B);
  }
  return hits;
}

double reference_distance(const World& world, const Vec3& p_W) {
  double d = std::numeric_limits<double>::infinity();
  for (const Obstacle& o : world.obstacles()) d = std::min(d, awquad::world::signed_distance(o, p_W));
  return d;
}

bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

/// Random obstacles in a cube of half-width `half` about the origin; about one in six copies
/// an earlier one exactly, one in six is a box sharing a face with an earlier box.
std::vector<Obstacle> random_obstacles(std::mt19937_64& g, int n, double half) {
  std::uniform_real_distribution<double> pos(-half, half), size(0.1, 1.5), pick(0.0, 1.0);
  std::vector<Obstacle> obs;
  for (int i = 0; i < n; ++i) {
    const double u = pick(g);
    if (!obs.empty() && u < 1.0 / 6.0) {
      obs.push_back(obs[static_cast<std::size_t>(pick(g) * static_cast<double>(obs.size()))]);
      continue;
    }
    const Vec3 c(pos(g), pos(g), pos(g));
    if (!obs.empty() && u < 2.0 / 6.0 && std::holds_alternative<Box>(obs.back())) {
      const Box& b = std::get<Box>(obs.back());
      Box nb = b;
      nb.center_W.x() = b.center_W.x() + b.size_m.x();  // shares the face x = hi
      obs.push_back(nb);
      continue;
    }
    if (u < 0.55)
      obs.push_back(Box{c, Vec3(size(g), size(g), size(g))});
    else if (u < 0.8)
      obs.push_back(Cylinder{c, 0.5 * size(g), 2.0 * size(g)});
    else
      obs.push_back(Sphere{c, 0.5 * size(g)});
  }
  return obs;
}

/// A point on the surface of an obstacle (a face centre, the rim, a pole).
Vec3 surface_point(const Obstacle& o, std::mt19937_64& g) {
  std::uniform_int_distribution<int> k(0, 2);
  if (const auto* b = std::get_if<Box>(&o)) {
    Vec3 p = b->center_W;
    const int ax = k(g);
    p[ax] += 0.5 * b->size_m[ax];
    return p;
  }
  if (const auto* c = std::get_if<Cylinder>(&o))
    return c->center_W + Vec3(c->radius_m, 0.0, k(g) == 0 ? 0.5 * c->height_m : 0.0);
  const auto& s = std::get<Sphere>(o);
  return s.center_W + Vec3(0.0, 0.0, s.radius_m);
}

std::vector<RangeSensorConfig> sensor_configs() {
  std::vector<RangeSensorConfig> v;
  v.emplace_back();  // the default omni grid (504 rays)
  RangeSensorConfig all_round;  // vertical and horizontal rays, zero blind zone, long range
  all_round.azimuth_step_deg = 15.0;
  all_round.elevation_min_deg = -90.0;
  all_round.elevation_max_deg = 90.0;
  all_round.elevation_step_deg = 15.0;
  all_round.range_min_m = 0.0;
  all_round.range_max_m = 9.0;
  v.push_back(all_round);
  RangeSensorConfig cam;
  cam.kind = RangeSensorConfig::Kind::DepthCamera;
  cam.columns = 17;
  cam.rows = 9;
  cam.range_min_m = 0.0;
  v.push_back(cam);
  return v;
}

void expect_same_hits(const std::vector<Vec3>& got, const std::vector<Vec3>& want,
                      const std::string& where) {
  ASSERT_EQ(got.size(), want.size()) << where;
  for (std::size_t i = 0; i < got.size(); ++i)
    for (int c = 0; c < 3; ++c)
      ASSERT_TRUE(same_bits(got[i][c], want[i][c]))
          << where << " hit " << i << " coordinate " << c << ": " << got[i][c] << " vs "
          << want[i][c];
}

TEST(RayBatch, ScanEqualsBruteForceHitByHitInRandomScenes) {
  std::mt19937_64 g(15);
  std::uniform_real_distribution<double> ang(-3.2, 3.2), pos(-3.0, 3.0), tiny(-1e-12, 1e-12);
  const std::vector<RangeSensorConfig> configs = sensor_configs();
  long compared = 0, hits = 0, zero_hits = 0;
  for (int scene = 0; scene < 60; ++scene) {
    const int n = std::vector<int>{0, 1, 2, 5, 20, 80, 300}[static_cast<std::size_t>(scene % 7)];
    const World world(random_obstacles(g, n, scene % 2 == 0 ? 3.0 : 8.0));
    for (const RangeSensorConfig& cfg : configs) {
      const RangeSensor sensor(cfg);
      std::vector<Vec3> got;
      got.reserve(sensor.ray_count());
      for (int pose = 0; pose < 8; ++pose) {
        Vec3 p(pos(g), pos(g), pos(g));
        if (n > 0 && pose >= 4) {  // on, just off, or inside a surface
          const Obstacle& o = world.obstacles()[static_cast<std::size_t>(g() % static_cast<std::uint64_t>(n))];
          p = surface_point(o, g);
          if (pose == 5) p += Vec3(tiny(g), tiny(g), tiny(g));
          if (pose == 6) p = std::visit([](const auto& s) { return s.center_W; }, o);
        }
        // Half the poses axis-aligned (rays parallel to faces and to the cylinder axes).
        const Mat3 R = pose % 2 == 0 ? Mat3(Mat3::Identity())
                                     : awquad::rotation_from_euler(Vec3(ang(g), 0.5 * ang(g), ang(g)));
        sensor.scan(world, p, R, got);
        const std::vector<Vec3> want = reference_scan(sensor, world, p, R);
        expect_same_hits(got, want, "scene " + std::to_string(scene) + " pose " + std::to_string(pose));
        ++compared;
        hits += static_cast<long>(want.size());
        for (const Vec3& h : want) zero_hits += h.isZero(0.0) ? 1 : 0;
      }
    }
  }
  EXPECT_GT(hits, 10000);     // the scenes are not empty
  EXPECT_GT(zero_hits, 100);  // rays starting inside or on a surface were compared
  EXPECT_EQ(compared, 60 * 3 * 8);
}

TEST(RayBatch, GrazingRaysAndTiesOnSharedFaces) {
  // The sensor in the plane of a box's top face and on a cylinder's rim: horizontal rays run
  // along the face (d_z = 0, o_z on the slab's bound) and tangent to the side; two identical
  // boxes and a face-sharing pair tie on every ray that meets them.
  RangeSensorConfig cfg;
  cfg.range_min_m = 0.0;
  cfg.azimuth_step_deg = 1.0;
  cfg.elevation_min_deg = -10.0;
  cfg.elevation_max_deg = 10.0;
  cfg.elevation_step_deg = 5.0;
  const RangeSensor sensor(cfg);
  const Box b{Vec3(1.5, 0.0, 0.5), Vec3(1.0, 1.0, 1.0)};
  const World world({b, b, Box{Vec3(2.5, 0.0, 0.5), Vec3(1.0, 1.0, 1.0)},
                     Cylinder{Vec3(0.0, 2.0, 0.0), 0.5, 2.0}, Sphere{Vec3(-2.0, 0.0, 0.0), 0.5}});
  std::vector<Vec3> got;
  for (const Vec3& p : {Vec3(0.0, 0.0, 0.0), Vec3(0.5, 2.0, 0.0), Vec3(0.0, 2.5, 0.0),
                        Vec3(-2.0, 0.5, 0.0), Vec3(1.0, 0.0, 0.5), Vec3(1.0, 0.5, 0.0)}) {
    sensor.scan(world, p, Mat3::Identity(), got);
    expect_same_hits(got, reference_scan(sensor, world, p, Mat3::Identity()), "grazing");
    EXPECT_FALSE(got.empty());
  }
}

/// Vertical pillars of radii from 2 mm to 1 m (heights 0.3-6 m), some touching or overlapping.
std::vector<Obstacle> random_pillars(std::mt19937_64& g, int n, double half) {
  std::uniform_real_distribution<double> pos(-half, half), u01(0.0, 1.0);
  std::vector<Obstacle> obs;
  for (int i = 0; i < n; ++i) {
    const double r = 0.002 * std::pow(500.0, u01(g));  // log-uniform in [0.002, 1]
    obs.push_back(Cylinder{Vec3(pos(g), pos(g), 2.0 * pos(g) / half), r, 0.3 + 5.7 * u01(g)});
  }
  return obs;
}

/// A pose near pillar `c`: beside it (just outside, on or inside its radius, far), above or
/// below it within its radius (over the cap), or on the cap's rim.
Vec3 pose_near_pillar(const Cylinder& c, std::mt19937_64& g) {
  std::uniform_real_distribution<double> u01(0.0, 1.0), ang(-3.2, 3.2);
  const double a = ang(g);
  const Vec3 radial(std::cos(a), std::sin(a), 0.0);
  const double h = 0.5 * c.height_m;
  const double dz = (u01(g) - 0.5) * 2.4 * h;  // within and beyond the height
  switch (g() % 8) {
    case 0: return c.center_W + c.radius_m * (1.0 + 1e-12) * radial + Vec3(0, 0, dz);
    case 1: return c.center_W + c.radius_m * (1.0 + 1e-3 * u01(g)) * radial + Vec3(0, 0, dz);
    case 2: return c.center_W + c.radius_m * (1.0 + 0.05 * u01(g)) * radial + Vec3(0, 0, dz);
    case 3: return c.center_W + c.radius_m * (1.0 + 4.0 * u01(g)) * radial + Vec3(0, 0, dz);
    case 4: return c.center_W + (0.5 + 3.5 * u01(g)) * radial + Vec3(0, 0, dz);
    case 5: return c.center_W + c.radius_m * u01(g) * radial + Vec3(0, 0, -h - 2.0 * u01(g));
    case 6: return c.center_W + c.radius_m * u01(g) * radial + Vec3(0, 0, h + 2.0 * u01(g));
    default: return c.center_W + c.radius_m * radial + Vec3(0, 0, u01(g) < 0.5 ? -h : h);
  }
}

/// Roll and pitch up to the flip limit (|angle| < 90 deg), any yaw; a quarter level.
Mat3 tilted_attitude(std::mt19937_64& g, int k) {
  std::uniform_real_distribution<double> tilt(-1.5707, 1.5707), yaw(-3.2, 3.2);
  if (k % 4 == 0) return awquad::rotation_from_euler(Vec3(0.0, 0.0, yaw(g)));
  return awquad::rotation_from_euler(Vec3(tilt(g), tilt(g), yaw(g)));
}

TEST(RayBatch, CullingKeepsEveryHitBesideAboveAndBelowPillars) {
  // The tangent-plane wedge and the cap plane of the cylinders: sensors just outside, on and
  // inside the radius, above and below the caps, far from thin pillars, at attitudes up to
  // the flip limit, for all three sensors. Any ray the culling wrongly skipped would be
  // missing (or report a farther obstacle) against the brute force.
  std::mt19937_64 g(1516);
  const std::vector<RangeSensorConfig> configs = sensor_configs();
  long hits = 0, compared = 0;
  for (int scene = 0; scene < 24; ++scene) {
    const int n = std::vector<int>{1, 2, 6, 30}[static_cast<std::size_t>(scene % 4)];
    const World world(random_pillars(g, n, scene % 2 == 0 ? 2.0 : 6.0));
    for (const RangeSensorConfig& cfg : configs) {
      const RangeSensor sensor(cfg);
      std::vector<Vec3> got;
      for (int pose = 0; pose < 12; ++pose) {
        const auto& c = std::get<Cylinder>(world.obstacles()[g() % static_cast<std::uint64_t>(n)]);
        const Vec3 p = pose_near_pillar(c, g);
        const Mat3 R = tilted_attitude(g, pose);
        sensor.scan(world, p, R, got);
        const std::vector<Vec3> want = reference_scan(sensor, world, p, R);
        expect_same_hits(got, want, "scene " + std::to_string(scene) + " pose " + std::to_string(pose));
        hits += static_cast<long>(want.size());
        ++compared;
      }
    }
  }
  EXPECT_GT(hits, 20000);
  EXPECT_EQ(compared, 24 * 3 * 12);
}

TEST(RayBatch, CullingKeepsRaysTangentToAPillar) {
  // Pillars placed so that a ray of the sensor is tangent to the side (to rounding), or
  // passes 1e-9 radii inside or outside it, from near and from far, thin and thick pillars,
  // at level and tilted attitudes: the rays the wedge's boundary planes are closest to.
  // A one-ray camera too: its cone is the ray (up to the cone slack, about 4.5e-5 rad), so
  // a wedge narrower than the kernel's tangent rays by more than that would lose hits.
  std::mt19937_64 g(1517);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<RangeSensorConfig> configs = sensor_configs();
  RangeSensorConfig one_ray;
  one_ray.kind = RangeSensorConfig::Kind::DepthCamera;
  one_ray.columns = 1;
  one_ray.rows = 1;
  configs.push_back(one_ray);
  for (const RangeSensorConfig& cfg : configs) {
    const RangeSensor sensor(cfg);
    const std::vector<Vec3>& dirs = sensor.ray_directions_B();
    std::vector<Vec3> got;
    long tangent_hits = 0;
    for (int k = 0; k < 300; ++k) {
      const Mat3 R = tilted_attitude(g, k);
      const Vec3 p(u01(g) - 0.5, u01(g) - 0.5, u01(g) - 0.5);
      const Vec3 u = R * dirs[g() % dirs.size()];
      const Vec3 u_xy(u.x(), u.y(), 0.0);
      if (u_xy.norm() < 1e-3) continue;  // a vertical ray has no tangent pillar
      const double r = 0.003 * std::pow(300.0, u01(g));
      const double t = (r + 0.1 + 3.0 * u01(g)) / u_xy.norm();  // along the ray, within range
      const Vec3 side = Vec3(-u.y(), u.x(), 0.0).normalized() * (g() % 2 == 0 ? 1.0 : -1.0);
      const double off = std::vector<double>{1.0, 1.0 - 1e-9, 1.0 + 1e-9}[g() % 3];
      const Vec3 center = p + t * u + off * r * side;  // the ray passes off * r from the axis
      const World world({Cylinder{Vec3(center.x(), center.y(), p.z() + t * u.z()), r, 0.5}});
      sensor.scan(world, p, R, got);
      const std::vector<Vec3> want = reference_scan(sensor, world, p, R);
      expect_same_hits(got, want, "tangent case " + std::to_string(k));
      tangent_hits += static_cast<long>(want.size());
    }
    EXPECT_GT(tangent_hits, 50);
  }
}

TEST(RayBatch, CullingKeepsEveryHitOutsideBoxFacesAndWithSharedWorkspaces) {
  // Boxes seen from outside one, two or three of their slabs (the face planes cull), flat
  // boxes seen edge-on, the sensor in a face's plane; one Workspace shared by two sensors of
  // different sizes, and a scan counter about to wrap.
  std::mt19937_64 g(1518);
  std::uniform_real_distribution<double> u01(0.0, 1.0), pos(-2.0, 2.0);
  const std::vector<RangeSensorConfig> configs = sensor_configs();
  std::vector<RangeSensor> sensors;
  for (const RangeSensorConfig& cfg : configs) sensors.emplace_back(cfg);
  RangeSensor::Workspace shared;
  shared.scan_id = std::numeric_limits<std::uint32_t>::max() - 40;
  std::vector<Vec3> got;
  for (int k = 0; k < 240; ++k) {
    std::vector<Obstacle> obs;
    for (int i = 0; i < 4; ++i) {
      Vec3 size(0.05 + u01(g), 0.05 + u01(g), 0.05 + u01(g));
      size[static_cast<int>(g() % 3)] *= (g() % 2 == 0) ? 1e-3 : 8.0;  // flat or long
      obs.push_back(Box{Vec3(pos(g), pos(g), pos(g)), size});
    }
    obs.push_back(Cylinder{Vec3(pos(g), pos(g), pos(g)), 0.2, 1.0});
    const World world(obs);
    const Box& b = std::get<Box>(obs[g() % 4]);
    Vec3 p(pos(g), pos(g), pos(g));
    const int ax = static_cast<int>(g() % 3);
    if (k % 3 == 1) p[ax] = b.center_W[ax] + 0.5 * b.size_m[ax];  // in a face's plane
    if (k % 3 == 2) p = b.center_W + Vec3(0.5 * b.size_m.x(), 0.5 * b.size_m.y(), 0.5 * b.size_m.z());
    const Mat3 R = tilted_attitude(g, k);
    const RangeSensor& sensor = sensors[static_cast<std::size_t>(k) % sensors.size()];
    sensor.scan(world, p, R, got, shared);
    expect_same_hits(got, reference_scan(sensor, world, p, R), "box case " + std::to_string(k));
  }
  EXPECT_LT(shared.scan_id, 1000u);  // the counter wrapped and scans stayed exact
}

TEST(RayBatch, SignedDistanceEqualsTheMinimumOverEveryObstacle) {
  std::mt19937_64 g(1515);
  std::uniform_real_distribution<double> pos(-12.0, 12.0), tiny(-1e-12, 1e-12);
  long zeros = 0;
  for (int scene = 0; scene < 40; ++scene) {
    const int n = std::vector<int>{1, 3, 17, 200, 1000}[static_cast<std::size_t>(scene % 5)];
    const World world(random_obstacles(g, n, 10.0));
    for (int k = 0; k < 200; ++k) {
      Vec3 p(pos(g), pos(g), pos(g));
      if (k % 4 == 1) p = surface_point(world.obstacles()[g() % static_cast<std::uint64_t>(n)], g);
      if (k % 4 == 2)
        p = surface_point(world.obstacles()[g() % static_cast<std::uint64_t>(n)], g) +
            Vec3(tiny(g), tiny(g), tiny(g));
      const double want = reference_distance(world, p);
      zeros += want == 0.0 ? 1 : 0;
      ASSERT_TRUE(same_bits(world.signed_distance(p), want))
          << "scene " << scene << " at " << p.transpose() << ": " << world.signed_distance(p)
          << " vs " << want;
    }
  }
  EXPECT_GT(zeros, 100);  // points exactly on a surface were compared (+0 / -0)
  EXPECT_EQ(World().signed_distance(Vec3::Zero()), std::numeric_limits<double>::infinity());
}

TEST(RayBatch, SignedDistanceWithTheNearestCacheEqualsTheMinimumAlongWalks) {
  // Random walks (steps of 1 mm to 0.4 m, so the cache is reused and rebuilt) through dense
  // worlds, with points snapped onto surfaces now and then (+0 / -0): every value has the
  // bits of the minimum over every obstacle, and the cache's list was used.
  std::mt19937_64 g(2727);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), len(0.001, 0.4);
  long from_list = 0, zeros = 0;
  for (int scene = 0; scene < 12; ++scene) {
    const int n = std::vector<int>{5, 200, 1000}[static_cast<std::size_t>(scene % 3)];
    const World world(random_obstacles(g, n, 10.0));
    World::NearestCache cache;
    Vec3 p(unit(g) * 8.0, unit(g) * 8.0, unit(g) * 8.0);
    for (int k = 0; k < 600; ++k) {
      const Vec3 step(unit(g), unit(g), unit(g));
      p += (k % 50 == 0 ? 4.0 : len(g)) * step.normalized();
      Vec3 q = p;
      if (k % 7 == 3) q = surface_point(world.obstacles()[g() % static_cast<std::uint64_t>(n)], g);
      const bool reused = cache.valid && cache.use_list &&
                          (q - cache.anchor_W).squaredNorm() <= 0.25 * 0.25;
      const double want = reference_distance(world, q);
      zeros += want == 0.0 ? 1 : 0;
      const double got = world.signed_distance(q, cache);
      ASSERT_TRUE(same_bits(got, want)) << "scene " << scene << " step " << k << " at "
                                        << q.transpose() << ": " << got << " vs " << want;
      from_list += reused ? 1 : 0;
    }
  }
  EXPECT_GT(from_list, 1000);
  EXPECT_GT(zeros, 20);
}

TEST(RayBatch, ObstaclesNearHoldsEveryObstacleWithinTheRadiusInIndexOrder) {
  std::mt19937_64 g(151515);
  std::uniform_real_distribution<double> pos(-12.0, 12.0), rad(0.0, 6.0);
  const World world(random_obstacles(g, 500, 10.0));
  std::vector<std::uint32_t> near;
  for (int k = 0; k < 300; ++k) {
    const Vec3 p(pos(g), pos(g), pos(g));
    const double r = rad(g);
    world.obstacles_near(p, r, near);
    EXPECT_TRUE(std::is_sorted(near.begin(), near.end()));
    EXPECT_EQ(std::adjacent_find(near.begin(), near.end()), near.end());
    for (std::uint32_t i = 0; i < world.obstacles().size(); ++i)
      if (awquad::world::signed_distance(world.obstacles()[i], p) <= r) {
        EXPECT_TRUE(std::binary_search(near.begin(), near.end(), i)) << "obstacle " << i;
      }
  }
}

}  // namespace
