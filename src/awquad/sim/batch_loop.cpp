#include "awquad/sim/batch_loop.hpp"

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/info.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "awquad/actuation/mixer.hpp"
#include "awquad/control/controller_registry.hpp"
#include "awquad/math/assert.hpp"
#include "awquad/math/error.hpp"
#include "awquad/math/random.hpp"

namespace awquad::sim {

const char* to_string(ActionMode m) {
  switch (m) {
    case ActionMode::None:
      return "none";
    case ActionMode::MotorSpeeds:
      return "motor_speeds";
    case ActionMode::ThrustTorque:
      return "thrust_torque";
    case ActionMode::ThrustBodyRates:
      return "thrust_body_rates";
    case ActionMode::Velocity:
      return "velocity";
  }
  return "?";
}

const char* to_string(InvalidAction r) { return r == InvalidAction::Clip ? "clip" : "diverge"; }

ActionMode parse_action_mode(const std::string& text, const char* key) {
  for (ActionMode m : {ActionMode::None, ActionMode::MotorSpeeds, ActionMode::ThrustTorque,
                       ActionMode::ThrustBodyRates, ActionMode::Velocity})
    if (text == to_string(m)) return m;
  throw InputError(std::string(key) + " = \"" + text.substr(0, 64) +
                   "\": expected one of \"none\", \"motor_speeds\", \"thrust_torque\", "
                   "\"thrust_body_rates\", \"velocity\"");
}

InvalidAction parse_invalid_action(const std::string& text, const char* key) {
  if (text == "clip") return InvalidAction::Clip;
  if (text == "diverge") return InvalidAction::Diverge;
  throw InputError(std::string(key) + " = \"" + text.substr(0, 64) +
                   "\": expected \"clip\" (clipped to the action space) or \"diverge\" (the "
                   "vehicle ends with outcome diverged)");
}

ActionBounds action_bounds(ActionMode mode, const Scenario& sc) {
  ActionBounds b;
  const actuation::Mixer mixer(sc.vehicle);
  // The range of channel c of u = M s over s in [0, s_max]^4 (eq. 55).
  Vec4 u_lo = Vec4::Zero(), u_hi = Vec4::Zero();
  for (int c = 0; c < 4; ++c)
    for (int j = 0; j < 4; ++j) {
      const double m = mixer.M()(c, j) * mixer.s_max();
      (m < 0 ? u_lo : u_hi)[c] += m;
    }
  const double r = sc.simulation.max_rate_rad_s, v = sc.simulation.max_speed_m_s;
  switch (mode) {
    case ActionMode::None:
      break;
    case ActionMode::MotorSpeeds:
      b.high = Vec4::Constant(sc.vehicle.rotor_speed_max);
      break;
    case ActionMode::ThrustTorque:
      b.low = u_lo;
      b.high = u_hi;
      break;
    case ActionMode::ThrustBodyRates:
      b.low << u_lo[0], -r, -r, -r;
      b.high << u_hi[0], r, r, r;
      break;
    case ActionMode::Velocity:
      b.low << -v, -v, -v, 0.0;
      b.high << v, v, v, 0.0;
      break;
  }
  return b;
}

void BatchOptions::validate() const {
  if (vehicles < 1 || vehicles > kMaxBatchVehicles)
    throw InputError("vehicles = " + std::to_string(vehicles) + ": expected 1 .. " +
                     std::to_string(kMaxBatchVehicles));
  if (seed && *seed > 9'223'372'036'854'775'807ULL)
    throw InputError("seed = " + std::to_string(*seed) + ": expected 0 .. 2^63 - 1");
  for (int i = 0; i < 3; ++i)
    if (!(rate_gain_1_s[i] > 0.0 && rate_gain_1_s[i] <= 1e4))
      throw InputError("rate_gain[" + std::to_string(i) + "] = " +
                       std::to_string(rate_gain_1_s[i]) + ": expected a gain in (0, 1e4] [1/s]");
  if (jobs < 0 || jobs > 4096)
    throw InputError("jobs = " + std::to_string(jobs) + ": expected 0 (all cores) .. 4096");
}

std::uint64_t batch_vehicle_bytes(const Scenario& sc) {
  // The run layer's per-case figures for the parts that the scenario sizes (run/memory_plan.hpp:
  // 128 bytes a ray, 1 KiB an obstacle), without its 8 MiB for a case's trace and writers.
  const std::uint64_t rays = sc.sensor.ray_count();
  const std::uint64_t obstacles = sc.obstacles.size();
  return rays * 128 + obstacles * 1024 + kBatchVehicleFixedBytes;
}

Scenario vehicle_scenario(const Scenario& sc, const std::optional<std::uint64_t>& seed,
                          std::size_t i) {
  Scenario v = sc;
  if (seed) {
    // Within a scenario file's seed range (0 .. 2^63 - 1), so the draw can be written out.
    const auto draw = [&](std::uint64_t j) {
      return item_seed(*seed, 3 * static_cast<std::uint64_t>(i) + j) >> 1;
    };
    v.turbulence.seed = draw(0);
    v.range_noise.seed = draw(1);
    v.state_noise.seed = draw(2);
  }
  return v;
}

model::RigidBodyState start_state_of(const Scenario& sc, const StartState& s) {
  model::RigidBodyState x;
  x.p_W = s.p_W.value_or(sc.start_W);
  x.v_W = s.v_W.value_or(sc.start_v_W);
  x.q_WB = s.q_WB ? s.q_WB->normalized() : quaternion_from_euler(sc.start_euler);
  x.omega_B = s.omega_B.value_or(sc.start_omega_B);
  return x;
}

namespace {

/// The controller of an action mode: the caller's command, held over the period, turned into
/// u_cmd = [T, tau] (or, for velocity, the scenario's controller fed the commanded velocity).
class CommandController final : public control::Controller {
 public:
  CommandController(ActionMode mode, const Scenario& sc, const Vec3& K_r,
                    std::unique_ptr<control::Controller> inner)
      : mode_(mode),
        M_(actuation::Mixer(sc.vehicle).M()),
        J_(sc.vehicle.inertia()),
        K_r_(K_r),
        inner_(std::move(inner)) {
    AWQUAD_ASSERT((mode_ == ActionMode::Velocity) == (inner_ != nullptr),
                  "a velocity command needs the scenario's controller, the others none");
  }
  void set(const Vec4& a) { a_ = a; }
  void reset(const model::RigidBodyState& x0) override {
    a_.setZero();
    if (inner_) inner_->reset(x0);
  }
  void step(const control::ControlInput& in, control::ControlOutput& out) override {
    switch (mode_) {
      case ActionMode::MotorSpeeds:  // eq. (55) with s = w^2
        out.u_cmd = M_ * a_.cwiseProduct(a_);
        break;
      case ActionMode::ThrustTorque:
        out.u_cmd = a_;
        break;
      case ActionMode::ThrustBodyRates: {  // rate loop with gyroscopic feed-forward, eq. (4)
        const Vec3& w = in.x.omega_B;
        const Vec3 tau = J_ * K_r_.cwiseProduct(a_.tail<3>() - w) + w.cross(J_ * w);
        out.u_cmd << a_[0], tau;
        break;
      }
      case ActionMode::Velocity: {
        control::ControlInput cmd = in;
        cmd.vel_c_W = a_.head<3>();
        inner_->step(cmd, out);
        break;
      }
      case ActionMode::None:
        AWQUAD_ASSERT(false, "no command controller in mode none");
    }
  }
  void commit(const actuation::ActuatorOutput& act) override {
    if (inner_) inner_->commit(act);
  }
  std::span<const control::SignalSpec> signals() const override {
    return inner_ ? inner_->signals() : std::span<const control::SignalSpec>{};
  }
  control::AntiWindup antiwindup_applied() const override {
    return inner_ ? inner_->antiwindup_applied() : control::AntiWindup::None;
  }

