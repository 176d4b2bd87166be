#include "awquad/plot/process.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "awquad/io/outputs.hpp"
#include "awquad/math/error.hpp"
#include "awquad/math/user_text.hpp"

extern char** environ;

namespace awquad::plot {

std::string find_executable(const std::string& name) {
  if (name.empty()) return {};
  auto executable = [](const std::string& p) {
    struct stat st {};
    return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(p.c_str(), X_OK) == 0;
  };
  if (name.find('/') != std::string::npos) return executable(name) ? name : std::string();
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "/usr/local/bin:/usr/bin:/bin");
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (dir.empty()) dir = ".";
    const std::string p = dir + "/" + name;
    if (executable(p)) return p;
  }
  return {};
}

namespace {

pid_t spawn(const ProcessSpec& s) {
  // Everything the child needs is prepared before fork(): after it only async-signal-safe
  // calls are made.
  std::vector<std::string> argv_s;
  argv_s.push_back(s.exe);
  argv_s.insert(argv_s.end(), s.args.begin(), s.args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string log = s.log_path.empty() ? std::string("/dev/null") : s.log_path;
  std::vector<std::string> env_s;
  for (char** e = environ; *e; ++e) env_s.emplace_back(*e);
  if (!std::getenv("SOURCE_DATE_EPOCH")) env_s.emplace_back("SOURCE_DATE_EPOCH=0");
  std::vector<char*> envp;
  for (auto& e : env_s) envp.push_back(e.data());
  envp.push_back(nullptr);

  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid != 0) return pid;  // parent (or -1)
  // The child dies with awquad, however awquad ends (SIGKILL included): no gnuplot or ffmpeg
  // is left behind, re-parented to init. A parent that died before the prctl() took effect
  // is seen by getppid() no longer being it.
  if (::prctl(PR_SET_PDEATHSIG, SIGKILL) != 0 || ::getppid() != parent) ::_exit(127);
  ::setpgid(0, 0);  // a group of its own: a time limit kills what it started too
  const int in = ::open("/dev/null", O_RDONLY);
  // A log is a new file: whatever had its name (a planted link) is removed, never written through.
  const int out = s.log_path.empty() ? ::open(log.c_str(), O_WRONLY)
                                     : (::unlink(log.c_str()), ::open(log.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW, 0644));
  if (in < 0 || out < 0) ::_exit(127);
  ::dup2(in, 0);
  ::dup2(out, 1);
  ::dup2(out, 2);
  if (!s.cwd.empty() && ::chdir(s.cwd.c_str()) != 0) ::_exit(127);
  ::execve(argv[0], argv.data(), envp.data());
  ::_exit(127);
}

int exit_code(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 127;
}

}  // namespace

double tool_timeout_s() {
  const char* e = std::getenv("AWQUAD_TOOL_TIMEOUT");
  if (!e || !*e) return kDefaultToolTimeoutS;
  char* end = nullptr;
  const double v = std::strtod(e, &end);
  if (end == e || *end != '\0' || !std::isfinite(v) || v <= 0)
    throw InputError(
        fmt::format("AWQUAD_TOOL_TIMEOUT = \"{}\": expected a positive number of seconds, e.g. 600",
                    user_text(e)));
  return v;
}

std::vector<int> run_processes(const std::vector<ProcessSpec>& specs, int jobs,
                               std::vector<bool>* timed_out) {
  const double limit_s = tool_timeout_s();
  std::vector<int> rc(specs.size(), 127);
  if (timed_out) timed_out->assign(specs.size(), false);
  const std::size_t batch = static_cast<std::size_t>(std::max(jobs, 1));
  using Clock = std::chrono::steady_clock;
  for (std::size_t i = 0; i < specs.size(); i += batch) {
    const std::size_t end = std::min(specs.size(), i + batch);
    std::vector<pid_t> pids;  // 0 once reaped
    for (std::size_t k = i; k < end; ++k) {
      const pid_t pid = spawn(specs[k]);
      if (pid > 0) ::setpgid(pid, pid);  // also done by the child: whichever runs first
      pids.push_back(pid > 0 ? pid : 0);
    }
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                             std::chrono::duration<double>(limit_s));
    auto pause = std::chrono::milliseconds(1);
    while (true) {
      bool running = false;
      for (std::size_t k = i; k < end; ++k) {
        pid_t& pid = pids[k - i];
        if (pid == 0) continue;
        int status = 0;
        const pid_t w = ::waitpid(pid, &status, WNOHANG);
        if (w == pid) {
          rc[k] = exit_code(status);
          ::kill(-pid, SIGKILL);  // anything the tool left behind in its group
          pid = 0;
        } else if (w < 0 && errno != EINTR) {
          pid = 0;
        } else {
          running = true;
        }
      }
      if (!running) break;
      if (Clock::now() >= deadline) {
        for (std::size_t k = i; k < end; ++k) {
          pid_t& pid = pids[k - i];
          if (pid == 0) continue;
          ::kill(-pid, SIGKILL);
          ::kill(pid, SIGKILL);
          int status = 0;
          while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
          }
          rc[k] = 128 + SIGKILL;
          if (timed_out) (*timed_out)[k] = true;
          pid = 0;
        }
        break;
      }
      std::this_thread::sleep_for(pause);
      pause = std::min(pause * 2, std::chrono::milliseconds(50));
    }
  }
  return rc;
}

bool make_pdf_reproducible(const std::string& path) {
  std::string pdf;
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) return false;
    std::ostringstream ss;
    ss << in.rdbuf();
    pdf = ss.str();
  }
  std::time_t t = 0;
  if (const char* e = std::getenv("SOURCE_DATE_EPOCH"); e && *e) t = static_cast<std::time_t>(std::atoll(e));
  std::tm tm{};
  ::gmtime_r(&t, &tm);
  char date[32];
  std::strftime(date, sizeof date, "%Y%m%d%H%M%S", &tm);
  const std::string key = "/CreationDate (D:";
  bool changed = false;
  for (std::size_t p = pdf.find(key); p != std::string::npos; p = pdf.find(key, p + 1)) {
    const std::size_t a = p + key.size();
    const std::size_t close = pdf.find(')', a);
    if (close == std::string::npos || close - a < 14) continue;
    // D:YYYYMMDDHHmmSS then an optional zone (Z, +HH'mm'): the 14 digits are replaced, the
    // zone becomes Z padded with spaces (same length, so no offset moves).
    std::string v = std::string(date) + "Z";
    v.resize(close - a, ' ');
    if (pdf.compare(a, v.size(), v) != 0) pdf.replace(a, v.size(), v), changed = true;
  }
  if (!changed) return true;
  try {
    io::write_file_atomic(path, pdf);  // a fresh temporary file, never through a link
  } catch (const io::OutputError&) {
    return false;
  }
  return true;
}

}  // namespace awquad::plot
