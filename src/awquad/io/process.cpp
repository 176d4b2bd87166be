#include "awquad/io/process.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

extern char** environ;

namespace awquad::io {

std::string executable_dir() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.parent_path().string();
}

std::string data_dir() {
  if (const char* e = std::getenv("AWQUAD_DATA_DIR"); e && *e) return e;
  const std::string exe = executable_dir();
  if (exe.empty()) return "share/awquad";
  return (std::filesystem::path(exe).parent_path() / "share" / "awquad").lexically_normal().string();
}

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

  const pid_t pid = ::fork();
  if (pid != 0) return pid;  // parent (or -1)
  const int in = ::open("/dev/null", O_RDONLY);
  const int out = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (in < 0 || out < 0) ::_exit(127);
  ::dup2(in, 0);
  ::dup2(out, 1);
  ::dup2(out, 2);
  if (!s.cwd.empty() && ::chdir(s.cwd.c_str()) != 0) ::_exit(127);
  ::execve(argv[0], argv.data(), envp.data());
  ::_exit(127);
}

int wait_for(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return 127;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 127;
}

}  // namespace

std::vector<int> run_processes(const std::vector<ProcessSpec>& specs, int jobs) {
  std::vector<int> rc(specs.size(), 127);
  const std::size_t batch = static_cast<std::size_t>(std::max(jobs, 1));
  for (std::size_t i = 0; i < specs.size(); i += batch) {
    const std::size_t end = std::min(specs.size(), i + batch);
    std::vector<pid_t> pids;
    for (std::size_t k = i; k < end; ++k) pids.push_back(spawn(specs[k]));
    for (std::size_t k = i; k < end; ++k)
      rc[k] = pids[k - i] > 0 ? wait_for(pids[k - i]) : 127;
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
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << pdf;
    if (!out.flush()) return false;
  }
  return std::rename(tmp.c_str(), path.c_str()) == 0;
}

}  // namespace awquad::io
