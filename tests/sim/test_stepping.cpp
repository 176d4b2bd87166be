// The steppable closed loop: stepping by hand equals run_case, reset() reproduces a run,
// step() allocates nothing, observers see every step, and the trace column registry is one
// consistent list.
#include <gtest/gtest.h>

#include <atomic>
#include <cstring>

#include "awquad/io/outputs.hpp"
#include "awquad/io/scenario_file.hpp"
#include "awquad/math/error.hpp"
#include "awquad/sim/closed_loop.hpp"

extern std::atomic<long> g_allocs;  // alloc_counter.cpp

namespace awquad::sim {
namespace {

Scenario short_paper(double duration_s) {
  return io::paper_scenario({{"simulation.duration", std::to_string(duration_s)}});
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expect_same_trace(const Trace& a, const Trace& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k)
    for (const TraceColumn& c : trace_columns())
      ASSERT_TRUE(same_bits(a[k].*c.member, b[k].*c.member)) << "row " << k << " " << c.name;
}

void expect_same_metrics(const RunMetrics& a, const RunMetrics& b) {
  EXPECT_EQ(a.outcome, b.outcome);
  EXPECT_EQ(a.control_steps, b.control_steps);
  EXPECT_TRUE(same_bits(a.distance_m, b.distance_m));
  EXPECT_TRUE(same_bits(a.min_clearance_m, b.min_clearance_m));
  EXPECT_TRUE(same_bits(a.peak_rotor_speed, b.peak_rotor_speed));
  EXPECT_TRUE(same_bits(a.saturated_percent, b.saturated_percent));
  EXPECT_EQ(a.arrival_time_s, b.arrival_time_s);
  EXPECT_EQ(a.regimes.remark_s, b.regimes.remark_s);
  EXPECT_EQ(a.regimes.first_remark_s, b.regimes.first_remark_s);
}

// A user observer: collects the applied thrust of every step.
struct ThrustLog final : StepObserver {
  std::vector<double> T;
  long starts = 0, finishes = 0;
  void on_start(const RunInfo& info) override {
    ++starts;
    T.clear();
    T.reserve(static_cast<std::size_t>(info.max_rows));
  }
  void on_step(const StepView& v) override { T.push_back(v.actuators.u_app[0]); }
  void on_finish(const RunMetrics&) override { ++finishes; }
};

// The loop keeps two step records and integrates into the one it is not returning: after each
// step, step() returned last_step(), its x is the state before the step, and state() is
// rk4_step() of it (substeps times, with the held inputs; the paper has no rotor dynamics and
// no drag). With 1 and 4 RK4 substeps per control period.
TEST(Stepping, StateIsRk4OfTheLastStepsState) {
  for (const char* dt : {"0.001", "0.00025"}) {
    Scenario sc = io::paper_scenario({{"simulation.duration", "0.5"}, {"simulation.dt", dt}});
    const int nsub = sc.simulation.substeps();
    ASSERT_EQ(nsub, std::string(dt) == "0.001" ? 1 : 4);
    ClosedLoop loop(sc, sc.cases.back());
    EXPECT_EQ(loop.last_step().x.p_W, Vec3::Zero());  // before any step: zeros
    model::RigidBodyState before = loop.state();
    while (!loop.done()) {
      const StepView& v = loop.step();
      ASSERT_EQ(&v, &loop.last_step());
      ASSERT_TRUE(v.x.p_W == before.p_W && v.x.v_W == before.v_W &&
                  v.x.q_WB.coeffs() == before.q_WB.coeffs() && v.x.omega_B == before.omega_B)
          << v.k;
      if (loop.done()) break;
      model::PlantInput u{v.actuators.u_app[0], v.actuators.u_app.tail<3>(), v.f_ext_W, nullptr,
                          v.wind_velocity_W};
      model::RigidBodyState x = v.x;
      for (int i = 0; i < nsub; ++i) x = model::rk4_step(sc.vehicle, x, u, sc.simulation.dt_s);
      const model::RigidBodyState& now = loop.state();
      ASSERT_TRUE(now.p_W == x.p_W && now.v_W == x.v_W && now.q_WB.coeffs() == x.q_WB.coeffs() &&
                  now.omega_B == x.omega_B)
          << v.k;
      before = now;
    }
  }
}

TEST(Stepping, StepByStepEqualsRunCase) {
  const Scenario sc = short_paper(3.0);
  for (const CaseSpec& cs : sc.cases) {
    const RunResult ref = run_case(sc, cs);
    ClosedLoop loop(sc, cs);
    Trace t;
    TraceRecorder rec(t);
    loop.add_observer(rec);
    long n = 0;
    while (!loop.done()) {
      const StepView& v = loop.step();
      EXPECT_EQ(v.k, n);
      ++n;
      EXPECT_EQ(loop.steps_taken(), n);
    }
    expect_same_trace(t, ref.trace);
    expect_same_metrics(loop.metrics(), ref.metrics);
    EXPECT_EQ(n, ref.metrics.control_steps) << cs.name;
  }
}

TEST(Stepping, ResetReproducesTheRun) {
  Scenario sc = short_paper(2.0);
  // Every random part on, so reset() must also reseed them.
  sc.turbulence.enabled = true;
  sc.drag.linear_N_s_m = Vec3(0.3, 0.3, 0.3);
  sc.state_noise.position_sigma_m = 0.01;
  sc.range_noise.range_sigma_m = 0.01;
  sc.validate();
  ClosedLoop loop(sc, sc.cases[2]);
  Trace a, b;
  {
    TraceRecorder rec(a);
    loop.add_observer(rec);
    loop.run();
    loop.reset();
  }
  ClosedLoop loop2(sc, sc.cases[2]);
  TraceRecorder rec_b(b);
  loop2.add_observer(rec_b);
  // Half a run, reset, then a full one: the same as a fresh loop's full run.
  for (int i = 0; i < 700; ++i) loop2.step();
  loop2.reset();
  loop2.run();
  expect_same_trace(a, b);
}

TEST(Stepping, StepAllocatesNothing) {
  Scenario sc = short_paper(3.0);
  for (const CaseSpec& cs : sc.cases) {
    ClosedLoop loop(sc, cs);
    Trace t;
    TraceRecorder rec(t);
    loop.add_observer(rec);
    WindupObserver windup(&loop.controller());  // the sweeps' figures that see windup
    loop.add_observer(windup);
    loop.step();  // on_start reserves the trace
    const long before = g_allocs.load();
    while (!loop.done()) loop.step();
    EXPECT_EQ(g_allocs.load() - before, 0) << cs.name;
    EXPECT_EQ(t.size(), static_cast<std::size_t>(loop.metrics().control_steps));
  }
}

TEST(Stepping, ObserversSeeEveryStepOnce) {
  const Scenario sc = short_paper(1.0);
  ClosedLoop loop(sc, sc.cases[2]);
  ThrustLog log;
  loop.add_observer(log);
  const RunMetrics m = loop.run();
  EXPECT_EQ(log.starts, 1);
  EXPECT_EQ(log.finishes, 1);
  ASSERT_EQ(static_cast<long>(log.T.size()), m.control_steps);
  EXPECT_EQ(log.T.back(), loop.last_step().actuators.u_app[0]);
  EXPECT_EQ(loop.time(), static_cast<double>(m.control_steps) * sc.simulation.control_dt());
}

TEST(Stepping, MetricsSoFarGrowWithTheRun) {
  const Scenario sc = short_paper(2.0);
  ClosedLoop loop(sc, sc.cases[1]);
  for (int i = 0; i < 1000; ++i) loop.step();
  const double d1 = loop.metrics().distance_m;
  EXPECT_EQ(loop.metrics().control_steps, 1000);
  EXPECT_EQ(loop.outcome(), Outcome::Timeout);
  loop.run();
  EXPECT_GT(loop.metrics().distance_m, d1);
}

TEST(TraceRegistry, GettersEqualTheFilledRow) {
  const Scenario sc = short_paper(1.0);
  ClosedLoop loop(sc, sc.cases[2]);
  for (int i = 0; i < 300; ++i) {
    const StepView& v = loop.step();
    TraceRow row{};
    fill_trace_row(row, v);
    for (const TraceColumn& c : trace_columns())
      ASSERT_TRUE(same_bits(row.*c.member, c.get(v))) << c.name;
  }
}

TEST(TraceRegistry, NamesUniqueAndEveryColumnHasAUnitAndAGroup) {
  const auto& cols = trace_columns();
  EXPECT_EQ(cols.size() * sizeof(double), sizeof(TraceRow));
  for (std::size_t i = 0; i < cols.size(); ++i) {
    EXPECT_GT(std::strlen(cols[i].unit), 0u) << cols[i].name;
    EXPECT_GT(std::strlen(cols[i].group), 0u) << cols[i].name;
    for (std::size_t j = 0; j < i; ++j) EXPECT_STRNE(cols[i].name, cols[j].name);
  }
  EXPECT_STREQ(cols.front().name, "t");
}

TEST(TraceRegistry, SelectsColumnsAndGroups) {
  const auto& cols = trace_columns();
  const auto rotors = select_trace_columns("rotors");
  ASSERT_FALSE(rotors.empty());
  EXPECT_EQ(rotors.front(), 0u);  // t is always kept
  for (std::size_t i = 1; i < rotors.size(); ++i) EXPECT_STREQ(cols[rotors[i]].group, "rotors");
  EXPECT_EQ(select_trace_columns("all").size(), cols.size());
  const auto some = select_trace_columns("x, T_cmd,x");
  ASSERT_EQ(some.size(), 3u);
  EXPECT_STREQ(cols[some[1]].name, "x");
  EXPECT_STREQ(cols[some[2]].name, "T_cmd");
  try {
    select_trace_columns("state,rotrs");
    FAIL() << "unknown group accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean \"rotors\""), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace awquad::sim
