// `awquad report DIR` on a run directory from someone else: nothing planted in DIR makes it
// write outside DIR, wait forever, or grow without bound. Every child runs in its own session
// under a time limit, and whatever it leaves in its process session is killed (support/session.hpp).
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "support/files.hpp"
#include "support/sandbox.hpp"
#include "support/session.hpp"

namespace {

namespace fs = std::filesystem;
using awquad::test::read_text;
using awquad::test::run_in_session;
using awquad::test::SessionResult;
using Env = std::vector<std::pair<std::string, std::string>>;

/// The binary under test ($AWQUAD_TEST_BIN, to check these tests against another build).
std::string awquad_bin() {
  const char* e = std::getenv("AWQUAD_TEST_BIN");
  return e && *e ? e : AWQUAD_BIN;
}

struct Sandbox : awquad::test::CliSandbox {
  explicit Sandbox(const std::string& name) : CliSandbox("report_trust", name) {}
  fs::path script(const std::string& name, const std::string& text) const {
    return file(name, text, true);
  }
  /// awquad args..., with HOME, TMPDIR and the working directory inside the sandbox, no gnuplot
  /// unless `env` names one.
  SessionResult awquad(std::vector<std::string> args, double limit_s = 60, Env env = {}) const {
    args.insert(args.begin(), awquad_bin());
    env.insert(env.begin(), {"AWQUAD_GNUPLOT", (root / "no-gnuplot").string()});
    return run_in_session(args, limit_s, CliSandbox::env(std::move(env)), root.string());
  }
  /// A run directory `r` (no figures) and a stand-in plotly.min.js `fake.js`.
  void make_run() const {
    const auto r =
        awquad({"paper", "--set", "simulation.duration=0.3", "--no-figures", "-q", "--out", "r"});
    ASSERT_EQ(r.status, 0) << r.err;
    file("fake.js", "/* plotly stand-in */");
  }
};

void expect_prompt_refusal(const SessionResult& r, int status, const std::string& what) {
  EXPECT_FALSE(r.timed_out) << what;
  EXPECT_EQ(r.status, status) << what << "\n" << r.err;
  EXPECT_EQ(r.leftover, 0) << what;
}

}  // namespace

// A symbolic link planted at DIR/figures had the figures (data, scripts, index.tsv, images)
// written into wherever it pointed, over the files there. Now it is refused before anything is
// written (OutputError, exit 1), and so is a file there.
TEST(ReportTrust, APlantedFiguresLinkIsNeverWrittenThrough) {
  const Sandbox sb("figures_link");
  sb.make_run();
  fs::create_directories(sb.root / "victim");
  sb.file("victim/fig7_euler.png", "mine");
  fs::remove_all(sb.root / "r/figures");
  fs::create_directory_symlink("../victim", sb.root / "r/figures");
  const auto gp = sb.script("gnuplot", "#!/bin/sh\nexit 0\n");
  const auto r = sb.awquad({"report", "r", "--plotly", "fake.js", "--figures"}, 60,
                           {{"AWQUAD_GNUPLOT", gp.string()}});
  expect_prompt_refusal(r, 1, "figures link");
  EXPECT_NE(r.err.find("symbolic link"), std::string::npos) << r.err;
  EXPECT_EQ(awquad::test::listing(sb.root / "victim"), std::vector<std::string>{"fig7_euler.png"});
  EXPECT_EQ(read_text(sb.root / "victim/fig7_euler.png"), "mine");
  EXPECT_FALSE(fs::exists(sb.root / "r/report.html"));

  fs::remove(sb.root / "r/figures");
  sb.file("r/figures", "a file");
  const auto f = sb.awquad({"report", "r", "--plotly", "fake.js", "--figures"}, 60,
                           {{"AWQUAD_GNUPLOT", gp.string()}});
  expect_prompt_refusal(f, 1, "figures file");
  EXPECT_EQ(read_text(sb.root / "r/figures"), "a file");
}

