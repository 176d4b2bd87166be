// Pluggable parts named by a scenario: [controller] kind / [controller.params] and
// [guidance] kind / [guidance.params], checked against the registries' schemas with
// file:line:col and did-you-mean; the resolved scenario round-trips the choice; the paper's
// resolved scenario does not change.
#include <gtest/gtest.h>

#include <atomic>

#include "awquad/actuation/allocator.hpp"
#include "awquad/control/controller_registry.hpp"
#include "awquad/guidance/guidance.hpp"
#include "awquad/io/outputs.hpp"
#include "awquad/io/scenario_file.hpp"
#include "awquad/math/error.hpp"
#include "awquad/sim/closed_loop.hpp"

namespace awquad {
namespace {

/// Holds thrust = gain x weight, no torque.
class ThrustOnly final : public control::Controller {
 public:
  ThrustOnly(const control::ControllerContext& ctx, const PartParams& p)
      : T_(p.get("gain") * ctx.vehicle.mass_kg * ctx.vehicle.gravity) {}
  void reset(const model::RigidBodyState&) override {}
  void step(const control::ControlInput&, control::ControlOutput& out) override {
    out = control::ControlOutput{};
    out.u_cmd << T_, 0.0, 0.0, 0.0;
  }

 private:
  double T_;
};

/// Commands a constant velocity (param "speed" along +x).
class Constant final : public guidance::Guidance {
 public:
  explicit Constant(double speed) : speed_(speed) {}
  void command(const guidance::GuidanceInput&, guidance::GuidanceCommand& out) override {
    out = guidance::GuidanceCommand{};
    out.vel_c_W = Vec3(speed_, 0.0, 0.0);
  }

