// The controller interface of the closed loop: a caller's controller is what the loop steps
// (its command reaches the rotors, reset() and commit() are called), and the paper's
// controller borrowed by the loop flies exactly as the loop's own.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "awquad/actuation/allocator.hpp"
#include "awquad/control/awc_controller.hpp"
#include "awquad/control/cascaded.hpp"
#include "awquad/io/scenario_file.hpp"
#include "awquad/sim/closed_loop.hpp"
#include "awquad/sim/trace.hpp"

namespace awquad::sim {
namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// Holds the hover thrust with no torque; counts the calls the loop makes.
class HoverController final : public control::Controller {
 public:
  explicit HoverController(double weight_N) : weight_N_(weight_N) {}
  void reset(const model::RigidBodyState& x0) override {
    ++resets;
    p0_W = x0.p_W;
    last_t_s = -1.0;
  }
  void step(const control::ControlInput& in, control::ControlOutput& out) override {
    ++steps;
    EXPECT_GT(in.t_s, last_t_s);
    last_t_s = in.t_s;
    out = control::ControlOutput{};
    out.u_cmd << weight_N_, 0.0, 0.0, 0.0;
  }
  void commit(const actuation::ActuatorOutput& act) override {
    ++commits;
    last_u_app = act.u_app;
  }
  int resets = 0, steps = 0, commits = 0;
  double last_t_s = -1.0;
  Vec3 p0_W = Vec3::Zero();
  Vec4 last_u_app = Vec4::Zero();

 private:
  double weight_N_;
};

TEST(ControllerInterface, TheLoopStepsTheCallersController) {
  const Scenario sc = io::paper_scenario({{"simulation.duration", "1.0"}});
  const CaseSpec& cs = sc.cases.at(2);
  HoverController hover(sc.vehicle.mass_kg * sc.vehicle.gravity);
  ClosedLoop loop(sc, cs, hover);
  EXPECT_EQ(hover.resets, 1);
  EXPECT_EQ(&loop.controller(), &hover);
  loop.run();
  EXPECT_EQ(loop.outcome(), Outcome::Timeout);
  EXPECT_EQ(hover.steps, 1001);   // steps 0..1000
  EXPECT_EQ(hover.commits, 1001);
  EXPECT_EQ(hover.p0_W, sc.start_W);
  EXPECT_NEAR(hover.last_u_app[0], sc.vehicle.mass_kg * sc.vehicle.gravity, 1e-9);
  // Hover at the start point: the vehicle has not moved.
  EXPECT_LT((loop.state().p_W - sc.start_W).norm(), 1e-9);
  loop.reset();
  EXPECT_EQ(hover.resets, 2);
}

TEST(ControllerInterface, BorrowedPaperControllerFliesAsTheLoopsOwn) {
  const Scenario sc = io::paper_scenario({{"simulation.duration", "2.0"}});
  for (const CaseSpec& cs : sc.cases) {
    ClosedLoop own(sc, cs);
    control::AwcController awc(
        control::ControllerContext{sc.vehicle, own.mixer(), sc.simulation.control_dt(),
                                   cs.saturation, cs.awc, /*exact_awc_loop=*/true},
        sc.controller);
    ClosedLoop borrowed(sc, cs, awc);
    while (!own.done()) {
      const StepView& a = own.step();
      const StepView& b = borrowed.step();
      for (int i = 0; i < 4; ++i)
        ASSERT_TRUE(same_bits(a.actuators.u_app[i], b.actuators.u_app[i])) << cs.name << " " << a.k;
    }
    EXPECT_TRUE(borrowed.done());
    EXPECT_TRUE(same_bits(own.metrics().distance_m, borrowed.metrics().distance_m));
  }
}

/// Forwards to a paper controller, which writes a fresh record (control::step) that is then
/// copied into the loop's: the loop's own controller fills the loop's record in place.
class FreshRecord final : public control::Controller {
 public:
  explicit FreshRecord(control::AwcController& c) : c_(c) {}
  void reset(const model::RigidBodyState& x0) override { c_.reset(x0); }
  void step(const control::ControlInput& in, control::ControlOutput& out) override {
    out = control::step(c_, in);
  }
  void commit(const actuation::ActuatorOutput& act) override { c_.commit(act); }