 private:
  ActionMode mode_;
  Mat4 M_;
  Mat3 J_;
  Vec3 K_r_;
  std::unique_ptr<control::Controller> inner_;
  Vec4 a_ = Vec4::Zero();
};

/// The scenario's controller for case cs ([controller] kind), as ClosedLoop builds its own.
std::unique_ptr<control::Controller> scenario_controller(const Scenario& sc, const CaseSpec& cs) {
  const actuation::Mixer mixer(sc.vehicle);
  const control::ControllerContext ctx{sc.vehicle,
                                       mixer,
                                       sc.simulation.control_dt(),
                                       cs.saturation,
                                       cs.awc,
                                       exact_awc_loop_applies(cs, mixer.rotor_count()),
                                       cs.antiwindup_scheme()};
  const auto& e = control::controller_registry().find("controller.kind", sc.controller_choice.kind);
  return e.make(ctx, {sc.controller, sc.controller_params()});
}

}  // namespace

struct BatchLoop::Vehicle {
  Scenario sc;
  std::unique_ptr<CommandController> cmd;  ///< null in ActionMode::None
  std::unique_ptr<ClosedLoop> loop;
  std::optional<Outcome> ended;  ///< set when the batch ended the vehicle (invalid action)
};

struct BatchLoop::Arena {
  explicit Arena(int jobs) : arena(jobs > 0 ? jobs : tbb::info::default_concurrency()) {}
  tbb::task_arena arena;
};

BatchLoop::BatchLoop(const Scenario& sc, const CaseSpec& cs, const BatchOptions& opt)
    : n_(opt.vehicles), opt_(opt), bounds_(action_bounds(opt.action, sc)) {
  opt_.validate();
  if (const int n_rotors = actuation::Mixer(sc.vehicle).rotor_count(); n_rotors != 4)
    throw InputError(
        "vehicle.rotors: a batch flies quadrotors (its actions and outputs have 4 "
        "rotor columns); this vehicle has " +
        std::to_string(n_rotors) + " rotors: fly it with ClosedLoop");
  if (opt_.memory_budget_bytes) {
    const std::uint64_t per = batch_vehicle_bytes(sc);
    const std::uint64_t need = per * n_;  // n_ <= 2^24, per < 2^40 for a valid scenario
    if (need > *opt_.memory_budget_bytes)
      throw InputError("vehicles = " + std::to_string(n_) + ": a batch of " + std::to_string(n_) +
                       " vehicles needs about " + std::to_string(need >> 20) + " MiB (" +
                       std::to_string(per >> 10) + " KiB a vehicle: sensor rays, obstacles and " +
                       "the loop's state), over the memory budget of " +
                       std::to_string(*opt_.memory_budget_bytes >> 20) +
                       " MiB; use fewer vehicles, a smaller sensor, or raise AWQUAD_MEMORY_BUDGET");
  }
  arena_ = std::make_unique<Arena>(opt_.jobs);
  v_.resize(n_);
  // Built in parallel: each vehicle's scenario copy, world and sensor arrays.
  std::exception_ptr err;
  arena_->arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n_, 16), [&](const auto& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        auto veh = std::make_unique<Vehicle>();
        veh->sc = sim::vehicle_scenario(sc, opt_.seed, i);
        if (opt_.action == ActionMode::None) {
          veh->loop = std::make_unique<ClosedLoop>(veh->sc, cs);
        } else {
          veh->cmd = std::make_unique<CommandController>(
              opt_.action, veh->sc, opt_.rate_gain_1_s,
              opt_.action == ActionMode::Velocity ? scenario_controller(veh->sc, cs) : nullptr);
          veh->loop = std::make_unique<ClosedLoop>(veh->sc, cs, *veh->cmd);
        }
        v_[i] = std::move(veh);
      }
    });
  });
  state_.assign(n_ * kStateColumns, 0.0);
  w_.assign(n_ * 4, 0.0);
  u_app_.assign(n_ * 4, 0.0);
  t_.assign(n_, 0.0);
  clearance_.assign(n_, 0.0);
  goal_.assign(n_, 0.0);
  steps_.assign(n_, 0);
  done_.assign(n_, 0);
  sat_.assign(n_, 0);
  clipped_.assign(n_, 0);
  arrived_.assign(n_, 0);
  outcome_.assign(n_, 0);
  for (std::size_t i = 0; i < n_; ++i) publish(i);
}

