#pragma once
/// @file The rows of a sweep on disk as they finish, so that a killed sweep can resume
/// (docs/scaling.md, "Interrupted sweeps and --resume").
///
/// DIR/results.partial is append-only: a header line naming the sweep (a hash of its
/// sweep.toml, which covers the definition, the scenario text, the awquad version and the
/// shard), then one record per finished run,
///     <sample> <case> <bytes> <fnv1a64 of "<sample> <case> <bytes> " and the row> <row>
/// where the row is `bytes` bytes, the results.csv line. Each record is written with one
/// write(2), so a killed process leaves at most one torn record, the last.
///
/// Reading it back (--resume) trusts nothing: the file must be a regular file with a single
/// link (a symbolic link, FIFO, device or directory there is refused, and nothing is opened
/// that could block); it is read as a stream, header first, each row at most kMaxRowBytes.
/// A record is kept only if its checksum matches, its key is a run of this sweep's shard not
/// seen before, and its row is one CSV record with the sweep's column count whose sample and
/// case fields are those of the key. The first record that fails any check ends the reading:
/// it and everything after it are dropped from the file, and those runs are run again.
#include <atomic>
#include <cstddef>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>

namespace awquad::study {

class Sweep;
struct Shard;

/// The journal's file name inside a sweep's output directory.
inline constexpr const char* kRowJournalName = "results.partial";
/// The longest row a journal record may hold (1 MiB); a longer one is damage.
inline constexpr std::size_t kMaxRowBytes = std::size_t{1} << 20;

class RowJournal {
 public:
  using Key = std::pair<std::size_t, std::size_t>;  ///< (sample, output case index)

  /// Opens `path` for the runs of `shard` of `sweep` (both must outlive the journal). With
  /// `resume`, keeps the valid rows of an existing journal of the same sweep; a journal of
  /// another sweep (or awquad version) is an InputError. Without `resume` (or with no journal
  /// there), starts an empty one: an old journal, or a symbolic link of that name, is removed
  /// (never followed) and a new file made. Anything else at `path` (a directory, FIFO, device,
  /// socket; with `resume` also a link or a file with other hard links) is an InputError.
  /// Throws io::OutputError when the file cannot be written.
  RowJournal(std::string path, const Sweep& sweep, const Shard& shard, bool resume);
  ~RowJournal();
  RowJournal(const RowJournal&) = delete;
  RowJournal& operator=(const RowJournal&) = delete;

  /// The rows read back at construction (resume), by (sample, case).
  const std::map<Key, std::string>& done() const { return done_; }
  /// Appends the row of (sample, case); thread-safe. Throws io::OutputError.
  void append(std::size_t sample, std::size_t c, const std::string& row);
  /// The rows it holds: those read back plus those appended since.
  std::size_t rows() const { return done_.size() + appended_.load(); }
  /// Bytes of the existing journal that were dropped at construction (a torn or damaged
  /// record and all after it); 0 for a clean resume or a fresh start.
  std::size_t dropped_bytes() const { return dropped_bytes_; }
  /// Deletes the file (the sweep's outputs are committed).
  void remove();
  const std::string& path() const { return path_; }

  /// One record as append() writes it (for tests).
  static std::string record(std::size_t sample, std::size_t c, std::string_view row);

 private:
  std::string path_;
  int fd_ = -1;
  std::mutex mu_;
  std::map<Key, std::string> done_;
  std::atomic<std::size_t> appended_{0};
  std::size_t dropped_bytes_ = 0;
};

}  // namespace awquad::study
