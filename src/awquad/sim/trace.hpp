#pragma once
/// @file The trace: one row per control step, and the one place that defines each column
/// (schema in docs/trace.md).
///
/// Row k holds the state at t_k and the inputs held over [t_k, t_k + 1/control_rate).
/// SI units, world frame z down. Columns may be added, never renamed.
///
/// Column registry: AWQUAD_TRACE_COLUMNS below lists every column once, in file order, as
///     X(name, unit, group, value)
/// where `value` is an expression of the StepView `v` (sim/step_view.hpp). The columns
/// of the groups "reference" and "awc" but the deadzone Dz_* are the paper controller's
/// declared signals of the same names and units (control::paper_signals()), read by name from
/// whichever controller flew (StepView::paper_signal: 0 when it declares no signal of that
/// name). From that one list
/// come the TraceRow member `name`, the registry entry {name, unit, group, member, getter}
/// returned by trace_columns() and fill_trace_row(). Writers (CSV, .mat, HDF5, streamed) iterate
/// trace_columns(); a column is added by adding one line here (and a row in docs/trace.md).
/// Groups (trace_groups()) name sets of columns for selection, e.g. "state,rotors".
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "awquad/sim/step_view.hpp"

// clang-format off
#define AWQUAD_TRACE_COLUMNS(X) \
  X(t,            "s",       "time",     v.t) \
  X(x,            "m",       "state",    v.x.p_W.x()) \
  X(y,            "m",       "state",    v.x.p_W.y()) \
  X(z,            "m",       "state",    v.x.p_W.z()) \
  X(vx,           "m/s",     "state",    v.x.v_W.x()) \
  X(vy,           "m/s",     "state",    v.x.v_W.y()) \
  X(vz,           "m/s",     "state",    v.x.v_W.z()) \
  X(phi,          "rad",     "state",    v.Phi.x()) \
  X(theta,        "rad",     "state",    v.Phi.y()) \
  X(psi,          "rad",     "state",    v.Phi.z()) \
  X(p,            "rad/s",   "state",    v.x.omega_B.x()) \
  X(q,            "rad/s",   "state",    v.x.omega_B.y()) \
  X(r,            "rad/s",   "state",    v.x.omega_B.z()) \
  X(T_cmd,        "N",       "commands", v.actuators.u_cmd[0]) \
  X(tau1_cmd,     "N*m",     "commands", v.actuators.u_cmd[1]) \
  X(tau2_cmd,     "N*m",     "commands", v.actuators.u_cmd[2]) \
  X(tau3_cmd,     "N*m",     "commands", v.actuators.u_cmd[3]) \
  X(T_app,        "N",       "applied",  v.actuators.u_app[0]) \
  X(tau1_app,     "N*m",     "applied",  v.actuators.u_app[1]) \
  X(tau2_app,     "N*m",     "applied",  v.actuators.u_app[2]) \
  X(tau3_app,     "N*m",     "applied",  v.actuators.u_app[3]) \
  X(w1,           "rad/s",   "rotors",   v.actuators.w_app[0]) \
  X(w2,           "rad/s",   "rotors",   v.actuators.w_app[1]) \
  X(w3,           "rad/s",   "rotors",   v.actuators.w_app[2]) \
  X(w4,           "rad/s",   "rotors",   v.actuators.w_app[3]) \
  X(fx_ext,       "N",       "wind",     v.f_ext_W.x()) \
  X(fy_ext,       "N",       "wind",     v.f_ext_W.y()) \
  X(fz_ext,       "N",       "wind",     v.f_ext_W.z()) \
  X(u_c,          "m/s",     "guidance", v.guidance.vel_c_W.x()) \
  X(v_c,          "m/s",     "guidance", v.guidance.vel_c_W.y()) \
  X(w_c,          "m/s",     "guidance", v.guidance.vel_c_W.z()) \
  X(u_d,          "m/s",     "reference", v.paper_signal(control::paper_signal::u_d)) \
  X(v_d,          "m/s",     "reference", v.paper_signal(control::paper_signal::v_d)) \
  X(w_d,          "m/s",     "reference", v.paper_signal(control::paper_signal::w_d)) \
  X(u_d_dot,      "m/s^2",   "reference", v.paper_signal(control::paper_signal::u_d_dot)) \
  X(v_d_dot,      "m/s^2",   "reference", v.paper_signal(control::paper_signal::v_d_dot)) \
  X(w_d_dot,      "m/s^2",   "reference", v.paper_signal(control::paper_signal::w_d_dot)) \
  X(phi_d,        "rad",     "reference", v.paper_signal(control::paper_signal::phi_d)) \
  X(theta_d,      "rad",     "reference", v.paper_signal(control::paper_signal::theta_d)) \
  X(psi_d,        "rad",     "reference", v.paper_signal(control::paper_signal::psi_d)) \
  X(phi_d_dot,    "rad/s",   "reference", v.paper_signal(control::paper_signal::phi_d_dot)) \
  X(theta_d_dot,  "rad/s",   "reference", v.paper_signal(control::paper_signal::theta_d_dot)) \
  X(psi_d_dot,    "rad/s",   "reference", v.paper_signal(control::paper_signal::psi_d_dot)) \
  X(omega1_d,     "rad/s",   "reference", v.paper_signal(control::paper_signal::omega1_d)) \
  X(omega2_d,     "rad/s",   "reference", v.paper_signal(control::paper_signal::omega2_d)) \
  X(omega3_d,     "rad/s",   "reference", v.paper_signal(control::paper_signal::omega3_d)) \
  X(omega1_d_dot, "rad/s^2", "reference", v.paper_signal(control::paper_signal::omega1_d_dot)) \
  X(omega2_d_dot, "rad/s^2", "reference", v.paper_signal(control::paper_signal::omega2_d_dot)) \
  X(omega3_d_dot, "rad/s^2", "reference", v.paper_signal(control::paper_signal::omega3_d_dot)) \
  X(n_e,          "1",       "guidance", static_cast<double>(v.guidance.n_e)) \
  X(clearance,    "m",       "guidance", v.clearance_m) \
  X(qw,           "1",       "state",    v.x.q_WB.w()) \
  X(qx,           "1",       "state",    v.x.q_WB.x()) \
  X(qy,           "1",       "state",    v.x.q_WB.y()) \
  X(qz,           "1",       "state",    v.x.q_WB.z()) \
  X(phi_d_ddot,   "rad/s^2", "reference", v.paper_signal(control::paper_signal::phi_d_ddot)) \
  X(theta_d_ddot, "rad/s^2", "reference", v.paper_signal(control::paper_signal::theta_d_ddot)) \
  X(psi_d_ddot,   "rad/s^2", "reference", v.paper_signal(control::paper_signal::psi_d_ddot)) \
  X(T_nom,        "N",       "awc",      v.paper_signal(control::paper_signal::T_nom)) \
  X(tau1_nom,     "N*m",     "awc",      v.paper_signal(control::paper_signal::tau1_nom)) \
  X(tau2_nom,     "N*m",     "awc",      v.paper_signal(control::paper_signal::tau2_nom)) \
  X(tau3_nom,     "N*m",     "awc",      v.paper_signal(control::paper_signal::tau3_nom)) \
  X(T_beta,       "N",       "awc",      v.paper_signal(control::paper_signal::T_beta)) \
  X(tau1_beta,    "N*m",     "awc",      v.paper_signal(control::paper_signal::tau1_beta)) \
  X(tau2_beta,    "N*m",     "awc",      v.paper_signal(control::paper_signal::tau2_beta)) \
  X(tau3_beta,    "N*m",     "awc",      v.paper_signal(control::paper_signal::tau3_beta)) \
  X(T_A,          "N",       "awc",      v.paper_signal(control::paper_signal::T_A)) \
  X(tau1_A,       "N*m",     "awc",      v.paper_signal(control::paper_signal::tau1_A)) \
  X(tau2_A,       "N*m",     "awc",      v.paper_signal(control::paper_signal::tau2_A)) \
  X(tau3_A,       "N*m",     "awc",      v.paper_signal(control::paper_signal::tau3_A)) \
  X(Dz_T,         "N",       "awc",      v.actuators.deadzone[0]) \
  X(Dz_tau1,      "N*m",     "awc",      v.actuators.deadzone[1]) \
  X(Dz_tau2,      "N*m",     "awc",      v.actuators.deadzone[2]) \
  X(Dz_tau3,      "N*m",     "awc",      v.actuators.deadzone[3]) \
  X(w1_cmd,       "rad/s",   "rotors",   actuation::signed_sqrt(v.actuators.s_cmd[0])) \
  X(w2_cmd,       "rad/s",   "rotors",   actuation::signed_sqrt(v.actuators.s_cmd[1])) \
  X(w3_cmd,       "rad/s",   "rotors",   actuation::signed_sqrt(v.actuators.s_cmd[2])) \
  X(w4_cmd,       "rad/s",   "rotors",   actuation::signed_sqrt(v.actuators.s_cmd[3])) \
  X(any_sat,      "1",       "rotors",   v.actuators.any_rotor_saturated ? 1.0 : 0.0) \
  X(T_model,      "N",       "awc",      v.paper_signal(control::paper_signal::T_model)) \
  X(dist,         "m",       "state",    v.distance_m) \
  X(sector_tau1,  "1",       "regimes",  static_cast<double>(static_cast<int>(v.regimes.regime[1]))) \
  X(sector_tau2,  "1",       "regimes",  static_cast<double>(static_cast<int>(v.regimes.regime[2]))) \
  X(sector_tau3,  "1",       "regimes",  static_cast<double>(static_cast<int>(v.regimes.regime[3]))) \
  X(sector_T,     "1",       "regimes",  static_cast<double>(static_cast<int>(v.regimes.regime[0]))) \
  X(online_ok_tau1, "1",     "regimes",  v.regimes.online_ok[1] ? 1.0 : 0.0) \
  X(online_ok_tau2, "1",     "regimes",  v.regimes.online_ok[2] ? 1.0 : 0.0) \
  X(online_ok_tau3, "1",     "regimes",  v.regimes.online_ok[3] ? 1.0 : 0.0) \
  X(online_ok_T,  "1",       "regimes",  v.regimes.online_ok[0] ? 1.0 : 0.0)
