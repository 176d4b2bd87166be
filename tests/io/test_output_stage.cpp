// io::OutputStage: the all-or-nothing output set (docs/trace.md, "Output directory").
#include "awquad/io/output_stage.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <set>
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
    // Beside the directory, so that the commit can swap the two (output_stage.hpp).
    EXPECT_EQ(fs::path(s.staging()).parent_path(), fs::canonical(d).parent_path());
    // No commit: the destructor discards the set.
  }
  EXPECT_FALSE(fs::exists(d)) << "the directory it made is removed again when empty";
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

TEST(OutputStage, AFailedCommitLeavesTheOldSetAndTheUsersFiles) {
  const fs::path d = fresh_dir("failed");
  {
    OutputStage s(d.string(), "summary.json");
    s.write("table.md", "old");
    s.write("summary.json", "old");
    s.commit();
  }
  fs::create_directories(d / "trace.csv");  // the user's directory where the new set has a file
  std::ofstream(d / "trace.csv" / "x") << "mine";
  {
    OutputStage s(d.string(), "summary.json");
    s.write("table.md", "new");
    s.write("trace.csv", "new");
    s.write("summary.json", "new");
    EXPECT_THROW(s.commit(), OutputError);
  }
  EXPECT_EQ(slurp(d / "summary.json"), "old");
  EXPECT_EQ(slurp(d / "table.md"), "old");
  EXPECT_EQ(slurp(d / "trace.csv" / "x"), "mine");
  for (const auto& e : fs::directory_iterator(d.parent_path()))
    EXPECT_EQ(e.path().filename().string().find("." + d.filename().string() + ".awquad-staging-"),
              std::string::npos);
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
  EXPECT_FALSE(fs::exists(d));
  fs::remove_all(d);
}

TEST(OutputStage, OrphanedStagingOfADeadProcessIsRemoved) {
  const fs::path d = fresh_dir("orphan");
  fs::create_directories(d);
  const std::string prefix = "." + d.filename().string() + ".awquad-staging-";
  // pid_max is at most 2^22 on Linux: this pid cannot exist.
  const fs::path orphan = d.parent_path() / (prefix + "99999999-0");
  const fs::path alive = d.parent_path() / (prefix + std::to_string(::getppid()) + "-0");
  const fs::path users = d.parent_path() / (prefix + "99999999-1");  // no token: not awquad's
  for (const auto& p : {orphan, alive, users}) fs::create_directories(p);
  std::ofstream(orphan / ".awquad-staging") << "";
  std::ofstream(alive / ".awquad-staging") << "";
  std::ofstream(orphan / "table.md") << "t";
  std::ofstream(users / "mine.txt") << "mine";
  { OutputStage s(d.string(), "summary.json"); }
  EXPECT_FALSE(fs::exists(orphan));
  EXPECT_TRUE(fs::exists(alive)) << "a live process's staging must be left alone";
  EXPECT_TRUE(fs::exists(users / "mine.txt")) << "a directory without awquad's token is not awquad's";
  fs::remove_all(alive);
  fs::remove_all(users);
  fs::remove_all(d);
}

