#pragma once
/// @file The gnuplot figures: data files and editable scripts written to DIR/figures/, then
/// rendered by running gnuplot on each script (no shell). docs/report.md lists them.
#include <string>
#include <vector>

#include "awquad/report/report.hpp"

namespace awquad::report {

struct FigureInfo {
  std::string stem;     ///< file name without extension, e.g. "fig2_trajectories_3d"
  std::string title;    ///< short title
  std::string caption;  ///< one or two sentences for the report
};

/// The figures for these runs (what would be rendered; no files written).
std::vector<FigureInfo> plan_figures(const sim::Scenario& sc, const std::vector<sim::RunResult>& runs);

struct FigureOutcome {
  std::vector<FigureInfo> figures;    ///< rendered (every requested format present)
  std::vector<std::string> files;     ///< files written, relative to the figures folder
  std::vector<std::string> warnings;  ///< figures that could not be rendered, and why
};

/// Writes the data files, the .gp scripts and figures/index.tsv into fig_dir, then runs
/// `gnuplot_exe` on each script in fig_dir. A gnuplot failure is a warning naming the log file.
/// Throws io::OutputError when a file cannot be written.
FigureOutcome render_figures(const std::string& fig_dir, const std::string& gnuplot_exe,
                             const sim::Scenario& sc, const std::vector<sim::RunResult>& runs,
                             const ReportOptions& opt);

/// Reads figures/index.tsv (stem, title, caption per line; at most kMaxFigureIndexBytes, a
/// regular file, else InputError); when absent, lists the stems of the .svg and .png files in
/// fig_dir with the stem as title. Each stem once, only plain file names (file_slug), at most
/// kMaxReportFigures.
std::vector<FigureInfo> read_figure_index(const std::string& fig_dir);

/// Quotes a string for a gnuplot script: single quotes, '' for a quote, no control characters.
std::string gp_quote(const std::string& s);
/// A case name made safe for a file name ([A-Za-z0-9._-], others become '_').
std::string file_slug(const std::string& name);
/// The case shown in Figs. 6-7: the last case with AWC on, else the last case; -1 if none.
int focus_case(const std::vector<sim::RunResult>& runs);

}  // namespace awquad::report
