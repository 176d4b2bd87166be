// Tests for awquad::world: exact signed distances, ray casts and the range sensor.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "awquad/math/error.hpp"
#include "awquad/math/rotation.hpp"
#include "awquad/world/range_sensor.hpp"
#include "awquad/world/world.hpp"

// ---------------------------------------------------------------------------------------------
// Allocation counter: replaces the global operator new for this test binary so the scan test can
// prove that RangeSensor::scan does not allocate.
namespace {
std::atomic<long> g_allocations{0};
const void* volatile g_sink = nullptr;
}  // namespace

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
// Not inlined, so GCC does not pair the malloc/free inside with new/delete at call sites.
[[gnu::noinline]] void operator delete(void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace {

using awquad::InputError;
using awquad::Mat3;
using awquad::Vec3;
using awquad::world::Box;
using awquad::world::Cylinder;
using awquad::world::Obstacle;
using awquad::world::RangeSensor;
using awquad::world::RangeSensorConfig;
using awquad::world::Sphere;
using awquad::world::World;

constexpr double kPi = std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();

double deg(double d) { return d * kPi / 180.0; }

/// Expects `f` to throw InputError whose message contains every string in `parts`.
template <class F>
void expect_input_error(F&& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "expected InputError mentioning '" << parts.front() << "'";
  } catch (const InputError& e) {
    for (const std::string& part : parts)
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos)
          << "message '" << e.what() << "' lacks '" << part << "'";
  }
}

// ---------------------------------------------------------------------------------------------
// Signed distance: closed forms.

TEST(SignedDistance, BoxFaceEdgeCornerInside) {
  const Box box{Vec3(1.0, 2.0, -3.0), Vec3(2.0, 4.0, 6.0)};  // spans x [0,2], y [0,4], z [-6,0]
  // Outside a face: only x is out, by 0.5.
  EXPECT_NEAR(signed_distance(box, Vec3(2.5, 1.0, -2.0)), 0.5, 1e-15);
  // Outside an edge: out in x by 0.3 and in z by 0.4 -> 0.5.
  EXPECT_NEAR(signed_distance(box, Vec3(2.3, 1.0, 0.4)), 0.5, 1e-15);
  // Outside a corner: out by (1, 2, 2) -> 3.
  EXPECT_NEAR(signed_distance(box, Vec3(-1.0, 6.0, -8.0)), 3.0, 1e-15);
  // On the surface.
  EXPECT_NEAR(signed_distance(box, Vec3(2.0, 3.0, -1.0)), 0.0, 1e-15);
  // Inside: nearest face is x = 2 at depth 0.2.
  EXPECT_NEAR(signed_distance(box, Vec3(1.8, 2.0, -3.0)), -0.2, 1e-15);
  // Centre: nearest faces are x = 0, 2 at depth 1.
  EXPECT_NEAR(signed_distance(box, Vec3(1.0, 2.0, -3.0)), -1.0, 1e-15);
}

TEST(SignedDistance, CylinderSideCapRimInside) {
  const Cylinder cyl{Vec3(2.0, 0.8, 2.0), 0.4, 4.0};  // axial extent z in [0, 4]
  // Side: radial distance 1.0 at mid-height -> 0.6.
  EXPECT_NEAR(signed_distance(cyl, Vec3(2.6, 1.6, 2.0)), 0.6, 1e-12);
  // Above the cap (z = 0 is the "top" in z-down), on the axis: 0.5.
  EXPECT_NEAR(signed_distance(cyl, Vec3(2.0, 0.8, -0.5)), 0.5, 1e-12);
  // Below the bottom cap, inside the radius: 0.25.
  EXPECT_NEAR(signed_distance(cyl, Vec3(2.1, 0.9, 4.25)), 0.25, 1e-12);
  // Rim: radially out by 0.3 and axially out by 0.4 -> 0.5.
  EXPECT_NEAR(signed_distance(cyl, Vec3(2.0 + 0.7, 0.8, 4.4)), 0.5, 1e-12);
  // Inside near the side: depth 0.1 to the side (cap is 1.0 away).
  EXPECT_NEAR(signed_distance(cyl, Vec3(2.0, 0.8 + 0.3, 1.0)), -0.1, 1e-12);
  // Inside near the cap: depth 0.05 to the cap (side is 0.4 away).
  EXPECT_NEAR(signed_distance(cyl, Vec3(2.0, 0.8, 3.95)), -0.05, 1e-12);
}

TEST(SignedDistance, Sphere) {
  const Sphere s{Vec3(3.0, 0.0, 0.0), 1.0};
  EXPECT_NEAR(signed_distance(s, Vec3(0.0, 0.0, 0.0)), 2.0, 1e-15);
  EXPECT_NEAR(signed_distance(s, Vec3(3.0, 2.0, 2.0)), std::sqrt(8.0) - 1.0, 1e-15);
  EXPECT_NEAR(signed_distance(s, Vec3(3.0, 0.0, 0.5)), -0.5, 1e-15);
  EXPECT_NEAR(signed_distance(s, Vec3(3.0, 0.0, 0.0)), -1.0, 1e-15);
}