BatchLoop::~BatchLoop() = default;

const Scenario& BatchLoop::vehicle_scenario(std::size_t i) const {
  AWQUAD_ASSERT(i < n_, "BatchLoop::vehicle_scenario: index out of range");
  return v_[i]->sc;
}

const ClosedLoop& BatchLoop::loop(std::size_t i) const {
  AWQUAD_ASSERT(i < n_, "BatchLoop::loop: index out of range");
  return *v_[i]->loop;
}

void BatchLoop::reset_one(std::size_t i, const StartState* start) {
  Vehicle& veh = *v_[i];
  veh.ended.reset();
  if (start)
    veh.loop->set_state(start_state_of(veh.sc, *start), start->w_rad_s);
  else
    veh.loop->reset();
  clipped_[i] = 0;
  publish(i);
}

void BatchLoop::reset(const StartState* start) {
  arena_->arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n_, 16), [&](const auto& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) reset_one(i, start ? &start[i] : nullptr);
    });
  });
}

void BatchLoop::reset_masked(const std::uint8_t* mask, const StartState* start) {
  AWQUAD_ASSERT(mask != nullptr, "BatchLoop::reset_masked: no mask");
  arena_->arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n_, 16), [&](const auto& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i)
        if (mask[i]) reset_one(i, start ? &start[i] : nullptr);
    });
  });
}