// A case named like a staging folder was removed by the next run. A folder of
// that name inside DIR is the user's now (case names cannot start with '.'), and is kept.
TEST(OutputStage, AUserFolderNamedLikeAStagingFolderIsKept) {
  const fs::path d = fresh_dir("staging_name");
  fs::create_directories(d / ".awquad-staging-999999-0");
  std::ofstream(d / ".awquad-staging-999999-0" / "trace.csv") << "mine";
  for (int k = 0; k < 2; ++k) {
    OutputStage s(d.string(), "summary.json");
    s.write("summary.json", "{}");
    s.commit();
  }
  EXPECT_EQ(slurp(d / ".awquad-staging-999999-0" / "trace.csv"), "mine");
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

// The manifest was one name per line, so a name holding a newline listed the
// user's notes.txt, which the next run deleted. A manifest of the old format (or any entry
// not understood) now lists nothing; entries are length-prefixed.
TEST(OutputStage, AManifestOfTheOldFormatDeletesNothing) {
  const fs::path d = fresh_dir("v1");
  fs::create_directories(d);
  std::ofstream(d / "awquad-manifest.txt") << "# awquad: the files of the last set\nnotes.txt\nx/trace.csv\n";
  std::ofstream(d / "notes.txt") << "mine";
  {
    OutputStage s(d.string(), "summary.json");
    s.write("summary.json", "{}");
    s.commit();
  }
  EXPECT_EQ(slurp(d / "notes.txt"), "mine");
  fs::remove_all(d);
}

TEST(OutputStage, ManifestEntriesAreLengthPrefixedAndReadStrictly) {
  using awquad::io::manifest_text;
  using awquad::io::read_manifest_strict;
  const fs::path d = fresh_dir("manifest");
  fs::create_directories(d);
  const std::vector<std::string> files = {"a b/c#d.txt", "case1/trace.csv", "x:y", "summary.json"};
  std::ofstream(d / "awquad-manifest.txt") << manifest_text(files);
  EXPECT_EQ(read_manifest(d.string()), files);
  awquad::io::add_to_manifest(d.string(), {"report.html", "case1/trace.csv"});
  EXPECT_EQ(read_manifest(d.string()).back(), "report.html");
  EXPECT_EQ(read_manifest(d.string()).size(), 5u);
  const std::string header = manifest_text({});
  for (const std::string bad :
       {"13:../escape.txt\n", "11:/etc/passwd\n", "9:a/../../b\n", "4:a\nb\n\n", "3:ab\n",
        "x:abc\n", "03:abc\n", "5:abc\n", "27:.awquad-staging-1-0/x.csv\n", "1:a\n1:a\n",
        "19:awquad-manifest.txt\n", "3:./a\n"}) {
    std::ofstream(d / "awquad-manifest.txt", std::ios::trunc) << header + bad;
    EXPECT_FALSE(read_manifest_strict(d.string())) << bad;
    const std::string before = slurp(d / "awquad-manifest.txt");
    awquad::io::add_to_manifest(d.string(), {"report.html"});
    EXPECT_EQ(slurp(d / "awquad-manifest.txt"), before) << "a manifest not understood is left alone";
  }
  fs::remove_all(d);
}

namespace {

/// Commits the set of the kill test: table.md, case<a>/ and case<b>/trace.csv, summary.json,
/// each holding `v` ("old": cases 1 and 2, "new": cases 1 and 3).
void commit_set(const fs::path& d, const std::string& v, int a, int b) {
  OutputStage s(d.string(), "summary.json");
  for (const std::string& f : {std::string("table.md"), "case" + std::to_string(a) + "/trace.csv",
                              "case" + std::to_string(b) + "/trace.csv", std::string("summary.json")})
    s.write(f, v);
  s.commit();
}
void write_old_set(const fs::path& d) { commit_set(d, "old", 1, 2); }
void commit_new_set(const fs::path& d) { commit_set(d, "new", 1, 3); }
const std::vector<std::string> kOld = {"awquad-manifest.txt", "case1", "case1/trace.csv", "case2",
                                       "case2/trace.csv", "summary.json", "table.md"};
const std::vector<std::string> kNew = {"awquad-manifest.txt", "case1", "case1/trace.csv", "case3",
                                       "case3/trace.csv", "summary.json", "table.md"};

/// "old" or "new" when d holds exactly that complete set (and the user's files), else what
/// is wrong. Stray tokens of a killed commit are allowed (the next stage removes them).
std::string which_set(const fs::path& d) {
  std::vector<std::string> l;
  for (const auto& f : listing(d))
    if (f != ".awquad-retired" && f != ".awquad-staging" && f != "notes.txt" && f != "mine" &&
        f != "mine/x.txt" && f != "case1/user.txt")
      l.push_back(f);
  if (slurp(d / "notes.txt") != "mine" || slurp(d / "mine/x.txt") != "mine" ||
      slurp(d / "case1/user.txt") != "mine")
    return "the user's files were touched";
  const std::string v = slurp(d / "summary.json");
  const auto& expect = v == "old" ? kOld : kNew;
  if (l != expect) {
    std::string s = "mixed listing:";
    for (const auto& f : l) s += " " + f;
    return s;
  }
  for (const char* f : {"table.md", "case1/trace.csv"})
    if (slurp(d / f) != v) return std::string("mixed content in ") + f;
  return v;
}

}  // namespace

// SIGKILL during the commit lost the previous result (the old summary.json went
// first). Now a kill after any step of the commit leaves the complete old or new set.
TEST(OutputStage, AKillAtAnyStepOfTheCommitLeavesTheOldOrTheNewSet) {
  bool finished = false;
  std::set<std::string> seen;
  for (int k = 1; k < 100 && !finished; ++k) {
    const fs::path d = fresh_dir("kill_" + std::to_string(k));
    write_old_set(d);
    std::ofstream(d / "notes.txt") << "mine";
    fs::create_directories(d / "mine");
    std::ofstream(d / "mine" / "x.txt") << "mine";
    std::ofstream(d / "case1" / "user.txt") << "mine";
    const pid_t pid = ::fork();
    if (pid == 0) {
      awquad::io::detail::set_commit_kill_step(k);
      try {
        commit_new_set(d);
      } catch (...) {
        ::_exit(3);
      }
      ::_exit(0);
    }
    int st = 0;
    ::waitpid(pid, &st, 0);
    ASSERT_TRUE(WIFEXITED(st) ? WEXITSTATUS(st) == 0 : WTERMSIG(st) == SIGKILL) << "k = " << k;
    finished = WIFEXITED(st);
    const std::string now = which_set(d);
    EXPECT_TRUE(now == "old" || now == "new") << "killed after step " << k << ": " << now;
    seen.insert(now);
    { OutputStage cleanup(d.string(), "summary.json"); }  // the next run cleans up after the kill
    const std::string after = which_set(d);
    EXPECT_EQ(after, now) << "k = " << k;
    for (const auto& f : listing(d))
      EXPECT_TRUE(f.find(".awquad-") == std::string::npos) << "k = " << k << ": left " << f;
    for (const auto& e : fs::directory_iterator(d.parent_path()))
      EXPECT_EQ(e.path().filename().string().find("." + d.filename().string() + ".awquad-"),
                std::string::npos)
          << "k = " << k;
    fs::remove_all(d);
  }
  EXPECT_TRUE(finished);
  EXPECT_TRUE(seen.count("old") && seen.count("new")) << "both sides of the swap were hit";
}

// Two runs into one directory could mix their files. The directory is locked:
// a second process fails at once.
TEST(OutputStage, ASecondProcessCannotWriteIntoALockedDirectory) {
  const fs::path d = fresh_dir("lock");
  const pid_t holder = ::fork();
  if (holder == 0) {
    awquad::io::OutputLock lock(d.string());
    { OutputStage same_process(d.string(), "summary.json"); }  // shares its process's lock
    std::ofstream(d / "locked") << "";
    ::pause();
    ::_exit(0);
  }
  for (int i = 0; i < 1000 && !fs::exists(d / "locked"); ++i) ::usleep(10000);
  try {
    OutputStage other(d.string(), "summary.json");
    ADD_FAILURE() << "a second process got the lock";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("another awquad process is writing"), std::string::npos)
        << e.what();
  }
  ::kill(holder, SIGKILL);
  ::waitpid(holder, nullptr, 0);
  { OutputStage after(d.string(), "summary.json"); }  // free again
  fs::remove_all(d);
}

