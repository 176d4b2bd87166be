// A scenario or study file is shared between people: nothing in it may run a command, delete
// or write a file outside --out, or confuse awquad's own outputs (the security defects found
// by trying awquad as a hostile user would). Every child runs in its own session under a time
// limit, and whatever it leaves in that session is killed (support/session.hpp).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "awquad/io/output_stage.hpp"
#include "awquad/io/process.hpp"
#include "support/files.hpp"
#include "support/session.hpp"

namespace {

namespace fs = std::filesystem;
using awquad::test::read_text;
using awquad::test::run_in_session;
using awquad::test::SessionResult;

struct Sandbox {
  fs::path root;
  explicit Sandbox(const std::string& name) : root(awquad::test::fresh_temp_path("trust", name)) {
    fs::create_directories(root / "home");
    fs::create_directories(root / "tmp");
  }
  ~Sandbox() { fs::remove_all(root); }
  fs::path file(const std::string& name, const std::string& text) const {
    std::ofstream(root / name, std::ios::binary) << text;
    return root / name;
  }
  /// awquad args..., with HOME, TMPDIR and the working directory inside the sandbox.
  SessionResult awquad(std::vector<std::string> args, double limit_s = 120) const {
    args.insert(args.begin(), AWQUAD_BIN);
    return run_in_session(args, limit_s,
                          {{"HOME", (root / "home").string()}, {"TMPDIR", (root / "tmp").string()}},
                          root.string());
  }
  bool marker(const std::string& m) const { return fs::exists(root / m); }
};

void expect_clean_rejection(const SessionResult& r, const std::string& what) {
  EXPECT_EQ(r.status, 2) << what << "\n" << r.err;
  EXPECT_FALSE(r.timed_out) << what;
  EXPECT_EQ(r.leftover, 0) << what;
}

}  // namespace

