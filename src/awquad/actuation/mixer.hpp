#pragma once
/// @file Rotor mixer and propeller-speed saturation, eqs. (54)-(55) and Remark 5.
///
/// Channel vector u = [T, tau1, tau2, tau3] ([N], [N m] x3); rotor vector
/// s = [w1^2, w2^2, w3^2, w4^2] [rad^2/s^2]. M comes from the rotor geometry of
/// VehicleParams (model::mixer_matrix_eq55); by default the paper's X frame, l the per-axis
/// moment arm, rotors 1 and 3 giving +b yaw torque and rotors 2 and 4 -b (paper_notes §1).
#include <cmath>

#include "awquad/math/rotation.hpp"
#include "awquad/model/vehicle_params.hpp"

namespace awquad::actuation {

/// Result of passing a channel command through the rotors.
struct ActuatorOutput {
  Vec4 u_cmd = Vec4::Zero();     ///< commanded [T, tau1, tau2, tau3]
  Vec4 s_cmd = Vec4::Zero();     ///< commanded squared rotor speeds M^-1 u_cmd (may be < 0)
  Vec4 s_app = Vec4::Zero();     ///< applied squared rotor speeds
  Vec4 w_app = Vec4::Zero();     ///< applied rotor speeds [rad/s]; signed sqrt when unclipped
  Vec4 u_app = Vec4::Zero();     ///< achieved [T, tau1..3] = M s_app, eq. (55)
  Vec4 deadzone = Vec4::Zero();  ///< Dz = u_cmd - u_app, per channel (paper_notes §2)
  bool any_rotor_saturated = false;  ///< some s_cmd outside [0, w_max^2]
};

class Mixer {
 public:
  explicit Mixer(const model::VehicleParams& vp);

  /// M of eq. (55): u = M s.
  const Mat4& M() const { return M_; }
  /// Exact inverse of M, the corrected eq. (54): s = M^-1 u.
  const Mat4& M_inv() const { return M_inv_; }
  double s_max() const { return s_max_; }

  /// Rotor-by-rotor clip of squared speeds to [0, w_max^2] (Remark 5).
  Vec4 clip(const Vec4& s) const;
  /// sat(u) = M clip(M^-1 u): the achieved channels for command u.
  Vec4 saturate(const Vec4& u_cmd) const;
  /// Dz(u) = u - sat(u), eq. (2) applied through the rotors.
  Vec4 deadzone(const Vec4& u_cmd) const { return u_cmd - saturate(u_cmd); }

  /// Full actuation. With saturate == false (case 1) the command is applied unclipped.
  ActuatorOutput apply(const Vec4& u_cmd, bool saturate) const;
  /// apply(u_cmd, saturate) written into out (the same values; a caller's record filled in
  /// place, not copied). u_cmd may be out.u_cmd.
  void apply_into(const Vec4& u_cmd, bool saturate, ActuatorOutput& out) const;
  /// The output record of any allocation: u_cmd, s_cmd = M^-1 u_cmd, the applied s_app and
  /// u_app, with the saturation flag, the rotor speeds and the deadzone Dz = u_cmd - u_app
  /// derived from them (used by apply() and by actuation::apply_allocation()).
  ActuatorOutput output(const Vec4& u_cmd, const Vec4& s_cmd, const Vec4& s_app,
                        const Vec4& u_app) const;

 private:
  Mat4 M_, M_inv_;
  double s_max_;
};

/// Signed square root, sign(s) sqrt(|s|): rotor speed for a squared speed that may be negative
/// (only possible without saturation, case 1).
inline double signed_sqrt(double s) { return s >= 0.0 ? std::sqrt(s) : -std::sqrt(-s); }

}  // namespace awquad::actuation
