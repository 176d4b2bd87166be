// Batched ray tests (ray_batch.hpp). Each kernel evaluates, for every ray, every branch of the
// scalar test in obstacle.cpp with the same operations in the same order, and selects the
// branch the scalar code would take; nothing is reassociated and there is no FMA (baseline
// x86-64), so the selected value has the scalar bits. The file is compiled with
// -fno-math-errno (sqrt of a negative discriminant in an unselected branch needs no errno,
// and lets sqrt vectorise); that flag changes no value.
#include "awquad/world/ray_batch.hpp"

#include <cmath>
#include <limits>
#include <variant>

namespace awquad::world {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// std::max / std::min exactly (the scalar code uses them): the first argument on ties.
inline double max_of(double a, double b) { return (a < b) ? b : a; }
inline double min_of(double a, double b) { return (b < a) ? b : a; }

/// Relative padding of the bounds: far above the rounding of any distance computed here.
constexpr double kPadRel = 1e-9;

template <class... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};
template <class... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;

void set_bounds(FlatObstacle& f, const Vec3& half_extent_m) {
  const double pad =
      kPadRel * (1.0 + f.center_W.cwiseAbs().maxCoeff() + half_extent_m.maxCoeff());
  f.bound_lo_W = f.center_W - half_extent_m - Vec3::Constant(pad);
  f.bound_hi_W = f.center_W + half_extent_m + Vec3::Constant(pad);
  f.bound_radius_m = half_extent_m.norm() * (1.0 + kPadRel) + pad;
}

/// The interval of slab(o, d, lo, hi) in obstacle.cpp, without branches.
inline void slab(double o, double d, double lo, double hi, double& t_lo, double& t_hi) {
  const double t0 = (lo - o) / d;
  const double t1 = (hi - o) / d;
  const bool swap = t0 > t1;
  const bool in = !(o < lo || o > hi);
  t_lo = d == 0.0 ? (in ? -kInf : kInf) : (swap ? t1 : t0);
  t_hi = d == 0.0 ? (in ? kInf : -kInf) : (swap ? t0 : t1);
}

/// The interval of quadratic_inside(a, b, c) in obstacle.cpp, without branches.
inline void quadratic_inside(double a, double b, double c, double& t_lo, double& t_hi) {
  const double disc = b * b - a * c;
  const double q = -(b + std::copysign(std::sqrt(disc), b));
  const double t0 = q / a;
  const double t1 = c / q;
  const bool swap = t0 > t1;
  double lo = swap ? t1 : t0;
  double hi = swap ? t0 : t1;
  lo = q == 0.0 ? 0.0 : lo;
  hi = q == 0.0 ? 0.0 : hi;
  lo = disc < 0.0 ? kInf : lo;
  hi = disc < 0.0 ? -kInf : hi;
  lo = a == 0.0 ? (c <= 0.0 ? -kInf : kInf) : lo;
  hi = a == 0.0 ? (c <= 0.0 ? kInf : -kInf) : hi;
  t_lo = lo;
  t_hi = hi;
}

/// first_hit(inside, max_range) in obstacle.cpp, +infinity for std::nullopt.
inline double first_hit(double t_in, double t_out, double max_range_m) {
  const double s = max_of(t_in, 0.0);
  const bool none = !(t_in <= t_out) || t_out < 0.0 || s > max_range_m;
  return none ? kInf : s;
}

void cast_box(const FlatObstacle& b, const Vec3& o, const RaySoA& r, std::size_t begin,
              std::size_t end, double max_range_m) {
  const double ox = o.x(), oy = o.y(), oz = o.z();
  const double lx = b.lo_W.x(), ly = b.lo_W.y(), lz = b.lo_W.z();
  const double hx = b.hi_W.x(), hy = b.hi_W.y(), hz = b.hi_W.z();
  const double* dx = r.dir_x;
  const double* dy = r.dir_y;
  const double* dz = r.dir_z;
  double* best = r.best_m;
  for (std::size_t i = begin; i < end; ++i) {
    double lo, hi;
    double t_in = -kInf, t_out = kInf;
    slab(ox, dx[i], lx, hx, lo, hi);
    t_in = max_of(t_in, lo);
    t_out = min_of(t_out, hi);
    slab(oy, dy[i], ly, hy, lo, hi);
    t_in = max_of(t_in, lo);
    t_out = min_of(t_out, hi);
    slab(oz, dz[i], lz, hz, lo, hi);
    t_in = max_of(t_in, lo);
    t_out = min_of(t_out, hi);
    const double s = first_hit(t_in, t_out, max_range_m);
    best[i] = s < best[i] ? s : best[i];
  }
}

