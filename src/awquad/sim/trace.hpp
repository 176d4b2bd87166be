#pragma once
/// @file The trace: one row per control step (schema in docs/trace.md).
///
/// Row k holds the state at t_k and the inputs held over [t_k, t_k + 1/control_rate).
/// SI units, world frame z down. Columns may be added, never renamed.
#include <cstddef>
#include <vector>

namespace awquad::sim {

struct TraceRow {
  double t;
  double x, y, z, vx, vy, vz;
  double phi, theta, psi, p, q, r;
  double T_cmd, tau1_cmd, tau2_cmd, tau3_cmd;
  double T_app, tau1_app, tau2_app, tau3_app;
  double w1, w2, w3, w4;
  double fx_ext, fy_ext, fz_ext;
  double u_c, v_c, w_c;
  double u_d, v_d, w_d, u_d_dot, v_d_dot, w_d_dot;
  double phi_d, theta_d, psi_d, phi_d_dot, theta_d_dot, psi_d_dot;
  double omega1_d, omega2_d, omega3_d, omega1_d_dot, omega2_d_dot, omega3_d_dot;
  double n_e, clearance;
  // Added columns (beyond the required set).
  double qw, qx, qy, qz;                      ///< attitude quaternion q_WB (exact replay)
  double phi_d_ddot, theta_d_ddot, psi_d_ddot;
  double T_nom, tau1_nom, tau2_nom, tau3_nom;  ///< u0 = beta + C terms
  double T_beta, tau1_beta, tau2_beta, tau3_beta;
  double T_A, tau1_A, tau2_A, tau3_A;          ///< AWC terms
  double Dz_T, Dz_tau1, Dz_tau2, Dz_tau3;      ///< deadzone commanded - achieved
  double w1_cmd, w2_cmd, w3_cmd, w4_cmd;       ///< commanded rotor speeds (signed sqrt)
  double any_sat;                              ///< 1 when some rotor command is clipped
  double T_model;                              ///< thrust used by the model derivatives
  double dist;                                 ///< distance travelled up to t [m]
  // Remark 1/2 occupancy (docs/design.md): regime 0 unsaturated, 1 sector (16)/(34), 2 Remark 1/2;
  // online_ok: 1 when the online condition (25)-(26) / (43)-(44) holds or is not needed.
  double sector_tau1, sector_tau2, sector_tau3, sector_T;
  double online_ok_tau1, online_ok_tau2, online_ok_tau3, online_ok_T;
};

struct TraceColumn {
  const char* name;
  double TraceRow::*member;
  const char* unit;
};

/// All columns in file order.
const std::vector<TraceColumn>& trace_columns();

using Trace = std::vector<TraceRow>;

}  // namespace awquad::sim
