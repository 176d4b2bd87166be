#include "awquad/world/course.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

#include <fmt/format.h>

#include "awquad/math/assert.hpp"
#include "awquad/math/error.hpp"
#include "awquad/math/random.hpp"

namespace awquad::world {

namespace {

constexpr std::array<std::string_view, 5> kFamilyNames = {"forest", "wall_gap", "corridor",
                                                          "goal_clutter", "mixed"};

/// An axis-aligned rectangle in the horizontal plane [m].
struct Rect {
  double x0, y0, x1, y1;
};

/// Footprint of an obstacle: a disc (cylinder, sphere) or a rectangle (box).
struct Footprint {
  bool disc;
  double cx, cy, r;  // disc
  Rect rect;         // box
};

Footprint footprint(const Obstacle& o) {
  if (const auto* b = std::get_if<Box>(&o))
    return {false, 0, 0, 0,
            {b->center_W.x() - b->size_m.x() / 2, b->center_W.y() - b->size_m.y() / 2,
             b->center_W.x() + b->size_m.x() / 2, b->center_W.y() + b->size_m.y() / 2}};
  if (const auto* c = std::get_if<Cylinder>(&o))
    return {true, c->center_W.x(), c->center_W.y(), c->radius_m, {}};
  const auto& s = std::get<Sphere>(o);
  return {true, s.center_W.x(), s.center_W.y(), s.radius_m, {}};
}

/// Distance from a point to a rectangle (0 inside) [m].
double point_rect(double x, double y, const Rect& r) {
  const double dx = std::max({r.x0 - x, 0.0, x - r.x1}), dy = std::max({r.y0 - y, 0.0, y - r.y1});
  return std::hypot(dx, dy);
}

/// Distance between two rectangles, negative (the larger of the two overlaps) when they overlap.
double rect_rect(const Rect& a, const Rect& b) {
  const double gx = std::max(a.x0, b.x0) - std::min(a.x1, b.x1);
  const double gy = std::max(a.y0, b.y0) - std::min(a.y1, b.y1);
  if (gx < 0 && gy < 0) return std::max(gx, gy);
  return std::hypot(std::max(gx, 0.0), std::max(gy, 0.0));
}

/// horizontal_gap() of two footprints [m].
double footprint_gap(const Footprint& fa, const Footprint& fb) {
  if (fa.disc && fb.disc) return std::hypot(fa.cx - fb.cx, fa.cy - fb.cy) - fa.r - fb.r;
  if (fa.disc) return point_rect(fa.cx, fa.cy, fb.rect) - fa.r;
  if (fb.disc) return point_rect(fb.cx, fb.cy, fa.rect) - fb.r;
  return rect_rect(fa.rect, fb.rect);
}

/// The horizontal bounding rectangle of a footprint [m].
Rect bounds(const Footprint& f) {
  return f.disc ? Rect{f.cx - f.r, f.cy - f.r, f.cx + f.r, f.cy + f.r} : f.rect;
}

/// The obstacles placed so far, by the cells of a uniform grid that their bounding rectangles
/// touch, so that the gap test of a draw looks only at the obstacles near it. It finds every
/// obstacle closer than the gap that the exhaustive test would find (a footprint lies inside its
/// rectangle, so two footprints are at least as far apart as their rectangles; the query
/// rectangle is widened by more than the rounding of horizontal_gap), and the test is "any
/// obstacle too close", whose answer does not depend on the order: the layouts are those of the
/// exhaustive test, bit for bit. Positions beyond the grid clamp to its border cells (clamping
/// is monotone, so overlapping intervals still share a cell).
class GapGrid {
 public:
  /// Cells of about `cell` [m] over `area`, at most ~4 per obstacle wanted and 2^20 in all.
  void reset(const Rect& area, double cell, std::size_t wanted) {
    x0_ = area.x0, y0_ = area.y0;
    const double w = std::max(area.x1 - area.x0, 1e-9), h = std::max(area.y1 - area.y0, 1e-9);
    const double max_cells = std::min(double{1 << 20}, 4.0 * static_cast<double>(wanted) + 16.0);
    cell_ = std::max({cell, std::sqrt(w * h / max_cells), 1e-6});
    nx_ = std::max(1, static_cast<int>(std::min(std::ceil(w / cell_), max_cells)));
    ny_ = std::max(1, static_cast<int>(std::min(std::ceil(h / cell_), max_cells / nx_)));
    cells_.assign(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_), {});
    placed_.clear();
  }
  /// Adds the next obstacle placed.
  void insert(const Obstacle& o) {
    const auto index = static_cast<std::uint32_t>(placed_.size());
    placed_.push_back(footprint(o));
    const Rect r = bounds(placed_.back());
    for (int j = iy(r.y0); j <= iy(r.y1); ++j)
      for (int i = ix(r.x0); i <= ix(r.x1); ++i) cells_[at(i, j)].push_back(index);
  }
  /// Whether o keeps at least `gap` [m] to every obstacle inserted.
  bool clear_of(const Obstacle& o, double gap, std::uint64_t& tests) const {
    const Footprint f = footprint(o);
    const Rect r = bounds(f);
    // Far above the rounding of horizontal_gap at |coordinates| <= kMaxCoordinate_m.
    const double reach = gap + 1e-6 + 1e-9 * std::max({std::abs(r.x0), std::abs(r.x1), std::abs(r.y0),
                                                       std::abs(r.y1)});
    for (int j = iy(r.y0 - reach); j <= iy(r.y1 + reach); ++j)
      for (int i = ix(r.x0 - reach); i <= ix(r.x1 + reach); ++i)
        for (const std::uint32_t q : cells_[at(i, j)]) {
          const Footprint& p = placed_[q];
          // Surely apart (by more than `reach` along an axis, or two discs by more than reach
          // between their surfaces): horizontal_gap() would be >= gap, without its hypot.
          const Rect pr = bounds(p);
          if (pr.x0 - r.x1 > reach || r.x0 - pr.x1 > reach || pr.y0 - r.y1 > reach || r.y0 - pr.y1 > reach)
            continue;
          if (f.disc && p.disc) {
            const double dx = f.cx - p.cx, dy = f.cy - p.cy, s = f.r + p.r + reach;
            if (dx * dx + dy * dy > s * s) continue;
          }
          ++tests;
          if (footprint_gap(f, p) < gap) return false;
        }
    return true;
  }

