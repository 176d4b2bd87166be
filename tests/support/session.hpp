#pragma once
/// @file Runs a program for a hostile-input test in its own process session under a time
/// limit, then kills whatever is left in its process session (header-only). A regression that makes
/// a child fork without end (a gnuplot script calling itself) cannot outlive the test: as
/// root `ulimit -u` does not bind, so the session is the handle.
#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace awquad::test {

struct SessionResult {
  int status = -1;         ///< exit status, or 128 + signal
  bool signalled = false;  ///< killed by a signal (a crash, or the time limit)
  bool timed_out = false;  ///< still running at the limit (then killed)
  int leftover = 0;        ///< processes of the session still alive after it ended (killed)
  std::string err;         ///< its stderr
};

/// The pids whose session id is `sid` (from /proc/<pid>/stat, field 6).
inline std::vector<pid_t> session_members(pid_t sid) {
  std::vector<pid_t> out;
  DIR* d = ::opendir("/proc");
  if (!d) return out;
  while (dirent* e = ::readdir(d)) {
    const pid_t pid = static_cast<pid_t>(std::atol(e->d_name));
    if (pid <= 0) continue;
    // read(2), not an ifstream: a process that exits between open and read makes read fail
    // with ESRCH, which libstdc++'s filebuf turns into an exception whatever the stream's
    // exception mask (a flaky "basic_filebuf::underflow ... No such process").
    const int fd = ::open((std::string("/proc/") + e->d_name + "/stat").c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) continue;
    char buf[1024];
    const ssize_t n = ::read(fd, buf, sizeof buf - 1);
    ::close(fd);
    if (n <= 0) continue;
    const std::string s(buf, static_cast<std::size_t>(n));
    const auto close = s.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream f(s.substr(close + 2));
    std::string state;
    long ppid = 0, pgrp = 0, session = 0;
    f >> state >> ppid >> pgrp >> session;
    if (session == sid && state != "Z") out.push_back(pid);
  }
  ::closedir(d);
  return out;
}

/// Runs argv (no shell) with `env` added to the environment, in `cwd` ("" = here), in a new
/// session, stdin /dev/null, stdout to /dev/null, stderr captured; at most `limit_s` seconds.
inline SessionResult run_in_session(const std::vector<std::string>& argv, double limit_s,
                                    const std::vector<std::pair<std::string, std::string>>& env = {},
                                    const std::string& cwd = "") {
  char tmpl[] = "/tmp/awquad_session_err_XXXXXX";
  const int err_fd = ::mkstemp(tmpl);
  std::vector<std::string> args = argv;
  std::vector<char*> cargv;
  for (auto& a : args) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setsid();
    for (const auto& [k, v] : env) ::setenv(k.c_str(), v.c_str(), 1);
    const int in = ::open("/dev/null", O_RDONLY);
    const int out = ::open("/dev/null", O_WRONLY);
    ::dup2(in, 0);
    ::dup2(out, 1);
    ::dup2(err_fd, 2);
    if (!cwd.empty() && ::chdir(cwd.c_str()) != 0) ::_exit(127);
    ::execv(cargv[0], cargv.data());
    ::_exit(127);
  }
  SessionResult r;
  int wstatus = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(limit_s);
  while (true) {
    const pid_t w = ::waitpid(pid, &wstatus, WNOHANG);
    if (w == pid) break;
    if (std::chrono::steady_clock::now() > deadline) {
      r.timed_out = true;
      ::kill(-pid, SIGKILL);
      ::waitpid(pid, &wstatus, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  r.signalled = WIFSIGNALED(wstatus);
  r.status = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : 128 + WTERMSIG(wstatus);
  // Whatever is left in the session (the child's pid is the session id).
  for (int round = 0; round < 50; ++round) {
    const auto left = session_members(pid);
    if (left.empty()) break;
    if (round == 0) r.leftover = static_cast<int>(left.size());
    for (pid_t p : left) ::kill(p, SIGKILL);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::ifstream e(tmpl);
  std::stringstream ss;
  ss << e.rdbuf();
  r.err = ss.str();
  ::close(err_fd);
  ::unlink(tmpl);
  return r;
}

}  // namespace awquad::test
