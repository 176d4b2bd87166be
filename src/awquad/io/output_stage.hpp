#pragma once
/// @file All-or-nothing output of one command into a directory (docs/trace.md, "Output directory").
///
/// Every file of an invocation (tables, traces, figures and their scripts, report.html,
/// results.mat, summary.json) is written under a staging directory inside the output
/// directory, `DIR/.awquad-staging-<pid>-<n>/`. commit() then
///   1. removes the previous completion marker (DIR/summary.json or DIR/sweep.toml), so DIR
///      never looks complete while it changes;
///   2. renames every staged file into DIR (one rename each, same file system);
///   3. writes DIR/awquad-manifest.txt, the list of the files of this set;
///   4. renames the marker into DIR, last: a marker that exists marks a complete set;
///   5. removes the files that the previous manifest lists and this set does not contain
///      (e.g. the trace of a case no longer run), and directories they leave empty.
/// Files of DIR that no manifest lists (the user's own) are never touched. If the command
/// fails or is interrupted before commit(), the destructor removes the staging directory
/// and DIR is as it was. Staging directories left by a killed process (its pid no longer
/// exists) are removed by the next OutputStage on the same DIR.
#include <atomic>
#include <string>
#include <string_view>
#include <vector>

namespace awquad::io {

class OutputStage {
 public:
  /// Thrown by write(), check_stop() and commit() once `*stop` reads true.
  struct Interrupted {};

  /// Creates `dir` (and parents) and a fresh staging directory in it. `marker` is the file,
  /// relative to `dir`, whose presence means "complete". Throws OutputError.
  OutputStage(std::string dir, std::string marker, const std::atomic<bool>* stop = nullptr);
  ~OutputStage();
  OutputStage(const OutputStage&) = delete;
  OutputStage& operator=(const OutputStage&) = delete;

  /// The output directory, as given.
  const std::string& dir() const { return dir_; }
  /// The staging directory: write every output of the set under it (any writer, e.g. a
  /// gnuplot subprocess, may write there); relative paths are kept on commit.
  const std::string& staging() const { return staging_; }

  /// Writes `content` to staging()/`rel` (parents created). Throws OutputError or Interrupted.
  void write(const std::string& rel, const std::string& content);
  /// Throws Interrupted if a stop was requested.
  void check_stop() const;

  /// Moves the staged set into dir() as described above; returns its files (relative,
  /// sorted, marker last). The marker must have been staged (an internal invariant). Throws
  /// Interrupted (before anything moves) or OutputError.
  std::vector<std::string> commit();

 private:
  std::string dir_, marker_, staging_;
  const std::atomic<bool>* stop_;
  bool committed_ = false;
};

/// The manifest's file name inside an output directory.
inline constexpr std::string_view kManifestName = "awquad-manifest.txt";
/// The files listed by DIR/awquad-manifest.txt (empty when there is none, or when its first
/// line is not awquad's header). Entries that are absolute or contain ".." are ignored.
std::vector<std::string> read_manifest(const std::string& dir);
/// Adds files (relative to dir) to DIR/awquad-manifest.txt, e.g. the report that `awquad report DIR`
/// adds to a complete run, so that a later run in DIR replaces or removes them too.
void add_to_manifest(const std::string& dir, const std::vector<std::string>& files);

}  // namespace awquad::io