// The first set written into a directory that held only the user's files (e.g. a sweep's
// results.partial) has no previous manifest. A kill after the swap left that old directory
// beside DIR for good (.DIR.awquad-staging-PID-N/, "cannot tell awquad's files from the
// user's"). Now the next OutputLock on DIR (any command) finishes the clean-up: every file of
// the old directory is the user's, and is kept in DIR.
TEST(OutputStage, AKillAfterTheFirstSwapIsCleanedUpByTheNextLock) {
  bool finished = false;
  int killed_after_swap = 0;
  for (int k = 1; k < 100 && !finished; ++k) {
    const fs::path d = fresh_dir("first_kill_" + std::to_string(k));
    fs::create_directories(d / "mine");
    std::ofstream(d / "results.partial") << "rows";
    std::ofstream(d / "mine" / "x.txt") << "mine";
    const pid_t pid = ::fork();
    if (pid == 0) {
      awquad::io::detail::set_commit_kill_step(k);
      try {
        OutputStage s(d.string(), "summary.json");
        s.write("table.md", "new");
        s.write("summary.json", "new");
        s.commit();
      } catch (...) {
        ::_exit(3);
      }
      ::_exit(0);
    }
    int st = 0;
    ::waitpid(pid, &st, 0);
    ASSERT_TRUE(WIFEXITED(st) ? WEXITSTATUS(st) == 0 : WTERMSIG(st) == SIGKILL) << "k = " << k;
    finished = WIFEXITED(st);
    killed_after_swap += !finished && slurp(d / "summary.json") == "new";
    { const awquad::io::OutputLock lock(d.string()); }  // e.g. `awquad report DIR`
    for (const auto& e : fs::directory_iterator(d.parent_path()))
      EXPECT_EQ(e.path().filename().string().find("." + d.filename().string() + ".awquad-"),
                std::string::npos)
          << "k = " << k << ": left " << e.path();
    for (const auto& f : listing(d))
      EXPECT_EQ(f.find(".awquad-"), std::string::npos) << "k = " << k << ": left " << f;
    EXPECT_EQ(slurp(d / "results.partial"), "rows") << "k = " << k;
    EXPECT_EQ(slurp(d / "mine" / "x.txt"), "mine") << "k = " << k;
    fs::remove_all(d);
  }
  EXPECT_TRUE(finished);
  EXPECT_GT(killed_after_swap, 0) << "some kill fell after the swap";
}

