// Remark 1/2 in the loop: the trace's regime and online-condition columns agree
// with an independent evaluation of (16)/(34) and of the sign of Vdot (paper_notes §5), and
// the summary's occupancy is the trace's.
#include <gtest/gtest.h>

#include <cmath>

#include "awquad/io/scenario_file.hpp"
#include "awquad/sim/closed_loop.hpp"
#include "awquad/sim/resolve_gains.hpp"

namespace awquad::sim {
namespace {

struct Channel {
  double TraceRow::*app;
  double TraceRow::*beta;
  double TraceRow::*dz;
  double TraceRow::*regime;
  double TraceRow::*ok;
};
const Channel kChannels[4] = {
    {&TraceRow::T_app, &TraceRow::T_beta, &TraceRow::Dz_T, &TraceRow::sector_T, &TraceRow::online_ok_T},
    {&TraceRow::tau1_app, &TraceRow::tau1_beta, &TraceRow::Dz_tau1, &TraceRow::sector_tau1,
     &TraceRow::online_ok_tau1},
    {&TraceRow::tau2_app, &TraceRow::tau2_beta, &TraceRow::Dz_tau2, &TraceRow::sector_tau2,
     &TraceRow::online_ok_tau2},
    {&TraceRow::tau3_app, &TraceRow::tau3_beta, &TraceRow::Dz_tau3, &TraceRow::sector_tau3,
     &TraceRow::online_ok_tau3},
};

void check_case(const Scenario& sc, const CaseSpec& cs) {
  const RunResult r = run_case(sc, cs);
  const control::Gains& G = sc.controller.gains;
  const double awc = cs.awc ? 1.0 : 0.0;
  long remark_rows = 0, failed_rows = 0, checked = 0;
  std::array<long, 4> remark_count{};
  for (std::size_t k = 0; k + 1 < r.trace.size(); ++k) {
    const TraceRow& row = r.trace[k];
    bool any_remark = false;
    for (int ch = 0; ch < 4; ++ch) {
      const Channel& c = kChannels[ch];
      const double regime = row.*(c.regime);
      if (row.any_sat == 0.0 || !cs.saturation) {
        EXPECT_EQ(regime, 0.0);
        EXPECT_EQ(row.*(c.ok), 1.0);
        continue;
      }
      const double prod = (row.*(c.app) - row.*(c.beta)) * row.*(c.dz);
      const double expected = row.*(c.dz) == 0.0 ? 0.0 : (prod > 0.0 ? 1.0 : 2.0);
      ASSERT_EQ(regime, expected) << "row " << k << " channel " << ch;
      if (regime != 2.0) {
        EXPECT_EQ(row.*(c.ok), 1.0);
        continue;
      }
      any_remark = true;
      ++remark_count[ch];
      // Online condition <=> Vdot <= 0 at this instant (paper_notes §5), written out here.
      double lhs;
      if (ch == 0) {
        const double e = row.vz - row.w_d;
        const double d = std::cos(row.phi) * std::cos(row.theta) * row.Dz_T;
        lhs = G.K_w * e * e - (1.0 + awc * G.K_abar) / sc.vehicle.mass_kg * e * d;
      } else {
        const double omega[3] = {row.p, row.q, row.r};
        const double omega_d[3] = {row.omega1_d, row.omega2_d, row.omega3_d};
        const double e = omega[ch - 1] - omega_d[ch - 1];
        lhs = G.K_omega[ch - 1] * e * e + (1.0 + awc * G.K_a[ch - 1]) * e * row.*(c.dz);
      }
      if (std::abs(lhs) < 1e-12) continue;  // on the boundary either answer is acceptable
      EXPECT_EQ(row.*(c.ok), lhs >= 0.0 ? 1.0 : 0.0) << "row " << k << " channel " << ch;
      ++checked;
      if (row.*(c.ok) == 0.0) ++failed_rows;
    }
    if (any_remark) ++remark_rows;
  }
  const double dt_c = sc.simulation.control_dt();
  EXPECT_NEAR(r.metrics.regimes.any_remark_s, static_cast<double>(remark_rows) * dt_c, 1e-9);
  for (int ch = 0; ch < 4; ++ch)
    EXPECT_NEAR(r.metrics.regimes.remark_s[ch], static_cast<double>(remark_count[ch]) * dt_c, 1e-9);
  EXPECT_EQ(r.metrics.regimes.online_ever_failed(), failed_rows > 0);
  if (cs.saturation) {
    EXPECT_GT(checked, 0) << cs.name << ": the scenario must reach the Remark regime";
  }
}

TEST(Regimes, TraceColumnsMatchAnIndependentEvaluation) {
  const Scenario sc = io::paper_scenario({io::parse_override("simulation.duration=4")});
  for (const CaseSpec& cs : sc.cases) check_case(sc, cs);
}

TEST(Regimes, CaseWithoutSaturationNeverLeavesTheUnsaturatedRegime) {
  const Scenario sc = io::paper_scenario({io::parse_override("simulation.duration=4")});
  const RunResult r = run_case(sc, sc.cases[0]);
  EXPECT_EQ(r.metrics.regimes.any_remark_s, 0.0);
  EXPECT_FALSE(r.metrics.regimes.first_remark_s.has_value());
  EXPECT_NEAR(r.metrics.regimes.unsaturated_s[0], 4.0, 1e-9);
}

TEST(Regimes, DesignedGainsLieOnTheLmiFace) {
  Scenario sc = io::paper_scenario({io::parse_override("design.gains=\"design\""),
                                    io::parse_override("design.fixed_K_omega_attitude=0.9605"),
                                    io::parse_override("design.fixed_K_omega_thrust=0.9019")});
  const auto rep = resolve_gains(sc);
  ASSERT_TRUE(rep.has_value());
  const control::Gains& g = sc.controller.gains;
  EXPECT_DOUBLE_EQ(g.K_omega.x(), 0.9605);
  EXPECT_DOUBLE_EQ(g.K_w, 0.9019);
  EXPECT_NEAR(g.K_a.y(), 1.0, 1e-6);   // Y = V by symmetry
  EXPECT_NEAR(g.K_abar, 1.0, 1e-6);
  // W = (1 + K_a)/K_omega on the face Y + V = K_omega (paper_notes §5).
  EXPECT_NEAR(rep->W_attitude, (1.0 + g.K_a.x()) / g.K_omega.x(), 1e-6);
  // Scenario gains are left alone by default.
  Scenario plain = io::paper_scenario();
  EXPECT_FALSE(resolve_gains(plain).has_value());
}

}  // namespace
}  // namespace awquad::sim