 private:
  control::AwcController& c_;
};

bool same_output(const control::ControlOutput& a, const control::ControlOutput& b) {
  return std::memcmp(&a.u_cmd, &b.u_cmd, sizeof a.u_cmd) == 0 &&
         std::memcmp(a.signal.data(), b.signal.data(),
                     control::paper_signal::count * sizeof(double)) == 0;
}

// AwcController::step writes the loop's record in place (it holds the step before last on
// entry): every field of every step must equal a fresh record's, over saturated AWC steps
// (T_A feeds the next step's model thrust) and the one-sample-delay loop.
TEST(ControllerInterface, PaperControllerInPlaceEqualsFreshRecordBitForBit) {
  const Scenario sc = io::paper_scenario({{"simulation.duration", "6.0"}});
  for (const bool delay : {false, true}) {
    Scenario s = sc;
    if (delay) s.controller.awc_loop = control::AwcLoop::OneSampleDelay;
    for (const CaseSpec& cs : s.cases) {
      const auto make = [&](const ClosedLoop& l) {
        return control::AwcController(
            control::ControllerContext{s.vehicle, l.mixer(), s.simulation.control_dt(),
                                       cs.saturation, cs.awc, /*exact_awc_loop=*/true},
            s.controller);
      };
      ClosedLoop own(s, cs);  // the loop's own controller, in place
      control::AwcController awc = make(own);
      FreshRecord fresh(awc);
      ClosedLoop copied(s, cs, fresh);
      long saturated = 0;
      while (!own.done()) {
        const StepView& a = own.step();
        const StepView& b = copied.step();
        ASSERT_TRUE(same_output(a.control, b.control)) << cs.name << " step " << a.k;
        saturated += a.actuators.any_rotor_saturated ? 1 : 0;
      }
      EXPECT_TRUE(copied.done());
      if (cs.saturation) {
        EXPECT_GT(saturated, 100) << cs.name;  // the AWC terms were exercised
      }
    }
  }
}

TEST(ControllerInterface, NonClipAllocatorClosesTheAwcLoopWithTheDelay) {
  const model::VehicleParams vp;
  const actuation::Mixer mixer(vp);
  control::ControllerConfig cfg;  // awc_loop = exact
  const control::AwcController clip({vp, mixer, 1e-3, true, true, /*exact_awc_loop=*/true}, cfg);
  const control::AwcController px4({vp, mixer, 1e-3, true, true, /*exact_awc_loop=*/false}, cfg);
  EXPECT_EQ(clip.config().awc_loop, control::AwcLoop::Exact);
  EXPECT_EQ(px4.config().awc_loop, control::AwcLoop::OneSampleDelay);
}

// The paper controller's signals are the trace columns of the same names, with the same units:
// every column of the groups reference and awc but the deadzone.
TEST(ControllerSignals, ThePaperSignalsAreTheTraceColumnsOfTheirNames) {
  const auto paper = control::paper_signals();
  ASSERT_EQ(paper.size(), control::paper_signal::count);
  std::vector<std::string> from_trace;
  for (const TraceColumn& c : trace_columns()) {
    const std::string g = c.group, n = c.name;
    if ((g == "reference" || g == "awc") && n.rfind("Dz_", 0) != 0) from_trace.push_back(n);
    for (const control::SignalSpec& sg : paper)
      if (n == sg.name) {
        EXPECT_EQ(std::string(c.unit), sg.unit) << n;
      }
  }
  std::vector<std::string> traced;
  for (const control::SignalSpec& sg : paper)
    for (const TraceColumn& c : trace_columns())
      if (std::string(c.name) == sg.name) traced.emplace_back(sg.name);
  std::sort(traced.begin(), traced.end());
  std::sort(from_trace.begin(), from_trace.end());
  EXPECT_EQ(traced, from_trace);  // the same columns
  // The rest are the errors the Remark 1/2 checks read.
  EXPECT_EQ(paper.size() - traced.size(), 4u);
}

/// Holds the hover thrust; declares one paper signal (T_nom) and one of its own.
class Declaring final : public control::Controller {
 public:
  explicit Declaring(double weight_N) : weight_N_(weight_N) {}
  void reset(const model::RigidBodyState&) override { k_ = 0; }
  void step(const control::ControlInput&, control::ControlOutput& out) override {
    out.u_cmd << weight_N_, 0.0, 0.0, 0.0;
    out.signal[0] = static_cast<double>(k_++);  // my_count
    out.signal[1] = 0.5 * weight_N_;            // T_nom
  }
  std::span<const control::SignalSpec> signals() const override {
    static constexpr control::SignalSpec kSignals[] = {{"my_count", "1"}, {"T_nom", "N"}};
    return kSignals;
  }