void BatchLoop::publish(std::size_t i) {
  const Vehicle& veh = *v_[i];
  const ClosedLoop& loop = *veh.loop;
  const model::RigidBodyState& x = loop.state();
  double* s = &state_[i * kStateColumns];
  for (int j = 0; j < 3; ++j) {
    s[j] = x.p_W[j];
    s[3 + j] = x.v_W[j];
    s[10 + j] = x.omega_B[j];
  }
  s[6] = x.q_WB.w();
  s[7] = x.q_WB.x();
  s[8] = x.q_WB.y();
  s[9] = x.q_WB.z();
  const StepView& v = loop.last_step();
  for (int j = 0; j < 4; ++j) {
    w_[i * 4 + j] = v.actuators.w_app[j];
    u_app_[i * 4 + j] = v.actuators.u_app[j];
  }
  t_[i] = loop.time();
  clearance_[i] = v.clearance_m;
  goal_[i] = v.goal_distance_m;
  steps_[i] = loop.steps_taken();
  sat_[i] = v.actuators.any_rotor_saturated ? 1 : 0;
  const Outcome o = veh.ended ? *veh.ended : loop.outcome();
  done_[i] = (veh.ended || loop.done()) ? 1 : 0;
  outcome_[i] = static_cast<std::int8_t>(o);
  arrived_[i] = o == Outcome::Arrived ? 1 : 0;
}

void BatchLoop::step_one(std::size_t i, const double* action) {
  Vehicle& veh = *v_[i];
  if (veh.ended || veh.loop->done()) return;
  if (veh.cmd) {
    Vec4 a(action[0], action[1], action[2], action[3]);
    bool nan = false, outside = false;
    for (int j = 0; j < kActionColumns; ++j) {
      if (std::isnan(a[j])) nan = true;
      if (a[j] < bounds_.low[j] || a[j] > bounds_.high[j]) outside = true;
    }
    clipped_[i] = 0;
    if (nan || (outside && opt_.invalid_action == InvalidAction::Diverge)) {
      veh.ended = Outcome::Diverged;
      done_[i] = 1;
      outcome_[i] = static_cast<std::int8_t>(Outcome::Diverged);
      arrived_[i] = 0;
      return;
    }
    if (outside) {
      a = a.cwiseMax(bounds_.low).cwiseMin(bounds_.high);
      clipped_[i] = 1;
    }
    veh.cmd->set(a);
  }
  veh.loop->step();
  publish(i);
}

void BatchLoop::step(const double* actions, const std::uint8_t* active) {
  AWQUAD_ASSERT(opt_.action == ActionMode::None || actions != nullptr,
                "BatchLoop::step: an action mode needs actions");
  // Grain 8: enough per task to hide the scheduling, small enough to balance vehicles that
  // end early.
  arena_->arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n_, 8), [&](const auto& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i)
        if (!active || active[i]) step_one(i, actions ? actions + i * kActionColumns : nullptr);
    });
  });
}

}  // namespace awquad::sim

namespace awquad::sim {

void BatchLoop::step_n(long steps, const double* actions, const std::uint8_t* active) {
  AWQUAD_ASSERT(opt_.action == ActionMode::None || actions != nullptr,
                "BatchLoop::step_n: an action mode needs actions");
  if (steps <= 0) return;
  arena_->arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n_, 1), [&](const auto& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        if (active && !active[i]) continue;
        const double* a = actions ? actions + i * kActionColumns : nullptr;
        for (long k = 0; k < steps; ++k) step_one(i, a);
      }
    });
  });
}

}  // namespace awquad::sim
