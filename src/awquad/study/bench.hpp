#pragma once
/// @file `awquad bench`: end-to-end throughput figures (docs/performance.md). The
/// micro-benchmarks of the parts are Google Benchmark programs in bench/.
#include <string>
#include <vector>

namespace awquad::study {

/// Best and median of repeated measurements (best = least disturbed by other load).
struct Figure {
  std::string name;
  std::string unit;       ///< "steps/s", "s", "runs/s"
  double best = 0.0;      ///< highest rate / lowest time
  double median = 0.0;
  std::string note;
};

struct BenchOptions {
  int repeats = 5;     ///< repetitions of each measurement
  int jobs = 0;        ///< threads of the sweep measurement (0: all cores)
  int sweep_runs = 24; ///< closed-loop 30 s runs in the sweep measurement
};

/// Runs the measurements on the built-in paper scenario (30 s, default sensor, no traces):
/// (a) plant alone (RK4 at dt, a fixed rotor-speed sequence), (b) plant + controller (+ mixer),
/// (c) the full closed loop with sensing and guidance, the paper run (three cases, in
/// parallel as `awquad paper --no-trace --no-figures` does, and one after another), (d) the
/// trace step (case 3's rows written to trace.csv and trace.h5, MB/s of doubles), and the sweep
/// throughput over `jobs` threads. Progress goes to stderr when `verbose`.
std::vector<Figure> run_benchmarks(const BenchOptions& opt, bool verbose);

/// The machine: CPU model (/proc/cpuinfo), cores, load average (/proc/loadavg).
std::string machine_description();

/// A Markdown table of the figures.
std::string figures_markdown(const std::vector<Figure>& figures);

}  // namespace awquad::study
