// A scenario or study file is shared between people: nothing in it may run a command, delete
// or write a file outside --out, or confuse awquad's own outputs (the security defects found
// by trying awquad as a hostile user would). Every child runs in its own session under a time
// limit, and whatever it leaves in its process session is killed (support/session.hpp).
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "awquad/io/output_stage.hpp"
#include "awquad/plot/process.hpp"
#include "support/files.hpp"
#include "support/sandbox.hpp"
#include "support/session.hpp"

namespace {

namespace fs = std::filesystem;
using awquad::test::read_text;
using awquad::test::run_in_session;
using awquad::test::SessionResult;

struct Sandbox : awquad::test::CliSandbox {
  explicit Sandbox(const std::string& name) : CliSandbox("trust", name) {}
  /// awquad args..., with HOME, TMPDIR and the working directory inside the sandbox.
  SessionResult awquad(std::vector<std::string> args, double limit_s = 120) const {
    args.insert(args.begin(), AWQUAD_BIN);
    return run_in_session(args, limit_s, env(), root.string());
  }
  bool marker(const std::string& m) const { return fs::exists(root / m); }
};

void expect_clean_rejection(const SessionResult& r, const std::string& what) {
  EXPECT_EQ(r.status, 2) << what << "\n" << r.err;
  EXPECT_FALSE(r.timed_out) << what;
  EXPECT_EQ(r.leftover, 0) << what;
}

}  // namespace

// A newline in scenario.name or a case name made the next line of a gnuplot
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

// A newline in [study] name turned the comment "run `gnuplot plots.gp`" into a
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

// Case names with "..", "/", an absolute path or a staging folder's name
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

// A case named "notes.txt\nx" wrote the line "notes.txt" into the manifest, and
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

// table.csv is RFC 4180 and `awquad report` reads it back, quoted fields with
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

// Two runs into the same --out could mix their files (summary.json of one,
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

