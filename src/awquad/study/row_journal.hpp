#pragma once
/// @file The rows of a sweep on disk as they finish, so that a killed sweep can resume
/// (docs/scaling.md, "Interrupted sweeps and --resume").
///
/// DIR/results.partial is append-only: a header line naming the sweep (a hash of its
/// sweep.toml, which covers the definition, the scenario text, the awquad version and the
/// shard), then one record per finished run,
///     <sample> <case> <bytes> <fnv1a64 of the row> <row: `bytes` bytes, the results.csv line>
/// each written with one write(2), so a killed process leaves at most one torn record, the
/// last, which a resume drops (as any record whose length or hash does not match).
#include <atomic>
#include <cstddef>
#include <map>
#include <mutex>
#include <string>
#include <utility>

namespace awquad::study {

/// The journal's file name inside a sweep's output directory.
inline constexpr const char* kRowJournalName = "results.partial";

class RowJournal {
 public:
  using Key = std::pair<std::size_t, std::size_t>;  ///< (sample, output case index)

  /// Opens `path`. With `resume`, keeps the rows of an existing journal of the same sweep
  /// (header == `sweep_id`); a journal of another sweep is an InputError. Without `resume`
  /// (or with no journal there), starts an empty one. Throws io::OutputError.
  RowJournal(std::string path, std::string sweep_id, bool resume);
  ~RowJournal();
  RowJournal(const RowJournal&) = delete;
  RowJournal& operator=(const RowJournal&) = delete;

  /// The rows read back at construction (resume), by (sample, case).
  const std::map<Key, std::string>& done() const { return done_; }
  /// Appends the row of (sample, case); thread-safe. Throws io::OutputError.
  void append(std::size_t sample, std::size_t c, const std::string& row);
  /// The rows it holds: those read back plus those appended since.
  std::size_t rows() const { return done_.size() + appended_.load(); }
  /// Deletes the file (the sweep's outputs are committed).
  void remove();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
  std::mutex mu_;
  std::map<Key, std::string> done_;
  std::atomic<std::size_t> appended_{0};
};

}  // namespace awquad::study
