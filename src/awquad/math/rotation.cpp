#include "awquad/math/rotation.hpp"

#include <algorithm>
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

EulerTrig EulerTrig::of_rotation(const Mat3& R, const Vec3& Phi) {
  // Roll and pitch: libm's cosines of the rounded angles are the more accurate ones for the
  // small angles of flight (a cosine barely feels its angle's rounding; a quotient of R's
  // entries carries two roundings), so they stay. But sin(theta) is -R(2,0) itself, and
  // (R(1,0), R(0,0)) = c_theta (s_psi, c_psi): divided by its length it gives psi's sine and
  // cosine without rounding psi and taking its sine again, which near psi = 0, +-pi/2, pi
  // costs up to 1e5 ulps of the small one of the two (docs/performance.md).
  EulerTrig e;
  e.cos_phi = std::cos(Phi.x());
  e.sin_phi = std::sin(Phi.x());
  e.cos_theta = std::cos(Phi.y());
  e.sin_theta = std::clamp(-R(2, 0), -1.0, 1.0);  // exactly the sine of asin(this)
  e.tan_theta = std::tan(Phi.y());
  const double h_psi = std::sqrt(R(1, 0) * R(1, 0) + R(0, 0) * R(0, 0));
  if (h_psi > 0.0) {
    e.sin_psi = R(1, 0) / h_psi;
    e.cos_psi = R(0, 0) / h_psi;
  } else {  // the gimbal lock: psi is not defined by R (see the header)
    e.sin_psi = std::sin(Phi.z());
    e.cos_psi = std::cos(Phi.z());
  }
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
