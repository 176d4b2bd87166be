#pragma once
/// @file Running helper programs (gnuplot, ffmpeg, chromium) without a shell: argv is passed as
/// is, so no file name or case name is ever interpreted by a shell.
#include <string>
#include <vector>

namespace awquad::plot {

/// The executable for `name`: `name` itself when it contains a '/', else the first executable
/// file named so on $PATH; "" when there is none.
std::string find_executable(const std::string& name);

struct ProcessSpec {
  std::string exe;                ///< a path (see find_executable)
  std::vector<std::string> args;  ///< argv[1..]
  std::string cwd;                ///< working directory ("" = unchanged)
  std::string log_path;           ///< stdout and stderr go here ("" = /dev/null)
};

/// Runs the processes, at most `jobs` at a time, stdin from /dev/null, and returns their exit
/// statuses in order (128 + signal when killed; 127 when it could not be started). Each gets
/// SOURCE_DATE_EPOCH=0 in its environment unless it is set already (reproducible outputs).
/// Each child is sent SIGKILL when awquad ends, however it ends (PR_SET_PDEATHSIG), so none
/// outlives it. Each child leads a process group of its own; one still running
/// tool_timeout_s() seconds after it started is killed with its whole group (SIGKILL) and
/// gets status 128 + 9, with (*timed_out)[i] set when `timed_out` is given.
std::vector<int> run_processes(const std::vector<ProcessSpec>& specs, int jobs,
                               std::vector<bool>* timed_out = nullptr);

/// The default time limit of a helper program [s].
inline constexpr double kDefaultToolTimeoutS = 600;
/// The time limit of a helper program [s]: $AWQUAD_TOOL_TIMEOUT (seconds, a positive number)
/// when set, else kDefaultToolTimeoutS. Throws InputError on a malformed value.
double tool_timeout_s();

/// Makes a PDF written by cairo (gnuplot's pdfcairo) reproducible byte for byte: its
/// /CreationDate becomes $SOURCE_DATE_EPOCH (else 1970-01-01), written in the same number of
/// bytes so that the cross-reference offsets stay valid. A file without one is unchanged.
/// Returns false when the file cannot be read or rewritten.
bool make_pdf_reproducible(const std::string& path);

}  // namespace awquad::plot
