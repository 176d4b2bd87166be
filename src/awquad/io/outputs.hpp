#pragma once
/// @file Output files: traces (CSV), Table I (Markdown, CSV), summary.json.
///
/// Every file is written to a temporary name in the same directory and renamed when
/// complete, so a file that exists is a finished file.
#include <cstdio>
#include <string>
#include <vector>

#include "awquad/design/paper_lmis.hpp"
#include "awquad/sim/closed_loop.hpp"

namespace awquad::io {

/// Thrown when an output cannot be written (the message names the file and the reason).
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Writes content to path atomically (temp file + rename). Throws OutputError.
void write_file_atomic(const std::string& path, const std::string& content);
namespace detail {
/// Writes content to f, flushes and closes it; returns 0 or the errno of the first failure
/// (e.g. ENOSPC on a full disk). The building block of write_file_atomic.
int write_and_close(std::FILE* f, const std::string& content);
}  // namespace detail

/// Creates a directory and its parents; throws OutputError.
void make_directories(const std::string& dir);

/// The trace as CSV: a header of column names, then one row per control step (every
/// `every`-th row; the last row is always kept). Doubles in shortest round-trip form
/// (append_double). The same bytes as CsvTraceWriter (trace_files.hpp), which streams to a file.
std::string trace_csv(const sim::Trace& trace, int every = 1);
/// Parses a trace CSV written by trace_csv (for replay and tests). Throws InputError.
sim::Trace parse_trace_csv(const std::string& text);

/// Describes the run settings shown beside the table.
std::string settings_line(const sim::Scenario& sc);

/// Whether the results are compared with the paper's Table I: some case gives a
/// paper_distance (the paper scenario's cases do; a scenario's own cases only if they say so).
bool compares_with_paper(const std::vector<sim::RunResult>& runs);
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
