// The ground plane ([ground]) and the stalled outcome ([stall]) against closed forms: a free
// fall into the ground collides at the time z0 + a t^2 / 2 reaches it, a run that can make no
// progress stalls exactly one window after its start, and a potential-field equilibrium in
// front of a wall stalls instead of timing out.
#include <gtest/gtest.h>

#include <cmath>

#include "awquad/io/scenario_file.hpp"
#include "awquad/math/error.hpp"
#include "awquad/sim/closed_loop.hpp"

namespace awquad::sim {
namespace {

using io::parse_override;

// Rotors capped at 100 rad/s (T_max = 4 k w^2 = 0.3 N, far below the weight), no gust, no
// obstacle, the goal at the start (so the command is straight up, no tilt): every rotor is
// clipped to w_max on every step, the applied torques are exactly zero, the vehicle stays
// level and falls with the constant acceleration g - T_max / m.
Scenario falling(bool ground, double ground_z) {
  std::vector<io::Override> ov = {
      parse_override("vehicle.rotor_speed_max=100.0"), parse_override("obstacles=[]"),
      parse_override("mission.goal=[0.0, 1.5, 3.0]"), parse_override("wind.enabled=false"),
      parse_override("simulation.duration=2.0")};
  if (ground) {
    ov.push_back(parse_override("ground.enabled=true"));
    ov.push_back(parse_override("ground.z=" + std::to_string(ground_z)));
  }
  return io::paper_scenario(ov);
}

TEST(Ground, AFreeFallIntoTheGroundIsACollisionAtTheClosedFormTime) {
  const double ground_z = 4.0;  // 1 m below the start (z down)
  const Scenario sc = falling(true, ground_z);
  const CaseSpec& cs = sc.cases[1];  // saturation, clip
  ASSERT_TRUE(cs.saturation);
  const double a = sc.vehicle.gravity - sc.vehicle.thrust_max() / sc.vehicle.mass_kg;
  const double rc = sc.simulation.collision_radius_m;
  const double dt_c = sc.simulation.control_dt();
  // Collision at the first control step with clearance z_g - z(t_k) < rc.
  const double t_hit = std::sqrt(2.0 * (ground_z - rc - sc.start_W.z()) / a);
  const long k_hit = static_cast<long>(std::floor(t_hit / dt_c)) + 1;
  ASSERT_GT(static_cast<double>(k_hit) * dt_c - t_hit,
            1e-6);  // not on the grid: the oracle is unambiguous
  ASSERT_GT(t_hit - static_cast<double>(k_hit - 1) * dt_c, 1e-6);

  ClosedLoop loop(sc, cs);
  const RunMetrics& m = loop.run();
  EXPECT_EQ(m.outcome, Outcome::Collision);
  EXPECT_EQ(m.control_steps, k_hit + 1);
  EXPECT_NEAR(m.end_time_s, static_cast<double>(k_hit) * dt_c, 1e-12);
  const double t = m.end_time_s;
  EXPECT_NEAR(loop.state().p_W.z(), sc.start_W.z() + 0.5 * a * t * t, 1e-9);
  // The clearance metric counts the ground (there is no obstacle).
  EXPECT_NEAR(m.min_clearance_m, ground_z - (sc.start_W.z() + 0.5 * a * t * t), 1e-9);
  EXPECT_LT(m.min_clearance_m, rc);
}

TEST(Ground, OffByDefaultTheSameFallFliesOn) {
  const Scenario sc = falling(false, 0.0);
  EXPECT_FALSE(sc.ground.enabled);
  const RunResult r = run_case(sc, sc.cases[1], RunOptions{false, {}, nullptr, nullptr});
  EXPECT_NE(r.metrics.outcome, Outcome::Collision);
  EXPECT_GT(r.metrics.end_time_s, 1.0);
  EXPECT_TRUE(std::isinf(r.metrics.min_clearance_m));
}

TEST(Ground, StartAndGoalMustBeAboveIt) {
  try {
    io::paper_scenario({parse_override("ground.enabled=true"), parse_override("ground.z=3.05")});
    FAIL() << "a start 0.05 m above the ground was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("mission.start"), std::string::npos) << e.what();
  }
}

TEST(Stall, TheDetectorFollowsItsRule) {
  StallSettings s;
  s.window_s = 1.0;
  s.min_progress_m = 0.5;
  s.roam_radius_m = 2.0;
  const double r_arr = 0.1;
  const Vec3 here = Vec3::Zero(), near = Vec3(1.5, 0.0, 0.0), far = Vec3(2.5, 0.0, 0.0);
  StallDetector d;
  EXPECT_FALSE(d.update(0.0, 10.0, here, s, r_arr));  // reference 10 m at 0 s, anchor here
  EXPECT_FALSE(d.update(0.5, 9.6, here, s, r_arr));   // 0.4 m: not progress
  EXPECT_FALSE(d.update(0.9, 9.5, here, s, r_arr));   // 0.5 m: progress, window from 0.9 s
  EXPECT_EQ(d.reference_time_s(), 0.9);
  EXPECT_FALSE(d.update(1.8, 12.0, near, s, r_arr));  // moving away, 1.5 m from the anchor: no
  EXPECT_TRUE(d.update(1.9, 9.2, near, s, r_arr));    // a window after 0.9 s, 0.3 m nearer: stalled
  // Leaving the roam radius restarts the window but keeps the reference distance.
  StallDetector e;
  EXPECT_FALSE(e.update(0.0, 10.0, here, s, r_arr));
  EXPECT_FALSE(e.update(0.8, 10.4, far, s, r_arr));  // 2.5 m from the anchor: window from 0.8 s
  EXPECT_EQ(e.reference_time_s(), 0.8);
  EXPECT_FALSE(e.update(1.7, 9.7, far, s, r_arr));  // 0.3 m nearer than 10 m: not progress
  EXPECT_TRUE(e.update(1.8, 9.7, far, s, r_arr));   // a window after 0.8 s
  // Near the goal the progress asked for is half the way left to the arrival radius.
  StallDetector f;
  EXPECT_FALSE(f.update(0.0, 0.3, here, s, r_arr));   // asks for min(0.5, (0.3 - 0.1)/2) = 0.1 m
  EXPECT_FALSE(f.update(0.9, 0.21, here, s, r_arr));  // 0.09 m: not yet
  EXPECT_FALSE(f.update(0.95, 0.2, here, s, r_arr));  // 0.1 m: progress, window from 0.95 s
  EXPECT_EQ(f.reference_time_s(), 0.95);
  EXPECT_TRUE(f.update(1.95, 0.16, here, s, r_arr));  // asks 0.05 m, got 0.04 m in a window
}

TEST(Stall, NoProgressPossibleStallsExactlyOneWindowAfterTheStart) {
  // The goal is 4.6 m away: the progress asked for is min(1000, (4.6 - 0.1)/2) = 2.25 m, and
  // the roam radius 1000 m; from rest no vehicle covers 2.25 m in 0.5 s.
  const Scenario sc = io::paper_scenario(
      {parse_override("stall.enabled=true"), parse_override("stall.window=0.5"),
       parse_override("stall.min_progress=1000.0"), parse_override("stall.roam_radius=1000.0")});
  const RunResult r = run_case(sc, sc.cases[0], RunOptions{false, {}, nullptr, nullptr});
  EXPECT_EQ(r.metrics.outcome, Outcome::Stalled);
  EXPECT_NEAR(r.metrics.end_time_s, 0.5, 1e-12);
  EXPECT_EQ(r.metrics.control_steps, 501);
}

TEST(Stall, APotentialFieldEquilibriumInFrontOfAWallStalls) {
  // A wall across the whole way at x = 2 (faces at 1.85 and 2.15 m), no gust: the repulsion
  // of the wall balances the attraction of the goal in front of it.
  const std::vector<io::Override> base = {
      parse_override("obstacles=[{type=\"box\", center=[2.0, 0.75, 2.0], size=[0.3, 20.0, 14.0]}]"),
      parse_override("wind.enabled=false"), parse_override("simulation.duration=40.0")};
  std::vector<io::Override> with = base;
  with.push_back(parse_override("stall.enabled=true"));
  with.push_back(parse_override("stall.window=3.0"));
  const Scenario sc = io::paper_scenario(with);
  const RunResult r = run_case(sc, sc.cases[0], RunOptions{false, {}, nullptr, nullptr});
  EXPECT_EQ(r.metrics.outcome, Outcome::Stalled);
  EXPECT_LT(r.metrics.end_time_s, 10.0);
  EXPECT_GE(r.metrics.end_time_s, 3.0);
  EXPECT_GT(r.metrics.min_clearance_m, sc.simulation.collision_radius_m);
  // In front of the wall: at least the wall's far face to the goal (4 - 2.15 m) away.
  EXPECT_GT(r.metrics.final_goal_distance_m, 4.0 - 2.15);
  // Without stall detection the same run flies on to a silent timeout, never arriving.
  const Scenario off = io::paper_scenario(base);
  const RunResult t = run_case(off, off.cases[0], RunOptions{false, {}, nullptr, nullptr});
  EXPECT_EQ(t.metrics.outcome, Outcome::Timeout);
  EXPECT_FALSE(t.metrics.arrival_time_s.has_value());
}

// Two layouts of an obstacle course (scenarios/antiwindup_potential_field.toml, forest seed 11, the
// course's settings: ground at the band's floor, stop at arrival, stall detection at its defaults).
Scenario course_layout(int layout, bool stall) {
  return io::load_scenario(
      std::string(AWQUAD_SOURCE_DIR) + "/scenarios/antiwindup_potential_field.toml",
      {parse_override("obstacles=[]"), parse_override("course.enabled=true"),
       parse_override("course.family=\"forest\""), parse_override("course.seed=11"),
       parse_override("course.layout=" + std::to_string(layout)),
       parse_override("simulation.stop_at_arrival=true"), parse_override("ground.enabled=true"),
       parse_override("ground.z=5.0"),
       parse_override(std::string("stall.enabled=") + (stall ? "true" : "false"))});
}

TEST(Stall, AWindUpDetourLongerThanTheWindowIsNotAStall) {
  // Layout 21, no anti-windup: within 0.33 m of the goal at 3.8 s, then the wound-up
  // integrators carry the vehicle up to 3 m away and back for more than the 10 s window; it
  // arrives at 19.7 s. Judged on the distance alone (a roam radius that never restarts the
  // window) it was declared stalled at 14.3 s.
  const Scenario sc = course_layout(21, true);
  const CaseSpec& cs = sc.find_case("none");
  const RunResult r = run_case(sc, cs, RunOptions{false, {}, nullptr, nullptr});
  EXPECT_EQ(r.metrics.outcome, Outcome::Arrived);
  ASSERT_TRUE(r.metrics.arrival_time_s.has_value());
  EXPECT_GT(*r.metrics.arrival_time_s, 19.0);
  const Scenario off = course_layout(21, false);
  const RunResult t = run_case(off, off.find_case("none"), RunOptions{false, {}, nullptr, nullptr});
  EXPECT_EQ(t.metrics.arrival_time_s, r.metrics.arrival_time_s);  // stall detection changed nothing
  Scenario distance_only = sc;
  distance_only.stall.roam_radius_m = 1e5;
  const RunResult d = run_case(distance_only, cs, RunOptions{false, {}, nullptr, nullptr});
  EXPECT_EQ(d.metrics.outcome, Outcome::Stalled);
  EXPECT_LT(d.metrics.end_time_s, 15.0);
}

TEST(Stall, ARealTrapOnACourseStillStalls) {
  // Layout 23, no anti-windup: held near an obstacle 0.5 m from the goal; without stall
  // detection it never arrives (timeout at 30 s).
  const Scenario sc = course_layout(23, true);
  const RunResult r = run_case(sc, sc.find_case("none"), RunOptions{false, {}, nullptr, nullptr});
  EXPECT_EQ(r.metrics.outcome, Outcome::Stalled);
  EXPECT_LT(r.metrics.end_time_s, 15.0);
  const Scenario off = course_layout(23, false);
  const RunResult t = run_case(off, off.find_case("none"), RunOptions{false, {}, nullptr, nullptr});
  EXPECT_EQ(t.metrics.outcome, Outcome::Timeout);
}

TEST(Stall, ARunThatArrivesIsNotStalled) {
  // The paper's case 1 arrives (Table I); stall detection on does not change its figures.
  const Scenario on = io::paper_scenario({parse_override("stall.enabled=true")});
  const Scenario off = io::paper_scenario({});
  const RunResult a = run_case(on, on.cases[0], RunOptions{false, {}, nullptr, nullptr});
  const RunResult b = run_case(off, off.cases[0], RunOptions{false, {}, nullptr, nullptr});
  EXPECT_EQ(a.metrics.outcome, Outcome::Arrived);
  EXPECT_EQ(a.metrics.distance_m, b.metrics.distance_m);
  EXPECT_EQ(a.metrics.end_time_s, b.metrics.end_time_s);
}

TEST(Stall, ItsKeysAreValidated) {
  for (const char* bad : {"stall.window=0.0", "stall.window=-1.0", "stall.min_progress=-0.1",
                          "stall.roam_radius=0.0", "stall.roam_radius=1e9",
                          "metrics.convergence_radius=0.0", "metrics.convergence_radius=1e9"}) {
    try {
      io::paper_scenario({parse_override("stall.enabled=true"), parse_override(bad)});
      ADD_FAILURE() << bad << " was accepted";
    } catch (const InputError& e) {
      const std::string key = std::string(bad).substr(0, std::string(bad).find('='));
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
}

TEST(GroundAndStall, OffTheyAreNotWrittenOnTheyRoundTrip) {
  const std::string plain = io::write_scenario(io::paper_scenario({}));
  EXPECT_EQ(plain.find("[ground]"), std::string::npos);
  EXPECT_EQ(plain.find("[stall]"), std::string::npos);
  EXPECT_EQ(plain.find("[metrics]"), std::string::npos);  // at its default
  const Scenario on = io::paper_scenario(
      {parse_override("ground.enabled=true"), parse_override("ground.z=7.5"),
       parse_override("stall.enabled=true"), parse_override("stall.window=2.5"),
       parse_override("stall.min_progress=0.125"), parse_override("stall.roam_radius=0.75"),
       parse_override("metrics.convergence_radius=0.8")});
  const Scenario back = io::read_scenario(io::write_scenario(on), "<written>");
  EXPECT_TRUE(back.ground.enabled);
  EXPECT_EQ(back.ground.z_m, 7.5);
  EXPECT_TRUE(back.stall.enabled);
  EXPECT_EQ(back.stall.window_s, 2.5);
  EXPECT_EQ(back.stall.min_progress_m, 0.125);
  EXPECT_EQ(back.stall.roam_radius_m, 0.75);
  EXPECT_EQ(back.metrics.convergence_radius_m, 0.8);
}

}  // namespace
}  // namespace awquad::sim
