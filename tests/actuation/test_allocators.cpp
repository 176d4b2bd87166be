// Tests for awquad::actuation allocators (allocator.hpp): clip, px4, px4_airmode, uniform.
// Oracles: the rotor limits; s = M^-1 u when it fits; the priorities each source documents
// (PX4 ControlAllocationSequentialDesaturation, Crazyflie powerDistributionCap), checked on
// hand-built saturated commands whose expected outcome is worked out in the comments; and
// Mixer::apply for clip.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>

#include "awquad/actuation/allocator.hpp"
#include "awquad/actuation/mixer.hpp"
#include "awquad/math/error.hpp"
#include "awquad/model/vehicle_params.hpp"

namespace {

using awquad::Vec4;
using awquad::actuation::ActuatorOutput;
using awquad::actuation::AllocationConfig;
using awquad::actuation::AllocationStrategy;
using awquad::actuation::apply_allocation;
using awquad::actuation::Mixer;
using awquad::model::VehicleParams;

// The quadrotor's allocations, rotors 1-4 of the rotor vector (the rest is zero).
Vec4 alloc4(const Mixer& m, AllocationStrategy s, const Vec4& u) {
  return awquad::actuation::allocate(m, s, u).head<4>();
}
Vec4 alloc4(const Mixer& m, const AllocationConfig& c, const Vec4& u) {
  return awquad::actuation::allocate(m, c, u).head<4>();
}

constexpr AllocationStrategy kAll[] = {AllocationStrategy::Clip, AllocationStrategy::Px4,
                                       AllocationStrategy::Px4Airmode, AllocationStrategy::Uniform};

// Paper vehicle: k = 7.5e-6, l = 0.1185, b = 1.4e-7, w_max = 628 -> s_max = 394384,
// thrust_max = 11.83 N, one unit of tau1/tau2 moves a rotor by 1/(4 k l) = 2.81e5 rad^2/s^2,
// one unit of tau3 by 1/(4 b) = 1.79e6 rad^2/s^2.
struct Fixture {
  VehicleParams vp;
  Mixer mx{vp};
  double smax = mx.s_max();
  Vec4 u_app(AllocationStrategy s, const Vec4& u) const { return mx.M() * alloc4(mx, s, u); }
};

// |a - b| per channel relative to a scale [N, N m, N m, N m].
double err(double a, double b, double scale) { return std::abs(a - b) / scale; }
constexpr double kTol = 1e-9;

Vec4 yaw_free(const Vec4& u) { return {u[0], u[1], u[2], 0.0}; }

template <class V>
bool within(const V& s, double smax) {
  return s.minCoeff() >= 0.0 && s.maxCoeff() <= smax;
}

// Allocator::apply into a record that held anything (the closed loop's call, into its step
// record), and with u_cmd the record's own u_cmd, gives a fresh record's bytes, for every
// registered allocator and the unsaturated one, saturating or not.
TEST(Allocators, ApplyInPlaceEqualsFreshRecordBitForBit) {
  const Fixture f;
  std::mt19937 rng(16);
  std::uniform_real_distribution<double> s(-0.6 * f.smax, 1.6 * f.smax);
  for (AllocationStrategy st : kAll) {
    for (const bool saturation : {true, false}) {
      const std::string name(awquad::actuation::allocation_strategy_name(st));
      const auto a = awquad::actuation::make_allocator({f.mx, 0.15}, name, saturation);
      for (int n = 0; n < 500; ++n) {
        const Vec4 u = f.mx.M() * Vec4(s(rng), s(rng), s(rng), s(rng));
        const ActuatorOutput ref = awquad::actuation::apply(*a, u);
        ActuatorOutput out;
        // (Anything in the N rotors' entries; the entries beyond N are zero in any record.)
        out.w_app.head<4>().setConstant(NAN);
        out.deadzone.setConstant(NAN);
        out.any_rotor_saturated = !ref.any_rotor_saturated;
        a->apply(u, out);
        ActuatorOutput self = out;
        self.u_cmd = u;
        self.s_app.head<4>().setConstant(NAN);
        a->apply(self.u_cmd, self);
        const auto eq = [](const auto& x, const auto& y) {
          return std::memcmp(&x, &y, sizeof x) == 0;
        };
        for (const ActuatorOutput* o : {&out, &self})
          ASSERT_TRUE(eq(o->u_cmd, ref.u_cmd) && eq(o->s_cmd, ref.s_cmd) &&
                      eq(o->s_app, ref.s_app) && eq(o->w_app, ref.w_app) &&
                      eq(o->u_app, ref.u_app) && eq(o->deadzone, ref.deadzone) &&
                      o->any_rotor_saturated == ref.any_rotor_saturated)
              << name << " " << n << (o == &self ? " (u_cmd aliased)" : "");
      }
    }
  }
}

TEST(Allocators, NamesRoundTripAndBadNameIsAnInputError) {
  using awquad::actuation::allocator_registry;
  const Fixture f;
  // Every strategy is registered under its name, and the registered allocator is the strategy.
  for (AllocationStrategy s : kAll) {
    const std::string name(awquad::actuation::allocation_strategy_name(s));
    ASSERT_NE(allocator_registry().get(name), nullptr) << name;
    const auto a = awquad::actuation::make_allocator({f.mx, 0.15}, name, true);
    const Vec4 u(12.0, 0.3, -0.2, 0.04);  // saturates
    EXPECT_EQ(Vec4(awquad::actuation::apply(*a, u).s_app.head<4>()), alloc4(f.mx, s, u)) << name;
  }
  try {
    (void)awquad::actuation::make_allocator({f.mx, 0.15}, "ardupilot", true, "cases[1].allocation");
    FAIL() << "expected InputError";
  } catch (const awquad::InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("cases[1].allocation"), std::string::npos) << msg;
    EXPECT_NE(msg.find("ardupilot"), std::string::npos) << msg;
    EXPECT_NE(msg.find("px4_airmode"), std::string::npos) << msg;
  }
  AllocationConfig c;
  c.validate();
  c.px4_yaw_headroom = 1.5;
  EXPECT_THROW(c.validate(), awquad::InputError);
}

