#pragma once
/// @file The paper's control laws, one function per equation. (52) and (9) with the
/// trigonometry given are inline: the controller's step keeps their vectors in registers.
#include "awquad/math/jet.hpp"
#include "awquad/math/rotation.hpp"
#include "awquad/math/small_products.hpp"

namespace awquad::control {

/// Desired roll and pitch of eq. (51) [rad].
template <class S>
struct RollPitch {
  S phi_d;
  S theta_d;
};

/// eq. (51): desired roll/pitch from the desired accelerations
///   alpha_x = u_d_dot - K_u e_u, alpha_y = v_d_dot - K_v e_v, alpha_z = w_d_dot - K_w e_w
/// [m/s^2] and the yaw psi [rad] (the measured yaw, as in [14]'s implementation), given by its
/// cosine and sine c_psi, s_psi.
/// theta_d = atan[(alpha_x c_psi + alpha_y s_psi) / (alpha_z - g)],
/// phi_d   = atan[(alpha_x s_psi - alpha_y c_psi) c_theta_d / (alpha_z - g)];
/// the c_theta in phi_d is that of theta_d: the exact inversion of eq. (3) (docs/paper_notes.md §4; [14]).
/// Templated so that Jet2 arguments give the exact first and second time derivatives.
template <class S>
RollPitch<S> desired_roll_pitch_eq51(const S& alpha_x, const S& alpha_y, const S& alpha_z,
                                     const S& c_psi, const S& s_psi, double g) {
  // The three libm calls first, on the values alone (the values of the jets below, computed
  // by the same operations): each call clobbers every SSE register, and with the jets'
  // derivatives not yet formed nothing is live across them. The jets then reuse the results.
  const double den_v = value_of(alpha_z) - g;
  const double theta_v = std::atan(
      (value_of(alpha_x) * value_of(c_psi) + value_of(alpha_y) * value_of(s_psi)) / den_v);
  const double s_theta = std::sin(theta_v), c_theta = std::cos(theta_v);
  const double phi_v = std::atan(
      (value_of(alpha_x) * value_of(s_psi) - value_of(alpha_y) * value_of(c_psi)) * c_theta / den_v);
  const S den = alpha_z - S(g);
  const S theta_d = atan_given((alpha_x * c_psi + alpha_y * s_psi) / den, theta_v);
  const S phi_d = atan_given(
      (alpha_x * s_psi - alpha_y * c_psi) * cos_given(theta_d, s_theta, c_theta) / den, phi_v);
  return {phi_d, theta_d};
}
/// The same from the yaw psi itself: c_psi = cos(psi), s_psi = sin(psi).
template <class S>
RollPitch<S> desired_roll_pitch_eq51(const S& alpha_x, const S& alpha_y, const S& alpha_z,
                                     const S& psi, double g) {
  using std::cos, std::sin;
  return desired_roll_pitch_eq51(alpha_x, alpha_y, alpha_z, S(cos(psi)), S(sin(psi)), g);
}

/// eq. (52): omega_d = Q(Phi) (Phi_d_dot - K_Phi e_Phi), e_Phi = Phi - Phi_d  [rad/s].
Vec3 desired_angular_velocity_eq52(const Vec3& Phi, const Vec3& Phi_d, const Vec3& Phi_d_dot,
                                   const Vec3& K_Phi);
/// The same with the trigonometry of Phi precomputed (EulerTrig(Phi), or
/// EulerTrig::of_rotation(R, Phi) for Phi = euler_from_rotation(R)).
inline Vec3 desired_angular_velocity_eq52(const Vec3& Phi, const EulerTrig& trig, const Vec3& Phi_d,
                                          const Vec3& Phi_d_dot, const Vec3& K_Phi) {
  const Vec3 e_Phi = Phi - Phi_d;
  return mat3_times(euler_rate_map_Q(trig), Phi_d_dot - K_Phi.cwiseProduct(e_Phi));
}

/// True time derivative of eq. (52) [rad/s^2]:
///   Q_dot(Phi, Phi_dot)(Phi_d_dot - K_Phi e_Phi) + Q(Phi)(Phi_d_ddot - K_Phi(Phi_dot - Phi_d_dot)).
Vec3 desired_angular_acceleration_eq52(const Vec3& Phi, const Vec3& Phi_dot, const Vec3& Phi_d,
                                       const Vec3& Phi_d_dot, const Vec3& Phi_d_ddot,
                                       const Vec3& K_Phi);
/// The same with the trigonometry of Phi precomputed (EulerTrig(Phi), or
/// EulerTrig::of_rotation(R, Phi) for Phi = euler_from_rotation(R)).
inline Vec3 desired_angular_acceleration_eq52(const Vec3& Phi, const EulerTrig& trig,
                                              const Vec3& Phi_dot, const Vec3& Phi_d,
                                              const Vec3& Phi_d_dot, const Vec3& Phi_d_ddot,
                                              const Vec3& K_Phi) {
  const Vec3 e_Phi = Phi - Phi_d;
  const Vec3 e_Phi_dot = Phi_dot - Phi_d_dot;
  return mat3_times(euler_rate_map_Q_dot(trig, Phi_dot), Phi_d_dot - K_Phi.cwiseProduct(e_Phi)) +
         mat3_times(euler_rate_map_Q(trig), Phi_d_ddot - K_Phi.cwiseProduct(e_Phi_dot));
}

/// Nominal part of the attitude law (9): tau_beta + tau_C = -Omega + I omega_d_dot - K_omega e_omega
/// [N m], with Omega_i of eq. (5). The AWC term tau_A is added by the loop solver (awc.hpp).
struct AttitudeLawTerms {
  Vec3 tau_beta;  ///< -Omega + I omega_d_dot
  Vec3 tau_C;     ///< -K_omega e_omega
};
inline AttitudeLawTerms attitude_law_eq9(const Vec3& I, const Vec3& omega_B, const Vec3& omega_d,
                                         const Vec3& omega_d_dot, const Vec3& K_omega) {
  // Omega of eq. (5): ((I2-I3) w2 w3, (I3-I1) w1 w3, (I1-I2) w1 w2)
  const Vec3 Omega((I.y() - I.z()) * omega_B.y() * omega_B.z(),
                   (I.z() - I.x()) * omega_B.x() * omega_B.z(),
                   (I.x() - I.y()) * omega_B.x() * omega_B.y());
  const Vec3 e_omega = omega_B - omega_d;
  return {-Omega + I.cwiseProduct(omega_d_dot), -K_omega.cwiseProduct(e_omega)};
}

/// Nominal part of the thrust law (27): T_beta + T_C [N] with
///   T_beta = m (g - w_d_dot)/(c_phi c_theta), T_C = m K_w e_w/(c_phi c_theta), e_w = w - w_d.
/// Templated: with Jet2 arguments it gives T_dot exactly (used for the model jerk, as [14]).
template <class S>
struct ThrustLawTerms {
  S T_beta;
  S T_C;
};
template <class S>
ThrustLawTerms<S> thrust_law_eq27(double mass_kg, double g, const S& w_d_dot, const S& e_w,
                                  const S& c_phi_c_theta, double K_w) {
  return {S(mass_kg) * (S(g) - w_d_dot) / c_phi_c_theta,
          S(mass_kg * K_w) * e_w / c_phi_c_theta};
}

}  // namespace awquad::control