 private:
  static int clamp_index(double f, int n) {
    if (!(f >= 0.0)) return 0;
    if (f >= static_cast<double>(n - 1)) return n - 1;
    return static_cast<int>(f);
  }
  int ix(double x) const { return clamp_index(std::floor((x - x0_) / cell_), nx_); }
  int iy(double y) const { return clamp_index(std::floor((y - y0_) / cell_), ny_); }
  std::size_t at(int i, int j) const {
    return static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(i);
  }

  double x0_ = 0, y0_ = 0, cell_ = 1;
  int nx_ = 1, ny_ = 1;
  std::vector<std::vector<std::uint32_t>> cells_;
  std::vector<Footprint> placed_;
};

/// Builds one layout: the shared checks of every family.
class Builder {
 public:
  Builder(const CourseConfig& c, const Vec3& start, const Vec3& goal, std::uint64_t seed,
          std::uint64_t index)
      : cfg(c), start_W(start), goal_W(goal), rng(item_seed(seed, index)) {
    field = {std::min(start.x(), goal.x()) - c.field_margin_m,
             std::min(start.y(), goal.y()) - c.field_margin_m,
             std::max(start.x(), goal.x()) + c.field_margin_m,
             std::max(start.y(), goal.y()) + c.field_margin_m};
    z_lo = std::min(start.z(), goal.z()) - c.band_margin_m;
    z_hi = std::max(start.z(), goal.z()) + c.band_margin_m;
  }

