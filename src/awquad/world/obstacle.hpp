#pragma once
/// @file Obstacle primitives in the world frame W: definitions, validation, exact signed distance
/// and ray intersection for a single primitive.
///
/// World frame W is z-down (NED-like). All lengths are in metres. Every primitive is solid: the
/// signed distance is negative inside, zero on the surface, positive outside.
#include <optional>
#include <string>
#include <variant>

#include "awquad/math/rotation.hpp"

namespace awquad::world {

/// Axis-aligned box: the set { p_W : |p_W[i] - center_W[i]| <= size_m[i] / 2 for i = x, y, z }.
struct Box {
  Vec3 center_W = Vec3::Zero();  ///< centre of the box in W [m]
  Vec3 size_m = Vec3::Ones();    ///< full edge lengths along W x, y, z [m], each > 0
};

/// Finite solid cylinder with its axis along W z: the set
/// { p_W : (p_W.x - c.x)^2 + (p_W.y - c.y)^2 <= radius^2 and |p_W.z - c.z| <= height / 2 }.
struct Cylinder {
  Vec3 center_W = Vec3::Zero();  ///< centre of the axis at mid-height, in W [m]
  double radius_m = 1.0;         ///< radius [m], > 0
  double height_m = 1.0;         ///< full height along W z [m], > 0
};

/// Solid ball: the set { p_W : |p_W - center_W| <= radius_m }.
struct Sphere {
  Vec3 center_W = Vec3::Zero();  ///< centre in W [m]
  double radius_m = 1.0;         ///< radius [m], > 0
};

using Obstacle = std::variant<Box, Cylinder, Sphere>;

/// The largest |coordinate| of a point of a scenario (obstacle centres, mission start and goal)
/// and the largest size, radius and height of an obstacle [m]. Far beyond any flight, and small
/// enough that distances and their squares stay finite (1e300 made clearances inf).
inline constexpr double kMaxCoordinate_m = 1e6;

/// Throws awquad::InputError unless every coordinate is in [-kMaxCoordinate_m, kMaxCoordinate_m]
/// and every size, radius and height in (0, kMaxCoordinate_m]. Field names are prefixed with
/// field_prefix, e.g. "obstacles[2].radius", "obstacles[0].size[1]", "obstacles[1].center[2]".
void validate(const Obstacle& obstacle, const std::string& field_prefix);

/// "box", "cylinder" or "sphere".
const char* type_name(const Obstacle& obstacle);

/// Short human-readable description, e.g. "cylinder at (2, 0.8, 2) r=0.4 h=4",
/// "box at (0, 0, -1) size (1, 2, 2)", "sphere at (3, 0, 0) r=1".
std::string describe(const Obstacle& obstacle);

/// Exact Euclidean signed distance [m] from p_W to the primitive's surface (negative inside).
double signed_distance(const Box& box, const Vec3& p_W);
double signed_distance(const Cylinder& cylinder, const Vec3& p_W);
double signed_distance(const Sphere& sphere, const Vec3& p_W);
double signed_distance(const Obstacle& obstacle, const Vec3& p_W);

/// Smallest s in [0, max_range_m] with origin_W + s * dir_W in the solid primitive [m], or
/// std::nullopt if there is none. A ray starting inside or on the surface returns 0.
/// dir_W must be a unit vector in W; max_range_m >= 0 (may be +infinity).
std::optional<double> raycast(const Box& box, const Vec3& origin_W, const Vec3& dir_W,
                              double max_range_m);
std::optional<double> raycast(const Cylinder& cylinder, const Vec3& origin_W, const Vec3& dir_W,
                              double max_range_m);
std::optional<double> raycast(const Sphere& sphere, const Vec3& origin_W, const Vec3& dir_W,
                              double max_range_m);
std::optional<double> raycast(const Obstacle& obstacle, const Vec3& origin_W, const Vec3& dir_W,
                              double max_range_m);

}  // namespace awquad::world
