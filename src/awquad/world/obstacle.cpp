#include "awquad/world/obstacle.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "awquad/math/assert.hpp"
#include "awquad/math/error.hpp"

namespace awquad::world {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

template <class... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};
template <class... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;

// The field names are formatted only for a value that fails (a world of 10,000 obstacles
// formatted 60,000 names that no message used).
void validate_center(const Vec3& center_W, const std::string& prefix) {
  for (int i = 0; i < 3; ++i) {
    if (center_W[i] >= -kMaxCoordinate_m && center_W[i] <= kMaxCoordinate_m) continue;
    require_in_range(fmt::format("{}.center[{}]", prefix, i), center_W[i], -kMaxCoordinate_m,
                     kMaxCoordinate_m);
  }
}

/// A size, radius or height: in (0, kMaxCoordinate_m]; field() names it.
template <class FieldName>
void validate_extent(const FieldName& field, double v) {
  if (v > 0.0 && v <= kMaxCoordinate_m) return;
  const std::string name = field();
  require_greater(name, v, 0.0);
  require_in_range(name, v, 0.0, kMaxCoordinate_m);
}

std::string format_vec(const Vec3& v) {
  return fmt::format("({}, {}, {})", format_value(v.x()), format_value(v.y()), format_value(v.z()));
}

/// Parameter interval [t_in, t_out] of a ray inside a convex set (possibly unbounded).
struct Interval {
  double t_in = -kInf;
  double t_out = kInf;
  bool empty() const { return !(t_in <= t_out); }
  void intersect(const Interval& other) {
    t_in = std::max(t_in, other.t_in);
    t_out = std::min(t_out, other.t_out);
  }
};

/// Interval where lo <= o + t d <= hi along one axis. Empty if d == 0 and o is outside.
Interval slab(double o, double d, double lo, double hi) {
  if (d == 0.0) {
    if (o < lo || o > hi) return {kInf, -kInf};
    return {};
  }
  double t0 = (lo - o) / d;
  double t1 = (hi - o) / d;
  if (t0 > t1) std::swap(t0, t1);
  return {t0, t1};
}

/// Interval where a t^2 + 2 b t + c <= 0, for a >= 0 (a quadric's inside along a ray).
/// Uses the cancellation-free form of the roots.
Interval quadratic_inside(double a, double b, double c) {
  if (a == 0.0) {  // ray parallel to a cylinder's axis (b is then 0 or negligible): always/never
    return c <= 0.0 ? Interval{} : Interval{kInf, -kInf};
  }
  const double disc = b * b - a * c;
  if (disc < 0.0) return {kInf, -kInf};
  const double q = -(b + std::copysign(std::sqrt(disc), b));
  if (q == 0.0) return {0.0, 0.0};  // b = 0 and disc = 0, so c = 0: a double root at t = 0
  double t0 = q / a;
  double t1 = c / q;
  if (t0 > t1) std::swap(t0, t1);
  return {t0, t1};
}

/// First parameter in [0, max_range_m] inside the set described by `inside`, if any.
std::optional<double> first_hit(const Interval& inside, double max_range_m) {
  if (inside.empty() || inside.t_out < 0.0) return std::nullopt;
  const double s = std::max(inside.t_in, 0.0);
  if (s > max_range_m) return std::nullopt;
  return s;
}

/// std::hypot(x, y), bit for bit, without the call when one argument is zero: hypot(x, +-0)
/// is |x| (C Annex F, and glibc returns |x| + 0 there). Beside or over a cylinder (within
/// its height or its radius) one of the two distances is 0.
inline double hypot_nonneg(double x, double y) {
  if (y == 0.0 && !std::isnan(x)) return std::abs(x);
  if (x == 0.0 && !std::isnan(y)) return std::abs(y);
  return std::hypot(x, y);
}

}  // namespace

void validate(const Obstacle& obstacle, const std::string& field_prefix) {
  std::visit(Overloaded{
                 [&](const Box& b) {
                   validate_center(b.center_W, field_prefix);
                   for (int i = 0; i < 3; ++i)
                     validate_extent(
                         [&] { return fmt::format("{}.size[{}]", field_prefix, i); },
                         b.size_m[i]);
                 },
                 [&](const Cylinder& c) {
                   validate_center(c.center_W, field_prefix);
                   validate_extent([&] { return field_prefix + ".radius"; }, c.radius_m);
                   validate_extent([&] { return field_prefix + ".height"; }, c.height_m);
                 },
                 [&](const Sphere& s) {
                   validate_center(s.center_W, field_prefix);
                   validate_extent([&] { return field_prefix + ".radius"; }, s.radius_m);
                 },
             },
             obstacle);
}

const char* type_name(const Obstacle& obstacle) {
  return std::visit(Overloaded{[](const Box&) { return "box"; },
                               [](const Cylinder&) { return "cylinder"; },
                               [](const Sphere&) { return "sphere"; }},
                    obstacle);
}

