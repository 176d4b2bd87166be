#include "awquad/sim/closed_loop.hpp"

#include <cmath>

#include "awquad/actuation/allocator.hpp"
#include "awquad/actuation/mixer.hpp"
#include "awquad/control/controller.hpp"
#include "awquad/design/sector.hpp"
#include "awquad/guidance/guidance.hpp"
#include "awquad/math/assert.hpp"
#include "awquad/model/rigid_body.hpp"

namespace awquad::sim {

const char* to_string(Outcome o) {
  switch (o) {
    case Outcome::Arrived: return "arrived";
    case Outcome::Timeout: return "timeout";
    case Outcome::Collision: return "collision";
    case Outcome::Diverged: return "diverged";
    case Outcome::Flipped: return "flipped";
    case Outcome::Interrupted: return "interrupted";
  }
  return "?";
}

namespace {

void fill_row(TraceRow& r, double t, const model::RigidBodyState& x, const Vec3& Phi,
              const control::ControlOutput& c, const actuation::ActuatorOutput& a,
              const Vec3& f_ext_W, const guidance::GuidanceCommand& gc, double clearance,
              double dist) {
  r.t = t;
  r.x = x.p_W.x(); r.y = x.p_W.y(); r.z = x.p_W.z();
  r.vx = x.v_W.x(); r.vy = x.v_W.y(); r.vz = x.v_W.z();
  r.phi = Phi.x(); r.theta = Phi.y(); r.psi = Phi.z();
  r.p = x.omega_B.x(); r.q = x.omega_B.y(); r.r = x.omega_B.z();
  r.T_cmd = a.u_cmd[0]; r.tau1_cmd = a.u_cmd[1]; r.tau2_cmd = a.u_cmd[2]; r.tau3_cmd = a.u_cmd[3];
  r.T_app = a.u_app[0]; r.tau1_app = a.u_app[1]; r.tau2_app = a.u_app[2]; r.tau3_app = a.u_app[3];
  r.w1 = a.w_app[0]; r.w2 = a.w_app[1]; r.w3 = a.w_app[2]; r.w4 = a.w_app[3];
  r.fx_ext = f_ext_W.x(); r.fy_ext = f_ext_W.y(); r.fz_ext = f_ext_W.z();
  r.u_c = gc.vel_c_W.x(); r.v_c = gc.vel_c_W.y(); r.w_c = gc.vel_c_W.z();
  r.u_d = c.vel_d_W.x(); r.v_d = c.vel_d_W.y(); r.w_d = c.vel_d_W.z();
  r.u_d_dot = c.vel_d_dot_W.x(); r.v_d_dot = c.vel_d_dot_W.y(); r.w_d_dot = c.vel_d_dot_W.z();
  r.phi_d = c.Phi_d.x(); r.theta_d = c.Phi_d.y(); r.psi_d = c.Phi_d.z();
  r.phi_d_dot = c.Phi_d_dot.x(); r.theta_d_dot = c.Phi_d_dot.y(); r.psi_d_dot = c.Phi_d_dot.z();
  r.omega1_d = c.omega_d_B.x(); r.omega2_d = c.omega_d_B.y(); r.omega3_d = c.omega_d_B.z();
  r.omega1_d_dot = c.omega_d_dot_B.x(); r.omega2_d_dot = c.omega_d_dot_B.y();
  r.omega3_d_dot = c.omega_d_dot_B.z();
  r.n_e = gc.n_e;
  r.clearance = clearance;
  r.qw = x.q_WB.w(); r.qx = x.q_WB.x(); r.qy = x.q_WB.y(); r.qz = x.q_WB.z();
  r.phi_d_ddot = c.Phi_d_ddot.x(); r.theta_d_ddot = c.Phi_d_ddot.y();
  r.psi_d_ddot = c.Phi_d_ddot.z();
  r.T_nom = c.u_nominal[0]; r.tau1_nom = c.u_nominal[1]; r.tau2_nom = c.u_nominal[2];
  r.tau3_nom = c.u_nominal[3];
  r.T_beta = c.beta[0]; r.tau1_beta = c.beta[1]; r.tau2_beta = c.beta[2]; r.tau3_beta = c.beta[3];
  r.T_A = c.u_awc[0]; r.tau1_A = c.u_awc[1]; r.tau2_A = c.u_awc[2]; r.tau3_A = c.u_awc[3];
  r.Dz_T = a.deadzone[0]; r.Dz_tau1 = a.deadzone[1]; r.Dz_tau2 = a.deadzone[2];
  r.Dz_tau3 = a.deadzone[3];
  r.w1_cmd = actuation::signed_sqrt(a.s_cmd[0]); r.w2_cmd = actuation::signed_sqrt(a.s_cmd[1]);
  r.w3_cmd = actuation::signed_sqrt(a.s_cmd[2]); r.w4_cmd = actuation::signed_sqrt(a.s_cmd[3]);
  r.any_sat = a.any_rotor_saturated ? 1.0 : 0.0;
  r.T_model = c.thrust_model_N;
  r.dist = dist;
}

// Regimes and online conditions of one control step, per channel [T, tau1, tau2, tau3].
struct StepRegimes {
  design::Regime regime[4] = {design::Regime::Unsaturated, design::Regime::Unsaturated,
                              design::Regime::Unsaturated, design::Regime::Unsaturated};
  bool online_ok[4] = {true, true, true, true};
};

StepRegimes classify_step(const Scenario& sc, const CaseSpec& cs, const Vec3& Phi,
                          const control::ControlOutput& co, const actuation::ActuatorOutput& act) {
  StepRegimes s;
  // Without a clipped rotor the deadzone is zero (up to the rounding of M M^-1).
  if (!cs.saturation || !act.any_rotor_saturated) return s;
  const control::Gains& G = sc.controller.gains;
  const double awc = cs.awc ? 1.0 : 0.0;  // without AWC the error dynamics have K_a = 0
  for (int ch = 0; ch < 4; ++ch) {
    const double shifted = act.u_app[ch] - co.beta[ch];  // sat(. ) in the coordinates of (10)/(28)
    const double dz = act.deadzone[ch];
    if (!std::isfinite(shifted) || !std::isfinite(dz)) {
      s.regime[ch] = design::Regime::Remark;
      s.online_ok[ch] = false;
      continue;
    }
    s.regime[ch] = design::classify_sector(shifted, dz);  // (16) / (34)
    if (s.regime[ch] != design::Regime::Remark) continue;
    if (ch == 0) {  // Remark 2: (43)-(44) with d = c_phi c_theta Dz
      const double d = std::cos(Phi.x()) * std::cos(Phi.y()) * dz;
      s.online_ok[ch] = design::online_condition_thrust(co.e_w, d, G.K_w, awc * G.K_abar,
                                                        sc.vehicle.mass_kg)
                            .status == design::OnlineCondition::Status::Feasible;
    } else {  // Remark 1: (25)-(26)
      s.online_ok[ch] = design::online_condition_attitude(co.e_omega_B[ch - 1], dz,
                                                          G.K_omega[ch - 1], awc * G.K_a[ch - 1])
                            .status == design::OnlineCondition::Status::Feasible;
    }
  }
  return s;
}

// Step counts behind RegimeStats (exact; converted to seconds at the end of the run).
struct RegimeCounts {
  long unsat[4] = {}, sector[4] = {}, remark[4] = {}, failed[4] = {}, any_remark = 0;
};

void accumulate(RegimeCounts& n, RegimeStats& R, const StepRegimes& s, double t) {
  bool any_remark = false, any_fail = false;
  for (int ch = 0; ch < 4; ++ch) {
    switch (s.regime[ch]) {
      case design::Regime::Unsaturated: ++n.unsat[ch]; break;
      case design::Regime::Sector: ++n.sector[ch]; break;
      case design::Regime::Remark: ++n.remark[ch]; any_remark = true; break;
    }
    if (!s.online_ok[ch]) {
      ++n.failed[ch];
      any_fail = true;
    }
  }
  if (any_remark) {
    ++n.any_remark;
    if (!R.first_remark_s) R.first_remark_s = t;
  }
  if (any_fail && !R.first_online_failure_s) R.first_online_failure_s = t;
}

void finalize(const RegimeCounts& n, RegimeStats& R, double dt_c) {
  for (int ch = 0; ch < 4; ++ch) {
    R.unsaturated_s[ch] = static_cast<double>(n.unsat[ch]) * dt_c;
    R.sector_s[ch] = static_cast<double>(n.sector[ch]) * dt_c;
    R.remark_s[ch] = static_cast<double>(n.remark[ch]) * dt_c;
    R.online_failed_s[ch] = static_cast<double>(n.failed[ch]) * dt_c;
  }
  R.any_remark_s = static_cast<double>(n.any_remark) * dt_c;
}

bool state_finite(const model::RigidBodyState& x) {
  return x.p_W.allFinite() && x.v_W.allFinite() && x.omega_B.allFinite() &&
         x.q_WB.coeffs().allFinite();
}

}  // namespace

RunResult run_case(const Scenario& sc, const CaseSpec& cs, const RunOptions& opt) {
  const SimulationSettings& S = sc.simulation;
  const double dt_c = S.control_dt();
  const int nsub = S.substeps();
  const double dt = dt_c / nsub;  // exactly commensurate with the control period
  const long n_steps = S.control_steps();

  RunResult res;
  res.case_spec = cs;
  RunMetrics& M = res.metrics;

  // ---- start-up: every buffer is sized here; the loop below allocates nothing. ----
  const world::World world(sc.obstacles);
  const world::RangeSensor sensor(sc.sensor);
  // With an allocator other than clip the exact AWC loop has no solver: close it with the
  // one-sample delay (docs/models.md).
  control::ControllerConfig ccfg = sc.controller;
  if (cs.allocation != actuation::AllocationStrategy::Clip)
    ccfg.awc_loop = control::AwcLoop::OneSampleDelay;
  control::Controller ctrl(sc.vehicle, ccfg, dt_c, cs.awc, cs.saturation);
  const actuation::Mixer& mixer = ctrl.mixer();
  const actuation::AllocationConfig alloc{cs.allocation, sc.px4_yaw_headroom};
  std::vector<Vec3> hits_B, points_W, points_B;
  hits_B.reserve(sensor.ray_count());
  points_W.reserve(sensor.ray_count());
  points_B.reserve(sensor.ray_count());
  if (opt.record_trace) res.trace.reserve(static_cast<std::size_t>(n_steps) + 1);

  // Optional non-ideal parts and disturbances (docs/models.md); each is skipped when off.
  const bool rotor_lag = sc.rotor.enabled();
  model::RotorDynamics rotors(sc.rotor, Vec4::Constant(sc.vehicle.hover_rotor_speed()));
  world::DrydenTurbulence turbulence(sc.turbulence, dt_c);
  world::RangeNoise range_noise(sc.range_noise);
  world::StateNoise state_noise(sc.state_noise);
  const model::DragConfig* drag = sc.drag.enabled() ? &sc.drag : nullptr;
  std::uint64_t scan_index = 0;

  model::RigidBodyState x;
  x.p_W = sc.start_W;
  x.q_WB = quaternion_from_euler(sc.start_euler);
  ctrl.reset(x);

  const double scan_period = 1.0 / sc.sensor.rate_hz;
  const double far_m = sc.guidance.outer_axes_m.maxCoeff();
  const double far_sq = far_m * far_m * (1.0 + 1e-9);
  double next_scan_t = 0.0;
  double dist = 0.0;
  double last_thrust_N = sc.vehicle.mass_kg * sc.vehicle.gravity;
  long saturated_steps = 0;
  RegimeCounts regime_counts;
  M.min_clearance_m = INFINITY;
  bool ended = false;

  for (long k = 0; k <= n_steps && !ended; ++k) {
    const double t = static_cast<double>(k) * dt_c;
    const Mat3 R_WB = x.R_WB();
    const Vec3 Phi = euler_from_rotation(R_WB);

    // Faults at t_k end the run; the row at t_k is still recorded.
    const double clearance = world.signed_distance(x.p_W);
    M.min_clearance_m = std::min(M.min_clearance_m, clearance);
    std::optional<Outcome> fault;
    if (opt.stop_requested && (k & 255) == 0 && opt.stop_requested->load(std::memory_order_relaxed))
      fault = Outcome::Interrupted;
    else if (!state_finite(x) || x.v_W.norm() > S.max_speed_m_s ||
        x.omega_B.norm() > S.max_rate_rad_s || (x.p_W - sc.start_W).norm() > S.max_distance_m)
      fault = Outcome::Diverged;
    else if (clearance < S.collision_radius_m)
      fault = Outcome::Collision;
    else if (std::abs(R_WB(2, 2)) < 1e-12 || R_WB(2, 2) < 0.0 ||
             std::abs(Phi.x()) >= M_PI / 2 || std::abs(Phi.y()) >= M_PI / 2)
      fault = Outcome::Flipped;
    const double goal_dist = (x.p_W - sc.goal_W).norm();
    if (!M.arrival_time_s && goal_dist <= S.arrival_radius_m) {
      M.arrival_time_s = t;
      M.distance_at_arrival_m = dist;
    }

    // What the vehicle knows of itself: the true state, or a noisy measurement of it.
    const model::RigidBodyState x_meas = sc.state_noise.enabled() ? state_noise.measure(x) : x;
    const Mat3 R_meas = sc.state_noise.enabled() ? x_meas.R_WB() : R_WB;

    // Sensing at its own rate (rays cast from the true pose); hits are kept in W using the
    // vehicle's own pose estimate and re-expressed in B at every step.
    if (t + 1e-12 >= next_scan_t) {
      sensor.scan(world, x.p_W, R_WB, hits_B);
      if (sc.range_noise.enabled()) range_noise.apply(hits_B, scan_index);
      ++scan_index;
      points_W.clear();
      for (const Vec3& h : hits_B) points_W.push_back(x_meas.p_W + R_meas * h);
      next_scan_t += scan_period;
    }
    // Only points that can lie in the outer ellipsoid E_o matter to (48): a point farther than
    // its largest semi-axis is outside whatever the attitude (the margin covers rounding), so
    // the guidance result is bit-identical and far points are not re-expressed.
    points_B.clear();
    for (const Vec3& P : points_W) {
      const Vec3 d = P - x_meas.p_W;
      if (d.squaredNorm() > far_sq) continue;
      points_B.push_back(R_meas.transpose() * d);
    }

    // Guidance (45) -> controller (9), (27) -> rotors (54), (55).
    Vec3 f_ext_W = sc.wind.force_W(t);
    Vec3 wind_velocity_W = Vec3::Zero();
    if (sc.turbulence.enabled) wind_velocity_W += turbulence.step();
    if (sc.gust_1cos.enabled) {
      if (sc.gust_1cos.acts_as == world::OneCosineGust::ActsAs::Force)
        f_ext_W += sc.gust_1cos.force_W(t);
      else
        wind_velocity_W += sc.gust_1cos.velocity_W(t);
    }
    guidance::GuidanceCommand gc;
    control::ControlOutput co;
    actuation::ActuatorOutput act;
    if (!fault) {
      gc = guidance::velocity_command_eq45(sc.guidance, x_meas.p_W, R_meas, sc.goal_W, points_B);
      // Ideal accelerometer: the plant's acceleration under the thrust last applied and the wind.
      const Vec3 accel_W =
          model::translational_acceleration_eq3(sc.vehicle, R_WB, last_thrust_N, f_ext_W);
      co = ctrl.step(x_meas, gc.vel_c_W, accel_W);
      act = (cs.saturation && cs.allocation != actuation::AllocationStrategy::Clip)
                ? actuation::apply_allocation(mixer, alloc, co.u_cmd)
                : mixer.apply(co.u_cmd, cs.saturation);
      ctrl.commit(act);
      last_thrust_N = act.u_app[0];
    }
    if (act.any_rotor_saturated) ++saturated_steps;
    for (int i = 0; i < 4; ++i) {
      M.peak_rotor_speed = std::max(M.peak_rotor_speed, std::abs(act.w_app[i]));
      M.peak_rotor_speed_cmd =
          std::max(M.peak_rotor_speed_cmd, std::abs(actuation::signed_sqrt(act.s_cmd[i])));
    }
    const StepRegimes sr = classify_step(sc, cs, Phi, co, act);
    // Each control interval [t_k, t_k+1) counts once; the final row has no interval after it.
    if (!fault && k < n_steps) accumulate(regime_counts, M.regimes, sr, t);
    if (opt.record_trace || opt.on_row) {
      TraceRow row_filled;
      TraceRow& row = opt.record_trace ? res.trace.emplace_back() : row_filled;
      fill_row(row, t, x, Phi, co, act, f_ext_W, gc, clearance, dist);
      double* regime_cols[4] = {&row.sector_T, &row.sector_tau1, &row.sector_tau2, &row.sector_tau3};
      double* ok_cols[4] = {&row.online_ok_T, &row.online_ok_tau1, &row.online_ok_tau2,
                            &row.online_ok_tau3};
      for (int ch = 0; ch < 4; ++ch) {
        *regime_cols[ch] = static_cast<double>(static_cast<int>(sr.regime[ch]));
        *ok_cols[ch] = sr.online_ok[ch] ? 1.0 : 0.0;
      }
      if (opt.on_row) opt.on_row(row);
    }
    M.control_steps = k + 1;
    M.end_time_s = t;
    M.final_goal_distance_m = goal_dist;
    if (fault) {
      M.outcome = *fault;
      ended = true;
      break;
    }
    if (k == n_steps || (S.stop_at_arrival && M.arrival_time_s)) break;

    // Plant: RK4 substeps with the inputs held over the control period.
    model::PlantInput u{act.u_app[0], act.u_app.tail<3>(), f_ext_W, drag, wind_velocity_W};
    for (int s = 0; s < nsub; ++s) {
      if (rotor_lag) {
        // The rotors approach the allocated speeds; the plant sees their state at the start of
        // the substep, held over it (eq. 55: u_app = M s; docs/models.md section 2).
        const Vec4 u_rotor = mixer.M() * rotors.s_rad2_s2();
        u.thrust_N = u_rotor[0];
        u.tau_B = u_rotor.tail<3>();
        rotors.step(act.w_app, dt);
      }
      const double speed0 = x.v_W.norm();
      x = model::rk4_step(sc.vehicle, x, u, dt);
      dist += 0.5 * (speed0 + x.v_W.norm()) * dt;  // trapezoid on |v|
    }
  }
  M.distance_m = dist;
  finalize(regime_counts, M.regimes, dt_c);
  if (!ended) M.outcome = M.arrival_time_s ? Outcome::Arrived : Outcome::Timeout;
  M.saturated_percent = 100.0 * static_cast<double>(saturated_steps) /
                        static_cast<double>(std::max<long>(M.control_steps, 1));
  return res;
}

}  // namespace awquad::sim
