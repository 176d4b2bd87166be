// io::OutputStage: the all-or-nothing output set (docs/trace.md, "Output directory").
#include "awquad/io/output_stage.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "awquad/io/outputs.hpp"
#include "support/files.hpp"

namespace fs = std::filesystem;
using awquad::io::OutputError;
using awquad::io::OutputStage;
using awquad::io::read_manifest;

namespace {

using awquad::test::listing;

fs::path fresh_dir(const std::string& name) { return awquad::test::fresh_temp_path("test_stage", name); }
std::string slurp(const fs::path& p) { return awquad::test::read_text(p); }

}  // namespace

TEST(OutputStage, NothingReachesTheDirectoryBeforeCommit) {
  const fs::path d = fresh_dir("before");
  {
    OutputStage s(d.string(), "summary.json");
    s.write("table.md", "t");
    s.write("case1/trace.csv", "x");
    s.write("summary.json", "{}");
    EXPECT_TRUE(fs::exists(fs::path(s.staging()) / "case1/trace.csv"));
    EXPECT_EQ(fs::path(s.staging()).parent_path(), d);
    // No commit: the destructor discards the set.
  }
  EXPECT_TRUE(listing(d).empty()) << "left: " << listing(d).front();
  fs::remove_all(d);
}

TEST(OutputStage, CommitMovesTheSetWritesTheManifestAndRemovesTheStaging) {
  const fs::path d = fresh_dir("commit");
  OutputStage s(d.string(), "summary.json");
  s.write("table.md", "t");
  s.write("case1/trace.csv", "x");
  // Another writer (gnuplot, matio) may write into the staging directory directly.
  awquad::io::write_file_atomic(s.staging() + "/results.mat", "m");
  s.write("summary.json", "{}");
  const std::vector<std::string> files = s.commit();
  EXPECT_EQ(files, (std::vector<std::string>{"case1/trace.csv", "results.mat", "table.md",
                                              "summary.json"}));
  EXPECT_EQ(listing(d), (std::vector<std::string>{"awquad-manifest.txt", "case1", "case1/trace.csv",
                                                  "results.mat", "summary.json", "table.md"}));
  EXPECT_EQ(slurp(d / "case1/trace.csv"), "x");
  EXPECT_EQ(read_manifest(d.string()), files);
  fs::remove_all(d);
}

TEST(OutputStage, ANewSetRemovesTheStaleFilesOfThePreviousOneButNotTheUsers) {
  const fs::path d = fresh_dir("stale");
  {
    OutputStage s(d.string(), "summary.json");
    s.write("case1/trace.csv", "old");
    s.write("case2/trace.csv", "old");
    s.write("figures/fig2.png", "old");
    s.write("summary.json", "old");
    s.commit();
  }
  std::ofstream(d / "notes.txt") << "mine";
  std::ofstream(d / "figures" / "mine.png") << "mine";
  {
    OutputStage s(d.string(), "summary.json");
    s.write("case1/trace.csv", "new");
    s.write("summary.json", "new");
    s.commit();
  }
  EXPECT_EQ(listing(d), (std::vector<std::string>{"awquad-manifest.txt", "case1",
                                                  "case1/trace.csv", "figures", "figures/mine.png",
                                                  "notes.txt", "summary.json"}));
  EXPECT_EQ(slurp(d / "case1/trace.csv"), "new");
  EXPECT_EQ(slurp(d / "summary.json"), "new");
  fs::remove_all(d);
}

TEST(OutputStage, AFailedCommitLeavesNoMarker) {
  // The previous marker goes first: a set that fails half-way never looks complete.
  const fs::path d = fresh_dir("failed");
  {
    OutputStage s(d.string(), "summary.json");
    s.write("table.md", "old");
    s.write("summary.json", "old");
    s.commit();
  }
  fs::create_directories(d / "trace.csv");  // a directory where the new set has a file
  std::ofstream(d / "trace.csv" / "x") << "blocks the rename";
  {
    OutputStage s(d.string(), "summary.json");
    s.write("table.md", "new");
    s.write("trace.csv", "new");
    s.write("summary.json", "new");
    EXPECT_THROW(s.commit(), OutputError);
  }
  EXPECT_FALSE(fs::exists(d / "summary.json"));
  for (const auto& e : fs::directory_iterator(d))
    EXPECT_EQ(e.path().filename().string().find(".awquad-staging-"), std::string::npos);
  fs::remove_all(d);
}

TEST(OutputStage, AStopRequestInterruptsWritesAndCommit) {
  const fs::path d = fresh_dir("stop");
  std::atomic<bool> stop{false};
  {
    OutputStage s(d.string(), "summary.json", &stop);
    s.write("table.md", "t");
    s.write("summary.json", "{}");
    stop = true;
    EXPECT_THROW(s.write("table.csv", "c"), OutputStage::Interrupted);
    EXPECT_THROW(s.commit(), OutputStage::Interrupted);
  }
  EXPECT_TRUE(listing(d).empty());
  fs::remove_all(d);
}

TEST(OutputStage, OrphanedStagingOfADeadProcessIsRemoved) {
  const fs::path d = fresh_dir("orphan");
  // pid_max is at most 2^22 on Linux: this pid cannot exist.
  const fs::path orphan = d / ".awquad-staging-99999999-0";
  const fs::path alive = d / (".awquad-staging-" + std::to_string(::getppid()) + "-0");
  fs::create_directories(orphan);
  fs::create_directories(alive);
  std::ofstream(orphan / "table.md") << "t";
  { OutputStage s(d.string(), "summary.json"); }
  EXPECT_FALSE(fs::exists(orphan));
  EXPECT_TRUE(fs::exists(alive)) << "a live process's staging must be left alone";
  fs::remove_all(d);
}

TEST(OutputStage, AFileWithoutTheHeaderIsNotAManifest) {
  // Someone else's file of that name lists nothing awquad may remove.
  const fs::path d = fresh_dir("foreign");
  fs::create_directories(d);
  std::ofstream(d / "awquad-manifest.txt") << "notes.txt\n";
  std::ofstream(d / "notes.txt") << "mine";
  EXPECT_TRUE(read_manifest(d.string()).empty());
  {
    OutputStage s(d.string(), "summary.json");
    s.write("summary.json", "{}");
    s.commit();
  }
  EXPECT_TRUE(fs::exists(d / "notes.txt"));
  fs::remove_all(d);
}

TEST(OutputStage, ManifestIgnoresPathsOutsideTheDirectory) {
  const fs::path d = fresh_dir("manifest");
  fs::create_directories(d);
  std::ofstream(d / "awquad-manifest.txt")
      << "# awquad: header\nok.txt\n../escape.txt\n/etc/passwd\na/../../b\n";
  EXPECT_EQ(read_manifest(d.string()), std::vector<std::string>{"ok.txt"});
  awquad::io::add_to_manifest(d.string(), {"report.html", "ok.txt"});
  EXPECT_EQ(read_manifest(d.string()), (std::vector<std::string>{"ok.txt", "report.html"}));
  fs::remove_all(d);
}