void cast_cylinder(const FlatObstacle& cyl, const Vec3& o, const RaySoA& r, std::size_t begin,
                   std::size_t end, double max_range_m) {
  const Vec3 m = o - cyl.center_W;
  const double mx = m.x(), my = m.y(), mz = m.z();
  const double c = m.x() * m.x() + m.y() * m.y() - cyl.radius_sq_m2;
  const double zlo = -cyl.half_height_m, zhi = cyl.half_height_m;
  const double* dx = r.dir_x;
  const double* dy = r.dir_y;
  const double* dz = r.dir_z;
  double* best = r.best_m;
  for (std::size_t i = begin; i < end; ++i) {
    const double a = dx[i] * dx[i] + dy[i] * dy[i];
    const double b = mx * dx[i] + my * dy[i];
    double t_in, t_out, lo, hi;
    quadratic_inside(a, b, c, t_in, t_out);
    slab(mz, dz[i], zlo, zhi, lo, hi);
    t_in = max_of(t_in, lo);
    t_out = min_of(t_out, hi);
    double s = first_hit(t_in, t_out, max_range_m);
    // The scalar test returns early here (outside, moving away from the axis): no hit.
    s = (c > 0.0 && b >= 0.0) ? kInf : s;
    best[i] = s < best[i] ? s : best[i];
  }
}

void cast_sphere(const FlatObstacle& sph, const Vec3& o, const RaySoA& r, std::size_t begin,
                 std::size_t end, double max_range_m) {
  const Vec3 m = o - sph.center_W;
  const double mx = m.x(), my = m.y(), mz = m.z();
  const double c = m.squaredNorm() - sph.radius_sq_m2;
  const double* dx = r.dir_x;
  const double* dy = r.dir_y;
  const double* dz = r.dir_z;
  double* best = r.best_m;
  for (std::size_t i = begin; i < end; ++i) {
    // Eigen's squaredNorm() and dot() of a Vec3 sum left to right.
    const double a = dx[i] * dx[i] + dy[i] * dy[i] + dz[i] * dz[i];
    const double b = mx * dx[i] + my * dy[i] + mz * dz[i];
    double t_in, t_out;
    quadratic_inside(a, b, c, t_in, t_out);
    const double s = first_hit(t_in, t_out, max_range_m);
    best[i] = s < best[i] ? s : best[i];
  }
}

}  // namespace

FlatObstacle flatten(const Obstacle& obstacle) {
  FlatObstacle f;
  std::visit(Overloaded{
                 [&](const Box& b) {
                   f.kind = FlatObstacle::Kind::Box;
                   f.center_W = b.center_W;
                   f.lo_W = b.center_W - 0.5 * b.size_m;
                   f.hi_W = b.center_W + 0.5 * b.size_m;
                   set_bounds(f, 0.5 * b.size_m);
                 },
                 [&](const Cylinder& c) {
                   f.kind = FlatObstacle::Kind::Cylinder;
                   f.center_W = c.center_W;
                   f.radius_sq_m2 = c.radius_m * c.radius_m;
                   f.half_height_m = 0.5 * c.height_m;
                   set_bounds(f, Vec3(c.radius_m, c.radius_m, 0.5 * c.height_m));
                 },
                 [&](const Sphere& s) {
                   f.kind = FlatObstacle::Kind::Sphere;
                   f.center_W = s.center_W;
                   f.radius_sq_m2 = s.radius_m * s.radius_m;
                   set_bounds(f, Vec3::Constant(s.radius_m));
                   f.bound_radius_m = s.radius_m * (1.0 + kPadRel) +
                                      kPadRel * (1.0 + s.center_W.cwiseAbs().maxCoeff());
                 },
             },
             obstacle);
  return f;
}

void rotate_rays(const Mat3& R_WB, const double* __restrict bx, const double* __restrict by,
                 const double* __restrict bz, std::size_t n, double* __restrict dir_x,
                 double* __restrict dir_y, double* __restrict dir_z, double* __restrict best_m) {
  const double r00 = R_WB(0, 0), r01 = R_WB(0, 1), r02 = R_WB(0, 2);
  const double r10 = R_WB(1, 0), r11 = R_WB(1, 1), r12 = R_WB(1, 2);
  const double r20 = R_WB(2, 0), r21 = R_WB(2, 1), r22 = R_WB(2, 2);
  for (std::size_t j = 0; j < n; ++j) {
    dir_x[j] = r00 * bx[j] + r01 * by[j] + r02 * bz[j];
    dir_y[j] = r10 * bx[j] + r11 * by[j] + r12 * bz[j];
    dir_z[j] = r20 * bx[j] + (r21 * by[j] + r22 * bz[j]);
    best_m[j] = kInf;
  }
}

void cast_rays(const FlatObstacle& obstacle, const Vec3& origin_W, const RaySoA& rays,
               std::size_t begin, std::size_t end, double max_range_m) {
  switch (obstacle.kind) {
    case FlatObstacle::Kind::Box: cast_box(obstacle, origin_W, rays, begin, end, max_range_m); break;
    case FlatObstacle::Kind::Cylinder:
      cast_cylinder(obstacle, origin_W, rays, begin, end, max_range_m);
      break;
    case FlatObstacle::Kind::Sphere:
      cast_sphere(obstacle, origin_W, rays, begin, end, max_range_m);
      break;
  }
}

}  // namespace awquad::world
