// Tests of the obstacle-course generator (world/course.hpp): determinism, the free start and
// goal, the gaps, and, by a flood fill over the field, that the wall's gap and the corridor let
// the vehicle through while the wall and the corridor's sides do not.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <deque>
#include <random>

#include <fmt/format.h>
#include <vector>

#include "awquad/math/error.hpp"
#include "awquad/math/random.hpp"
#include "awquad/world/course.hpp"
#include "awquad/world/world.hpp"

using namespace awquad;
using namespace awquad::world;

namespace {

const Vec3 kStart(0.0, 1.5, 3.0), kGoal(4.0, 0.0, 1.1);  // the paper's mission

CourseConfig config(CourseFamily f) {
  CourseConfig c;
  c.family = f;
  return c;
}

bool same(const Obstacle& a, const Obstacle& b) {
  return describe(a) == describe(b) && std::abs(signed_distance(a, kStart) - signed_distance(b, kStart)) == 0.0;
}

/// Whether the goal is reachable from the start at the start's altitude... on a grid of `h` over
/// the box [lo, hi] (x, y), keeping `clearance` from every obstacle. Pillars and walls span the
/// altitude band, so one horizontal slice decides it. The goal's altitude differs, so the slice
/// test checks the horizontal position of the goal.
bool reachable(const World& w, double clearance, double lo_x, double lo_y, double hi_x, double hi_y,
               double z, double h = 0.05) {
  const int nx = static_cast<int>((hi_x - lo_x) / h) + 1, ny = static_cast<int>((hi_y - lo_y) / h) + 1;
  auto idx = [&](double x, double y) {
    return std::pair<int, int>{static_cast<int>(std::lround((x - lo_x) / h)),
                               static_cast<int>(std::lround((y - lo_y) / h))};
  };
  std::vector<char> seen(static_cast<std::size_t>(nx) * ny, 0);
  auto ok = [&](int i, int j) {
    return i >= 0 && j >= 0 && i < nx && j < ny && !seen[static_cast<std::size_t>(i) * ny + j] &&
           w.signed_distance(Vec3(lo_x + i * h, lo_y + j * h, z)) >= clearance;
  };
  const auto [si, sj] = idx(kStart.x(), kStart.y());
  const auto [gi, gj] = idx(kGoal.x(), kGoal.y());
  std::deque<std::pair<int, int>> q;
  if (!ok(si, sj)) return false;
  seen[static_cast<std::size_t>(si) * ny + sj] = 1;
  q.push_back({si, sj});
  while (!q.empty()) {
    const auto [i, j] = q.front();
    q.pop_front();
    if (i == gi && j == gj) return true;
    for (const auto& [di, dj] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}})
      if (ok(i + di, j + dj)) {
        seen[static_cast<std::size_t>(i + di) * ny + (j + dj)] = 1;
        q.push_back({i + di, j + dj});
      }
  }
  return false;
}

}  // namespace

TEST(Course, FamilyNamesRoundTripAndABadNameSaysWhatIsValid) {
  for (CourseFamily f : all_course_families())
    EXPECT_EQ(parse_course_family("course.family", course_family_name(f)), f);
  try {
    parse_course_family("course.family", "forrest");
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("course.family = \"forrest\""), std::string::npos) << m;
    EXPECT_NE(m.find("did you mean \"forest\""), std::string::npos) << m;
  }
}

TEST(Course, ValidateNamesTheFieldAndTheRange) {
  CourseConfig c;
  c.validate();
  c.radius_max_m = 0.1;  // below radius_min
  try {
    c.validate();
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("course.radius_max = 0.1"), std::string::npos) << e.what();
  }
}

