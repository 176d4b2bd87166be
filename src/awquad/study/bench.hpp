#pragma once
/// @file `awquad bench`: end-to-end throughput figures (docs/performance.md). The
/// micro-benchmarks of the parts are Google Benchmark programs in bench/.
#include <cstdint>
#include <string>
#include <vector>

#include "awquad/sim/scenario.hpp"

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

/// Runs the measurements on the bench scene, the paper scenario with its former single pillar
/// (io::paper_pillar_scenario(), scenarios/paper_pillar.toml: the scene the performance targets
/// were set on; 30 s, default sensor, no traces):
/// (a) plant alone (RK4 at dt, a fixed rotor-speed sequence), (b) plant + controller (+ mixer),
/// (c) the full closed loop with sensing and guidance, the paper run (three cases, in
/// parallel as `awquad paper --no-trace --no-figures` does, and one after another), (d) the
/// trace step (case 3's rows written to trace.csv and trace.h5, MB/s of doubles), and the sweep
/// throughput over `jobs` threads; (e) and (f) are ratios of the time per control step: the
/// clutter scenes, and the planner (planner_scenario()), against the bench scene. Progress goes
/// to stderr when `verbose`.
std::vector<Figure> run_benchmarks(const BenchOptions& opt, bool verbose);

/// The bench scene with `n` obstacles (a third each boxes, cylinders, spheres, 0.1-0.8 m
/// across, cylinders up to 3 m tall) scattered uniformly over a 50 m x 50 m field about the
/// mission (centres 0.5-3.5 m below the origin), none within 2.5 m of the start-goal line,
/// besides the paper's pillar (obstacle 0). Seeded: the same scene every time.
sim::Scenario clutter_scenario(int n, std::uint64_t seed = 15);

/// The bench scene flown with the sensor-based planner: io::paper_pillar_scenario() with
/// `[guidance] kind = "grid_astar"` and its default parameters (docs/guidance.md).
sim::Scenario planner_scenario();

/// The instruction probes: each runs one fixed piece of work inside the function
/// `awquad_probe_region`, which callgrind counts alone (`--toggle-collect`). Names:
/// "paper-step" (paper case 3, 30 s, run_case; unit: control steps), "planner-step" (the same
/// in planner_scenario()) and "paper-ray" (the 1501 scans of the paper run, replayed at its
/// poses; unit: rays); "clutter1000-step",
/// "clutter10000-step", "clutter1000-ray" and "clutter10000-ray", the same in
/// clutter_scenario(1000) and clutter_scenario(10000).
const std::vector<std::string>& probe_names();

/// Runs the named probe in this process and prints "units <n>" to stdout (the work counted).
/// Returns the exit status (2 for an unknown name). `awquad bench --probe NAME` calls it under
/// valgrind; outside valgrind it simply does the work.
int run_probe(const std::string& name);

/// Counts instructions per unit of every probe: runs `exe bench --probe NAME` under
/// `valgrind --tool=callgrind --collect-atstart=no --toggle-collect=awquad_probe_region` and
/// reads the event total of its output file; then the ratios planner-step, clutter1000-step and
/// clutter10000-step / paper-step. Empty if valgrind is not on PATH.
std::vector<Figure> count_instructions(const std::string& exe, bool verbose);

/// The machine: CPU model (/proc/cpuinfo), cores, load average (/proc/loadavg).
std::string machine_description();

/// A Markdown table of the figures.
std::string figures_markdown(const std::vector<Figure>& figures);

}  // namespace awquad::study
