#pragma once
/// @file Obstacle courses: seeded layouts of obstacles between a start and a goal, in families
/// (a forest of pillars, a wall with a gap, a corridor with turns, clutter near the goal, a
/// mix of boxes, spheres and pillars), for benchmarking guidance and anti-windup schemes on many
/// worlds instead of one (docs/course.md).
///
/// Every layout is a pure function of (config, start, goal, seed, index): layout k is drawn from
/// its own generator seeded with item_seed(seed, k), with portable draws (math/random.hpp), so a
/// layout is the same on every machine and does not depend on which other layouts were drawn
/// (a shard of a benchmark draws only its own).
///
/// Guarantees (checked for every layout, tests/world/test_course.cpp):
///  - the start and the goal are free: no obstacle surface within `free_radius_m` of either;
///  - obstacles that stand apart keep at least `gap_m` between their surfaces (horizontally);
///  - the wall's gap is `gap_m` wide and the corridor at least `gap_m` (at most gap_m + 2
///    wall_thickness_m: its walls lie on a grid of the wall thickness), so a way through exists
///    by construction, and the wall and the corridor's sides leave no way round;
///    a forest or clutter may happen to close every way (the benchmark reports it as an outcome
///    of the layout, not of the controller: compare schemes on the same layouts).
/// Pillars, walls and corridor walls span the altitude band of the flight (start and goal
/// altitudes widened by `band_margin_m` on each side), so nothing is passed over or under.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "awquad/math/params.hpp"
#include "awquad/world/obstacle.hpp"

namespace awquad::world {

enum class CourseFamily {
  Forest,       ///< vertical cylinders over the field, `density` per m^2
  WallGap,      ///< a wall across the way, one gap of gap_m at a random place
  Corridor,     ///< an axis-aligned corridor gap_m wide with two turns from start to goal
  GoalClutter,  ///< spheres and short pillars around the goal (outside its free radius)
  Mixed,        ///< boxes, spheres and pillars over the field
};

/// "forest", "wall_gap", "corridor", "goal_clutter", "mixed".
std::string_view course_family_name(CourseFamily f);
/// Inverse of course_family_name; throws InputError naming `field`, the value and the names.
CourseFamily parse_course_family(std::string_view field, std::string_view name);
/// Every family, in declaration order.
std::vector<CourseFamily> all_course_families();

struct CourseConfig {
  CourseFamily family = CourseFamily::Forest;
  double density_per_m2 = 0.15;  ///< forest, clutter, mixed: obstacles per m^2 of their area [1/m^2]
  double gap_m = 1.2;            ///< least horizontal gap between obstacle surfaces; width of the
                                 ///< wall's gap and of the corridor [m]
  double radius_min_m = 0.15;    ///< pillar and sphere radii are uniform in [min, max] [m]
  double radius_max_m = 0.45;
  double free_radius_m = 1.0;    ///< no obstacle surface this close to the start or the goal [m]
  double field_margin_m = 1.5;   ///< the field is the start-goal box widened by this in x and y [m]
  double band_margin_m = 2.0;    ///< the altitude band beyond the start and goal altitudes [m]
  double wall_thickness_m = 0.3; ///< walls of wall_gap and corridor [m]
  double wall_overhang_m = 3.0;  ///< walls reach this far beyond the field, so the way round is
                                 ///< longer than the way through [m]