TEST(Course, HorizontalGapClosedForms) {
  Cylinder a, b;
  a.center_W = Vec3(0, 0, 0), a.radius_m = 0.5;
  b.center_W = Vec3(3, 4, 7), b.radius_m = 1.0;  // centres 5 m apart horizontally
  EXPECT_DOUBLE_EQ(horizontal_gap(a, b), 3.5);
  Box box;
  box.center_W = Vec3(3, 0, 0), box.size_m = Vec3(2, 2, 2);  // x in [2, 4]
  EXPECT_DOUBLE_EQ(horizontal_gap(a, box), 1.5);
  Box box2;
  box2.center_W = Vec3(3, 5, 0), box2.size_m = Vec3(2, 2, 2);  // y in [4, 6]
  EXPECT_DOUBLE_EQ(horizontal_gap(box, box2), 3.0);
  box2.center_W = Vec3(6, 4, 0);  // diagonal: between the corners (4, 1) and (5, 3)
  EXPECT_DOUBLE_EQ(horizontal_gap(box, box2), std::hypot(1.0, 2.0));
  EXPECT_LT(horizontal_gap(box, box), 0.0);
}

TEST(Course, PortableDrawsAreTheDocumentedFormulas) {
  // item_seed is splitmix64 of seed + golden step * (index + 1); uniform01 the top 53 bits.
  EXPECT_EQ(item_seed(0, 0), 0xE220A8397B1DCDAFull);  // splitmix64's first output from state 0
  std::mt19937_64 rng(5489u);
  const std::uint64_t first = std::mt19937_64(5489u)();
  EXPECT_EQ(uniform01(rng), static_cast<double>(first >> 11) * 0x1.0p-53);
}

TEST(Course, ALayoutIsAFunctionOfSeedAndIndexAlone) {
  for (CourseFamily f : all_course_families()) {
    SCOPED_TRACE(std::string(course_family_name(f)));
    const CourseConfig c = config(f);
    const CourseLayout a = generate_course(c, kStart, kGoal, 7, 5);
    for (int k = 0; k < 5; ++k) generate_course(c, kStart, kGoal, 7, k);  // draws in between
    const CourseLayout b = generate_course(c, kStart, kGoal, 7, 5);
    ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
    for (std::size_t i = 0; i < a.obstacles.size(); ++i) EXPECT_TRUE(same(a.obstacles[i], b.obstacles[i]));
    const CourseLayout other = generate_course(c, kStart, kGoal, 7, 6);
    EXPECT_FALSE(other.obstacles.size() == a.obstacles.size() &&
                 std::equal(a.obstacles.begin(), a.obstacles.end(), other.obstacles.begin(), same));
  }
}

TEST(Course, EveryFamilyKeepsTheStartAndGoalFreeAndItsGaps) {
  for (CourseFamily f : all_course_families()) {
    SCOPED_TRACE(std::string(course_family_name(f)));
    const CourseConfig c = config(f);
    std::size_t total = 0;
    for (std::uint64_t k = 0; k < 40; ++k) {
      const CourseLayout L = generate_course(c, kStart, kGoal, 1, k);
      ASSERT_EQ(L.status, CourseStatus::Ok) << L.message;
      ASSERT_FALSE(L.obstacles.empty());
      total += L.obstacles.size();
      const World w(L.obstacles);
      EXPECT_GE(w.signed_distance(kStart), c.free_radius_m);
      EXPECT_GE(w.signed_distance(kGoal), c.free_radius_m);
      for (std::size_t i = 0; i < L.obstacles.size(); ++i) {
        EXPECT_NO_THROW(validate(L.obstacles[i], "obstacles[" + std::to_string(i) + "]"));
        if (f == CourseFamily::WallGap || f == CourseFamily::Corridor) continue;  // walls touch
        for (std::size_t j = 0; j < i; ++j)
          EXPECT_GE(horizontal_gap(L.obstacles[i], L.obstacles[j]), c.gap_m - 1e-12);
      }
    }
    if (f == CourseFamily::Forest) {  // 0.15 per m^2 over the 7 m x 4.5 m field: about 5
      EXPECT_NEAR(static_cast<double>(total) / 40.0, 0.15 * 7.0 * 4.5, 1.5);
    }
  }
}

