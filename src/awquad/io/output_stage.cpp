#include "awquad/io/output_stage.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <stdio.h>  // renameat2
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <system_error>

#include "awquad/io/outputs.hpp"
#include "awquad/math/assert.hpp"

namespace awquad::io {
namespace fs = std::filesystem;

namespace {

constexpr std::string_view kStagingInfix = ".awquad-staging-";  // in DIR's parent: .<name> + it
constexpr std::string_view kInnerStagingPrefix = ".awquad-staging-";  // inside DIR (fallback)
/// Tokens: a staging directory holds kStagingToken from its creation; the old DIR gets
/// kRetiredToken just before the swap. Only directories holding one are ever cleaned up.
constexpr std::string_view kStagingToken = ".awquad-staging";
constexpr std::string_view kRetiredToken = ".awquad-retired";
constexpr std::string_view kManifestHeader = "awquad-manifest 2";
constexpr std::size_t kMaxManifestPath = 4096;

std::atomic<int> g_kill_step{0};
std::atomic<int> g_step{0};
/// One step of a commit done (the test hook of detail::set_commit_kill_step).
void step_done() {
  const int k = g_kill_step.load();
  if (k > 0 && ++g_step == k) ::raise(SIGKILL);
}

bool safe_relative(std::string_view rel) {
  if (rel.empty() || rel.size() > kMaxManifestPath || rel.front() == '/' || rel.back() == '/')
    return false;
  for (const char c : rel)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return false;
  std::size_t a = 0;
  while (a <= rel.size()) {
    const std::size_t b = std::min(rel.find('/', a), rel.size());
    const std::string_view part = rel.substr(a, b - a);
    if (part.empty() || part == "." || part == ".." || part.rfind(".awquad-", 0) == 0) return false;
    a = b + 1;
  }
  return true;
}

bool is_token(const std::string& name) { return name == kStagingToken || name == kRetiredToken; }

bool exists_nofollow(const fs::path& p) {
  struct stat st {};
  return ::lstat(p.c_str(), &st) == 0;
}

bool same_inode(const fs::path& a, const fs::path& b) {
  struct stat sa {}, sb {};
  return ::lstat(a.c_str(), &sa) == 0 && ::lstat(b.c_str(), &sb) == 0 && sa.st_dev == sb.st_dev &&
         sa.st_ino == sb.st_ino;
}

/// Creates the empty token file `p` afresh. Its name is awquad's own: whatever non-directory
/// has it (a stale token, a planted link) is removed first, never followed or written through.
void touch_token(const fs::path& p) {
  struct stat st {};
  if (::lstat(p.c_str(), &st) == 0 && !S_ISDIR(st.st_mode)) ::unlink(p.c_str());
  const int fd =
      ::open(p.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_NOCTTY | O_CLOEXEC, 0644);
  if (fd < 0) throw OutputError(fmt::format("{}: cannot write: {}", p.string(), std::strerror(errno)));
  ::close(fd);
}

/// Whether `p` is a regular file (lstat: a link is not one).
bool is_regular_nofollow(const fs::path& p) {
  struct stat st {};
  return ::lstat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

std::optional<long> pid_after(const std::string& name, std::string_view prefix) {
  if (name.rfind(prefix, 0) != 0) return std::nullopt;
  const long pid = std::strtol(name.c_str() + prefix.size(), nullptr, 10);
  if (pid <= 0) return std::nullopt;
  return pid;
}

bool process_gone(long pid) {
  return pid != static_cast<long>(::getpid()) && ::kill(static_cast<pid_t>(pid), 0) != 0 &&
         errno == ESRCH;
}

std::set<std::string> parent_dirs(const std::vector<std::string>& files) {
  std::set<std::string> d;
  for (const auto& f : files)
    for (fs::path q = fs::path(f).parent_path(); !q.empty(); q = q.parent_path()) d.insert(q.string());
  return d;
}

/// After a swap: files of the old DIR (`old_root`) that are not awquad's (not in `prev`), not
/// replaced by the new set (`now`) and not already linked into the new DIR are moved there.
/// Best effort, never throws.
void rescue(const fs::path& old_root, const fs::path& dir_root, const fs::path& rel,
            const std::set<std::string>& prev, const std::set<std::string>& now) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(old_root / rel, ec)) {
    const std::string name = e.path().filename().string();
    const fs::path r = rel / name;
    if (rel.empty() && (is_token(name) || name == kManifestName)) continue;
    if (e.is_directory(ec) && !e.is_symlink(ec)) {
      rescue(old_root, dir_root, r, prev, now);
      continue;
    }
    if (prev.count(r.string()) || now.count(r.string())) continue;
    const fs::path to = dir_root / r;
    if (exists_nofollow(to) && same_inode(e.path(), to)) continue;
    fs::create_directories(to.parent_path(), ec);
    fs::rename(e.path(), to, ec);
  }
}

/// Cleans up after processes killed while committing into `dir` (absolute): their staging
/// directories beside it (and, in the fallback, inside it) and stray tokens in it.
void remove_orphans(const fs::path& dir) {
  std::error_code ec;
  const std::string prefix = "." + dir.filename().string() + std::string(kStagingInfix);
  const auto now_list = read_manifest_strict(dir.string());
  const std::set<std::string> now(now_list ? now_list->begin() : std::vector<std::string>::const_iterator{},
                                  now_list ? now_list->end() : std::vector<std::string>::const_iterator{});
  for (const auto& e : fs::directory_iterator(dir.parent_path(), ec)) {
    const std::string name = e.path().filename().string();
    const auto pid = pid_after(name, prefix);
    if (!pid || !e.is_directory(ec) || e.is_symlink(ec) || !process_gone(*pid)) continue;
    if (is_regular_nofollow(e.path() / kRetiredToken)) {
      // Killed after the swap: this is the old set, maybe with files the user added late. Its
      // own files are gone from DIR or replaced there; every other file is moved to DIR
      // (unless DIR has it already, linked before the swap). Without a manifest (the first
      // set written into a directory, e.g. a sweep's that held only results.partial) no file
      // of it counts as awquad's: all are moved, as the commit itself would have kept them.
      const auto old_list = read_manifest_strict(e.path().string());
      const std::set<std::string> prev(
          old_list ? old_list->begin() : std::vector<std::string>::const_iterator{},
          old_list ? old_list->end() : std::vector<std::string>::const_iterator{});
      rescue(e.path(), dir, {}, prev, now);
      fs::remove_all(e.path(), ec);
    } else if (is_regular_nofollow(e.path() / kStagingToken)) {
      fs::remove_all(e.path(), ec);  // killed before the swap: a set that never became DIR
    }
  }
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    const auto pid = pid_after(name, kInnerStagingPrefix);
    if (pid && e.is_directory(ec) && !e.is_symlink(ec) && process_gone(*pid) &&
        is_regular_nofollow(e.path() / kStagingToken))
      fs::remove_all(e.path(), ec);
  }
  for (const auto t : {kStagingToken, kRetiredToken}) {
    struct stat st {};
    if (::lstat((dir / t).c_str(), &st) == 0 && (S_ISREG(st.st_mode) || S_ISLNK(st.st_mode)))
      fs::remove(dir / t, ec);  // a link of that name is removed, never followed
  }
}

