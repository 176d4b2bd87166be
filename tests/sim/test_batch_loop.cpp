// Start states and many vehicles at once: ClosedLoop::set_state and the [mission] start
// velocity and rates agree bit for bit; every vehicle of a BatchLoop flies as its own
// ClosedLoop would, bit for bit, whatever the other vehicles do (a NaN action, an action out
// of range); a batch over the memory budget is refused before it allocates.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "awquad/io/scenario_file.hpp"
#include "awquad/math/error.hpp"
#include "awquad/sim/batch_loop.hpp"
#include "awquad/sim/closed_loop.hpp"

namespace awquad::sim {
namespace {

// The speed w [rad/s] on each of a quadrotor's four rotors (entries 4.. zero).
RotorVec quad_speeds(double w) {
  RotorVec r = RotorVec::Zero();
  r.head<4>().setConstant(w);
  return r;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

::testing::AssertionResult same_state(const model::RigidBodyState& a,
                                      const model::RigidBodyState& b) {
  const double x[13] = {a.p_W.x(),     a.p_W.y(),     a.p_W.z(),    a.v_W.x(),  a.v_W.y(),
                        a.v_W.z(),     a.q_WB.w(),    a.q_WB.x(),   a.q_WB.y(), a.q_WB.z(),
                        a.omega_B.x(), a.omega_B.y(), a.omega_B.z()};
  const double y[13] = {b.p_W.x(),     b.p_W.y(),     b.p_W.z(),    b.v_W.x(),  b.v_W.y(),
                        b.v_W.z(),     b.q_WB.w(),    b.q_WB.x(),   b.q_WB.y(), b.q_WB.z(),
                        b.omega_B.x(), b.omega_B.y(), b.omega_B.z()};
  for (int i = 0; i < 13; ++i)
    if (!same_bits(x[i], y[i]))
      return ::testing::AssertionFailure() << "component " << i << ": " << x[i] << " vs " << y[i];
  return ::testing::AssertionSuccess();
}

/// The batch's state row i as a RigidBodyState.
model::RigidBodyState row_state(const BatchLoop& b, std::size_t i) {
  const double* s = b.state() + i * BatchLoop::kStateColumns;
  model::RigidBodyState x;
  x.p_W = {s[0], s[1], s[2]};
  x.v_W = {s[3], s[4], s[5]};
  x.q_WB = Quat(s[6], s[7], s[8], s[9]);
  x.omega_B = {s[10], s[11], s[12]};
  return x;
}

Scenario noisy_paper(double duration_s) {
  // State noise on: the vehicles' seeds matter.
  return io::paper_scenario({{"simulation.duration", std::to_string(duration_s)},
                             {"noise.state.velocity_sigma", "0.02"}});
}

TEST(StartState, SetStateEqualsTheScenarioStart) {
  Scenario moving = io::paper_scenario({{"simulation.duration", "1.0"},
                                        {"mission.start_velocity", "[0.5, -0.2, 0.1]"},
                                        {"mission.start_rates", "[0.1, 0.0, -0.3]"}});
  EXPECT_EQ(moving.start_v_W, Vec3(0.5, -0.2, 0.1));
  const Scenario rest = io::paper_scenario({{"simulation.duration", "1.0"}});
  ClosedLoop a(moving, moving.cases[2]);
  ClosedLoop b(rest, rest.cases[2]);
  model::RigidBodyState x0 = b.state();
  x0.v_W = moving.start_v_W;
  x0.omega_B = moving.start_omega_B;
  b.set_state(x0);
  EXPECT_TRUE(same_state(a.state(), b.state()));
  while (!a.done()) {
    a.step();
    b.step();
    ASSERT_TRUE(same_state(a.state(), b.state())) << "step " << a.steps_taken();
  }
  // reset() after set_state is the scenario's start again: the run of a fresh loop.
  b.reset();
  ClosedLoop c(rest, rest.cases[2]);
  c.run();
  b.run();
  EXPECT_TRUE(same_state(b.state(), c.state()));
  EXPECT_EQ(b.metrics().distance_m, c.metrics().distance_m);
}

TEST(StartState, ScenarioKeysRoundTripAndDefaultIsNotWritten) {
  const Scenario rest = io::paper_scenario();
  const std::string text = io::write_scenario(rest);
  EXPECT_EQ(text.find("start_velocity"), std::string::npos);  // resolved text as before
  EXPECT_EQ(text.find("start_rates"), std::string::npos);
  const Scenario moving = io::paper_scenario({{"mission.start_velocity", "[1.0, 2.0, 0.0]"}});
  const Scenario back = io::read_scenario(io::write_scenario(moving), "<written>");
  EXPECT_EQ(back.start_v_W, Vec3(1.0, 2.0, 0.0));
  EXPECT_EQ(back.start_omega_B, Vec3::Zero());
  try {
    io::paper_scenario({{"mission.start_velocity", "[200.0, 0.0, 0.0]"}});
    ADD_FAILURE() << "a start faster than simulation.max_speed was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("mission.start_velocity"), std::string::npos) << e.what();
  }
}

TEST(StartState, RotorSpeedsAreTheRotorsState) {
  // With rotor dynamics, the rotors start at the given speeds: a different first thrust.
  Scenario sc =
      io::paper_scenario({{"simulation.duration", "0.1"}, {"rotor.time_constant", "0.05"}});
  ClosedLoop a(sc, sc.cases[2]), b(sc, sc.cases[2]);
  b.set_state(a.state(), quad_speeds(sc.vehicle.hover_rotor_speed()));
  a.step();
  b.step();
  EXPECT_TRUE(same_state(a.state(), b.state()));  // hover given = hover by default
  b.set_state(a.state(), quad_speeds(0.5 * sc.vehicle.hover_rotor_speed()));
  b.step();
  EXPECT_GT(b.state().v_W.z(), 0.0);  // too little thrust at first: the vehicle sinks (z down)
}

TEST(BatchLoop, EveryVehicleEqualsItsClosedLoop) {
  const Scenario sc = noisy_paper(2.0);
  BatchOptions opt;
  opt.vehicles = 5;
  opt.seed = 42;
  opt.jobs = 2;
  BatchLoop batch(sc, sc.cases[2], opt);
  std::vector<std::unique_ptr<ClosedLoop>> ref;
  for (std::size_t i = 0; i < batch.size(); ++i)
    ref.push_back(std::make_unique<ClosedLoop>(batch.vehicle_scenario(i), sc.cases[2]));
  // The draws differ between vehicles (else this test could not fail on a mixed-up index).
  EXPECT_NE(batch.vehicle_scenario(0).state_noise.seed, batch.vehicle_scenario(1).state_noise.seed);
  long steps = 0;
  while (!batch.done()[0]) {
    batch.step(nullptr);
    ++steps;
    for (std::size_t i = 0; i < batch.size(); ++i) {
      if (!ref[i]->done()) ref[i]->step();
      ASSERT_TRUE(same_state(row_state(batch, i), ref[i]->state()))
          << "vehicle " << i << " step " << steps;
      ASSERT_EQ(batch.steps_taken()[i], ref[i]->steps_taken());
      ASSERT_EQ(batch.done()[i] != 0, ref[i]->done());
      ASSERT_TRUE(same_bits(batch.u_app()[4 * i], ref[i]->last_step().actuators.u_app[0]));
    }
  }
  EXPECT_GT(steps, 1000);
  EXPECT_FALSE(same_state(row_state(batch, 0), row_state(batch, 1)));
  for (std::size_t i = 0; i < batch.size(); ++i)
    EXPECT_EQ(batch.outcome()[i], static_cast<std::int8_t>(ref[i]->outcome()));
  // Without a seed every vehicle flies the scenario itself.
  opt.seed.reset();
  opt.vehicles = 2;
  BatchLoop same(sc, sc.cases[2], opt);
  ClosedLoop one(sc, sc.cases[2]);
  for (int k = 0; k < 300; ++k) {
    same.step(nullptr);
    one.step();
  }
  EXPECT_TRUE(same_state(row_state(same, 1), one.state()));
}

TEST(BatchLoop, StepNEqualsStepsOneByOne) {
  const Scenario sc = noisy_paper(0.6);
  for (ActionMode m : {ActionMode::None, ActionMode::ThrustBodyRates}) {
    BatchOptions opt;
    opt.vehicles = 6;
    opt.seed = 3;
    opt.jobs = 2;
    opt.action = m;
    BatchLoop a(sc, sc.cases[2], opt), b(sc, sc.cases[2], opt);
    std::vector<double> u(6 * kActionColumns, 0.0);
    for (std::size_t i = 0; i < 6; ++i) u[i * 4] = sc.vehicle.mass_kg * sc.vehicle.gravity;
    const double* act = m == ActionMode::None ? nullptr : u.data();
    const std::uint8_t active[6] = {1, 1, 0, 1, 1, 1};
    for (int k = 0; k < 250; ++k) a.step(act, active);
    b.step_n(250, act, active);
    for (std::size_t i = 0; i < 6; ++i) {
      ASSERT_TRUE(same_state(row_state(a, i), row_state(b, i))) << to_string(m) << " vehicle " << i;
      EXPECT_EQ(a.steps_taken()[i], i == 2 ? 0 : 250);
    }
    a.step_n(10000, act);  // past the end: every vehicle stops at its last step
    EXPECT_TRUE(a.done()[0]);
    EXPECT_EQ(a.steps_taken()[0], 601);
  }
}

/// The thrust_torque action's oracle: a controller that commands u_cmd = the given row.
struct Replay final : control::Controller {
  Vec4 u = Vec4::Zero();
  void reset(const model::RigidBodyState&) override {}
  void step(const control::ControlInput&, control::ControlOutput& out) override { out.u_cmd = u; }
};

Vec4 hover_action(const Scenario& sc, std::size_t i, long k) {
  const double T = sc.vehicle.mass_kg * sc.vehicle.gravity;
  return {T * (1.0 + 0.01 * static_cast<double>(i)), 1e-4 * std::sin(0.01 * static_cast<double>(k)),
          0.0, -1e-4 * static_cast<double>(i)};
}

TEST(BatchLoop, ActionsEqualAReplayingController) {
  const Scenario sc = noisy_paper(0.5);
  BatchOptions opt;
  opt.vehicles = 3;
  opt.action = ActionMode::ThrustTorque;
  opt.jobs = 2;
  BatchLoop batch(sc, sc.cases[1], opt);
  std::vector<Replay> ctl(3);
  std::vector<std::unique_ptr<ClosedLoop>> ref;
  for (std::size_t i = 0; i < 3; ++i)
    ref.push_back(std::make_unique<ClosedLoop>(batch.vehicle_scenario(i), sc.cases[1], ctl[i]));
  std::vector<double> a(3 * kActionColumns);
  for (long k = 0; k < 400; ++k) {
    for (std::size_t i = 0; i < 3; ++i) {
      const Vec4 u = hover_action(sc, i, k);
      for (int j = 0; j < 4; ++j) a[i * 4 + j] = u[j];
      ctl[i].u = u;
      ref[i]->step();
    }
    batch.step(a.data());
    for (std::size_t i = 0; i < 3; ++i)
      ASSERT_TRUE(same_state(row_state(batch, i), ref[i]->state()))
          << "vehicle " << i << " step " << k;
  }
}

TEST(BatchLoop, BadActionsEndOnlyTheirVehicle) {
  const Scenario sc = noisy_paper(0.5);
  BatchOptions opt;
  opt.vehicles = 4;
  opt.action = ActionMode::ThrustTorque;
  BatchLoop clean(sc, sc.cases[1], opt), bad(sc, sc.cases[1], opt);
  opt.invalid_action = InvalidAction::Diverge;
  BatchLoop strict(sc, sc.cases[1], opt);
  const ActionBounds& bd = bad.bounds();
  EXPECT_GT(bd.high[0], sc.vehicle.mass_kg * sc.vehicle.gravity);
  std::vector<double> a(4 * kActionColumns), b;
  for (long k = 0; k < 100; ++k) {
    for (std::size_t i = 0; i < 4; ++i) {
      const Vec4 u = hover_action(sc, i, k);
      for (int j = 0; j < 4; ++j) a[i * 4 + j] = u[j];
    }
    b = a;
    if (k == 10) b[1 * 4 + 2] = std::numeric_limits<double>::quiet_NaN();  // vehicle 1: NaN
    if (k >= 10) b[2 * 4 + 0] = 10.0 * bd.high[0];                         // vehicle 2: too much
    clean.step(a.data());
    bad.step(b.data());
    strict.step(b.data());
    for (std::size_t i : {0u, 3u}) {
      ASSERT_TRUE(same_state(row_state(bad, i), row_state(clean, i)))
          << "vehicle " << i << " step " << k;
      ASSERT_TRUE(same_state(row_state(strict, i), row_state(clean, i)));
    }
  }
  for (BatchLoop* bl : {&bad, &strict}) {
    EXPECT_TRUE(bl->done()[1]);
    EXPECT_EQ(bl->outcome()[1], static_cast<std::int8_t>(Outcome::Diverged));
    EXPECT_EQ(bl->steps_taken()[1], 10);  // steps 0..9 taken; the NaN step is not
    EXPECT_FALSE(bl->done()[0]);
  }
  // Clipped: vehicle 2 flies the clipped thrust (full thrust: it climbs, z down).
  EXPECT_FALSE(bad.done()[2]);
  EXPECT_TRUE(bad.clipped()[2]);
  EXPECT_FALSE(bad.clipped()[0]);
  // 90 steps at full thrust: about (T_max - m g) / m x 0.09 s = 0.17 m/s up; 1.02 m g: 0.02.
  EXPECT_LT(row_state(bad, 2).v_W.z(), row_state(clean, 2).v_W.z() - 0.1);
  // Diverge: vehicle 2 ended at the first out-of-range action.
  EXPECT_TRUE(strict.done()[2]);
  EXPECT_EQ(strict.outcome()[2], static_cast<std::int8_t>(Outcome::Diverged));
  EXPECT_EQ(strict.steps_taken()[2], 10);
  // A reset brings an ended vehicle back.
  strict.reset();
  EXPECT_FALSE(strict.done()[1]);
  EXPECT_EQ(strict.steps_taken()[1], 0);
}

TEST(BatchLoop, OverTheMemoryBudgetIsRefusedWithTheSizeNeeded) {
  const Scenario sc = io::paper_scenario();
  BatchOptions opt;
  opt.vehicles = 1000;
  opt.memory_budget_bytes = std::uint64_t{16} << 20;  // 16 MiB
  const std::uint64_t per = batch_vehicle_bytes(sc);
  ASSERT_GT(per * 1000, *opt.memory_budget_bytes);
  try {
    BatchLoop b(sc, sc.cases[2], opt);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("vehicles = 1000"), std::string::npos) << m;
    EXPECT_NE(m.find(std::to_string((per * 1000) >> 20) + " MiB"), std::string::npos) << m;
    EXPECT_NE(m.find("AWQUAD_MEMORY_BUDGET"), std::string::npos) << m;
  }
  opt.vehicles = 0;
  EXPECT_THROW(BatchOptions(opt).validate(), InputError);
  EXPECT_THROW(parse_action_mode("thrust"), InputError);
  EXPECT_EQ(parse_action_mode("thrust_body_rates"), ActionMode::ThrustBodyRates);
}

TEST(BatchLoop, AVehicleWithOtherThanFourRotorsIsRefusedNamingItsCount) {
  const Scenario hexa = io::load_scenario(std::string(AWQUAD_SOURCE_DIR) + "/scenarios/hexa.toml");
  BatchOptions opt;
  opt.vehicles = 2;
  try {
    BatchLoop b(hexa, hexa.cases[0], opt);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("this vehicle has 6 rotors"), std::string::npos) << m;
  }
  // A ClosedLoop flies it, started from given rotor speeds of all six rotors.
  ClosedLoop loop(hexa, hexa.cases[0]);
  RotorVec w = RotorVec::Zero();
  w.head<6>().setConstant(hexa.vehicle.hover_rotor_speed());
  loop.set_state(loop.state(), w);
  loop.step();
  EXPECT_FALSE(loop.done());
}

TEST(BatchLoop, ModesFlyAsCommanded) {
  // Hover by each mode's own command: after 0.5 s the vehicle is still near its start.
  const Scenario sc = io::paper_scenario({{"simulation.duration", "1.0"}});
  const double T = sc.vehicle.mass_kg * sc.vehicle.gravity;
  const double w_h = sc.vehicle.hover_rotor_speed();
  for (ActionMode m :
       {ActionMode::MotorSpeeds, ActionMode::ThrustBodyRates, ActionMode::Velocity}) {
    BatchOptions opt;
    opt.vehicles = 2;
    opt.action = m;
    BatchLoop b(sc, sc.cases[0], opt);
    Vec4 u = m == ActionMode::MotorSpeeds       ? Vec4::Constant(w_h)
             : m == ActionMode::ThrustBodyRates ? Vec4(T, 0.0, 0.0, 0.0)
                                                : Vec4::Zero();
    std::vector<double> a = {u[0], u[1], u[2], u[3], u[0], u[1], u[2], u[3]};
    for (int k = 0; k < 500; ++k) b.step(a.data());
    EXPECT_LT((row_state(b, 0).p_W - sc.start_W).norm(), 0.02) << to_string(m);
    EXPECT_FALSE(b.done()[0]) << to_string(m);
  }
}

}  // namespace
}  // namespace awquad::sim