// Cairo stamps each PDF with the time it was made; awquad fixes the stamp
// ($SOURCE_DATE_EPOCH, else 1970), so two runs give the same bytes.
TEST(Trust, FiguresArePdfReproducible) {
  const std::string gnuplot = awquad::plot::find_executable("gnuplot");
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

// ---- Output paths: nothing awquad writes can be redirected, and journals are safe to read ----

namespace {

/// Every entry of the sandbox whose name holds ".tmp" or ".awquad-" (temporary files and
/// staging directories), at any depth.
std::vector<std::string> leftovers(const fs::path& root) {
  std::vector<std::string> out;
  for (const auto& f : awquad::test::listing(root)) {
    const std::string name = fs::path(f).filename().string();
    if (name.find(".tmp") != std::string::npos || name.find(".awquad-") != std::string::npos)
      out.push_back(f);
  }
  return out;
}

bool is_a_fifo(const fs::path& p) { return fs::is_fifo(fs::symlink_status(p)); }

/// A sweep of 3 short runs into `out` (no plots).
std::vector<std::string> small_sweep(const std::string& out, std::vector<std::string> extra = {}) {
  std::vector<std::string> a = {"sweep", "--param", "wind.magnitude={0.0, 1.0, 2.0}", "--cases", "1",
                                "--set", "simulation.duration=0.3", "--no-plots", "-q", "-j", "1",
                                "--out", out};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

/// A course of 2 layouts, one case, into `out` (no plots).
std::vector<std::string> small_course(const std::string& out, std::vector<std::string> extra = {}) {
  std::vector<std::string> a = {"course", "--count", "2", "--cases", "1", "--set",
                                "simulation.duration=0.5", "--no-plots", "-q", "-j", "1", "--out", out};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

}  // namespace

// --video names one file: a directory, FIFO or device node there is refused before any
// simulation (exit 2, naming the option and the path) and left as it was; no temporary file
// is left. A device node replaced by the MP4, or the MP4 left beside a directory as
// DIR.tmp-PID.mp4 with exit 0, were the failures.
TEST(Trust, AVideoIsNeverWrittenOverADirectoryAFifoOrADevice) {
  const Sandbox sb("video_path");
  fs::create_directories(sb.root / "viddir");
  ASSERT_EQ(::mkfifo((sb.root / "fifo").c_str(), 0644), 0);
  std::vector<std::pair<std::string, std::string>> targets = {
      {"viddir", "is a directory"}, {"viddir/", "is a directory"}, {"fifo", "is a FIFO"},
      {"missing/v.mp4", "the directory missing does not exist"}};
  if (::geteuid() == 0) {
    // A character device of our own in the sandbox (the numbers of the null device).
    ASSERT_EQ(::mknod((sb.root / "node").c_str(), S_IFCHR | 0600, makedev(1, 3)), 0);
    targets.push_back({"node", "is a character device"});
  }
  const auto scen = sb.file("s.toml", "[simulation]\nduration = 30.0\n");
  ASSERT_EQ(sb.awquad({"paper", "--set", "simulation.duration=0.3", "--no-figures", "-q", "--out", "done"})
                .status,
            0);
  for (const auto& [target, why] : targets) {
    for (const bool report : {false, true}) {
      const auto r = report ? sb.awquad({"report", "done", "-q", "--video", target}, 60)
                            : sb.awquad({"run", scen.string(), "--out", "out", "-q", "--video", target}, 60);
      expect_clean_rejection(r, target);
      EXPECT_NE(r.err.find("--video " + target + ": " + why), std::string::npos) << r.err;
    }
  }
  EXPECT_FALSE(fs::exists(sb.root / "out")) << "refused before any simulation";
  // The report of `awquad bench --out FILE` likewise, before the benchmarks run.
  const auto b = sb.awquad({"bench", "--out", "viddir", "--no-instructions"}, 60);
  expect_clean_rejection(b, "bench --out");
  EXPECT_NE(b.err.find("--out viddir: is a directory"), std::string::npos) << b.err;
  EXPECT_TRUE(fs::is_empty(sb.root / "viddir"));
  EXPECT_TRUE(is_a_fifo(sb.root / "fifo"));
  if (::geteuid() == 0) {
    EXPECT_TRUE(fs::is_character_file(fs::symlink_status(sb.root / "node")));
  }
  EXPECT_EQ(leftovers(sb.root), std::vector<std::string>{});
}

// A --video path that is a symbolic link: the link is replaced by the video, its target is
// never written. Stand-in gnuplot and ffmpeg scripts keep it fast.
TEST(Trust, AVideoReplacesALinkNeverItsTarget) {
  const Sandbox sb("video_link");
  const auto gp = sb.file("gnuplot", "#!/bin/sh\n: > frame_00000.png\n");
  const auto ff = sb.file("ffmpeg", "#!/bin/sh\nfor a; do last=\"$a\"; done\nprintf MP4 > \"$last\"\n");
  fs::permissions(gp, fs::perms::owner_all);
  fs::permissions(ff, fs::perms::owner_all);
  sb.file("victim.mp4", "mine");
  fs::create_symlink("victim.mp4", sb.root / "link.mp4");
  ASSERT_EQ(sb.awquad({"paper", "--set", "simulation.duration=0.3", "--no-figures", "-q", "--out", "done"})
                .status,
            0);
  const auto r = run_in_session({AWQUAD_BIN, "report", "done", "--video", "link.mp4"}, 60,
                                sb.env({{"AWQUAD_GNUPLOT", gp.string()}, {"AWQUAD_FFMPEG", ff.string()}}),
                                sb.root.string());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("video skipped"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::is_symlink(sb.root / "link.mp4"));
  EXPECT_EQ(read_text(sb.root / "link.mp4"), "MP4");
  EXPECT_EQ(read_text(sb.root / "victim.mp4"), "mine");
  EXPECT_EQ(leftovers(sb.root), std::vector<std::string>{});
}

// A symbolic link planted at OUT/results.partial was followed and its target truncated by
// `sweep` and `course`. A fresh run removes the link (never follows it); --resume refuses it.
TEST(Trust, APlantedJournalLinkIsNeverWrittenThrough) {
  const Sandbox sb("journal_link");
  sb.file("victim.txt", "precious");
  for (const std::string cmd : {"sweep", "course"}) {
    const std::string out = cmd + "_out";
    fs::create_directories(sb.root / out);
    fs::create_symlink(sb.root / "victim.txt", sb.root / out / "results.partial");
    const auto args = cmd == "sweep" ? small_sweep(out) : small_course(out);
    auto r = sb.awquad(args);
    EXPECT_EQ(r.status, 0) << cmd << ": " << r.err;
    EXPECT_EQ(read_text(sb.root / "victim.txt"), "precious") << cmd;
    EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(sb.root / out / "results.csv"))) << cmd;
    EXPECT_FALSE(fs::exists(fs::symlink_status(sb.root / out / "results.partial"))) << cmd;

    fs::create_symlink(sb.root / "victim.txt", sb.root / out / "results.partial");
    r = sb.awquad(cmd == "sweep" ? small_sweep(out, {"--resume"}) : small_course(out, {"--resume"}));
    expect_clean_rejection(r, cmd + " --resume");
    EXPECT_NE(r.err.find("results.partial: is a symbolic link"), std::string::npos) << r.err;
    EXPECT_EQ(read_text(sb.root / "victim.txt"), "precious") << cmd;
  }
  EXPECT_EQ(leftovers(sb.root), std::vector<std::string>{});
}

// A FIFO at OUT/results.partial hung open(); a file that does not start with the journal's
// header was read whole into memory before the header was checked. Special files are refused
// at once (exit 2), and only the header is read before it is checked.
TEST(Trust, AJournalThatIsAFifoADeviceOrHugeIsRefusedAtOnce) {
  const Sandbox sb("journal_special");
  fs::create_directories(sb.root / "fifo_out");
  ASSERT_EQ(::mkfifo((sb.root / "fifo_out" / "results.partial").c_str(), 0644), 0);
  for (const bool resume : {false, true}) {
    const auto r = sb.awquad(small_sweep("fifo_out", resume ? std::vector<std::string>{"--resume"}
                                                            : std::vector<std::string>{}),
                             30);
    expect_clean_rejection(r, resume ? "FIFO, --resume" : "FIFO");
    EXPECT_NE(r.err.find("results.partial: is a FIFO"), std::string::npos) << r.err;
    EXPECT_TRUE(is_a_fifo(sb.root / "fifo_out" / "results.partial"));
  }
  if (::geteuid() == 0) {
    // Our own node with the numbers of the zero device: reading it never ends.
    fs::create_directories(sb.root / "dev_out");
    ASSERT_EQ(::mknod((sb.root / "dev_out" / "results.partial").c_str(), S_IFCHR | 0600, makedev(1, 5)), 0);
    const auto r = sb.awquad(small_sweep("dev_out", {"--resume"}), 30);
    expect_clean_rejection(r, "device");
    EXPECT_NE(r.err.find("results.partial: is a character device"), std::string::npos) << r.err;
  }
  // 2 GiB, sparse, without the header: refused from its first line, never read whole.
  fs::create_directories(sb.root / "big_out");
  {
    std::ofstream(sb.root / "big_out" / "results.partial") << "not a journal\n";
    fs::resize_file(sb.root / "big_out" / "results.partial", std::uintmax_t{2} << 30);
  }
  const auto r = sb.awquad(small_sweep("big_out", {"--resume"}), 60);
  expect_clean_rejection(r, "big");
  EXPECT_NE(r.err.find("holds the rows of another sweep"), std::string::npos) << r.err;
  struct rusage ru {};
  ::getrusage(RUSAGE_CHILDREN, &ru);
  EXPECT_LT(ru.ru_maxrss, 1L << 20) << "a child held more than 1 GiB (ru_maxrss in KiB)";
}

// SIGKILL in the commit window of `course` left .OUT.awquad-staging-PID-0/ beside OUT for
// good: the old set of a first run has no manifest, and such a staging directory was never
// cleaned. The next awquad command on OUT (here `report`, which then fails) finishes the
// commit's clean-up, whatever step the kill hit; the set in OUT is complete throughout.
TEST(Trust, AKillInTheCommitWindowIsCleanedUpByTheNextCommand) {
  const Sandbox sb("commit_kill");
  ASSERT_EQ(sb.awquad(small_course("whole")).status, 0);
  const std::string want = read_text(sb.root / "whole" / "results.csv");
  bool finished = false;
  int kills = 0;
  for (int k = 1; k < 30 && !finished; ++k) {
    const std::string out = "c" + std::to_string(k);
    fs::create_directories(sb.root / out);
    sb.file(out + "/notes.txt", "mine");
    const auto r = run_in_session({AWQUAD_BIN, "course", "--count", "2", "--cases", "1", "--set",
                                   "simulation.duration=0.5", "--no-plots", "-q", "-j", "1", "--out", out},
                                  120,
                                  sb.env({{"AWQUAD_TEST_COMMIT_KILL_STEP", std::to_string(k)}}),
                                  sb.root.string());
    ASSERT_TRUE(r.status == 0 || r.status == 128 + SIGKILL) << "k = " << k << ": " << r.err;
    finished = r.status == 0;
    kills += !finished;
    sb.awquad({"report", out, "-q"});  // fails (a course is no run), after its clean-up
    EXPECT_EQ(leftovers(sb.root), std::vector<std::string>{}) << "killed after step " << k;
    EXPECT_EQ(read_text(sb.root / out / "notes.txt"), "mine") << "k = " << k;
    const bool complete = fs::exists(sb.root / out / "sweep.toml");
    if (complete) {
      EXPECT_EQ(read_text(sb.root / out / "results.csv"), want) << "k = " << k;
    }
    const auto again = sb.awquad(small_course(out, {"--resume"}));
    EXPECT_EQ(again.status, 0) << "k = " << k << ": " << again.err;
    EXPECT_EQ(read_text(sb.root / out / "results.csv"), want) << "k = " << k;
    EXPECT_EQ(leftovers(sb.root), std::vector<std::string>{}) << "k = " << k;
  }
  EXPECT_TRUE(finished);
  EXPECT_GE(kills, 5) << "the test hook killed the commit at each of its steps";
}
