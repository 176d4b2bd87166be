#include "awquad/app/commands.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cctype>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string_view>
#include <utility>

#include "awquad/app/registry.hpp"
#include "awquad/app/usage.hpp"
#include "awquad/control/cascaded.hpp"
#include "awquad/design/regional_loop.hpp"
#include "awquad/io/outputs.hpp"
#include "awquad/io/scenario_file.hpp"
#include "awquad/io/trace_files.hpp"
#include "awquad/math/error.hpp"
#include "awquad/math/user_text.hpp"
#include "awquad/report/report.hpp"
#include "awquad/run/cases.hpp"
#include "awquad/run/outputs.hpp"
#include "awquad/sim/resolve_gains.hpp"
#include "awquad/study/progress.hpp"
#include "awquad/version.hpp"

namespace awquad::app {

namespace {

// Set by SIGINT/SIGTERM; runs stop at their next control steps and no output is kept.
std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
// > 0 while a command only reads and checks its input (InputPhase): a signal ends the process
// at once, since nothing is written yet and a parse or a sample plan has no stop points.
std::atomic<int> g_input_phase{0};
extern "C" void on_stop_signal(int sig) {
  if (g_input_phase.load() > 0) {
    // Async-signal-safe: write(2) and _exit(2) only.
    static const char head[] = "awquad: interrupted by signal ";
    static const char tail[] = " while reading the input: nothing was written\n";
    char num[2] = {static_cast<char>('0' + (sig / 10) % 10), static_cast<char>('0' + sig % 10)};
    ssize_t n = ::write(2, head, sizeof head - 1);
    n = sig >= 10 ? ::write(2, num, 2) : ::write(2, num + 1, 1);
    n = ::write(2, tail, sizeof tail - 1);
    (void)n;
    ::_exit(1);
  }
  if (g_stop.exchange(true)) {  // a second signal: stop at once
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  g_signal.store(sig);
}
void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

int interrupted_exit() {
  std::cerr << fmt::format("awquad: interrupted by signal {}: the run did not finish and no "
                           "output was kept\n",
                           g_signal.load());
  return 1;
}

struct RunArgs {
  std::string scenario_path;  // empty: the built-in paper scenario
  std::string case_key = "all";
  std::vector<std::string> case_list;  // --cases a,b,c (names or 1-based indices)
  std::string out_dir;
  int trace_every = 1;
  std::string trace_columns;  // --trace-columns: names and groups; empty = every column
  bool no_trace = false;
  std::vector<std::string> sets;
  std::string gains;  // empty, "scenario" or "design"
  bool no_figures = false;       // skip figures and report.html
  std::string video;             // --video FILE.mp4 ("" = none)
  std::string format = "csv";    // csv | mat | both
  std::string trace_format = "csv";  // csv | hdf5 | both: the per-case trace files
  bool quiet = false;
  int jobs = 0;  // threads running cases and formatting traces; 0: all cores
};

std::vector<io::Override> overrides_of(const RunArgs& a) {
  std::vector<io::Override> ov;
  for (const auto& s : a.sets) ov.push_back(io::parse_override(s));
  if (!a.gains.empty()) ov.push_back({"design.gains", "\"" + a.gains + "\""});
  return ov;
}

// The default --out of `run` and `compare`: out/<scenario name>/, so that runs of different
// scenarios do not replace each other's outputs. A name that is not a plain file name
// ([A-Za-z0-9._-], not starting with '.' or '-') falls back to out/run.
std::string default_out_dir(const std::string& scenario_name) {
  const bool plain =
      !scenario_name.empty() && scenario_name.size() <= 64 && scenario_name[0] != '.' &&
      scenario_name[0] != '-' && std::all_of(scenario_name.begin(), scenario_name.end(), [](char ch) {
        return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-' || ch == '.';
      });
  return plain ? "out/" + scenario_name : std::string("out/run");
}

// paper, run and compare: the options mapped onto the run layer (run/cases.hpp,
// run/outputs.hpp), which checks everything before any work, runs the cases and commits the
// outputs as one set.
int run_scenario(RunArgs a) {
  InputPhase input;  // until the runs start, SIGINT ends at once (nothing written yet)
  // The figures, report.html and results.mat are made from the traces.
  if (a.no_trace && a.format != "csv")
    throw InputError(fmt::format("--format {} writes the traces: it cannot be combined with --no-trace",
                                 a.format));
  if (!a.video.empty()) {  // before any work: what --video needs
    if (a.no_trace) throw InputError("--video needs the traces: drop --no-trace");
    io::check_output_file_path(a.video, "--video");
    if (const std::string why = report::video_unavailable(report::ReportOptions{}); !why.empty())
      throw InputError(why);
  }
  // Checked before any work: an unknown name is exit 2 with did-you-mean.
  run::OutputRequest out;
  if (!a.trace_columns.empty()) out.trace_columns = sim::select_trace_columns(a.trace_columns);
  if (!a.trace_columns.empty() && a.no_trace)
    throw InputError("--trace-columns selects the columns of the trace files: drop --no-trace");
  const auto ov = overrides_of(a);
  sim::Scenario sc =
      a.scenario_path.empty() ? io::paper_scenario(ov) : io::load_scenario(a.scenario_path, ov);
  if (a.out_dir.empty()) a.out_dir = default_out_dir(sc.name);
  out.out_dir = a.out_dir;
  // Trace files are written while the runs go; the figures, report.html, results.mat and the
  // video are drawn from whole traces held in memory.
  out.trace_files = !a.no_trace && a.format != "mat";
  out.trace_format = io::parse_trace_format(a.trace_format);
  out.trace_every = a.trace_every;
  out.figures = out.html = !a.no_figures && !a.no_trace;
  out.mat = a.format != "csv" && !a.no_trace;
  out.video = a.video;
  out.messages = &std::cerr;
  out.stop_requested = &g_stop;

  run::CaseKeys keys;  // --cases a,b,c; --case K; all
  if (!a.case_list.empty())
    keys = a.case_list;
  else if (a.case_key != "all")
    keys = std::vector<std::string>{a.case_key};
  run::RunPlan plan;
  plan.jobs = a.jobs;
  plan.hold_traces = out.needs_traces();
  plan.trace_every = a.trace_every;
  plan.mat = out.mat;
  plan.stop_requested = &g_stop;
  run::CaseBatch batch = run::plan_cases(sc, keys, std::move(plan));
  run::check_output_disk(sc, batch.cases.size(), out);
  if (const auto rep = sim::resolve_gains(sc); rep && !a.quiet)
    std::cout << "Gains from the LMI design: " << rep->message << "\n\n";
  // Before any work: a second awquad writing into the same directory, or an --out that cannot
  // be written, fails here, at once.
  run::OutputSet set(out);
  for (const std::string& w : sc.warnings()) std::cerr << "awquad: warning: " << w << "\n";
  if (a.no_trace && !a.no_figures)
    std::cerr << "awquad: warning: --no-trace: no figures and no report.html (they are drawn from "
                 "the traces); add --no-figures to say so\n";
  input.end();
  // Progress of the simulation on a terminal only (never into a file or pipe, never with -q),
  // erased before the table is printed.
  std::size_t total_steps = 0;
  for (std::size_t i = 0; i < batch.cases.size(); ++i)
    total_steps += static_cast<std::size_t>(sc.simulation.control_steps());
  study::ProgressReporter progress(total_steps, "control steps",
                                   !a.quiet && ::isatty(STDERR_FILENO)
                                       ? study::ProgressReporter::Mode::Transient
                                       : study::ProgressReporter::Mode::Off);
  batch.plan.steps_done = &progress.counter();
  batch.plan.open_sinks = set.sink_factory();
  run::CasesResult res = run::run_cases(sc, batch);
  progress.finish();
  if (res.status == run::CasesResult::Status::Interrupted) return interrupted_exit();
  const run::CommitResult done = run::commit_outputs(set, sc, res);
  if (done.status == run::CommitResult::Status::Interrupted) return interrupted_exit();
  if (!a.quiet) {
    std::cout << done.table_md << "\n";
    std::cout << fmt::format("Simulated {} case(s) in {:.2f} s wall. Outputs in {}/\n",
                             res.runs.size(), res.wall_s, a.out_dir);
  }
  return 0;
}

void add_run_options(CLI::App* cmd, RunArgs& a) {
  cmd->add_option("--out", a.out_dir,
                  a.out_dir.empty() ? "Output directory (default: out/<scenario name>)"
                                    : "Output directory")
      ->check(non_empty_dir());
  cmd->add_option("-j,--jobs", a.jobs, "Threads running cases and formatting traces (default: all cores)")
      ->check(CLI::Range(1, 4096));
  cmd->add_option("--trace-every", a.trace_every, "Write every N-th trace row (thins long runs)")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--trace-columns", a.trace_columns,
                  "Columns of trace.csv / trace.h5: a comma list of column names and groups "
                  "(all, time, state, commands, applied, rotors, wind, guidance, reference, awc, "
                  "regimes; docs/trace.md); t is always kept (default: all)");

  cmd->add_flag("--no-trace", a.no_trace,
                "Do not record or write traces (so no figures and no report.html; not with "
                "--format mat|both)");
  cmd->add_flag("--no-figures", a.no_figures, "Skip the figures and report.html");
  cmd->add_option("--video", a.video,
                  "Also write an MP4 of the flight's playback to FILE (needs ffmpeg and gnuplot)");
  cmd->add_option("--format", a.format, "Trace and summary format: csv, mat (MATLAB v5) or both")
      ->check(CLI::IsMember({"csv", "mat", "both"}));
  cmd->add_option("--trace-format", a.trace_format,
                  "Per-case trace files: csv (trace.csv), hdf5 (trace.h5) or both")
      ->check(CLI::IsMember({"csv", "hdf5", "both"}));
  cmd->add_option("--set", a.sets,
                  "Override a scenario key, KEY=VALUE (TOML value), e.g. --set wind.magnitude=2.5")
      ->take_all();
  cmd->add_option("--gains", a.gains,
                  "Gains: scenario (the [gains] section) or design (solve LMIs (21), (40))")
      ->check(CLI::IsMember({"scenario", "design"}));
  cmd->add_flag("-q,--quiet", a.quiet, "Do not print the table");
}

// The GainDesignRequest fields that options of `awquad design` set: a validate() error names
// the option the user typed, not the field.
void validate_design_request(const design::GainDesignRequest& req) {
  static const std::pair<std::string_view, std::string_view> kOptionOf[] = {
      {"GainDesignRequest.attitude.fixed_K_omega", "--fix-K-omega-attitude"},
      {"GainDesignRequest.thrust.fixed_K_omega", "--fix-K-omega-thrust"},
      {"GainDesignRequest.attitude.margin", "--margin"},
      {"GainDesignRequest.thrust.margin", "--margin"},
  };
  try {
    req.validate();
  } catch (const InputError& e) {
    const std::string_view msg = e.what();
    for (const auto& [field, option] : kOptionOf)
      if (msg.substr(0, field.size()) == field && msg.substr(field.size(), 1) == " ")
        throw InputError(std::string(option) + std::string(msg.substr(field.size())));
    throw;
  }
}

}  // namespace

InputPhase::InputPhase() { g_input_phase.fetch_add(1); }
InputPhase::~InputPhase() { end(); }
void InputPhase::end() {
  if (!ended_) g_input_phase.fetch_sub(1);
  ended_ = true;
  // A signal that came just before the end was caught as a stop request: honoured by the caller.
}

const std::atomic<bool>& stop_flag() { return g_stop; }
int stop_signal() { return g_signal.load(); }

void register_core_commands(CLI::App& app, CommandRegistry& reg) {
  static RunArgs paper_args, run_args;
  paper_args.out_dir = "out/paper";  // run and compare: out/<scenario name> (default_out_dir)

  CLI::App* paper = app.add_subcommand("paper", "Reproduce the paper: the three cases and Table I");
  add_run_options(paper, paper_args);
  reg.add(paper, [] { return run_scenario(paper_args); });

  CLI::App* run = app.add_subcommand("run", "Run a scenario file");
  run->add_option("scenario", run_args.scenario_path, "Scenario TOML file")->required();
  CLI::Option* one_case =
      run->add_option("--case", run_args.case_key, "Case: 1, 2, 3, a case name, or all");
  add_run_options(run, run_args);
  // Either one --case or one --cases list: both together is an error, not a silent choice.
  run->add_option("--cases", run_args.case_list,
                  "Several cases, comma separated (names or 1, 2, ...); not with --case")
      ->delimiter(',')
      ->excludes(one_case);
  reg.add(run, [] { return run_scenario(run_args); });

  static RunArgs compare_args;
  CLI::App* compare = app.add_subcommand(
      "compare", "Run a set of cases (saturation, allocation, AWC) side by side into one table");
  compare->add_option("scenario", compare_args.scenario_path, "Scenario TOML file (its [[cases]])")
      ->required();
  compare->add_option("--cases", compare_args.case_list,
                      "Cases to compare, comma separated (default: all of the scenario's)")
      ->delimiter(',');
  add_run_options(compare, compare_args);
  reg.add(compare, [] { return run_scenario(compare_args); });

  static std::string design_scenario, design_out = "out/design";
  static std::optional<double> fix_att, fix_thr;
  static double margin = 0.0;
  CLI::App* des = app.add_subcommand("design", "Solve the paper's LMIs (21) and (40) for the gains");
  des->add_option("scenario", design_scenario, "Scenario TOML (vehicle mass); default: the paper's");
  des->add_option("--out", design_out, "Output directory (design.json)")->check(non_empty_dir());
  // Ranges: the design's bounds on K_omega (design::VariableBounds) and kMaxDesignMargin.
  const design::VariableBounds kb;
  des->add_option("--fix-K-omega-attitude", fix_att, "Fix K_omega_i in (21), e.g. 0.9605")
      ->check(CLI::Range(*kb.lower, *kb.upper));
  des->add_option("--fix-K-omega-thrust", fix_thr, "Fix K_omega of the z loop in (40), e.g. 0.9019")
      ->check(CLI::Range(*kb.lower, *kb.upper));
  des->add_option("--margin", margin, "Require LMI <= -eps I (reported infeasible for eps > 0)")
      ->check(CLI::Range(0.0, design::kMaxDesignMargin));
  static std::string aw_design;
  static bool aw_analysis = false;
  static double aw_speed = 0.0;
  static int aw_points = 0;
  des->add_option("--antiwindup", aw_design,
                  "regional: static anti-windup for the cascaded loop with a certified region of "
                  "attraction (generalized sector condition on the rotor box; docs/design.md)")
      ->check(CLI::IsMember({"regional"}));
  des->add_flag("--analysis", aw_analysis, "With --antiwindup: certify the loop without anti-windup");
  des->add_option("--speed", aw_speed, "With --antiwindup: trim speed along W x [m/s] (0: hover)")
      ->check(CLI::Range(0.0, 30.0));
  des->add_option("--simulate", aw_points,
                  "With --antiwindup: fly this many seeded points of the region (linear and "
                  "nonlinear loop)")
      ->check(CLI::Range(0, 100000));
  static int aw_directions = 0;
  des->add_option("--conservatism", aw_directions,
                  "With --antiwindup: the largest scaling of E(P) whose boundary points (this many "
                  "seeded directions) all converge in the nonlinear loop")
      ->check(CLI::Range(0, 10000));
  reg.add(des, [] {
    InputPhase input;  // reading and the LMI design: SIGINT ends at once
    const sim::Scenario sc =
        design_scenario.empty() ? io::paper_scenario() : io::load_scenario(design_scenario);
    if (!aw_design.empty()) {
      const design::QuadrotorRegionalDesign d = design::design_quadrotor_regional(
          sim::regional_design_request(sc, aw_speed, !aw_analysis));
      std::optional<design::RegionSimulation> s;
      if (aw_points > 0 && d.result.status == design::RegionalAwResult::Status::Designed)
        s = design::simulate_region(d, aw_points, 2026);
      std::cout << design::regional_text(d, s ? &*s : nullptr);
      if (aw_directions > 0 && d.result.status == design::RegionalAwResult::Status::Designed) {
        const double c = design::largest_converging_scale(d, aw_directions, 2027);
        std::cout << fmt::format(
            "Conservatism: every one of {} boundary directions converges in the nonlinear loop up "
            "to {:.3g} x the certified ellipsoid (radius {:.3g} in scaled units; search cap 64)\n",
            aw_directions, c, c * d.result.radius);
      }
      return d.result.status == design::RegionalAwResult::Status::Designed ? 0 : 1;
    }
    design::GainDesignRequest req;
    req.mass_kg = sc.vehicle.mass_kg;
    req.attitude.fixed_K_omega = fix_att;
    req.thrust.fixed_K_omega = fix_thr;
    req.attitude.margin = req.thrust.margin = margin;
    validate_design_request(req);
    const design::GainDesignReport rep = design::design_gains(req);
    std::cout << io::design_text(rep, req.mass_kg);
    input.end();
    io::make_directories(design_out);
    io::write_file_atomic(design_out + "/design.json", io::design_json(rep, req.mass_kg));
    std::cout << "Wrote " << design_out << "/design.json\n";
    return rep.status == design::GainDesignReport::Status::Designed ? 0 : 1;
  });

  static bool resolved = false;
  CLI::App* show = app.add_subcommand("scenario", "Print the built-in paper scenario (TOML)");
  show->add_flag("--resolved", resolved, "Print every key with its resolved value");
  reg.add(show, [] {
    if (resolved)
      std::cout << io::write_scenario(io::paper_scenario());
    else
      std::cout << io::paper_scenario_toml();
    return 0;
  });
}

namespace {
// The last guard on a message's length (user text in it is already shortened by user_text()).
std::string capped(std::string_view msg) {
  constexpr std::size_t kMax = 4000;
  if (msg.size() <= kMax) return std::string(msg);
  return fmt::format("{}... ({} bytes)", msg.substr(0, kMax), msg.size());
}
}  // namespace

int run_cli(int argc, char** argv) {
  CLI::App app{"awquad: anti-windup guidance and control of quadrotors (Shahbazzadeh & Richards)"};
  app.require_subcommand(1);
  app.option_defaults()->always_capture_default();  // --help shows every default
  app.set_version_flag("--version", std::string("awquad ") + kVersion, "Print the version and exit");
  CommandRegistry reg;
  install_signal_handlers();
  register_core_commands(app, reg);
  for (const auto& extra : extra_command_modules()) extra(app, reg);
  drop_empty_defaults(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    const UsageError u = usage_error(app, e);
    std::cerr << "awquad: error: " << u.message << "\n" << u.hint << "\n";
    return 2;
  }
  try {
    for (const auto& e : reg.entries)
      if (e.command->parsed()) return e.handler();
  } catch (const InputError& e) {
    std::cerr << "awquad: error: " << capped(e.what()) << "\n";
    return 2;
  } catch (const io::OutputError& e) {
    std::cerr << "awquad: output error: " << capped(e.what()) << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "awquad: failed: " << capped(e.what()) << "\n";
    return 1;
  }
  return 2;
}

}  // namespace awquad::app
