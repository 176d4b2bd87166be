#include "awquad/sim/closed_loop.hpp"

#include <algorithm>
#include <cmath>
#include <string_view>

#include "awquad/actuation/allocator.hpp"
#include "awquad/actuation/mixer.hpp"
#include "awquad/control/controller_registry.hpp"
#include "awquad/design/conditions.hpp"
#include "awquad/guidance/guidance.hpp"
#include "awquad/math/assert.hpp"
#include "awquad/model/rigid_body.hpp"
#include "awquad/model/rotor_dynamics.hpp"
#include "awquad/sim/near_points.hpp"
#include "awquad/world/noise.hpp"
#include "awquad/world/range_sensor.hpp"
#include "awquad/world/turbulence.hpp"

namespace awquad::sim {

const char* to_string(Outcome o) {
  switch (o) {
    case Outcome::Arrived: return "arrived";
    case Outcome::Timeout: return "timeout";
    case Outcome::Collision: return "collision";
    case Outcome::Diverged: return "diverged";
    case Outcome::Flipped: return "flipped";
    case Outcome::Stalled: return "stalled";
    case Outcome::Interrupted: return "interrupted";
  }
  return "?";
}

namespace {

/// The regimes of step v from the paper controller's signals beta, e_w and e_omega (zero for
/// a controller that declares none of those names).
StepRegimes classify_step(const Scenario& sc, const CaseSpec& cs, const StepView& v) {
  namespace ps = control::paper_signal;
  const actuation::ActuatorOutput& act = v.actuators;
  const Vec3& Phi = v.Phi;
  StepRegimes s;
  // Without a clipped rotor the deadzone is zero (up to the rounding of M M^-1).
  if (!cs.saturation || !act.any_rotor_saturated) return s;
  const control::Gains& G = sc.controller.gains;
  const double awc = cs.awc ? 1.0 : 0.0;  // without AWC the error dynamics have K_a = 0
  for (int ch = 0; ch < 4; ++ch) {
    // sat(. ) in the coordinates of (10)/(28)
    const double shifted =
        act.u_app[ch] - v.paper_signal(ps::T_beta + static_cast<std::size_t>(ch));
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
      s.online_ok[ch] = design::online_condition_thrust(v.paper_signal(ps::e_w), d, G.K_w,
                                                        awc * G.K_abar, sc.vehicle.mass_kg)
                            .status == design::OnlineCondition::Status::Feasible;
    } else {  // Remark 1: (25)-(26)
      s.online_ok[ch] = design::online_condition_attitude(
                            v.paper_signal(ps::e_omega1 + static_cast<std::size_t>(ch - 1)), dz,
                            G.K_omega[ch - 1], awc * G.K_a[ch - 1])
                            .status == design::OnlineCondition::Status::Feasible;
    }
  }
  return s;
}

bool state_finite(const model::RigidBodyState& x) {
  // y - y is 0 for a finite y and NaN for an infinite or NaN one; a sum of zeros is 0 and a
  // sum holding a NaN is NaN. One branch-free pass instead of four early-out scans.
  const Vec3 z = (x.p_W - x.p_W) + (x.v_W - x.v_W) + (x.omega_B - x.omega_B);
  const Eigen::Vector4d zq = x.q_WB.coeffs() - x.q_WB.coeffs();
  return z.sum() + zq.sum() == 0.0;
}

}  // namespace

PaperSignalSlots PaperSignalSlots::of(std::span<const control::SignalSpec> declared) {
  AWQUAD_ASSERT(declared.size() <= control::kMaxControlSignals,
                "a controller declares more than kMaxControlSignals signals");
  PaperSignalSlots p;
  const auto paper = control::paper_signals();
  for (std::size_t i = 0; i < paper.size(); ++i) {
    p.slot[i] = -1;
    for (std::size_t j = 0; j < declared.size(); ++j) {
      if (std::string_view(declared[j].name) != paper[i].name) continue;
      AWQUAD_ASSERT(std::string_view(declared[j].unit) == paper[i].unit,
                    "a controller's signal has a paper signal's name but another unit");
      p.slot[i] = static_cast<int>(j);
      break;
    }
  }
  return p;
}