  double area() const { return (field.x1 - field.x0) * (field.y1 - field.y0); }
  double u(double lo, double hi) { return uniform(rng, lo, hi); }

  /// A pillar spanning the band.
  Cylinder pillar(double x, double y, double r) const {
    Cylinder c;
    c.center_W = Vec3(x, y, 0.5 * (z_lo + z_hi));
    c.radius_m = r;
    c.height_m = z_hi - z_lo;
    return c;
  }
  /// A box spanning the band over a rectangle.
  Box wall(const Rect& r) const {
    Box b;
    b.center_W = Vec3(0.5 * (r.x0 + r.x1), 0.5 * (r.y0 + r.y1), 0.5 * (z_lo + z_hi));
    b.size_m = Vec3(r.x1 - r.x0, r.y1 - r.y0, z_hi - z_lo);
    return b;
  }

  bool keeps_start_and_goal_free(const Obstacle& o) const {
    return signed_distance(o, start_W) >= cfg.free_radius_m &&
           signed_distance(o, goal_W) >= cfg.free_radius_m;
  }
  /// Adds o when it keeps the start and goal free and the gap to every obstacle placed so far.
  bool try_add(const Obstacle& o) {
    if (!keeps_start_and_goal_free(o)) return false;
    if (exhaustive) {
      for (const Obstacle& q : out.obstacles) {
        ++out.gap_tests;
        if (horizontal_gap(o, q) < cfg.gap_m) return false;
      }
    } else if (!grid.clear_of(o, cfg.gap_m, out.gap_tests)) {
      return false;
    }
    out.obstacles.push_back(o);
    if (!exhaustive) grid.insert(out.obstacles.back());
    return true;
  }
  /// Places up to n obstacles drawn by make() by rejection (at most 200 n + 200 draws); `area`
  /// is where they are drawn (the grid's extent [m]).
  template <class Make>
  void scatter(std::size_t n, const Rect& area, Make make) {
    AWQUAD_ASSERT(out.obstacles.empty(), "scatter starts from an empty layout");
    if (!exhaustive) grid.reset(area, cfg.gap_m + cfg.radius_min_m + cfg.radius_max_m, n);
    for (std::size_t tries = 0; out.obstacles.size() < n && tries < 200 * n + 200; ++tries)
      try_add(make());
  }

