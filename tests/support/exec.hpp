#pragma once
/// @file Starting a program from a forked test child (header-only).
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

namespace awquad::test {

/// In a forked child: stderr to err_path, stdout to out_path, then execv(bin, bin + args);
/// _exit(127) if exec fails.
[[noreturn]] inline void exec_with_stderr(const std::string& bin, const std::vector<std::string>& args,
                                          const std::string& err_path,
                                          const std::string& out_path = "/dev/null") {
  std::FILE* e = std::freopen(err_path.c_str(), "w", stderr);
  std::FILE* o = std::freopen(out_path.c_str(), "w", stdout);
  (void)e;
  (void)o;
  std::vector<std::string> copy = args;
  std::string b = bin;
  std::vector<char*> argv{b.data()};
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  ::execv(b.c_str(), argv.data());
  ::_exit(127);
}

}  // namespace awquad::test