TEST(SignedDistance, WorldIsMinimumAndEmptyIsInfinite) {
  EXPECT_EQ(World().signed_distance(Vec3::Zero()), kInf);
  const World w({Sphere{Vec3(3.0, 0.0, 0.0), 1.0}, Box{Vec3(-4.0, 0.0, 0.0), Vec3::Ones()}});
  EXPECT_NEAR(w.signed_distance(Vec3::Zero()), 2.0, 1e-15);          // sphere is nearer
  EXPECT_NEAR(w.signed_distance(Vec3(-2.0, 0.0, 0.0)), 1.5, 1e-15);  // box is nearer
  EXPECT_EQ(w.obstacles().size(), 2u);
}

// ---------------------------------------------------------------------------------------------
// Signed distance: brute-force cross-check against dense surface samples.

/// Independent point-in-solid test.
bool inside(const Obstacle& o, const Vec3& p) {
  if (const auto* b = std::get_if<Box>(&o))
    return ((p - b->center_W).cwiseAbs() - 0.5 * b->size_m).maxCoeff() <= 0.0;
  if (const auto* c = std::get_if<Cylinder>(&o)) {
    const Vec3 m = p - c->center_W;
    return m.x() * m.x() + m.y() * m.y() <= c->radius_m * c->radius_m &&
           std::abs(m.z()) <= 0.5 * c->height_m;
  }
  const auto& s = std::get<Sphere>(o);
  return (p - s.center_W).norm() <= s.radius_m;
}

/// Samples the surface of `o` on grids with spacing about h; returns the worst spacing (the
/// largest distance from a surface point to its nearest sample is below it).
double sample_surface(const Obstacle& o, double h, std::vector<Vec3>& out) {
  auto steps = [h](double length) { return std::max(1, static_cast<int>(std::ceil(length / h))); };
  if (const auto* b = std::get_if<Box>(&o)) {
    const Vec3 half = 0.5 * b->size_m;
    for (int axis = 0; axis < 3; ++axis) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      const int nu = steps(b->size_m[u]), nv = steps(b->size_m[v]);
      for (double sign : {-1.0, 1.0})
        for (int i = 0; i <= nu; ++i)
          for (int j = 0; j <= nv; ++j) {
            Vec3 p = b->center_W;
            p[axis] += sign * half[axis];
            p[u] += -half[u] + b->size_m[u] * i / nu;
            p[v] += -half[v] + b->size_m[v] * j / nv;
            out.push_back(p);
          }
    }
    return h;
  }
  if (const auto* c = std::get_if<Cylinder>(&o)) {
    const double r = c->radius_m, hh = 0.5 * c->height_m;
    const int n_theta = steps(2.0 * kPi * r), n_z = steps(c->height_m), n_r = steps(r);
    for (int k = 0; k < n_theta; ++k) {
      const double th = 2.0 * kPi * k / n_theta;
      for (int i = 0; i <= n_z; ++i)  // side
        out.push_back(c->center_W +
                      Vec3(r * std::cos(th), r * std::sin(th), -hh + 2.0 * hh * i / n_z));
      for (int i = 0; i <= n_r; ++i)  // both caps
        for (double sign : {-1.0, 1.0}) {
          const double rr = r * i / n_r;
          out.push_back(c->center_W + Vec3(rr * std::cos(th), rr * std::sin(th), sign * hh));
        }
    }
    return h;
  }
  const auto& s = std::get<Sphere>(o);
  const int n_phi = steps(kPi * s.radius_m);
  for (int i = 0; i <= n_phi; ++i) {
    const double phi = kPi * i / n_phi;
    const int n_theta = steps(2.0 * kPi * s.radius_m * std::sin(phi));
    for (int k = 0; k < n_theta; ++k) {
      const double th = 2.0 * kPi * k / n_theta;
      out.push_back(s.center_W + s.radius_m * Vec3(std::sin(phi) * std::cos(th),
                                                   std::sin(phi) * std::sin(th), std::cos(phi)));
    }
  }
  return h;
}

TEST(SignedDistance, MatchesBruteForceNearestSurfaceSample) {
  // Disjoint obstacles, so the union's exact SDF is the minimum of the primitives' SDFs.
  const std::vector<Obstacle> obstacles = {
      Box{Vec3(0.0, 0.0, 0.0), Vec3(1.0, 2.0, 1.5)},
      Cylinder{Vec3(3.0, 0.5, -0.5), 0.6, 2.0},
      Sphere{Vec3(-1.0, 3.0, 1.0), 0.8},
  };
  const World world(obstacles);
  const double h = 0.02;  // sample spacing [m]
  std::vector<Vec3> samples;
  double spacing = 0.0;
  for (const Obstacle& o : obstacles) spacing = std::max(spacing, sample_surface(o, h, samples));
  // Any surface point is within spacing * sqrt(2) / 2 of a sample (plus chord sag, tiny here).
  const double tol = 0.75 * spacing;
  std::vector<std::array<double, 3>> flat;
  flat.reserve(samples.size());
  for (const Vec3& q : samples) flat.push_back({q.x(), q.y(), q.z()});

  std::mt19937 rng(20240611u);
  std::uniform_real_distribution<double> ux(-2.0, 4.5), uy(-2.0, 4.5), uz(-2.5, 2.5);
  int n_inside = 0;
  for (int k = 0; k < 200; ++k) {
    const Vec3 p(ux(rng), uy(rng), uz(rng));
    // Plain-double loop: ~15 M distance evaluations, kept fast in Debug builds too.
    double nearest = kInf;
    for (const std::array<double, 3>& q : flat) {
      const double dx = p.x() - q[0], dy = p.y() - q[1], dz = p.z() - q[2];
      const double d2 = dx * dx + dy * dy + dz * dz;
      if (d2 < nearest) nearest = d2;
    }
    nearest = std::sqrt(nearest);
    bool in = false;
    for (const Obstacle& o : obstacles) in = in || inside(o, p);
    n_inside += in ? 1 : 0;
    const double brute = in ? -nearest : nearest;
    const double sd = world.signed_distance(p);
    EXPECT_EQ(sd <= 0.0, in) << "sign at " << p.transpose();
    EXPECT_NEAR(sd, brute, tol) << "at " << p.transpose();
    // Samples lie on the surface, so |brute| >= true distance, and |brute| - true <= tol.
    EXPECT_GE(nearest, std::abs(sd) - 1e-12) << "at " << p.transpose();
    EXPECT_LE(nearest - std::abs(sd), tol) << "at " << p.transpose();
  }
  EXPECT_GE(n_inside, 5);  // the cross-check covered interior points too
}