  const CourseConfig& cfg;
  Vec3 start_W, goal_W;
  std::mt19937_64 rng;
  Rect field{};
  double z_lo = 0, z_hi = 0;
  CourseLayout out;
  bool exhaustive = false;
  GapGrid grid;
};

std::size_t count_for(double density, double area) {
  return static_cast<std::size_t>(std::max(1.0, std::round(density * area)));
}

/// Status TooManyObstacles when n is over kMaxCourseObstacles (then nothing is placed).
bool within_obstacle_limit(Builder& b, std::size_t n, double area_m2, const char* where) {
  if (n <= kMaxCourseObstacles) return true;
  b.out.status = CourseStatus::TooManyObstacles;
  b.out.message = fmt::format(
      "course.density = {}: {} obstacles per m^2 over {} of {:.0f} m^2 asks for {} obstacles, more "
      "than the limit of {}; use a lower course.density, a nearer goal or a smaller "
      "course.field_margin",
      b.cfg.density_per_m2, b.cfg.density_per_m2, where, area_m2, n, kMaxCourseObstacles);
  return false;
}

constexpr const char* kFieldWhere = "the field (the start-goal box widened by course.field_margin)";

void forest(Builder& b) {
  if (!within_obstacle_limit(b, count_for(b.cfg.density_per_m2, b.area()), b.area(), kFieldWhere)) return;
  b.scatter(count_for(b.cfg.density_per_m2, b.area()), b.field, [&] {
    const double r = b.u(b.cfg.radius_min_m, b.cfg.radius_max_m);
    return Obstacle{b.pillar(b.u(b.field.x0, b.field.x1), b.u(b.field.y0, b.field.y1), r)};
  });
}

void mixed(Builder& b) {
  const CourseConfig& c = b.cfg;
  if (!within_obstacle_limit(b, count_for(c.density_per_m2, b.area()), b.area(), kFieldWhere)) return;
  b.scatter(count_for(c.density_per_m2, b.area()), b.field, [&]() -> Obstacle {
    const double x = b.u(b.field.x0, b.field.x1), y = b.u(b.field.y0, b.field.y1);
    const double kind = b.u(0.0, 3.0);
    if (kind < 1.0) return b.pillar(x, y, b.u(c.radius_min_m, c.radius_max_m));
    if (kind < 2.0) {
      Sphere s;
      s.radius_m = b.u(c.radius_min_m, c.radius_max_m) * 1.5;
      s.center_W = Vec3(x, y, b.u(b.z_lo + s.radius_m, b.z_hi - s.radius_m));
      return s;
    }
    const double hx = b.u(c.radius_min_m, c.radius_max_m), hy = b.u(c.radius_min_m, c.radius_max_m);
    return b.wall({x - hx, y - hy, x + hx, y + hy});
  });
}

void goal_clutter(Builder& b) {
  const CourseConfig& c = b.cfg;
  const double r0 = c.free_radius_m, r1 = c.free_radius_m + 2.5;  // the annulus around the goal
  const double area = M_PI * (r1 * r1 - r0 * r0);
  if (!within_obstacle_limit(b, count_for(c.density_per_m2, area), area,
                             "the ring round the goal (course.free_radius to course.free_radius + 2.5 m)"))
    return;
  const Rect around{b.goal_W.x() - r1, b.goal_W.y() - r1, b.goal_W.x() + r1, b.goal_W.y() + r1};
  b.scatter(count_for(c.density_per_m2, area), around, [&]() -> Obstacle {
    const double rho = std::sqrt(b.u(r0 * r0, r1 * r1)), phi = b.u(0.0, 2.0 * M_PI);
    const double x = b.goal_W.x() + rho * std::cos(phi), y = b.goal_W.y() + rho * std::sin(phi);
    const double r = b.u(c.radius_min_m, c.radius_max_m);
    if (b.u(0.0, 1.0) < 0.5) {
      Sphere s;
      s.radius_m = r;
      s.center_W = Vec3(x, y, b.goal_W.z() + b.u(-1.0, 1.0));
      return s;
    }
    Cylinder p = b.pillar(x, y, r);
    p.height_m = b.u(1.5, 2.5);
    p.center_W.z() = b.goal_W.z() + b.u(-0.5, 0.5);
    return p;
  });
}

/// The dominant horizontal axis of start -> goal (0 = x, 1 = y).
int dominant_axis(const Vec3& s, const Vec3& g) {
  return std::abs(g.x() - s.x()) >= std::abs(g.y() - s.y()) ? 0 : 1;
}

/// A rectangle from coordinates along the dominant axis a and the other axis.
Rect rect_ab(int a, double a0, double a1, double b0, double b1) {
  return a == 0 ? Rect{a0, b0, a1, b1} : Rect{b0, a0, b1, a1};
}

void wall_gap(Builder& b) {
  const CourseConfig& c = b.cfg;
  const int a = dominant_axis(b.start_W, b.goal_W), o = 1 - a;
  const double sa = std::min(b.start_W[a], b.goal_W[a]), ga = std::max(b.start_W[a], b.goal_W[a]);
  const double w_lo = sa + c.free_radius_m + c.wall_thickness_m / 2;
  const double w_hi = ga - c.free_radius_m - c.wall_thickness_m / 2;
  const double lo_o = (o == 0 ? b.field.x0 : b.field.y0) - c.wall_overhang_m;
  const double hi_o = (o == 0 ? b.field.x1 : b.field.y1) + c.wall_overhang_m;
  const double g_lo = lo_o + c.gap_m / 2 + c.wall_overhang_m, g_hi = hi_o - c.gap_m / 2 - c.wall_overhang_m;
  if (!(w_hi >= w_lo) || !(g_hi >= g_lo)) {
    b.out.status = CourseStatus::FieldTooSmall;
    b.out.message = "wall_gap: the start and the goal are too close along the way for a wall "
                    "with their free radius on both sides";
    return;
  }
  // The wall in the middle third of the free stretch; the gap anywhere over the field.
  const double mid = 0.5 * (w_lo + w_hi), third = (w_hi - w_lo) / 6;
  const double wa = b.u(mid - third, mid + third), gc = b.u(g_lo, g_hi);
  const double t = c.wall_thickness_m / 2;
  b.out.obstacles.push_back(b.wall(rect_ab(a, wa - t, wa + t, lo_o, gc - c.gap_m / 2)));
  b.out.obstacles.push_back(b.wall(rect_ab(a, wa - t, wa + t, gc + c.gap_m / 2, hi_o)));
}

/// A closed corridor gap_m wide from a chamber round the start to a chamber round the goal,
/// along the dominant axis, across, and along again (two turns at a random place): the walls
/// are the cells of a grid (cell = wall thickness) that touch no free space but border it,
/// merged into boxes row by row.
void corridor(Builder& b) {
  const CourseConfig& c = b.cfg;
  const int a = dominant_axis(b.start_W, b.goal_W), o = 1 - a;
  const double s_a = b.start_W[a], g_a = b.goal_W[a], s_o = b.start_W[o], g_o = b.goal_W[o];
  const double turn = s_a + (g_a - s_a) * b.u(0.3, 0.7);
  // The centre line: three axis-aligned segments, as rectangles of zero width (a, o coordinates).
  const std::array<Rect, 3> line = {Rect{std::min(s_a, turn), s_o, std::max(s_a, turn), s_o},
                                    Rect{turn, std::min(s_o, g_o), turn, std::max(s_o, g_o)},
                                    Rect{std::min(turn, g_a), g_o, std::max(turn, g_a), g_o}};
  const double h = c.wall_thickness_m, half = c.gap_m / 2, fr = c.free_radius_m;
  const double a0 = std::min(s_a, g_a) - fr - 2 * h, a1 = std::max(s_a, g_a) + fr + 2 * h;
  const double o0 = std::min(s_o, g_o) - std::max(fr, half) - 2 * h;
  const double o1 = std::max(s_o, g_o) + std::max(fr, half) + 2 * h;
  const double cells = std::ceil((a1 - a0) / h) * std::ceil((o1 - o0) / h);
  if (!(cells <= static_cast<double>(kMaxCorridorCells))) {
    b.out.status = CourseStatus::TooManyObstacles;
    b.out.message = fmt::format(
        "course.wall_thickness = {}: the corridor is laid out on a grid of cells of "
        "course.wall_thickness over {:.4g} m x {:.4g} m round the start and the goal, {:.4g} cells, "
        "more than the limit of {}; use a larger course.wall_thickness or a nearer goal",
        h, a1 - a0, o1 - o0, cells, kMaxCorridorCells);
    return;
  }
  const int na = static_cast<int>(std::ceil((a1 - a0) / h)), no = static_cast<int>(std::ceil((o1 - o0) / h));
  auto cell = [&](int i, int j) { return Rect{a0 + i * h, o0 + j * h, a0 + (i + 1) * h, o0 + (j + 1) * h}; };
  auto free_cell = [&](int i, int j) {
    if (i < 0 || j < 0 || i >= na || j >= no) return false;
    const Rect r = cell(i, j);
    // A margin far above rounding: the grid can put a cell edge exactly at fr or half.
    constexpr double eps = 1e-9;
    for (const Rect& s : line)
      if (rect_rect(r, s) < half + eps) return true;
    return point_rect(s_a, s_o, r) < fr + eps || point_rect(g_a, g_o, r) < fr + eps;
  };
  std::vector<char> is_free(static_cast<std::size_t>(na) * no);
  for (int i = 0; i < na; ++i)
    for (int j = 0; j < no; ++j) is_free[static_cast<std::size_t>(i) * no + j] = free_cell(i, j);
  auto at = [&](int i, int j) {
    return i >= 0 && j >= 0 && i < na && j < no && is_free[static_cast<std::size_t>(i) * no + j];
  };
  auto is_wall = [&](int i, int j) {
    if (at(i, j)) return false;
    for (int di = -1; di <= 1; ++di)
      for (int dj = -1; dj <= 1; ++dj)
        if (at(i + di, j + dj)) return true;
    return false;
  };
  for (int j = 0; j < no; ++j)
    for (int i = 0; i < na;) {
      if (!is_wall(i, j)) {
        ++i;
        continue;
      }
      int k = i;
      while (k < na && is_wall(k, j)) ++k;
      const Rect r0 = cell(i, j), r1 = cell(k - 1, j);
      b.out.obstacles.push_back(b.wall(rect_ab(a, r0.x0, r1.x1, r0.y0, r1.y1)));
      i = k;
    }
}

}  // namespace

