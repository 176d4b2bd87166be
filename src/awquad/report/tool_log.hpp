#pragma once
/// @file The log of a helper program (gnuplot, ffmpeg) as a message shows it.
#include <cstdint>
#include <string>

namespace awquad::report {

/// The largest helper-program log read for a message [bytes] (16 MiB).
inline constexpr std::uint64_t kMaxToolLogBytes = std::uint64_t{16} << 20;

/// The last six lines of the log at `path`, each on a line of its own indented by four spaces
/// ("" when there is no log). The log is read as every file of the report is, by
/// io::read_input_file_if_present: a regular file within kMaxToolLogBytes; one that is not is
/// named in the text instead of its lines.
std::string log_tail(const std::string& path);

}  // namespace awquad::report