// A FIFO named awquad-manifest.txt made the next run hang (the manifest was opened for
// reading without O_NONBLOCK); a link of that name was followed. Neither is a manifest now.
// The child has 20 s (SIGALRM) so that a regression fails instead of hanging.
TEST(OutputStage, AManifestThatIsAFifoOrALinkIsNoManifestAndNothingHangs) {
  const fs::path d = fresh_dir("manifest_fifo");
  fs::create_directories(d);
  ASSERT_EQ(::mkfifo((d / "awquad-manifest.txt").c_str(), 0644), 0);
  std::ofstream(d / "notes.txt") << "mine";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::alarm(20);
    try {
      if (awquad::io::read_manifest_strict(d.string())) ::_exit(4);
      OutputStage s(d.string(), "summary.json");
      s.write("summary.json", "{}");
      s.commit();
    } catch (...) {
      ::_exit(3);
    }
    ::_exit(0);
  }
  int st = 0;
  ::waitpid(pid, &st, 0);
  ASSERT_TRUE(WIFEXITED(st)) << "killed by signal " << WTERMSIG(st) << " (14: it hung)";
  EXPECT_EQ(WEXITSTATUS(st), 0);
  EXPECT_EQ(slurp(d / "notes.txt"), "mine");
  EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(d / "awquad-manifest.txt")));
  fs::remove_all(d);

  // A link to a file that holds a valid manifest: not read (it would make awquad remove the
  // files it lists).
  const fs::path e = fresh_dir("manifest_link");
  fs::create_directories(e);
  const fs::path other = fresh_dir("manifest_link_target");
  fs::create_directories(other);
  std::ofstream(other / "awquad-manifest.txt") << awquad::io::manifest_text({"notes.txt"});
  fs::create_symlink(other / "awquad-manifest.txt", e / "awquad-manifest.txt");
  EXPECT_FALSE(awquad::io::read_manifest_strict(e.string()).has_value());
  fs::remove_all(e);
  fs::remove_all(other);
}

// The token files (.awquad-staging, .awquad-retired) were created with O_TRUNC through
// whatever had their name. A link planted there is replaced; its target keeps its bytes.
TEST(OutputStage, APlantedTokenLinkIsNeverWrittenThrough) {
  const fs::path d = fresh_dir("token_link");
  const fs::path victim = fresh_dir("token_victim");
  fs::create_directories(victim);
  std::ofstream(victim / "v.txt") << "precious";
  {
    OutputStage s(d.string(), "summary.json");
    s.write("summary.json", "{}");
    fs::create_symlink(victim / "v.txt", d / ".awquad-retired");  // after the lock's clean-up
    s.commit();
  }
  EXPECT_EQ(slurp(victim / "v.txt"), "precious");
  EXPECT_EQ(listing(d), (std::vector<std::string>{"awquad-manifest.txt", "summary.json"}));
  fs::remove_all(d);
  fs::remove_all(victim);
}