// A FIFO at a figure or at figures/index.tsv blocked report in open(); a link to /dev/zero
// there grew without bound; --plotly on a FIFO, /dev/zero or a huge sparse file did the same.
// Each is now refused at once (InputError, exit 2) naming the file.
TEST(ReportTrust, AFifoADeviceOrAHugeFileIsRefusedAtOnce) {
  const Sandbox sb("special_files");
  sb.make_run();
  fs::create_directories(sb.root / "r/figures");
  sb.file("r/figures/index.tsv", "fig7_euler\tEuler angles\tcaption\n");
  const fs::path svg = sb.root / "r/figures/fig7_euler.svg";
  ASSERT_EQ(::mkfifo(svg.c_str(), 0600), 0);
  expect_prompt_refusal(sb.awquad({"report", "r", "--plotly", "fake.js"}, 10), 2, "figure FIFO");
  fs::remove(svg);
  fs::create_symlink("/dev/zero", svg);
  expect_prompt_refusal(sb.awquad({"report", "r", "--plotly", "fake.js"}, 10), 2,
                        "figure /dev/zero");
  fs::remove(svg);

  const fs::path index = sb.root / "r/figures/index.tsv";
  fs::remove(index);
  ASSERT_EQ(::mkfifo(index.c_str(), 0600), 0);
  expect_prompt_refusal(sb.awquad({"report", "r", "--plotly", "fake.js"}, 10), 2, "index FIFO");
  fs::remove(index);

  ASSERT_EQ(::mkfifo((sb.root / "js.fifo").c_str(), 0600), 0);
  fs::create_symlink("/dev/zero", sb.root / "zero.js");
  {
    std::ofstream(sb.root / "huge.js");
    fs::resize_file(sb.root / "huge.js", std::uintmax_t{20} << 30);  // sparse
  }
  for (const char* js : {"js.fifo", "zero.js", "huge.js"}) {
    const auto r = sb.awquad({"report", "r", "--plotly", js}, 10);
    expect_prompt_refusal(r, 2, js);
    EXPECT_NE(r.err.find(js), std::string::npos) << r.err;
  }
  const auto e =
      sb.awquad({"report", "r"}, 10, {{"AWQUAD_PLOTLY_JS", (sb.root / "zero.js").string()}});
  expect_prompt_refusal(e, 2, "$AWQUAD_PLOTLY_JS");
}

// An index.tsv repeating one figure 20 000 times inlined its image 20 000 times (a report.html
// of gigabytes). Each figure is now shown once, and a stem that is not a plain file name (one
// reaching out of figures/) is ignored.
TEST(ReportTrust, AFigureIndexIsDedupedAndStaysInFigures) {
  const Sandbox sb("index_repeat");
  sb.make_run();
  fs::create_directories(sb.root / "r/figures");
  sb.file("r/figures/fig7_euler.svg",
          "<svg xmlns=\"http://www.w3.org/2000/svg\">" + std::string(20000, ' ') + "</svg>");
  sb.file("secret.svg", "<svg>secret</svg>");
  std::string index;
  for (int i = 0; i < 20000; ++i) index += "fig7_euler\tEuler angles\tcaption\n";
  index += "../../secret\tleak\tcaption\n";
  sb.file("r/figures/index.tsv", index);
  const auto r = sb.awquad({"report", "r", "--plotly", "fake.js"}, 30);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string html = read_text(sb.root / "r/report.html");
  EXPECT_LT(html.size(), std::size_t{5} << 20);
  std::size_t figures = 0;
  for (std::size_t p = html.find("<figure id="); p != std::string::npos;
       p = html.find("<figure id=", p + 1))
    ++figures;
  EXPECT_EQ(figures, 1u);
  EXPECT_EQ(html.find("leak"), std::string::npos);
}

// A trace.csv padded with extra rows was parsed whole whatever its size (gigabytes of memory
// for a crafted file). The rows are now counted against the memory budget before parsing.
TEST(ReportTrust, TracesAreReadWithinTheMemoryBudget) {
  const Sandbox sb("trace_budget");
  sb.make_run();
  fs::path trace;
  for (const auto& e : fs::directory_iterator(sb.root / "r"))
    if (fs::exists(e.path() / "trace.csv")) trace = e.path() / "trace.csv";
  ASSERT_FALSE(trace.empty());
  std::string text = read_text(trace);
  const std::string last = text.substr(text.rfind('\n', text.size() - 2) + 1);
  std::string pad;
  while (text.size() + pad.size() < (std::size_t{6} << 20)) pad += last;
  std::ofstream(trace, std::ios::app) << pad;
  const auto r =
      sb.awquad({"report", "r", "--plotly", "fake.js"}, 30, {{"AWQUAD_MEMORY_BUDGET", "8M"}});
  expect_prompt_refusal(r, 2, "padded trace");
  EXPECT_NE(r.err.find("AWQUAD_MEMORY_BUDGET"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("trace.csv"), std::string::npos) << r.err;
}

// A --gnuplot that never exits hung report forever. It is now stopped (with what it started)
// after AWQUAD_TOOL_TIMEOUT seconds, the figure is reported failed and the report is written.
TEST(ReportTrust, AToolThatNeverExitsIsStoppedAtTheTimeLimit) {
  const Sandbox sb("tool_timeout");
  sb.make_run();
  const auto gp = sb.script("gnuplot", "#!/bin/sh\nsleep 1000 &\nsleep 1000\n");
  const auto r =
      sb.awquad({"report", "r", "--plotly", "fake.js", "--figures", "--gnuplot", gp.string()}, 30,
                {{"AWQUAD_TOOL_TIMEOUT", "0.5"}});
  EXPECT_FALSE(r.timed_out);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.leftover, 0);
  EXPECT_NE(r.err.find("did not finish within 0.5 s"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(sb.root / "r/report.html"));

  const auto bad =
      sb.awquad({"report", "r", "--plotly", "fake.js", "--figures", "--gnuplot", gp.string()}, 10,
                {{"AWQUAD_TOOL_TIMEOUT", "soon"}});
  expect_prompt_refusal(bad, 2, "malformed AWQUAD_TOOL_TIMEOUT");
}