struct LinkFailed {
  std::string what;
};

/// Hard-links into `to_root` every non-directory entry of `from_root` (recursively) that
/// `prev` (the previous set) does not list and that `to_root` does not have; directories as
/// needed, keeping their permissions. Directories of the previous set left empty are not made.
void carry_over(const fs::path& from_root, const fs::path& to_root, const fs::path& rel,
                const std::set<std::string>& prev, const std::set<std::string>& prev_dirs) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(from_root / rel, ec)) {
    const std::string name = e.path().filename().string();
    const fs::path r = rel / name;
    if (rel.empty() && (is_token(name) || name == kManifestName)) continue;
    const fs::path to = to_root / r;
    if (e.is_directory(ec) && !e.is_symlink(ec)) {
      bool made = false;
      if (!exists_nofollow(to)) {
        if (!fs::create_directory(to, ec) || ec) throw LinkFailed{to.string() + ": " + ec.message()};
        fs::permissions(to, fs::status(e.path(), ec).permissions(), ec);
        made = true;
      } else if (!fs::is_directory(fs::symlink_status(to, ec))) {
        throw OutputError(fmt::format("{}: the new output has a file of this name; move the "
                                      "directory away first", e.path().string()));
      }
      carry_over(from_root, to_root, r, prev, prev_dirs);
      if (made && prev_dirs.count(r.string()) && fs::is_empty(to, ec)) fs::remove(to, ec);
      continue;
    }
    if (prev.count(r.string())) continue;
    if (exists_nofollow(to)) {  // the new set has a file of this name: it replaces it, as always
      if (fs::is_directory(fs::symlink_status(to, ec)))
        throw OutputError(fmt::format("{}: the new output has a directory of this name; move "
                                      "the file away first", e.path().string()));
      continue;
    }
    if (::linkat(AT_FDCWD, e.path().c_str(), AT_FDCWD, to.c_str(), 0) != 0)
      throw LinkFailed{fmt::format("{}: cannot link: {}", e.path().string(), std::strerror(errno))};
    step_done();
  }
  if (ec) throw LinkFailed{(from_root / rel).string() + ": " + ec.message()};
}

}  // namespace

