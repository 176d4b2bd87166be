#pragma once
/// @file The outputs of a run of cases (`awquad paper`, `run`, `compare`) as one all-or-nothing
/// set in an output directory (io/output_stage.hpp): the per-case trace files streamed while
/// the cases run, then scenario.toml, table.md, table.csv, the figures, report.html,
/// results.mat, the video, and summary.json last (docs/trace.md, docs/report.md).
///
/// The steps, each before the next: check_output_disk() (before any work), an OutputSet (the
/// directory locked and a staging directory made, so that an --out that cannot be written
/// fails before the simulation), run_cases() with the set's trace sinks, commit_outputs().
#include <atomic>
#include <cstddef>
#include <ostream>
#include <string>
#include <vector>

#include "awquad/io/output_stage.hpp"
#include "awquad/io/trace_files.hpp"
#include "awquad/run/cases.hpp"
#include "awquad/sim/scenario.hpp"

namespace awquad::run {

/// What a command writes.
struct OutputRequest {
  std::string out_dir;      ///< the directory of the set (created when missing)
  bool trace_files = true;  ///< <case>/trace.csv and/or trace.h5, streamed
  io::TraceFormat trace_format = io::TraceFormat::Csv;
  std::vector<std::size_t> trace_columns;  ///< indices into sim::trace_columns(); empty: all
  int trace_every = 1;                     ///< every N-th row into the trace files and results.mat
  bool figures = false;                    ///< figures/ (gnuplot)
  bool html = false;                       ///< report.html
  bool mat = false;                        ///< results.mat
  std::string video;                       ///< an MP4 of the playback to this file; empty: none
  /// The report's notes and warnings as they happen ("awquad: note: ..."); nullptr: none.
  std::ostream* messages = nullptr;
  /// When set and true (SIGINT), nothing of the set is kept.
  const std::atomic<bool>* stop_requested = nullptr;

  /// Whether the outputs are drawn from whole traces held in memory (RunPlan::hold_traces):
  /// the figures, report.html, results.mat and the video.
  bool needs_traces() const { return figures || html || mat || !video.empty(); }
};

/// Throws InputError when the outputs of `cases` cases would take more than the disk budget
/// (io::check_run_disk): before any work.
void check_output_disk(const sim::Scenario& sc, std::size_t cases, const OutputRequest& req);

/// What commit_outputs() did.
struct CommitResult {
  enum class Status { Committed, Interrupted };
  Status status = Status::Committed;
  std::string table_md;  ///< table.md (a command prints it)
};

/// The output directory of a command, locked (a second awquad writing into it fails at once
/// with io::OutputError), and the staging directory of its set. Nothing of the set is kept
/// unless commit_outputs() finishes.
class OutputSet {
 public:
  /// Throws io::OutputError when the directory cannot be created, written or locked.
  explicit OutputSet(OutputRequest req);
  const OutputRequest& request() const { return req_; }
  /// The staging directory (the set's files are written under it).
  const std::string& staging() const { return stage_.staging(); }
  /// The trace files of one case in the staging directory (none unless request().trace_files),
  /// for RunPlan::open_sinks.
  TraceSinks open_trace_sinks(const sim::CaseSpec& cs) const;
  /// open_trace_sinks() as a RunPlan::open_sinks (this set must outlive the runs); empty
  /// without trace files.
  SinkFactory sink_factory() const;

 private:
  friend CommitResult commit_outputs(OutputSet& set, const sim::Scenario& sc, CasesResult& runs);
  OutputRequest req_;
  io::OutputLock lock_;
  io::OutputStage stage_;
  std::vector<std::size_t> columns_;
};

/// Writes the set from finished runs: closes the trace sinks (with scenario.toml and
/// summary.json in their metadata), stages scenario.toml, table.md, table.csv, the report
/// (figures, report.html, results.mat, video; a missing gnuplot is a warning on
/// request().messages) and summary.json, then moves the set into place. Interrupted when a
/// stop was requested before the move (nothing is kept). Throws io::OutputError.
CommitResult commit_outputs(OutputSet& set, const sim::Scenario& sc, CasesResult& runs);

}  // namespace awquad::run