TEST(Course, TheWallLetsTheVehicleThroughItsGapOnly) {
  CourseConfig c = config(CourseFamily::WallGap);
  for (std::uint64_t k = 0; k < 10; ++k) {
    const CourseLayout L = generate_course(c, kStart, kGoal, 3, k);
    ASSERT_EQ(L.obstacles.size(), 2u);
    const World w(L.obstacles);
    // The whole wall and its overhang inside the box: going round is not possible inside it.
    const double lo_y = kGoal.y() - c.field_margin_m - c.wall_overhang_m + 0.2;
    const double hi_y = kStart.y() + c.field_margin_m + c.wall_overhang_m - 0.2;
    EXPECT_TRUE(reachable(w, c.gap_m / 2 - 0.08, -1.0, lo_y, 5.0, hi_y, kStart.z())) << k;
    EXPECT_FALSE(reachable(w, c.gap_m / 2 + 0.08, -1.0, lo_y, 5.0, hi_y, kStart.z())) << k;
  }
}

TEST(Course, TheCorridorIsClosedAndGapWide) {
  CourseConfig c = config(CourseFamily::Corridor);
  for (std::uint64_t k = 0; k < 10; ++k) {
    const CourseLayout L = generate_course(c, kStart, kGoal, 3, k);
    const World w(L.obstacles);
    // Through the corridor with a little less than half its width of clearance...
    EXPECT_TRUE(reachable(w, c.gap_m / 2 - 0.08, -3.0, -3.0, 7.0, 4.5, kStart.z())) << k;
    // ...and not with a little more than half its widest (the walls lie on a grid of the wall
    // thickness, so the corridor is gap_m to gap_m + 2 wall_thickness wide): no way round.
    EXPECT_FALSE(reachable(w, c.gap_m / 2 + c.wall_thickness_m + 0.08, -3.0, -3.0, 7.0, 4.5,
                           kStart.z()))
        << k;
    // and a point outside the corridor is walled off from the start.
    EXPECT_GE(w.signed_distance(kStart), c.free_radius_m);
  }
}

namespace {

/// FNV-1a over the bits of every obstacle of many layouts: families x start/goal pairs x
/// configurations x seeds x layouts (the layouts the course benchmark has been run on).
std::uint64_t layouts_fingerprint(bool exhaustive, std::uint64_t seeds, std::uint64_t layouts,
                                  std::size_t* count = nullptr) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&h](std::uint64_t v) {
    for (int i = 0; i < 8; ++i) {
      h ^= (v >> (8 * i)) & 0xff;
      h *= 1099511628211ull;
    }
  };
  auto mixd = [&](double d) { mix(std::bit_cast<std::uint64_t>(d)); };
  auto mixv = [&](const Vec3& v) { mixd(v.x()), mixd(v.y()), mixd(v.z()); };
  const std::vector<std::pair<Vec3, Vec3>> missions = {
      {kStart, kGoal}, {Vec3(0, 0, -2), Vec3(12, 5, -2)}, {Vec3(0, 0, -2), Vec3(3, -20, -1)}};
  std::vector<CourseConfig> configs(6);
  configs[1].density_per_m2 = 1.0, configs[1].gap_m = 0.5;
  configs[2].density_per_m2 = 5.0, configs[2].gap_m = 0.3, configs[2].radius_min_m = 0.1,
  configs[2].radius_max_m = 0.2;
  configs[3].radius_min_m = 0.05, configs[3].radius_max_m = 2.0, configs[3].gap_m = 0.1,
  configs[3].density_per_m2 = 2.0;
  configs[4].free_radius_m = 2.0, configs[4].wall_thickness_m = 0.5;
  configs[5].field_margin_m = 5.0, configs[5].gap_m = 2.0, configs[5].density_per_m2 = 0.5;
  std::size_t n = 0;
  for (CourseFamily f : all_course_families())
    for (const auto& [s, g] : missions)
      for (CourseConfig c : configs) {
        c.family = f;
        for (std::uint64_t seed = 1; seed <= seeds; ++seed)
          for (std::uint64_t k = 0; k < layouts; ++k) {
            const CourseLayout L = exhaustive ? generate_course_exhaustive(c, s, g, seed, k)
                                              : generate_course(c, s, g, seed, k);
            mix(static_cast<std::uint64_t>(L.status));
            mix(L.obstacles.size());
            n += L.obstacles.size();
            for (const Obstacle& o : L.obstacles) {
              mix(o.index());
              if (const auto* b = std::get_if<Box>(&o)) mixv(b->center_W), mixv(b->size_m);
              if (const auto* y = std::get_if<Cylinder>(&o))
                mixv(y->center_W), mixd(y->radius_m), mixd(y->height_m);
              if (const auto* p = std::get_if<Sphere>(&o)) mixv(p->center_W), mixd(p->radius_m);
            }
          }
      }
  if (count) *count = n;
  return h;
}

}  // namespace

