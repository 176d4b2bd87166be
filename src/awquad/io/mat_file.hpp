#pragma once
/// @file MATLAB .mat export (MAT v5, zlib-compressed, written with matio) of the traces and the
/// summary, and a reader for the same files (replay, tests, `awquad report`).
///
/// File layout (docs/report.md):
///   <case variable>  one 1x1 struct per case: one field per trace column (docs/trace.md), each
///                    an N x 1 double column vector, in trace row order (thinned like trace.csv)
///   summary          1x1 struct: scenario, description, settings (struct), units (struct: one
///                    char field per trace column), cases (1 x n struct array: name, variable,
///                    saturation, awc, outcome, the Table I metrics; an absent value is NaN)
/// The case variable is the case name made a valid MATLAB identifier (at most 63 characters,
/// starting with a letter; other characters become '_'; a clash gets a numeric suffix).
#include <string>
#include <vector>

#include "awquad/sim/closed_loop.hpp"

namespace awquad::io {

/// MATLAB variable names for the cases, in order (see the file comment); never "summary".
std::vector<std::string> mat_variable_names(const std::vector<sim::RunResult>& runs);

/// Writes the traces (every `every`-th row plus the last, as trace_csv) and the summary to
/// `path` atomically (temp file + rename). Throws OutputError.
void write_results_mat(const std::string& path, const sim::Scenario& sc,
                       const std::vector<sim::RunResult>& runs, int every = 1);

/// The variables stored in a .mat file, in file order. Throws InputError if unreadable.
std::vector<std::string> mat_variables(const std::string& path);

/// Reads one case struct back into trace rows. Fields that are not trace columns are ignored;
/// a trace column missing from the struct reads as 0 (files from older versions). Throws
/// InputError if the file or variable is missing, not a struct, or its fields are not double
/// vectors of one length.
sim::Trace read_mat_trace(const std::string& path, const std::string& variable);

/// The `summary.cases(i).name` / `.variable` pairs of a file written by write_results_mat.
struct MatCaseEntry {
  std::string name;
  std::string variable;
};
std::vector<MatCaseEntry> read_mat_case_index(const std::string& path);

}  // namespace awquad::io
