#pragma once
/// @file Vehicle parameters of Section IV of the paper (paper_notes §3).
#include <string>

#include "awquad/math/rotation.hpp"

namespace awquad::model {

/// Physical parameters of the quadrotor. Defaults are the paper's (Section IV).
struct VehicleParams {
  double mass_kg = 1.01;                       ///< m [kg]
  double arm_length_m = 0.1185;                ///< l, per-axis thrust moment arm [m]
  double thrust_coeff = 7.5e-6;                ///< k, rotor thrust = k w^2 [N s^2/rad^2]
  double drag_coeff = 1.4e-7;                  ///< b, rotor yaw torque = b w^2 [N m s^2/rad^2]
  double rotor_speed_max = 628.0;              ///< w_max [rad/s]
  Vec3 inertia_diag{0.00585, 0.0054, 0.007};   ///< I = diag(I1, I2, I3) [kg m^2]
  double gravity = 9.81;                       ///< g [m/s^2] (paper_notes §1: a choice)

  /// Throws InputError naming the field if a value is out of range.
  void validate(const std::string& prefix = "vehicle") const;

  /// Largest total thrust 4 k w_max^2 [N].
  double thrust_max() const { return 4.0 * thrust_coeff * rotor_speed_max * rotor_speed_max; }
  /// Rotor speed at hover, sqrt(m g / (4 k)) [rad/s].
  double hover_rotor_speed() const;
  Mat3 inertia() const { return inertia_diag.asDiagonal(); }
};

}  // namespace awquad::model