std::string_view course_family_name(CourseFamily f) {
  return kFamilyNames[static_cast<std::size_t>(f)];
}

CourseFamily parse_course_family(std::string_view field, std::string_view name) {
  for (std::size_t i = 0; i < kFamilyNames.size(); ++i)
    if (name == kFamilyNames[i]) return static_cast<CourseFamily>(i);
  std::vector<std::string> valid(kFamilyNames.begin(), kFamilyNames.end());
  std::string list;
  for (const auto& v : valid) list += (list.empty() ? "\"" : ", \"") + v + "\"";
  throw InputError(std::string(field) + " = \"" + std::string(name) + "\": expected one of " + list +
                   did_you_mean(name, valid));
}

std::vector<CourseFamily> all_course_families() {
  return {CourseFamily::Forest, CourseFamily::WallGap, CourseFamily::Corridor,
          CourseFamily::GoalClutter, CourseFamily::Mixed};
}

void CourseConfig::validate(const std::string& prefix) const {
  validate_fields(*this, prefix);
  require_in_range(prefix + ".radius_max", radius_max_m, radius_min_m, 10.0);  // >= radius_min
}

void CourseSettings::validate(const std::string& prefix) const {
  validate_fields(*this, prefix);
  if (enabled) config.validate(prefix);
}

