#pragma once
/// A scratch folder for the CLI tests that run awquad as a user would: `home/` and `tmp/`
/// inside it stand for HOME and TMPDIR, and the folder is removed with the object.
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "support/files.hpp"

namespace awquad::test {

struct CliSandbox {
  using Env = std::vector<std::pair<std::string, std::string>>;
  std::filesystem::path root;

  /// A fresh folder under fresh_temp_path(`suite`, `name`), with home/ and tmp/.
  CliSandbox(const std::string& suite, const std::string& name) : root(fresh_temp_path(suite, name)) {
    std::filesystem::create_directories(root / "home");
    std::filesystem::create_directories(root / "tmp");
  }
  ~CliSandbox() { std::filesystem::remove_all(root); }
  CliSandbox(const CliSandbox&) = delete;
  CliSandbox& operator=(const CliSandbox&) = delete;

  /// Writes root/`name`; `executable`: rwx for the owner (a stand-in program).
  std::filesystem::path file(const std::string& name, const std::string& text,
                             bool executable = false) const {
    std::ofstream(root / name, std::ios::binary) << text;
    if (executable) std::filesystem::permissions(root / name, std::filesystem::perms::owner_all);
    return root / name;
  }
  /// HOME and TMPDIR inside the sandbox, then `more`.
  Env env(Env more = {}) const {
    more.insert(more.begin(), {{"HOME", (root / "home").string()}, {"TMPDIR", (root / "tmp").string()}});
    return more;
  }
};

}  // namespace awquad::test
