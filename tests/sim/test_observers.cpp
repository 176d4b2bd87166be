// The observers' per-step bookkeeping against the plain formulas, on synthetic rows: the rotor
// peaks of MetricsObserver (kept per rotor, two rotors per vector) are std::max over every
// |w_app,i| and sqrt(max |s_cmd,i|) in row order, also with NaN, -0 and negative entries;
// RegimeObserver's occupancy (the all-unsaturated row counted with one comparison) is the
// per-channel count.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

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

}  // namespace
}  // namespace awquad::sim
