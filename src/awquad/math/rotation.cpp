#include "awquad/math/rotation.hpp"

#include <cmath>
#include <numbers>


namespace awquad {

Mat3 rotation_from_euler(const Vec3& Phi) {
  return (Eigen::AngleAxisd(Phi.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(Phi.y(), Vec3::UnitY()) *
          Eigen::AngleAxisd(Phi.x(), Vec3::UnitX()))
      .toRotationMatrix();
}

Quat quaternion_from_euler(const Vec3& Phi) {
  return Quat(Eigen::AngleAxisd(Phi.z(), Vec3::UnitZ()) *
              Eigen::AngleAxisd(Phi.y(), Vec3::UnitY()) *
              Eigen::AngleAxisd(Phi.x(), Vec3::UnitX()))
      .normalized();
}

Vec3 euler_from_rotation(const Mat3& R) {
  // R = Rz Ry Rx: R(2,0) = -s_theta, R(2,1) = s_phi c_theta, R(2,2) = c_phi c_theta,
  // R(1,0) = c_theta s_psi, R(0,0) = c_theta c_psi.
  const double s_theta = std::clamp(-R(2, 0), -1.0, 1.0);
  const double theta = std::asin(s_theta);
  const double phi = std::atan2(R(2, 1), R(2, 2));
  const double psi = std::atan2(R(1, 0), R(0, 0));
  return {phi, theta, psi};
}

Mat3 orientation_matrix_eq49(const Vec3& Phi) {
  const double cf = std::cos(Phi.x()), sf = std::sin(Phi.x());
  const double ct = std::cos(Phi.y()), st = std::sin(Phi.y());
  const double cp = std::cos(Phi.z()), sp = std::sin(Phi.z());
  Mat3 O;
  O << ct * cp, ct * sp, -st,                                //
      sf * st * cp - cf * sp, sf * st * sp + cf * cp, sf * ct,  //
      cf * st * cp + sf * sp, cf * st * sp - sf * cp, cf * ct;
  return O;
}

EulerTrig::EulerTrig(const Vec3& Phi)
    : cos_phi(std::cos(Phi.x())),
      sin_phi(std::sin(Phi.x())),
      cos_theta(std::cos(Phi.y())),
      sin_theta(std::sin(Phi.y())),
      tan_theta(std::tan(Phi.y())),
      cos_psi(std::cos(Phi.z())),
      sin_psi(std::sin(Phi.z())) {}

EulerTrig EulerTrig::of_rotation(const Mat3& R) {
  // The entries euler_from_rotation reads: R(2,0) = -s_theta, (R(2,1), R(2,2)) = c_theta
  // (s_phi, c_phi), (R(1,0), R(0,0)) = c_theta (s_psi, c_psi). Dividing a pair by its own
  // length gives the sine and cosine of the angle atan2 returns for it, without rounding the
  // angle and taking its sine again (two libm calls and about one rounding more; near
  // psi = +-pi/2 the cosine of the rounded angle is off by up to 1e5 of its own ulps).
  const double s_theta = std::clamp(-R(2, 0), -1.0, 1.0);
  const double c_theta = std::sqrt((1.0 - s_theta) * (1.0 + s_theta));
  const double h_phi = std::hypot(R(2, 1), R(2, 2));
  const double h_psi = std::hypot(R(1, 0), R(0, 0));
  if (!(c_theta > 0.0 && h_phi > 0.0 && h_psi > 0.0))  // the gimbal lock: see the header
    return EulerTrig(euler_from_rotation(R));
  EulerTrig e;
  e.sin_theta = s_theta;
  e.cos_theta = c_theta;
  e.tan_theta = s_theta / c_theta;
  e.sin_phi = R(2, 1) / h_phi;
  e.cos_phi = R(2, 2) / h_phi;
  e.sin_psi = R(1, 0) / h_psi;
  e.cos_psi = R(0, 0) / h_psi;
  return e;
}

Mat3 euler_rate_map_Q(const Vec3& Phi) { return euler_rate_map_Q(EulerTrig(Phi)); }
Mat3 euler_rate_map_Q_inv(const Vec3& Phi) { return euler_rate_map_Q_inv(EulerTrig(Phi)); }
Mat3 euler_rate_map_Q_dot(const Vec3& Phi, const Vec3& Phi_dot) {
  return euler_rate_map_Q_dot(EulerTrig(Phi), Phi_dot);
}

Vec3 direction_from_azimuth_elevation_deg(double az_deg, double el_deg) {
  const double az = az_deg * std::numbers::pi / 180.0;
  const double el = el_deg * std::numbers::pi / 180.0;
  return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), -std::sin(el)};
}

Mat3 skew(const Vec3& v) {
  Mat3 S;
  S << 0.0, -v.z(), v.y(),  //
      v.z(), 0.0, -v.x(),   //
      -v.y(), v.x(), 0.0;
  return S;
}

}  // namespace awquad