bool exact_awc_loop_applies(const CaseSpec& cs, int rotor_count) {
  // "clip" is the built-in ClipAllocator (a registered name cannot be replaced); without
  // saturation the case's allocator is the UnsaturatedAllocator, whose deadzone is zero. The
  // exact solve inverts the square M of a quadrotor.
  return rotor_count == model::kQuadRotorCount &&
         (!cs.saturation || cs.allocation == actuation::kPaperAllocation);
}

// ---- the immutable part: chosen once at construction ----
struct ClosedLoop::Model {
  Model(const Scenario& s, const CaseSpec& c)
      : sc(s), cs(c), world(sc.obstacles), sensor(sc.sensor), mixer(sc.vehicle),
        allocator(actuation::make_allocator(actuation::AllocatorContext{mixer, sc.px4_yaw_headroom},
                                            cs.allocation, cs.saturation)),
        control_dt(sc.simulation.control_dt()), substeps(sc.simulation.substeps()),
        control_steps(sc.simulation.control_steps()), noisy_state(sc.state_noise.enabled()),
        range_noise(sc.range_noise.enabled()), rotor_dynamics(sc.rotor.enabled()),
        faulted(!sc.faults.empty()), drag(sc.drag.enabled() ? &sc.drag : nullptr) {}
  const Scenario sc;
  const CaseSpec cs;
  const world::World world;
  const world::RangeSensor sensor;
  const actuation::Mixer mixer;
  const std::unique_ptr<const actuation::Allocator> allocator;
  // The timing of sc.simulation, computed once (not per step).
  const double control_dt;  ///< SimulationSettings::control_dt() [s]
  const int substeps;       ///< SimulationSettings::substeps()
  const long control_steps; ///< SimulationSettings::control_steps()
  // The enabled() tests of sc's models, evaluated once (sc is immutable).
  const bool noisy_state;     ///< sc.state_noise.enabled()
  const bool range_noise;     ///< sc.range_noise.enabled()
  const bool rotor_dynamics;  ///< sc.rotor.enabled()
  const bool faulted;         ///< some [[faults]]: the plant's rotors differ from the model's
  const model::DragConfig* const drag;  ///< &sc.drag when sc.drag.enabled(), else nullptr

  /// What the case's controller is built from.
  control::ControllerContext controller_context() const {
    return {sc.vehicle,
            mixer,
            control_dt,
            cs.saturation,
            cs.awc,
            exact_awc_loop_applies(cs, mixer.rotor_count()),
            cs.antiwindup_scheme()};
  }
  /// The scenario's controller ([controller] kind) for this case.
  std::unique_ptr<control::Controller> make_controller() const {
    const auto& e = control::controller_registry().find("controller.kind", sc.controller_choice.kind);
    const PartParams params = sc.controller_params();
    std::unique_ptr<control::Controller> c = e.make(controller_context(), {sc.controller, params});
    AWQUAD_ASSERT(c != nullptr, "a controller factory returned no controller");
    return c;
  }
  /// The scenario's guidance ([guidance] kind).
  std::unique_ptr<guidance::Guidance> make_guidance() const {
    const auto& e = guidance::guidance_registry().find("guidance.kind", sc.guidance_choice.kind);
    const PartParams params = sc.guidance_params();
    std::unique_ptr<guidance::Guidance> g =
        e.make({sc.guidance, control_dt, params, sc.start_W, sc.goal_W, sc.vehicle.gravity,
                sc.simulation.collision_radius_m});
    AWQUAD_ASSERT(g != nullptr, "a guidance factory returned no guidance");
    return g;
  }
};

