#pragma once
/// @file The cascaded loop as a linear system in feedback with the rotor-level deadzone, and
/// the saturated loop simulated from an initial deviation (linear and nonlinear), for checking
/// a region-of-attraction certificate.
///
/// Loop state x (18): the plant's delta v_W, theta_B, omega_B (the position is not fed back by
/// the velocity cascade, so it is left out) and the controller's delta I_v, I_r, e_last. With
/// the plant discretised by zero-order hold at the control period (A_p, B_p) and the
/// controller of cascade_model.hpp (Ac, Bc, Cc, Dc):
///   delta s = K x,  psi = delta s - clip(delta s, s_lower, s_upper)   (the rotor deadzone)
///   x+ = A x + (B_psi + R_aw E) psi
/// with A = [[A_p + B_p Dc, B_p Cc], [Bc, Ac]], K = [Dc, Cc], B_psi = [-B_p; 0], s_lower =
/// -s0 and s_upper = w_max^2 - s0 (the rotor box about the trim, asymmetric), R_aw the columns
/// of the two integrators (where a static anti-windup gain E, 6 x 4, injects psi).
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "awquad/linear/cascade_model.hpp"
#include "awquad/linear/plant_model.hpp"

namespace awquad::linear {

inline constexpr int kLoopStates = 18;

struct LoopModel {
  Eigen::MatrixXd A;        ///< 18 x 18
  Eigen::MatrixXd B_psi;    ///< 18 x 4
  Eigen::MatrixXd K;        ///< 4 x 18: delta s = K x
  Eigen::MatrixXd R_aw;     ///< 18 x 6: the integrator states
  Eigen::VectorXd s_lower;  ///< -s0 (4) [rad^2/s^2]
  Eigen::VectorXd s_upper;  ///< w_max^2 - s0 (4)
  Eigen::VectorXd scale;    ///< a typical magnitude per state (for normalising the design)
  /// Where the linear model stands for the nonlinear loop (per state; the design keeps its
  /// region inside): |v| <= 2 m/s, |theta| <= 0.3 rad, |omega| <= 2 rad/s, |I_v| <= 2 m/s^2
  /// (the tilt limit stays inactive), |I_r| <= 20 rad/s^2, |e_last| <= 2 rad/s (the rate
  /// limit stays inactive).
  Eigen::VectorXd validity;
  double dt_s = 0.0;
  std::vector<std::string> states;
  // What it was built from (for the nonlinear simulation).
  model::VehicleParams vehicle;
  CascadeGains gains;
  Trim trim;
  StateSpace plant;  ///< the 12-state continuous linearisation
  CascadeLinear controller;
};

/// Builds the loop model at the trim for the control period dt_s. Throws InputError when the
/// trim is outside the rotor box.
LoopModel cascade_loop(const model::VehicleParams& vp, const CascadeGains& gains, const Trim& trim,
                       double dt_s);

/// Outcome of one simulated initial condition.
struct LoopRun {
  bool converged = false;    ///< x'Px at the end below final_level (and everything finite)
  bool monotone = true;      ///< x'Px never increased (linear simulation only)
  bool saturated = false;    ///< some rotor left the box at some step
  double final_level = 0.0;  ///< x'Px at the end
};

/// The saturated linear loop x+ = A x + (B_psi + R_aw E) psi(K x) for `steps` steps from x0
/// (the model the certificate covers). P: the certificate's matrix (monotone: V = x'Px
/// non-increasing up to a relative 1e-12). E may be empty (no anti-windup).
LoopRun simulate_linear_loop(const LoopModel& loop, const Eigen::MatrixXd& E,
                             const Eigen::MatrixXd& P, const Eigen::VectorXd& x0, int steps,
                             double converged_level = 1e-4);

/// The nonlinear loop from the same deviation: the rigid body (model::rk4_step at the control
/// period, the trim's drag), the nonlinear cascade (cascade_step_nonlinear, with its tilt, rate
/// and thrust limits), the rotors clipped to [0, w_max^2], and the anti-windup E psi added to
/// the integrators. The deviation is read back into the 18 loop states for V = x'Px.
LoopRun simulate_nonlinear_loop(const LoopModel& loop, const Eigen::MatrixXd& E,
                                const Eigen::MatrixXd& P, const Eigen::VectorXd& x0, int steps,
                                double converged_level = 1e-4);

/// A point uniformly distributed in the ellipsoid x'Px <= level (deterministic in the seed).
Eigen::VectorXd sample_in_ellipsoid(const Eigen::MatrixXd& P, double level, std::uint64_t seed);

}  // namespace awquad::linear
