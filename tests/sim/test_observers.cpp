// The observers' per-step bookkeeping against the plain formulas, on synthetic rows: the rotor
// peaks of MetricsObserver (kept per rotor, two rotors per vector) are std::max over every
// |w_app,i| and sqrt(max |s_cmd,i|) in row order, also with NaN, -0 and negative entries;
// RegimeObserver's occupancy (the all-unsaturated row counted with one comparison) is the
// per-channel count.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "awquad/control/cascaded.hpp"
#include "awquad/io/scenario_file.hpp"
#include "awquad/sim/closed_loop.hpp"
#include "awquad/sim/observers.hpp"

namespace awquad::sim {
namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// What on_start() is told: a default scenario (its arrival radius) and the control period.
RunInfo run_info(const Scenario& sc, double control_dt_s) {
  RunInfo info;
  info.scenario = &sc;
  info.control_dt_s = control_dt_s;
  return info;
}

TEST(Observers, RotorPeaksAreTheMaximaOfThePlainFormula) {
  const Scenario sc;
  const RunInfo info = run_info(sc, 0.001);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-700.0, 700.0);
  std::uniform_int_distribution<int> pick(0, 19);
  for (int run = 0; run < 20; ++run) {
    MetricsObserver obs;
    obs.on_start(info);
    double peak_w = 0.0, peak_s = 0.0;
    StepView v;
    for (long k = 0; k < 300; ++k) {
      v.k = k;
      v.t = 0.001 * static_cast<double>(k);
      for (int i = 0; i < 4; ++i) {
        const int c = pick(rng);
        v.actuators.w_app[i] = c == 0 ? NAN : c == 1 ? -0.0 : c == 2 ? -INFINITY : u(rng);
        v.actuators.s_cmd[i] = c == 3 ? NAN : u(rng) * std::abs(u(rng));
        // Before the change: the running maxima in rotor order, in the order of the rows.
        peak_w = std::max(peak_w, std::abs(v.actuators.w_app[i]));
        peak_s = std::max(peak_s, std::abs(v.actuators.s_cmd[i]));
      }
      obs.on_step(v);
      if (run < 10) continue;  // the rest of the runs check every prefix
      const RunMetrics m = obs.metrics();
      ASSERT_TRUE(same_bits(m.peak_rotor_speed, peak_w)) << run << " " << k;
      ASSERT_TRUE(same_bits(m.peak_rotor_speed_cmd, std::sqrt(peak_s))) << run << " " << k;
    }
    const RunMetrics m = obs.metrics();
    EXPECT_TRUE(same_bits(m.peak_rotor_speed, peak_w)) << run;
    EXPECT_TRUE(same_bits(m.peak_rotor_speed_cmd, std::sqrt(peak_s))) << run;
  }
}

TEST(Observers, RegimeOccupancyIsThePerChannelCount) {
  const Scenario sc;
  const RunInfo info = run_info(sc, 0.002);
  std::mt19937 rng(18);
  std::uniform_int_distribution<int> pick(0, 9);
  RegimeObserver obs;
  obs.on_start(info);
  long unsat[4] = {}, sector[4] = {}, remark[4] = {}, failed[4] = {}, any_remark = 0;
  StepView v;
  for (long k = 0; k < 5000; ++k) {
    v.t = 0.002 * static_cast<double>(k);
    v.opens_interval = pick(rng) != 0;
    v.regimes = StepRegimes{};
    if (pick(rng) < 5) {  // half the rows all unsaturated, the others mixed
      for (int ch = 0; ch < 4; ++ch) {
        const int c = pick(rng);
        v.regimes.regime[ch] = c < 4 ? design::Regime::Unsaturated
                               : c < 7 ? design::Regime::Sector
                                       : design::Regime::Remark;
        v.regimes.online_ok[ch] = pick(rng) != 0;
      }
    }
    obs.on_step(v);
    if (!v.opens_interval) continue;
    bool rm = false;
    for (int ch = 0; ch < 4; ++ch) {
      unsat[ch] += v.regimes.regime[ch] == design::Regime::Unsaturated;
      sector[ch] += v.regimes.regime[ch] == design::Regime::Sector;
      remark[ch] += v.regimes.regime[ch] == design::Regime::Remark;
      rm = rm || v.regimes.regime[ch] == design::Regime::Remark;
      failed[ch] += !v.regimes.online_ok[ch];
    }
    any_remark += rm;
  }
  const RegimeStats s = obs.stats();
  for (int ch = 0; ch < 4; ++ch) {
    EXPECT_TRUE(same_bits(s.unsaturated_s[ch], static_cast<double>(unsat[ch]) * 0.002)) << ch;
    EXPECT_TRUE(same_bits(s.sector_s[ch], static_cast<double>(sector[ch]) * 0.002)) << ch;
    EXPECT_TRUE(same_bits(s.remark_s[ch], static_cast<double>(remark[ch]) * 0.002)) << ch;
    EXPECT_TRUE(same_bits(s.online_failed_s[ch], static_cast<double>(failed[ch]) * 0.002)) << ch;
  }
  EXPECT_TRUE(same_bits(s.any_remark_s, static_cast<double>(any_remark) * 0.002));
  EXPECT_GT(unsat[0], 2000);
  EXPECT_GT(remark[3], 100);
}