// ---- the mutable part: everything reset() restores ----
struct ClosedLoop::State {
  explicit State(const Model& m)
      : rotors(m.sc.rotor, m.mixer.rotor_count(), m.sc.vehicle.hover_rotor_speed()),
        turbulence(m.sc.turbulence, m.sc.simulation.control_dt()),
        range_noise(m.sc.range_noise),
        state_noise(m.sc.state_noise) {
    hits_B.reserve(m.sensor.ray_count());
    points_W.reserve(m.sensor.ray_count());
    points_B.reserve(m.sensor.ray_count());
    near.reserve(m.sensor.ray_count());
    scan_work.reserve(m.sensor.ray_count(), m.world.obstacles().size());
    nearest.candidates.reserve(m.world.obstacles().size());
  }
  control::ControlInput control_in;
  model::RotorDynamics rotors;
  world::DrydenTurbulence turbulence;
  world::RangeNoise range_noise;
  world::StateNoise state_noise;
  std::vector<Vec3> hits_B, points_W, points_B;
  NearPoints near;  ///< the points of points_W the guidance may see from near here
  world::RangeSensor::Workspace scan_work;  ///< the scan's arrays, sized at start-up
  std::uint64_t scan_index = 0;
  double next_scan_t = 0.0;
  double dist = 0.0;
  world::World::NearestCache nearest;  ///< the obstacles that can be nearest near here
  double speed_m_s = 0.0;  ///< |v_W| of the loop's state (kept with it: computed once)
  double last_thrust_N = 0.0;
  // With [[faults]]: each rotor's effectiveness over this control period [-], and the thrust
  // and torques the plant gets from the allocated speeds, M diag(eta) s_app [N, N m].
  RotorVec eta = RotorVec::Ones();
  Vec4 u_plant = Vec4::Zero();
  StallDetector stall;  ///< [stall], when enabled
  // With state noise: the measured state and its attitude at this step.
  model::RigidBodyState x_meas;
  Mat3 R_meas = Mat3::Identity();
  Vec3 Phi_meas = Vec3::Zero();
};

ClosedLoop::ClosedLoop(const Scenario& sc, const CaseSpec& cs, const LoopOptions& opt)
    : model_(std::make_unique<Model>(sc, cs)), opt_(opt) {
  owned_ctrl_ = model_->make_controller();
  ctrl_ = owned_ctrl_.get();
  paper_slots_ = PaperSignalSlots::of(ctrl_->signals());
  guidance_ = model_->make_guidance();
  reset();
}

ClosedLoop::ClosedLoop(const Scenario& sc, const CaseSpec& cs, control::Controller& controller,
                       const LoopOptions& opt)
    : model_(std::make_unique<Model>(sc, cs)), ctrl_(&controller), opt_(opt) {
  paper_slots_ = PaperSignalSlots::of(ctrl_->signals());
  guidance_ = model_->make_guidance();
  reset();
}

ClosedLoop::~ClosedLoop() = default;

const Scenario& ClosedLoop::scenario() const { return model_->sc; }
const CaseSpec& ClosedLoop::case_spec() const { return model_->cs; }
const actuation::Mixer& ClosedLoop::mixer() const { return model_->mixer; }
const RunMetrics& ClosedLoop::metrics() const {
  // Before the first step of a run the observers still hold the last run's figures.
  metrics_ = started_ ? metrics_obs_.metrics() : RunMetrics{};
  if (started_) metrics_.regimes = regime_obs_.stats();
  metrics_.outcome = outcome_;
  metrics_.antiwindup = ctrl_->antiwindup_applied();
  metrics_.paper_controller = dynamic_cast<const control::AwcController*>(ctrl_) != nullptr;
  return metrics_;
}
double ClosedLoop::time() const {
  return static_cast<double>(k_) * model_->control_dt;
}

void ClosedLoop::add_observer(StepObserver& obs) { observers_.push_back(&obs); }

void ClosedLoop::reset() {
  const Scenario& sc = model_->sc;
  model::RigidBodyState x0;
  x0.p_W = sc.start_W;
  x0.v_W = sc.start_v_W;
  x0.q_WB = quaternion_from_euler(sc.start_euler);
  x0.omega_B = sc.start_omega_B;
  set_state(x0);
}

