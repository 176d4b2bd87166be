#pragma once
/// @file Figures (gnuplot), report.html (plotly inlined) and the .mat export of a run's outputs.
///
/// The CLI calls write_all() at the end of `awquad paper` / `awquad run` with the in-memory
/// results, and write_report_from_dir() for `awquad report DIR`. docs/report.md describes the
/// files. Nothing here prints: messages come back in ReportResult (and go to
/// ReportRequest::messages when set).
#include <atomic>
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "awquad/sim/closed_loop.hpp"

namespace awquad::report {

/// Limits of what `awquad report DIR` reads from DIR and inlines into report.html (DIR may come
/// from someone else: docs/report.md, "A directory from someone else").
inline constexpr std::uint64_t kMaxPlotlyJsBytes = std::uint64_t{64} << 20;    ///< plotly.min.js
inline constexpr std::uint64_t kMaxFigureFileBytes = std::uint64_t{64} << 20;  ///< one SVG/PNG
inline constexpr std::uint64_t kMaxFigureIndexBytes = std::uint64_t{1}
                                                      << 20;  ///< figures/index.tsv
inline constexpr std::size_t kMaxReportFigures = 256;  ///< figures shown (index entries kept)
inline constexpr std::uint64_t kMaxReportHtmlBytes = std::uint64_t{512} << 20;  ///< report.html

/// Figure file formats (each figure is rendered in all of the requested ones).
enum class FigureFormat { Png, Svg, Pdf };
const char* extension(FigureFormat f);

struct ReportOptions {
  bool figures = true;  ///< render DIR/figures/ with gnuplot
  bool html = true;     ///< write DIR/report.html
  bool mat = false;     ///< write DIR/results.mat (traces + summary; io::write_results_mat)
  int trace_every = 1;  ///< thinning of the .mat traces (as --trace-every for trace.csv)
  std::vector<FigureFormat> formats = {FigureFormat::Png, FigureFormat::Svg, FigureFormat::Pdf};
  /// gnuplot executable: a name looked up on PATH or a path. Empty: $AWQUAD_GNUPLOT, else
  /// "gnuplot".
  std::string gnuplot;
  /// plotly.min.js to inline. Empty: $AWQUAD_PLOTLY_JS, else plotly.min.js in awquad's data
  /// directory (io::data_dir(): share/awquad beside the binary, or $AWQUAD_DATA_DIR).
  std::string plotly_js;
  /// Time-series data files keep, per series and per bucket of consecutive rows, the first,
  /// last, minimum and maximum row (M4 decimation: a line plot up to this many pixels wide looks
  /// the same as with every row). 0 keeps every row. Saturation timelines always use every row.
  int buckets = 1000;
  /// gnuplot processes run at once (0: the number of cores, at most 4).
  int jobs = 0;
  /// Write an MP4 of the playback here (`--video`; report/video.hpp); "" = none.
  std::string video;
  /// ffmpeg executable: a name looked up on PATH or a path. Empty: $AWQUAD_FFMPEG, else "ffmpeg".
  std::string ffmpeg;
};

struct ReportRequest {
  std::string out_dir;
  /// The directory named in messages, when out_dir is a staging directory that is moved
  /// into place afterwards (io::OutputStage); empty: out_dir.
  std::string shown_dir;
  const sim::Scenario* scenario = nullptr;         ///< required
  const std::vector<sim::RunResult>* runs = nullptr;  ///< required; traces in memory
  ReportOptions options;
  /// When set, each message of the result is also written here as it happens, one per line
  /// ("awquad: note: ..." / "awquad: warning: ...").
  std::ostream* messages = nullptr;
  /// When set and true (e.g. after SIGINT), the remaining steps are skipped with a warning.
  const std::atomic<bool>* stop_requested = nullptr;
};

struct ReportResult {
  std::vector<std::string> files;     ///< files written, relative to out_dir
  std::vector<std::string> notes;     ///< what was written
  std::vector<std::string> warnings;  ///< what was skipped and why (never fatal)
  bool figures_written = false;       ///< every requested figure was rendered
  bool html_written = false;
  bool video_written = false;
};

/// Writes results.mat (options.mat), the figures (options.figures) and report.html
/// (options.html) into out_dir. A missing gnuplot or plotly.min.js is a warning (the figures
/// or the report are skipped; the message says how to install it); an output that cannot be
/// written throws io::OutputError.
ReportResult write_all(const ReportRequest& req);

/// `awquad report DIR`: reads DIR/scenario.toml, DIR/table.md, DIR/table.csv and the traces
/// (DIR/<case>/trace.csv, else DIR/results.mat), renders the figures first when
/// `render_figures` (or when DIR/figures/ has none and gnuplot is present), and writes
/// DIR/report.html. Throws InputError when DIR lacks the run outputs, OutputError when the
/// report cannot be written or plotly.min.js is missing.
ReportResult write_report_from_dir(const std::string& dir, const ReportOptions& options,
                                   bool render_figures, std::ostream* messages = nullptr);

/// The plotly.min.js path used for `options` (see ReportOptions::plotly_js).
std::string plotly_js_path(const ReportOptions& options);
/// The gnuplot executable resolved on PATH, or "" when absent.
std::string find_gnuplot(const ReportOptions& options);
/// The ffmpeg executable resolved on PATH, or "" when absent.
std::string find_ffmpeg(const ReportOptions& options);
/// Why `--video` cannot be made here ("" when it can): ffmpeg or gnuplot missing, with how to
/// install them. The CLI checks this before any work and exits 2.
std::string video_unavailable(const ReportOptions& options);

}  // namespace awquad::report