// ---- the lock ----------------------------------------------------------------------------------

struct OutputLock::State {
  std::string path;
  pid_t owner = ::getpid();  ///< a forked child shares the descriptors, not the lock's intent
  std::vector<int> fds;
  bool created = false;
  ~State() {
    for (int fd : fds) ::close(fd);
    if (created) {
      std::error_code ec;
      if (fs::is_directory(path, ec) && fs::is_empty(path, ec)) fs::remove(path, ec);
    }
  }
  /// Locks the directory at `p` (a second inode, e.g. the staging directory before the swap).
  void add(const std::string& p) {
    const int fd = ::open(p.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) throw OutputError(fmt::format("{}: cannot open: {}", p, std::strerror(errno)));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      ::close(fd);
      if (err == EWOULDBLOCK)
        throw OutputError(fmt::format(
            "{}: another awquad process is writing into this directory (it is locked); wait for "
            "it to finish or choose another --out",
            path));
      throw OutputError(fmt::format("{}: cannot lock: {}", p, std::strerror(err)));
    }
    fds.push_back(fd);
  }
};

namespace {
std::mutex g_locks_mutex;
std::map<std::string, std::weak_ptr<OutputLock::State>>& locks() {
  static std::map<std::string, std::weak_ptr<OutputLock::State>> m;
  return m;
}
}  // namespace

OutputLock::OutputLock(const std::string& dir) {
  std::error_code ec;
  const bool existed = fs::exists(dir, ec);
  make_directories(dir);
  const std::string key = fs::canonical(dir, ec).string();
  if (ec) throw OutputError(fmt::format("{}: cannot resolve: {}", dir, ec.message()));
  std::lock_guard<std::mutex> g(g_locks_mutex);
  if (auto s = locks()[key].lock(); s && s->owner == ::getpid()) {
    state_ = s;
    return;
  }
  auto s = std::make_shared<State>();
  s->path = dir;
  s->created = !existed;
  s->add(key);
  locks()[key] = s;
  state_ = s;
  // The lock is ours: clean up after awquad processes killed while writing here, whatever
  // this command goes on to do (it may fail or be interrupted before it writes anything).
  remove_orphans(fs::path(key));
}

