#pragma once
/// @file The Euler-rate maps of rotation.hpp from an EulerTrig, defined inline: Q of eq. (7),
/// Q^-1 of eq. (8) and dQ/dt. rotation.hpp's euler_rate_map_Q / _Q_inv / _Q_dot return these;
/// the controller calls them directly and multiplies with mat3_times (small_products.hpp), so
/// that after inlining the matrices live in registers and no product kernel is called.
#include "awquad/math/rotation.hpp"

namespace awquad {

/// Q(Phi) of eq. (7) from trig = EulerTrig(Phi).
inline Mat3 euler_rate_map_Q_inline(const EulerTrig& e) {
  const double cf = e.cos_phi, sf = e.sin_phi, ct = e.cos_theta, st = e.sin_theta;
  Mat3 Q;
  Q(0, 0) = 1.0; Q(0, 1) = 0.0; Q(0, 2) = -st;
  Q(1, 0) = 0.0; Q(1, 1) = cf;  Q(1, 2) = sf * ct;
  Q(2, 0) = 0.0; Q(2, 1) = -sf; Q(2, 2) = cf * ct;
  return Q;
}

/// Q(Phi)^-1 of eq. (8) from trig = EulerTrig(Phi).
inline Mat3 euler_rate_map_Q_inv_inline(const EulerTrig& e) {
  const double cf = e.cos_phi, sf = e.sin_phi, ct = e.cos_theta, tt = e.tan_theta;
  Mat3 Qi;
  Qi(0, 0) = 1.0; Qi(0, 1) = sf * tt; Qi(0, 2) = cf * tt;
  Qi(1, 0) = 0.0; Qi(1, 1) = cf;      Qi(1, 2) = -sf;
  Qi(2, 0) = 0.0; Qi(2, 1) = sf / ct; Qi(2, 2) = cf / ct;
  return Qi;
}

/// dQ/dt from trig = EulerTrig(Phi) and Phi_dot [rad/s].
inline Mat3 euler_rate_map_Q_dot_inline(const EulerTrig& e, const Vec3& Phi_dot) {
  const double cf = e.cos_phi, sf = e.sin_phi, ct = e.cos_theta, st = e.sin_theta;
  const double fd = Phi_dot.x(), td = Phi_dot.y();
  Mat3 Qd;
  Qd(0, 0) = 0.0; Qd(0, 1) = 0.0;      Qd(0, 2) = -ct * td;
  Qd(1, 0) = 0.0; Qd(1, 1) = -sf * fd; Qd(1, 2) = cf * fd * ct - sf * st * td;
  Qd(2, 0) = 0.0; Qd(2, 1) = -cf * fd; Qd(2, 2) = -sf * fd * ct - cf * st * td;
  return Qd;
}

}  // namespace awquad