void ClosedLoop::set_state(const model::RigidBodyState& x0_in,
                           const std::optional<RotorVec>& w0_rad_s) {
  const Scenario& sc = model_->sc;
  st_ = std::make_unique<State>(*model_);
  st_->last_thrust_N = sc.vehicle.mass_kg * sc.vehicle.gravity;
  for (StepView& v : views_) {
    v = StepView{};
    v.signals = ctrl_->signals();
    v.paper_slots = &paper_slots_;
  }
  view_i_ = 1;  // last_step(): zeros
  state_i_ = 0;
  model::RigidBodyState& x0 = views_[state_i_].x;
  AWQUAD_ASSERT(std::abs(x0_in.q_WB.squaredNorm() - 1.0) < 1e-9,
                "ClosedLoop::set_state: q_WB is not a unit quaternion");
  x0 = x0_in;  // not renormalised: reset()'s start is quaternion_from_euler's, bit for bit
  if (w0_rad_s) {
    st_->rotors.reset(*w0_rad_s);
    st_->last_thrust_N = model_->mixer.channels(w0_rad_s->cwiseAbs().cwiseProduct(*w0_rad_s))[0];
  }
  st_->speed_m_s = x0.v_W.norm();
  ctrl_->reset(x0);
  guidance_->reset();
  outcome_ = Outcome::Timeout;
  k_ = 0;
  started_ = false;
  done_ = false;
}

void ClosedLoop::start_observers() {
  const Scenario& sc = model_->sc;
  RunInfo info;
  info.scenario = &sc;
  info.case_spec = &model_->cs;
  info.max_rows = sc.simulation.control_steps() + 1;
  info.control_dt_s = sc.simulation.control_dt();
  metrics_obs_.on_start(info);
  regime_obs_.on_start(info);
  for (StepObserver* o : observers_) o->on_start(info);
  started_ = true;
}

// ---- the phases of one step, in the order step() runs them ----
// Each is called once per step from step() alone and is forced inline, with the model, state,
// t_k and attitude passed in: the step stays one function to the compiler (about 5
// instructions per step more than the unsplit step; docs/performance.md), named phases to
// the reader.

/// Phase 1, faults at t_k: the progress counter and the stop poll (every 256 steps), then
/// divergence (state not finite, speed, rate, distance from the start), collision (clearance
/// to the obstacles and the ground below collision_radius), flip (R_WB(2,2) <= 0 or a Euler
/// angle at +-pi/2) and stall ([stall]). Writes the clearance, goal and path distances and the
/// fault into v. A fault ends the run; the row at t_k is still recorded.
[[gnu::always_inline]] inline std::optional<Outcome> ClosedLoop::detect_fault(
    const Model& md, State& s, StepView& v, long k, double t, const Mat3& R_WB, const Vec3& Phi) {
  const Scenario& sc = md.sc;
  const SimulationSettings& S = sc.simulation;
  const model::RigidBodyState& x = v.x;
  double clearance = md.world.signed_distance(x.p_W, s.nearest);  // bit for bit signed_distance(p)
  if (sc.ground.enabled) clearance = std::min(clearance, sc.ground.clearance_m(x.p_W));
  const double goal_distance = (x.p_W - sc.goal_W).norm();
  std::optional<Outcome> fault;
  if (opt_.steps_done && (k & 255) == 0 && k > 0) opt_.steps_done->fetch_add(256, std::memory_order_relaxed);
  if (opt_.stop_requested && (k & 255) == 0 && opt_.stop_requested->load(std::memory_order_relaxed))
    fault = Outcome::Interrupted;
  else if (!state_finite(x) || s.speed_m_s > S.max_speed_m_s ||
           x.omega_B.norm() > S.max_rate_rad_s || (x.p_W - sc.start_W).norm() > S.max_distance_m)
    fault = Outcome::Diverged;
  else if (clearance < S.collision_radius_m)
    fault = Outcome::Collision;
  else if (std::abs(R_WB(2, 2)) < 1e-12 || R_WB(2, 2) < 0.0 || std::abs(Phi.x()) >= M_PI / 2 ||
           std::abs(Phi.y()) >= M_PI / 2)
    fault = Outcome::Flipped;
  else if (sc.stall.enabled && !metrics_obs_.arrival_time_s() &&
           goal_distance > S.arrival_radius_m &&
           s.stall.update(t, goal_distance, x.p_W, sc.stall, S.arrival_radius_m))
    fault = Outcome::Stalled;
  v.clearance_m = clearance;
  v.goal_distance_m = goal_distance;
  v.distance_m = s.dist;
  v.fault = fault;
  return fault;
}

