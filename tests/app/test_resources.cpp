// Resources of a run: no crash on a full disk, no child left behind when awquad is killed, no
// run that writes or allocates past its budget. Every awquad runs in its own process session
// (support/session.hpp) inside a scratch folder; whatever it leaves there is killed.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "awquad/io/disk_budget.hpp"
#include "awquad/io/scenario_file.hpp"
#include "awquad/run/memory_plan.hpp"
#include "support/files.hpp"
#include "support/sandbox.hpp"
#include "support/session.hpp"

namespace {

namespace fs = std::filesystem;
using awquad::test::read_text;
using awquad::test::run_in_session;
using awquad::test::session_members;
using awquad::test::SessionResult;

struct Scratch : awquad::test::CliSandbox {
  explicit Scratch(const std::string& name) : CliSandbox("resources", name) {}
  SessionResult awquad(std::vector<std::string> args, double limit_s = 120,
                       std::vector<std::pair<std::string, std::string>> more_env = {}) const {
    args.insert(args.begin(), AWQUAD_BIN);
    return run_in_session(args, limit_s, env(std::move(more_env)), root.string());
  }
};

/// A child's exit status and peak resident memory.
struct Measured {
  int status = -1;
  long max_rss_kib = 0;
  std::string err;
};

/// Runs argv in its own session (as run_in_session) and measures its peak RSS (wait4).
Measured run_measured(const std::vector<std::string>& argv_in, const Scratch& sc,
                      const std::vector<std::pair<std::string, std::string>>& more_env,
                      double limit_s) {
  std::vector<std::string> args = argv_in;
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const auto env = sc.env(more_env);
  const fs::path err_path = sc.root / "measured.err";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setsid();
    for (const auto& [k, v] : env) ::setenv(k.c_str(), v.c_str(), 1);
    if (::chdir(sc.root.c_str()) != 0) ::_exit(127);
    if (!std::freopen(err_path.c_str(), "w", stderr)) ::_exit(127);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  Measured m;
  int st = 0;
  rusage ru{};
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(limit_s);
  while (::wait4(pid, &st, WNOHANG, &ru) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(-pid, SIGKILL);
      ::wait4(pid, &st, 0, &ru);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  for (pid_t p : session_members(pid)) ::kill(p, SIGKILL);
  m.status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  m.max_rss_kib = ru.ru_maxrss;
  m.err = read_text(err_path);
  return m;
}

std::string camera_scenario(int pixels) {
  return "[simulation]\nduration = 0.2\n[sensor]\nkind = \"depth_camera\"\ncolumns = " +
         std::to_string(pixels) + "\nrows = " + std::to_string(pixels) + "\n";
}

/// Bytes of the files below d.
std::uintmax_t tree_bytes(const fs::path& d) {
  std::uintmax_t n = 0;
  for (const auto& e : fs::recursive_directory_iterator(d))
    if (e.is_regular_file()) n += e.file_size();
  return n;
}

}  // namespace

// Killed with SIGKILL while gnuplot draws the figures, awquad leaves no process behind: its
// children die with it (a stand-in gnuplot that only waits marks when it runs).
TEST(Resources, SigkillLeavesNoChildBehind) {
  const Scratch sc("pdeathsig");
  const fs::path mark = sc.root / "gnuplot_started";
  const fs::path fake = sc.file(
      "gnuplot", "#!/bin/sh\necho started > \"" + mark.string() + "\"\nexec sleep 120\n", true);
  std::vector<std::string> args = {AWQUAD_BIN, "paper", "--set", "simulation.duration=0.3",
                                   "-q",       "--out", "out"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const auto env = sc.env({{"AWQUAD_GNUPLOT", fake.string()}});
  const fs::path err_path = sc.root / "awquad.err";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setsid();
    for (const auto& [k, v] : env) ::setenv(k.c_str(), v.c_str(), 1);
    if (::chdir(sc.root.c_str()) != 0 || !std::freopen(err_path.c_str(), "w", stderr)) ::_exit(127);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ASSERT_GT(pid, 0);
  bool started = false;
  for (int i = 0; i < 3000 && !started; ++i) {  // up to 5 minutes on a loaded machine
    started = fs::exists(mark);
    int st = 0;
    if (!started && ::waitpid(pid, &st, WNOHANG) == pid) break;
    if (!started) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (started) std::this_thread::sleep_for(std::chrono::milliseconds(200));  // past the exec
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  ASSERT_TRUE(started) << "the stand-in gnuplot never ran\n" << read_text(err_path);
  // The death signal is delivered at once; allow the children a moment to go.
  std::vector<pid_t> left = session_members(pid);
  for (int i = 0; i < 100 && !left.empty(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    left = session_members(pid);
  }
  EXPECT_TRUE(left.empty()) << left.size() << " process(es) of the session outlived awquad";
  for (pid_t p : left) ::kill(p, SIGKILL);
}

// A trace.h5 that cannot be written (the file-size limit gives EFBIG, as a full disk gives
// ENOSPC) is an output error: exit 1 with the file named, no crash at exit, and the previous
// output of --out left as it was.
TEST(Resources, Hdf5TraceOnAFullDiskFailsCleanly) {
  const Scratch sc("hdf5full");
  sc.file("s.toml", "[simulation]\nduration = 3.0\n");
  const std::vector<std::string> run = {"run",          "s.toml", "--trace-format", "hdf5",
                                        "--no-figures", "-q",     "--out",          "out",
                                        "--cases",      "1"};
  const auto first = sc.awquad(run, 300);
  ASSERT_EQ(first.status, 0) << first.err;
  const std::string summary = read_text(sc.root / "out" / "summary.json");
  ASSERT_FALSE(summary.empty());
  const auto before = awquad::test::listing(sc.root / "out");
  // Files of at most 64 KiB (ulimit -f counts 512-byte blocks in dash, 1024 in bash: either
  // is far below the trace of 3 s at 1 kHz), SIGXFSZ ignored so that a write fails with EFBIG.
  std::vector<std::string> limited = {
      "/bin/sh", "-c", "ulimit -f 128 && trap '' XFSZ && exec \"$0\" \"$@\"", AWQUAD_BIN};
  limited.insert(limited.end(), run.begin(), run.end());
  // Every time: no state is carried from one failure to the next.
  for (int i = 0; i < 3; ++i) {
    const auto r = run_in_session(limited, 300, sc.env(), sc.root.string());
    EXPECT_FALSE(r.signalled) << "status " << r.status << "\n" << r.err;
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_NE(r.err.find("trace.h5"), std::string::npos) << r.err;
    EXPECT_EQ(r.leftover, 0);
  }
  EXPECT_EQ(read_text(sc.root / "out" / "summary.json"), summary);
  EXPECT_EQ(awquad::test::listing(sc.root / "out"), before);
}

// The memory budget counts the range sensor's buffers: a 2048 x 2048 depth camera (about half
// a GiB a case) is refused under a 100 MiB budget before anything is allocated, naming the
// sensor's keys (its peak memory stays within 64 MiB of a run with a 16 x 16 camera, the
// process's own size, which a sanitizer build makes about 100 MiB); a 1024 x 1024 camera that
// is accepted stays near its estimate.
TEST(Resources, TheMemoryBudgetCountsTheSensor) {
  const Scratch sc("sensor_memory");
  sc.file("cam16.toml", camera_scenario(16));
  const Measured small =
      run_measured({AWQUAD_BIN, "run", "cam16.toml", "--no-trace", "--no-figures", "-q", "--out",
                    "out16", "--cases", "1", "-j", "1"},
                   sc, {{"AWQUAD_MEMORY_BUDGET", "100M"}}, 120);
  ASSERT_EQ(small.status, 0) << small.err;
  sc.file("cam2048.toml", camera_scenario(2048));
  Measured m = run_measured({AWQUAD_BIN, "run", "cam2048.toml", "--no-trace", "--no-figures", "-q",
                             "--out", "out2048", "--cases", "1", "-j", "1"},
                            sc, {{"AWQUAD_MEMORY_BUDGET", "100M"}}, 120);
  EXPECT_EQ(m.status, 2) << m.err;
  EXPECT_NE(m.err.find("sensor.columns = 2048, sensor.rows = 2048"), std::string::npos) << m.err;
  EXPECT_NE(m.err.find("more than the memory budget of 100 MiB"), std::string::npos) << m.err;
  EXPECT_NE(m.err.find("AWQUAD_MEMORY_BUDGET"), std::string::npos) << m.err;
  EXPECT_LT(m.max_rss_kib, small.max_rss_kib + 64 * 1024)
      << "refused after allocating (a 16 x 16 camera's run: " << small.max_rss_kib << " KiB)";
  EXPECT_FALSE(fs::exists(sc.root / "out2048"));

  const fs::path cam = sc.file("cam1024.toml", camera_scenario(1024));
  awquad::run::RunMemoryPlan plan;
  plan.cases = 1;
  plan.record_trace = false;
  plan.csv = false;
  plan.jobs = 1;
  const double estimate_kib = static_cast<double>(awquad::run::run_memory_estimate(
                                  awquad::io::load_scenario(cam.string()), plan)) /
                              1024;
  m = run_measured({AWQUAD_BIN, "run", "cam1024.toml", "--no-trace", "--no-figures", "-q", "--out",
                    "out1024", "--cases", "1", "-j", "1"},
                   sc, {}, 300);
  ASSERT_EQ(m.status, 0) << m.err;
  // AddressSanitizer's redzones, shadow and quarantine add to every allocation.
#if defined(__SANITIZE_ADDRESS__)
  constexpr double kRssSlack = 3.0;
#else
  constexpr double kRssSlack = 1.5;
#endif
  EXPECT_LT(static_cast<double>(m.max_rss_kib), kRssSlack * estimate_kib)
      << "estimate " << estimate_kib << " KiB";
  EXPECT_GT(static_cast<double>(m.max_rss_kib), estimate_kib / 2)
      << "estimate " << estimate_kib << " KiB";
}

// A run whose trace files would pass the disk budget is refused before it writes anything,
// with the estimate, the budget and the knobs; an accepted run writes no more than its
// estimate; a sweep is checked as well.
TEST(Resources, TheDiskBudgetRefusesARunBeforeItWrites) {
  const Scratch sc("disk_budget");
  // 1 000 cases of 30 s at 1 kHz (about 40 MB of trace.csv each).
  std::string many = "[simulation]\nduration = 30.0\n";
  for (int i = 0; i < 1000; ++i)
    many += "[[cases]]\nname = \"c" + std::to_string(i) + "\"\nsaturation = true\nawc = true\n";
  sc.file("many.toml", many);
  const auto t0 = std::chrono::steady_clock::now();
  auto r = sc.awquad({"run", "many.toml", "--no-figures", "-q", "--out", "many_out"}, 120,
                     {{"AWQUAD_DISK_BUDGET", "1G"}, {"AWQUAD_MEMORY_BUDGET", "1T"}});
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 60.0);
  EXPECT_EQ(r.status, 2) << r.err;
  for (const char* frag :
       {"on disk", "1000 case(s)", "more than the disk budget of 1 GiB (AWQUAD_DISK_BUDGET)",
        "--trace-every", "--trace-columns", "--no-trace", "fewer cases", "AWQUAD_DISK_BUDGET="})
    EXPECT_NE(r.err.find(frag), std::string::npos) << frag << " in " << r.err;
  EXPECT_FALSE(fs::exists(sc.root / "many_out"));
  // A bad budget is an input error.
  r = sc.awquad({"run", "many.toml", "--no-figures", "-q", "--out", "many_out"}, 60,
                {{"AWQUAD_DISK_BUDGET", "half"}});
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("AWQUAD_DISK_BUDGET = \"half\""), std::string::npos) << r.err;

  // Accepted: the files written stay under the estimate (an upper bound for the traces).
  const fs::path one = sc.file("one.toml", "[simulation]\nduration = 5.0\n");
  for (const std::string format : {"csv", "hdf5", "both"}) {
    SCOPED_TRACE(format);
    awquad::io::RunDiskPlan plan;
    plan.cases = 3;
    plan.trace_csv = format != "hdf5";
    plan.trace_hdf5 = format != "csv";
    plan.trace_every = 2;
    plan.mat = true;
    const auto estimate =
        awquad::io::run_disk_estimate(awquad::io::load_scenario(one.string()), plan);
    const std::string out = "one_" + format;
    r = sc.awquad({"run", "one.toml", "--no-figures", "--format", "both", "--trace-format", format,
                   "--trace-every", "2", "-q", "--out", out},
                  300, {{"AWQUAD_DISK_BUDGET", std::to_string(estimate)}});
    ASSERT_EQ(r.status, 0) << r.err;
    const auto written = tree_bytes(sc.root / out);
    EXPECT_LE(written, estimate);
    EXPECT_GT(written, estimate / 3) << "estimate " << estimate;
    // One byte less than the estimate is refused.
    r = sc.awquad({"run", "one.toml", "--no-figures", "--format", "both", "--trace-format", format,
                   "--trace-every", "2", "-q", "--out", out + "_again"},
                  300, {{"AWQUAD_DISK_BUDGET", std::to_string(estimate - 1)}});
    EXPECT_EQ(r.status, 2) << r.err;
  }
  // A sweep of many runs.
  r = sc.awquad({"sweep", "--param", "wind.magnitude=uniform(0,3)", "--random", "2000", "-q",
                 "--no-plots", "--out", "sweep_out"},
                120, {{"AWQUAD_DISK_BUDGET", "1M"}});
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("awquad sweep: 6000 run(s) would write about"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("more than the disk budget of 1 MiB"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(sc.root / "sweep_out"));
}

// Without AWQUAD_DISK_BUDGET the budget is half of the space free on the file system of --out
// (a directory not made yet is measured at its nearest existing ancestor).
TEST(Resources, TheDefaultDiskBudgetIsHalfTheFreeSpace) {
  const Scratch sc("disk_default");
  ::unsetenv("AWQUAD_DISK_BUDGET");
  const std::string dir = (sc.root / "not" / "yet").string();
  const auto free_root = awquad::io::free_disk_bytes(sc.root.string());
  const auto free_dir = awquad::io::free_disk_bytes(dir);
  ASSERT_GT(free_root, 0u);
  EXPECT_NEAR(static_cast<double>(free_dir), static_cast<double>(free_root), 256.0 * (1 << 20));
  EXPECT_NEAR(static_cast<double>(awquad::io::disk_budget_bytes(dir)),
              0.5 * static_cast<double>(free_root), 256.0 * (1 << 20));
  ::setenv("AWQUAD_DISK_BUDGET", "3G", 1);
  EXPECT_EQ(awquad::io::disk_budget_bytes(dir), std::uint64_t{3} << 30);
  ::unsetenv("AWQUAD_DISK_BUDGET");
}

// A course that asks for more obstacles than the limit (density 5 over a 53 m x 53 m field) is
// refused at once, naming the key, the line and the limit, instead of placing for minutes.
TEST(Resources, ATooDenseCourseIsRefusedAtOnce) {
  const Scratch sc("course_limit");
  sc.file("far.toml",
          "[mission]\nstart = [0.0, 0.0, 3.0]\ngoal = [50.0, 50.0, 3.0]\n[course]\nenabled = "
          "true\ndensity = 5\n");
  const auto t0 = std::chrono::steady_clock::now();
  const auto r =
      sc.awquad({"run", "far.toml", "--no-trace", "--no-figures", "-q", "--out", "out"}, 60);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 20.0);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("far.toml:6:11: course.density = 5:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("asks for 14045 obstacles, more than the limit of 10000"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(sc.root / "out"));
}