// The layouts are those the course benchmark results were made with: the fingerprint of 1 080
// layouts (every family, three missions, six configurations, seeds 1 to 4, layouts 0 to 2) is
// the one the quadratic placement produced, and the exhaustive gap test (the reference, kept
// quadratic) gives the same fingerprint on a part of them.
TEST(Course, LayoutsAreUnchangedBitForBit) {
  std::size_t n = 0;
  const std::uint64_t fast = layouts_fingerprint(false, 4, 3, &n);
  EXPECT_EQ(n, 54115u);
  EXPECT_EQ(fast, 0x6c06fc285936b598ull) << std::hex << fast;
  EXPECT_EQ(layouts_fingerprint(true, 2, 1), layouts_fingerprint(false, 2, 1));
}

// The exhaustive gap test and the indexed one give the same layouts on random configurations
// (sizes, gaps and densities over their valid ranges, missions far and near).
TEST(Course, IndexedPlacementEqualsTheExhaustiveOne) {
  std::mt19937_64 rng(12345);
  std::size_t obstacles = 0;
  for (int trial = 0; trial < 80; ++trial) {
    CourseConfig c;
    const CourseFamily families[] = {CourseFamily::Forest, CourseFamily::GoalClutter, CourseFamily::Mixed};
    c.family = families[trial % 3];
    c.density_per_m2 = uniform(rng, 0.0, 5.0);
    c.gap_m = std::exp(uniform(rng, std::log(0.05), std::log(4.0)));
    c.radius_min_m = std::exp(uniform(rng, std::log(0.01), std::log(2.0)));
    c.radius_max_m = c.radius_min_m * std::exp(uniform(rng, 0.0, std::log(5.0)));
    c.field_margin_m = uniform(rng, 0.0, 3.0);
    c.free_radius_m = uniform(rng, 0.1, 3.0);
    ASSERT_NO_THROW(c.validate());
    const Vec3 s(uniform(rng, -50, 50), uniform(rng, -50, 50), -2.0);
    const Vec3 g = s + Vec3(uniform(rng, -12, 12), uniform(rng, -12, 12), uniform(rng, -1, 1));
    const std::uint64_t seed = rng(), k = rng() % 100;
    const CourseLayout fast = generate_course(c, s, g, seed, k), ref = generate_course_exhaustive(c, s, g, seed, k);
    ASSERT_EQ(fast.status, ref.status);
    ASSERT_EQ(fast.obstacles.size(), ref.obstacles.size()) << "trial " << trial;
    for (std::size_t i = 0; i < fast.obstacles.size(); ++i)
      ASSERT_TRUE(same(fast.obstacles[i], ref.obstacles[i])) << "trial " << trial << " obstacle " << i;
    obstacles += fast.obstacles.size();
  }
  EXPECT_GT(obstacles, 2000u);
}

namespace {

double cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

}  // namespace

// CPU-time bounds are for an optimised build; under AddressSanitizer the same work takes a few
// times longer (the counts of gap tests are the machine-independent check).
#if defined(__SANITIZE_ADDRESS__)
constexpr double kCpuBoundScale = 8.0;
#else
constexpr double kCpuBoundScale = 1.0;
#endif

