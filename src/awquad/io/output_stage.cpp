#include "awquad/io/output_stage.hpp"

#include <fmt/format.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <fstream>
#include <set>
#include <system_error>

#include "awquad/io/outputs.hpp"
#include "awquad/math/assert.hpp"

namespace awquad::io {
namespace fs = std::filesystem;

namespace {

constexpr std::string_view kStagingPrefix = ".awquad-staging-";
constexpr std::string_view kManifestHeader = "# awquad:";

bool safe_relative(const std::string& rel) {
  if (rel.empty()) return false;
  const fs::path p(rel);
  if (p.is_absolute()) return false;
  return std::none_of(p.begin(), p.end(), [](const fs::path& c) { return c == ".."; });
}

/// Removes staging directories of processes that no longer exist (killed with SIGKILL, a
/// power loss): their pid is the first number after the prefix.
void remove_orphaned_staging(const std::string& dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(kStagingPrefix, 0) != 0 || !e.is_directory(ec)) continue;
    const long pid = std::strtol(name.c_str() + kStagingPrefix.size(), nullptr, 10);
    if (pid <= 0 || pid == static_cast<long>(::getpid())) continue;
    if (::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) fs::remove_all(e.path(), ec);
  }
}

std::string manifest_text(const std::vector<std::string>& files) {
  std::string s =
      "# awquad: the files of the last complete output set in this directory, one per line,\n"
      "# relative to it. A later awquad run here replaces them and removes those it does not\n"
      "# write again; files not listed here are never touched.\n";
  for (const auto& f : files) s += f + "\n";
  return s;
}

}  // namespace

OutputStage::OutputStage(std::string dir, std::string marker, const std::atomic<bool>* stop)
    : dir_(std::move(dir)), marker_(std::move(marker)), stop_(stop) {
  AWQUAD_ASSERT(safe_relative(marker_), "OutputStage: the marker must be a relative path");
  make_directories(dir_);
  remove_orphaned_staging(dir_);
  static std::atomic<int> counter{0};
  staging_ = fmt::format("{}/{}{}-{}", dir_, kStagingPrefix, static_cast<long>(::getpid()),
                         counter.fetch_add(1));
  std::error_code ec;
  fs::remove_all(staging_, ec);
  make_directories(staging_);
}

OutputStage::~OutputStage() {
  std::error_code ec;
  fs::remove_all(staging_, ec);  // after commit() it is already empty and removed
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
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
    if (it->is_regular_file()) files.push_back(fs::relative(it->path(), staging_).string());
  if (ec) throw OutputError(fmt::format("{}: cannot list: {}", staging_, ec.message()));
  std::sort(files.begin(), files.end());
  std::erase(files, marker_);
  files.push_back(marker_);

  const std::vector<std::string> previous = read_manifest(dir_);
  // 1. The old set is no longer complete from here on.
  fs::remove(fs::path(dir_) / marker_, ec);
  // 2. Everything but the marker.
  for (std::size_t i = 0; i + 1 < files.size(); ++i) {
    const fs::path to = fs::path(dir_) / files[i];
    if (to.has_parent_path()) make_directories(to.parent_path().string());
    fs::rename(fs::path(staging_) / files[i], to, ec);
    if (ec) throw OutputError(fmt::format("{}: cannot move into place: {}", to.string(), ec.message()));
  }
  // 3. The manifest, 4. the marker.
  write_file_atomic((fs::path(dir_) / kManifestName).string(), manifest_text(files));
  fs::rename(fs::path(staging_) / marker_, fs::path(dir_) / marker_, ec);
  if (ec)
    throw OutputError(fmt::format("{}/{}: cannot move into place: {}", dir_, marker_, ec.message()));
  committed_ = true;
  // 5. Stale files of the previous set, then the directories they leave empty (deepest first).
  const std::set<std::string> now(files.begin(), files.end());
  std::set<fs::path, std::greater<>> parents;
  for (const auto& f : previous) {
    if (now.count(f) || f == kManifestName) continue;
    const fs::path p = fs::path(dir_) / f;
    if (fs::is_regular_file(p, ec)) fs::remove(p, ec);
    for (fs::path q = fs::path(f).parent_path(); !q.empty(); q = q.parent_path())
      parents.insert(fs::path(dir_) / q);
  }
  for (const auto& d : parents) fs::remove(d, ec);  // fails (harmlessly) unless empty
  fs::remove_all(staging_, ec);
  return files;
}

std::vector<std::string> read_manifest(const std::string& dir) {
  std::vector<std::string> out;
  std::ifstream in(fs::path(dir) / kManifestName);
  std::string first;
  // Only awquad's own manifest (its first line) lists files that awquad may remove.
  if (!std::getline(in, first) || first.rfind(kManifestHeader, 0) != 0) return out;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    if (safe_relative(line)) out.push_back(line);
  }
  return out;
}

void add_to_manifest(const std::string& dir, const std::vector<std::string>& files) {
  std::vector<std::string> all = read_manifest(dir);
  for (const auto& f : files)
    if (safe_relative(f) && std::find(all.begin(), all.end(), f) == all.end()) all.push_back(f);
  write_file_atomic((fs::path(dir) / kManifestName).string(), manifest_text(all));
}

}  // namespace awquad::io
