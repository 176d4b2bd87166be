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

/// R_WB from Euler angles [rad], Z-Y-X order.
Mat3 rotation_from_euler(const Vec3& Phi);
/// Unit quaternion q_WB from Euler angles [rad].
Quat quaternion_from_euler(const Vec3& Phi);
/// Euler angles (phi, theta, psi) [rad] of R_WB; phi, psi in (-pi, pi], theta in [-pi/2, pi/2].
Vec3 euler_from_rotation(const Mat3& R_WB);

/// O of eq. (49): the inertial-to-body rotation, equal to R_WB^T.
Mat3 orientation_matrix_eq49(const Vec3& Phi);

/// Sines and cosines of roll and pitch, and tan(theta), computed once. Q, Q^-1 and Q_dot of
/// one attitude share them: the controller evaluates them six times per step, and passing an
/// EulerTrig gives exactly the same matrices as passing Phi (same operations on the same
/// values) without the repeated trigonometry.
struct EulerTrig {
  explicit EulerTrig(const Vec3& Phi);
  double cos_phi, sin_phi;      ///< of Phi.x() = phi
  double cos_theta, sin_theta;  ///< of Phi.y() = theta
  double tan_theta;             ///< tan(theta); unbounded at theta = +-pi/2 (Assumption 1)
};

/// Q(Phi) of eq. (7): omega_B = Q Phi_dot (eq. 6).
Mat3 euler_rate_map_Q(const Vec3& Phi);
Mat3 euler_rate_map_Q(const EulerTrig& trig);
/// Q(Phi)^{-1} in closed form, eq. (8). Singular at theta = +-pi/2 (Assumption 1).
Mat3 euler_rate_map_Q_inv(const Vec3& Phi);
Mat3 euler_rate_map_Q_inv(const EulerTrig& trig);
/// dQ/dt given Phi and Phi_dot (needed for the true derivative of omega_d, eq. 52).
Mat3 euler_rate_map_Q_dot(const Vec3& Phi, const Vec3& Phi_dot);
Mat3 euler_rate_map_Q_dot(const EulerTrig& trig, const Vec3& Phi_dot);

/// pi/180: degrees to radians.
inline constexpr double kDegToRad = std::numbers::pi / 180.0;

/// Unit vector in W (z down) at azimuth az_deg (from +x towards +y) and elevation el_deg
/// (positive upwards, i.e. towards -z) [deg]: the direction of the wind and gust models.
Vec3 direction_from_azimuth_elevation_deg(double az_deg, double el_deg);

/// Skew-symmetric cross-product matrix [v]x.
Mat3 skew(const Vec3& v);

}  // namespace awquad
