// The awquad command line as a user meets it: bad input gets exit status 2 and a message that
// names what is wrong; runs that cannot finish get 1 and leave no output that looks finished.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "support/exec.hpp"
#include "support/files.hpp"

namespace {

namespace fs = std::filesystem;

struct Result {
  int status = -1;
  std::string err;
  std::string out;
};

std::string temp_dir(const std::string& tag) {
  const fs::path p = fs::temp_directory_path() / ("awquad_cli_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p.string();
}

// Runs awquad with args (no shell) in cwd (default: this process's) in a process session of
// its own, capturing stderr, stdout and the exit status; whatever it leaves in its process session
// is killed.
Result run(const std::vector<std::string>& args, const std::string& cwd = "") {
  const std::string err_path = temp_dir("stderr") + ".txt";
  const std::string out_path = temp_dir("stdout") + ".txt";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setsid();
    if (!cwd.empty() && ::chdir(cwd.c_str()) != 0) ::_exit(126);
    awquad::test::exec_with_stderr(AWQUAD_BIN, args, err_path, out_path);
  }
  int wstatus = 0;
  ::waitpid(pid, &wstatus, 0);
  ::kill(-pid, SIGKILL);  // the session's leftovers, if any
  Result r;
  r.status = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : 128 + WTERMSIG(wstatus);
  std::ifstream in(err_path);
  std::stringstream ss;
  ss << in.rdbuf();
  r.err = ss.str();
  r.out = awquad::test::read_text(out_path);
  fs::remove(err_path);
  fs::remove(out_path);
  return r;
}

// Every file under tests/app/bad_scenarios states the message fragment and exit status it
// must produce in its first two lines: "# expect: ..." and "# exit: N".
TEST(Cli, MalformedScenarioCorpus) {
  int n = 0;
  const std::string out = temp_dir("bad");
  for (const auto& entry : fs::directory_iterator(AWQUAD_BAD_SCENARIOS)) {
    std::ifstream in(entry.path());
    std::string l1, l2;
    std::getline(in, l1);
    std::getline(in, l2);
    ASSERT_EQ(l1.rfind("# expect: ", 0), 0u) << entry.path();
    ASSERT_EQ(l2.rfind("# exit: ", 0), 0u) << entry.path();
    const std::string fragment = l1.substr(10);
    const int status = std::stoi(l2.substr(8));
    const Result r = run({"run", entry.path().string(), "--no-trace", "-q", "--out", out});
    EXPECT_EQ(r.status, status) << entry.path() << "\n" << r.err;
    EXPECT_NE(r.err.find(fragment), std::string::npos)
        << entry.path() << ": expected \"" << fragment << "\" in:\n" << r.err;
    // Errors in a file name the file (and, from the parser, the line).
    EXPECT_NE(r.err.find(entry.path().filename().string()), std::string::npos) << r.err;
    ++n;
  }
  EXPECT_GE(n, 30);
  EXPECT_FALSE(fs::exists(out + "/summary.json"));
  fs::remove_all(out);
}

TEST(Cli, UsageErrorsExitWith2) {
  EXPECT_EQ(run({}).status, 2);
  EXPECT_EQ(run({"fly"}).status, 2);
  EXPECT_EQ(run({"run"}).status, 2);
  EXPECT_EQ(run({"run", "/nonexistent.toml"}).status, 2);
  const Result r = run({"paper", "--set", "vehicle.mas=1", "--no-trace", "-q", "--out", temp_dir("u")});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("did you mean \"mass\""), std::string::npos) << r.err;
  EXPECT_EQ(run({"paper", "--set", "mission.goal=[4,0,1", "--no-trace", "-q"}).status, 2);
  EXPECT_EQ(run({"run", "x.toml", "--case", "7"}).status, 2);
}

TEST(Cli, CannotHoverIsAWarningAndStillRuns) {
  const std::string out = temp_dir("hover");
  const Result r = run({"paper", "--set", "vehicle.rotor_speed_max=500", "--set",
                        "simulation.duration=0.5", "--no-trace", "-q", "--out", out});
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("warning: vehicle: the largest thrust"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(out + "/summary.json"));
  fs::remove_all(out);
}

TEST(Cli, UnwritableOutputIsARunTimeFailure) {
  EXPECT_EQ(run({"paper", "--no-trace", "-q", "--set", "simulation.duration=0.2", "--out",
                 "/dev/full"}).status, 1);
  EXPECT_EQ(run({"paper", "--no-trace", "-q", "--set", "simulation.duration=0.2", "--out",
                 "/proc/awquad"}).status, 1);
}

