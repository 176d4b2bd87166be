// Input robustness: file inputs that are not regular files or are too large, one
// key syntax for --set, the source of a --set value, geometry bounds, the obstacle a start point
// is inside, echoed user text (the memory estimate of a run: tests/run).
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <fstream>
#include <string>

#include "awquad/io/input_file.hpp"
#include "awquad/io/scenario_file.hpp"
#include "awquad/sim/trace.hpp"
#include "awquad/math/error.hpp"
#include "awquad/math/user_text.hpp"
#include "support/errors.hpp"
#include "support/files.hpp"

namespace awquad::io {
namespace {

namespace fs = std::filesystem;

std::string error_of(const std::function<void()>& f) { return test::input_error_of(f, "(no InputError)"); }

std::string paper_error(const std::vector<std::string>& sets) {
  std::vector<Override> ov;
  for (const auto& s : sets) ov.push_back(parse_override(s));
  return error_of([&] { paper_scenario(ov); });
}

TEST(InputFile, RefusesWhatIsNotARegularFile) {
  EXPECT_NE(error_of([] { read_input_file("/tmp", "scenario file"); }).find("/tmp: cannot read the scenario file: it is a directory"),
            std::string::npos);
  EXPECT_NE(error_of([] { read_input_file("/dev/zero", "scenario file"); }).find("not a regular file"),
            std::string::npos);
  EXPECT_NE(error_of([] { read_input_file("/proc/self/mem", "scenario file"); }).find("/proc/self/mem: cannot read"),
            std::string::npos);
  const fs::path fifo = test::fresh_temp_path("input", "fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_NE(error_of([&] { read_input_file(fifo.string(), "study file"); }).find("not a regular file"),
            std::string::npos);  // and does not wait for a writer
  fs::remove(fifo);
  EXPECT_NE(error_of([] { read_input_file("/nonexistent/x.toml", "scenario file"); }).find("No such file"),
            std::string::npos);
}

TEST(InputFile, RefusesAFileOverTheLimitFromItsSize) {
  // A sparse file of 65 MiB: refused from its size, so the test reads nothing.
  const fs::path big = test::fresh_temp_path("input", "big.toml");
  std::ofstream(big).put('#');
  fs::resize_file(big, (std::uintmax_t{65} << 20));
  const std::string e = error_of([&] { load_scenario(big.string()); });
  EXPECT_NE(e.find("more than the limit of 64 MiB"), std::string::npos) << e;
  fs::resize_file(big, 100);
  EXPECT_NE(error_of([&] { read_input_file(big.string(), "x", 99); }).find("limit of 99 bytes"),
            std::string::npos);
  fs::remove(big);
}

TEST(SetKeys, IndexAndBroadcastAsSweepParam) {
  // obstacles[0].radius replaces one element of the resolved value and keeps the others.
  const sim::Scenario base = paper_scenario();
  const sim::Scenario sc = paper_scenario({parse_override("obstacles[0].radius=0.5")});
  ASSERT_EQ(sc.obstacles.size(), base.obstacles.size());
  EXPECT_EQ(std::get<world::Cylinder>(sc.obstacles[0]).radius_m, 0.5);
  EXPECT_EQ(std::get<world::Cylinder>(sc.obstacles[0]).center_W,
            std::get<world::Cylinder>(base.obstacles[0]).center_W);
  const sim::Scenario k = paper_scenario({parse_override("gains.K_a[1]=3"), parse_override("gains.K_Phi=2")});
  EXPECT_EQ(k.controller.gains.K_a, Vec3(1, 3, 1));
  EXPECT_EQ(k.controller.gains.K_Phi, Vec3(2, 2, 2));
  // Later overrides see the earlier ones.
  const sim::Scenario two = paper_scenario({parse_override("obstacles[0].radius=0.5"),
                                            parse_override("obstacles[0].height=3")});
  EXPECT_EQ(std::get<world::Cylinder>(two.obstacles[0]).radius_m, 0.5);
  EXPECT_EQ(std::get<world::Cylinder>(two.obstacles[0]).height_m, 3.0);
  EXPECT_NE(paper_error({"obstacles[9].radius=1"}).find("index 9 is out of range"), std::string::npos);
  EXPECT_NE(paper_error({"wind.magnitude[0]=1"}).find("\"wind.magnitude\" is not an array"), std::string::npos);
  EXPECT_NE(paper_error({"obstacles[0].radius]=1"}).find("expected a dotted path"), std::string::npos);
}

TEST(SetKeys, BareWordsAreStringsOtherNonTomlIsAnError) {
  EXPECT_EQ(paper_scenario({parse_override("scenario.name=my-run_2")}).name, "my-run_2");
  const std::string e = paper_error({"scenario.name=my run"});
  EXPECT_NE(e.find("--set scenario.name=my run: the value is not valid TOML"), std::string::npos) << e;
  EXPECT_NE(e.find("quote"), std::string::npos) << e;
}

TEST(SetKeys, ErrorsNameTheOverrideAsTheSource) {
  std::string e = paper_error({"vehicle.mass=-1"});
  EXPECT_EQ(e.rfind("--set vehicle.mass=-1: vehicle.mass = -1: expected a value in", 0), 0u) << e;
  e = paper_error({"vehicle.mass=heavy"});
  EXPECT_EQ(e.rfind("--set vehicle.mass=heavy: vehicle.mass: expected a number", 0), 0u) << e;
  e = paper_error({"vehicle.mas=1"});
  EXPECT_EQ(e.rfind("--set vehicle.mas=1: unknown key \"vehicle.mas\"", 0), 0u) << e;
  // Not the file's: an error in a key the file sets still names the file and line.
  e = error_of([] { read_scenario("[vehicle]\nmass = -1\n", "s.toml", {parse_override("wind.magnitude=1")}); });
  EXPECT_EQ(e.rfind("s.toml:2:8: vehicle.mass", 0), 0u) << e;
}

TEST(Validation, StartInsideAnObstacleNamesItAndALine) {
  // The start is in the file: its line; the message names the obstacle's index and type.
  std::string e = error_of([] {
    read_scenario("[mission]\nstart = [0, 1.5, 3]\n[[obstacles]]\ntype = \"sphere\"\ncenter = [5, 5, 5]\n"
                  "radius = 1\n[[obstacles]]\ntype = \"sphere\"\ncenter = [0, 1.5, 3]\nradius = 0.5\n",
                  "s.toml");
  });
  EXPECT_EQ(e.rfind("s.toml:2:9: mission.start = (0, 1.5, 3): inside obstacles[1] (sphere at", 0), 0u) << e;
  // The start is the default: the obstacle's line.
  e = error_of([] {
    read_scenario("[[obstacles]]\ntype = \"box\"\ncenter = [0, 1.5, 3]\nsize = [1, 1, 1]\n", "s.toml");
  });
  EXPECT_EQ(e.rfind("s.toml:1:1: mission.start", 0), 0u) << e;
  EXPECT_NE(e.find("inside obstacles[0] (box at (0, 1.5, 3)"), std::string::npos) << e;
}

TEST(Validation, GeometryBeyondTheBoundsIsRejected) {
  std::string e = error_of([] {
    read_scenario("[[obstacles]]\ntype = \"sphere\"\ncenter = [1e300, 0, 0]\nradius = 1e300\n", "s.toml");
  });
  EXPECT_NE(e.find("s.toml:3:11: obstacles[0].center[0] = 1e+300: expected a value in [-1000000, 1000000]"),
            std::string::npos) << e;
  e = error_of([] {
    read_scenario("[[obstacles]]\ntype = \"sphere\"\ncenter = [100, 0, 0]\nradius = 2e6\n", "s.toml");
  });
  EXPECT_NE(e.find("obstacles[0].radius = 2000000: expected a value in [0, 1000000]"), std::string::npos) << e;
  EXPECT_NE(paper_error({"mission.goal=[1e7, 0, 1]"}).find("mission.goal[0] = 10000000"), std::string::npos);
  EXPECT_NE(paper_error({"simulation.max_distance=1e300"}).find("simulation.max_distance"), std::string::npos);
}

TEST(UserText, EchoedTextIsEscapedAndShort) {
  EXPECT_EQ(user_text("plain"), "plain");
  EXPECT_EQ(user_text(std::string("a\0b\nc", 5)), "a\\0b\\nc");
  const std::string longer(10'000'000, 'k');
  EXPECT_EQ(user_text(longer), std::string(80, 'k') + "... (10000000 bytes)");
  EXPECT_EQ(user_text("abcdef", 3), "abc... (6 bytes)");
  EXPECT_EQ(user_text(std::string("\x7f\x01\r\t", 4)), "\\x7f\\x01\\r\\t");
  // A NUL in a case name no longer cuts the message short.
  const std::string e = error_of([] {
    read_scenario(std::string("[[cases]]\nname = \"a\\u0000b\"\n[[cases]]\nname = \"a\\u0000b\"\n"), "s.toml");
  });
  // One spelling of NUL in every message (names and values alike).
  EXPECT_NE(e.find("cases[0].name = \"a\\0b\": expected a name of the characters"),
            std::string::npos) << e;
  // A 1 MB key in a file gives a short message (the CLI test tries 10 MB).
  const std::string k =
      error_of([&] { read_scenario("[wind]\n" + longer.substr(0, 1'000'000) + " = 1\n", "s.toml"); });
  EXPECT_LT(k.size(), 2000u);
  EXPECT_NE(k.find("... (1000005 bytes)"), std::string::npos) << k.substr(0, 300);
}

}  // namespace
}  // namespace awquad::io
