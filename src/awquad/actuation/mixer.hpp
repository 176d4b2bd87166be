#pragma once
/// @file Rotor mixer and propeller-speed saturation, eqs. (54)-(55) and Remark 5, for N rotors.
///
/// Channel vector u = [T, tau1, tau2, tau3] ([N], [N m] x3); rotor vector
/// s = [w1^2, ..., wN^2] [rad^2/s^2], 4 <= N <= kMaxRotors, held in a RotorVec whose entries
/// N.. are zero. M (4xN) comes from the rotor geometry of VehicleParams
/// (model::mixer_matrix_eq55); by default the paper's X frame, l the per-axis moment arm,
/// rotors 1 and 3 giving +b yaw torque and rotors 2 and 4 -b (paper_notes §1). The commanded
/// rotor vector is s = M^+ u with M^+ the right inverse of model::mixer_inverse_eq54 (M^-1 for
/// N = 4, the pseudo-inverse for N > 4); the saturation box is [0, w_max^2]^N.
///
/// A quadrotor (N = 4) takes the 4x4 path of the paper (Mat4 products written out with
/// Eigen's bits, math/small_products.hpp), which touches only entries 0..3 of the rotor
/// vectors; any other N takes the kMaxRotors-wide path.
#include <cmath>

#include "awquad/math/rotation.hpp"
#include "awquad/model/vehicle_params.hpp"

namespace awquad::actuation {

/// Result of passing a channel command through the rotors. The rotor vectors hold N entries
/// (the mixer's rotor_count()); entries N.. are zero (a record made by ActuatorOutput{} and
/// written by one mixer keeps them zero).
struct ActuatorOutput {
  Vec4 u_cmd = Vec4::Zero();          ///< commanded [T, tau1, tau2, tau3]
  RotorVec s_cmd = RotorVec::Zero();  ///< commanded squared rotor speeds M^+ u_cmd (may be < 0)
  RotorVec s_app = RotorVec::Zero();  ///< applied squared rotor speeds
  RotorVec w_app = RotorVec::Zero();  ///< applied rotor speeds [rad/s]; signed sqrt when unclipped
  Vec4 u_app = Vec4::Zero();          ///< achieved [T, tau1..3] = M s_app, eq. (55)
  Vec4 deadzone = Vec4::Zero();       ///< Dz = u_cmd - u_app, per channel (paper_notes §2)
  bool any_rotor_saturated = false;   ///< some s_cmd outside [0, w_max^2]
};

class Mixer {
 public:
  explicit Mixer(const model::VehicleParams& vp);

  /// Number of rotors N.
  int rotor_count() const { return n_; }
  /// M of eq. (55) for N rotors, u = M s (4 x kMaxRotors; columns N.. zero): PX4's
  /// effectiveness matrix.
  const MixMat& effectiveness() const { return B_; }
  /// The right inverse M^+ of effectiveness(), s = M^+ u (kMaxRotors x 4; rows N.. zero).
  const MixInvMat& effectiveness_inverse() const { return B_inv_; }
  /// The square M of eq. (55) of a quadrotor (rotor_count() == 4); zero for any other N.
  const Mat4& M() const { return M_; }
  /// Exact inverse of the square M, the corrected eq. (54), s = M^-1 u (rotor_count() == 4;
  /// zero for any other N).
  const Mat4& M_inv() const { return M_inv_; }
  double s_max() const { return s_max_; }

  /// s = M^+ u [rad^2/s^2] (entries N.. zero); for N = 4 the bits of Eigen's M^-1 * u.
  RotorVec mix(const Vec4& u) const;
  /// u = M s [N, N m] (eq. 55); for N = 4 the bits of Eigen's M * s.head<4>().
  Vec4 channels(const RotorVec& s) const;
  /// Rotor-by-rotor clip of squared speeds to [0, w_max^2] (Remark 5).
  RotorVec clip(const RotorVec& s) const;
  /// sat(u) = M clip(M^+ u): the achieved channels for command u.
  Vec4 saturate(const Vec4& u_cmd) const;
  /// Dz(u) = u - sat(u), eq. (2) applied through the rotors.
  Vec4 deadzone(const Vec4& u_cmd) const { return u_cmd - saturate(u_cmd); }

  /// Full actuation. With saturate == false (case 1) the command is applied unclipped.
  ActuatorOutput apply(const Vec4& u_cmd, bool saturate) const;
  /// apply(u_cmd, saturate) written into out (the same values; a caller's record filled in
  /// place, not copied). u_cmd may be out.u_cmd. For N = 4 only entries 0..3 of out's rotor
  /// vectors are written.
  void apply_into(const Vec4& u_cmd, bool saturate, ActuatorOutput& out) const;
  /// The output record of any allocation: u_cmd, s_cmd = M^+ u_cmd, the applied s_app and
  /// u_app, with the saturation flag, the rotor speeds and the deadzone Dz = u_cmd - u_app
  /// derived from them (used by apply() and by actuation::apply_allocation()).
  ActuatorOutput output(const Vec4& u_cmd, const RotorVec& s_cmd, const RotorVec& s_app,
                        const Vec4& u_app) const;

 private:
  void apply_n(const Vec4& u_cmd, bool saturate, ActuatorOutput& out) const;
  int n_;
  MixMat B_;
  MixInvMat B_inv_;
  Mat4 M_, M_inv_;
  double s_max_;
};

/// Signed square root, sign(s) sqrt(|s|): rotor speed for a squared speed that may be negative
/// (only possible without saturation, case 1).
inline double signed_sqrt(double s) { return s >= 0.0 ? std::sqrt(s) : -std::sqrt(-s); }

}  // namespace awquad::actuation
