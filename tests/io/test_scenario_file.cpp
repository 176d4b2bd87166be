#include <gtest/gtest.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "awquad/actuation/allocator.hpp"
#include "awquad/io/outputs.hpp"
#include "awquad/io/scenario_file.hpp"
#include "awquad/math/error.hpp"
#include "awquad/world/course.hpp"

namespace awquad::io {
namespace {

std::string error_of(const std::string& toml) {
  try {
    read_scenario(toml, "test.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ScenarioFile, EmbeddedPaperScenarioEqualsTheShippedFile) {
  std::ifstream in(std::string(AWQUAD_SOURCE_DIR) + "/scenarios/paper.toml");
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), std::string(paper_scenario_toml()));
}

TEST(ScenarioFile, EveryShippedScenarioLoads) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(AWQUAD_SOURCE_DIR) +
                                                           "/scenarios")) {
    if (e.path().extension() != ".toml") continue;
    SCOPED_TRACE(e.path().string());
    EXPECT_NO_THROW(load_scenario(e.path().string()));
    ++n;
  }
  EXPECT_GE(n, 2);
}

TEST(ScenarioFile, BaselinesIsThePaperPillarScenarioWithNineCases) {
  // scenarios/baselines.toml (docs/baselines.md) must differ from the paper scenario with the
  // single-pillar layout (scenarios/paper_pillar.toml) only in its name and cases: no
  // saturation, then every allocator without and with the AWC.
  sim::Scenario b = load_scenario(std::string(AWQUAD_SOURCE_DIR) + "/scenarios/baselines.toml");
  ASSERT_EQ(b.cases.size(), 9u);
  EXPECT_FALSE(b.cases[0].saturation);
  int with_awc = 0;
  std::set<std::string> allocators;
  for (std::size_t i = 1; i < b.cases.size(); ++i) {
    EXPECT_TRUE(b.cases[i].saturation) << b.cases[i].name;
    with_awc += b.cases[i].awc ? 1 : 0;
    allocators.insert(b.cases[i].allocation);
  }
  EXPECT_EQ(with_awc, 4);
  EXPECT_EQ(allocators, (std::set<std::string>{"clip", "px4", "px4_airmode", "uniform"}));
  const sim::Scenario p = load_scenario(std::string(AWQUAD_SOURCE_DIR) + "/scenarios/paper_pillar.toml");
  b.name = p.name;
  b.description = p.description;
  b.cases = p.cases;
  EXPECT_EQ(write_scenario(b), write_scenario(p));
}

TEST(ScenarioFile, PaperValues) {
  const sim::Scenario sc = paper_scenario();
  EXPECT_DOUBLE_EQ(sc.vehicle.mass_kg, 1.01);
  EXPECT_DOUBLE_EQ(sc.controller.gains.K_omega.x(), 0.9605);
  EXPECT_DOUBLE_EQ(sc.controller.gains.K_w, 0.9019);
  EXPECT_NEAR(sc.wind.magnitude_N, 0.6762 * 7.5e-6 * 628.0 * 628.0, 1e-6);
  ASSERT_EQ(sc.cases.size(), 3u);
  EXPECT_FALSE(sc.cases[0].saturation);
  EXPECT_TRUE(sc.cases[2].awc);
  EXPECT_EQ(sc.start_W, Vec3(0, 1.5, 3));
}

TEST(ScenarioFile, WriteThenReadIsIdentity) {
  const sim::Scenario a = paper_scenario();
  const std::string text = write_scenario(a);
  const sim::Scenario b = read_scenario(text, "resolved.toml");
  EXPECT_EQ(write_scenario(b), text);
  EXPECT_EQ(b.vehicle.thrust_coeff, a.vehicle.thrust_coeff);
  EXPECT_EQ(b.obstacles.size(), a.obstacles.size());
}

TEST(ScenarioFile, ACourseAddsItsLayoutAndTheResolvedFileGeneratesItAgain) {
  const std::string text =
      "[course]\nenabled = true\nfamily = \"forest\"\nseed = 9\nlayout = 4\n"
      "[[obstacles]]\ntype = \"sphere\"\ncenter = [10.0, 10.0, 2.0]\nradius = 0.5\n";
  const sim::Scenario a = read_scenario(text, "course.toml");
  world::CourseConfig cfg;  // the defaults, as the file does not set them
  const world::CourseLayout L = world::generate_course(cfg, a.start_W, a.goal_W, 9, 4);
  ASSERT_FALSE(L.obstacles.empty());
  ASSERT_EQ(a.obstacles.size(), 1 + L.obstacles.size());  // the file's sphere, then the layout
  EXPECT_EQ(a.course_obstacle_count, L.obstacles.size());
  for (std::size_t i = 0; i < L.obstacles.size(); ++i)
    EXPECT_EQ(world::describe(a.obstacles[1 + i]), world::describe(L.obstacles[i]));
  // The resolved file keeps the [course] table and only the file's own obstacle...
  const std::string resolved = write_scenario(a);
  EXPECT_NE(resolved.find("[course]"), std::string::npos);
  const sim::Scenario b = read_scenario(resolved, "resolved.toml");
  // ...and reads back to the same world.
  ASSERT_EQ(b.obstacles.size(), a.obstacles.size());
  for (std::size_t i = 0; i < a.obstacles.size(); ++i)
    EXPECT_EQ(world::describe(b.obstacles[i]), world::describe(a.obstacles[i]));
  EXPECT_EQ(write_scenario(b), resolved);
  // Another layout is another world.
  const sim::Scenario c = read_scenario(text, "course.toml", {parse_override("course.layout=5")});
  EXPECT_NE(world::describe(c.obstacles[1]), world::describe(a.obstacles[1]));
}