/// Phase 2, sense: what the vehicle knows of itself (the true state, or a noisy measurement
/// of it: without state noise nothing is copied), a range scan when one is due (rays cast from
/// the true pose at the sensor's own rate; hits kept in W using the vehicle's own pose
/// estimate), and the points that can lie in the outer ellipsoid E_o of (48) re-expressed in B.
[[gnu::always_inline]] inline ClosedLoop::Sensed ClosedLoop::sense(const Model& md, State& s,
                                                                   const StepView& v, double t,
                                                                   const Mat3& R_WB) {
  const model::RigidBodyState& x = v.x;
  const bool noisy_state = md.noisy_state;
  if (noisy_state) {
    s.x_meas = s.state_noise.measure(x);
    s.R_meas = s.x_meas.R_WB();
  }
  const model::RigidBodyState& x_meas = noisy_state ? s.x_meas : x;
  const Mat3& R_meas = noisy_state ? s.R_meas : R_WB;

  if (t + 1e-12 >= s.next_scan_t) {
    md.sensor.scan(md.world, x.p_W, R_WB, s.hits_B, s.scan_work);
    if (md.range_noise) s.range_noise.apply(s.hits_B, s.scan_index);
    ++s.scan_index;
    s.points_W.clear();
    for (const Vec3& h : s.hits_B) s.points_W.push_back(x_meas.p_W + R_meas * h);
    s.next_scan_t += 1.0 / md.sc.sensor.rate_hz;
    s.near.invalidate();
  }
  // Only points that can lie in E_o matter to (48): a point farther than its largest
  // semi-axis is outside whatever the attitude (the margin covers rounding), so the guidance
  // result is bit-identical and far points are not re-expressed. The test runs over the
  // points that can pass it near here (NearPoints: the same points pass).
  const double far_m = guidance_->sensing_radius_m();
  points_in_body(s.near.candidates(s.points_W, x_meas.p_W, far_m), x_meas.p_W, R_meas, far_m,
                 s.points_B);
  return {x_meas, R_meas};
}

/// Phase 3, disturbances held over the control period: the constant wind force, the Dryden
/// turbulence velocity ([turbulence]) and the 1-cosine gust ([gust_1cos], as a force or as
/// a wind velocity); written into v (f_ext_W [N], wind_velocity_W [m/s]).
[[gnu::always_inline]] inline void ClosedLoop::disturb(const Model& md, State& s, StepView& v,
                                                       double t) {
  const Scenario& sc = md.sc;
  Vec3 f_ext_W = sc.wind.force_W(t);
  Vec3 wind_velocity_W = Vec3::Zero();
  if (sc.turbulence.enabled) wind_velocity_W += s.turbulence.step();
  if (sc.gust_1cos.enabled) {
    if (sc.gust_1cos.acts_as == world::OneCosineGust::ActsAs::Force)
      f_ext_W += sc.gust_1cos.force_W(t);
    else
      wind_velocity_W += sc.gust_1cos.velocity_W(t);
  }
  v.f_ext_W = f_ext_W;
  v.wind_velocity_W = wind_velocity_W;
}

/// Phase 4, guide: the velocity command (45) from the measured pose and velocity, the goal and
/// the obstacle points in B (the scenario's [guidance] kind), into v.guidance.
[[gnu::always_inline]] inline void ClosedLoop::guide(const Model& md, State& s, StepView& v,
                                                     double t, const Sensed& m) {
  guidance_->command({t, m.x.p_W, m.R_WB, md.sc.goal_W, s.points_B, &m.x.v_W}, v.guidance);
}

