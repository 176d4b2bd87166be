// Writing single files (io/outputs.hpp): write_file_atomic, install_file and the check of a
// user-named output path never write through a link or over a special file, and leave no
// temporary file behind (docs/trace.md, "Output directory").
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "awquad/io/outputs.hpp"
#include "awquad/math/error.hpp"
#include "support/files.hpp"

namespace fs = std::filesystem;
using awquad::InputError;
using awquad::io::OutputError;
using awquad::test::listing;
using awquad::test::read_text;

namespace {

fs::path fresh(const std::string& name) {
  const fs::path d = awquad::test::fresh_temp_path("test_write", name);
  fs::create_directories(d);
  return d;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(WriteFileAtomic, ReplacesAFileOrALinkNeverTheLinksTarget) {
  const fs::path d = fresh("link");
  std::ofstream(d / "victim.txt") << "precious";
  fs::create_symlink(d / "victim.txt", d / "out.csv");
  awquad::io::write_file_atomic((d / "out.csv").string(), "new");
  EXPECT_FALSE(fs::is_symlink(d / "out.csv"));
  EXPECT_EQ(read_text(d / "out.csv"), "new");
  EXPECT_EQ(read_text(d / "victim.txt"), "precious");
  awquad::io::write_file_atomic((d / "out.csv").string(), "newer");
  EXPECT_EQ(read_text(d / "out.csv"), "newer");
  EXPECT_EQ(listing(d), (std::vector<std::string>{"out.csv", "victim.txt"}));
  fs::remove_all(d);
}

// A FIFO (or device) there was replaced by the file: rename() does not look at what it
// replaces. It is refused now, left as it was, and no temporary file stays.
TEST(WriteFileAtomic, RefusesADirectoryAFifoOrADeviceAndLeavesNoTemporaryFile) {
  const fs::path d = fresh("special");
  fs::create_directories(d / "dir");
  ASSERT_EQ(::mkfifo((d / "fifo").c_str(), 0644), 0);
  std::vector<std::pair<std::string, std::string>> cases = {{"dir", "is a directory"},
                                                            {"fifo", "is a FIFO"}};
  if (::geteuid() == 0) {
    ASSERT_EQ(::mknod((d / "node").c_str(), S_IFCHR | 0600, makedev(1, 3)), 0);
    cases.push_back({"node", "is a character device"});
  }
  for (const auto& [name, why] : cases) {
    const std::string msg =
        error_of([&] { awquad::io::write_file_atomic((d / name).string(), "x"); });
    EXPECT_NE(msg.find((d / name).string() + ": " + why), std::string::npos) << name << ": " << msg;
    EXPECT_THROW(awquad::io::write_file_atomic((d / name).string(), "x"), OutputError);
  }
  EXPECT_TRUE(fs::is_directory(fs::symlink_status(d / "dir")));
  EXPECT_TRUE(fs::is_fifo(fs::symlink_status(d / "fifo")));
  if (::geteuid() == 0) {
    EXPECT_TRUE(fs::is_character_file(fs::symlink_status(d / "node")));
  }
  std::vector<std::string> want = {"dir", "fifo"};
  if (::geteuid() == 0) want.push_back("node");
  EXPECT_EQ(listing(d), want);
  fs::remove_all(d);
}

TEST(InstallFile, MovesTheFileAndRefusesSpecialTargetsWithoutLeavingIt) {
  const fs::path d = fresh("install");
  fs::create_directories(d / "work");
  std::ofstream(d / "work" / "video.mp4") << "MP4";
  std::ofstream(d / "victim.mp4") << "mine";
  fs::create_symlink(d / "victim.mp4", d / "link.mp4");
  awquad::io::install_file((d / "work" / "video.mp4").string(), (d / "link.mp4").string());
  EXPECT_EQ(read_text(d / "link.mp4"), "MP4");
  EXPECT_FALSE(fs::is_symlink(d / "link.mp4"));
  EXPECT_EQ(read_text(d / "victim.mp4"), "mine");
  EXPECT_FALSE(fs::exists(d / "work" / "video.mp4"));

  fs::create_directories(d / "viddir");
  std::ofstream(d / "work" / "video.mp4") << "MP4";
  EXPECT_THROW(
      awquad::io::install_file((d / "work" / "video.mp4").string(), (d / "viddir").string()),
      OutputError);
  EXPECT_FALSE(fs::exists(d / "work" / "video.mp4")) << "the source is gone on failure too";
  EXPECT_TRUE(fs::is_empty(d / "viddir"));
  EXPECT_EQ(listing(d), (std::vector<std::string>{"link.mp4", "victim.mp4", "viddir", "work"}));
  fs::remove_all(d);
}

TEST(CheckOutputFilePath, NamesTheOptionThePathAndWhatIsThere) {
  const fs::path d = fresh("check");
  fs::create_directories(d / "dir");
  ASSERT_EQ(::mkfifo((d / "fifo").c_str(), 0644), 0);
  std::ofstream(d / "file.mp4") << "old";
  fs::create_symlink(d / "file.mp4", d / "link.mp4");
  fs::create_symlink(d / "dir", d / "dirlink");
  fs::create_symlink(d / "nothing", d / "dangling.mp4");
  const auto check = [&](const std::string& p) {
    awquad::io::check_output_file_path(p, "--video");
  };
  for (const std::string ok : {"file.mp4", "link.mp4", "dangling.mp4", "new.mp4"})
    EXPECT_NO_THROW(check((d / ok).string())) << ok;
  const std::vector<std::pair<std::string, std::string>> bad = {{"dir", "is a directory"},
                                                                {"dir/", "is a directory"},
                                                                {"dirlink", "is a directory"},
                                                                {"fifo", "is a FIFO"},
                                                                {"no/x.mp4", "the directory"}};
  for (const auto& [p, why] : bad) {
    const std::string msg = error_of([&] { check((d / p).string()); });
    EXPECT_NE(msg.find("--video " + (d / p).string() + ": " + why), std::string::npos) << msg;
    EXPECT_THROW(check((d / p).string()), InputError);
  }
  EXPECT_THROW(check(""), InputError);
  fs::remove_all(d);
}

TEST(ScratchDir, IsFreshPrivateAndRemovedWithItsContent) {
  const fs::path d = fresh("scratch");
  std::string path;
  {
    const awquad::io::ScratchDir a((d / "results.mat").string()), b((d / "results.mat").string());
    path = a.path();
    EXPECT_NE(a.path(), b.path());
    EXPECT_EQ(fs::path(a.path()).parent_path(), d);
    EXPECT_EQ(fs::path(a.path()).filename().string().rfind(".results.mat.awquad-tmp-", 0), 0u);
    EXPECT_EQ(fs::status(a.path()).permissions() & fs::perms::all, fs::perms::owner_all);
    std::ofstream(fs::path(a.path()) / "x") << "x";
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_TRUE(fs::is_empty(d));
  fs::remove_all(d);
}
