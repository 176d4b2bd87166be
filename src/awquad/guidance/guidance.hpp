#pragma once
/// @file Potential-field guidance of Section III-B, eqs. (45)-(50), from [14].
#include <string>
#include <vector>

#include "awquad/math/rotation.hpp"

namespace awquad::guidance {

/// Guidance parameters of Section IV.
struct GuidanceParams {
  Vec3 inner_axes_m{0.84, 0.7, 0.36};  ///< (a_i, b_i, c_i) of E_i, along body x, y, z [m]
  Vec3 outer_axes_m{1.65, 1.12, 0.83}; ///< (a_o, b_o, c_o) of E_o [m]
  double U_max = 5.5;                  ///< maximum potential [m/s]
  double s_d = 2.87;                   ///< desired speed [m/s]
  double d_s = 2.87;                   ///< stopping distance [m]

  void validate(const std::string& prefix = "guidance") const;
};

/// r(p): radius of the ellipsoid with semi-axes `axes` along the direction of p [m]
/// (paper_notes §4): r(p) = |p| / sqrt(px^2/a^2 + py^2/b^2 + pz^2/c^2).
double ellipsoid_radius_along(const Vec3& axes, const Vec3& p);

/// Potential U(p) of eq. (47) [m/s] for an obstacle point p_B relative to the vehicle,
/// resolved in the body frame: 0 outside E_o, U_max inside E_i, linear in |p| between.
double potential_eq47(const GuidanceParams& gp, const Vec3& p_B);

/// Repulsive command of eq. (48) [m/s] in W, with the count n_e of points inside E_o.
struct Repulsion {
  Vec3 vel_W = Vec3::Zero();
  int n_e = 0;
};
/// eq. (48): -(1/n_e) sum_i U(p_i) O^T p_i/|p_i|, with O^T = R_WB (paper_notes §1).
Repulsion repulsive_eq48(const GuidanceParams& gp, const Mat3& R_WB,
                         const std::vector<Vec3>& points_B);

/// Attractive command of eq. (50) [m/s] in W; p_g_W = goal - position.
Vec3 attractive_eq50(const GuidanceParams& gp, const Vec3& p_g_W);

/// Full velocity command (45) [m/s] in W.
struct GuidanceCommand {
  Vec3 vel_c_W = Vec3::Zero();
  Vec3 rep_W = Vec3::Zero();
  Vec3 attr_W = Vec3::Zero();
  int n_e = 0;
};
GuidanceCommand velocity_command_eq45(const GuidanceParams& gp, const Vec3& p_W,
                                      const Mat3& R_WB, const Vec3& goal_W,
                                      const std::vector<Vec3>& points_B);

}  // namespace awquad::guidance