/// Phase 5, control: the ideal accelerometer, i.e. the plant's own acceleration at t_k (its
/// eq. (3) with the wind, the drag and the thrust it sees now: the rotors' state with rotor
/// dynamics (55), else the thrust applied over the last period), then the controller's
/// thrust and torques (9), (27) from the guidance command and the measured state, into
/// v.control.
[[gnu::always_inline]] inline void ClosedLoop::control(const Model& md, State& s, StepView& v,
                                                       double t, const Sensed& m, const Mat3& R_WB,
                                                       const Vec3& Phi) {
  const double thrust_now_N =
      !md.rotor_dynamics ? s.last_thrust_N
      : md.faulted       ? md.mixer.channels(s.eta.cwiseProduct(s.rotors.s_rad2_s2()))[0]
                         : md.mixer.channels(s.rotors.s_rad2_s2())[0];
  v.accel_meas_W = model::plant_acceleration_W(
      md.sc.vehicle, v.x, R_WB,
      {thrust_now_N, Vec3::Zero(), v.f_ext_W, md.drag, v.wind_velocity_W});
  control::ControlInput& in = s.control_in;
  in.t_s = t;
  in.x = m.x;
  in.vel_c_W = v.guidance.vel_c_W;
  in.accel_meas_W = v.accel_meas_W;
  // The attitude of the measured state, converted once per step (ControlInput::R_WB, ::Phi).
  if (md.noisy_state) s.Phi_meas = euler_from_rotation(m.R_WB);
  const Vec3& Phi_meas = md.noisy_state ? s.Phi_meas : Phi;
  in.R_WB = &m.R_WB;
  in.Phi = &Phi_meas;
  ctrl_->step(in, v.control);
  in.R_WB = nullptr;
  in.Phi = nullptr;
}

/// Phase 6, allocate: rotor speeds and the applied thrust and torques (54)-(55) through the
/// case's allocator (deadzone Dz = u_cmd - u_app), into v.actuators; the controller is told
/// the result (Controller::commit, the AWC loop's input). With [[faults]] the plant gets
/// u_plant = M diag(eta(t_k)) s_app instead (the rotors' effectiveness held over the period).
[[gnu::always_inline]] inline void ClosedLoop::allocate(const Model& md, State& s, StepView& v) {
  md.allocator->apply(v.control.u_cmd, v.actuators);
  ctrl_->commit(v.actuators);
  s.last_thrust_N = v.actuators.u_app[0];
  if (md.faulted) [[unlikely]] {
    // The failed rotors give eta_i of their thrust and drag torque (model/rotor_faults.hpp);
    // the controller was told u_app of healthy rotors.
    s.eta = model::rotor_effectiveness(md.sc.faults, md.mixer.rotor_count(), v.t);
    s.u_plant = md.mixer.channels(s.eta.cwiseProduct(v.actuators.s_app));
    s.last_thrust_N = s.u_plant[0];
  }
}

/// Phase 7, observe: the regimes of the step (sectors (16)/(34), Remarks 1 and 2), then the
/// metrics, regime and attached observers see v. Sets the outcome and done_; on the last step
/// the attached observers get on_finish. Returns done_.
[[gnu::always_inline]] inline bool ClosedLoop::observe(const Model& md, StepView& v, long k,
                                                       const std::optional<Outcome>& fault) {
  const long n_steps = md.control_steps;
  v.regimes = classify_step(md.sc, md.cs, v);
  // Each control interval [t_k, t_k+1) counts once; the final row has no interval after it.
  v.opens_interval = !fault && k < n_steps;
  metrics_obs_.on_step(v);
  regime_obs_.on_step(v);
  for (StepObserver* o : observers_) o->on_step(v);
  k_ = k + 1;
  const bool arrived = metrics_obs_.arrival_time_s().has_value();
  if (fault) {
    outcome_ = *fault;
    done_ = true;
  } else {
    outcome_ = arrived ? Outcome::Arrived : Outcome::Timeout;
    done_ = k == n_steps || (md.sc.simulation.stop_at_arrival && arrived);
  }
  if (done_ && !observers_.empty()) {
    const RunMetrics& final_metrics = metrics();
    for (StepObserver* o : observers_) o->on_finish(final_metrics);
  }
  return done_;
}

