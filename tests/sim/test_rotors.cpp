// N rotors and rotor faults in the closed loop. Oracles: the hexarotor's mixer against its
// closed form and M M^+ = I, the pseudo-inverse's minimum norm, the hexarotor scenario's
// arrival, the plant's vertical acceleration after a partial rotor loss at hover against
// (g - T_plant / m) with T_plant worked out by hand, and a total rotor loss that a
// fault-tolerant hexarotor (spins PPNNPN) survives and a quadrotor does not.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "awquad/actuation/allocator.hpp"
#include "awquad/actuation/mixer.hpp"
#include "awquad/io/scenario_file.hpp"
#include "awquad/math/error.hpp"
#include "awquad/model/rotor_faults.hpp"
#include "awquad/sim/closed_loop.hpp"

namespace awquad::sim {
namespace {

RunOptions no_trace() {
  RunOptions o;
  o.record_trace = false;
  return o;
}

Scenario hexa() {
  return io::load_scenario(std::string(AWQUAD_SOURCE_DIR) + "/scenarios/hexa.toml");
}

TEST(Rotors, HexaMixerIsTheGeometryAndItsPseudoInverse) {
  const Scenario sc = hexa();
  ASSERT_EQ(sc.vehicle.rotor_count(), 6);
  const actuation::Mixer mx(sc.vehicle);
  ASSERT_EQ(mx.rotor_count(), 6);
  const double k = sc.vehicle.thrust_coeff, b = sc.vehicle.drag_coeff;
  const MixMat& M = mx.effectiveness();
  for (int i = 0; i < kMaxRotors; ++i) {
    if (i >= 6) {
      EXPECT_EQ(M.col(i), Vec4::Zero()) << i;
      EXPECT_EQ(mx.effectiveness_inverse().row(i).norm(), 0.0) << i;
      continue;
    }
    const model::Rotor& r = sc.vehicle.rotors[static_cast<std::size_t>(i)];
    EXPECT_EQ(M(0, i), k);
    EXPECT_EQ(M(1, i), -r.position_B.y() * k);
    EXPECT_EQ(M(2, i), r.position_B.x() * k);
    EXPECT_EQ(M(3, i), r.spin * b);
  }
  EXPECT_LT((M * mx.effectiveness_inverse() - Mat4::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  // Hover: the weight shared equally, m g / (6 k) per rotor (the frame is symmetric).
  const RotorVec s = mx.mix(Vec4(sc.vehicle.mass_kg * sc.vehicle.gravity, 0, 0, 0));
  for (int i = 0; i < 6; ++i)
    EXPECT_NEAR(s[i], sc.vehicle.mass_kg * sc.vehicle.gravity / (6 * k), 1e-9 * s[i]) << i;
  EXPECT_NEAR(std::sqrt(s[0]), sc.vehicle.hover_rotor_speed(), 1e-9);
  // Minimum norm: adding a null-space direction of M to M^+ u never makes it shorter.
  const Vec4 u(12.0, 0.1, -0.05, 0.01);
  const RotorVec s0 = mx.mix(u);
  Eigen::Matrix<double, 4, 6> M6 = M.leftCols<6>();
  const Eigen::FullPivLU<Eigen::Matrix<double, 4, 6>> lu(M6);
  const Eigen::MatrixXd Z = lu.kernel();
  ASSERT_EQ(Z.cols(), 2);
  for (int j = 0; j < 2; ++j)
    for (double a : {-1e4, 1e3, 5e4}) {
      const Eigen::VectorXd other = s0.head<6>() + a * Z.col(j);
      EXPECT_LT((M6 * other - u).norm(), 1e-9);
      EXPECT_GT(other.norm(), s0.norm());
    }
}

TEST(Rotors, HexaAllocatorsStayInTheBoxAndAreExactWhenItFits) {
  const Scenario sc = hexa();
  const actuation::Mixer mx(sc.vehicle);
  const double smax = mx.s_max();
  for (const char* name : {"clip", "px4", "px4_airmode", "uniform"}) {
    const auto a = actuation::make_allocator({mx, 0.15}, name, true);
    // Inside the box: exact.
    const Vec4 u_in(9.9, 0.01, -0.01, 0.0005);
    const actuation::ActuatorOutput in = actuation::apply(*a, u_in);
    EXPECT_FALSE(in.any_rotor_saturated) << name;
    EXPECT_LT((in.u_app - u_in).cwiseAbs().maxCoeff(), 1e-9) << name;
    // Far outside: every rotor in [0, w_max^2], entries 7-8 zero.
    const Vec4 u_out(20.0, 0.4, -0.3, 0.05);
    const actuation::ActuatorOutput out = actuation::apply(*a, u_out);
    EXPECT_TRUE(out.any_rotor_saturated) << name;
    EXPECT_GE(out.s_app.minCoeff(), 0.0) << name;
    EXPECT_LE(out.s_app.maxCoeff(), smax) << name;
    EXPECT_EQ(out.s_app.tail<2>(), Eigen::Vector2d::Zero()) << name;
    EXPECT_LT((out.u_app - mx.channels(out.s_app)).cwiseAbs().maxCoeff(), 1e-12) << name;
  }
}

TEST(Rotors, HexaScenarioArrives) {
  const Scenario sc = hexa();
  EXPECT_TRUE(sc.warnings().empty()) << sc.warnings().front();
  for (const CaseSpec& cs : sc.cases) {
    EXPECT_FALSE(exact_awc_loop_applies(cs, 6)) << cs.name;
    const RunResult r = run_case(sc, cs);
    SCOPED_TRACE(cs.name);
    EXPECT_EQ(r.metrics.outcome, Outcome::Arrived) << to_string(r.metrics.outcome);
    EXPECT_GT(r.metrics.min_clearance_m, sc.simulation.collision_radius_m);
    // Six rotors turn: w5 and w6 are not the quadrotor's zeros.
    EXPECT_GT(r.metrics.peak_rotor_speed, 0.9 * sc.vehicle.hover_rotor_speed());
  }
  // Unsaturated, the achieved channels are M M^+ u = u (to rounding): the hexarotor flies the
  // quadrotor's case 1 on the same scene (scenarios/paper_pillar.toml), whatever its mixer.
  const Scenario quad = io::paper_pillar_scenario();
  const RunMetrics hx1 = run_case(sc, sc.cases.at(0), no_trace()).metrics;
  const RunMetrics q1 = run_case(quad, quad.cases.at(0), no_trace()).metrics;
  EXPECT_NEAR(hx1.distance_m, q1.distance_m, 1e-6);
  ASSERT_TRUE(hx1.arrival_time_s && q1.arrival_time_s);
  EXPECT_NEAR(*hx1.arrival_time_s, *q1.arrival_time_s, 1e-9);
  // The exact loop is asked for on a hexarotor: a warning that names the key.
  Scenario exact = sc;
  exact.controller.awc_loop = control::AwcLoop::Exact;
  ASSERT_FALSE(exact.warnings().empty());
  EXPECT_NE(exact.warnings().back().find("controller.awc_loop"), std::string::npos);
}

TEST(RotorFaults, EffectivenessIsItsClosedForm) {
  model::RotorFault f;
  f.rotor = 2;
  f.start_s = 1.0;
  f.effectiveness = 0.25;
  EXPECT_EQ(f.effectiveness_at(0.999), 1.0);
  EXPECT_EQ(f.effectiveness_at(1.0), 0.25);
  f.ramp_s = 2.0;
  EXPECT_EQ(f.effectiveness_at(1.0), 1.0);
  EXPECT_DOUBLE_EQ(f.effectiveness_at(2.0), 1.0 - 0.75 * 0.5);
  EXPECT_EQ(f.effectiveness_at(3.0), 0.25);
  EXPECT_EQ(f.effectiveness_at(30.0), 0.25);
  model::RotorFault g = f;
  g.ramp_s = 0.0;
  g.effectiveness = 0.5;
  const RotorVec eta = model::rotor_effectiveness({f, g}, 4, 5.0);
  EXPECT_EQ(eta[0], 1.0);
  EXPECT_EQ(eta[1], 0.25 * 0.5);  // two faults on one rotor multiply
  EXPECT_EQ(eta[3], 1.0);
  EXPECT_EQ(eta[4], 0.0);  // beyond N
}

TEST(RotorFaults, ValidationNamesTheField) {
  Scenario sc = io::paper_scenario();
  model::RotorFault f;
  f.rotor = 5;
  sc.faults = {f};
  try {
    sc.validate();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(
        std::string(e.what()).find("faults[0].rotor = 5: expected a rotor of the vehicle, 1 to 4"),
        std::string::npos)
        << e.what();
  }
  sc.faults[0].rotor = 1;
  sc.faults[0].effectiveness = 1.5;
  EXPECT_THROW(sc.validate(), InputError);
  sc.faults[0].effectiveness = 0.5;
  EXPECT_NO_THROW(sc.validate());
  // Read from a file, with its line.
  const std::string toml = "[[faults]]\nrotor = 3\nstart = 2.5\neffectiveness = 0.4\nramp = 0.5\n";
  const Scenario r = io::read_scenario(toml, "f.toml");
  ASSERT_EQ(r.faults.size(), 1u);
  EXPECT_EQ(r.faults[0].rotor, 3);
  EXPECT_EQ(r.faults[0].start_s, 2.5);
  EXPECT_EQ(r.faults[0].effectiveness, 0.4);
  EXPECT_EQ(r.faults[0].ramp_s, 0.5);
  EXPECT_EQ(io::read_scenario(io::write_scenario(r), "w.toml").faults[0].ramp_s, 0.5);
  EXPECT_THROW(io::read_scenario("[[faults]]\nrotor = 1\nstart = 0.0\n", "m.toml"), InputError);
  EXPECT_THROW(io::read_scenario(
                   "[[faults]]\nrotor = 1\nstart = 0\neffectiveness = 0.5\nramps = 1\n", "k.toml"),
               InputError);
}

// At hover (case 1, nothing saturates), rotor 1 at half effectiveness from t = 0: over the
// first control period the plant's thrust is m g - k s_h / 2 with s_h = m g / (4 k) the hover
// squared speed, so the vertical velocity after it is (g - T_plant / m) dt = g dt / 8 (the
// attitude moves only by the torque of that period: second order in dt). Without the fault:
// zero. The controller is told the healthy rotors' thrust (T_app = m g).
TEST(RotorFaults, HalfLossAtHoverLosesAnEighthOfTheThrust) {
  Scenario sc = io::paper_scenario({{"simulation.duration", "0.01"}, {"wind.enabled", "false"}});
  sc.obstacles.clear();
  sc.start_W = Vec3(0.0, 0.0, 3.0);
  sc.goal_W = sc.start_W;
  model::RotorFault f;
  f.rotor = 1;
  f.effectiveness = 0.5;
  sc.faults = {f};
  sc.validate();
  ClosedLoop loop(sc, sc.cases.at(0));
  const StepView& v0 = loop.step();
  const double g = sc.vehicle.gravity, dt = sc.simulation.control_dt();
  EXPECT_NEAR(v0.actuators.u_app[0], sc.vehicle.mass_kg * g, 1e-9);  // the controller's view
  const double vz = loop.state().v_W.z();
  EXPECT_NEAR(vz, g * dt / 8.0, 1e-6 * g * dt) << vz;
  // The roll torque of the lost half of rotor 1 (front left, y = -l): +k l s_h / 2 missing,
  // i.e. tau1 = -k (-l) s_h / 2 * (-1) < 0: the vehicle rolls left (p < 0).
  EXPECT_LT(loop.state().omega_B.x(), 0.0);
  sc.faults.clear();
  ClosedLoop healthy(sc, sc.cases.at(0));
  healthy.step();
  EXPECT_LT(std::abs(healthy.state().v_W.z()), 1e-12);
}

// A total loss of rotor 1 at t = 1 s, the controller not told: a quadrotor cannot fly on three
// rotors (it flips), a hexarotor with spins PPNNPN (fault tolerant to this rotor; the
// alternating PNPNPN of scenarios/hexa.toml is not: Du, Quan & Cai, J. Guid. Control Dyn. 38,
// 2015) keeps flying in every case.
TEST(RotorFaults, TotalLossHexaFliesQuadFlips) {
  model::RotorFault f;
  f.rotor = 1;
  f.start_s = 1.0;
  f.effectiveness = 0.0;
  Scenario quad = io::paper_pillar_scenario({{"simulation.duration", "6"}});
  quad.faults = {f};
  for (const CaseSpec& cs : quad.cases)
    EXPECT_EQ(run_case(quad, cs, no_trace()).metrics.outcome, Outcome::Flipped) << cs.name;
  Scenario hx = hexa();
  hx.simulation.duration_s = 12.0;
  const int ppnnpn[6] = {1, 1, -1, -1, 1, -1};
  for (int i = 0; i < 6; ++i) hx.vehicle.rotors[static_cast<std::size_t>(i)].spin = ppnnpn[i];
  hx.faults = {f};
  hx.validate();
  for (const CaseSpec& cs : hx.cases) {
    const Outcome o = run_case(hx, cs, no_trace()).metrics.outcome;
    EXPECT_TRUE(o == Outcome::Timeout || o == Outcome::Arrived) << cs.name << " " << to_string(o);
  }
}

}  // namespace
}  // namespace awquad::sim
