#pragma once
/// @file All-or-nothing output of one command into a directory (docs/trace.md, "Output directory").
///
/// Every file of an invocation (tables, traces, figures and their scripts, report.html,
/// results.mat, summary.json) is written under a staging directory beside the output
/// directory DIR, `<parent>/.<name of DIR>.awquad-staging-<pid>-<n>/`. commit() then
///   1. writes the manifest of the new set into the staging directory;
///   2. hard-links into it every file of DIR that the previous manifest does not list and the
///      new set does not contain (the user's own files, with their directories);
///   3. swaps the staging directory and DIR in one rename (renameat2 RENAME_EXCHANGE): at
///      every instant DIR is either the complete old set or the complete new set, even if
///      the process is killed (SIGKILL, power loss) at any point;
///   4. moves into the new DIR any file the user created in the old one meanwhile, and
///      removes the old set.
/// Files that no manifest lists (the user's own) are kept. If the command fails or is
/// interrupted before the swap, the staging directory is removed and DIR is as it was; one
/// left by a killed process (its pid no longer exists) is removed (or, after the swap,
/// finished) by the next OutputLock or OutputStage on the same DIR, whatever the command.
/// Token files are created O_EXCL | O_NOFOLLOW, and the manifest is read only from a regular
/// file (O_NOFOLLOW | O_NONBLOCK, at most 64 MiB): nothing planted in DIR is written through
/// or waited on. Where the swap cannot be done (DIR is
/// a mount point, its parent is not writable, the file system has no hard links) the set is
/// staged inside DIR and moved in file by file: then only "the marker marks a complete set"
/// holds.
///
/// DIR is locked (flock) from the OutputLock or OutputStage that first names it until the
/// process ends that use: a second awquad writing into the same DIR fails at once with an
/// OutputError (exit status 1).
#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace awquad::io {

/// An exclusive lock of an output directory (flock on the directory itself, so nothing is
/// created beside or inside it). Locks taken in one process on one directory are shared.
class OutputLock {
 public:
  /// Creates `dir` (and parents) when missing, then locks it and cleans up after awquad
  /// processes killed while committing into it (see the file comment). Throws OutputError
  /// when another process holds the lock, or the directory cannot be created or opened.
  explicit OutputLock(const std::string& dir);
  ~OutputLock();
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;
  struct State;

 private:
  std::shared_ptr<State> state_;
  friend class OutputStage;
};

class OutputStage {
 public:
  /// Thrown by write(), check_stop() and commit() once `*stop` reads true.
  struct Interrupted {};

  /// Locks `dir` (OutputLock), creating it, and makes a fresh staging directory for it.
  /// `marker` is the file, relative to `dir`, whose presence means "complete". Throws
  /// OutputError.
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
  std::vector<std::string> commit_in_place(const std::vector<std::string>& files);
  std::vector<std::string> commit_by_swap(const std::vector<std::string>& files);
  std::string dir_, abs_dir_, marker_, staging_;
  bool swap_ = true;  ///< staging_ is beside DIR (else inside it)
  const std::atomic<bool>* stop_;
  OutputLock lock_;
  bool committed_ = false;
};

/// The manifest's file name inside an output directory.
inline constexpr std::string_view kManifestName = "awquad-manifest.txt";
/// The files listed by DIR/awquad-manifest.txt, when it is a manifest awquad wrote in the
/// current format and every entry is a safe relative path (no "..", ".", absolute path,
/// control character or awquad's own staging names); std::nullopt for anything else (no file,
/// another format, any entry not understood): then awquad treats no file of DIR as its own.
std::optional<std::vector<std::string>> read_manifest_strict(const std::string& dir);
/// read_manifest_strict, or an empty list.
std::vector<std::string> read_manifest(const std::string& dir);
/// The manifest text (version header, comments, one length-prefixed entry per file).
std::string manifest_text(const std::vector<std::string>& files);
/// Adds files (relative to dir) to DIR/awquad-manifest.txt, e.g. the report that `awquad report DIR`
/// adds to a complete run, so that a later run in DIR replaces or removes them too. A manifest
/// that read_manifest_strict refuses is left as it is.
void add_to_manifest(const std::string& dir, const std::vector<std::string>& files);

namespace detail {
/// Test hook: the commit raises SIGKILL on itself after its `step`-th step (0: never), so that
/// a test can check what a kill at each point of the commit leaves. For awquad's own tests
/// only, the environment variable AWQUAD_TEST_COMMIT_KILL_STEP=N does the same in a command
/// (read at the commit when no step was set; it only ever kills the process itself).
void set_commit_kill_step(int step);
}  // namespace detail

}  // namespace awquad::io