// Starts a long `awquad paper --out out`, sends it `sig` mid-simulation and returns its wait
// status.
int interrupted_paper_run(const std::string& out, int sig) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::FILE* o = std::freopen("/dev/null", "w", stdout);
    std::FILE* e = std::freopen("/dev/null", "w", stderr);
    (void)o;
    (void)e;
    // --no-trace: with traces, 1e5 s is refused up front by the memory budget.
    ::execl(AWQUAD_BIN, AWQUAD_BIN, "paper", "--set", "simulation.duration=100000", "--no-trace",
            "--out", out.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Wait until awquad has installed its handler for `sig` (bit sig-1 of SigCgt in
  // /proc/PID/status), so a slow start (sanitizers, a loaded machine) cannot turn the test
  // into "killed by the default action"; then give the run a moment to be mid-simulation.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < deadline) {
    std::ifstream st("/proc/" + std::to_string(pid) + "/status");
    unsigned long long caught = 0;
    for (std::string line; std::getline(st, line);)
      if (line.rfind("SigCgt:", 0) == 0) caught = std::stoull(line.substr(7), nullptr, 16);
    if (caught & (1ull << (sig - 1))) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ::kill(pid, sig);
  int wstatus = 0;
  ::waitpid(pid, &wstatus, 0);
  return wstatus;
}

TEST(Cli, InterruptedRunLeavesNoOutput) {
  const std::string out = temp_dir("sigint");
  for (int sig : {SIGINT, SIGTERM}) {
    const int wstatus = interrupted_paper_run(out, sig);
    ASSERT_TRUE(WIFEXITED(wstatus)) << "killed by the signal instead of stopping cleanly";
    EXPECT_EQ(WEXITSTATUS(wstatus), 1);
    if (fs::exists(out))
      for (const auto& f : fs::recursive_directory_iterator(out))
        ADD_FAILURE() << "left behind: " << f.path();
  }
  fs::remove_all(out);
}

using awquad::test::listing;
std::string slurp(const std::string& path) { return awquad::test::read_text(path); }

TEST(Cli, ARerunReplacesTheWholeSet) {
  // A second run in the same --out leaves exactly its own files (plus the user's): the
  // traces of the first run do not survive beside a summary that no longer describes them.
  const std::string out = temp_dir("rerun");
  const std::vector<std::string> base = {"paper", "--set", "simulation.duration=0.3",
                                         "--no-figures", "-q", "--out", out};
  std::vector<std::string> first = base;
  first.push_back("--trace-every=10");
  ASSERT_EQ(run(first).status, 0);
  EXPECT_TRUE(fs::exists(out + "/case1_no_saturation/trace.csv"));
  std::ofstream(out + "/my_notes.txt") << "kept";
  std::vector<std::string> second = base;
  second.push_back("--no-trace");
  ASSERT_EQ(run(second).status, 0);
  EXPECT_EQ(listing(out), (std::vector<std::string>{"awquad-manifest.txt", "my_notes.txt",
                                                    "scenario.toml", "summary.json", "table.csv",
                                                    "table.md"}));
  fs::remove_all(out);
}

TEST(Cli, AnInterruptedRerunKeepsThePreviousResult) {
  const std::string out = temp_dir("keep");
  ASSERT_EQ(run({"paper", "--set", "simulation.duration=0.3", "--no-figures", "-q",
                 "--trace-every=10", "--out", out})
                .status,
            0);
  const std::vector<std::string> before = listing(out);
  const std::string summary = slurp(out + "/summary.json");
  const int wstatus = interrupted_paper_run(out, SIGINT);
  ASSERT_TRUE(WIFEXITED(wstatus));
  EXPECT_EQ(WEXITSTATUS(wstatus), 1);
  EXPECT_EQ(listing(out), before);
  EXPECT_EQ(slurp(out + "/summary.json"), summary);
  fs::remove_all(out);
}

// ---- What a new user hits first ----

bool has(const std::string& text, const std::string& fragment) {
  return text.find(fragment) != std::string::npos;
}

TEST(Cli, AnUnknownCommandIsNamedWithTheNearestOrTheList) {
  Result r = run({"papr"});
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(has(r.err, "awquad: error: unknown command 'papr'; did you mean 'paper'?\n")) << r.err;
  r = run({"fly"});
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(has(r.err, "awquad: error: unknown command 'fly'; the commands are: paper, run, "
                         "compare, design, scenario, report, sweep, course, merge, bench\n"))
      << r.err;
  r = run({});
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(has(r.err, "awquad: error: a command is required: paper, run,")) << r.err;
}

// An executable on PATH (for the tools --video needs).
bool on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  for (std::string d; std::getline(dirs, d, ':');)
    if (!d.empty() && ::access((d + "/" + name).c_str(), X_OK) == 0) return true;
  return false;
}

