// Micro-benchmarks of the parts of one closed-loop step of the paper scenario: plant RK4
// step, mixer + saturation, controller step, guidance over 10/100/1000 points, one sensor
// scan; plus the scenario reader a sweep calls per sample. `awquad bench` measures the
// assembled loop.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "awquad/actuation/mixer.hpp"
#include "awquad/control/awc_controller.hpp"
#include "awquad/guidance/guidance.hpp"
#include "awquad/io/scenario_file.hpp"
#include "awquad/model/rigid_body.hpp"
#include "awquad/sim/closed_loop.hpp"
#include "awquad/world/range_sensor.hpp"
#include "awquad/world/world.hpp"

using namespace awquad;

namespace {

const sim::Scenario& paper() {
  static const sim::Scenario sc = io::paper_pillar_scenario();
  return sc;
}

/// A state in flight near the paper's pillar (0.89 m from its axis, 0.49 m from its surface):
/// moving, tilted, rotating.
model::RigidBodyState flying_state() {
  model::RigidBodyState x;
  x.p_W = {0.3, 1.2, 2.5};
  x.v_W = {1.2, -0.4, -0.3};
  x.q_WB = quaternion_from_euler(Vec3(0.08, -0.12, 0.05));
  x.omega_B = {0.3, -0.2, 0.1};
  return x;
}

void BM_PlantRk4Step(benchmark::State& st) {
  const auto& vp = paper().vehicle;
  const model::RigidBodyState x0 = flying_state();
  model::RigidBodyState x = x0;
  const model::PlantInput u{vp.mass_kg * vp.gravity * 1.01, Vec3(1e-3, -2e-3, 5e-4), Vec3(0.0, 2.0, 0.0)};
  long k = 0;
  for (auto _ : st) {
    x = model::rk4_step(vp, x, u, 1e-3);
    if (++k % 1000 == 0) x = x0;
    benchmark::DoNotOptimize(x);
  }
}
BENCHMARK(BM_PlantRk4Step);

void BM_MixerApply(benchmark::State& st) {
  const actuation::Mixer mixer(paper().vehicle);
  const bool saturating = st.range(0) != 0;
  // Saturating: a thrust demand above 4 k w_max^2 with a roll torque (two rotors clip).
  const Vec4 u = saturating ? Vec4(13.0, 0.05, -0.02, 0.001) : Vec4(9.9, 0.01, -0.01, 0.0005);
  for (auto _ : st) {
    actuation::ActuatorOutput a = mixer.apply(u, true);
    benchmark::DoNotOptimize(a);
  }
  st.SetLabel(saturating ? "saturating" : "unsaturated");
}
BENCHMARK(BM_MixerApply)->Arg(0)->Arg(1);

void BM_ControllerStep(benchmark::State& st) {
  const auto& sc = paper();
  const bool awc = st.range(0) != 0;
  control::AwcController ctrl(sc.vehicle, sc.controller, sc.simulation.control_dt(), awc, true);
  const model::RigidBodyState x = flying_state();
  ctrl.reset(x);
  const Vec3 vc(1.5, -0.8, -0.6);
  control::ControlInput in;
  in.x = x;
  in.vel_c_W = vc;
  in.accel_meas_W = Vec3(0.1, 0.2, -0.1);
  control::ControlOutput co;
  for (auto _ : st) {
    ctrl.step(in, co);
    benchmark::DoNotOptimize(co.u_cmd);
  }
  st.SetLabel(awc ? "case 3 (AWC)" : "case 2 (no AWC)");
}
BENCHMARK(BM_ControllerStep)->Arg(0)->Arg(1);

void BM_ControllerMixerPlant(benchmark::State& st) {
  const auto& sc = paper();
  control::AwcController ctrl(sc.vehicle, sc.controller, sc.simulation.control_dt(), true, true);
  model::RigidBodyState x;
  x.p_W = sc.start_W;
  ctrl.reset(x);
  const Vec3 vc(1.0, -0.5, -0.3);
  long k = 0;
  control::ControlInput in;
  in.vel_c_W = vc;
  control::ControlOutput co;
  for (auto _ : st) {
    in.x = x;
    ctrl.step(in, co);
    const actuation::ActuatorOutput a = ctrl.mixer().apply(co.u_cmd, true);
    ctrl.commit(a);
    x = model::rk4_step(sc.vehicle, x, {a.u_app[0], a.u_app.tail<3>(), Vec3::Zero()}, 1e-3);
    if (++k % 30000 == 0) {
      x = model::RigidBodyState{};
      x.p_W = sc.start_W;
      ctrl.reset(x);
    }
    benchmark::DoNotOptimize(x);
  }
}
BENCHMARK(BM_ControllerMixerPlant);

void BM_Guidance(benchmark::State& st) {
  const auto& sc = paper();
  const auto n = static_cast<std::size_t>(st.range(0));
  std::mt19937_64 gen(1);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::vector<Vec3> pts;
  for (std::size_t i = 0; i < n; ++i) pts.emplace_back(u(gen), u(gen), 0.5 * u(gen));
  const model::RigidBodyState x = flying_state();
  const Mat3 R = x.R_WB();
  for (auto _ : st) {
    const guidance::GuidanceCommand gc =
        guidance::velocity_command_eq45(sc.guidance, x.p_W, R, sc.goal_W, pts);
    benchmark::DoNotOptimize(gc);
  }
  st.SetItemsProcessed(static_cast<std::int64_t>(st.iterations()) * st.range(0));
}
BENCHMARK(BM_Guidance)->Arg(10)->Arg(100)->Arg(1000);

void BM_SensorScan(benchmark::State& st) {
  const auto& sc = paper();
  const world::World w(sc.obstacles);
  const world::RangeSensor sensor(sc.sensor);
  std::vector<Vec3> hits;
  hits.reserve(sensor.ray_count());
  const model::RigidBodyState x = flying_state();
  const Mat3 R = x.R_WB();
  for (auto _ : st) {
    sensor.scan(w, x.p_W, R, hits);
    benchmark::DoNotOptimize(hits.data());
  }
  st.SetLabel(std::to_string(sensor.ray_count()) + " rays, " + std::to_string(hits.size()) + " hits");
  st.SetItemsProcessed(static_cast<std::int64_t>(st.iterations() * sensor.ray_count()));
}
BENCHMARK(BM_SensorScan);

void BM_ReExpressPoints(benchmark::State& st) {
  // What the loop does at every control step between scans: the hits of the last scan,
  // kept in W, re-expressed in B (sim/closed_loop.cpp).
  const auto& sc = paper();
  const world::World w(sc.obstacles);
  const world::RangeSensor sensor(sc.sensor);
  std::vector<Vec3> hits, pts_W, pts_B;
  hits.reserve(sensor.ray_count());
  pts_B.reserve(sensor.ray_count());
  const model::RigidBodyState x = flying_state();
  const Mat3 R = x.R_WB();
  sensor.scan(w, x.p_W, R, hits);
  for (const Vec3& h : hits) pts_W.push_back(x.p_W + R * h);
  for (auto _ : st) {
    pts_B.clear();
    for (const Vec3& P : pts_W) pts_B.push_back(R.transpose() * (P - x.p_W));
    benchmark::DoNotOptimize(pts_B.data());
  }
  st.SetLabel(std::to_string(pts_W.size()) + " points");
}
BENCHMARK(BM_ReExpressPoints);

void BM_SignedDistance(benchmark::State& st) {
  const world::World w(paper().obstacles);
  const Vec3 p = flying_state().p_W;
  for (auto _ : st) benchmark::DoNotOptimize(w.signed_distance(p));
}
BENCHMARK(BM_SignedDistance);

void BM_ReadScenario(benchmark::State& st) {
  // A sweep reads the scenario (TOML text + overrides) once per sample and run.
  const std::string_view text = io::paper_scenario_toml();
  const std::vector<io::Override> ov = {{"wind.magnitude", "2.5"}, {"gains.K_a", "[2.0, 2.0, 2.0]"}};
  for (auto _ : st) {
    sim::Scenario sc = io::read_scenario(text, "paper", ov);
    benchmark::DoNotOptimize(sc.wind.magnitude_N);
  }
}
BENCHMARK(BM_ReadScenario);

void BM_RunCase1s(benchmark::State& st) {
  sim::Scenario sc = io::paper_scenario({{"simulation.duration", "1.0"}});
  sim::RunOptions opt;
  opt.record_trace = false;
  for (auto _ : st) {
    const sim::RunResult r = sim::run_case(sc, sc.cases[2], opt);
    benchmark::DoNotOptimize(r.metrics.distance_m);
  }
  st.SetLabel("case 3, 1 s = 1001 control steps, sensing included");
}
BENCHMARK(BM_RunCase1s)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
