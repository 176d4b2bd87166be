#pragma once
/// @file The files of a sweep directory: results.csv, sweep.toml, scenario.toml, and the
/// gnuplot summary plots (plots.gp with the PNGs it makes).
#include <string>
#include <vector>

#include "awquad/study/course.hpp"
#include "awquad/study/sweep.hpp"

namespace awquad::study {

/// What the plots need to know: parameter keys and values, cases, grid or random.
struct SweepLayout {
  std::string name;
  std::vector<ParamSpec> params;
  std::vector<std::string> case_names;
  bool random = false;
};
SweepLayout layout_of(const Sweep& sweep);
/// From a definition (e.g. read back from sweep.toml); cases must be resolved names.
SweepLayout layout_of(const StudyDefinition& def);

/// True for the layout of a course (`awquad course`): course.layout on a grid (after course.seed
/// with --seeds).
/// Its plots are per case (course_plot_script), not over the layout index.
bool is_course_layout(const SweepLayout& layout);

/// The gnuplot script: for each swept parameter, distance_vs_<key>.png and
/// outcome_vs_<key>.png, one curve per case, read from results.csv in the same directory.
std::string gnuplot_script(const SweepLayout& layout);
/// The plots of a course, from its summary (the numbers are in the script, as a datablock):
/// success_by_case.png, the success rate of each case with its 95 % Wilson interval as an
/// error bar, and outcomes_by_case.png, the shares of the outcomes of each case as stacked bars.
std::string course_plot_script(const SweepLayout& layout, const CourseSummary& summary);
/// The PNG files the script makes (a course's: course_plot_script's).
std::vector<std::string> plot_files(const SweepLayout& layout);

/// Writes results.csv (header + rows), sweep.toml and scenario.toml into dir (created).
void write_sweep_files(const std::string& dir, const std::string& header,
                       const std::vector<std::string>& rows, const std::string& sweep_toml,
                       const std::string& scenario_toml);

struct PlotOutcome {
  bool made = false;
  std::string message;  ///< what happened, for the user (missing gnuplot, failure, files)
};
/// Writes dir/plots.gp and runs gnuplot on it in dir when gnuplot is on PATH; without it,
/// says so (plots.gp is still written). For a course the plots are made from dir/results.csv
/// (summarize_course); a results.csv that does not parse is reported, not thrown. Never throws for
/// a gnuplot failure (reported). Messages name `shown_dir` (default: dir), e.g. the final directory
/// when dir is a staging directory (io::OutputStage).
PlotOutcome make_plots(const std::string& dir, const SweepLayout& layout,
                       const std::string& shown_dir = {});

}  // namespace awquad::study