 private:
  double weight_N_;
  long k_ = 0;
};

// A controller's declared signals reach the observers by name; those named as the paper's
// fill the trace columns of that name, the other paper columns stay zero.
TEST(ControllerSignals, DeclaredSignalsReachTheStepViewAndTheTraceByName) {
  const Scenario sc = io::paper_scenario({{"simulation.duration", "0.05"}});
  const double weight = sc.vehicle.mass_kg * sc.vehicle.gravity;
  Declaring ctl(weight);
  ClosedLoop loop(sc, sc.cases.at(2), ctl);
  TraceRow row{};
  long k = 0;
  while (!loop.done()) {
    const StepView& v = loop.step();
    ASSERT_EQ(v.signals.size(), 2u);
    EXPECT_STREQ(v.signals[0].name, "my_count");
    EXPECT_EQ(v.control.signal[0], static_cast<double>(k));
    EXPECT_EQ(v.paper_signal(control::paper_signal::T_nom), 0.5 * weight);
    EXPECT_EQ(v.paper_signal(control::paper_signal::T_beta), 0.0);
    fill_trace_row(row, v);
    EXPECT_EQ(row.T_nom, 0.5 * weight);
    EXPECT_EQ(row.T_A, 0.0);
    EXPECT_EQ(row.u_d, 0.0);
    ++k;
  }
  EXPECT_EQ(k, 51);
  // The paper controller: every paper signal in its own slot.
  ClosedLoop own(sc, sc.cases.at(2));
  const StepView& v = own.step();
  ASSERT_EQ(v.signals.size(), control::paper_signal::count);
  for (std::size_t i = 0; i < control::paper_signal::count; ++i)
    EXPECT_EQ(v.paper_slots->slot[i], static_cast<int>(i)) << v.signals[i].name;
}

// The cascaded controller declares its integrator states: the values its step used.
TEST(ControllerSignals, CascadedControllerDeclaresItsIntegrators) {
  Scenario sc =
      io::paper_scenario({{"simulation.duration", "2.0"}, {"controller.kind", "\"cascaded\""}});
  ClosedLoop loop(sc, sc.cases.at(1));
  const auto* c = dynamic_cast<const control::CascadedController*>(&loop.controller());
  ASSERT_NE(c, nullptr);
  const auto sig = c->signals();
  std::size_t vel_i = sig.size();
  for (std::size_t i = 0; i < sig.size(); ++i)
    if (std::string(sig[i].name) == "vel_i_x") vel_i = i;
  ASSERT_LT(vel_i, sig.size());
  EXPECT_STREQ(sig[vel_i].unit, "m/s^2");
  double moved = 0.0;
  while (!loop.done()) {
    const Vec3 before = c->state().vel_i_W;  // the integrator the next step uses
    const StepView& v = loop.step();
    if (v.fault) break;  // a fault row runs no controller (its record is zero)
    EXPECT_EQ(control::signal_vec3(v.control, vel_i), before) << v.k;
    moved = std::max(moved, before.cwiseAbs().maxCoeff());
  }
  EXPECT_GT(moved, 0.0);  // the integrator did integrate
}

// The case decides which AWC loop closes: exact with the rotor-by-rotor clip (or without
// saturation, whatever the allocation names), else the one-sample delay; and the controller
// a loop builds for the case closes the loop so.
TEST(ControllerInterface, TheCaseDecidesTheExactAwcLoop) {
  const Scenario sc = io::paper_scenario({{"simulation.duration", "0.01"}});
  for (const std::string& name : actuation::allocator_registry().names()) {
    for (const bool saturation : {false, true}) {
      CaseSpec cs = sc.cases.at(2);
      cs.allocation = name;
      cs.saturation = saturation;
      const bool exact = !saturation || name == "clip";
      EXPECT_EQ(exact_awc_loop_applies(cs, 4), exact) << name << " saturation " << saturation;
      ClosedLoop loop(sc, cs);
      const auto* awc = dynamic_cast<const control::AwcController*>(&loop.controller());
      ASSERT_NE(awc, nullptr);
      EXPECT_EQ(awc->config().awc_loop,
                exact ? control::AwcLoop::Exact : control::AwcLoop::OneSampleDelay)
          << name << " saturation " << saturation;
    }
  }
}

}  // namespace
}  // namespace awquad::sim

namespace awquad::sim {
namespace {

/// Hovers, then from step 5 on commands a roll torque that is not finite.
class BadTorqueController final : public control::Controller {
 public:
  BadTorqueController(double weight_N, double bad) : weight_N_(weight_N), bad_(bad) {}
  void reset(const model::RigidBodyState&) override { k_ = 0; }
  void step(const control::ControlInput&, control::ControlOutput& out) override {
    out = control::ControlOutput{};
    out.u_cmd << weight_N_, (k_++ >= 5 ? bad_ : 0.0), 0.0, 0.0;
  }

 private:
  double weight_N_, bad_;
  int k_ = 0;
};

TEST(ControllerInterface, ANonFiniteStateEndsTheRunAsDiverged) {
  // The torque of step 5 makes the state after it non-finite (omega, then q): step 6 sees it.
  // NaN speeds and rates compare false with the bounds, so only the finiteness check catches it.
  const Scenario sc = io::paper_scenario({{"simulation.duration", "1.0"}});
  for (const double bad : {std::nan(""), double(INFINITY), -double(INFINITY)}) {
    BadTorqueController ctrl(sc.vehicle.mass_kg * sc.vehicle.gravity, bad);
    ClosedLoop loop(sc, sc.cases.at(0), ctrl);
    loop.run();
    EXPECT_EQ(loop.outcome(), Outcome::Diverged) << bad;
    EXPECT_EQ(loop.steps_taken(), 7) << bad;
    EXPECT_EQ(loop.metrics().outcome, Outcome::Diverged) << bad;
  }
}

}  // namespace
}  // namespace awquad::sim