OutputLock::~OutputLock() {
  std::lock_guard<std::mutex> g(g_locks_mutex);
  state_.reset();
}

// ---- the stage ---------------------------------------------------------------------------------

OutputStage::OutputStage(std::string dir, std::string marker, const std::atomic<bool>* stop)
    : dir_(std::move(dir)), marker_(std::move(marker)), stop_(stop), lock_(dir_) {
  AWQUAD_ASSERT(safe_relative(marker_), "OutputStage: the marker must be a relative path");
  std::error_code ec;
  const fs::path abs = fs::canonical(dir_, ec);
  if (ec) throw OutputError(fmt::format("{}: cannot resolve: {}", dir_, ec.message()));
  abs_dir_ = abs.string();
  remove_orphans(abs);
  static std::atomic<int> counter{0};
  const std::string id = fmt::format("{}-{}", static_cast<long>(::getpid()), counter.fetch_add(1));
  // Beside DIR when the swap can work: the parent is writable, on the same file system.
  struct stat sd {}, sp {};
  const fs::path beside = abs.parent_path() / ("." + abs.filename().string() + std::string(kStagingInfix) + id);
  swap_ = abs.has_parent_path() && abs != abs.root_path() && ::stat(abs.c_str(), &sd) == 0 &&
          ::stat(abs.parent_path().c_str(), &sp) == 0 && sd.st_dev == sp.st_dev &&
          beside.filename().string().size() < 250 && ::mkdir(beside.c_str(), 0755) == 0;
  staging_ = swap_ ? beside.string() : (abs / (std::string(kInnerStagingPrefix) + id)).string();
  if (!swap_) {
    fs::remove_all(staging_, ec);  // a link of that name is removed, not followed
    if (::mkdir(staging_.c_str(), 0755) != 0)
      throw OutputError(
          fmt::format("{}: cannot create the directory: {}", staging_, std::strerror(errno)));
  }
  touch_token(fs::path(staging_) / kStagingToken);
}

OutputStage::~OutputStage() {
  std::error_code ec;
  fs::remove_all(staging_, ec);  // after commit() it is already gone
  if (!committed_) fs::remove(fs::path(abs_dir_) / kRetiredToken, ec);
}

void OutputStage::check_stop() const {
  if (stop_ && stop_->load()) throw Interrupted();
}

void OutputStage::write(const std::string& rel, const std::string& content) {
  AWQUAD_ASSERT(!committed_, "OutputStage::write after commit");
  AWQUAD_ASSERT(safe_relative(rel), "OutputStage::write: the path must be relative");
  check_stop();
  const fs::path target = fs::path(staging_) / rel;
  if (target.has_parent_path()) make_directories(target.parent_path().string());
  write_file_atomic(target.string(), content);
  check_stop();
}