// ---------------------------------------------------------------------------------------------
// Ray casts: analytic hits.

TEST(Raycast, AlongAxisToBoxFace) {
  const World w({Box{Vec3(5.0, 0.0, 0.0), Vec3(2.0, 2.0, 2.0)}});
  const auto s = w.raycast(Vec3::Zero(), Vec3::UnitX(), 10.0);
  ASSERT_TRUE(s.has_value());
  EXPECT_DOUBLE_EQ(*s, 4.0);
  // Upwards along -z, from below the box: hits the bottom face z = +1 of the box (z down).
  const auto up = w.raycast(Vec3(5.5, 0.5, 3.0), -Vec3::UnitZ(), 10.0);
  ASSERT_TRUE(up.has_value());
  EXPECT_DOUBLE_EQ(*up, 2.0);
  // Pointing away, and parallel to a face just outside it: misses.
  EXPECT_FALSE(w.raycast(Vec3::Zero(), -Vec3::UnitX(), 10.0).has_value());
  EXPECT_FALSE(w.raycast(Vec3(0.0, 1.0 + 1e-9, 0.0), Vec3::UnitX(), 10.0).has_value());
}

TEST(Raycast, SphereHitAndTangentMiss) {
  const World w({Sphere{Vec3(3.0, 0.0, 0.0), 1.0}});
  const auto hit = w.raycast(Vec3::Zero(), Vec3::UnitX(), 10.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(*hit, 2.0, 1e-15);
  // Offset by 0.6 in y: hits at x = 3 - 0.8.
  const auto off = w.raycast(Vec3(0.0, 0.6, 0.0), Vec3::UnitX(), 10.0);
  ASSERT_TRUE(off.has_value());
  EXPECT_NEAR(*off, 2.2, 1e-12);
  // Passing just outside the tangent line misses; just inside hits near x = 3.
  EXPECT_FALSE(w.raycast(Vec3(0.0, 1.0 + 1e-6, 0.0), Vec3::UnitX(), 10.0).has_value());
  const auto graze = w.raycast(Vec3(0.0, 1.0 - 1e-6, 0.0), Vec3::UnitX(), 10.0);
  ASSERT_TRUE(graze.has_value());
  EXPECT_NEAR(*graze, 3.0, 2e-3);
  // Tangent direction from the origin at angle asin(1/3) just misses / just hits.
  const double a = std::asin(1.0 / 3.0);
  EXPECT_FALSE(w.raycast(Vec3::Zero(), Vec3(std::cos(a + 1e-6), std::sin(a + 1e-6), 0.0), 10.0));
  EXPECT_TRUE(w.raycast(Vec3::Zero(), Vec3(std::cos(a - 1e-6), std::sin(a - 1e-6), 0.0), 10.0));
  // Sphere behind the origin: no hit.
  EXPECT_FALSE(w.raycast(Vec3(5.0, 0.0, 0.0), Vec3::UnitX(), 10.0).has_value());
}

TEST(Raycast, CylinderFromSideAndThroughCap) {
  const World w({Cylinder{Vec3(2.0, 0.8, 2.0), 0.4, 4.0}});  // z in [0, 4]
  // From the side along +x at mid-height, offset 0.24 in y from the axis: x = 2 - 0.32.
  const auto side = w.raycast(Vec3(0.0, 0.8 + 0.24, 2.0), Vec3::UnitX(), 10.0);
  ASSERT_TRUE(side.has_value());
  EXPECT_NEAR(*side, 2.0 - 0.32, 1e-12);
  // From above (z more negative), straight down along +z through the top cap at z = 0.
  const auto cap = w.raycast(Vec3(2.1, 0.9, -3.0), Vec3::UnitZ(), 10.0);
  ASSERT_TRUE(cap.has_value());
  EXPECT_NEAR(*cap, 3.0, 1e-12);
  // Slanted down through the cap: from (2, 0.8, -1) at 45 deg in x-z, enters at z = 0, x = 3?
  // No: x = 3 is outside the radius; the ray misses the cap and passes the cylinder entirely.
  const Vec3 d45 = Vec3(1.0, 0.0, 1.0).normalized();
  EXPECT_FALSE(w.raycast(Vec3(2.0, 0.8, -1.0), d45, 10.0).has_value());
  // Slanted from (1.8, 0.8, -0.1): enters the cap at z = 0, x = 1.9 (inside the radius).
  const auto slant = w.raycast(Vec3(1.8, 0.8, -0.1), d45, 10.0);
  ASSERT_TRUE(slant.has_value());
  EXPECT_NEAR(*slant, 0.1 * std::sqrt(2.0), 1e-12);
  // Vertical ray outside the radius (parallel to the axis): misses.
  EXPECT_FALSE(w.raycast(Vec3(2.0 + 0.41, 0.8, -3.0), Vec3::UnitZ(), 10.0).has_value());
  // Horizontal ray below the bottom cap: misses.
  EXPECT_FALSE(w.raycast(Vec3(0.0, 0.8, 4.01), Vec3::UnitX(), 10.0).has_value());
}

TEST(Raycast, MaxRangeCutoffStartInsideAndEmptyWorld) {
  const World w({Box{Vec3(5.0, 0.0, 0.0), Vec3(2.0, 2.0, 2.0)}, Sphere{Vec3(0.0, 0.0, 0.0), 0.5}});
  const Vec3 o(1.0, 0.0, 0.0);
  EXPECT_FALSE(w.raycast(o, Vec3::UnitX(), 2.999).has_value());  // face at distance 3
  const auto exact = w.raycast(o, Vec3::UnitX(), 3.0);           // the end point counts
  ASSERT_TRUE(exact.has_value());
  EXPECT_DOUBLE_EQ(*exact, 3.0);
  // Starting inside the box or the sphere returns 0, whatever the direction.
  for (const Vec3& d : {Vec3::UnitX().eval(), (-Vec3::UnitY()).eval(), Vec3::UnitZ().eval()}) {
    EXPECT_EQ(w.raycast(Vec3(5.2, 0.3, -0.4), d, 10.0), std::optional<double>(0.0));
    EXPECT_EQ(w.raycast(Vec3(0.1, -0.2, 0.1), d, 10.0), std::optional<double>(0.0));
  }
  // The nearest of two obstacles wins: from x = -2 along +x the sphere (at 1.5) beats the box.
  const auto first = w.raycast(Vec3(-2.0, 0.0, 0.0), Vec3::UnitX(), 10.0);
  ASSERT_TRUE(first.has_value());
  EXPECT_NEAR(*first, 1.5, 1e-15);
  EXPECT_FALSE(World().raycast(Vec3::Zero(), Vec3::UnitX(), kInf).has_value());
}

/// Reference first-hit distance by sphere tracing with the (exact) signed distance; returns
/// nullopt for a miss and sets `grazing` if a missing ray came within 1e-6 m of a surface (such
/// near-tangent rays are not compared).
std::optional<double> sphere_trace(const World& w, const Vec3& o, const Vec3& d, double max_s,
                                   bool& grazing) {
  double s = 0.0, closest = kInf;
  for (int it = 0; it < 100000 && s <= max_s; ++it) {
    const double sd = w.signed_distance(o + s * d);
    if (sd < 1e-12) {
      grazing = false;
      return s;
    }
    closest = std::min(closest, sd);
    s += sd;
  }
  grazing = closest < 1e-6;
  return std::nullopt;
}

TEST(Raycast, RandomRaysHitOnSurfaceAndAgreeWithSphereTracing) {
  const std::vector<Obstacle> obstacles = {
      Box{Vec3(0.0, 0.0, 0.0), Vec3(1.0, 2.0, 1.5)},
      Cylinder{Vec3(3.0, 0.5, -0.5), 0.6, 2.0},
      Sphere{Vec3(-1.0, 3.0, 1.0), 0.8},
      Box{Vec3(2.0, 3.0, 0.0), Vec3(0.5, 0.5, 3.0)},
  };
  const World w(obstacles);
  const std::vector<Vec3> centers = {Vec3(0.0, 0.0, 0.0), Vec3(3.0, 0.5, -0.5),
                                     Vec3(-1.0, 3.0, 1.0), Vec3(2.0, 3.0, 0.0)};
  std::mt19937 rng(7u);
  std::uniform_real_distribution<double> u(-4.0, 6.0), jitter(-0.9, 0.9);
  std::uniform_int_distribution<int> pick(0, 3);
  std::normal_distribution<double> n(0.0, 1.0);
  int hits = 0, compared = 0, started = 0;
  for (int k = 0; k < 600; ++k) {
    const Vec3 o(u(rng), u(rng), u(rng));
    if (w.signed_distance(o) <= 0.0) continue;  // start outside
    ++started;
    // Two thirds aimed near an obstacle centre (mostly hits, many near edges), the rest random.
    const Vec3 aim =
        centers[static_cast<std::size_t>(pick(rng))] + Vec3(jitter(rng), jitter(rng), jitter(rng));
    const Vec3 d = (k % 3 != 0 ? aim - o : Vec3(n(rng), n(rng), n(rng))).normalized();
    const double max_s = 12.0;
    const auto s = w.raycast(o, d, max_s);
    if (s) {
      ++hits;
      EXPECT_GT(*s, 0.0);
      EXPECT_LE(*s, max_s);
      EXPECT_NEAR(w.signed_distance(o + *s * d), 0.0, 1e-9) << "o " << o.transpose();
    }
    bool grazing = false;
    const auto ref = sphere_trace(w, o, d, max_s, grazing);
    if (grazing) continue;
    ++compared;
    ASSERT_EQ(s.has_value(), ref.has_value()) << "o " << o.transpose() << " d " << d.transpose();
    if (s) {
      EXPECT_NEAR(*s, *ref, 1e-9);
    }
  }
  EXPECT_GE(hits, 250);
  EXPECT_GE(compared, started - 30);  // few grazing rays are skipped
}

// ---------------------------------------------------------------------------------------------
// Obstacle validation and description.

TEST(Obstacle, ValidateNamesTheField) {
  expect_input_error(
      [] {
        validate(Sphere{Vec3::Zero(), 0.0}, "obstacles[2]");
      },
      {"obstacles[2].radius", "= 0"});
  expect_input_error(
      [] {
        validate(Cylinder{Vec3::Zero(), 1.0, -1.0}, "obstacles[1]");
      },
      {"obstacles[1].height", "-1"});
  expect_input_error(
      [] {
        validate(Cylinder{Vec3::Zero(), kInf, 1.0}, "obstacles[0]");
      },
      {"obstacles[0].radius", "finite"});
  expect_input_error(
      [] {
        validate(Box{Vec3::Zero(), Vec3(1.0, 0.0, 1.0)}, "obstacles[3]");
      },
      {"obstacles[3].size[1]", "> 0"});
  expect_input_error(
      [] {
        validate(Box{Vec3(0.0, 0.0, std::nan("")), Vec3::Ones()}, "obstacles[4]");
      },
      {"obstacles[4].center[2]"});
  EXPECT_NO_THROW(validate(Cylinder{Vec3(2.0, 0.8, 2.0), 0.4, 4.0}, "obstacles[0]"));
  // The World constructor validates with the index in the name.
  expect_input_error(
      [] {
        World({Sphere{Vec3::Zero(), 1.0}, Sphere{Vec3::Zero(), -2.0}});
      },
      {"obstacles[1].radius"});
}

TEST(Obstacle, Describe) {
  EXPECT_EQ(describe(Cylinder{Vec3(2.0, 0.8, 2.0), 0.4, 4.0}), "cylinder at (2, 0.8, 2) r=0.4 h=4");
  EXPECT_EQ(describe(Sphere{Vec3(3.0, 0.0, 0.0), 1.0}), "sphere at (3, 0, 0) r=1");
  EXPECT_EQ(describe(Box{Vec3(0.0, 0.0, -1.0), Vec3(1.0, 2.0, 2.5)}),
            "box at (0, 0, -1) size (1, 2, 2.5)");
}

// ---------------------------------------------------------------------------------------------
// Range sensor.

RangeSensorConfig camera_config() {
  RangeSensorConfig c;
  c.kind = RangeSensorConfig::Kind::DepthCamera;
  c.range_min_m = 0.7;
  c.range_max_m = 3.5;
  return c;
}

TEST(RangeSensor, OmniDefaultRayGrid) {
  const RangeSensor sensor{RangeSensorConfig{}};
  ASSERT_EQ(sensor.ray_count(), 72u * 7u);
  ASSERT_EQ(sensor.ray_directions_B().size(), 504u);
  for (const Vec3& d : sensor.ray_directions_B()) EXPECT_NEAR(d.norm(), 1.0, 1e-12);
  // First ray: azimuth 0, elevation -30 deg (down, +z in B).
  EXPECT_TRUE(sensor.ray_directions_B()[0].isApprox(Vec3(std::cos(deg(30)), 0.0, 0.5), 1e-12));
  // Ray 18 of row 3 (elevation 0): azimuth 90 deg -> body +y (right).
  EXPECT_TRUE(sensor.ray_directions_B()[3 * 72 + 18].isApprox(Vec3::UnitY(), 1e-12));
  // Last ray: azimuth 355, elevation +30 deg (up, -z in B).
  const Vec3 last = sensor.ray_directions_B().back();
  EXPECT_NEAR(last.z(), -0.5, 1e-12);
  EXPECT_NEAR(std::atan2(last.y(), last.x()), deg(-5.0), 1e-12);
}

TEST(RangeSensor, OmniGridWithUnevenSteps) {
  RangeSensorConfig c;
  c.azimuth_step_deg = 7.0;     // 0, 7, ..., 357 -> 52
  c.elevation_step_deg = 25.0;  // -30, -5, 20 -> 3
  EXPECT_EQ(RangeSensor(c).ray_count(), 52u * 3u);
  c.azimuth_step_deg = 0.1;
  c.elevation_min_deg = c.elevation_max_deg = 0.0;
  EXPECT_EQ(RangeSensor(c).ray_count(), 3600u);
  // Rounding must not add or drop a grid line: 360 / (360 / 161) = 161.00000000000003 in double
  // (161 azimuths, not 162), and (0.3 - -0.3) / 0.1 = 5.999999999999999 (7 rows, not 6).
  c.azimuth_step_deg = 360.0 / 161.0;
  EXPECT_EQ(RangeSensor(c).ray_count(), 161u);
  c.azimuth_step_deg = 360.0;
  c.elevation_min_deg = -0.3;
  c.elevation_max_deg = 0.3;
  c.elevation_step_deg = 0.1;
  EXPECT_EQ(RangeSensor(c).ray_count(), 7u);
}

TEST(RangeSensor, DepthCameraRayGrid) {
  const RangeSensor sensor(camera_config());
  ASSERT_EQ(sensor.ray_count(), 32u * 24u);
  const auto& dirs = sensor.ray_directions_B();
  for (const Vec3& d : dirs) {
    EXPECT_NEAR(d.norm(), 1.0, 1e-12);
    EXPECT_GT(d.x(), 0.0);  // all look forward
  }
  // Top-left pixel centre: azimuth -(28 - 56/64) deg (left, -y), up-angle (21.5 - 43/48) deg
  // (up, -z), each measured in its own plane as for a pinhole grid.
  const Vec3 tl = dirs.front();
  EXPECT_NEAR(std::atan2(tl.y(), tl.x()), deg(-(28.0 - 56.0 / 64.0)), 1e-12);
  EXPECT_NEAR(std::atan2(-tl.z(), tl.x()), deg(21.5 - 43.0 / 48.0), 1e-12);
  // Bottom-right is the mirror image.
  const Vec3 br = dirs.back();
  EXPECT_TRUE(br.isApprox(Vec3(tl.x(), -tl.y(), -tl.z()), 1e-12));
  // Row-major: pixel (row 0, column 1) is right of (0, 0) at the same height.
  EXPECT_GT(dirs[1].y(), dirs[0].y());
  EXPECT_NEAR(dirs[1].z() / dirs[1].x(), dirs[0].z() / dirs[0].x(), 1e-12);
  // A single-pixel camera looks straight ahead.
  RangeSensorConfig one = camera_config();
  one.columns = one.rows = 1;
  const RangeSensor single(one);
  ASSERT_EQ(single.ray_count(), 1u);
  EXPECT_TRUE(single.ray_directions_B()[0].isApprox(Vec3::UnitX(), 1e-15));
}

TEST(RangeSensor, SphereAheadFromOrigin) {
  const World w({Sphere{Vec3(3.0, 0.0, 0.0), 1.0}});
  for (const RangeSensorConfig& cfg : {RangeSensorConfig{}, camera_config()}) {
    const RangeSensor sensor(cfg);
    std::vector<Vec3> hits_B;
    sensor.scan(w, Vec3::Zero(), Mat3::Identity(), hits_B);
    // A ray hits iff it lies within asin(1/3) of +x (the tangent points are sqrt(8) < 3.5 away).
    std::size_t expected = 0;
    for (const Vec3& d : sensor.ray_directions_B()) expected += d.x() > std::sqrt(8.0) / 3.0;
    ASSERT_GT(expected, 0u);
    EXPECT_EQ(hits_B.size(), expected);
    for (const Vec3& h : hits_B) {
      EXPECT_GE(h.norm(), 2.0 - 1e-12);
      EXPECT_LE(h.norm(), std::sqrt(8.0) + 1e-12);
      EXPECT_NEAR((h - Vec3(3.0, 0.0, 0.0)).norm(), 1.0, 1e-9);  // on the sphere
    }
  }
  // The omni ray along +x sees the sphere at exactly 2.
  const RangeSensor omni{RangeSensorConfig{}};
  std::vector<Vec3> hits_B;
  omni.scan(w, Vec3::Zero(), Mat3::Identity(), hits_B);
  bool saw_front = false;
  for (const Vec3& h : hits_B) saw_front = saw_front || h.isApprox(Vec3(2.0, 0.0, 0.0), 1e-12);
  EXPECT_TRUE(saw_front);
}

TEST(RangeSensor, RotatedPoseHitsLandOnSurfaces) {
  // Body at p_W, yawed 90 deg (body +x -> world +y) with a little roll and pitch.
  const Vec3 p_W(1.0, 2.0, -1.0);
  const Mat3 R_WB = awquad::rotation_from_euler(Vec3(deg(5.0), deg(-8.0), deg(90.0)));
  const World w({
      Sphere{p_W + Vec3(0.0, 2.5, 0.0), 0.8},                // ahead of the camera in world +y
      Box{p_W + Vec3(-3.0, 0.0, 0.0), Vec3(0.5, 4.0, 2.0)},  // behind-left: omni only
      Cylinder{p_W + Vec3(2.0, -1.5, 0.0), 0.4, 3.0},
  });
  for (const RangeSensorConfig& cfg : {RangeSensorConfig{}, camera_config()}) {
    const RangeSensor sensor(cfg);
    std::vector<Vec3> hits_B;
    sensor.scan(w, p_W, R_WB, hits_B);
    EXPECT_GE(hits_B.size(), 10u);
    for (const Vec3& h_B : hits_B) {
      EXPECT_NEAR(w.signed_distance(p_W + R_WB * h_B), 0.0, 1e-9);
      EXPECT_GE(h_B.norm(), cfg.range_min_m);
      EXPECT_LE(h_B.norm(), cfg.range_max_m);
    }
  }
  // Without the yaw the camera looks along world +x, where there is nothing within 3.5 m.
  const RangeSensor camera(camera_config());
  std::vector<Vec3> hits_B;
  camera.scan(w, p_W, Mat3::Identity(), hits_B);
  EXPECT_TRUE(hits_B.empty());
}

TEST(RangeSensor, RangeLimitsAndScanDoesNotAllocate) {
  const RangeSensor sensor{RangeSensorConfig{}};  // 0.05 .. 4 m
  std::vector<Vec3> hits_B;
  hits_B.reserve(sensor.ray_count());
  hits_B.push_back(Vec3::Ones());  // stale content must be cleared
  // Everything beyond 4 m: no hits.
  sensor.scan(World({Sphere{Vec3(5.5, 0.0, 0.0), 1.0}}), Vec3::Zero(), Mat3::Identity(), hits_B);
  EXPECT_TRUE(hits_B.empty());
  // Inside the blind zone: the face x = 0.03 is met closer than 0.05 m by every ray with
  // dir_B.x > 0.6, so none of those may report (neither 0.03 m nor the far face behind it).
  const World close({Box{Vec3(0.53, 0.0, 0.0), Vec3(1.0, 1.0, 1.0)}});
  sensor.scan(close, Vec3::Zero(), Mat3::Identity(), hits_B);
  EXPECT_FALSE(hits_B.empty());  // oblique rays still see the face beyond 0.05 m
  for (const Vec3& h : hits_B) {
    EXPECT_GE(h.norm(), 0.05);
    EXPECT_LE(h.normalized().x(), 0.6) << h.transpose();
  }
  // Inside an obstacle: every ray returns 0 -> nothing reported.
  sensor.scan(World({Sphere{Vec3::Zero(), 1.0}}), Vec3::Zero(), Mat3::Identity(), hits_B);
  EXPECT_TRUE(hits_B.empty());

  // Inside a closed room of six walls (corners < 3.7 m away): every ray hits, and scanning
  // allocates nothing.
  const World shell({Box{Vec3(2.0, 0.0, 0.0), Vec3(0.2, 4.0, 4.0)},
                     Box{Vec3(-2.0, 0.0, 0.0), Vec3(0.2, 4.0, 4.0)},
                     Box{Vec3(0.0, 2.0, 0.0), Vec3(4.0, 0.2, 4.0)},
                     Box{Vec3(0.0, -2.0, 0.0), Vec3(4.0, 0.2, 4.0)},
                     Box{Vec3(0.0, 0.0, 2.0), Vec3(4.0, 4.0, 0.2)},
                     Box{Vec3(0.0, 0.0, -2.0), Vec3(4.0, 4.0, 0.2)}});
  const long before = g_allocations.load();
  const Vec3* data_before = hits_B.data();
  sensor.scan(shell, Vec3(0.1, 0.2, 0.0), awquad::rotation_from_euler(Vec3(0.1, 0.2, 0.3)), hits_B);
  const long after = g_allocations.load();
  EXPECT_EQ(after - before, 0) << "scan allocated";
  EXPECT_EQ(hits_B.data(), data_before);
  EXPECT_EQ(hits_B.size(), sensor.ray_count());  // every ray meets a wall within 4 m
}

TEST(RangeSensor, LazyScanWithAWorkspaceDoesNotAllocate) {
  // The pillar of the bench scene seen from beside (few groups of rays reached: the lazy
  // rotation and the hits of the touched groups only), from above its cap and from inside
  // it, with an omni sensor and a depth camera sharing one Workspace reserved beforehand.
  const RangeSensor omni{RangeSensorConfig{}};
  const RangeSensor camera(camera_config());
  const World world({Cylinder{Vec3(1.11, 0.82, 2.0), 0.4, 4.0}, Box{Vec3(-1.0, 0.0, 2.0), Vec3(0.3, 0.3, 0.3)},
                     Sphere{Vec3(0.0, -1.5, 2.0), 0.2}});
  const std::size_t rays = std::max(omni.ray_count(), camera.ray_count());
  RangeSensor::Workspace w;
  w.reserve(rays, world.obstacles().size());
  std::vector<Vec3> hits_B;
  hits_B.reserve(rays);
  const long before = g_allocations.load();
  std::size_t total = 0;
  for (const Vec3& p : {Vec3(0.0, 0.0, 2.0), Vec3(1.11, 0.82, -0.5), Vec3(1.11, 0.82, 2.0)}) {
    for (const RangeSensor* s : {&omni, &camera}) {
      s->scan(world, p, awquad::rotation_from_euler(Vec3(0.2, -0.1, 0.7)), hits_B, w);
      total += hits_B.size();
    }
  }
  EXPECT_EQ(g_allocations.load() - before, 0) << "scan allocated";
  EXPECT_GT(total, 0u);
}

TEST(RangeSensor, AllocationCounterWorks) {
  // Guards the no-allocation test: the counter must see a vector growing.
  const long before = g_allocations.load();
  std::vector<Vec3> v;
  v.reserve(10);
  g_sink = v.data();  // keep the allocation observable
  EXPECT_GT(g_allocations.load(), before);
}

TEST(RangeSensorConfig, ValidateRejectsBadValues) {
  EXPECT_NO_THROW(RangeSensorConfig{}.validate());
  EXPECT_NO_THROW(camera_config().validate());
  struct Case {
    void (*mutate)(RangeSensorConfig&);
    std::string field;
  };
  const std::vector<Case> cases = {
      {[](RangeSensorConfig& c) { c.range_min_m = -0.1; }, "sensor.range_min_m = -0.1"},
      {[](RangeSensorConfig& c) { c.range_max_m = 0.0; }, "sensor.range_max_m = 0"},
      {[](RangeSensorConfig& c) { c.range_max_m = 0.04; }, "sensor.range_max_m = 0.04"},
      {[](RangeSensorConfig& c) { c.range_max_m = kInf; }, "sensor.range_max_m = inf"},
      {[](RangeSensorConfig& c) { c.rate_hz = 0.0; }, "sensor.rate_hz = 0"},
      {[](RangeSensorConfig& c) { c.rate_hz = std::nan(""); }, "sensor.rate_hz"},
      {[](RangeSensorConfig& c) { c.azimuth_step_deg = 0.0; }, "sensor.azimuth_step_deg = 0"},
      {[](RangeSensorConfig& c) { c.azimuth_step_deg = 400.0; }, "sensor.azimuth_step_deg = 400"},
      {[](RangeSensorConfig& c) { c.azimuth_step_deg = 1e-6; }, "sensor.azimuth_step_deg"},
      {[](RangeSensorConfig& c) { c.elevation_min_deg = -91.0; }, "sensor.elevation_min_deg = -91"},
      {[](RangeSensorConfig& c) { c.elevation_max_deg = 90.5; }, "sensor.elevation_max_deg = 90.5"},
      {[](RangeSensorConfig& c) { c.elevation_max_deg = -40.0; }, "sensor.elevation_max_deg = -40"},
      {[](RangeSensorConfig& c) { c.elevation_step_deg = -10.0; },
       "sensor.elevation_step_deg = -10"},
      {[](RangeSensorConfig& c) { c.fov_h_deg = 180.0; }, "sensor.fov_h_deg = 180"},
      {[](RangeSensorConfig& c) { c.fov_v_deg = 0.0; }, "sensor.fov_v_deg = 0"},
      {[](RangeSensorConfig& c) { c.columns = 0; }, "sensor.columns = 0"},
      {[](RangeSensorConfig& c) { c.rows = 4097; }, "sensor.rows = 4097"},
      {[](RangeSensorConfig& c) { c.kind = static_cast<RangeSensorConfig::Kind>(7); },
       "sensor.kind"},
  };
  for (const Case& tc : cases) {
    RangeSensorConfig c;
    tc.mutate(c);
    expect_input_error([&] { c.validate(); }, {tc.field, "expected"});
    expect_input_error([&] { RangeSensor{c}; }, {tc.field});  // the constructor validates too
  }
}

// validate() formats a field's name only when its value fails: the messages must name the
// field and the value as before, for every field and kind of bad value.
TEST(ObstacleValidation, NamesTheFailingFieldAndValue) {
  const double kNaN = std::numeric_limits<double>::quiet_NaN();
  const auto message = [](const awquad::world::Obstacle& o) -> std::string {
    try {
      awquad::world::validate(o, "obstacles[7]");
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  using awquad::world::Box;
  using awquad::world::Cylinder;
  using awquad::world::Sphere;
  EXPECT_EQ(message(Box{Vec3(0, 0, 0), Vec3(1, 1, 1)}), "");
  EXPECT_EQ(message(Cylinder{Vec3(1, 2, 3), 0.5, 4.0}), "");
  EXPECT_EQ(message(Sphere{Vec3(1, 2, 3), 0.5}), "");
  for (const double bad : {kNaN, kInf, -kInf, 1e12, -1e12}) {
    for (int i = 0; i < 3; ++i) {
      Vec3 c(1, 2, 3);
      c[i] = bad;
      const std::string m = message(Sphere{c, 0.5});
      EXPECT_NE(m.find("obstacles[7].center[" + std::to_string(i) + "]"), std::string::npos) << m;
      Vec3 size(1, 1, 1);
      size[i] = bad;
      const std::string ms = message(Box{Vec3(0, 0, 0), size});
      EXPECT_NE(ms.find("obstacles[7].size[" + std::to_string(i) + "]"), std::string::npos) << ms;
    }
    EXPECT_NE(message(Cylinder{Vec3(0, 0, 0), bad, 1.0}).find("obstacles[7].radius"),
              std::string::npos);
    EXPECT_NE(message(Cylinder{Vec3(0, 0, 0), 1.0, bad}).find("obstacles[7].height"),
              std::string::npos);
    EXPECT_NE(message(Sphere{Vec3(0, 0, 0), bad}).find("obstacles[7].radius"), std::string::npos);
  }
  for (const double bad : {0.0, -0.5}) {
    EXPECT_NE(message(Sphere{Vec3(0, 0, 0), bad}).find("obstacles[7].radius"), std::string::npos);
    EXPECT_NE(message(Box{Vec3(0, 0, 0), Vec3(1, bad, 1)}).find("obstacles[7].size[1]"),
              std::string::npos);
  }
}

}  // namespace
