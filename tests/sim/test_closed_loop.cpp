// End-to-end tests of the closed loop: replay, the case 2 / case 3 identity, the paper
// scenario's own acceptance, and allocation-free stepping.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "awquad/io/outputs.hpp"
#include "awquad/io/scenario_file.hpp"
#include "awquad/model/rigid_body.hpp"
#include "awquad/sim/closed_loop.hpp"

// Allocation counter: global operator new is replaced in alloc_counter.cpp (its own
// translation unit, so no new/delete pair is inlined across the replacement).
extern std::atomic<long> g_allocs;

namespace awquad::sim {
namespace {

Scenario short_paper(double duration_s) {
  return io::paper_scenario({{"simulation.duration", std::to_string(duration_s)}});
}

// Replay: re-integrate every row from its logged state and applied inputs; the next row's
// state must match. The trace goes through CSV, so this also checks round-trip printing.
TEST(ClosedLoop, ReplayFromLoggedAppliedInputsMatchesStates) {
  const Scenario sc = short_paper(4.0);
  const RunResult r = run_case(sc, sc.cases[1]);  // saturated case: the clipped inputs matter
  const Trace t = io::parse_trace_csv(io::trace_csv(r.trace));
  ASSERT_EQ(t.size(), r.trace.size());
  const int nsub = sc.simulation.substeps();
  const double dt = sc.simulation.control_dt() / nsub;
  double worst = 0.0;
  for (std::size_t k = 0; k + 1 < t.size(); ++k) {
    model::RigidBodyState x;
    x.p_W = {t[k].x, t[k].y, t[k].z};
    x.v_W = {t[k].vx, t[k].vy, t[k].vz};
    x.q_WB = Quat(t[k].qw, t[k].qx, t[k].qy, t[k].qz);
    x.omega_B = {t[k].p, t[k].q, t[k].r};
    const model::PlantInput u{t[k].T_app, {t[k].tau1_app, t[k].tau2_app, t[k].tau3_app},
                              {t[k].fx_ext, t[k].fy_ext, t[k].fz_ext}};
    for (int s = 0; s < nsub; ++s) x = model::rk4_step(sc.vehicle, x, u, dt);
    worst = std::max({worst, std::abs(x.p_W.x() - t[k + 1].x), std::abs(x.p_W.y() - t[k + 1].y),
                      std::abs(x.p_W.z() - t[k + 1].z), std::abs(x.v_W.y() - t[k + 1].vy),
                      std::abs(x.omega_B.x() - t[k + 1].p)});
  }
  EXPECT_LT(worst, 1e-12);
}

// paper_notes §5: with equal AWC gains and the loop solved exactly, the AWC leaves the
// achieved thrust and torques unchanged; with derivatives that do not see the commanded
// thrust (command filter, or achieved-thrust model) case 3 must equal case 2 exactly.
TEST(ClosedLoop, EqualGainsExactLoopCase3EqualsCase2WhenNoCommandedPath) {
  for (const char* variant : {"controller.derivatives=command_filter",
                              "controller.model_thrust=achieved"}) {
    Scenario sc = io::paper_scenario({io::parse_override(variant),
                                      io::parse_override("simulation.duration=6")});
    const RunResult r2 = run_case(sc, sc.cases[1]);
    const RunResult r3 = run_case(sc, sc.cases[2]);
    ASSERT_EQ(r2.trace.size(), r3.trace.size());
    double worst = 0.0, awc = 0.0;
    for (std::size_t k = 0; k < r2.trace.size(); ++k) {
      worst = std::max({worst, std::abs(r2.trace[k].x - r3.trace[k].x),
                        std::abs(r2.trace[k].T_app - r3.trace[k].T_app),
                        std::abs(r2.trace[k].tau1_app - r3.trace[k].tau1_app)});
      awc = std::max(awc, std::abs(r3.trace[k].T_A));
    }
    EXPECT_GT(r2.metrics.saturated_percent, 0.0) << variant << ": the test needs saturation";
    EXPECT_GT(awc, 0.0) << variant << ": the AWC terms must be active";
    EXPECT_LT(worst, 1e-9) << variant;  // equal up to rounding of M^-1 M (paper_notes §5: ~1e-15)
  }
}

// ...and the commanded-thrust model (the default) is a path through which they differ.
TEST(ClosedLoop, CommandedThrustModelIsAPathForTheAwc) {
  const Scenario sc = short_paper(6.0);
  const RunResult r2 = run_case(sc, sc.cases[1]);
  const RunResult r3 = run_case(sc, sc.cases[2]);
  double diff = 0.0;
  for (std::size_t k = 0; k < r2.trace.size(); ++k)
    diff = std::max(diff, std::abs(r2.trace[k].y - r3.trace[k].y));
  EXPECT_GT(diff, 0.0);
}

// The paper scenario checks its own acceptance: case 1 arrives without collision; every
// case ends with the outcome docs/reproduction.md reports.
// How many of the scenario's cylinders have their surface point nearest to the vehicle (at the
// vehicle's height) inside the outer ellipsoid E_o of (48), resolved in B, at some trace row:
// the test scripts/choose_layout.py applies when it chooses the layout.
int cylinders_entering_outer_ellipsoid(const Scenario& sc, const Trace& trace) {
  const Vec3 axes = sc.guidance.outer_axes_m;
  int count = 0;
  for (const world::Obstacle& o : sc.obstacles) {
    const auto& c = std::get<world::Cylinder>(o);
    for (const TraceRow& row : trace) {
      const Vec3 p_W(row.x, row.y, row.z);
      const Eigen::Vector2d d = p_W.head<2>() - c.center_W.head<2>();
      if (d.norm() == 0.0) continue;
      const Eigen::Vector2d s = c.center_W.head<2>() + d.normalized() * c.radius_m;
      const Vec3 d_B = Quat(row.qw, row.qx, row.qy, row.qz).conjugate() * (Vec3(s.x(), s.y(), p_W.z()) - p_W);
      if (d_B.cwiseQuotient(axes).squaredNorm() <= 1.0) {
        ++count;
        break;
      }
    }
  }
  return count;
}

// The shipped layout is one that case 1 (no saturation) must steer around
// (docs/reproduction.md): it arrives without a collision, its route bends because of the
// obstacles (it leaves the route flown without them by more than 0.5 m), and more than one
// obstacle enters E_o during the flight. Cases 2 and 3 are not part of the criteria.
TEST(ClosedLoop, PaperScenarioCase1SteersAroundTheObstacles) {
  const Scenario sc = io::paper_scenario({io::parse_override("simulation.duration=16")});
  ASSERT_GE(sc.obstacles.size(), 2u);
  const CaseSpec& case1 = sc.cases.at(0);
  ASSERT_FALSE(case1.saturation);
  const RunResult r = run_case(sc, case1);
  EXPECT_EQ(r.metrics.outcome, Outcome::Arrived);
  EXPECT_GT(r.metrics.min_clearance_m, sc.simulation.collision_radius_m);
  EXPECT_GT(r.metrics.distance_m, (sc.goal_W - sc.start_W).norm());
  EXPECT_LT(r.metrics.distance_m, 20.0);

  Scenario free = sc;
  free.obstacles.clear();
  const RunResult f = run_case(free, case1);
  EXPECT_EQ(f.metrics.outcome, Outcome::Arrived);
  double deviation = 0.0;  // farthest point of the route from the obstacle-free route [m]
  for (const TraceRow& a : r.trace) {
    double nearest = 1e9;
    for (std::size_t k = 0; k < f.trace.size(); k += 10)
      nearest = std::min(nearest, std::hypot(a.x - f.trace[k].x, a.y - f.trace[k].y));
    deviation = std::max(deviation, nearest);
  }
  EXPECT_GT(deviation, 0.5);
  EXPECT_GT(cylinders_entering_outer_ellipsoid(sc, r.trace), 1);
}

// The former layout (scenarios/paper_pillar.toml) keeps its outcomes: a pillar across the
// straight start-goal line that the gust carries every case past.
TEST(ClosedLoop, PaperPillarScenarioOutcomes) {
  const Scenario sc = io::load_scenario(std::string(AWQUAD_SOURCE_DIR) + "/scenarios/paper_pillar.toml",
                                        {io::parse_override("simulation.duration=12")});
  RunOptions opt;
  opt.record_trace = false;
  for (const CaseSpec& cs : sc.cases) {
    const RunResult r = run_case(sc, cs, opt);
    EXPECT_EQ(r.metrics.outcome, Outcome::Arrived) << cs.name;
    EXPECT_GT(r.metrics.min_clearance_m, sc.simulation.collision_radius_m) << cs.name;
    EXPECT_GT(r.metrics.distance_m, (sc.goal_W - sc.start_W).norm()) << cs.name;
    EXPECT_LT(r.metrics.distance_m, 12.0) << cs.name;
  }
  // The straight start-goal line is blocked by the pillar.
  const world::World w(sc.obstacles);
  double min_sd = 1e9;
  for (int i = 0; i <= 1000; ++i)
    min_sd = std::min(min_sd, w.signed_distance(sc.start_W + (sc.goal_W - sc.start_W) * i / 1000.0));
  EXPECT_LT(min_sd, 0.0);
}

TEST(ClosedLoop, CollisionEndsTheRunAsAnOutcome) {
  // An obstacle right on the path with guidance repulsion switched off.
  Scenario sc = io::paper_scenario({io::parse_override("guidance.U_max=0"),
                                    io::parse_override("simulation.duration=6")});
  const RunResult r = run_case(sc, sc.cases[0]);
  EXPECT_EQ(r.metrics.outcome, Outcome::Collision);
  EXPECT_LT(r.metrics.end_time_s, 6.0);
  EXPECT_EQ(r.trace.size(), static_cast<std::size_t>(r.metrics.control_steps));
}

// Fault injection: each named outcome ends the run at its time and keeps the trace so far.
TEST(ClosedLoop, FlipIsAnOutcome) {
  // Nearly on its side with an almost absent rate loop: the vehicle rolls past 90 deg.
  // On scenarios/paper_pillar.toml: with the paper layout's five pillars the guidance commands
  // differ and this run ends as Diverged before it flips.
  const Scenario sc = io::load_scenario(std::string(AWQUAD_SOURCE_DIR) + "/scenarios/paper_pillar.toml",
                                        {io::parse_override("mission.start_euler=[1.55, 0, 0]"),
                                         io::parse_override("gains.K_omega=[0.001, 0.001, 0.001]"),
                                         io::parse_override("simulation.duration=3")});
  const RunResult r = run_case(sc, sc.cases[0]);
  EXPECT_EQ(r.metrics.outcome, Outcome::Flipped);
  EXPECT_LT(r.metrics.end_time_s, 1.0);
  ASSERT_FALSE(r.trace.empty());
  EXPECT_EQ(r.trace.back().t, r.metrics.end_time_s);
  EXPECT_GE(std::abs(r.trace.back().phi), M_PI / 2 - 1e-9);
}

TEST(ClosedLoop, RunawayIsDiverged) {
  // A runaway bound below the commanded speed: diverged by construction.
  const Scenario sc = io::paper_scenario({io::parse_override("simulation.max_speed=1.0"),
                                          io::parse_override("simulation.duration=5")});
  const RunResult r = run_case(sc, sc.cases[0]);
  EXPECT_EQ(r.metrics.outcome, Outcome::Diverged);
  EXPECT_GT(std::hypot(r.trace.back().vx, r.trace.back().vy, r.trace.back().vz), 1.0);
  EXPECT_EQ(std::string(to_string(r.metrics.outcome)), "diverged");
}

TEST(ClosedLoop, StopRequestEndsTheRunAsInterrupted) {
  const Scenario sc = short_paper(5.0);
  std::atomic<bool> stop{true};
  RunOptions opt;
  opt.stop_requested = &stop;
  const RunResult r = run_case(sc, sc.cases[2], opt);
  EXPECT_EQ(r.metrics.outcome, Outcome::Interrupted);
  EXPECT_EQ(r.trace.size(), 1u);
}

TEST(ClosedLoop, DeterministicRuns) {
  const Scenario sc = short_paper(3.0);
  const RunResult a = run_case(sc, sc.cases[2]);
  const RunResult b = run_case(sc, sc.cases[2]);
  EXPECT_EQ(io::trace_csv(a.trace), io::trace_csv(b.trace));
}

TEST(ClosedLoop, SteppingAllocatesNothingAfterStartUp) {
  // Allocation count of a run must not grow with its length: everything is sized at start-up.
  RunOptions opt;
  opt.record_trace = true;
  const Scenario s1 = short_paper(1.0), s2 = short_paper(3.0);
  long n1, n2;
  {
    const long before = g_allocs.load();
    const RunResult r = run_case(s1, s1.cases[2], opt);
    n1 = g_allocs.load() - before;
  }
  {
    const long before = g_allocs.load();
    const RunResult r = run_case(s2, s2.cases[2], opt);
    n2 = g_allocs.load() - before;
  }
  EXPECT_EQ(n1, n2) << "allocations grew with the number of steps";
}

}  // namespace
}  // namespace awquad::sim
