// The cascaded controller and its anti-windup schemes in closed loop (docs/antiwindup.md):
// without saturation every scheme flies the same run bit for bit (no deadzone, nothing for a
// scheme to do); the paper scenario flown by the cascaded controller arrives without
// collision in case 1; on layouts of the anti-windup benchmark the reference never winds up
// and no saturated scheme arrives where it does not; the MRAW gains reach the controller
// through sim::resolve_gains; the scenario keys `[[cases]] antiwindup` read, write and check as
// documented.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "awquad/control/cascaded.hpp"
#include "awquad/io/scenario_file.hpp"
#include "awquad/math/error.hpp"
#include "awquad/sim/closed_loop.hpp"
#include "awquad/sim/resolve_gains.hpp"

namespace awquad::sim {
namespace {

using control::AntiWindup;

constexpr AntiWindup kSchemes[] = {AntiWindup::None, AntiWindup::Clamping,
                                   AntiWindup::BackCalculation, AntiWindup::StaticAwc,
                                   AntiWindup::Mraw};

/// Every step's command and state, to compare runs bit for bit.
class Recorder final : public StepObserver {
 public:
  void on_step(const StepView& v) override {
    for (int i = 0; i < 4; ++i) values.push_back(v.control.u_cmd[i]);
    for (int i = 0; i < 3; ++i) values.push_back(v.x.p_W[i]);
    for (int i = 0; i < 3; ++i) values.push_back(v.x.v_W[i]);
  }
  std::vector<double> values;
};

struct Run {
  std::vector<double> values;
  RunMetrics metrics;
  long saturated_steps = 0;
};

// The paper's flight with its former single pillar (scenarios/paper_pillar.toml, the layout the
// cascaded controller's defaults were chosen on, as scenarios/antiwindup_potential_field.toml
// flies it).
Scenario cascaded_paper(std::vector<io::Override> extra = {}) {
  std::vector<io::Override> o{{"controller.kind", "\"cascaded\""}};
  o.insert(o.end(), extra.begin(), extra.end());
  Scenario sc =
      io::load_scenario(std::string(AWQUAD_SOURCE_DIR) + "/scenarios/paper_pillar.toml", o);
  return sc;
}

Run fly(Scenario sc, std::size_t case_index, AntiWindup scheme) {
  CaseSpec cs = sc.cases.at(case_index);
  cs.antiwindup = scheme;
  cs.awc = scheme == AntiWindup::StaticAwc;
  sc.cases = {cs};
  sc.validate();
  resolve_gains(sc);  // designs the MRAW gains when the case flies mraw
  ClosedLoop loop(sc, sc.cases[0]);
  Recorder rec;
  loop.add_observer(rec);
  loop.run();
  Run r;
  r.values = std::move(rec.values);
  r.metrics = loop.metrics();
  r.saturated_steps =
      dynamic_cast<control::CascadedController&>(loop.controller()).state().saturated_steps;
  return r;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

void expect_identical_under_every_scheme(const Scenario& sc, std::size_t case_index) {
  const Run none = fly(sc, case_index, AntiWindup::None);
  EXPECT_EQ(none.saturated_steps, 0) << "the reference run must not saturate";
  EXPECT_GT(none.values.size(), 1000u);
  for (AntiWindup a : kSchemes) {
    const Run r = fly(sc, case_index, a);
    EXPECT_EQ(r.saturated_steps, 0) << control::antiwindup_name(a);
    EXPECT_TRUE(same_bits(r.values, none.values)) << control::antiwindup_name(a);
    EXPECT_EQ(r.metrics.distance_m, none.metrics.distance_m) << control::antiwindup_name(a);
  }
}

TEST(AntiWindupRuns, WithoutSaturationEverySchemeFliesTheSameRun) {
  // Case 1 (no rotor limits), the tilt limit out of reach: no deadzone anywhere.
  expect_identical_under_every_scheme(
      cascaded_paper({{"controller.params.tilt_max_deg", "80"}, {"simulation.duration", "10"}}), 0);
}

TEST(AntiWindupRuns, RotorsThatNeverClipGiveTheSameRunUnderEveryScheme) {
  // Saturating rotors (case 2's clip allocator) with limits far above what the flight needs.
  expect_identical_under_every_scheme(cascaded_paper({{"controller.params.tilt_max_deg", "80"},
                                                      {"vehicle.rotor_speed_max", "2000"},
                                                      {"simulation.duration", "10"}}),
                                      1);
}

// A layout of the anti-windup benchmark (scenarios/antiwindup.toml) as `awquad course` flies
// it (forest, development seed 1, ground at the band's floor, stall detection), with the rotor
// limit tightened to 600 rad/s so that the saturated cases do saturate.
Scenario benchmark_layout(int layout, std::vector<io::Override> extra = {}) {
  std::vector<io::Override> o{{"obstacles", "[]"},
                              {"course.enabled", "true"},
                              {"course.family", "\"forest\""},
                              {"course.seed", "1"},
                              {"course.layout", std::to_string(layout)},
                              {"simulation.stop_at_arrival", "true"},
                              {"ground.enabled", "true"},
                              {"ground.z", "5.0"},
                              {"stall.enabled", "true"},
                              {"vehicle.rotor_speed_max", "600"}};
  o.insert(o.end(), extra.begin(), extra.end());
  return io::load_scenario(std::string(AWQUAD_SOURCE_DIR) + "/scenarios/antiwindup.toml", o);
}

TEST(AntiWindupBenchmark, TheReferenceNeverWindsUpAndNoSchemeSucceedsWhereItFails) {
  for (int layout : {0, 1, 2}) {
    const Scenario sc = benchmark_layout(layout);
    ASSERT_EQ(sc.cases[0].name, "reference");
    // No deadzone reaches the reference's integrators: every scheme flies it bit for bit.
    expect_identical_under_every_scheme(sc, 0);
    const auto ref = fly(sc, 0, sc.cases[0].antiwindup_scheme());
    const bool ref_arrived = ref.metrics.outcome == Outcome::Arrived;
    long saturated = 0;
    for (std::size_t c = 1; c < sc.cases.size(); ++c) {
      const auto r = fly(sc, c, sc.cases[c].antiwindup_scheme());
      saturated += r.saturated_steps;
      if (r.metrics.outcome == Outcome::Arrived) {
        EXPECT_TRUE(ref_arrived) << "layout " << layout << ": " << sc.cases[c].name
                                 << " arrives where the reference does not";
      }
    }
    EXPECT_GT(saturated, 0) << "layout " << layout << ": the saturated cases never saturated";
  }
  // The check can fail: with a tilt limit the velocity loop reaches, the reference's own
  // setpoint limit feeds its integrators a deadzone.
  EXPECT_GT(fly(benchmark_layout(0, {{"controller.params.tilt_max_deg", "8"}}), 0, AntiWindup::None)
                .saturated_steps,
            0);
}

TEST(AntiWindupRuns, ThePaperScenarioFlownByTheCascadedControllerArrivesInCase1) {
  const Scenario sc = cascaded_paper();
  ClosedLoop loop(sc, sc.cases.at(0));
  loop.run();
  const RunMetrics& m = loop.metrics();
  std::printf(
      "[ cascaded ] case 1: outcome %s, arrival %.3f s, distance %.4f m, min clearance %.3f m\n",
      to_string(m.outcome), m.arrival_time_s.value_or(-1.0), m.distance_m, m.min_clearance_m);
  EXPECT_TRUE(m.arrival_time_s.has_value());
  EXPECT_GT(m.min_clearance_m, sc.simulation.collision_radius_m);
  EXPECT_NE(m.outcome, Outcome::Collision);
  EXPECT_LT(m.final_goal_distance_m, sc.simulation.arrival_radius_m);
}

TEST(AntiWindupRuns, ResolveGainsDesignsTheMrawGainsOnlyWhenACaseFliesMraw) {
  Scenario sc = cascaded_paper();
  EXPECT_FALSE(resolve_mraw_gains(sc).has_value());  // the paper's cases: none / static_awc
  EXPECT_TRUE(sc.controller_choice.params.empty());
  sc.cases[1].antiwindup = AntiWindup::Mraw;
  const auto r = resolve_mraw_gains(sc);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->status, design::MrawDesignResult::Status::Designed);
  const design::MrawDesignRequest req = mraw_request(sc);
  for (std::size_t i = 0; i < req.channels.size(); ++i)
    std::printf("[ mraw ] %s: b = %.6g, u_max = %.6g, region %g, decay %g -> k = %.6g\n",
                req.channels[i].name.c_str(), req.channels[i].b, req.channels[i].u_max,
                req.channels[i].region, req.channels[i].decay, r->gain[i]);
  for (const char* k : {"mraw_k_rate_1", "mraw_k_rate_2", "mraw_k_rate_3", "mraw_k_vel"})
    EXPECT_GT(sc.controller_choice.params.at(k), 0.0) << k;
  // Given gains are kept: nothing more to design.
  EXPECT_FALSE(resolve_mraw_gains(sc).has_value());
}

TEST(AntiWindupRuns, CaseKeyReadsWritesAndChecks) {
  Scenario sc = cascaded_paper(
      {{"cases[1].antiwindup", "\"back_calculation\""}, {"cases[2].antiwindup", "\"none\""}});
  EXPECT_EQ(sc.cases[1].antiwindup_scheme(), AntiWindup::BackCalculation);
  EXPECT_FALSE(sc.cases[1].awc);
  EXPECT_EQ(sc.cases[2].antiwindup_scheme(), AntiWindup::None);
  EXPECT_FALSE(sc.cases[2].awc);  // antiwindup decides
  EXPECT_FALSE(sc.cases[0].antiwindup.has_value());
  const std::string toml = io::write_scenario(sc);
  EXPECT_NE(toml.find("antiwindup = 'back_calculation'"), std::string::npos) << toml;
  // The paper's controller takes only none / static_awc.
  EXPECT_THROW(io::paper_scenario({{"cases[1].antiwindup", "\"clamping\""}}), InputError);
  EXPECT_NO_THROW(io::paper_scenario({{"cases[1].antiwindup", "\"static_awc\""}}));
  EXPECT_THROW(io::paper_scenario({{"cases[1].antiwindup", "\"windup\""}}), InputError);
  // A CaseSpec built in C++ with awc contradicting antiwindup is refused.
  Scenario bad = cascaded_paper();
  bad.cases[2].antiwindup = AntiWindup::Mraw;  // awc stays true
  EXPECT_THROW(bad.validate(), InputError);
}

}  // namespace
}  // namespace awquad::sim
