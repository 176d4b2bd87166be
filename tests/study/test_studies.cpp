// The shipped studies (studies/*.toml) and the sweep/merge command line, run through the
// awquad binary as documented, at a tiny size (2 samples, 2 s of simulated time).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <thread>
#include <fstream>
#include <sstream>

#include "awquad/plot/process.hpp"
#include "awquad/study/outputs.hpp"
#include "awquad/study/row_journal.hpp"
#include "awquad/study/sweep.hpp"
#include "awquad/study/table.hpp"
#include "support/files.hpp"

#ifndef AWQUAD_BIN
#define AWQUAD_BIN ""
#endif

using namespace awquad;
using namespace awquad::study;
namespace fs = std::filesystem;

namespace {

const fs::path kSource = AWQUAD_SOURCE_DIR;

std::string read(const fs::path& p) { return awquad::test::read_text(p); }

fs::path temp_dir(const std::string& name) {
  const fs::path d = awquad::test::fresh_temp_path("test_studies", name);
  fs::create_directories(d);
  return d;
}

std::string sh_quote(const std::string& s) {
  std::string out = "'";
  for (const char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

/// Runs awquad with the arguments; returns the exit status; output goes to log.
int run_awquad(const std::vector<std::string>& args, const fs::path& log) {
  std::string cmd = sh_quote(AWQUAD_BIN);
  for (const auto& a : args) cmd += " " + sh_quote(a);
  cmd += " > " + sh_quote(log.string()) + " 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::vector<std::vector<std::string>> csv_rows(const fs::path& p) {
  std::vector<std::vector<std::string>> rows;
  for (const auto& r : csv_records(read(p))) rows.push_back(split_csv_line(r));
  return rows;
}

class ShippedStudy : public ::testing::TestWithParam<std::string> {};

}  // namespace

TEST(ShippedStudies, EveryStudyFileIsTested) {
  // Study files are the TOML files with a [study] table (studies/ may hold other scenarios).
  std::vector<std::string> found;
  for (const auto& e : fs::directory_iterator(kSource / "studies"))
    if (e.path().extension() == ".toml" && read(e.path()).find("\n[study]") != std::string::npos)
      found.push_back(e.path().stem().string());
  std::sort(found.begin(), found.end());
  EXPECT_EQ(found, (std::vector<std::string>{"K_a", "K_abar", "course_forest", "gust_direction", "gust_magnitude"}));
}

// Runs the study's documented command with its swept key shrunk to its two end values.
TEST_P(ShippedStudy, RunsAtATinySizeAndWritesItsTable) {
  ASSERT_STRNE(AWQUAD_BIN, "") << "built without the awquad binary";
  const fs::path file = kSource / "studies" / (GetParam() + ".toml");
  const StudyDefinition def = read_study_file(file.string());
  EXPECT_EQ(def.name, GetParam());
  ASSERT_EQ(def.params.size(), 1u);
  const ParamSpec p = parse_param(def.params[0]);
  ASSERT_EQ(p.kind, ParamSpec::Kind::Range);
  ASSERT_GE(p.values.size(), 10u) << "the shipped size";
  const std::string first = value_text(p.values.front()), last = value_text(p.values.back());
  const fs::path dir = temp_dir(GetParam());
  const std::string shrink = p.key + "=" + first + ":" + value_text(Value(std::stod(last) - std::stod(first))) + ":" + last;
  ASSERT_EQ(run_awquad({"sweep", "--study", file.string(), "--param", shrink, "--set",
                    "simulation.duration=2", "--out", (dir / "out").string(), "--no-plots",
                    "--progress", "lines"},
                   dir / "log.txt"),
            0)
      << read(dir / "log.txt");

  const auto rows = csv_rows(dir / "out/results.csv");
  ASSERT_EQ(rows.size(), 1u + 2u * 3u) << "header + 2 samples x 3 cases";
  EXPECT_EQ(rows[0][1], p.key);
  EXPECT_EQ(rows[0][2], "case");
  const std::size_t outcome = 6, distance = 7, end_time = 8;
  EXPECT_EQ(rows[0][outcome], "outcome");
  for (std::size_t r = 1; r < rows.size(); ++r) {
    EXPECT_EQ(rows[r][0], std::to_string((r - 1) / 3));
    EXPECT_EQ(std::stod(rows[r][1]), std::stod(r <= 3 ? first : last));
    EXPECT_GT(std::stod(rows[r][distance]), 0.0);
    const std::string& o = rows[r][outcome];
    // A run ends at the duration unless it ends early (a fault, or arrival with stop_at_arrival).
    if (o == "timeout") {
      EXPECT_EQ(rows[r][end_time], "2");
    }
    EXPECT_LE(std::stod(rows[r][end_time]), 2.0);
    EXPECT_TRUE(o == "arrived" || o == "timeout" || o == "collision" || o == "diverged" || o == "flipped") << o;
  }
  // The study's fixed settings are recorded with the run.
  const std::string toml = read(dir / "out/sweep.toml");
  for (const auto& s : def.sets) EXPECT_NE(toml.find(s), std::string::npos) << s;
  EXPECT_NE(read(dir / "log.txt").find("6/6 runs"), std::string::npos) << read(dir / "log.txt");
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Studies, ShippedStudy,
                         ::testing::Values("gust_magnitude", "gust_direction", "K_a", "K_abar", "course_forest"));

TEST(SweepCommand, ShardsMergeToTheUnshardedResultAndPlotsAreMade) {
  ASSERT_STRNE(AWQUAD_BIN, "");
  const fs::path dir = temp_dir("cli");
  const std::vector<std::string> common = {
      "sweep", (kSource / "scenarios/paper.toml").string(), "--param", "wind.magnitude=0:1:2",
      "--param", "wind.azimuth_deg=0:90:90", "--set", "simulation.duration=1", "--cases", "2,3",
      "-q"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = common;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  ASSERT_EQ(run_awquad(with({"--out", (dir / "full").string(), "--jobs", "2"}), dir / "log0.txt"), 0)
      << read(dir / "log0.txt");
  ASSERT_EQ(run_awquad(with({"--out", (dir / "s0").string(), "--shard", "0/2", "--jobs", "1"}), dir / "log1.txt"), 0);
  ASSERT_EQ(run_awquad(with({"--out", (dir / "s1").string(), "--shard", "1/2"}), dir / "log2.txt"), 0);
  EXPECT_FALSE(fs::exists(dir / "s0/plots.gp")) << "shards make no plots";
  // Incomplete set: refused with exit status 2 and a message.
  EXPECT_EQ(run_awquad({"merge", (dir / "s1").string(), "--out", (dir / "bad").string()}, dir / "log3.txt"), 2);
  EXPECT_NE(read(dir / "log3.txt").find("missing shard(s) 0/2"), std::string::npos) << read(dir / "log3.txt");
  EXPECT_FALSE(fs::exists(dir / "bad/results.csv"));
  ASSERT_EQ(run_awquad({"merge", (dir / "s1").string(), (dir / "s0").string(), "--out",
                    (dir / "merged").string()},
                   dir / "log4.txt"),
            0)
      << read(dir / "log4.txt");
  EXPECT_EQ(read(dir / "merged/results.csv"), read(dir / "full/results.csv"));
  EXPECT_EQ(read(dir / "merged/sweep.toml"), read(dir / "full/sweep.toml"));
  EXPECT_EQ(csv_rows(dir / "full/results.csv").size(), 1u + 6u * 2u);
  // Plots (when gnuplot is installed), with the script kept beside them.
  EXPECT_TRUE(fs::exists(dir / "full/plots.gp"));
  if (!plot::find_executable("gnuplot").empty()) {
    for (const char* f : {"distance_vs_wind.magnitude.png", "outcome_vs_wind.magnitude.png",
                          "distance_vs_wind.azimuth_deg.png", "outcome_vs_wind.azimuth_deg.png"}) {
      EXPECT_TRUE(fs::exists(dir / "full" / f)) << f;
      EXPECT_TRUE(fs::exists(dir / "merged" / f)) << f;
    }
  }
  fs::remove_all(dir);
}

TEST(SweepCommand, BadParamIsRejectedBeforeAnyWork) {
  ASSERT_STRNE(AWQUAD_BIN, "");
  const fs::path dir = temp_dir("bad");
  EXPECT_EQ(run_awquad({"sweep", "--param", "wind.magnitud=0:1:3", "--out", (dir / "o").string()}, dir / "log.txt"), 2);
  const std::string log = read(dir / "log.txt");
  EXPECT_NE(log.find("did you mean \"magnitude\""), std::string::npos) << log;
  EXPECT_EQ(log.find("runs"), std::string::npos) << "no run started: " << log;
  EXPECT_FALSE(fs::exists(dir / "o"));
  EXPECT_EQ(run_awquad({"sweep", "--param", "wind.magnitude=3:1:0", "--out", (dir / "o").string()}, dir / "log2.txt"), 2);
  EXPECT_NE(read(dir / "log2.txt").find("START 3 > STOP 0"), std::string::npos);
  EXPECT_EQ(run_awquad({"sweep", "--param", "wind.magnitude=0:0:3", "--out", (dir / "o").string()}, dir / "log3.txt"), 2);
  EXPECT_NE(read(dir / "log3.txt").find("STEP is 0"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "o"));
  fs::remove_all(dir);
}

// A sweep killed with SIGKILL mid-way keeps its finished rows (OUT/results.partial); `--resume`
// runs the rest and writes a results.csv byte-identical to an uninterrupted run's.
TEST(SweepCommand, AKilledSweepResumesToTheSameResults) {
  ASSERT_STRNE(AWQUAD_BIN, "") << "built without the awquad binary";
  const fs::path dir = temp_dir("resume");
  const std::vector<std::string> sweep = {"sweep", "--param", "wind.magnitude=0:0.25:3", "--cases", "3",
                                          "--set", "simulation.duration=4", "-j", "1", "--no-plots",
                                          "-q"};
  const auto with_out = [&](const fs::path& out, std::vector<std::string> extra = {}) {
    std::vector<std::string> a = sweep;
    a.push_back("--out");
    a.push_back(out.string());
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  ASSERT_EQ(run_awquad(with_out(dir / "whole"), dir / "whole.log"), 0) << read(dir / "whole.log");
  const std::string want = read(dir / "whole" / "results.csv");

  // The child in its own session, under a deadline; the whole session is killed.
  const fs::path out = dir / "killed";
  const fs::path partial = out / kRowJournalName;
  const std::vector<std::string> args = with_out(out);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::setsid();
    std::vector<char*> argv;
    std::string bin = AWQUAD_BIN;
    argv.push_back(bin.data());
    std::vector<std::string> copy = args;
    for (auto& s : copy) argv.push_back(s.data());
    argv.push_back(nullptr);
    std::freopen("/dev/null", "w", stderr);
    ::execv(bin.c_str(), argv.data());
    ::_exit(127);
  }
  // Kill it once it has 3 rows on disk (13 runs in all).
  const auto records = [&] {
    const std::string t = fs::exists(partial) ? read(partial) : std::string();
    return t.empty() ? 0L : static_cast<long>(std::count(t.begin(), t.end(), '\n')) - 1;
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (records() < 3 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ::kill(-pid, SIGKILL);
  int wstatus = 0;
  ::waitpid(pid, &wstatus, 0);
  ASSERT_TRUE(WIFSIGNALED(wstatus)) << "the sweep ended before it was killed";
  const long kept = records();
  ASSERT_GE(kept, 3);
  ASSERT_LT(kept, 13);
  EXPECT_FALSE(fs::exists(out / "results.csv"));

  ASSERT_EQ(run_awquad(with_out(out, {"--resume"}), dir / "resume.log"), 0) << read(dir / "resume.log");
  EXPECT_EQ(read(out / "results.csv"), want);
  EXPECT_FALSE(fs::exists(partial)) << "the journal is removed once the results are complete";
  fs::remove_all(dir);
}