TEST(ScenarioFile, WithoutACourseTheResolvedFileHasNoCourseTable) {
  EXPECT_EQ(write_scenario(paper_scenario()).find("course"), std::string::npos);
}

TEST(ScenarioFile, CourseErrorsAreLocated) {
  std::string e = error_of("[course]\nenabled = true\n\ngap = -1.0\n");
  EXPECT_NE(e.find("test.toml:4:7"), std::string::npos) << e;
  EXPECT_NE(e.find("course.gap = -1"), std::string::npos) << e;
  e = error_of("[course]\nenabled = true\nfamily = \"forrest\"\n");
  EXPECT_NE(e.find("test.toml:3:10"), std::string::npos) << e;
  EXPECT_NE(e.find("forest"), std::string::npos) << e;
  // A wall needs room for the free radius on both sides of it.
  e = error_of("[course]\nenabled = true\nfamily = \"wall_gap\"\nfree_radius = 3.0\n");
  EXPECT_NE(e.find("test.toml:3:10"), std::string::npos) << e;
  EXPECT_NE(e.find("too close"), std::string::npos) << e;
}

TEST(ScenarioFile, UnknownKeySuggestsNearest) {
  const std::string e = error_of("[vehicle]\nmas = 1.0\n");
  EXPECT_NE(e.find("test.toml:2:1"), std::string::npos) << e;
  EXPECT_NE(e.find("vehicle.mas"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean \"mass\""), std::string::npos) << e;
}

TEST(ScenarioFile, WrongTypeNamesLineKeyAndTypes) {
  const std::string e = error_of("[vehicle]\nmass = \"heavy\"\n");
  EXPECT_NE(e.find("test.toml:2:8"), std::string::npos) << e;
  EXPECT_NE(e.find("vehicle.mass: expected a number, found a string"), std::string::npos) << e;
}

TEST(ScenarioFile, OutOfRangeValueIsLocated) {
  const std::string e = error_of("[simulation]\n\ndt = -1.0\n");
  EXPECT_NE(e.find("test.toml:3:6"), std::string::npos) << e;
  EXPECT_NE(e.find("simulation.dt = -1"), std::string::npos) << e;
}

TEST(ScenarioFile, ControlRateMustBeAMultipleOfTheStep) {
  const std::string e = error_of("[simulation]\ndt = 0.001\ncontrol_rate_hz = 300.0\n");
  EXPECT_NE(e.find("whole multiple"), std::string::npos) << e;
}

TEST(ScenarioFile, BadEnumListsChoices) {
  const std::string e = error_of("[controller]\nderivatives = \"numeric\"\n");
  EXPECT_NE(e.find("\"analytic\", \"command_filter\""), std::string::npos) << e;
}

TEST(ScenarioFile, StartInsideObstacleIsRejected) {
  const std::string e = error_of(
      "[[obstacles]]\ntype = \"sphere\"\ncenter = [0, 1.5, 3]\nradius = 0.5\n");
  EXPECT_NE(e.find("mission.start"), std::string::npos) << e;
}

TEST(ScenarioFile, InvalidTomlGivesLineAndColumn) {
  const std::string e = error_of("[vehicle\nmass = 1\n");
  EXPECT_NE(e.find("test.toml:1:"), std::string::npos) << e;
  EXPECT_NE(e.find("invalid TOML"), std::string::npos) << e;
}

TEST(ScenarioFile, OverridesApplyBeforeValidation) {
  const sim::Scenario sc = paper_scenario({parse_override("wind.magnitude=2.5"),
                                           parse_override("controller.derivatives=command_filter"),
                                           parse_override("mission.goal=[4, 0, 1]")});
  EXPECT_DOUBLE_EQ(sc.wind.magnitude_N, 2.5);
  EXPECT_EQ(sc.controller.derivatives, control::AttitudeDerivatives::CommandFilter);
  EXPECT_DOUBLE_EQ(sc.goal_W.z(), 1.0);
  EXPECT_THROW(parse_override("novalue"), InputError);
}

