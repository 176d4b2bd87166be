// The study module of the CLI: `awquad sweep`, `awquad merge`, `awquad bench`
// (docs/scaling.md, docs/performance.md).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <optional>

#include "awquad/app/registry.hpp"
#include "awquad/io/disk_budget.hpp"
#include "awquad/io/output_stage.hpp"
#include "awquad/io/scenario_file.hpp"
#include "awquad/io/outputs.hpp"
#include "awquad/math/error.hpp"
#include "awquad/run/parallel.hpp"
#include "awquad/study/bench.hpp"
#include "awquad/study/course.hpp"
#include "awquad/study/merge.hpp"
#include "awquad/study/outputs.hpp"
#include "awquad/study/progress.hpp"
#include "awquad/study/row_journal.hpp"
#include "awquad/study/sweep.hpp"
#include "awquad/world/course.hpp"

namespace awquad::app {

namespace {

// SIGINT/SIGTERM during a sweep: app::stop_flag() (registry.hpp); the runs stop at their next
// control steps and no output is written.

struct SweepArgs {
  std::string command = "sweep";  ///< in messages; "course" for awquad course
  std::optional<study::StudyDefinition> definition;  ///< prebuilt (awquad course)
  std::string scenario;
  std::string study_file;
  std::vector<std::string> params, sets, cases;
  std::optional<std::uint64_t> random, seed;
  int jobs = 0;
  std::string out_dir;
  std::string shard;
  bool no_plots = false;
  bool resume = false;
  std::string progress = "auto";
  bool quiet = false;
};

/// The help texts that differ between `sweep` and `course` in add_run_options().
struct RunOptionHelp {
  const char* out;
  const char* shard;
  const char* resume;
  const char* quiet;
};

/// The options that control how a sweep runs and reports (-j, --out, --shard, --no-plots,
/// --resume, --progress, -q), shared by `awquad sweep` and `awquad course`. Call after the
/// command's own options (the help lists them in this order).
void add_run_options(CLI::App* cmd, SweepArgs& a, const RunOptionHelp& help) {
  cmd->add_option("-j,--jobs", a.jobs, "Threads (default: all cores)")->check(CLI::Range(1, 4096));
  cmd->add_option("--out", a.out_dir, help.out)->check(non_empty_dir());
  cmd->add_option("--shard", a.shard, help.shard);
  cmd->add_flag("--no-plots", a.no_plots, "Do not make the gnuplot plots");
  cmd->add_flag("--resume", a.resume, help.resume);
  cmd->add_option("--progress", a.progress,
                  "Progress on stderr: auto (a bar on a terminal, lines otherwise), bar, lines, off")
      ->check(CLI::IsMember({"auto", "bar", "lines", "off"}));
  cmd->add_flag("-q,--quiet", a.quiet, help.quiet);
}

study::ProgressReporter::Mode progress_mode(const std::string& s, bool quiet) {
  if (quiet || s == "off") return study::ProgressReporter::Mode::Off;
  if (s == "bar") return study::ProgressReporter::Mode::Terminal;
  if (s == "lines") return study::ProgressReporter::Mode::Lines;
  return study::ProgressReporter::Mode::Auto;
}

std::string results_csv_text(const std::string& header, const std::vector<std::string>& rows) {
  std::string csv = header;
  for (const auto& r : rows) csv += r;
  return csv;
}

int run_sweep_command(const SweepArgs& a) {
  InputPhase input;  // until the runs start, SIGINT ends at once (nothing written yet)
  study::StudyDefinition def;
  if (a.definition) def = *a.definition;
  if (!a.study_file.empty()) def = study::read_study_file(a.study_file);
  if (!a.scenario.empty()) def.scenario = a.scenario;
  def.sets.insert(def.sets.end(), a.sets.begin(), a.sets.end());
  def.params = study::combine_params(def.params, a.params);
  if (!a.cases.empty()) def.cases = a.cases;
  if (a.random) def.random = *a.random;
  if (a.seed) def.seed = *a.seed;
  const study::Shard shard = a.shard.empty() ? study::Shard{} : study::parse_shard(a.shard);
  const int jobs = run::thread_count(a.jobs);

  // Everything is validated here, before any run.
  const study::Sweep sweep(def, jobs, shard);
  std::string out = a.out_dir;
  if (out.empty()) {
    out = "out/" + a.command + "/" + sweep.definition().name;
    if (shard.count > 1) out += fmt::format("-shard-{}-of-{}", shard.index, shard.count);
  }
  const std::size_t all_runs = sweep.run_count(shard);
  // results.partial and results.csv (a row per run each), the tables and plots.
  io::check_disk(2 * study::sweep_memory_estimate(all_runs, def.random > 0, def.params.size(), 1) + (16u << 20),
                 out, fmt::format("awquad {}: {} run(s)", a.command, all_runs),
                 "use fewer samples (a smaller --random N or coarser --param ranges) or fewer --cases");
  const bool existed = std::filesystem::exists(out);
  input.end();
  const io::OutputLock lock(out);  // fails early on an unwritable or busy directory
  // Finished rows go to OUT/results.partial as they come (docs/scaling.md, --resume).
  study::RowJournal journal(out + "/" + study::kRowJournalName, sweep, shard, a.resume);
  const std::size_t runs = all_runs - std::min(all_runs, journal.rows());
  if (!a.quiet) {
    fmt::print(stderr, "awquad {}: {} sample(s) x {} case(s){}: {} run(s) on {} thread(s) -> {}/\n",
               a.command, sweep.sample_count(), sweep.cases().size(),
               shard.count > 1 ? fmt::format(", shard {}/{}", shard.index, shard.count) : "", all_runs,
               jobs, out);
    if (a.resume)
      fmt::print(stderr, "awquad {}: resuming: {} of {} run(s) taken from {}\n", a.command, journal.rows(),
                 all_runs, journal.path());
  }
  const auto interrupted = [&] {
    std::error_code ec;
    const std::size_t kept = journal.rows();
    if (kept == 0) {
      journal.remove();
      if (!existed) std::filesystem::remove(out, ec);  // only if still empty
      fmt::print(stderr, "awquad: interrupted by signal {}: the sweep did not finish and no output "
                 "was written\n", stop_signal());
    } else {
      fmt::print(stderr, "awquad: interrupted by signal {}: the sweep did not finish; its {} finished "
                 "row(s) are kept in {}: rerun the same command with --resume to continue\n",
                 stop_signal(), kept, journal.path());
    }
    return 1;
  };

  study::ProgressReporter progress(runs, "runs", progress_mode(a.progress, a.quiet));
  study::RunSettings rs;
  rs.jobs = jobs;
  rs.shard = shard;
  rs.progress = &progress;
  rs.journal = &journal;
  rs.stop_requested = &stop_flag();
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::string> rows;
  try {
    rows = study::run_sweep(sweep, rs);
  } catch (const study::SweepInterrupted&) {
    progress.finish();
    return interrupted();
  }
  progress.finish();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // One all-or-nothing set (io/output_stage.hpp), sweep.toml (the marker) moved last.
  try {
    io::OutputStage stage(out, "sweep.toml", &stop_flag());
    study::write_sweep_files(stage.staging(), sweep.csv_header(), rows,
                             sweep.sweep_toml(shard, rows), sweep.base_scenario_toml());
    // A course (a sweep over course.layout alone) also gets its tables (docs/course.md).
    const bool course = shard.count == 1 && study::is_course(sweep.definition());
    std::string table_md;
    if (course) {
      const std::string csv = results_csv_text(sweep.csv_header(), rows);
      study::write_course_files(stage.staging(), csv, sweep.definition());
      table_md = study::course_table_md(study::summarize_course(csv), sweep.definition());
    }
    std::optional<study::PlotOutcome> plots;
    if (shard.count == 1 && !a.no_plots)
      plots = study::make_plots(stage.staging(), study::layout_of(sweep), out);
    stage.commit();
    journal.remove();
    if (course && !a.quiet) fmt::print("{}\n", table_md);
    if (!a.quiet)
      fmt::print("Ran {} run(s) in {:.2f} s wall ({:.1f} runs/s, {} thread(s)). Results: {}/results.csv\n",
                 runs, wall, wall > 0 ? static_cast<double>(runs) / wall : 0.0, jobs, out);
    if (shard.count > 1 && !a.quiet)
      fmt::print("Shard {}/{}: combine the shards with `awquad merge DIR... --out DIR` (plots are "
                 "made there).\n",
                 shard.index, shard.count);
    if (plots && (!a.quiet || !plots->made))
      fmt::print(plots->made ? stdout : stderr, "{}\n", plots->message);
  } catch (const io::OutputStage::Interrupted&) {
    return interrupted();
  }
  return 0;
}

}  // namespace

void register_study_commands(CLI::App& app, CommandRegistry& reg) {
  static SweepArgs sw;
  CLI::App* sweep = app.add_subcommand(
      "sweep", "Parameter sweep: many runs in parallel -> results.csv and summary plots");
  sweep->add_option("scenario", sw.scenario,
                    "Scenario TOML file (default: the study's, else the built-in paper scenario)");
  sweep->add_option("--study", sw.study_file,
                    "Study file (TOML [study] table, e.g. studies/gust_magnitude.toml); the other "
                    "options add to it or override it");
  sweep->add_option("--param", sw.params,
                    "Swept key, repeatable (a grid): KEY=START:STEP:STOP, KEY={V1,V2,...}, or "
                    "KEY=uniform(A,B) with --random. Arrays: gains.K_a=0:1:5 sets [v,v,v], "
                    "gains.K_a[0]=... one element")
      ->allow_extra_args(false);
  sweep->add_option("--set", sw.sets, "Override a scenario key for every sample, KEY=VALUE")->allow_extra_args(false);
  sweep->add_option("--random", sw.random, "N random samples (every --param uniform(A,B))")
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{100000000}));
  sweep->add_option("--seed", sw.seed, "Seed of the random samples (std::mt19937_64; default 1)")
      ->check(CLI::Range(std::uint64_t{0}, io::kMaxSeed));
  sweep->add_option("--cases", sw.cases, "Cases, e.g. 1,3 or names (default: all)")->delimiter(',');
  add_run_options(sweep, sw,
                  {"Output directory (default: out/sweep/NAME)",
                   "Run only the samples with index % N == I (I/N); combine with awquad merge",
                   "Continue a killed or interrupted sweep of the same --out: take the rows of "
                   "OUT/results.partial and run only the rest",
                   "No progress and no summary"});
  reg.add(sweep, [] { return run_sweep_command(sw); });

  // awquad course: a sweep over course.layout with the course's settings (docs/course.md).
  static SweepArgs ca;
  static study::CourseOptions co;
  static std::vector<std::string> course_sets;
  static bool no_ground = false, no_stall = false;
  CLI::App* course = app.add_subcommand(
      "course", "Obstacle-course benchmark: N seeded layouts x the scenario's cases -> results.csv, "
                "table.md, table.csv, summary.json");
  course->add_option("scenario", co.scenario,
                     "Scenario TOML file whose cases are compared (default: the built-in paper scenario)");
  course->add_option("--count", co.count, "Number of layouts: 0 .. N-1 (default 200)")
      ->check(CLI::Range(std::uint64_t{1}, study::kMaxValuesPerParam));
  course->add_option("--seed", co.seed, "Seed of the course (course.seed; default 1)")
      ->check(CLI::Range(std::uint64_t{0}, io::kMaxSeed));
  static std::string seeds, primary = "success";
  static CLI::App* course_app = course;
  course->add_option("--seeds", seeds,
                     "Several courses in one run, seeds A to B (e.g. 1:3): each seed and the "
                     "pooled result side by side (not with --seed)");
  course->add_option("--primary", primary,
                     "The primary metric, declared before the run and named in the table: "
                     "success (default), arrival, convergence, tracking, energy");
  course->add_option("--family", co.family,
                     "Layout family: forest, wall_gap, corridor, goal_clutter, mixed (default forest)");
  course->add_option("--trials", co.trials,
                     "Trials per layout: vehicles drawn by the scenario's [course.vary] "
                     "(course.vary.trials; default: the scenario's, 1 without it)");
  course->add_option("--density", co.density_per_m2, "Obstacles per m^2 (course.density)");
  course->add_option("--gap", co.gap_m, "Least gap, width of the wall's gap and the corridor [m] (course.gap)");
  course->add_flag("--keep-obstacles", co.keep_obstacles,
                   "Keep the scenario's own obstacles beside the course's (default: removed)");
  course->add_option("--ground-z", co.ground_z_m,
                     "Height of the ground, z down [m] (default: the floor of the course's band)");
  course->add_flag("--no-ground", no_ground, "No ground plane");
  course->add_option("--stall-window", co.stall_window_s, "Stalled after this long without progress [s] (stall.window)");
  course->add_option("--stall-min-progress", co.stall_min_progress_m,
                     "Progress toward the goal that resets the stall window [m] (stall.min_progress)");
  course->add_option("--stall-roam-radius", co.stall_roam_radius_m,
                     "Moving farther than this from where the stall window began restarts it [m] "
                     "(stall.roam_radius)");
  course->add_flag("--no-stall", no_stall, "No stall detection (runs without progress time out)");
  course->add_option("--set", course_sets, "Override a scenario key for every run, KEY=VALUE")
      ->allow_extra_args(false);
  course->add_option("--cases", ca.cases, "Cases, e.g. 1,3 or names (default: all)")->delimiter(',');
  add_run_options(course, ca,
                  {"Output directory (default: out/course/course_FAMILY)",
                   "Run only the layouts with index % N == I (I/N); combine with awquad merge",
                   "Continue a killed or interrupted course of the same --out (OUT/results.partial)",
                   "No progress, no summary and no table on stdout"});
  reg.add(course, [] {
    InputPhase input;  // reading the scenario for the ground height
    world::parse_course_family("--family", co.family);  // the option typed, did-you-mean
    if (!seeds.empty()) {
      if (course_app->count("--seed") > 0) throw InputError("--seeds and --seed: give one of them");
      co.seeds = study::parse_seed_range(seeds);
    }
    co.primary = study::parse_primary("--primary", primary);
    co.ground = !no_ground;
    co.stall = !no_stall;
    co.sets = course_sets;
    co.cases = ca.cases;
    ca.command = "course";
    ca.definition = study::course_definition(co);
    ca.cases.clear();  // in the definition now
    input.end();
    return run_sweep_command(ca);
  });

  static std::vector<std::string> merge_dirs;
  static std::string merge_out;
  static bool merge_no_plots = false, merge_quiet = false;
  CLI::App* merge = app.add_subcommand(
      "merge", "Combine the shard directories of one sweep into the unsharded result");
  merge->add_option("dirs", merge_dirs, "Shard directories (from awquad sweep --shard I/N)")->required();
  merge->add_option("--out", merge_out, "Output directory")->required()->check(non_empty_dir());
  merge->add_flag("--no-plots", merge_no_plots, "Do not make the gnuplot plots");
  merge->add_flag("-q,--quiet", merge_quiet, "No summary");
  reg.add(merge, [] {
    InputPhase input;  // reading and checking the shards: SIGINT ends at once
    for (const auto& d : merge_dirs)
      if (std::filesystem::exists(merge_out) && std::filesystem::exists(d) &&
          std::filesystem::equivalent(d, merge_out))
        throw InputError(fmt::format("--out {}: is one of the shard directories", merge_out));
    const study::MergedSweep m = study::merge_shards(merge_dirs);
    input.end();
    try {
      io::OutputStage stage(merge_out, "sweep.toml", &stop_flag());
      study::write_sweep_files(stage.staging(), m.header, m.rows, m.sweep_toml, m.scenario_toml);
      if (study::is_course(m.definition))  // the tables an unsharded course writes
        study::write_course_files(stage.staging(), results_csv_text(m.header, m.rows), m.definition);
      std::optional<study::PlotOutcome> plots;
      if (!merge_no_plots)
        plots = study::make_plots(stage.staging(), study::layout_of(m.definition), merge_out);
      stage.commit();
      if (!merge_quiet)
        fmt::print("Merged {} shard(s): {} row(s) -> {}/results.csv\n", merge_dirs.size(),
                   m.rows.size(), merge_out);
      if (plots && (!merge_quiet || !plots->made))
        fmt::print(plots->made ? stdout : stderr, "{}\n", plots->message);
    } catch (const io::OutputStage::Interrupted&) {
      fmt::print(stderr, "awquad: interrupted by signal {}: the merge did not finish and no "
                 "output was written\n", stop_signal());
      return 1;
    }
    return 0;
  });

  static study::BenchOptions bo;
  static std::string bench_out;
  CLI::App* bench = app.add_subcommand(
      "bench", "Throughput: plant, plant + controller, closed loop, paper run, sweep");
  bench->add_option("--repeats", bo.repeats, "Repetitions of each measurement (best and median)")
      ->check(CLI::Range(1, 1000));
  bench->add_option("-j,--jobs", bo.jobs, "Threads of the sweep measurement (default: all cores)")
      ->check(CLI::Range(1, 4096));
  bench->add_option("--sweep-runs", bo.sweep_runs, "Runs per sweep measurement")
      ->check(CLI::Range(3, 100000));
  bench->add_option("--out", bench_out, "Also write the report (Markdown) to this file");
  static bool no_instructions = false;
  bench->add_flag("--no-instructions", no_instructions,
                  "Do not count instructions per step and per ray under callgrind (counted when "
                  "valgrind is on PATH)");
  static bool instructions_only = false;
  bench->add_flag("--instructions-only", instructions_only,
                  "Only count instructions (no timings; needs valgrind on PATH)");
  static std::string probe;
  bench->add_option("--probe", probe, "Run one instruction probe (used under valgrind)")
      ->group("");
  reg.add(bench, [] {
    if (!probe.empty()) return study::run_probe(probe);
    if (!bench_out.empty()) io::check_output_file_path(bench_out, "--out");
    const std::string before = study::machine_description();
    std::vector<study::Figure> figures;
    if (!instructions_only) figures = study::run_benchmarks(bo, true);
    if (!no_instructions || instructions_only) {
      std::error_code ec;
      const std::string exe = std::filesystem::read_symlink("/proc/self/exe", ec).string();
      for (auto& f : study::count_instructions(exe, true)) figures.push_back(f);
    }
    const std::string after = study::machine_description();
    std::string rep = "# awquad bench\n\n";
    rep += "Before: " + before + "\n\nAfter: " + after + "\n\n";
    rep += study::figures_markdown(figures);
    std::cout << rep;
    if (!bench_out.empty()) io::write_file_atomic(bench_out, rep);
    return 0;
  });
}

}  // namespace awquad::app
