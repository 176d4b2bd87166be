#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "awquad/plot/palette.hpp"
#include "awquad/plot/process.hpp"
#include "awquad/plot/style.hpp"

namespace awquad::plot {
namespace {

namespace fs = std::filesystem;

std::string fresh_dir(const std::string& name) {
  const std::string dir = std::string(AWQUAD_TEST_OUT_DIR) + "/" + name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(Process, ArgumentsAreNotInterpretedByAShell) {
  const std::string dir = fresh_dir("process");
  const std::string sh = find_executable("sh");
  ASSERT_FALSE(sh.empty());
  // The argument is one argv entry: "; touch pwned" reaches sh as text, never as a command.
  const auto rc = run_processes({{find_executable("echo"), {"hello; touch pwned"}, dir, dir + "/log"}}, 1);
  EXPECT_EQ(rc[0], 0);
  EXPECT_FALSE(fs::exists(dir + "/pwned"));
  EXPECT_EQ(slurp(dir + "/log"), "hello; touch pwned\n");
  EXPECT_EQ(find_executable("/no/such/program"), "");
  EXPECT_EQ(find_executable("awquad-no-such-program"), "");
  EXPECT_EQ(run_processes({{sh, {"-c", "exit 3"}, "", ""}}, 2)[0], 3);
}

TEST(Style, LineTypesHaveDistinctExplicitDashPatterns) {
  const std::string style = gnuplot_style({3.5, 2.6}, "png");
  std::set<std::string> seen;
  for (std::size_t i = 0; i < kDashPatterns; ++i) {
    const std::string d = dash_pattern(i);
    EXPECT_TRUE(d == "1" || d.front() == '(') << d;
    seen.insert(d);
  }
  EXPECT_EQ(seen.size(), kDashPatterns);
  EXPECT_EQ(dash_pattern(kDashPatterns), dash_pattern(0));
  EXPECT_NE(style.find("set linetype 1 lw 1.0 lc rgb '#0b3c8c' dt 1 "), std::string::npos);
  EXPECT_NE(style.find("width_in = 3.5; height_in = 2.6"), std::string::npos);
}

TEST(Palette, CaseColoursAreDistinctAndCycle) {
  std::set<std::string> seen(kCaseColours.begin(), kCaseColours.end());
  EXPECT_EQ(seen.size(), kCaseColours.size());
  for (const char* c : kCaseColours) EXPECT_EQ(std::string(c).size(), 7u) << c;
  EXPECT_STREQ(case_colour(0), "#0b3c8c");
  EXPECT_STREQ(case_colour(kCaseColours.size() + 2), case_colour(2));
  // The rotors of the figures, the video and the page: four distinct colours.
  EXPECT_EQ(std::set<std::string>(kRotorColours.begin(), kRotorColours.end()).size(), 4u);
}

}  // namespace
}  // namespace awquad::plot
