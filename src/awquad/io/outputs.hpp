#pragma once
/// @file Output files: traces (CSV), Table I (Markdown, CSV), summary.json.
///
/// Every file is written to a fresh temporary name in the same directory and renamed when
/// complete, so a file that exists is a finished file; nothing is written through a link or
/// into a special file (docs/trace.md, "Output directory").
#include <cstdio>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "awquad/design/paper_lmis.hpp"
#include "awquad/sim/closed_loop.hpp"

namespace awquad::io {

/// Thrown when an output cannot be written (the message names the file and the reason).
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Writes content to path atomically: to a fresh temporary file beside it (created with
/// O_CREAT | O_EXCL | O_NOFOLLOW, so a planted link or file of that name is never written
/// through), then renamed over path. path may be absent, a regular file, or a symbolic link
/// (the link itself is replaced, its target is never written); a directory, FIFO, device or
/// socket there is refused. No temporary file is left on any failure. Throws OutputError.
void write_file_atomic(const std::string& path, const std::string& content);

/// Moves the finished file `from` (written by another program, e.g. ffmpeg or matio, in a
/// directory of awquad's own) to `path` with the guarantees of write_file_atomic: a rename,
/// or, across file systems, a copy to a fresh temporary file beside `path` and a rename.
/// `from` is gone afterwards, also on failure. Throws OutputError.
void install_file(const std::string& from, const std::string& path);

/// Checks, before any work, a single output file that the user names with `option` (e.g.
/// "--video"): `path` must be absent in an existing directory, a regular file, or a symbolic
/// link to one or to nothing (then the link is replaced, never followed). A directory (or a
/// path ending in '/'), a FIFO, a device, a socket, or a missing parent directory is an
/// InputError naming the option and the path.
void check_output_file_path(const std::string& path, std::string_view option);

/// A fresh directory of awquad's own (mkdtemp, mode 0700) beside `path`, named
/// `.<file name of path>.awquad-tmp-XXXXXX`, for a writer that opens its output by name
/// (matio): nothing planted can be inside it. Removed with its content on destruction.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& path);  ///< throws OutputError
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

namespace detail {
/// Writes content to f, flushes and closes it; returns 0 or the errno of the first failure
/// (e.g. ENOSPC on a full disk).
int write_and_close(std::FILE* f, const std::string& content);
/// What `path` is when it must not be replaced by a new file ("a directory", "a FIFO", ...),
/// or "" when it may be (absent, a regular file, a symbolic link: lstat, never followed).
std::string unreplaceable_kind(const std::string& path);
}  // namespace detail

/// Creates a directory and its parents; throws OutputError.
void make_directories(const std::string& dir);

/// The trace as CSV: a header of column names, then one row per control step (every
/// `every`-th row; the last row is always kept). Doubles in shortest round-trip form
/// (append_double). The same bytes as CsvTraceWriter (trace_files.hpp), which streams to a file.
std::string trace_csv(const sim::Trace& trace, int every = 1);
/// Parses a trace CSV written by trace_csv (for replay and tests). Throws InputError
/// "<source>:<line>: ..." (source: the file's path in messages).
sim::Trace parse_trace_csv(const std::string& text, const std::string& source = "trace");

/// Describes the run settings shown beside the table.
std::string settings_line(const sim::Scenario& sc);

/// Whether the results are compared with the paper's Table I: the paper's controller flew
/// every run (RunMetrics::paper_controller) and some case gives a paper_distance (the paper
/// scenario's cases do; a scenario's own cases only if they say so).
bool compares_with_paper(const std::vector<sim::RunResult>& runs);
/// The AWC column of a run: what its controller applied (RunMetrics::antiwindup): "yes" or
/// "no", or the scheme's name when the case names one or the scheme is not the static AWC.
std::string awc_applied_text(const sim::RunResult& r);
/// The anti-windup the run's controller applied (RunMetrics::antiwindup, else the case's).
control::AntiWindup antiwindup_applied(const sim::RunResult& r);
/// The results table as Markdown: with the paper's column (titled "Table I") only when
/// compares_with_paper(runs), else titled with the scenario's name.
std::string table_markdown(const sim::Scenario& sc, const std::vector<sim::RunResult>& runs);
/// The same as CSV.
std::string table_csv(const std::vector<sim::RunResult>& runs);
/// summary.json: scenario name, settings and per-case metrics.
std::string summary_json(const sim::Scenario& sc, const std::vector<sim::RunResult>& runs);

/// design.json: the gains of LMIs (21) and (40), eigenvalues, face residuals, structure.
std::string design_json(const design::GainDesignReport& r, double mass_kg);
/// The same report as text for the terminal.
std::string design_text(const design::GainDesignReport& r, double mass_kg);

}  // namespace awquad::io
