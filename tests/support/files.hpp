#pragma once
/// @file File helpers shared by the test executables (header-only).
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace awquad::test {

/// The whole file as bytes ("" when it cannot be opened).
inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// TMPDIR/awquad_<prefix>_<pid>_<name>, removed if it exists (not created). The pid keeps
/// parallel ctest processes apart.
inline std::filesystem::path fresh_temp_path(const std::string& prefix, const std::string& name) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() /
                                  ("awquad_" + prefix + "_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(d);
  return d;
}

/// Every entry below d (files and directories), relative and sorted.
inline std::vector<std::string> listing(const std::filesystem::path& d) {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(d))
    out.push_back(std::filesystem::relative(e.path(), d).string());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace awquad::test