std::vector<std::string> OutputStage::commit() {
  AWQUAD_ASSERT(!committed_, "OutputStage::commit called twice");
  check_stop();
  std::error_code ec;
  AWQUAD_ASSERT(fs::is_regular_file(fs::path(staging_) / marker_, ec),
                "OutputStage::commit: the marker was not staged");
  std::vector<std::string> files;
  for (auto it = fs::recursive_directory_iterator(staging_, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    const std::string rel = fs::relative(it->path(), staging_).string();
    if (it->is_regular_file() && rel != kStagingToken && rel != kManifestName) files.push_back(rel);
  }
  if (ec) throw OutputError(fmt::format("{}: cannot list: {}", staging_, ec.message()));
  std::sort(files.begin(), files.end());
  std::erase(files, marker_);
  files.push_back(marker_);
  g_step = 0;
  if (g_kill_step.load() == 0)
    if (const char* k = std::getenv("AWQUAD_TEST_COMMIT_KILL_STEP"))  // for awquad's own tests
      g_kill_step = std::max(0, std::atoi(k));
  if (swap_) {
    try {
      return commit_by_swap(files);
    } catch (const LinkFailed&) {
      // No hard links here (e.g. a FAT file system): the file-by-file commit below. The links
      // made so far are in the staging directory only.
    }
  }
  return commit_in_place(files);
}

std::vector<std::string> OutputStage::commit_by_swap(const std::vector<std::string>& files) {
  std::error_code ec;
  const fs::path dir(abs_dir_), staging(staging_);
  // 1. The new set's manifest.
  write_file_atomic((staging / kManifestName).string(), manifest_text(files));
  step_done();
  // 2. The user's files (what no manifest lists), linked into the new set.
  const auto previous = read_manifest_strict(abs_dir_);
  const std::vector<std::string> prev_list = previous ? *previous : std::vector<std::string>{};
  const std::set<std::string> prev(prev_list.begin(), prev_list.end());
  const std::set<std::string> now(files.begin(), files.end());
  carry_over(dir, staging, {}, prev, parent_dirs(prev_list));
  fs::permissions(staging, fs::status(dir, ec).permissions(), ec);
  touch_token(dir / kRetiredToken);
  step_done();
  // 3. The swap: from here on DIR is the new set.
  lock_.state_->add(staging_);
  if (::renameat2(AT_FDCWD, staging.c_str(), AT_FDCWD, dir.c_str(), RENAME_EXCHANGE) != 0) {
    const int err = errno;
    fs::remove(dir / kRetiredToken, ec);
    if (err == EINVAL || err == ENOSYS || err == EXDEV || err == EBUSY)
      throw LinkFailed{std::strerror(err)};  // no RENAME_EXCHANGE here: file by file
    throw OutputError(fmt::format("{}: cannot swap in the new set: {}", dir_, std::strerror(err)));
  }
  committed_ = true;
  step_done();
  fs::remove(dir / kStagingToken, ec);
  step_done();
  // 4. Files the user added to the old DIR meanwhile, then the old set.
  rescue(staging, dir, {}, prev, now);
  step_done();
  fs::remove_all(staging, ec);
  step_done();
  return files;
}

std::vector<std::string> OutputStage::commit_in_place(const std::vector<std::string>& files) {
  std::error_code ec;
  const std::vector<std::string> previous = read_manifest(abs_dir_);
  // 1. The old set is no longer complete from here on.
  fs::remove(fs::path(abs_dir_) / marker_, ec);
  // 2. Everything but the marker.
  for (std::size_t i = 0; i + 1 < files.size(); ++i) {
    const fs::path to = fs::path(abs_dir_) / files[i];
    if (to.has_parent_path()) make_directories(to.parent_path().string());
    fs::rename(fs::path(staging_) / files[i], to, ec);
    if (ec) throw OutputError(fmt::format("{}: cannot move into place: {}", to.string(), ec.message()));
  }
  // 3. The manifest, 4. the marker.
  write_file_atomic((fs::path(abs_dir_) / kManifestName).string(), manifest_text(files));
  fs::rename(fs::path(staging_) / marker_, fs::path(abs_dir_) / marker_, ec);
  if (ec)
    throw OutputError(fmt::format("{}/{}: cannot move into place: {}", dir_, marker_, ec.message()));
  committed_ = true;
  // 5. Stale files of the previous set, then the directories they leave empty (deepest first).
  const std::set<std::string> now(files.begin(), files.end());
  std::set<fs::path, std::greater<>> parents;
  for (const auto& f : previous) {
    if (now.count(f)) continue;
    const fs::path p = fs::path(abs_dir_) / f;
    if (fs::is_regular_file(fs::symlink_status(p, ec))) fs::remove(p, ec);
    for (fs::path q = fs::path(f).parent_path(); !q.empty(); q = q.parent_path())
      parents.insert(fs::path(abs_dir_) / q);
  }
  for (const auto& d : parents) fs::remove(d, ec);  // fails (harmlessly) unless empty
  fs::remove_all(staging_, ec);
  return files;
}

// ---- the manifest ------------------------------------------------------------------------------

std::string manifest_text(const std::vector<std::string>& files) {
  std::string s = std::string(kManifestHeader) + "\n";
  s += "# The files of the last complete output set that awquad wrote in this directory,\n"
       "# relative to it. A later awquad run here replaces them and removes those it does not\n"
       "# write again; files not listed are never touched. One entry per line: the path's\n"
       "# length in bytes, ':', the path (docs/trace.md, \"Output directory\").\n";
  for (const auto& f : files) {
    AWQUAD_ASSERT(safe_relative(f), "manifest_text: not a safe relative path");
    s += fmt::format("{}:{}\n", f.size(), f);
  }
  return s;
}

namespace {
/// The manifest's text, if it is a regular file (not a link, FIFO or device: nothing is
/// followed or waited for) of at most kMaxManifestBytes.
constexpr std::size_t kMaxManifestBytes = std::size_t{64} << 20;
std::optional<std::string> read_manifest_file(const fs::path& p) {
  const int fd = ::open(p.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) return std::nullopt;
  struct stat st {};
  std::optional<std::string> out;
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) &&
      static_cast<std::uint64_t>(st.st_size) <= kMaxManifestBytes) {
    std::string t;
    char buf[1 << 16];
    bool ok = true;
    while (true) {
      const ssize_t n = ::read(fd, buf, sizeof buf);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) ok = false;
      if (n <= 0) break;
      t.append(buf, static_cast<std::size_t>(n));
      if (t.size() > kMaxManifestBytes) {
        ok = false;
        break;
      }
    }
    if (ok) out = std::move(t);
  }
  ::close(fd);
  return out;
}
}  // namespace