double horizontal_gap(const Obstacle& a, const Obstacle& b) { return footprint_gap(footprint(a), footprint(b)); }

namespace {

CourseLayout generate(const CourseConfig& config, const Vec3& start_W, const Vec3& goal_W,
                      std::uint64_t seed, std::uint64_t index, bool exhaustive) {
  Builder b(config, start_W, goal_W, seed, index);
  b.exhaustive = exhaustive;
  switch (config.family) {
    case CourseFamily::Forest: forest(b); break;
    case CourseFamily::WallGap: wall_gap(b); break;
    case CourseFamily::Corridor: corridor(b); break;
    case CourseFamily::GoalClutter: goal_clutter(b); break;
    case CourseFamily::Mixed: mixed(b); break;
  }
  if (b.out.status == CourseStatus::Ok)
    for (const Obstacle& o : b.out.obstacles)
      AWQUAD_ASSERT(b.keeps_start_and_goal_free(o), "a course obstacle covers the start or the goal");
  return b.out;
}

}  // namespace

CourseLayout generate_course(const CourseConfig& config, const Vec3& start_W, const Vec3& goal_W,
                             std::uint64_t seed, std::uint64_t index) {
  return generate(config, start_W, goal_W, seed, index, false);
}

CourseLayout generate_course_exhaustive(const CourseConfig& config, const Vec3& start_W,
                                        const Vec3& goal_W, std::uint64_t seed, std::uint64_t index) {
  return generate(config, start_W, goal_W, seed, index, true);
}

}  // namespace awquad::world
