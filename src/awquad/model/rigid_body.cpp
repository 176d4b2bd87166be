#include "awquad/model/rigid_body.hpp"

namespace awquad::model {

Vec3 translational_acceleration_eq3(const VehicleParams& vp, const Mat3& R_WB, double thrust_N,
                                    const Vec3& f_ext_W) {
  // eq. (3): pdd = g e3 - (T/m) R e3 + f_ext/m   (z down)
  return Vec3(0.0, 0.0, vp.gravity) - (thrust_N / vp.mass_kg) * R_WB.col(2) +
         f_ext_W / vp.mass_kg;
}

namespace {
// eq. (4), inlined into the RK4 stages.
[[gnu::always_inline]] inline Vec3 eq4(const VehicleParams& vp, const Vec3& omega_B,
                                       const Vec3& tau_B) {
  // eq. (4): I omega_dot = tau - omega x I omega ; eq. (5) with Omega_i = -(omega x I omega)_i
  const Vec3 I_omega = vp.inertia_diag.cwiseProduct(omega_B);
  return (tau_B - omega_B.cross(I_omega)).cwiseQuotient(vp.inertia_diag);
}
}  // namespace

Vec3 angular_acceleration_eq4(const VehicleParams& vp, const Vec3& omega_B, const Vec3& tau_B) {
  return eq4(vp, omega_B, tau_B);
}

Vec3 plant_acceleration_W(const VehicleParams& vp, const RigidBodyState& x, const Mat3& R_WB,
                          const PlantInput& u) {
  Vec3 f_W = u.f_ext_W;
  if (u.drag) f_W += drag_force_W(*u.drag, R_WB, x.v_W, u.wind_velocity_W);
  return translational_acceleration_eq3(vp, R_WB, u.thrust_N, f_W);
}

RigidBodyDerivative rigid_body_derivative(const VehicleParams& vp, const RigidBodyState& x,
                                          const PlantInput& u) {
  RigidBodyDerivative d;
  d.p_dot_W = x.v_W;
  const Mat3 R_WB = x.R_WB();
  d.v_dot_W = plant_acceleration_W(vp, x, R_WB, u);
  // q_dot = 1/2 q (x) (0, omega)
  const Quat w(0.0, x.omega_B.x(), x.omega_B.y(), x.omega_B.z());
  const Quat qd = x.q_WB * w;
  d.q_dot = 0.5 * Eigen::Vector4d(qd.w(), qd.x(), qd.y(), qd.z());
  d.omega_dot_B = angular_acceleration_eq4(vp, x.omega_B, u.tau_B);
  return d;
}

namespace {

/// R_WB e3 for the unit quaternion q: the third column of Eigen's toRotationMatrix(), with
/// the same operations (so the same bits), without the six entries the thrust does not need.
[[gnu::always_inline]] inline Vec3 body_z_axis_W(const Quat& q) {
  const double tx = 2.0 * q.x(), ty = 2.0 * q.y(), tz = 2.0 * q.z();
  const double twx = tx * q.w(), twy = ty * q.w();
  const double txx = tx * q.x(), txz = tz * q.x(), tyy = ty * q.y(), tyz = tz * q.y();
  return {txz + twy, tyz - twx, 1.0 - (txx + tyy)};
}

/// rigid_body_derivative() without drag at the state x whose quaternion, normalised, is q_unit
/// (the stage states of RK4 are not unit), with the stage-independent terms of eq. (3) given:
/// T/m and f_ext/m (computed once per RK4 step). The same operations on the same values as
/// translational_acceleration_eq3(), so the same bits.
[[gnu::always_inline]] inline RigidBodyDerivative derivative_without_drag(
    const VehicleParams& vp, const RigidBodyState& x, const Quat& q_unit, double thrust_over_mass,
    const Vec3& f_over_mass, const Vec3& tau_B) {
  RigidBodyDerivative d;
  d.p_dot_W = x.v_W;
  d.v_dot_W = Vec3(0.0, 0.0, vp.gravity) - thrust_over_mass * body_z_axis_W(q_unit) + f_over_mass;
  const Quat w(0.0, x.omega_B.x(), x.omega_B.y(), x.omega_B.z());
  const Quat qd = q_unit * w;
  d.q_dot = 0.5 * Eigen::Vector4d(qd.w(), qd.x(), qd.y(), qd.z());
  d.omega_dot_B = eq4(vp, x.omega_B, tau_B);
  return d;
}

/// y = x + h d, entry by entry (so y may be x: each entry reads only its own).
[[gnu::always_inline]] inline void add_scaled_into(const RigidBodyState& x,
                                                   const RigidBodyDerivative& d, double h,
                                                   RigidBodyState& y) {
  y.p_W = x.p_W + h * d.p_dot_W;
  y.v_W = x.v_W + h * d.v_dot_W;
  y.q_WB = Quat(x.q_WB.w() + h * d.q_dot[0], x.q_WB.x() + h * d.q_dot[1],
                x.q_WB.y() + h * d.q_dot[2], x.q_WB.z() + h * d.q_dot[3]);
  y.omega_B = x.omega_B + h * d.omega_dot_B;
}

[[gnu::always_inline]] inline RigidBodyState add_scaled(const RigidBodyState& x,
                                                        const RigidBodyDerivative& d, double h) {
  RigidBodyState y;
  add_scaled_into(x, d, h, y);
  return y;
}
}  // namespace

RigidBodyState rk4_step(const VehicleParams& vp, const RigidBodyState& x, const PlantInput& u,
                        double dt_s) {
  RigidBodyState y;
  rk4_step_into(vp, x, u, dt_s, y);
  return y;
}

void rk4_step_into(const VehicleParams& vp, const RigidBodyState& x, const PlantInput& u,
                   double dt_s, RigidBodyState& out) {
  // Stage quaternions are not renormalised: R() of a non-unit quaternion from Eigen's
  // toRotationMatrix is only a rotation for unit q, so normalise the stage copies.
  // Without drag the thrust and external-force terms of eq. (3) are the same at every stage.
  const double thrust_over_mass = u.thrust_N / vp.mass_kg;
  const Vec3 f_over_mass = u.f_ext_W / vp.mass_kg;
  // The derivative at a stage state s, its quaternion normalised first (a copy of it).
  const auto f = [&](const RigidBodyState& s) __attribute__((always_inline)) {
    if (u.drag) {
      RigidBodyState n = s;
      n.q_WB.normalize();
      return rigid_body_derivative(vp, n, u);
    }
    Quat q = s.q_WB;
    q.normalize();
    return derivative_without_drag(vp, s, q, thrust_over_mass, f_over_mass, u.tau_B);
  };
  const RigidBodyDerivative k1 = f(x);
  const RigidBodyDerivative k2 = f(add_scaled(x, k1, 0.5 * dt_s));
  const RigidBodyDerivative k3 = f(add_scaled(x, k2, 0.5 * dt_s));
  const RigidBodyDerivative k4 = f(add_scaled(x, k3, dt_s));
  RigidBodyDerivative sum;
  sum.p_dot_W = k1.p_dot_W + 2.0 * k2.p_dot_W + 2.0 * k3.p_dot_W + k4.p_dot_W;
  sum.v_dot_W = k1.v_dot_W + 2.0 * k2.v_dot_W + 2.0 * k3.v_dot_W + k4.v_dot_W;
  sum.q_dot = k1.q_dot + 2.0 * k2.q_dot + 2.0 * k3.q_dot + k4.q_dot;
  sum.omega_dot_B = k1.omega_dot_B + 2.0 * k2.omega_dot_B + 2.0 * k3.omega_dot_B + k4.omega_dot_B;
  // x is read for the last time here, entry by entry as out is written (out may be x).
  add_scaled_into(x, sum, dt_s / 6.0, out);
  out.q_WB.normalize();
}

double kinetic_energy(const VehicleParams& vp, const RigidBodyState& x) {
  return 0.5 * vp.mass_kg * x.v_W.squaredNorm() +
         0.5 * x.omega_B.dot(vp.inertia_diag.cwiseProduct(x.omega_B));
}

Vec3 angular_momentum_W(const VehicleParams& vp, const RigidBodyState& x) {
  return x.R_WB() * vp.inertia_diag.cwiseProduct(x.omega_B);
}

}  // namespace awquad::model
