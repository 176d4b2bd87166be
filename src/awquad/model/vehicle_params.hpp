#pragma once
/// @file Vehicle parameters of Section IV of the paper (paper_notes §3) and the rotor geometry
/// that gives the mixer matrix M of eq. (55) and its inverse, the corrected eq. (54).
#include <string>
#include <vector>

#include "awquad/math/params.hpp"
#include "awquad/math/rotation.hpp"

namespace awquad::model {

/// Number of rotors of the paper's quadrotor (the default X frame), for which M of eq. (55) is
/// square (4x4). A vehicle has N rotors, 4 <= N <= kMaxRotors (math/rotation.hpp); the channel
/// vector [T, tau1, tau2, tau3] always has four entries, so M is 4xN.
inline constexpr int kQuadRotorCount = 4;

/// M of eq. (55) for N rotors: 4 rows (channels), N columns (rotors).
using MixerMatrix = Eigen::Matrix<double, 4, Eigen::Dynamic>;
/// A right inverse of M: N rows, 4 columns.
using MixerInverse = Eigen::Matrix<double, Eigen::Dynamic, 4>;

/// One rotor. Its thrust k w^2 acts along -z_B at position_B; its drag (reaction) torque on the
/// body is spin * b w^2 about z_B.
struct Rotor {
  Vec3 position_B = Vec3::Zero();  ///< rotor hub in B (x forward, y right, z down) [m]
  /// +1: the rotor turns counter-clockwise seen from above (its angular velocity points along
  /// -z_B), so its reaction torque on the body is +b w^2 about z_B; -1: clockwise, -b w^2.
  int spin = 1;
};

/// Physical parameters of the quadrotor. Defaults are the paper's (Section IV).
struct VehicleParams {
  double mass_kg = 1.01;                       ///< m [kg]
  double arm_length_m = 0.1185;                ///< l, per-axis thrust moment arm of the X frame [m]
  double thrust_coeff = 7.5e-6;                ///< k, rotor thrust = k w^2 [N s^2/rad^2]
  double drag_coeff = 1.4e-7;                  ///< b, rotor yaw torque = b w^2 [N m s^2/rad^2]
  double rotor_speed_max = 628.0;              ///< w_max [rad/s]
  Vec3 inertia_diag{0.00585, 0.0054, 0.007};   ///< I = diag(I1, I2, I3) [kg m^2]
  double gravity = 9.81;                       ///< g [m/s^2] (paper_notes §1: a choice)
  /// The rotors, in the order of the rotor vector s = [w1^2, ..., wN^2]. Empty: the paper's
  /// X frame of arm_length_m (x_frame_rotors()). Otherwise 4 to kMaxRotors rotors.
  std::vector<Rotor> rotors;

  /// The [vehicle] keys (math/params.hpp): TOML key, member, unit, range (docs/scenario.md).
  static constexpr auto fields() {
    using V = VehicleParams;
    return std::tuple{
        field("mass", &V::mass_kg, "kg", Range::closed(1e-3, 1e4), "m of eqs. (3) and (27)"),
        field("arm_length", &V::arm_length_m, "m", Range::closed(1e-3, 100.0),
              "l, the per-axis thrust moment arm of the X frame, eqs. (54)-(55)"),
        field("thrust_coeff", &V::thrust_coeff, "N s^2/rad^2", Range::closed(1e-12, 1.0),
              "k: rotor thrust k w^2"),
        field("drag_coeff", &V::drag_coeff, "N m s^2/rad^2", Range::closed(1e-14, 1.0),
              "b: rotor yaw torque b w^2"),
        field("rotor_speed_max", &V::rotor_speed_max, "rad/s", Range::closed(1.0, 1e5),
              "w_max (Remark 5)"),
        field("inertia", &V::inertia_diag, "kg m^2", Range::closed(1e-8, 1e3),
              "I = diag(I1, I2, I3), eqs. (4)-(5)"),
        field("gravity", &V::gravity, "m/s^2", Range::closed(0.0, 100.0),
              "g of eqs. (3), (27) and (51)"),
    };
  }

  /// Throws InputError naming the field if a value is out of range, or if the rotor geometry
  /// gives a mixer M that cannot be inverted or cannot hover with non-negative rotor speeds.
  void validate(const std::string& prefix = "vehicle") const;

  /// Number of rotors N: rotors.size(), or 4 for the paper's X frame.
  int rotor_count() const {
    return rotors.empty() ? kQuadRotorCount : static_cast<int>(rotors.size());
  }
  /// Largest total thrust N k w_max^2 [N].
  double thrust_max() const {
    return static_cast<double>(rotor_count()) * thrust_coeff * rotor_speed_max * rotor_speed_max;
  }
  /// Rotor speed at hover with the weight shared equally, sqrt(m g / (N k)) [rad/s].
  double hover_rotor_speed() const;
  Mat3 inertia() const { return inertia_diag.asDiagonal(); }
  /// The rotors in use: `rotors`, or the paper's X frame when it is empty.
  std::vector<Rotor> rotor_layout() const;
};

/// The paper's X frame (Remark 5, paper_notes §1): rotors 1..4 at (l, -l), (l, l), (-l, l),
/// (-l, -l) in B (front left, front right, rear right, rear left), z = 0, spins +1, -1, +1, -1.
std::vector<Rotor> x_frame_rotors(double arm_length_m);

/// M of eq. (55), u = M s with u = [T, tau1, tau2, tau3] and s the N squared rotor speeds:
/// column i is rotor i's [k, -y_i k, x_i k, spin_i b] (thrust along -z_B at (x_i, y_i, z_i);
/// z_i does not enter). For the default X frame this is the paper's matrix entry for entry.
MixerMatrix mixer_matrix_eq55(const VehicleParams& vp);

/// A right inverse of M (M M^+ = I, N x 4): for N = 4 M^-1, the corrected eq. (54); for N > 4
/// the Moore-Penrose pseudo-inverse M^+ = M^T (M M^T)^-1, the least-squares (minimum-norm)
/// allocation that PX4's ControlAllocationPseudoInverse uses. When the rows of M are mutually
/// orthogonal and the non-zero entries of each row j have one magnitude (n_j of them; the X and
/// plus frames), the closed form M^+(i, j) = 1 / (n_j M(j, i)) (0 where M(j, i) = 0), which for
/// the X frame is 1/(4k), ±1/(4kl), ±1/(4b) bit for bit; otherwise a partial-pivot LU inverse
/// (N = 4) or M^T (M M^T)^-1 (N > 4). M must have rank 4 (validate() checks it).
MixerInverse mixer_inverse_eq54(const MixerMatrix& M);

}  // namespace awquad::model
