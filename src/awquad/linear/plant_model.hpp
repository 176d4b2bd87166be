#pragma once
/// @file The rigid-body plant of eqs. (3)-(5) (with the optional body drag of docs/models.md)
/// linearised at a trim, with the rotor squared speeds s = w.^2 as the input (u = M s, eq. 55).
///
/// State (12): delta p_W [m], delta v_W [m/s], theta_B [rad], omega_B [rad/s], where the
/// attitude is R_WB = R0_WB exp([theta_B]x) (a body-frame rotation vector about the trim
/// attitude R0). Input (4): delta s [rad^2/s^2] about the trim speeds s0. The trim is steady
/// straight flight: omega_B = 0, constant v_W, R0 and s0 such that the acceleration is zero.
///
/// With a = R0^T (v0 - wind) the trim air velocity in B, F_B(a) the drag of
/// model::drag_force_B and J = dF_B/da = -diag(D_lin + 2 D_quad |a|):
///   delta p'  = delta v
///   delta v'  = (T0/m) R0 [e3]x theta + (1/m) R0 J R0^T delta v
///               + (1/m) R0 (J [a]x - [F_B]x) theta - (1/m) R0 e3 (M delta s)_T
///   theta'    = omega
///   omega'    = I^-1 (M delta s)_tau                  (omega x I omega is second order)
#include <optional>
#include <string>

#include "awquad/linear/state_space.hpp"
#include "awquad/model/aerodynamics.hpp"
#include "awquad/model/rigid_body.hpp"
#include "awquad/model/vehicle_params.hpp"

namespace awquad::linear {

/// Indices of the plant state.
inline constexpr int kP = 0, kV = 3, kTheta = 6, kOmega = 9, kPlantStates = 12;

/// A trim: steady straight flight with zero acceleration.
struct Trim {
  Vec3 v_W = Vec3::Zero();        ///< trim velocity [m/s]
  Vec3 wind_W = Vec3::Zero();     ///< air-mass velocity [m/s]
  Mat3 R_WB = Mat3::Identity();   ///< trim attitude (yaw 0, x axis as close to W x as b3 allows)
  double thrust_N = 0.0;          ///< T0 [N]
  Vec4 s_rad2_s2 = Vec4::Zero();  ///< s0 = M^-1 [T0, 0, 0, 0] [rad^2/s^2]
  std::optional<model::DragConfig> drag;  ///< unset: no drag (the paper)
  /// The trim is feasible: every s0_i in (0, w_max^2).
  bool inside_rotor_box = true;
};

/// Hover: v = 0, R0 = I, T0 = m g.
Trim trim_hover(const model::VehicleParams& vp);
/// Straight level flight at speed_m_s along W x (wind 0) with the given drag: the attitude and
/// thrust that cancel gravity and drag (fixed-point iteration on b3 = f/|f|, f = g e3 + F/m).
/// Without drag this is the hover attitude at that speed. Throws InputError for a non-finite or
/// negative speed, or when the iteration does not converge; inside_rotor_box tells whether the
/// rotors can hold it.
Trim trim_forward(const model::VehicleParams& vp, const std::optional<model::DragConfig>& drag,
                  double speed_m_s);

/// The rotation R0 with third column b3 (unit) and first column as close to W x as b3 allows:
/// the cascaded controller's desired attitude (control::attitude_rate_command).
Mat3 attitude_from_b3(const Vec3& b3_W);

/// The continuous-time linearisation above (12 states, 4 inputs).
StateSpace linearise_plant(const model::VehicleParams& vp, const Trim& trim);

/// The nonlinear plant at trim + (dx, ds): the time derivative of the 12 deviation states,
/// from model::rigid_body_derivative (theta' from the model's quaternion rate, differentiated
/// through theta = log(R0^T R) with step h_s), for finite-difference checks.
Eigen::VectorXd plant_deviation_derivative(const model::VehicleParams& vp, const Trim& trim,
                                           const Eigen::VectorXd& dx, const Vec4& ds,
                                           double h_s = 1e-7);

/// The rigid-body state at trim + dx (12 deviation states).
model::RigidBodyState state_from_deviation(const Trim& trim, const Eigen::VectorXd& dx);
/// The 12 deviation states of a rigid-body state.
Eigen::VectorXd deviation_from_state(const Trim& trim, const model::RigidBodyState& x);

/// Rotation vector <-> rotation.
Mat3 rotation_from_vector(const Vec3& theta);
Vec3 vector_from_rotation(const Mat3& R);
/// [a]x, the cross-product matrix.
Mat3 skew(const Vec3& a);

}  // namespace awquad::linear