  /// The layout keys of [course] (math/params.hpp).
  static constexpr auto fields() {
    using C = CourseConfig;
    using F = CourseFamily;
    return std::tuple{
        choice("family", &C::family, "the kind of layout",
               {{"forest", F::Forest},
                {"wall_gap", F::WallGap},
                {"corridor", F::Corridor},
                {"goal_clutter", F::GoalClutter},
                {"mixed", F::Mixed}}),
        field("density", &C::density_per_m2, "1/m^2", Range::closed(0.0, 5.0),
              "obstacles per m^2 of the field"),
        field("gap", &C::gap_m, "m", Range::closed(0.05, 20.0), "least gap between obstacles"),
        field("radius_min", &C::radius_min_m, "m", Range::closed(0.01, 10.0),
              "smallest pillar and sphere radius"),
        field("radius_max", &C::radius_max_m, "m", Range::closed(0.01, 10.0),
              "largest pillar and sphere radius (>= radius_min)"),
        field("free_radius", &C::free_radius_m, "m", Range::closed(0.1, 20.0),
              "no obstacle this close to the start or the goal"),
        field("field_margin", &C::field_margin_m, "m", Range::closed(0.0, 100.0),
              "the field: the start-goal box widened by this"),
        field("band_margin", &C::band_margin_m, "m", Range::closed(0.1, 100.0),
              "the altitude band beyond the start and goal altitudes"),
        field("wall_thickness", &C::wall_thickness_m, "m", Range::closed(0.05, 5.0),
              "walls of wall_gap and corridor"),
        field("wall_overhang", &C::wall_overhang_m, "m", Range::closed(0.0, 100.0),
              "how far walls reach beyond the field"),
    };
  }

  /// Throws InputError "<prefix>.<field> = <value>: expected ..." for a value out of range.
  void validate(const std::string& prefix = "course") const;
};

/// A scenario's [course] table: when enabled, layout `layout` of the course seeded with `seed`
/// is added to the scenario's own obstacles (sim::expand_course), between its start and goal.
struct CourseSettings {
  bool enabled = false;
  CourseConfig config;
  std::uint64_t seed = 1;    ///< the course's seed
  std::uint64_t layout = 0;  ///< which layout of the course
  /// Which trial of the layout: the vehicle draw of [course.vary] (sim/vary.hpp); 0 without one.
  int trial = 0;

  /// The keys of [course] besides config's (math/params.hpp).
  static constexpr auto fields() {
    using C = CourseSettings;
    return std::tuple{
        field("enabled", &C::enabled, "generate the layout"),
        field("seed", &C::seed, "the course's seed"),
        field("layout", &C::layout, "which layout of the course"),
        field("trial", &C::trial, "1", Range::closed(0.0, 9999.0),
              "which trial (vehicle draw of [course.vary]) of the layout"),
    };
  }

  /// The fields' ranges; config.validate(prefix) when enabled.
  void validate(const std::string& prefix = "course") const;
};

/// The most obstacles a forest, goal_clutter or mixed layout may ask for (course.density x its
/// area): placement makes up to 200 draws per obstacle, so this bounds a layout's work (well
/// under a second).
inline constexpr std::size_t kMaxCourseObstacles = 10000;
/// The most cells of the grid a corridor is laid out on (its area / course.wall_thickness^2).
inline constexpr std::size_t kMaxCorridorCells = 4000000;

/// Status of one generated layout.
enum class CourseStatus {
  Ok,
  FieldTooSmall,     ///< the family does not fit between this start and goal with these sizes
  TooManyObstacles,  ///< over kMaxCourseObstacles or kMaxCorridorCells; the message names the
                     ///< key ("course.density = ...: ...") and the limit
};

struct CourseLayout {
  CourseStatus status = CourseStatus::Ok;
  std::string message;  ///< why, when status != Ok
  std::vector<Obstacle> obstacles;
  std::uint64_t gap_tests = 0;  ///< obstacle pairs whose gap was computed (the placement's work)
};

/// Layout `index` of the course seeded with `seed`, between start_W and goal_W [m, W z down].
/// config must be valid. Deterministic and portable (see the file comment).
CourseLayout generate_course(const CourseConfig& config, const Vec3& start_W, const Vec3& goal_W,
                             std::uint64_t seed, std::uint64_t index);

/// generate_course() with the gap test of every draw made against every obstacle placed so far
/// (quadratic in the obstacle count): the reference the indexed gap test of generate_course()
/// is tested against. Same layouts, bit for bit.
CourseLayout generate_course_exhaustive(const CourseConfig& config, const Vec3& start_W,
                                        const Vec3& goal_W, std::uint64_t seed, std::uint64_t index);

/// The least horizontal distance between the surfaces of two obstacles [m], negative when their
/// footprints overlap (footprints: discs for cylinders and spheres, rectangles for boxes).
double horizontal_gap(const Obstacle& a, const Obstacle& b);

}  // namespace awquad::world
