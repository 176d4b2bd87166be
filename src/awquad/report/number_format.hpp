#pragma once
/// @file How the report writes numbers: one choice per kind of output, made here.
///
/// - Files gnuplot reads (the figures' .dat files and the numbers in their .gp scripts, the
///   video's frame data): data_number(), the shortest text that reads back as the same double
///   (fmt's "{}", as trace.csv), so that a figure's data is the trace's data exactly; "NaN"
///   for a value that is not finite (every script sets `set datafile missing 'NaN'`).
/// - report.html's drawing data (paths, meshes, the playback): json_number() at a stated
///   number of significant digits, a presentation format that bounds the page's size
///   (kJsonDigits: 7, i.e. 1 um over 10 m; kPlaybackDigits: 5, a tenth of a millimetre over
///   metres); JSON null for a value that is not finite.
/// - report.html's Table I: table_fixed(), fixed point with a stated number of decimals
///   (4 for distances [m], 3 for ratios).
#include <fmt/format.h>

#include <cmath>
#include <string>

namespace awquad::report {

/// The significant digits of report.html's path and mesh data.
inline constexpr int kJsonDigits = 7;
/// The significant digits of report.html's playback frames.
inline constexpr int kPlaybackDigits = 5;

/// A number in a file gnuplot reads: shortest round-trip form, "NaN" when not finite.
inline std::string data_number(double v) { return std::isfinite(v) ? fmt::format("{}", v) : "NaN"; }

/// A number of report.html's data at `digits` significant digits, "null" when not finite.
inline std::string json_number(double v, int digits = kJsonDigits) {
  return std::isfinite(v) ? fmt::format("{:.{}g}", v, digits) : "null";
}

/// A table cell: fixed point with `decimals` decimals, a sign when `sign` is set.
inline std::string table_fixed(double v, int decimals, bool sign = false) {
  return sign ? fmt::format("{:+.{}f}", v, decimals) : fmt::format("{:.{}f}", v, decimals);
}

}  // namespace awquad::report
