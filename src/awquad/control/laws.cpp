#include "awquad/control/laws.hpp"

#include "awquad/math/small_products.hpp"

// The products of (52) are written out with Eigen's bits (mat3_times) on the inline Euler-rate
// maps: no product kernel call, no matrix stored (test
// DesiredAttitude.Eq52WrittenOutEqualsTheEigenProductsBitForBit).

namespace awquad::control {

Vec3 desired_angular_velocity_eq52(const Vec3& Phi, const Vec3& Phi_d, const Vec3& Phi_d_dot,
                                   const Vec3& K_Phi) {
  return desired_angular_velocity_eq52(Phi, EulerTrig(Phi), Phi_d, Phi_d_dot, K_Phi);
}

Vec3 desired_angular_acceleration_eq52(const Vec3& Phi, const Vec3& Phi_dot, const Vec3& Phi_d,
                                       const Vec3& Phi_d_dot, const Vec3& Phi_d_ddot,
                                       const Vec3& K_Phi) {
  return desired_angular_acceleration_eq52(Phi, EulerTrig(Phi), Phi_dot, Phi_d, Phi_d_dot,
                                           Phi_d_ddot, K_Phi);
}

}  // namespace awquad::control
