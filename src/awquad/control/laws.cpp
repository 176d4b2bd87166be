#include "awquad/control/laws.hpp"

#include "awquad/math/small_products.hpp"

// The products of (52) are written out with Eigen's bits (mat3_times) on the inline Euler-rate
// maps: no product kernel call, no matrix stored (test
// DesiredAttitude.Eq52WrittenOutEqualsTheEigenProductsBitForBit).

namespace awquad::control {

Vec3 desired_angular_velocity_eq52(const Vec3& Phi, const EulerTrig& trig, const Vec3& Phi_d,
                                   const Vec3& Phi_d_dot, const Vec3& K_Phi) {
  const Vec3 e_Phi = Phi - Phi_d;
  return mat3_times(euler_rate_map_Q(trig), Phi_d_dot - K_Phi.cwiseProduct(e_Phi));
}

Vec3 desired_angular_velocity_eq52(const Vec3& Phi, const Vec3& Phi_d, const Vec3& Phi_d_dot,
                                   const Vec3& K_Phi) {
  return desired_angular_velocity_eq52(Phi, EulerTrig(Phi), Phi_d, Phi_d_dot, K_Phi);
}

Vec3 desired_angular_acceleration_eq52(const Vec3& Phi, const EulerTrig& trig,
                                       const Vec3& Phi_dot, const Vec3& Phi_d,
                                       const Vec3& Phi_d_dot, const Vec3& Phi_d_ddot,
                                       const Vec3& K_Phi) {
  const Vec3 e_Phi = Phi - Phi_d;
  const Vec3 e_Phi_dot = Phi_dot - Phi_d_dot;
  return mat3_times(euler_rate_map_Q_dot(trig, Phi_dot),
                    Phi_d_dot - K_Phi.cwiseProduct(e_Phi)) +
         mat3_times(euler_rate_map_Q(trig), Phi_d_ddot - K_Phi.cwiseProduct(e_Phi_dot));
}

Vec3 desired_angular_acceleration_eq52(const Vec3& Phi, const Vec3& Phi_dot, const Vec3& Phi_d,
                                       const Vec3& Phi_d_dot, const Vec3& Phi_d_ddot,
                                       const Vec3& K_Phi) {
  return desired_angular_acceleration_eq52(Phi, EulerTrig(Phi), Phi_dot, Phi_d, Phi_d_dot,
                                           Phi_d_ddot, K_Phi);
}

AttitudeLawTerms attitude_law_eq9(const Vec3& I, const Vec3& omega_B, const Vec3& omega_d,
                                  const Vec3& omega_d_dot, const Vec3& K_omega) {
  // Omega of eq. (5): ((I2-I3) w2 w3, (I3-I1) w1 w3, (I1-I2) w1 w2)
  const Vec3 Omega((I.y() - I.z()) * omega_B.y() * omega_B.z(),
                   (I.z() - I.x()) * omega_B.x() * omega_B.z(),
                   (I.x() - I.y()) * omega_B.x() * omega_B.y());
  const Vec3 e_omega = omega_B - omega_d;
  return {-Omega + I.cwiseProduct(omega_d_dot), -K_omega.cwiseProduct(e_omega)};
}

}  // namespace awquad::control
