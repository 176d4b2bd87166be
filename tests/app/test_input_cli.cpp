// Input robustness at the command line: in-range values that used to abort, the
// memory budget, the thread cap, non-regular and oversized input files, prompt interrupts
// while reading the input, and checks that used to come only after the simulation.
//
// Every child runs in its own session (setsid) under a deadline; whatever is left in that
// session afterwards is killed, so a regression cannot hang or fork without end.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <fstream>
#include <optional>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "support/exec.hpp"
#include "support/files.hpp"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct Child {
  int status = -1;        ///< exit status, 128 + signal, or -1 on the deadline
  std::string err;        ///< stderr
  double seconds = 0.0;   ///< wall time to exit
  int max_threads = 0;    ///< most threads seen in /proc/PID/status while it ran
};

struct Options {
  double deadline_s = 60.0;
  std::vector<std::pair<std::string, std::string>> env;
  double signal_after_s = -1.0;  ///< > 0: SIGINT this long after the handler is installed
};

Options opts(double deadline_s, std::vector<std::pair<std::string, std::string>> env = {},
             double signal_after_s = -1.0) {
  Options o;
  o.deadline_s = deadline_s;
  o.env = std::move(env);
  o.signal_after_s = signal_after_s;
  return o;
}

bool handler_installed(pid_t pid, int sig) {
  std::ifstream st("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(st, line);)
    if (line.rfind("SigCgt:", 0) == 0) return (std::stoull(line.substr(7), nullptr, 16) >> (sig - 1)) & 1;
  return false;
}

int threads_of(pid_t pid) {
  std::ifstream st("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(st, line);)
    if (line.rfind("Threads:", 0) == 0) return std::stoi(line.substr(8));
  return 0;
}

Child run(const std::vector<std::string>& args, const Options& o = {}) {
  const std::string err_path = awquad::test::fresh_temp_path("input_cli", "stderr.txt").string();
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setsid();
    for (const auto& [k, v] : o.env) ::setenv(k.c_str(), v.c_str(), 1);
    awquad::test::exec_with_stderr(AWQUAD_BIN, args, err_path);
  }
  Child c;
  const auto t0 = Clock::now();
  std::optional<Clock::time_point> armed;
  bool signalled = false, timed_out = false;
  int wstatus = 0;
  while (true) {
    const pid_t w = ::waitpid(pid, &wstatus, WNOHANG);
    if (w == pid) break;
    const double t = std::chrono::duration<double>(Clock::now() - t0).count();
    if (t > o.deadline_s) {
      ::kill(-pid, SIGKILL);
      ::waitpid(pid, &wstatus, 0);
      timed_out = true;
      break;
    }
    c.max_threads = std::max(c.max_threads, threads_of(pid));
    if (o.signal_after_s > 0 && !signalled) {
      if (!armed && handler_installed(pid, SIGINT)) armed = Clock::now();
      if (armed && std::chrono::duration<double>(Clock::now() - *armed).count() >= o.signal_after_s) {
        ::kill(pid, SIGINT);
        signalled = true;
        c.seconds = 0.0;
        armed = Clock::now();  // from now on: the time to react
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(-pid, SIGKILL);  // anything left in the child's session
  if (!timed_out) c.status = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : 128 + WTERMSIG(wstatus);
  c.seconds = std::chrono::duration<double>(Clock::now() - (signalled ? *armed : t0)).count();
  c.err = awquad::test::read_text(err_path);
  fs::remove(err_path);
  return c;
}

std::string temp(const std::string& name) {
  return awquad::test::fresh_temp_path("input_cli", name).string();
}

TEST(InputCli, InRangeDesignValuesNoLongerAbort) {
  // Aborted in assess_solution's eigenvalue check (the solver diverged).
  Child c = run({"paper", "--set", "design.gains=design", "--set", "design.fixed_K_omega_thrust=1e6",
                 "--no-trace", "-q", "--out", temp("design_paper")});
  EXPECT_EQ(c.status, 2) << c.err;
  EXPECT_NE(c.err.find("--set design.fixed_K_omega_thrust=1e6: design.fixed_K_omega_thrust = 1000000: "
                       "expected a value in [0.001, 10]"),
            std::string::npos) << c.err;
  for (const std::vector<std::string>& bad :
       {std::vector<std::string>{"--margin", "1e10"}, {"--fix-K-omega-attitude", "1e20"},
        {"--fix-K-omega-thrust", "1e6"}, {"--fix-K-omega-attitude", "-1"}}) {
    std::vector<std::string> args = {"design", "--out", temp("design")};
    args.insert(args.end(), bad.begin(), bad.end());
    c = run(args);
    EXPECT_EQ(c.status, 2) << bad[0] << " " << bad[1] << "\n" << c.err;
    EXPECT_NE(c.err.find(bad[0]), std::string::npos) << c.err;
  }
  // In range but infeasible: a clear failure (exit 1), not an abort.
  c = run({"design", "--margin", "50", "--out", temp("design_margin")});
  EXPECT_EQ(c.status, 1) << c.err;
  fs::remove_all(temp("design_margin"));
}

TEST(InputCli, ARunOverTheMemoryBudgetIsRefusedUpFront) {
  const std::string out = temp("budget");
  Child c = run({"paper", "--set", "simulation.duration=100000", "-q", "--out", out}, opts(30.0));
  EXPECT_EQ(c.status, 2) << c.err;
  EXPECT_LT(c.seconds, 20.0);
  EXPECT_NE(c.err.find("memory budget"), std::string::npos) << c.err;
  EXPECT_NE(c.err.find("--no-trace"), std::string::npos) << c.err;
  EXPECT_FALSE(fs::exists(out));
  // Figures need the whole trace in memory (trace files alone are streamed and not counted).
  c = run({"paper", "--set", "simulation.duration=1", "-q", "--out", out},
          opts(60.0, {{"AWQUAD_MEMORY_BUDGET", "1M"}}));
  EXPECT_EQ(c.status, 2) << c.err;
  EXPECT_NE(c.err.find("more than the memory budget of 1 MiB"), std::string::npos) << c.err;
  c = run({"paper", "-q", "--out", out}, opts(60.0, {{"AWQUAD_MEMORY_BUDGET", "plenty"}}));
  EXPECT_EQ(c.status, 2) << c.err;
  EXPECT_NE(c.err.find("AWQUAD_MEMORY_BUDGET"), std::string::npos) << c.err;
  // A sweep that would hold too many rows.
  c = run({"sweep", "--param", "wind.magnitude=uniform(0,3)", "--random", "100000000", "-q",
           "--no-plots", "--out", out}, opts(30.0));
  EXPECT_EQ(c.status, 2) << c.err;
  EXPECT_NE(c.err.find("the sweep would hold"), std::string::npos) << c.err;
  fs::remove_all(out);
}

TEST(InputCli, CasesRunOnAtMostJobsThreads) {
  const std::string file = temp("many_cases.toml");
  {
    std::ofstream f(file);
    f << "[simulation]\nduration = 1.0\n";
    for (int i = 0; i < 60; ++i) f << "[[cases]]\nname = \"c" << i << "\"\nsaturation = true\nawc = true\n";
  }
  const std::string out = temp("many_cases");
  const Child c = run({"run", file, "--jobs", "2", "--no-figures", "--trace-every", "100", "-q", "--out", out},
                      opts(120.0));
  EXPECT_EQ(c.status, 0) << c.err;
  EXPECT_LE(c.max_threads, 6) << "60 cases on --jobs 2";
  EXPECT_TRUE(fs::exists(out + "/c59/trace.csv"));
  fs::remove_all(out);
  fs::remove(file);
}

TEST(InputCli, InputsThatAreNotRegularFilesAreRefused) {
  const std::string fifo = temp("fifo.toml");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (const std::string& path : {std::string("/tmp"), std::string("/proc/self/mem"),
                                  std::string("/dev/zero"), fifo}) {
    const Child c = run({"run", path, "--no-trace", "-q", "--out", temp("nf")}, opts(20.0));
    EXPECT_EQ(c.status, 2) << path << "\n" << c.err;
    EXPECT_NE(c.err.find("cannot read the scenario file"), std::string::npos) << c.err;
  }
  Child c = run({"sweep", "--study", "/tmp", "-q", "--out", temp("nf")}, opts(20.0));
  EXPECT_EQ(c.status, 2) << c.err;
  EXPECT_NE(c.err.find("/tmp: cannot read the study file: it is a directory"), std::string::npos) << c.err;
  // A shard directory whose results.csv is a FIFO.
  const std::string shard = temp("fifo_shard");
  c = run({"sweep", "--param", "wind.magnitude=0:1:1", "--cases", "1", "--set",
           "simulation.duration=0.1", "--no-plots", "-q", "--out", shard},
          opts(20.0));
  ASSERT_EQ(c.status, 0) << c.err;
  fs::remove(shard + "/results.csv");
  ASSERT_EQ(::mkfifo((shard + "/results.csv").c_str(), 0600), 0);
  c = run({"merge", shard, "--out", temp("fifo_merged")}, opts(20.0));
  EXPECT_EQ(c.status, 2) << c.err;
  EXPECT_NE(c.err.find("results.csv: cannot read the results.csv: it is not a regular file"),
            std::string::npos) << c.err;
  fs::remove_all(shard);
  fs::remove(fifo);
}

TEST(InputCli, SigintDuringALongParseEndsAtOnce) {
  // ~20 MB of keys: seconds of parsing, which has no stop points.
  const std::string file = temp("slow.toml");
  {
    std::ofstream f(file);
    f << "[scenario]\n";
    for (int i = 0; i < 1000000; ++i) f << "k" << i << " = " << i << ".5\n";
  }
  const std::string out = temp("slow_out");
  const Child c = run({"run", file, "--no-trace", "-q", "--out", out}, opts(60.0, {}, 0.3));
  EXPECT_EQ(c.status, 1) << c.err;
  EXPECT_NE(c.err.find("interrupted by signal 2 while reading the input"), std::string::npos) << c.err;
  EXPECT_LT(c.seconds, 1.0) << "time from SIGINT to exit";
  EXPECT_FALSE(fs::exists(out));
  fs::remove(file);
}

TEST(InputCli, SigintDuringAHugeRandomPlanEndsAtOnce) {
  const std::string out = temp("plan_out");
  const Child c = run({"sweep", "--param", "wind.magnitude=uniform(0,3)", "--random", "1000000",
                       "--jobs", "1", "-q", "--no-plots", "--out", out},
                      opts(60.0, {{"AWQUAD_MEMORY_BUDGET", "64G"}}, 0.5));
  EXPECT_EQ(c.status, 1) << c.err;
  EXPECT_NE(c.err.find("interrupted by signal 2 while reading the input"), std::string::npos) << c.err;
  EXPECT_LT(c.seconds, 1.0) << "time from SIGINT to exit";
  EXPECT_FALSE(fs::exists(out));
}

TEST(InputCli, ChecksThatCameAfterTheSimulationComeFirst) {
  // An --out that cannot be created: before the 1e5 s run, not after it.
  Child c = run({"paper", "--no-trace", "-q", "--set", "simulation.duration=100000", "--out", "/dev/full"},
                opts(30.0));
  EXPECT_EQ(c.status, 1) << c.err;
  EXPECT_LT(c.seconds, 20.0);
  for (const std::string cmd : {"paper", "run", "compare", "sweep", "merge", "design"}) {
    std::vector<std::string> args = {cmd};
    if (cmd == "run" || cmd == "compare") args.push_back(std::string(AWQUAD_SOURCE_DIR) + "/scenarios/paper.toml");
    if (cmd == "merge") args.push_back("somewhere");
    args.insert(args.end(), {"--out", ""});
    c = run(args, opts(30.0));
    EXPECT_EQ(c.status, 2) << cmd << "\n" << c.err;
    EXPECT_NE(c.err.find("--out: expected a directory, found an empty string"), std::string::npos) << c.err;
  }
  c = run({"run", std::string(AWQUAD_SOURCE_DIR) + "/scenarios/paper.toml", "--cases", "1,1", "--no-trace",
           "-q", "--out", temp("twice")});
  EXPECT_EQ(c.status, 2) << c.err;
  EXPECT_NE(c.err.find("--cases: case \"case1_no_saturation\" is given twice"), std::string::npos) << c.err;
  c = run({"compare", std::string(AWQUAD_SOURCE_DIR) + "/scenarios/paper.toml", "--cases",
           "case2_saturation_no_awc,2", "--no-trace", "-q", "--out", temp("twice")});
  EXPECT_EQ(c.status, 2) << c.err;
}

TEST(InputCli, EchoedUserTextIsShortAndEscaped) {
  const std::string file = temp("long_key.toml");
  std::ofstream(file) << "[wind]\n" << std::string(10'000'000, 'k') << " = 1\n";
  Child c = run({"run", file, "--no-trace", "-q", "--out", temp("long")});
  EXPECT_EQ(c.status, 2);
  EXPECT_LT(c.err.size(), 4000u);
  EXPECT_NE(c.err.find("(10000005 bytes)"), std::string::npos) << c.err.substr(0, 400);
  std::ofstream(file) << "[[cases]]\nname = \"a\\u0000b\"\n[[cases]]\nname = \"a\\u0000b\"\n";
  c = run({"run", file, "--no-trace", "-q", "--out", temp("long")});
  EXPECT_EQ(c.status, 2);
  // The NUL is shown escaped and the message goes on past it (the safe-name rule fires first).
  EXPECT_NE(c.err.find("cases[0].name = \"a\\0b\": expected a name of the characters"),
            std::string::npos) << c.err;
  fs::remove(file);
}

TEST(InputCli, SetTakesTheKeySyntaxOfSweepParam) {
  const std::string out = temp("set_index");
  for (const std::string cmd : {"paper", "run", "compare"}) {
    std::vector<std::string> args = {cmd};
    if (cmd != "paper") args.push_back(std::string(AWQUAD_SOURCE_DIR) + "/scenarios/paper.toml");
    args.insert(args.end(), {"--set", "obstacles[0].radius=0.25", "--set", "simulation.duration=0.2",
                             "--no-trace", "-q", "--out", out});
    const Child c = run(args);
    ASSERT_EQ(c.status, 0) << cmd << "\n" << c.err;
    const std::string toml = awquad::test::read_text(out + "/scenario.toml");
    EXPECT_NE(toml.find("radius = 0.25"), std::string::npos) << cmd;
    fs::remove_all(out);
  }
}

}  // namespace
