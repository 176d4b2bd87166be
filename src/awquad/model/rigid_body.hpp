#pragma once
/// @file Rigid-body quadrotor dynamics, eqs. (3)-(8), integrated with fixed-step RK4.
///
/// Translational dynamics (3) with an external force (paper_notes §1):
///   m pdd_W = m g e3 - T R_WB e3 + f_ext_W      (z down, thrust along body -z)
/// Rotational dynamics (4):
///   I omega_dot_B + omega_B x I omega_B = tau_B
/// Attitude is integrated as a unit quaternion q_WB (q_dot = q (x) [0, omega_B] / 2), so a
/// flipped vehicle is simulated without the Euler singularity; Euler angles are derived.
#include "awquad/math/rotation.hpp"
#include "awquad/model/aerodynamics.hpp"
#include "awquad/model/vehicle_params.hpp"

namespace awquad::model {

/// Full plant state.
struct RigidBodyState {
  Vec3 p_W = Vec3::Zero();              ///< position of the centre of mass in W [m]
  Vec3 v_W = Vec3::Zero();              ///< velocity in W [m/s]
  Quat q_WB = Quat::Identity();         ///< attitude, body to world (unit quaternion)
  Vec3 omega_B = Vec3::Zero();          ///< body angular velocity (omega_1..3 = p, q, r) [rad/s]

  Mat3 R_WB() const { return q_WB.toRotationMatrix(); }
  /// Euler angles (phi, theta, psi) [rad], Z-Y-X.
  Vec3 euler() const { return euler_from_rotation(R_WB()); }
};

/// Inputs held constant over one integration step (zero-order hold).
struct PlantInput {
  double thrust_N = 0.0;          ///< applied total thrust T [N], along body -z
  Vec3 tau_B = Vec3::Zero();      ///< applied body torques [N m]
  Vec3 f_ext_W = Vec3::Zero();    ///< external force in W [N] (wind)
  /// Optional drag (docs/models.md): evaluated at every RK4 stage from the stage state and the
  /// wind (air-mass) velocity held over the step. nullptr = no drag (the paper).
  const DragConfig* drag = nullptr;
  Vec3 wind_velocity_W = Vec3::Zero();  ///< air-mass velocity in W [m/s]
};

/// Time derivative of the state.
struct RigidBodyDerivative {
  Vec3 p_dot_W, v_dot_W;
  Eigen::Vector4d q_dot;  ///< (w, x, y, z) components
  Vec3 omega_dot_B;
};

/// Translational acceleration of eq. (3) with external force [m/s^2].
Vec3 translational_acceleration_eq3(const VehicleParams& vp, const Mat3& R_WB, double thrust_N,
                                    const Vec3& f_ext_W);
/// Angular acceleration of eq. (4)/(5) [rad/s^2].
Vec3 angular_acceleration_eq4(const VehicleParams& vp, const Vec3& omega_B, const Vec3& tau_B);

/// The plant's translational acceleration at x under u: eq. (3) with the external force and,
/// when u.drag is set, the drag on the air-relative velocity [m/s^2]. (The v_dot_W of
/// rigid_body_derivative(); an ideal accelerometer reads it.)
Vec3 plant_acceleration_W(const VehicleParams& vp, const RigidBodyState& x, const Mat3& R_WB,
                          const PlantInput& u);

RigidBodyDerivative rigid_body_derivative(const VehicleParams& vp, const RigidBodyState& x,
                                          const PlantInput& u);

/// One classical RK4 step of length dt_s [s] with u held; renormalises the quaternion.
RigidBodyState rk4_step(const VehicleParams& vp, const RigidBodyState& x, const PlantInput& u,
                        double dt_s);
/// rk4_step(vp, x, u, dt_s) written into out (the same values, not copied from a temporary);
/// out may be x.
void rk4_step_into(const VehicleParams& vp, const RigidBodyState& x, const PlantInput& u,
                   double dt_s, RigidBodyState& out);

/// Kinetic energy 1/2 m |v|^2 + 1/2 omega^T I omega [J].
double kinetic_energy(const VehicleParams& vp, const RigidBodyState& x);
/// Angular momentum in W, R_WB I omega_B [kg m^2/s].
Vec3 angular_momentum_W(const VehicleParams& vp, const RigidBodyState& x);

}  // namespace awquad::model