// WindupObserver on synthetic rows against closed forms: 2000 rows at 1 kHz (1999 intervals),
// the goal 2 - t away (within 0.5 m from t = 1.5 s), a velocity error of 5 m/s throughout,
// rotor speeds (100, -200, 300, 400) rad/s (sum |w|^3 = 1e8), a rotor clipped on even steps.
TEST(Observers, WindupFiguresOnSyntheticRowsAreTheirClosedForms) {
  for (const double radius : {0.5, 1.0}) {
    Scenario sc;
    sc.metrics.convergence_radius_m = radius;
    WindupObserver obs;  // no controller: no integrator figures
    obs.on_start(run_info(sc, 0.001));
    StepView v;
    v.guidance.vel_c_W = Vec3(1.0, 4.0, 0.0);
    v.x.v_W = Vec3(-2.0, 0.0, 0.0);
    v.actuators.w_app.head<4>() = Vec4(100.0, -200.0, 300.0, 400.0);
    for (long k = 0; k < 2000; ++k) {
      v.k = k;
      v.t = static_cast<double>(k) / 1000.0;
      v.goal_distance_m = 2.0 - v.t;
      v.opens_interval = k < 1999;
      v.actuators.any_rotor_saturated = k % 2 == 0;
      obs.on_step(v);
    }
    const WindupMetrics m = obs.metrics(1.9);
    ASSERT_TRUE(m.convergence_start_s.has_value());
    EXPECT_EQ(*m.convergence_start_s, 2.0 - radius);  // exact: k / 1000 on the grid
    EXPECT_NEAR(*m.convergence_time_s, 1.9 - (2.0 - radius), 1e-12);
    EXPECT_NEAR(m.tracking_error_m, 5.0 * 1.999, 1e-9);
    EXPECT_NEAR(m.saturated_time_s, 1.0, 1e-12);  // 1000 even intervals of 1999
    EXPECT_NEAR(m.rotor_energy_J, sc.vehicle.drag_coeff * 1e8 * 1.999, 1e-9);
    EXPECT_FALSE(m.vel_integrator_peak.has_value());
    EXPECT_FALSE(m.rate_integrator_rms.has_value());
    EXPECT_FALSE(obs.metrics(std::nullopt).convergence_time_s.has_value());  // not arrived
  }
}

// With the cascaded controller the integrator figures are the peak and RMS of its own states,
// read after every step (recomputed here from CascadedController::state()), and run_case with
// windup_metrics gives the same figures as the observer attached by hand.
TEST(Observers, WindupIntegratorFiguresAreThoseOfTheCascadedController) {
  const Scenario sc =
      io::load_scenario(std::string(AWQUAD_SOURCE_DIR) + "/scenarios/paper_pillar.toml",
                        {{"controller.kind", "\"cascaded\""}, {"simulation.duration", "4.0"}});
  const CaseSpec& cs = sc.cases.at(1);  // saturation, no anti-windup: the integrators wind up
  ClosedLoop loop(sc, cs);
  WindupObserver obs(&loop.controller());
  loop.add_observer(obs);
  const auto& ctrl = dynamic_cast<const control::CascadedController&>(loop.controller());
  double vel_peak2 = 0.0, vel_sum2 = 0.0, rate_peak2 = 0.0, rate_sum2 = 0.0, track = 0.0;
  long n = 0;
  while (!loop.done()) {
    const StepView& v = loop.step();
    if (!v.opens_interval) continue;
    ++n;
    const double a = ctrl.state().vel_i_W.squaredNorm(), b = ctrl.state().rate_i_B.squaredNorm();
    vel_peak2 = std::max(vel_peak2, a);
    rate_peak2 = std::max(rate_peak2, b);
    vel_sum2 += a;
    rate_sum2 += b;
    track += (v.guidance.vel_c_W - v.x.v_W).norm();
  }
  const RunMetrics& rm = loop.metrics();
  const WindupMetrics m = obs.metrics(rm.arrival_time_s);
  ASSERT_TRUE(m.vel_integrator_peak && m.rate_integrator_rms);
  EXPECT_TRUE(same_bits(*m.vel_integrator_peak, std::sqrt(vel_peak2)));
  EXPECT_TRUE(same_bits(*m.rate_integrator_peak, std::sqrt(rate_peak2)));
  EXPECT_TRUE(same_bits(*m.vel_integrator_rms, std::sqrt(vel_sum2 / static_cast<double>(n))));
  EXPECT_TRUE(same_bits(*m.rate_integrator_rms, std::sqrt(rate_sum2 / static_cast<double>(n))));
  EXPECT_TRUE(same_bits(m.tracking_error_m, track * sc.simulation.control_dt()));
  EXPECT_GT(*m.vel_integrator_peak, 0.0);
  EXPECT_GT(m.saturated_time_s, 0.0);

  RunOptions opt;
  opt.record_trace = false;
  opt.windup_metrics = true;
  const RunResult r = run_case(sc, cs, opt);
  ASSERT_TRUE(r.metrics.windup.has_value());
  EXPECT_TRUE(same_bits(r.metrics.windup->rotor_energy_J, m.rotor_energy_J));
  EXPECT_TRUE(same_bits(*r.metrics.windup->vel_integrator_rms, *m.vel_integrator_rms));
  opt.windup_metrics = false;
  EXPECT_FALSE(run_case(sc, cs, opt).metrics.windup.has_value());
}

}  // namespace
}  // namespace awquad::sim
