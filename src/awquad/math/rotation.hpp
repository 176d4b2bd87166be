#pragma once
/// @file Rotations and Euler-angle kinematics (paper_notes §1, paper eqs. (6)-(8), (49)).
///
/// World frame W is z-down (NED-like); body frame B is x forward, y right, z down.
/// Euler angles Phi = (phi, theta, psi) in Z-Y-X order: R_WB = Rz(psi) Ry(theta) Rx(phi)
/// maps body-frame vectors into the world frame. The paper's orientation matrix O of
/// eq. (49) equals R_WB^T.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <numbers>

namespace awquad {

using Vec3 = Eigen::Vector3d;
using Vec4 = Eigen::Vector4d;
using Mat3 = Eigen::Matrix3d;
using Mat4 = Eigen::Matrix4d;
using Quat = Eigen::Quaterniond;

/// Largest number of rotors of a vehicle: 8, the octorotor, the largest of the usual multirotor
/// frames (quad, hexa, octo; coaxial X8). Rotor vectors have this fixed capacity so that a step
/// record holds any vehicle's rotors without allocating, and a quadrotor's step touches only the
/// first four entries.
inline constexpr int kMaxRotors = 8;
/// A rotor vector (squared speeds [rad^2/s^2], speeds [rad/s], ...): entries 0..N-1 are the N
/// rotors', entries N..kMaxRotors-1 are zero.
using RotorVec = Eigen::Matrix<double, kMaxRotors, 1>;
/// The mixer M of eq. (55) for N rotors, 4 x kMaxRotors: columns N.. are zero.
using MixMat = Eigen::Matrix<double, 4, kMaxRotors>;
/// A right inverse of M (N x 4), kMaxRotors x 4: rows N.. are zero.
using MixInvMat = Eigen::Matrix<double, kMaxRotors, 4>;

/// R_WB from Euler angles [rad], Z-Y-X order.
Mat3 rotation_from_euler(const Vec3& Phi);
/// Unit quaternion q_WB from Euler angles [rad].
Quat quaternion_from_euler(const Vec3& Phi);
/// Euler angles (phi, theta, psi) [rad] of R_WB; phi, psi in (-pi, pi], theta in [-pi/2, pi/2].
Vec3 euler_from_rotation(const Mat3& R_WB);

/// O of eq. (49): the inertial-to-body rotation, equal to R_WB^T.
Mat3 orientation_matrix_eq49(const Vec3& Phi);

/// Sines and cosines of the Euler angles, and tan(theta), computed once. Q, Q^-1 and Q_dot of
/// one attitude share them: the controller evaluates them six times per step, and passing an
/// EulerTrig gives exactly the same matrices as passing Phi (same operations on the same
/// values) without the repeated trigonometry.
///
/// Two ways to build one: from the angles alone (libm's sin, cos and tan of Phi), or with the
/// rotation matrix they came from (of_rotation: sin(theta) and psi's sine and cosine read off
/// R_WB, more accurate; docs/performance.md, "Trigonometry from R_WB").
struct EulerTrig {
  EulerTrig() = default;  ///< level attitude: every angle zero
  explicit EulerTrig(const Vec3& Phi);
  /// Of Phi = euler_from_rotation(R_WB) (the caller passes both): phi's sine and cosine, theta's
  /// cosine and tangent from libm as EulerTrig(Phi); sin(theta) = -R(2,0) (clamped as
  /// euler_from_rotation does: exact); (cos, sin)(psi) = (R(0,0), R(1,0)) / sqrt(R(1,0)^2 +
  /// R(0,0)^2). At the gimbal lock (theta = +-pi/2, outside Assumption 1) R does not define psi
  /// and psi's are those of Phi.z().
  static EulerTrig of_rotation(const Mat3& R_WB, const Vec3& Phi);
  double cos_phi = 1.0, sin_phi = 0.0;      ///< of Phi.x() = phi
  double cos_theta = 1.0, sin_theta = 0.0;  ///< of Phi.y() = theta
  double tan_theta = 0.0;                   ///< tan(theta); unbounded at theta = +-pi/2 (Assumption 1)
  double cos_psi = 1.0, sin_psi = 0.0;      ///< of Phi.z() = psi
};

/// Q(Phi) of eq. (7): omega_B = Q Phi_dot (eq. 6). The EulerTrig forms are defined here,
/// inline, so that the controller's products with them (math/small_products.hpp) keep the
/// matrices in registers; the Phi forms build the EulerTrig.
Mat3 euler_rate_map_Q(const Vec3& Phi);
inline Mat3 euler_rate_map_Q(const EulerTrig& e) {
  const double cf = e.cos_phi, sf = e.sin_phi, ct = e.cos_theta, st = e.sin_theta;
  Mat3 Q;
  Q(0, 0) = 1.0; Q(0, 1) = 0.0; Q(0, 2) = -st;
  Q(1, 0) = 0.0; Q(1, 1) = cf;  Q(1, 2) = sf * ct;
  Q(2, 0) = 0.0; Q(2, 1) = -sf; Q(2, 2) = cf * ct;
  return Q;
}
/// Q(Phi)^{-1} in closed form, eq. (8). Singular at theta = +-pi/2 (Assumption 1).
Mat3 euler_rate_map_Q_inv(const Vec3& Phi);
inline Mat3 euler_rate_map_Q_inv(const EulerTrig& e) {
  const double cf = e.cos_phi, sf = e.sin_phi, ct = e.cos_theta, tt = e.tan_theta;
  Mat3 Qi;
  Qi(0, 0) = 1.0; Qi(0, 1) = sf * tt; Qi(0, 2) = cf * tt;
  Qi(1, 0) = 0.0; Qi(1, 1) = cf;      Qi(1, 2) = -sf;
  Qi(2, 0) = 0.0; Qi(2, 1) = sf / ct; Qi(2, 2) = cf / ct;
  return Qi;
}
/// dQ/dt given Phi and Phi_dot [rad/s] (needed for the true derivative of omega_d, eq. 52).
Mat3 euler_rate_map_Q_dot(const Vec3& Phi, const Vec3& Phi_dot);
inline Mat3 euler_rate_map_Q_dot(const EulerTrig& e, const Vec3& Phi_dot) {
  const double cf = e.cos_phi, sf = e.sin_phi, ct = e.cos_theta, st = e.sin_theta;
  const double fd = Phi_dot.x(), td = Phi_dot.y();
  Mat3 Qd;
  Qd(0, 0) = 0.0; Qd(0, 1) = 0.0;      Qd(0, 2) = -ct * td;
  Qd(1, 0) = 0.0; Qd(1, 1) = -sf * fd; Qd(1, 2) = cf * fd * ct - sf * st * td;
  Qd(2, 0) = 0.0; Qd(2, 1) = -cf * fd; Qd(2, 2) = -sf * fd * ct - cf * st * td;
  return Qd;
}

/// pi/180: degrees to radians.
inline constexpr double kDegToRad = std::numbers::pi / 180.0;

/// Unit vector in W (z down) at azimuth az_deg (from +x towards +y) and elevation el_deg
/// (positive upwards, i.e. towards -z) [deg]: the direction of the wind and gust models.
Vec3 direction_from_azimuth_elevation_deg(double az_deg, double el_deg);

/// Skew-symmetric cross-product matrix [v]x.
Mat3 skew(const Vec3& v);

}  // namespace awquad
