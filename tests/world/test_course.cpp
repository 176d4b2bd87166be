// Tests of the obstacle-course generator (world/course.hpp): determinism, the free start and
// goal, the gaps, and, by a flood fill over the field, that the wall's gap and the corridor let
// the vehicle through while the wall and the corridor's sides do not.
#include <gtest/gtest.h>

#include <cmath>
#include <deque>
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