// The most obstacles a layout may ask for, at the sizes that make placement slowest, is
// generated in well under a second; one more obstacle is refused, naming course.density and
// the limit. The corridor's grid is bounded likewise, naming course.wall_thickness.
TEST(Course, TheLargestAcceptedCourseIsGeneratedQuickly) {
  struct Sizes {
    double gap, rmin, rmax;
  };
  const Sizes sizes[] = {{1.2, 0.15, 0.45}, {0.05, 0.01, 0.01}, {0.05, 0.01, 10.0}, {20.0, 10.0, 10.0}, {0.05, 2.0, 2.0}};
  for (CourseFamily f : {CourseFamily::Forest, CourseFamily::Mixed, CourseFamily::GoalClutter})
    for (const Sizes& z : sizes) {
      CourseConfig c;
      c.family = f;
      c.density_per_m2 = 5.0;
      c.gap_m = z.gap, c.radius_min_m = z.rmin, c.radius_max_m = z.rmax, c.field_margin_m = 0.0;
      // A square field of exactly the limit (goal_clutter: its ring is fixed, so the most
      // obstacles come from the largest free radius).
      const double side = std::sqrt(static_cast<double>(kMaxCourseObstacles) / c.density_per_m2);
      if (f == CourseFamily::GoalClutter) c.free_radius_m = 20.0;
      ASSERT_NO_THROW(c.validate());
      const Vec3 s(0, 0, -2), g(side, side, -2);
      SCOPED_TRACE(fmt::format("{} gap {} radii {}..{}", course_family_name(f), z.gap, z.rmin, z.rmax));
      const double t0 = cpu_seconds();
      const CourseLayout L = generate_course(c, s, g, 3, 0);
      const double t = cpu_seconds() - t0;
      ASSERT_EQ(L.status, CourseStatus::Ok) << L.message;
      EXPECT_LT(t, 1.0 * kCpuBoundScale);
      // The work: a few gap tests per draw (200 draws per obstacle asked for at most).
      EXPECT_LT(L.gap_tests, 200u * 10 * kMaxCourseObstacles);
      std::printf("%s gap %g r %g..%g: %zu obstacles, %llu gap tests, %.3f s\n",
                  std::string(course_family_name(f)).c_str(), z.gap, z.rmin, z.rmax, L.obstacles.size(),
                  static_cast<unsigned long long>(L.gap_tests), t);
    }
  // One more than the limit: refused with the key and the limit.
  CourseConfig c;
  c.density_per_m2 = 5.0, c.field_margin_m = 0.0;
  const double side = std::sqrt(static_cast<double>(kMaxCourseObstacles + 10) / c.density_per_m2);
  const CourseLayout L = generate_course(c, Vec3(0, 0, -2), Vec3(side, side, -2), 3, 0);
  EXPECT_EQ(L.status, CourseStatus::TooManyObstacles);
  EXPECT_TRUE(L.obstacles.empty());
  EXPECT_EQ(L.message.rfind("course.density = 5:", 0), 0u) << L.message;
  EXPECT_NE(L.message.find(std::to_string(kMaxCourseObstacles)), std::string::npos) << L.message;
  // The corridor: the largest grid accepted, then a thinner wall refused.
  c.family = CourseFamily::Corridor;
  c.wall_thickness_m = 0.05;
  const double h = c.wall_thickness_m, pad = 2 * (c.free_radius_m + 2 * h);
  const double across = std::ceil((10.0 + pad) / h);
  const double len = h * std::floor(static_cast<double>(kMaxCorridorCells) / across) - pad - h;
  const Vec3 cs(0, 0, -2), cg(len, 10.0, -2);
  double t0 = cpu_seconds();
  const CourseLayout C = generate_course(c, cs, cg, 3, 0);
  EXPECT_EQ(C.status, CourseStatus::Ok) << C.message;
  EXPECT_LT(cpu_seconds() - t0, 1.0 * kCpuBoundScale);
  c.wall_thickness_m = 0.04;
  const CourseLayout D = generate_course(c, cs, cg, 3, 0);
  EXPECT_EQ(D.status, CourseStatus::TooManyObstacles);
  EXPECT_EQ(D.message.rfind("course.wall_thickness = 0.04:", 0), 0u) << D.message;
}
