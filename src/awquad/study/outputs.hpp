#pragma once
/// @file The files of a sweep directory: results.csv, sweep.toml, scenario.toml, and the
/// gnuplot summary plots (plots.gp with the PNGs it makes).
#include <string>
#include <vector>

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

/// The gnuplot script: for each swept parameter, distance_vs_<key>.png and
/// outcome_vs_<key>.png, one curve per case, read from results.csv in the same directory.
std::string gnuplot_script(const SweepLayout& layout);
/// The PNG files the script makes.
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
/// says so (plots.gp is still written). Never throws for a gnuplot failure (reported).
/// Messages name `shown_dir` (default: dir), e.g. the final directory when dir is a staging
/// directory (io::OutputStage).
PlotOutcome make_plots(const std::string& dir, const SweepLayout& layout,
                       const std::string& shown_dir = {});

}  // namespace awquad::study