// clang-format on

namespace awquad::sim {

/// One trace row: a double per column of AWQUAD_TRACE_COLUMNS, in file order.
struct TraceRow {
#define AWQUAD_TRACE_MEMBER(name, unit, group, value) double name;
  AWQUAD_TRACE_COLUMNS(AWQUAD_TRACE_MEMBER)
#undef AWQUAD_TRACE_MEMBER
};

/// A registry entry: everything a writer needs to know about one column.
struct TraceColumn {
  const char* name;
  double TraceRow::*member;              ///< where a TraceRow keeps it
  const char* unit;                      ///< SI unit; "1" for dimensionless and flags
  const char* group;                     ///< selection group (trace_groups())
  double (*get)(const StepView& v);      ///< its value in a step (== fill_trace_row's)
};

/// All columns in file order.
const std::vector<TraceColumn>& trace_columns();
/// The group names, in order of first appearance: time, state, commands, applied, rotors, wind,
/// guidance, reference, awc, regimes.
const std::vector<std::string>& trace_groups();
/// Indices into trace_columns() of a comma-separated list of column and group names (e.g.
/// "state,rotors,T_cmd"), in file order, without duplicates; "all" selects everything, and "t"
/// is always included. Throws InputError naming `field`, with did-you-mean, on an unknown name.
std::vector<std::size_t> select_trace_columns(std::string_view list,
                                              std::string_view field = "--trace-columns");

/// Writes every column of row from the step (all members; no allocation).
void fill_trace_row(TraceRow& row, const StepView& v);

using Trace = std::vector<TraceRow>;

}  // namespace awquad::sim