/// Phase 8, integrate: control_dt/dt RK4 substeps of the plant (3)-(8) to t_k+1 with the
/// applied thrust, torques, wind and drag held over the control period (zero-order hold);
/// with rotor dynamics the rotors approach the allocated speeds and the plant sees their
/// state at the start of each substep (55: u_app = M s; docs/models.md section 2); with
/// [[faults]] M diag(eta) s of the faulted rotors. The path
/// length advances by the trapezoid on |v|. The next state goes into the other record (the
/// last step's, no longer needed): v keeps x at t_k, as returned.
[[gnu::always_inline]] inline void ClosedLoop::integrate(const Model& md, State& s,
                                                         const StepView& v) {
  const int nsub = md.substeps;
  const double dt = md.control_dt / nsub;  // exactly commensurate with the control period
  const model::RigidBodyState& x = v.x;
  model::PlantInput u{v.actuators.u_app[0], v.actuators.u_app.tail<3>(), v.f_ext_W, md.drag,
                      v.wind_velocity_W};
  if (md.faulted) [[unlikely]] {
    u.thrust_N = s.u_plant[0];
    u.tau_B = s.u_plant.tail<3>();
  }
  model::RigidBodyState& x_next = views_[state_i_ ^ 1].x;
  for (int i = 0; i < nsub; ++i) {
    if (md.rotor_dynamics) {
      const Vec4 u_rotor = md.faulted ? md.mixer.channels(s.eta.cwiseProduct(s.rotors.s_rad2_s2()))
                                      : md.mixer.channels(s.rotors.s_rad2_s2());
      u.thrust_N = u_rotor[0];
      u.tau_B = u_rotor.tail<3>();
      s.rotors.step(v.actuators.w_app, dt);
    }
    const double speed0 = s.speed_m_s;
    model::rk4_step_into(md.sc.vehicle, i == 0 ? x : x_next, u, dt, x_next);
    s.speed_m_s = x_next.v_W.norm();
    s.dist += 0.5 * (speed0 + s.speed_m_s) * dt;  // trapezoid on |v|
  }
  state_i_ ^= 1;
}

const StepView& ClosedLoop::step() {
  AWQUAD_ASSERT(!done_, "ClosedLoop::step() after the run ended");
  if (!started_) start_observers();
  const Model& md = *model_;
  State& s = *st_;
  const long k = k_;
  view_i_ = state_i_;
  StepView& v = views_[view_i_];
  const double t = static_cast<double>(k) * md.control_dt;
  const Mat3 R_WB = v.x.R_WB();  // v.x is the true state at t_k (the loop's state)
  const Vec3 Phi = euler_from_rotation(R_WB);
  v.k = k;
  v.t = t;
  v.Phi = Phi;

  const std::optional<Outcome> fault = detect_fault(md, s, v, k, t, R_WB, Phi);
  const Sensed m = sense(md, s, v, t, R_WB);
  disturb(md, s, v, t);
  if (!fault) {
    guide(md, s, v, t, m);
    control(md, s, v, t, m, R_WB, Phi);
    allocate(md, s, v);
  } else {  // a fault row runs nothing else: zero commands
    v.guidance = guidance::GuidanceCommand{};
    v.accel_meas_W.setZero();
    v.control = control::ControlOutput{};
    v.actuators = actuation::ActuatorOutput{};
  }
  if (observe(md, v, k, fault)) return v;
  integrate(md, s, v);
  return v;
}

const RunMetrics& ClosedLoop::run() {
  while (!done_) step();
  return metrics();
}

RunResult run_case(const Scenario& sc, const CaseSpec& cs, const RunOptions& opt) {
  RunResult res;
  res.case_spec = cs;
  ClosedLoop loop(sc, cs, LoopOptions{opt.stop_requested, opt.steps_done});
  TraceRecorder recorder(res.trace);
  if (opt.record_trace) loop.add_observer(recorder);
  // Streams each row to opt.on_row as it is filled (a trace file written while the run goes).
  struct RowStreamer final : StepObserver {
    const std::function<void(const TraceRow&)>& on_row;
    TraceRow row;
    explicit RowStreamer(const std::function<void(const TraceRow&)>& f) : on_row(f) {}
    void on_step(const StepView& v) override {
      fill_trace_row(row, v);
      on_row(row);
    }
  } streamer(opt.on_row);
  if (opt.on_row) loop.add_observer(streamer);
  // The figures that see windup, when asked for (sweeps and courses: not on every run).
  WindupObserver windup(&loop.controller());
  if (opt.windup_metrics) loop.add_observer(windup);
  res.metrics = loop.run();
  if (opt.windup_metrics) res.metrics.windup = windup.metrics(res.metrics.arrival_time_s);
  return res;
}

}  // namespace awquad::sim