std::optional<std::vector<std::string>> read_manifest_strict(const std::string& dir) {
  const std::optional<std::string> text = read_manifest_file(fs::path(dir) / kManifestName);
  if (!text) return std::nullopt;
  const std::string& t = *text;
  const std::string header = std::string(kManifestHeader) + "\n";
  if (t.rfind(header, 0) != 0) return std::nullopt;
  std::vector<std::string> out;
  std::set<std::string> seen;
  for (std::size_t p = header.size(); p < t.size();) {
    if (t[p] == '#') {  // a comment line
      const std::size_t e = t.find('\n', p);
      if (e == std::string::npos) return std::nullopt;
      p = e + 1;
      continue;
    }
    std::size_t len = 0, q = p;
    while (q < t.size() && q - p < 5 && t[q] >= '0' && t[q] <= '9') len = len * 10 + static_cast<std::size_t>(t[q++] - '0');
    if (q == p || q >= t.size() || t[q] != ':' || (t[p] == '0') || len > kMaxManifestPath)
      return std::nullopt;
    ++q;
    if (q + len >= t.size() || t[q + len] != '\n') return std::nullopt;
    std::string path = t.substr(q, len);
    if (!safe_relative(path) || path == kManifestName || !seen.insert(path).second) return std::nullopt;
    out.push_back(std::move(path));
    p = q + len + 1;
  }
  return out;
}

std::vector<std::string> read_manifest(const std::string& dir) {
  auto m = read_manifest_strict(dir);
  return m ? *m : std::vector<std::string>{};
}

void add_to_manifest(const std::string& dir, const std::vector<std::string>& files) {
  auto m = read_manifest_strict(dir);
  if (!m) return;
  std::vector<std::string> all = *m;
  for (const auto& f : files)
    if (safe_relative(f) && f != kManifestName && std::find(all.begin(), all.end(), f) == all.end())
      all.push_back(f);
  write_file_atomic((fs::path(dir) / kManifestName).string(), manifest_text(all));
}

void detail::set_commit_kill_step(int step) {
  g_kill_step = step;
  g_step = 0;
}

}  // namespace awquad::io
