// report.html in headless Chromium (Debian's, driven by playwright-core from the npm registry):
// no console errors, nothing loaded from the network, Table I and the WebGL 3D plot in the page,
// the plot rotates on a drag, the playback's slider moves the vehicle and Play advances it, and
// a screenshot is kept in the build tree
// (tests/report/out/browser/report_screenshot.png).
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <sstream>

#include "awquad/plot/process.hpp"
#include "awquad/report/report.hpp"
#include "test_support.hpp"

namespace awquad::report {
namespace {

namespace fs = std::filesystem;
using test::read_file;
using plot::find_executable;
using plot::run_processes;

TEST(Browser, ReportOpensInHeadlessChromiumWithoutErrors) {
  const std::string chromium = find_executable(AWQUAD_CHROMIUM);
  if (chromium.empty())
    GTEST_SKIP() << "Chromium not found at " << AWQUAD_CHROMIUM
                 << ": install it (sudo apt-get install chromium, or ./scripts/install-deps.sh) to "
                    "run the browser test";
  const std::string node = find_executable("node");
  const std::string modules = AWQUAD_NODE_MODULES;
  if (node.empty() || !fs::exists(modules + "/playwright-core/package.json"))
    GTEST_SKIP() << "node or playwright-core (" << modules
                 << ") missing: run ./scripts/install-deps.sh (npm ci in third_party/)";
  if (!fs::exists(plotly_js_path(ReportOptions{})))
    GTEST_SKIP() << "plotly.min.js not found at " << plotly_js_path(ReportOptions{})
                 << ": run ./scripts/install-deps.sh (npm ci in third_party/)";
  const std::string timeout = find_executable("timeout");
  ASSERT_FALSE(timeout.empty());

  const std::string dir = test::fresh_dir("browser");
  ReportRequest req;
  req.out_dir = dir;
  req.scenario = &test::short_scenario();
  req.runs = &test::short_runs();
  req.options.formats = {FigureFormat::Svg};  // the page inlines SVG; fewer files, faster
  const ReportResult res = write_all(req);
  ASSERT_TRUE(res.html_written);

  const std::string shot = dir + "/report_screenshot.png";
  const int rc = run_processes({{timeout,
                                 {"120", node, std::string(AWQUAD_SOURCE_DIR) + "/tests/report/browser_check.cjs",
                                  modules, chromium, dir + "/report.html", shot, dir + "/profile"},
                                 dir,
                                 dir + "/browser.log"}},
                               1)[0];
  const std::string log = read_file(dir + "/browser.log");
  ASSERT_EQ(rc, 0) << "the browser check failed:\n" << log;
  std::map<std::string, std::string> kv;
  std::istringstream in(log);
  std::string problems;
  for (std::string line; std::getline(in, line);) {
    const auto eq = line.find('=');
    if (eq == std::string::npos) continue;
    const std::string k = line.substr(0, eq), v = line.substr(eq + 1);
    if (k == "error" || k == "blocked_url") problems += "\n  " + k + ": " + v;
    else kv[k] = v;
  }
  EXPECT_EQ(kv["errors"], "0") << "errors in the page:" << problems;
  EXPECT_EQ(kv["blocked"], "0") << "the page tried the network:" << problems;
  EXPECT_EQ(kv["report"], "ready") << "page status: " << kv["status"];
  EXPECT_EQ(kv["tables"], "1");
  EXPECT_EQ(kv["table_rows"], "3");
  EXPECT_EQ(kv["plot3d"], "true");
  EXPECT_EQ(kv["webgl_canvas"], "true") << "no WebGL: the 3D view fell back";
  // One per obstacle, 3 cases, start, goal.
  EXPECT_EQ(kv["traces3d"], std::to_string(test::short_scenario().obstacles.size() + 5));
  EXPECT_EQ(kv["rotated"], "true");
  // The playback: frames of the whole run, a vehicle glyph, the slider moves it, Play plays.
  EXPECT_GE(std::stoi(kv["playback_frames"].empty() ? "0" : kv["playback_frames"]), 40);
  EXPECT_EQ(kv["playback_glyph"], "true");
  EXPECT_EQ(kv["playback_moved"], "true") << "the slider did not move the vehicle";
  EXPECT_EQ(kv["playback_glyph_moved"], "true");
  EXPECT_EQ(kv["playback_button_after_click"], "Pause") << "a pointer click on Play did not start the playback";
  EXPECT_EQ(kv["playback_played"], "true");
  EXPECT_GE(std::stoi(kv["playback_sensed_frame"].empty() ? "-1" : kv["playback_sensed_frame"]), 0)
      << "no frame of the playback has a sensed point";
  EXPECT_EQ(kv["playback_sensed_drawn"], "true") << "the sensed points of a frame are not drawn";
  EXPECT_GE(std::stoi(kv["images"].empty() ? "0" : kv["images"]), 6);
  EXPECT_EQ(kv["images_decoded"], kv["images"]);
  test::PngInfo info;
  EXPECT_EQ(test::check_png(read_file(shot), &info), "");
  EXPECT_EQ(info.width, 1280u);
  EXPECT_GT(info.distinct_colours, 100u);
  std::cout << "screenshot: " << shot << "\n";
}

}  // namespace
}  // namespace awquad::report
