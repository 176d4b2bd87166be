// The anti-windup schemes of the cascaded controller (control/cascaded.hpp,
// docs/antiwindup.md) under a forced, long saturation: the vehicle is held still (the plant is
// frozen: the same state every step); for 1 s the command asks for 0.2 m/s forward (nothing
// saturates, the integrators integrate, every scheme alike), then for 29 s for a 20 m/s climb
// and 20 m/s forward: thrust, tilt and torques saturate throughout. Without anti-windup both
// integrators grow linearly (exactly k_i e t); under clamping, back-calculation and MRAW they
// stay bounded; the paper's static AWC (9), (27) acts on the command only, so its integrators
// grow as without anti-windup.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "awquad/actuation/mixer.hpp"
#include "awquad/control/cascaded.hpp"
#include "awquad/control/controller_registry.hpp"

namespace awquad::control {
namespace {

struct Sample {
  Vec3 vel_i_pre = Vec3::Zero(), rate_i_pre = Vec3::Zero();  // after the unsaturated second
  long saturated_pre = 0;
  double vel_i_10 = 0, vel_i_20 = 0, vel_i_30 = 0, rate_i_10 = 0, rate_i_20 = 0, rate_i_30 = 0;
  long saturated_steps = 0;
};

// MRAW gains the LMI gives for the paper's vehicle (MrawLmi.PaperVehicleGainsAreCertified,
// sim::resolve_mraw_gains on scenarios/antiwindup_potential_field.toml), rounded.
PartParamValues mraw_gains() {
  return {{"mraw_k_rate_1", 0.0679},
          {"mraw_k_rate_2", 0.0670},
          {"mraw_k_rate_3", 0.0199},
          {"mraw_k_vel", 1.307}};
}

Sample frozen_saturation(AntiWindup scheme) {
  const model::VehicleParams vp;  // the paper's vehicle
  const actuation::Mixer mixer(vp);
  const double dt = 0.001;
  const ControllerContext ctx{vp, mixer, dt, true, scheme == AntiWindup::StaticAwc, true, scheme};
  const ControllerConfig awc;
  const PartParams p = PartParams::resolve(cascaded_schema(), mraw_gains(), "controller.params",
                                           kCascadedControllerKind);
  CascadedController c(ctx, awc, p);
  model::RigidBodyState x;
  x.p_W = Vec3(0.0, 0.0, -3.0);
  c.reset(x);
  ControlInput in;
  in.x = x;
  Sample s;
  for (int k = 1; k <= 30000; ++k) {
    in.t_s = k * dt;
    in.vel_c_W = k <= 1000 ? Vec3(0.2, 0.0, 0.0) : Vec3(20.0, 0.0, -20.0);  // z down: climb
    const ControlOutput out = step(c, in);
    c.commit(mixer.apply(out.u_cmd, true));
    if (k == 1000) {
      s.vel_i_pre = c.state().vel_i_W;
      s.rate_i_pre = c.state().rate_i_B;
      s.saturated_pre = c.state().saturated_steps;
    }
    if (k == 10000) {
      s.vel_i_10 = c.state().vel_i_W.norm();
      s.rate_i_10 = c.state().rate_i_B.norm();
    }
    if (k == 20000) {
      s.vel_i_20 = c.state().vel_i_W.norm();
      s.rate_i_20 = c.state().rate_i_B.norm();
    }
  }
  s.vel_i_30 = c.state().vel_i_W.norm();
  s.rate_i_30 = c.state().rate_i_B.norm();
  s.saturated_steps = c.state().saturated_steps;
  std::printf(
      "[ aw ] %-16s |I_vel| %.4g (1 s), %.6g -> %.6g m/s^2, |I_rate| %.4g (1 s), %.6g -> %.6g "
      "rad/s^2 (t = 20 -> 30 s), saturated steps %ld\n",
      antiwindup_name(scheme), s.vel_i_pre.norm(), s.vel_i_20, s.vel_i_30, s.rate_i_pre.norm(),
      s.rate_i_20, s.rate_i_30, s.saturated_steps);
  return s;
}

void expect_linear_growth(const Sample& s) {
  // I = I(1 s) + k_i e (t - 1 s): the same growth from 20 s to 30 s as from 10 s to 20 s, and
  // large.
  EXPECT_NEAR((s.vel_i_30 - s.vel_i_20) / (s.vel_i_20 - s.vel_i_10), 1.0, 1e-3);
  EXPECT_NEAR((s.rate_i_30 - s.rate_i_20) / (s.rate_i_20 - s.rate_i_10), 1.0, 1e-3);
  EXPECT_GT(s.vel_i_30, 100.0);
  EXPECT_GT(s.rate_i_30, 100.0);
}

/// The unsaturated first second: nothing saturates, and the scheme integrates as none does.
void expect_unsaturated_start_as_none(const Sample& s, const Sample& none) {
  EXPECT_EQ(s.saturated_pre, 0);
  EXPECT_GT(s.vel_i_pre.norm(), 0.0);
  EXPECT_GT(s.rate_i_pre.norm(), 0.0);
  EXPECT_EQ(s.vel_i_pre, none.vel_i_pre);
  EXPECT_EQ(s.rate_i_pre, none.rate_i_pre);
}

void expect_bounded(AntiWindup scheme) {
  const Sample none = frozen_saturation(AntiWindup::None);
  const Sample s = frozen_saturation(scheme);
  expect_unsaturated_start_as_none(s, none);
  EXPECT_EQ(s.saturated_steps, 29000);
  // Settled: changes by less than 1 % of the unbounded integrator between 20 s and 30 s, and
  // stays below a fifth of it.
  EXPECT_LE(std::abs(s.vel_i_30 - s.vel_i_20), 0.01 * none.vel_i_30);
  EXPECT_LE(std::abs(s.rate_i_30 - s.rate_i_20), 0.01 * none.rate_i_30);
  EXPECT_LT(s.vel_i_30, 0.2 * none.vel_i_30);
  EXPECT_LT(s.rate_i_30, 0.2 * none.rate_i_30);
}

TEST(AntiWindup, WithoutAntiWindupTheIntegratorsGrowLinearlyUnderSaturation) {
  const Sample s = frozen_saturation(AntiWindup::None);
  EXPECT_EQ(s.saturated_steps, 29000);
  expect_linear_growth(s);
}

TEST(AntiWindup, ClampingKeepsTheIntegratorsBounded) { expect_bounded(AntiWindup::Clamping); }

TEST(AntiWindup, BackCalculationKeepsTheIntegratorsBounded) {
  expect_bounded(AntiWindup::BackCalculation);
}

TEST(AntiWindup, MrawKeepsTheIntegratorsBounded) { expect_bounded(AntiWindup::Mraw); }

TEST(AntiWindup, ThePapersStaticAwcActsOnTheCommandOnlySoTheIntegratorsStillWindUp) {
  const Sample s = frozen_saturation(AntiWindup::StaticAwc);
  expect_unsaturated_start_as_none(s, frozen_saturation(AntiWindup::None));
  EXPECT_EQ(s.saturated_steps, 29000);
  expect_linear_growth(s);
}

TEST(AntiWindup, MrawWithoutGainsIsAnInputError) {
  const model::VehicleParams vp;
  const actuation::Mixer mixer(vp);
  const ControllerContext ctx{vp, mixer, 0.001, true, false, true, AntiWindup::Mraw};
  const PartParams p = PartParams::resolve(cascaded_schema(), {}, "controller.params", "cascaded");
  EXPECT_THROW(CascadedController(ctx, ControllerConfig{}, p), InputError);
}

TEST(AntiWindup, ConditionalIntegrationStopsOnlyIntoTheSaturation) {
  EXPECT_DOUBLE_EQ(integrate_conditional(1.0, 2.0, 0.0, 10.0, 0.5), 2.0);   // unsaturated
  EXPECT_DOUBLE_EQ(integrate_conditional(1.0, 2.0, 0.3, 10.0, 0.5), 1.0);   // would push further
  EXPECT_DOUBLE_EQ(integrate_conditional(1.0, -2.0, 0.3, 10.0, 0.5), 0.0);  // leaves saturation
  EXPECT_DOUBLE_EQ(integrate_conditional(9.5, 2.0, 0.0, 10.0, 0.5), 10.0);  // limit
  EXPECT_DOUBLE_EQ(integrate_back_calculation(1.0, 2.0, 0.5, 4.0, 0.5), 1.0);
  // MRAW state: x' = b (-k x - dz)
  EXPECT_DOUBLE_EQ(mraw_state_step(1.0, 2.0, 3.0, 0.5, 0.1), 1.0 + 0.1 * 2.0 * (-3.0 - 0.5));
}

TEST(AntiWindup, TheCascadedControllerIsRegistered) {
  const auto& e = controller_registry().find("controller.kind", kCascadedControllerKind);
  EXPECT_EQ(e.name, "cascaded");
  EXPECT_FALSE(e.params.empty());
}

}  // namespace
}  // namespace awquad::control