TEST(Cli, CourseFamilyNamesTheOptionAndTheNearestFamily) {
  const std::string out = temp_dir("family");
  const Result r = run({"course", "--family", "forrest", "--count", "2", "--out", out});
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(has(r.err, "awquad: error: --family = \"forrest\": expected one of \"forest\"")) << r.err;
  EXPECT_TRUE(has(r.err, "did you mean \"forest\"?")) << r.err;
  EXPECT_FALSE(has(r.err, "--set")) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST(Cli, SeedRangeIsStated) {
  const std::string out = temp_dir("seed");
  Result r = run({"course", "--seed", "18446744073709551615", "--out", out});
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(has(r.err, "--seed: Value 18446744073709551615 not in range 0 to 9223372036854775807"))
      << r.err;
  r = run({"paper", "--set", "course.seed=18446744073709551615", "--out", out});
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(has(r.err, "course.seed: expected an integer seed in 0 .. 9223372036854775807, found "
                         "18446744073709551615 (too large)"))
      << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST(Cli, VideoWithoutFigures) {
  if (!on_path("ffmpeg") || !on_path("gnuplot")) GTEST_SKIP() << "needs ffmpeg and gnuplot";
  const std::string out = temp_dir("video_nofig");
  const std::string mp4 = temp_dir("video_nofig_mp4") + ".mp4";
  const Result r = run({"paper", "--set", "simulation.duration=1", "--no-figures", "--video", mp4,
                        "--out", out, "-q"});
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(has(r.err, "no traces")) << r.err;
  EXPECT_TRUE(fs::exists(mp4) && fs::file_size(mp4) > 1000) << r.err;
  EXPECT_FALSE(fs::exists(out + "/report.html"));
  fs::remove_all(out);
  fs::remove(mp4);
}

TEST(Cli, OptionErrorsHaveThePrefixAndExit2) {
  Result r = run({"run", "x.toml", "--otu", "d"});
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(has(r.err, "awquad: error: unknown option '--otu' for 'awquad run'; did you mean "
                         "'--out'?\nRun 'awquad run --help' for its options.\n"))
      << r.err;
  r = run({"paper", "--no-such-option"});
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(has(r.err, "awquad: error: unknown option '--no-such-option' for 'awquad paper'\n"))
      << r.err;
  r = run({"paper", "--trace-every", "0"});
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind("awquad: error: --trace-every: ", 0), 0u) << r.err;
  r = run({"paper", "surplus"});
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(has(r.err, "awquad: error: unexpected argument 'surplus' for 'awquad paper'")) << r.err;
}

TEST(Cli, HelpShowsTheDefaults) {
  const Result r = run({"paper", "--help"});
  EXPECT_EQ(r.status, 0);
  EXPECT_TRUE(has(r.out, "--out TEXT=out/paper")) << r.out;
  EXPECT_TRUE(has(r.out, "=csv")) << r.out;
  EXPECT_FALSE(has(r.out, "=[]")) << r.out;  // empty lists show no default
}

TEST(Cli, ADesignOptionErrorNamesTheOption) {
  const Result r = run({"design", "--fix-K-omega-attitude", "-1", "--out", temp_dir("design")});
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(has(r.err, "--fix-K-omega-attitude")) << r.err;
  EXPECT_FALSE(has(r.err, "GainDesignRequest")) << r.err;
}

TEST(Cli, CaseAndCasesTogetherAreAConflict) {
  const std::string out = temp_dir("case_cases");
  const Result r = run({"run", std::string(AWQUAD_SOURCE_DIR) + "/scenarios/paper.toml", "--case", "1",
                        "--cases", "2,3", "--no-trace", "-q", "--out", out});
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(has(r.err, "awquad: error: --case excludes --cases: give one of them")) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST(Cli, NoTraceSaysWhatItDrops) {
  const std::string out = temp_dir("no_trace");
  const std::vector<std::string> base = {"paper", "--set", "simulation.duration=0.2", "--no-trace",
                                         "-q", "--out", out};
  Result r = run(base);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(has(r.err, "awquad: warning: --no-trace: no figures and no report.html")) << r.err;
  std::vector<std::string> quiet = base;
  quiet.push_back("--no-figures");
  r = run(quiet);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(has(r.err, "--no-trace")) << r.err;
  std::vector<std::string> mat = quiet;
  mat.push_back("--format=mat");
  r = run(mat);
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(has(r.err, "awquad: error: --format mat writes the traces")) << r.err;
  fs::remove_all(out);
}

TEST(Cli, TraceColumnsSelectsAtRecordTime) {
  const std::string out = temp_dir("trace_columns");
  const std::vector<std::string> base = {"paper", "--set", "simulation.duration=0.3", "--no-figures",
                                         "-q"};
  const auto with = [&](std::vector<std::string> extra, const std::string& tag) {
    std::vector<std::string> args = base;
    args.insert(args.end(), extra.begin(), extra.end());
    args.push_back("--out");
    args.push_back(out + "/" + tag);
    return run(args);
  };
  const std::string trace = "/case2_saturation_no_awc/trace.csv";
  ASSERT_EQ(with({}, "default").status, 0);
  // Every column (by "all", or by listing every group) is today's file byte for byte.
  ASSERT_EQ(with({"--trace-columns", "all"}, "all").status, 0);
  ASSERT_EQ(with({"--trace-columns",
                  "time,state,commands,applied,rotors,wind,guidance,reference,awc,regimes"},
                 "groups").status, 0);
  const std::string full = awquad::test::read_text(out + "/default" + trace);
  EXPECT_EQ(awquad::test::read_text(out + "/all" + trace), full);
  EXPECT_EQ(awquad::test::read_text(out + "/groups" + trace), full);
  // Names and groups, in any order: t first, then the chosen columns in file order.
  Result r = with({"--trace-columns", "w1,awc ,tau2_cmd"}, "some");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string some = awquad::test::read_text(out + "/some" + trace);
  EXPECT_EQ(some.substr(0, some.find('\n')),
            "t,tau2_cmd,w1,T_nom,tau1_nom,tau2_nom,tau3_nom,T_beta,tau1_beta,tau2_beta,tau3_beta,T_A,"
            "tau1_A,tau2_A,tau3_A,Dz_T,Dz_tau1,Dz_tau2,Dz_tau3,T_model");
  EXPECT_EQ(std::count(some.begin(), some.end(), '\n'), std::count(full.begin(), full.end(), '\n'));
  // An unknown name is a usage error before any work, with the nearest name.
  r = with({"--trace-columns", "state,rotor"}, "bad");
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(has(r.err, "awquad: error: --trace-columns = \"state,rotor\": unknown column or group "
                         "\"rotor\"")) << r.err;
  EXPECT_TRUE(has(r.err, "did you mean \"rotors\"?")) << r.err;
  EXPECT_FALSE(fs::exists(out + "/bad"));
  r = with({"--trace-columns", "state", "--no-trace"}, "bad");
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(has(r.err, "--trace-columns selects the columns of the trace files: drop --no-trace")) << r.err;
  fs::remove_all(out);
}

TEST(Cli, RunsOfDifferentScenariosDoNotShareTheDefaultOut) {
  // `awquad run A.toml` then `awquad run B.toml`, both without --out: B does not replace A's
  // outputs (the default is out/<scenario name>/); `awquad paper` keeps out/paper/.
  const std::string dir = temp_dir("default_out");
  fs::create_directories(dir);
  for (const std::string name : {"alpha", "beta"})
    std::ofstream(dir + "/" + name + ".toml")
        << "[scenario]\nname = \"" << name << "\"\n[simulation]\nduration = 0.2\n";
  for (const std::string name : {"alpha", "beta"}) {
    const Result r = run({"run", name + ".toml", "--case", "1", "--no-figures", "-q"}, dir);
    ASSERT_EQ(r.status, 0) << r.err;
  }
  EXPECT_TRUE(fs::exists(dir + "/out/alpha/summary.json"));
  EXPECT_TRUE(fs::exists(dir + "/out/alpha/case1_no_saturation/trace.csv"));
  EXPECT_TRUE(fs::exists(dir + "/out/beta/summary.json"));
  const Result p = run({"paper", "--set", "simulation.duration=0.2", "--set", "scenario.name=gamma",
                        "--no-trace", "--no-figures", "-q"},
                       dir);
  ASSERT_EQ(p.status, 0) << p.err;
  EXPECT_TRUE(fs::exists(dir + "/out/paper/summary.json"));
  fs::remove_all(dir);
}

}  // namespace