TEST(Allocators, DefaultIsClipAndEqualsMixerApply) {
  const Fixture f;
  const AllocationConfig def;
  EXPECT_EQ(def.strategy, AllocationStrategy::Clip);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> T(-5.0, 20.0), tau(-0.5, 0.5), yaw(-0.05, 0.05);
  for (int n = 0; n < 2000; ++n) {
    const Vec4 u(T(rng), tau(rng), tau(rng), yaw(rng));
    const ActuatorOutput a = apply_allocation(f.mx, def, u);
    const ActuatorOutput b = f.mx.apply(u, true);
    // Bit-identical: with every option off the traces must not move.
    EXPECT_EQ(a.s_cmd, b.s_cmd);
    EXPECT_EQ(a.s_app, b.s_app);
    EXPECT_EQ(a.w_app, b.w_app);
    EXPECT_EQ(a.u_app, b.u_app);
    EXPECT_EQ(a.deadzone, b.deadzone);
    EXPECT_EQ(a.any_rotor_saturated, b.any_rotor_saturated);
  }
}

TEST(Allocators, EveryStrategyStaysWithinRotorLimits) {
  const Fixture f;
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> T(-5.0, 25.0), tau(-1.0, 1.0), yaw(-0.3, 0.3);
  for (AllocationStrategy s : kAll) {
    for (int n = 0; n < 5000; ++n) {
      const Vec4 u(T(rng), tau(rng), tau(rng), yaw(rng));
      const ActuatorOutput out = apply_allocation(f.mx, AllocationConfig{s, 0.15}, u);
      ASSERT_TRUE(within(out.s_app, f.smax)) << static_cast<int>(s) << " " << out.s_app.transpose();
      EXPECT_LT((out.deadzone - (u - f.mx.M() * out.s_app.head<4>())).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

TEST(Allocators, ExactWhenNothingSaturates) {
  const Fixture f;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> frac(0.02, 0.98);
  int px4_checked = 0;
  for (int n = 0; n < 5000; ++n) {
    Vec4 s;
    for (int i = 0; i < 4; ++i) s[i] = frac(rng) * f.smax;
    const Vec4 u = f.mx.M() * s;
    const Vec4 s_exact = f.mx.M_inv() * u;
    // clip and uniform: whenever M^-1 u fits.
    for (AllocationStrategy st : {AllocationStrategy::Clip, AllocationStrategy::Uniform})
      EXPECT_EQ(alloc4(f.mx, st, u), s_exact);
    // px4 mixes thrust/roll/pitch before yaw, so it is exact when that partial mix fits too
    // (see PartialMixSaturationChangesAFeasibleCommand for when it does not).
    if (!within(f.mx.M_inv() * yaw_free(u), f.smax)) continue;
    ++px4_checked;
    for (AllocationStrategy st : {AllocationStrategy::Px4, AllocationStrategy::Px4Airmode})
      EXPECT_LT((alloc4(f.mx, st, u) - s_exact).cwiseAbs().maxCoeff(), kTol * f.smax);
  }
  EXPECT_GT(px4_checked, 2000);
}

TEST(Allocators, Px4KeepsRollPitchAndGivesUpThrustAtTheTop) {
  const Fixture f;
  // T = 11.5 N puts every rotor at 0.972 s_max; roll 0.2 and pitch 0.1 N m add +-0.143 and
  // +-0.071 s_max: rotor 1 wants 1.186 s_max. Removing thrust fixes it (the spread 0.43 s_max
  // fits), so px4 and px4_airmode keep tau1, tau2 exactly and lower T by 4 k (0.186 s_max).
  const Vec4 u(11.5, 0.2, 0.1, 0.0);
  const Vec4 s_cmd = f.mx.M_inv() * u;
  ASSERT_GT(s_cmd.maxCoeff(), f.smax);
  ASSERT_GT(s_cmd.minCoeff(), 0.0);
  const double excess = s_cmd.maxCoeff() - f.smax;
  for (AllocationStrategy st :
       {AllocationStrategy::Px4, AllocationStrategy::Px4Airmode, AllocationStrategy::Uniform}) {
    const Vec4 ua = f.u_app(st, u);
    EXPECT_LT(err(ua[1], u[1], 0.1), kTol) << static_cast<int>(st);
    EXPECT_LT(err(ua[2], u[2], 0.1), kTol) << static_cast<int>(st);
    EXPECT_LT(err(ua[3], u[3], 0.01), kTol) << static_cast<int>(st);
    EXPECT_NEAR(ua[0], u[0] - 4.0 * f.vp.thrust_coeff * excess, 1e-9) << static_cast<int>(st);
  }
  // Clip keeps more thrust but loses torque.
  const Vec4 uc = f.u_app(AllocationStrategy::Clip, u);
  EXPECT_GT(uc[0], f.u_app(AllocationStrategy::Px4, u)[0]);
  EXPECT_LT(uc[1], u[1] - 1e-3);
  EXPECT_LT(uc[2], u[2] - 1e-3);
}

TEST(Allocators, Px4NeverRaisesThrustAirmodeMay) {
  const Fixture f;
  // T = 1 N (0.085 s_max per rotor) with roll 0.3 N m (+-0.214 s_max): rotors 2 and 3 want
  // -0.13 s_max. px4 may not raise thrust, so it reduces roll until they reach 0, i.e. until
  // T / (4k) = tau1 / (4 k l): tau1_app = T l.
  // px4_airmode raises thrust by 4 k (0.13 s_max) and keeps the roll torque.
  const Vec4 u(1.0, 0.3, 0.0, 0.0);
  const Vec4 s_cmd = f.mx.M_inv() * u;
  ASSERT_LT(s_cmd.minCoeff(), 0.0);
  ASSERT_LT(s_cmd.maxCoeff(), f.smax);
  const Vec4 up = f.u_app(AllocationStrategy::Px4, u);
  EXPECT_NEAR(up[0], u[0], 1e-12);
  EXPECT_NEAR(up[1], u[0] * f.vp.arm_length_m, 1e-12);
  const Vec4 ua = f.u_app(AllocationStrategy::Px4Airmode, u);
  EXPECT_LT(err(ua[1], u[1], 0.1), kTol);
  EXPECT_NEAR(ua[0], u[0] - 4.0 * f.vp.thrust_coeff * s_cmd.minCoeff(), 1e-9);
  EXPECT_GT(ua[0], u[0] + 0.1);
  // Uniform (Crazyflie) only shifts down from the top; at the bottom it clips like clip.
  EXPECT_EQ(alloc4(f.mx, AllocationStrategy::Uniform, u),
            alloc4(f.mx, AllocationStrategy::Clip, u));

  // Over many random commands with T >= 0, px4 never delivers more thrust than commanded.
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> T(0.0, 20.0), tau(-1.0, 1.0), yaw(-0.3, 0.3);
  int raised_by_airmode = 0;
  for (int n = 0; n < 20000; ++n) {
    const Vec4 uc(T(rng), tau(rng), tau(rng), yaw(rng));
    EXPECT_LE(f.u_app(AllocationStrategy::Px4, uc)[0], uc[0] + 1e-9) << uc.transpose();
    raised_by_airmode += f.u_app(AllocationStrategy::Px4Airmode, uc)[0] > uc[0] + 1e-6;
  }
  EXPECT_GT(raised_by_airmode, 100);
}

TEST(Allocators, Px4GivesUpYawFirst) {
  const Fixture f;
  // Hover thrust with moderate roll/pitch and a yaw torque far beyond what the rotors give
  // (0.2 N m = 0.91 s_max per rotor). px4 keeps roll and pitch exactly and lowers yaw;
  // clip distorts roll and pitch.
  const double T = f.vp.mass_kg * f.vp.gravity;
  const Vec4 u(T, 0.1, -0.05, 0.2);
  ASSERT_GT((f.mx.M_inv() * u).maxCoeff(), f.smax);
  for (AllocationStrategy st : {AllocationStrategy::Px4, AllocationStrategy::Px4Airmode}) {
    const Vec4 ua = f.u_app(st, u);
    EXPECT_LT(err(ua[1], u[1], 0.1), kTol) << static_cast<int>(st);
    EXPECT_LT(err(ua[2], u[2], 0.1), kTol) << static_cast<int>(st);
    EXPECT_GT(ua[3], 0.0);
    EXPECT_LT(ua[3], 0.5 * u[3]);
    EXPECT_LE(ua[0], u[0] + 1e-9);
  }
  const Vec4 uc = f.u_app(AllocationStrategy::Clip, u);
  EXPECT_GT(std::abs(uc[1] - u[1]) + std::abs(uc[2] - u[2]), 1e-3);

  // Yaw alone at hover: yaw is reduced, thrust is kept only within the 15 % headroom rule:
  // px4 then takes the over-the-top part from thrust (reduce only), never adds thrust.
  const Vec4 uy(T, 0.0, 0.0, 0.2);
  const Vec4 upy = f.u_app(AllocationStrategy::Px4, uy);
  EXPECT_NEAR(upy[1], 0.0, 1e-12);
  EXPECT_NEAR(upy[2], 0.0, 1e-12);
  EXPECT_LT(upy[3], uy[3]);
  EXPECT_LE(upy[0], uy[0] + 1e-9);
  // With no headroom the yaw is cut at the top and thrust is untouched.
  AllocationConfig no_headroom{AllocationStrategy::Px4, 0.0};
  const Vec4 u0 = f.mx.M() * alloc4(f.mx, no_headroom, uy);
  EXPECT_NEAR(u0[0], uy[0], 1e-9);
  EXPECT_LT(u0[3], upy[3]);
}

TEST(Allocators, PartialMixSaturationChangesAFeasibleCommand) {
  // PX4 mixes thrust/roll/pitch first: a command that fits only thanks to its yaw part
  // (rotor 1 at the top, yaw pulling it down) is desaturated before yaw is added, so px4
  // delivers less thrust than a feasible command asks for. Documented PX4 behaviour.
  // s = (0.99, 0.95, 0.5, 0.9) s_max: yaw part y = (s1 - s2 + s3 - s4) / 4 = -0.09 s_max per
  // rotor, so the yaw-free mix has rotor 1 at 1.08 s_max; px4 removes 0.08 s_max of thrust.
  const Fixture f;
  Vec4 s(0.99, 0.95, 0.5, 0.9);  // fits
  s *= f.smax;
  const Vec4 u = f.mx.M() * s;
  ASSERT_LT(u[3], 0.0);  // rotors 2 and 4 (-b) above rotors 1 and 3 (+b): yaw < 0
  ASSERT_GT((f.mx.M_inv() * yaw_free(u)).maxCoeff(), f.smax);
  EXPECT_EQ(alloc4(f.mx, AllocationStrategy::Clip, u), f.mx.M_inv() * u);
  const Vec4 up = f.u_app(AllocationStrategy::Px4, u);
  EXPECT_NEAR(up[0], u[0] - 4.0 * f.vp.thrust_coeff * 0.08 * f.smax, 1e-9);
  EXPECT_LT(err(up[1], u[1], 0.1), kTol);
  EXPECT_LT(err(up[2], u[2], 0.1), kTol);
}

TEST(Allocators, UniformPreservesTorqueDifferences) {
  const Fixture f;
  // Top-saturated commands whose rotor spread fits in [0, s_max]: shifting down keeps all three
  // torques, including yaw (which px4 would give up first), and lowers thrust by 4 k excess.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> frac(0.0, 1.0);
  int checked = 0;
  for (int n = 0; n < 5000; ++n) {
    Vec4 s;
    for (int i = 0; i < 4; ++i) s[i] = (0.3 + 0.9 * frac(rng)) * f.smax;  // up to 1.2 s_max
    const double spread = s.maxCoeff() - s.minCoeff();
    if (s.maxCoeff() <= f.smax || spread > f.smax) continue;
    ++checked;
    const Vec4 u = f.mx.M() * s;
    const Vec4 ua = f.u_app(AllocationStrategy::Uniform, u);
    EXPECT_LT(err(ua[1], u[1], 0.1), kTol);
    EXPECT_LT(err(ua[2], u[2], 0.1), kTol);
    EXPECT_LT(err(ua[3], u[3], 0.01), kTol);
    EXPECT_NEAR(ua[0], u[0] - 4.0 * f.vp.thrust_coeff * (s.maxCoeff() - f.smax), 1e-9);
    const Vec4 s_app = alloc4(f.mx, AllocationStrategy::Uniform, u);
    EXPECT_NEAR(s_app.maxCoeff(), f.smax, 1e-9 * f.smax);
  }
  EXPECT_GT(checked, 1000);
}

}  // namespace