 private:
  double speed_;
};

void register_test_parts() {
  static const bool once = [] {
    control::register_controller(
        "test_thrust_only", "holds a fixed thrust", {{"gain", 1.0, 0.0, 10.0, "1", "of the weight"}},
        [](const control::ControllerContext& ctx, const control::ControllerSettings& s)
            -> std::unique_ptr<control::Controller> { return std::make_unique<ThrustOnly>(ctx, s.params); });
    guidance::register_guidance(
        "test_constant", "a constant velocity", {{"speed", 0.5, 0.0, 5.0, "m/s", "along +x"}},
        [](const guidance::GuidanceSettings& s) -> std::unique_ptr<guidance::Guidance> {
          return std::make_unique<Constant>(s.params.get("speed"));
        });
    return true;
  }();
  (void)once;
}

std::string error_of(const std::string& toml) {
  try {
    (void)io::read_scenario(toml, "s.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Parts, DefaultsAreThePapersAndAreNotWritten) {
  const sim::Scenario sc = io::paper_scenario();
  EXPECT_EQ(sc.controller_choice.kind, "awc");
  EXPECT_EQ(sc.guidance_choice.kind, "potential_field");
  const std::string out = io::write_scenario(sc);
  EXPECT_EQ(out.find("kind = \"awc\""), std::string::npos) << out;
  EXPECT_EQ(out.find("params"), std::string::npos) << out;
}

TEST(Parts, UnknownKindNamesLineAndNearestName) {
  const std::string msg = error_of("[controller]\nkind = \"awx\"\n");
  EXPECT_NE(msg.find("s.toml:2:8: controller.kind = \"awx\""), std::string::npos) << msg;
  EXPECT_NE(msg.find("did you mean \"awc\""), std::string::npos) << msg;
  const std::string g = error_of("[guidance]\nkind = \"potential\"\n");
  EXPECT_NE(g.find("s.toml:2:8: guidance.kind"), std::string::npos) << g;
  EXPECT_NE(g.find("potential_field"), std::string::npos) << g;
}

TEST(Parts, ParamsAreCheckedAgainstTheSchema) {
  register_test_parts();
  const std::string range =
      error_of("[controller]\nkind = \"test_thrust_only\"\n[controller.params]\ngain = 20\n");
  EXPECT_NE(range.find("s.toml:4:8: controller.params.gain = 20: expected a value in [0, 10]"),
            std::string::npos)
      << range;
  const std::string unknown =
      error_of("[controller]\nkind = \"test_thrust_only\"\n[controller.params]\ngian = 2\n");
  EXPECT_NE(unknown.find("s.toml:4:8: controller.params.gian: unknown parameter"), std::string::npos)
      << unknown;
  EXPECT_NE(unknown.find("did you mean \"gain\""), std::string::npos) << unknown;
  const std::string type =
      error_of("[controller]\nkind = \"test_thrust_only\"\n[controller.params]\ngain = \"x\"\n");
  EXPECT_NE(type.find("controller.params.gain: expected a number"), std::string::npos) << type;
  // The paper's controller has no params.
  const std::string awc = error_of("[controller.params]\nK = 1\n");
  EXPECT_NE(awc.find("controller.params.K: unknown parameter of \"awc\""), std::string::npos) << awc;
}

TEST(Parts, TheResolvedScenarioRoundTripsTheChoice) {
  register_test_parts();
  const sim::Scenario sc = io::read_scenario(
      "[controller]\nkind = \"test_thrust_only\"\n[guidance]\nkind = \"test_constant\"\n"
      "[guidance.params]\nspeed = 1.5\n",
      "s.toml", {{"controller.params.gain", "1.25"}});
  const std::string text = io::write_scenario(sc);
  EXPECT_NE(text.find("gain = 1.25"), std::string::npos) << text;
  EXPECT_NE(text.find("speed = 1.5"), std::string::npos) << text;
  const sim::Scenario back = io::read_scenario(text, "resolved");
  EXPECT_EQ(back.controller_choice.kind, "test_thrust_only");
  EXPECT_EQ(back.controller_choice.params.at("gain"), 1.25);
  EXPECT_EQ(back.guidance_choice.kind, "test_constant");
  EXPECT_EQ(back.guidance_choice.params.at("speed"), 1.5);
  EXPECT_EQ(io::write_scenario(back), text);
  // A default parameter is written too.
  const sim::Scenario d = io::read_scenario("[controller]\nkind = \"test_thrust_only\"\n", "s.toml");
  EXPECT_NE(io::write_scenario(d).find("gain = 1.0"), std::string::npos);
}

TEST(Parts, TheSettingsLineDescribesTheControllerThatFlies) {
  register_test_parts();
  const sim::Scenario other = io::read_scenario(
      "[controller]\nkind = \"test_thrust_only\"\n[controller.params]\ngain = 1.25\n", "s.toml");
  const std::string line = io::settings_line(other);
  EXPECT_NE(line.find("controller test_thrust_only (gain=1.25)"), std::string::npos) << line;
  EXPECT_EQ(line.find("K_omega"), std::string::npos) << "the paper's gains beside another controller: " << line;
  const std::string paper = io::settings_line(io::paper_scenario());
  EXPECT_NE(paper.find("K_omega"), std::string::npos) << paper;
}

// A user's allocator: clips like the paper's and counts its calls.
std::atomic<long> g_counting_calls{0};
class CountingClip final : public actuation::Allocator {
 public:
  explicit CountingClip(const actuation::Mixer& m) : mixer_(m) {}
  void apply(const Vec4& u_cmd, actuation::ActuatorOutput& out) const override {
    ++g_counting_calls;
    mixer_.apply_into(u_cmd, true, out);
  }

 private:
  actuation::Mixer mixer_;
};

TEST(Parts, ACaseNamesARegisteredAllocator) {
  static const bool once = [] {
    actuation::register_allocator("test_counting_clip", "clip, counted",
                                  [](const actuation::AllocatorContext& ctx) -> std::unique_ptr<actuation::Allocator> {
                                    return std::make_unique<CountingClip>(ctx.mixer);
                                  });
    return true;
  }();
  (void)once;
  const std::string toml =
      "[simulation]\nduration = 0.5\n[[cases]]\nname = \"a\"\nsaturation = true\nawc = true\n"
      "allocation = \"test_counting_clip\"\n[[cases]]\nname = \"b\"\nsaturation = true\nawc = true\n";
  const sim::Scenario sc = io::read_scenario(toml, "s.toml");
  EXPECT_EQ(sc.cases[0].allocation, "test_counting_clip");
  EXPECT_EQ(sc.cases[1].allocation, "clip");
  EXPECT_NE(io::write_scenario(sc).find("allocation = 'test_counting_clip'"), std::string::npos);
  g_counting_calls = 0;
  const sim::RunResult a = sim::run_case(sc, sc.cases[0]);
  EXPECT_EQ(g_counting_calls.load(), sc.simulation.control_steps() + 1);  // t = 0 to the end, inclusive
  // Same arithmetic as clip, but the case cannot know it: the AWC loop is closed the general
  // way (sim::exact_awc_loop_applies is false), so the trace need not equal clip's bit for bit.
  EXPECT_EQ(a.metrics.outcome, sim::run_case(sc, sc.cases[1]).metrics.outcome);
  // An unknown name: located, with the registered names and the nearest one.
  const std::string e = error_of(
      "[[cases]]\nname = \"a\"\nallocation = \"test_countin_clip\"\n");
  EXPECT_NE(e.find("s.toml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("cases[0].allocation = \"test_countin_clip\""), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean \"test_counting_clip\""), std::string::npos) << e;
}

TEST(Parts, TheLoopFliesTheNamedParts) {
  register_test_parts();
  const sim::Scenario sc = io::read_scenario(
      "[controller]\nkind = \"test_thrust_only\"\n[controller.params]\ngain = 1.0\n"
      "[simulation]\nduration = 0.5\n[[cases]]\nname = \"c\"\nsaturation = true\nawc = false\n",
      "s.toml");
  sim::ClosedLoop loop(sc, sc.cases.at(0));
  loop.run();
  // Weight-balancing thrust and no torque: the vehicle stays where it started.
  EXPECT_LT((loop.state().p_W - sc.start_W).norm(), 1e-9);
  EXPECT_EQ(loop.last_step().control.u_cmd[0], sc.vehicle.mass_kg * sc.vehicle.gravity);
}

TEST(Parts, RegistryNamesAreSafeAndUnique) {
  register_test_parts();
  auto make = [](const control::ControllerContext& ctx, const control::ControllerSettings& s)
      -> std::unique_ptr<control::Controller> { return std::make_unique<ThrustOnly>(ctx, s.params); };
  EXPECT_THROW(control::register_controller("../evil", "", {}, make), InputError);
  EXPECT_THROW(control::register_controller("test_thrust_only", "", {}, make), InputError);
  EXPECT_THROW(control::register_controller("bad_default", "", {{"k", 5.0, 0.0, 1.0, "1", ""}}, make),
               InputError);
  const auto names = control::controller_registry().names();
  EXPECT_EQ(names.front(), "awc");
}

}  // namespace
}  // namespace awquad