TEST(ScenarioFile, VehicleRotorsAreReadWrittenAndLocated) {
  const std::string rotors =
      "[[vehicle.rotors]]\nposition_B = [0.2, 0, 0]\nspin = 1\n"
      "[[vehicle.rotors]]\nposition_B = [0, 0.2, 0]\nspin = -1\n"
      "[[vehicle.rotors]]\nposition_B = [-0.2, 0, 0]\nspin = 1\n"
      "[[vehicle.rotors]]\nposition_B = [0, -0.2, 0]\nspin = -1\n";
  const sim::Scenario sc = read_scenario(rotors, "test.toml");
  ASSERT_EQ(sc.vehicle.rotors.size(), 4u);
  EXPECT_EQ(sc.vehicle.rotors[1].position_B, Vec3(0, 0.2, 0));
  EXPECT_EQ(sc.vehicle.rotors[3].spin, -1);
  const sim::Scenario back = read_scenario(write_scenario(sc), "resolved.toml");
  ASSERT_EQ(back.vehicle.rotors.size(), 4u);
  EXPECT_EQ(back.vehicle.rotors[2].position_B, sc.vehicle.rotors[2].position_B);
  EXPECT_EQ(back.vehicle.rotors[2].spin, 1);
  // The default (the X frame) writes no rotors, so resolved scenarios stay as they were.
  EXPECT_EQ(write_scenario(paper_scenario()).find("rotors"), std::string::npos);

  std::string e = error_of("[vehicle]\nmass = 1.0\n[[vehicle.rotors]]\nposition_B = [0.2, 0, 0]\nspin = 2\n");
  EXPECT_NE(e.find("test.toml:5:8: vehicle.rotors[0].spin = 2: expected 1"), std::string::npos) << e;
  e = error_of("[[vehicle.rotors]]\nspin = 1\n");
  EXPECT_NE(e.find("vehicle.rotors[0].position_B: expected this key in every [[vehicle.rotors]] table"),
            std::string::npos) << e;
  e = error_of("[[vehicle.rotors]]\nposition_B = [0.2, 0, 0]\nspin = 1\nspinn = 1\n");
  EXPECT_NE(e.find("unknown key \"vehicle.rotors[0].spinn\"; did you mean \"spin\"?"), std::string::npos) << e;
  e = error_of(rotors.substr(0, rotors.rfind("[[")));
  EXPECT_NE(e.find("test.toml:1:1: vehicle.rotors: 3 rotor(s) given: expected 4 to 8"), std::string::npos) << e;
  std::string same_spin = rotors;
  for (auto p = same_spin.find("spin = -1"); p != std::string::npos; p = same_spin.find("spin = -1"))
    same_spin.replace(p, 9, "spin = 1");
  e = error_of(same_spin);
  EXPECT_NE(e.find("test.toml:1:1: vehicle.rotors: the mixer M of eq. (55) is singular"), std::string::npos) << e;
}

TEST(Outputs, TraceCsvRoundTripsBitExactly) {
  sim::Trace t(3);
  for (std::size_t i = 0; i < t.size(); ++i) {
    t[i] = sim::TraceRow{};
    t[i].t = 0.1 * static_cast<double>(i);
    t[i].x = 1.0 / 3.0 + static_cast<double>(i);
    t[i].w1 = 574.7012345678901;
    t[i].clearance = -1e-300;
  }
  const sim::Trace back = parse_trace_csv(trace_csv(t));
  ASSERT_EQ(back.size(), t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_EQ(back[i].x, t[i].x);
    EXPECT_EQ(back[i].w1, t[i].w1);
    EXPECT_EQ(back[i].clearance, t[i].clearance);
  }
  // Required columns, in order, at the start of the header.
  const std::string header = trace_csv({}).substr(0, 40);
  EXPECT_EQ(header.rfind("t,x,y,z,vx,vy,vz,phi,theta,psi,p,q,r,", 0), 0u);
}

TEST(Outputs, ThinningKeepsEveryNthAndTheLast) {
  sim::Trace t(10, sim::TraceRow{});
  for (std::size_t i = 0; i < t.size(); ++i) t[i].t = static_cast<double>(i);
  const sim::Trace back = parse_trace_csv(trace_csv(t, 4));
  ASSERT_EQ(back.size(), 4u);  // rows 0, 4, 8, 9
  EXPECT_EQ(back[3].t, 9.0);
}

TEST(Outputs, AtomicWriteFailsCleanly) {
  EXPECT_THROW(write_file_atomic("/nonexistent-dir/x.csv", "a"), OutputError);
  // A path whose directory is a file: fails, and nothing is left beside it.
  const std::string base = ::testing::TempDir() + "awquad_atomic_file";
  write_file_atomic(base, "x");
  EXPECT_THROW(write_file_atomic(base + "/y.csv", "a"), OutputError);
  std::remove(base.c_str());
}

TEST(Outputs, FullDiskIsReported) {
  std::FILE* f = std::fopen("/dev/full", "wb");
  ASSERT_NE(f, nullptr);
  const std::string big(1 << 20, 'x');  // larger than the stdio buffer
  EXPECT_EQ(detail::write_and_close(f, big), ENOSPC);
}

TEST(Outputs, SuccessfulWriteLeavesNoTemporary) {
  const std::string dir = ::testing::TempDir() + "awquad_atomic_dir";
  make_directories(dir);
  write_file_atomic(dir + "/a.txt", "hello");
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    ++n;
    EXPECT_EQ(e.path().filename(), "a.txt");
  }
  EXPECT_EQ(n, 1);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace awquad::io
