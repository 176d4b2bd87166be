#pragma once
/// @file Matrix-vector products of the fixed sizes the control step uses (3x3 and 4x4), written
/// out with the bits of Eigen's own product of the same types.
///
/// Eigen 3.4 (SSE2, baseline x86-64) evaluates a `Mat3 * Vec3` (column-major, as Mat3 is; a
/// transposed operand takes another kernel with other groupings) coefficient-wise: rows 0 and 1
/// as one packet of two doubles, summed over the columns left to right,
/// (a_i0 v0 + a_i1 v1) + a_i2 v2, and row 2 as a scalar reduction split in halves,
/// a_20 v0 + (a_21 v1 + a_22 v2). A `Mat4 * Vec4` is two packets (rows 0-1 and 2-3), each summed
/// over the columns left to right. The functions below do the same operations in the same
/// order (multiplication and addition are commutative in IEEE arithmetic, so only the grouping
/// matters), so they return exactly Eigen's result; written out they inline into the caller
/// and no product kernel or temporary matrix is called or stored. A zero or one of a constant
/// matrix is multiplied like any other entry (0 * v is -0, +0 or NaN, not nothing).
/// Tests: SmallProducts.* compare them with Eigen bit for bit on seeded random inputs.
#include <Eigen/Core>

namespace awquad {

/// Two doubles in one SSE2 register (GCC's and clang's vector extension; SSE2 is part of
/// baseline x86-64): each lane's operation is the scalar one, rounded alike. The one
/// definition for the two-rows-at-a-time kernels (here, the mixer, the companion filter, the
/// observers).
typedef double Double2 __attribute__((vector_size(16)));

/// A v for a 3x3 A: the bits of Eigen's `A * v` (Mat3, Vec3).
inline Eigen::Vector3d mat3_times(const Eigen::Matrix3d& A, const Eigen::Vector3d& v) {
  return {A(0, 0) * v[0] + A(0, 1) * v[1] + A(0, 2) * v[2],
          A(1, 0) * v[0] + A(1, 1) * v[1] + A(1, 2) * v[2],
          A(2, 0) * v[0] + (A(2, 1) * v[1] + A(2, 2) * v[2])};
}

/// A v for a 4x4 A: the bits of Eigen's `A * v` (Mat4, Vec4), two rows per vector of two
/// doubles (GCC's and clang's vector extension; each lane does its row's operations in order).
inline Eigen::Vector4d mat4_times(const Eigen::Matrix4d& A, const Eigen::Vector4d& v) {
  const double* a = A.data();  // column-major: column j at a + 4 j
  Double2 lo, hi, c;
  __builtin_memcpy(&lo, a, sizeof lo);
  __builtin_memcpy(&hi, a + 2, sizeof hi);
  lo *= v[0];
  hi *= v[0];
#pragma GCC unroll 3
  for (int j = 1; j < 4; ++j) {
    __builtin_memcpy(&c, a + 4 * j, sizeof c);
    lo += c * v[j];
    __builtin_memcpy(&c, a + 4 * j + 2, sizeof c);
    hi += c * v[j];
  }
  return {lo[0], lo[1], hi[0], hi[1]};
}

}  // namespace awquad