std::string describe(const Obstacle& obstacle) {
  return std::visit(Overloaded{
                        [](const Box& b) {
                          return fmt::format("box at {} size {}", format_vec(b.center_W),
                                             format_vec(b.size_m));
                        },
                        [](const Cylinder& c) {
                          return fmt::format("cylinder at {} r={} h={}", format_vec(c.center_W),
                                             format_value(c.radius_m), format_value(c.height_m));
                        },
                        [](const Sphere& s) {
                          return fmt::format("sphere at {} r={}", format_vec(s.center_W),
                                             format_value(s.radius_m));
                        },
                    },
                    obstacle);
}

double signed_distance(const Box& box, const Vec3& p_W) {
  // q[i] > 0: distance outside the slab of axis i; q[i] < 0: depth inside it.
  const Vec3 q = (p_W - box.center_W).cwiseAbs() - 0.5 * box.size_m;
  const double outside = q.cwiseMax(0.0).norm();      // to the nearest face, edge or corner
  const double inside = std::min(q.maxCoeff(), 0.0);  // minus the depth below the nearest face
  return outside + inside;
}

double signed_distance(const Cylinder& cylinder, const Vec3& p_W) {
  const Vec3 m = p_W - cylinder.center_W;
  // 2-D problem in (radial, axial): the cylinder is the rectangle |r| <= radius, |z| <= h/2.
  const double d_radial = std::hypot(m.x(), m.y()) - cylinder.radius_m;
  const double d_axial = std::abs(m.z()) - 0.5 * cylinder.height_m;
  const double outside = hypot_nonneg(std::max(d_radial, 0.0), std::max(d_axial, 0.0));
  const double inside = std::min(std::max(d_radial, d_axial), 0.0);
  return outside + inside;
}

double signed_distance(const Sphere& sphere, const Vec3& p_W) {
  return (p_W - sphere.center_W).norm() - sphere.radius_m;
}

double signed_distance(const Obstacle& obstacle, const Vec3& p_W) {
  return std::visit([&](const auto& o) { return signed_distance(o, p_W); }, obstacle);
}

std::optional<double> raycast(const Box& box, const Vec3& origin_W, const Vec3& dir_W,
                              double max_range_m) {
  const Vec3 lo_W = box.center_W - 0.5 * box.size_m;
  const Vec3 hi_W = box.center_W + 0.5 * box.size_m;
  Interval inside;
  for (int i = 0; i < 3; ++i) {
    inside.intersect(slab(origin_W[i], dir_W[i], lo_W[i], hi_W[i]));
    if (inside.empty()) return std::nullopt;
  }
  return first_hit(inside, max_range_m);
}

std::optional<double> raycast(const Cylinder& cylinder, const Vec3& origin_W, const Vec3& dir_W,
                              double max_range_m) {
  const Vec3 m = origin_W - cylinder.center_W;
  // Radial: |m_xy + t d_xy|^2 <= r^2  <=>  a t^2 + 2 b t + c <= 0.
  const double a = dir_W.x() * dir_W.x() + dir_W.y() * dir_W.y();
  const double b = m.x() * dir_W.x() + m.y() * dir_W.y();
  const double c = m.x() * m.x() + m.y() * m.y() - cylinder.radius_m * cylinder.radius_m;
  // From outside the (infinite) cylinder, a ray not moving towards its axis (b >= 0) has both
  // roots at t < 0 or none: no hit. Skips the square root and divisions for about half the
  // rays of a scan; the result is the same as below.
  if (c > 0.0 && b >= 0.0) return std::nullopt;
  Interval inside = quadratic_inside(a, b, c);
  if (inside.empty()) return std::nullopt;
  const double half_h = 0.5 * cylinder.height_m;
  inside.intersect(slab(m.z(), dir_W.z(), -half_h, half_h));
  return first_hit(inside, max_range_m);
}

std::optional<double> raycast(const Sphere& sphere, const Vec3& origin_W, const Vec3& dir_W,
                              double max_range_m) {
  const Vec3 m = origin_W - sphere.center_W;
  // |m + t d|^2 <= r^2  <=>  a t^2 + 2 b t + c <= 0.
  const double r2 = sphere.radius_m * sphere.radius_m;
  const Interval inside = quadratic_inside(dir_W.squaredNorm(), m.dot(dir_W), m.squaredNorm() - r2);
  return first_hit(inside, max_range_m);
}

std::optional<double> raycast(const Obstacle& obstacle, const Vec3& origin_W, const Vec3& dir_W,
                              double max_range_m) {
  AWQUAD_ASSERT(max_range_m >= 0.0, "raycast: max_range_m must be >= 0 (and not NaN)");
  return std::visit([&](const auto& o) { return raycast(o, origin_W, dir_W, max_range_m); },
                    obstacle);
}

}  // namespace awquad::world