// Issue item 1: a newline in scenario.name or a case name made the next line of a gnuplot
// comment a command (system() ran during `awquad run`). Now the names are refused at
// validation (exit 2, file:line:col) before any simulation.
TEST(Trust, ANewlineInANameRunsNothing) {
  const Sandbox sb("item1");
  const std::string payload = "demo\\nsystem(\\\"touch MARKER1\\\")";
  const auto f1 = sb.file("name.toml", "[scenario]\nname = \"" + payload + "\"\n[simulation]\nduration = 0.5\n");
  auto r = sb.awquad({"run", f1.string(), "--out", "out1", "-q"});
  expect_clean_rejection(r, "scenario.name");
  EXPECT_NE(r.err.find("name.toml:2:8: scenario.name"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(sb.root / "out1"));

  r = sb.awquad({"paper", "--set", "scenario.name=\"" + payload + "\"", "--set",
                 "simulation.duration=0.5", "--out", "out2", "-q"});
  expect_clean_rejection(r, "--set scenario.name");

  const auto f2 = sb.file("case.toml", "[simulation]\nduration = 0.5\n[[cases]]\nname = \"" + payload +
                                           "\"\nsaturation = true\nawc = true\n");
  r = sb.awquad({"run", f2.string(), "--out", "out3", "-q"});
  expect_clean_rejection(r, "case name");
  EXPECT_NE(r.err.find("cases[0].name"), std::string::npos) << r.err;
  EXPECT_FALSE(sb.marker("MARKER1"));
}

// Free text (the description) and string sweep values still reach the outputs: they go only
// through the escaping functions, so an injection attempt in them runs nothing either.
TEST(Trust, InjectionInFreeTextAndSweepValuesRunsNothing) {
  const Sandbox sb("free_text");
  auto r = sb.awquad({"paper", "--set",
                      "scenario.description=\"x\\nsystem(\\\"touch MARKER2\\\")\\n`touch MARKER3`\"",
                      "--set", "simulation.duration=0.3", "--out", "out", "-q"});
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(sb.marker("MARKER2"));
  EXPECT_FALSE(sb.marker("MARKER3"));
  r = sb.awquad({"sweep", "--param",
                 "scenario.description={\"q' . system(\\\"touch MARKER4\\\") . '\", \"b`touch MARKER5`\"}",
                 "--set", "simulation.duration=0.2", "--cases", "1", "--out", "sweep", "-q"});
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(r.timed_out);
  EXPECT_EQ(r.leftover, 0);
  EXPECT_FALSE(sb.marker("MARKER4"));
  EXPECT_FALSE(sb.marker("MARKER5"));
  EXPECT_FALSE(fs::exists(sb.root / "sweep" / "MARKER4"));
  EXPECT_FALSE(fs::exists(sb.root / "sweep" / "MARKER5"));
}

// Issue item 2: a newline in [study] name turned the comment "run `gnuplot plots.gp`" into a
// backquote command, and gnuplot called itself without end (a fork bomb). The name is refused
// before any run, and plots.gp carries no user text outside string literals.
TEST(Trust, AStudyNameCannotMakeGnuplotCallItself) {
  const Sandbox sb("item2");
  const auto f = sb.file("study.toml",
                         "[study]\nname = \"x\\nprint `gnuplot plots.gp` `touch MARKER6`\"\n"
                         "params = [\"wind.magnitude=[1.0, 2.0]\"]\nsets = [\"simulation.duration=0.2\"]\n");
  const auto r = sb.awquad({"sweep", "--study", f.string(), "--out", "out", "-q"}, 60);
  expect_clean_rejection(r, "study name");
  EXPECT_NE(r.err.find("study.toml:2:8: study.name"), std::string::npos) << r.err;
  EXPECT_FALSE(sb.marker("MARKER6"));
  EXPECT_FALSE(fs::exists(sb.root / "out"));
}

// Issue item 3: case names with "..", "/", an absolute path or a staging folder's name
// aborted after the whole simulation, or were deleted by the next run. Refused up front now.
TEST(Trust, PathLikeCaseNamesAreRefusedBeforeAnySimulation) {
  const Sandbox sb("item3");
  for (const std::string name : {"../escape", "a/b", "/tmp/abs", ".awquad-staging-999999-0", "..",
                                 ".hidden", "summary.json", "figures"}) {
    const auto f = sb.file("c.toml", "[simulation]\nduration = 30.0\n[[cases]]\nname = \"" + name +
                                         "\"\nsaturation = true\nawc = true\n");
    const auto r = sb.awquad({"run", f.string(), "--out", "out", "-q"}, 20);
    expect_clean_rejection(r, name);
    EXPECT_NE(r.err.find("c.toml:4:8: cases[0].name"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(sb.root / "out"));
  EXPECT_FALSE(fs::exists(sb.root / "escape"));
}

// Issue item 4: a case named "notes.txt\nx" wrote the line "notes.txt" into the manifest, and
// the next run deleted the user's notes.txt. The name is refused; the manifest format itself
// is tested in tests/io (OutputStage.*Manifest*).
TEST(Trust, ACaseNameCannotListAUserFileInTheManifest) {
  const Sandbox sb("item4");
  fs::create_directories(sb.root / "out");
  std::ofstream(sb.root / "out" / "notes.txt") << "mine";
  const auto f = sb.file("c.toml", "[simulation]\nduration = 0.3\n[[cases]]\nname = \"notes.txt\\nx\"\n"
                                   "saturation = true\nawc = true\n");
  expect_clean_rejection(sb.awquad({"run", f.string(), "--out", "out", "-q", "--no-figures"}), "manifest");
  ASSERT_EQ(sb.awquad({"paper", "--set", "simulation.duration=0.3", "--no-figures", "-q", "--out", "out"})
                .status,
            0);
  EXPECT_EQ(read_text(sb.root / "out" / "notes.txt"), "mine");
}

// Issue item 5: table.csv is RFC 4180 and `awquad report` reads it back, quoted fields with
// ',', '"' and newlines included (a column of free text added by hand here).
TEST(Trust, ReportReadsQuotedTableCsvBack) {
  const Sandbox sb("item5");
  ASSERT_EQ(sb.awquad({"paper", "--set", "simulation.duration=0.3", "--no-figures", "-q", "--out", "out"})
                .status,
            0);
  const fs::path csv = sb.root / "out" / "table.csv";
  std::string text = read_text(csv);
  std::string edited;
  bool header = true;
  for (std::size_t a = 0; a < text.size();) {
    const std::size_t e = text.find('\n', a);
    std::string line = text.substr(a, e - a);
    line = header ? line + ",comment" : "\"" + line.substr(0, line.find(',')) + "\"" +
                                            line.substr(line.find(',')) + ",\"a, \"\"b\"\"\nc\"";
    edited += line + "\n";
    header = false;
    a = e + 1;
  }
  std::ofstream(csv, std::ios::binary) << edited;
  const auto r = sb.awquad({"report", "out", "-q"});
  EXPECT_EQ(r.status, 0) << r.err;
  const std::string html = read_text(sb.root / "out" / "report.html");
  EXPECT_NE(html.find("case3_saturation_awc"), std::string::npos);
}

// Issue item 7: two runs into the same --out could mix their files (summary.json of one,
// traces of the other). The directory is locked: the second fails at once with exit 1.
TEST(Trust, ASecondRunIntoALockedOutFailsFast) {
  const Sandbox sb("item7");
  const pid_t holder = ::fork();
  if (holder == 0) {
    awquad::io::OutputLock lock((sb.root / "out").string());
    std::ofstream(sb.root / "locked") << "";
    ::pause();
    ::_exit(0);
  }
  for (int i = 0; i < 500 && !fs::exists(sb.root / "locked"); ++i) ::usleep(10000);
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = sb.awquad({"paper", "--set", "simulation.duration=0.3", "--no-figures", "-q", "--out", "out"});
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ::kill(holder, SIGKILL);
  ::waitpid(holder, nullptr, 0);
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("another awquad process is writing into this directory"), std::string::npos) << r.err;
  EXPECT_LT(s, 30.0);
  EXPECT_FALSE(fs::exists(sb.root / "out" / "summary.json"));
}

// Issue item 14: cairo stamps each PDF with the time it was made; awquad fixes the stamp
// ($SOURCE_DATE_EPOCH, else 1970), so two runs give the same bytes.
TEST(Trust, FiguresArePdfReproducible) {
  const std::string gnuplot = awquad::io::find_executable("gnuplot");
  if (gnuplot.empty()) GTEST_SKIP() << "no gnuplot";
  const Sandbox sb("item14");
  const auto probe = run_in_session({gnuplot, "-e", "set terminal pdfcairo"}, 20);
  if (probe.status != 0) GTEST_SKIP() << "gnuplot has no pdfcairo terminal";
  for (const char* out : {"a", "b"}) {
    ASSERT_EQ(sb.awquad({"paper", "--set", "simulation.duration=0.3", "-q", "--out", out}, 300).status, 0);
    ::sleep(1);  // a different second on the clock
  }
  int pdfs = 0;
  for (const auto& e : fs::directory_iterator(sb.root / "a" / "figures")) {
    if (e.path().extension() != ".pdf") continue;
    ++pdfs;
    EXPECT_EQ(read_text(e.path()), read_text(sb.root / "b" / "figures" / e.path().filename()))
        << e.path().filename();
  }
  EXPECT_GT(pdfs, 0);
}
