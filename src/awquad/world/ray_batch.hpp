#pragma once
/// @file Obstacles in a flat form for batched queries, and the batched ray test: one primitive
/// against a range of rays held as a structure of arrays (directions in W, one array per
/// coordinate), in a loop without branches that the compiler vectorises (baseline x86-64
/// SSE2: two rays per instruction; no FMA, so every ray gets the bits of the scalar test).
///
/// Used by RangeSensor::scan through World (world.hpp). World frame W is z-down, metres.
#include <cstddef>
#include <cstdint>

#include "awquad/math/rotation.hpp"
#include "awquad/world/obstacle.hpp"

namespace awquad::world {

/// One primitive with the terms raycast() derives from it precomputed by the same operations,
/// plus conservative bounds (an axis-aligned box and a ball, both padded outwards).
struct FlatObstacle {
  enum class Kind : std::uint8_t { Box, Cylinder, Sphere };
  Kind kind = Kind::Sphere;
  Vec3 center_W = Vec3::Zero();  ///< centre of the primitive in W [m]
  Vec3 lo_W = Vec3::Zero();      ///< box: center - 0.5 size, as raycast(Box) computes it [m]
  Vec3 hi_W = Vec3::Zero();      ///< box: center + 0.5 size [m]
  double radius_sq_m2 = 0.0;     ///< cylinder, sphere: radius * radius [m^2]
  double half_height_m = 0.0;    ///< cylinder: 0.5 * height [m]
  Vec3 bound_lo_W = Vec3::Zero();  ///< padded axis-aligned bounding box, lower corner [m]
  Vec3 bound_hi_W = Vec3::Zero();  ///< padded axis-aligned bounding box, upper corner [m]
  double bound_radius_m = 0.0;     ///< padded radius of a ball about center_W holding it [m]
};

/// The flat form of a (validated) obstacle.
FlatObstacle flatten(const Obstacle& obstacle);

/// Rays from one origin as a structure of arrays: unit directions in W and, per ray, the
/// nearest range found so far (+infinity: none yet).
struct RaySoA {
  const double* dir_x = nullptr;
  const double* dir_y = nullptr;
  const double* dir_z = nullptr;
  double* best_m = nullptr;
};

/// dir_W = R_WB * dir_B for n rays (one array per coordinate), with the bits of Eigen's
/// product of a Mat3 and a Vec3 (rows x and y summed left to right, row z right to left), and
/// best_m[i] = +infinity. The arrays must not overlap.
void rotate_rays(const Mat3& R_WB, const double* bx, const double* by, const double* bz,
                 std::size_t n, double* dir_x, double* dir_y, double* dir_z, double* best_m);

/// For every ray i in [begin, end): with s the result of raycast(obstacle, origin_W, dir_i,
/// max_range_m) (obstacle.hpp; +infinity for std::nullopt), best_m[i] = s if s < best_m[i].
/// Bit-identical to that scalar test for every ray. Applied to the obstacles of a world in
/// increasing index order it gives World::raycast's nearest hit, ties included (the first
/// obstacle hit at the nearest range is kept).
void cast_rays(const FlatObstacle& obstacle, const Vec3& origin_W, const RaySoA& rays,
               std::size_t begin, std::size_t end, double max_range_m);

}  // namespace awquad::world
