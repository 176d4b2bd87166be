#include "awquad/study/bench.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <unistd.h>
#include <cstdio>
#include <random>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <sstream>
#include <oneapi/tbb/info.h>
#include <thread>

#include "awquad/actuation/mixer.hpp"
#include "awquad/control/awc_controller.hpp"
#include "awquad/guidance/grid_planner.hpp"
#include "awquad/io/outputs.hpp"
#include "awquad/io/scenario_file.hpp"
#include "awquad/io/trace_files.hpp"
#include "awquad/model/rigid_body.hpp"
#include "awquad/run/cases.hpp"
#include "awquad/sim/closed_loop.hpp"
#include "awquad/study/sweep.hpp"
#include "awquad/world/range_sensor.hpp"
#include "awquad/world/world.hpp"

namespace awquad::study {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// Repeats f (which returns {work units, seconds}) and summarises rate or time.
template <class F>
Figure measure(const std::string& name, const std::string& unit, bool rate, int repeats, F f) {
  std::vector<double> v;
  for (int r = 0; r < repeats; ++r) {
    const auto [units, secs] = f();
    v.push_back(rate ? units / secs : secs);
  }
  std::sort(v.begin(), v.end());
  Figure fig;
  fig.name = name;
  fig.unit = unit;
  fig.best = rate ? v.back() : v.front();
  fig.median = v[v.size() / 2];
  return fig;
}

volatile double g_sink = 0.0;  // keeps results alive

}  // namespace

}  // namespace awquad::study

/// The region callgrind counts (`--toggle-collect=awquad_probe_region`): everything `work` does,
/// callees included. extern "C" and never inlined, so the name is stable.
extern "C" __attribute__((noinline)) void awquad_probe_region(const std::function<void()>& work) {
  work();
  __asm__ volatile("" ::: "memory");
}

namespace awquad::study {

namespace {

/// The poses (p_W, R_WB) of the scans of one run: the true state at every control step whose
/// index is a multiple of control_rate / sensor rate, as the loop scans them.
std::vector<std::pair<Vec3, Mat3>> scan_poses(const sim::Scenario& sc, const sim::CaseSpec& cs) {
  sim::ClosedLoop loop(sc, cs);
  const auto every = std::max<long>(
      1, std::lround(sc.simulation.control_rate_hz / sc.sensor.rate_hz));
  std::vector<std::pair<Vec3, Mat3>> poses;
  while (!loop.done()) {
    const sim::StepView& v = loop.step();
    if (v.k % every == 0) poses.emplace_back(v.x.p_W, v.x.R_WB());
  }
  return poses;
}

/// Whether `valgrind` is an executable on PATH.
bool valgrind_on_path() {
  const char* path = std::getenv("PATH");
  if (!path) return false;
  std::stringstream ss(path);
  for (std::string dir; std::getline(ss, dir, ':');) {
    if (dir.empty()) continue;
    const std::filesystem::path f = std::filesystem::path(dir) / "valgrind";
    if (::access(f.c_str(), X_OK) == 0) return true;
  }
  return false;
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (const char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

sim::Scenario clutter_scenario(int n, std::uint64_t seed) {
  sim::Scenario sc = io::paper_pillar_scenario();
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const auto uni = [&](double lo, double hi) { return lo + (hi - lo) * u01(g); };
  const Vec3 a = sc.start_W, b = sc.goal_W;
  const Vec3 mid = 0.5 * (a + b);
  const auto distance_to_line = [&](const Vec3& p) {
    const Vec3 ab = b - a;
    const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    return (p - (a + t * ab)).norm();
  };
  while (static_cast<int>(sc.obstacles.size()) < n + 1) {
    const Vec3 c(mid.x() + uni(-25.0, 25.0), mid.y() + uni(-25.0, 25.0), uni(0.5, 3.5));
    const double kind = u01(g);
    world::Obstacle o;
    double reach = 0.0;  // farthest point from the centre
    if (kind < 1.0 / 3.0) {
      const Vec3 size(uni(0.2, 0.8), uni(0.2, 0.8), uni(0.2, 0.8));
      o = world::Box{c, size};
      reach = 0.5 * size.norm();
    } else if (kind < 2.0 / 3.0) {
      const double r = uni(0.05, 0.3), h = uni(0.5, 3.0);
      o = world::Cylinder{c, r, h};
      reach = std::hypot(r, 0.5 * h);
    } else {
      const double r = uni(0.1, 0.4);
      o = world::Sphere{c, r};
      reach = r;
    }
    if (distance_to_line(c) < reach + 2.5) continue;
    sc.obstacles.push_back(o);
  }
  sc.name = fmt::format("clutter{}", n);
  sc.validate();
  return sc;
}

sim::Scenario planner_scenario() {
  sim::Scenario sc = io::paper_pillar_scenario();
  sc.guidance_choice = {guidance::kGridPlannerKind, {}};
  sc.name = "planner";
  sc.validate();
  return sc;
}

const std::vector<std::string>& probe_names() {
  static const std::vector<std::string> names = {
      "paper-step",      "planner-step",      "paper-ray",       "clutter1000-step",
      "clutter1000-ray", "clutter10000-step", "clutter10000-ray"};
  return names;
}

int run_probe(const std::string& name) {
  if (std::find(probe_names().begin(), probe_names().end(), name) == probe_names().end()) {
    fmt::print(stderr, "awquad bench: unknown probe '{}'\n", name);
    return 2;
  }
  const sim::Scenario sc = name.rfind("clutter10000-", 0) == 0  ? clutter_scenario(10000)
                           : name.rfind("clutter1000-", 0) == 0 ? clutter_scenario(1000)
                           : name.rfind("planner-", 0) == 0     ? planner_scenario()
                                                                : io::paper_pillar_scenario();
  const sim::CaseSpec& case3 = sc.cases.at(2);
  double units = 0.0;
  const std::string what = name.substr(name.find('-') + 1);
  if (what == "step") {
    sim::RunOptions no_trace;
    no_trace.record_trace = false;
    sim::RunResult r;
    awquad_probe_region([&] { r = sim::run_case(sc, case3, no_trace); });
    units = static_cast<double>(r.metrics.control_steps);
    fmt::print(stderr, "awquad bench: probe {}: {} after {} control steps\n", name,
               sim::to_string(r.metrics.outcome), r.metrics.control_steps);
  } else if (what == "ray") {
    const auto poses = scan_poses(sc, case3);
    const world::World w(sc.obstacles);
    const world::RangeSensor sensor(sc.sensor);
    std::vector<Vec3> hits;
    hits.reserve(sensor.ray_count());
    std::size_t n_hits = 0;
    awquad_probe_region([&] {
      for (const auto& [p, R] : poses) {
        sensor.scan(w, p, R, hits);
        n_hits += hits.size();
      }
    });
    units = static_cast<double>(poses.size() * sensor.ray_count());
    g_sink = g_sink + static_cast<double>(n_hits);
  }
  fmt::print("units {}\n", units);
  return 0;
}

std::vector<Figure> count_instructions(const std::string& exe, bool verbose) {
  std::vector<Figure> out;
  if (!valgrind_on_path()) return out;
  const std::string dir = (std::filesystem::temp_directory_path() /
                           fmt::format("awquad_bench_cg_{}", static_cast<long>(::getpid())))
                              .string();
  io::make_directories(dir);
  for (const std::string& name : probe_names()) {
    if (verbose) fmt::print(stderr, "awquad bench: instructions of {} (callgrind)\n", name);
    const std::string cg = dir + "/callgrind.out." + name;
    const std::string cmd = fmt::format(
        "valgrind --tool=callgrind -q --callgrind-out-file={} --collect-atstart=no "
        "--toggle-collect=awquad_probe_region {} bench --probe {}",
        shell_quote(cg), shell_quote(exe), shell_quote(name));
    double units = 0.0;
    if (FILE* f = ::popen(cmd.c_str(), "r")) {
      char line[256];
      while (std::fgets(line, sizeof line, f))
        if (std::sscanf(line, "units %lf", &units) == 1) break;
      while (std::fgets(line, sizeof line, f)) {
      }
      if (::pclose(f) != 0) units = 0.0;
    }
    double ir = 0.0;
    std::ifstream in(cg);
    for (std::string line; std::getline(in, line);)
      if (line.rfind("summary:", 0) == 0 || line.rfind("totals:", 0) == 0)
        ir = std::max(ir, std::strtod(line.c_str() + line.find(':') + 1, nullptr));
    Figure fig;
    fig.name = fmt::format("instructions: {}", name);
    fig.unit = name.size() > 4 && name.ends_with("-ray") ? "instr/ray" : "instr/step";
    if (units > 0.0 && ir > 0.0) {
      fig.best = fig.median = ir / units;
      fig.note = fmt::format("callgrind: {:.4g} instructions / {:.0f} {}", ir, units,
                             fig.unit == "instr/ray" ? "rays" : "control steps");
    } else {
      fig.best = fig.median = std::nan("");
      fig.note = "callgrind failed: " + cmd;
    }
    out.push_back(fig);
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  // The clutter targets as instruction ratios: per control step against the paper's scene.
  const auto per = [&](const std::string& probe) {
    for (const Figure& f : out)
      if (f.name == "instructions: " + probe) return f.best;
    return std::nan("");
  };
  for (const char* n : {"planner", "clutter1000", "clutter10000"}) {
    Figure f;
    f.name = fmt::format("instructions: {}-step / paper-step", n);
    f.unit = "x";
    f.best = f.median = per(std::string(n) + "-step") / per("paper-step");
    if (std::string(n) == "planner") f.note = "target: under 3";
    out.push_back(f);
  }
  return out;
}

namespace {

/// The bench scene (the paper's case 3 on the one-pillar layout) and its step sizes, which
/// every benchmark reads.
struct BenchScene {
  const sim::Scenario& sc;
  const sim::CaseSpec& case3;
  long steps;                ///< control steps of a run
  double dt_c;               ///< control period [s]
  int nsub;                  ///< plant substeps per control step
  double dt;                 ///< plant step [s]
  sim::RunOptions no_trace;  ///< runs without a trace
};

/// (a) The plant alone: RK4 steps driven by a fixed rotor-speed sequence (around hover,
/// each rotor modulated at its own frequency), restarted every 1000 steps.
void bench_plant(const BenchScene& b, const BenchOptions& opt, std::vector<Figure>& out) {
  const sim::Scenario& sc = b.sc;
  const long steps = b.steps;
  const double dt = b.dt;
  const actuation::Mixer mixer(sc.vehicle);
  const double wh = sc.vehicle.hover_rotor_speed();
  std::vector<model::PlantInput> seq(1000);
  for (std::size_t k = 0; k < seq.size(); ++k) {
    RotorVec s = RotorVec::Zero();
    for (int i = 0; i < mixer.rotor_count(); ++i) {
      const double w =
          wh * (1.0 + 0.02 * std::sin(2.0 * M_PI * (i + 1) * static_cast<double>(k) / 1000.0));
      s[i] = w * w;
    }
    const Vec4 u = mixer.channels(s);
    seq[k] = {u[0], u.tail<3>(), Vec3(0.0, 2.0, 0.0)};
  }
  out.push_back(measure(
      "(a) plant alone (RK4 step, fixed rotor-speed sequence)", "steps/s", true, opt.repeats, [&] {
        const long n = 3 * steps;
        model::RigidBodyState x;
        const auto t0 = Clock::now();
        for (long k = 0; k < n; ++k) {
          if (k % 1000 == 0) x = model::RigidBodyState{};
          x = model::rk4_step(sc.vehicle, x, seq[static_cast<std::size_t>(k % 1000)], dt);
        }
        const double secs = seconds_since(t0);
        g_sink = g_sink + x.p_W.x();
        return std::pair<double, double>(static_cast<double>(n), secs);
      }));
}

/// (b) Plant + controller (+ mixer and saturation), case 3, a fixed velocity-command
/// sequence (changing every second), the paper's 30 s at 1 kHz.
void bench_controller(const BenchScene& b, const BenchOptions& opt, std::vector<Figure>& out) {
  const sim::Scenario& sc = b.sc;
  const sim::CaseSpec& case3 = b.case3;
  const long steps = b.steps;
  const double dt_c = b.dt_c;
  const int nsub = b.nsub;
  const double dt = b.dt;
  const Vec3 cmds[4] = {{1.0, -0.5, -0.3}, {0.5, 0.5, 0.0}, {-0.5, 0.2, 0.3}, {0.0, -0.8, 0.0}};
  out.push_back(measure(
      "(b) plant + controller (controller, mixer, saturation, RK4)", "steps/s", true, opt.repeats,
      [&] {
        control::AwcController ctrl(sc.vehicle, sc.controller, dt_c, case3.awc, case3.saturation);
        model::RigidBodyState x;
        x.p_W = sc.start_W;
        ctrl.reset(x);
        double last_T = sc.vehicle.mass_kg * sc.vehicle.gravity;
        control::ControlInput in;
        control::ControlOutput co;
        const auto t0 = Clock::now();
        for (long k = 0; k < steps; ++k) {
          const Vec3& vc = cmds[(k / 1000) % 4];
          const Vec3 acc =
              model::translational_acceleration_eq3(sc.vehicle, x.R_WB(), last_T, Vec3::Zero());
          in.x = x;
          in.vel_c_W = vc;
          in.accel_meas_W = acc;
          ctrl.step(in, co);
          const actuation::ActuatorOutput act = ctrl.mixer().apply(co.u_cmd, case3.saturation);
          ctrl.commit(act);
          last_T = act.u_app[0];
          const model::PlantInput u{act.u_app[0], act.u_app.tail<3>(), Vec3::Zero()};
          for (int s = 0; s < nsub; ++s) x = model::rk4_step(sc.vehicle, x, u, dt);
        }
        const double secs = seconds_since(t0);
        g_sink = g_sink + x.p_W.x();
        return std::pair<double, double>(static_cast<double>(steps), secs);
      }));
}

/// (c) The full closed loop (sensor, guidance, controller, rotors, plant), case 3, no trace.
void bench_closed_loop(const BenchScene& b, const BenchOptions& opt, std::vector<Figure>& out) {
  const sim::Scenario& sc = b.sc;
  const sim::CaseSpec& case3 = b.case3;
  const sim::RunOptions& no_trace = b.no_trace;
  out.push_back(measure("(c) full closed loop with sensing (paper case 3, no trace)", "steps/s",
                        true, opt.repeats, [&] {
                          const auto t0 = Clock::now();
                          const sim::RunResult r = sim::run_case(sc, case3, no_trace);
                          const double secs = seconds_since(t0);
                          g_sink = g_sink + r.metrics.distance_m;
                          return std::pair<double, double>(static_cast<double>(r.metrics.control_steps), secs);
                        }));
}

/// (d) The trace step: case 3's rows (every column) written to a trace file, as a run's
/// TraceStreamer writes them, in MB/s of doubles (rows x columns x 8 bytes).
void bench_trace_writing(const BenchScene& b, const BenchOptions& opt, std::vector<Figure>& out) {
  const sim::Scenario& sc = b.sc;
  const sim::CaseSpec& case3 = b.case3;
  const sim::RunResult r = sim::run_case(sc, case3);
  const std::string dir = (std::filesystem::temp_directory_path() /
                           fmt::format("awquad_bench_trace_{}", static_cast<long>(::getpid())))
                              .string();
  io::make_directories(dir);
  const double mb =
      static_cast<double>(r.trace.size() * sim::trace_columns().size() * sizeof(double)) / 1e6;
  for (const bool hdf5 : {false, true}) {
    Figure f = measure(
        fmt::format("(d) trace step: case 3 rows to {} (all columns)",
                    hdf5 ? "trace.h5" : "trace.csv"),
        "MB/s", true, opt.repeats, [&] {
          const auto t0 = Clock::now();
          std::unique_ptr<io::TraceSink> sink;
          if (hdf5)
            sink = io::open_hdf5_trace(dir + "/trace.h5", io::all_trace_columns(), case3.name);
          else
            sink =
                std::make_unique<io::CsvTraceWriter>(dir + "/trace.csv", io::all_trace_columns());
          io::write_trace(r.trace, {sink.get()}, 1);
          sink->close("", "");
          return std::pair<double, double>(mb, seconds_since(t0));
        });
    f.note =
        fmt::format("{} rows x {} columns = {:.1f} MB of doubles per repetition, to the page cache",
                    r.trace.size(), sim::trace_columns().size(), mb);
    out.push_back(f);
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
}

/// (e) Clutter: case 3 (30 s) in clutter_scenario(1000) and (10000) against the paper's one
/// obstacle, the three runs interleaved within each repetition; ratios of the time per
/// control step (best against best, median against median).
void bench_clutter(const BenchScene& b, const BenchOptions& opt, std::vector<Figure>& out) {
  const sim::Scenario& sc = b.sc;
  const sim::RunOptions& no_trace = b.no_trace;
  const sim::Scenario c1k = clutter_scenario(1000), c10k = clutter_scenario(10000);
  const sim::Scenario* scenes[3] = {&sc, &c1k, &c10k};
  std::vector<double> per_step[3];
  sim::RunMetrics last[3];
  for (int r = 0; r < opt.repeats; ++r)
    for (int i = 0; i < 3; ++i) {
      const auto t0 = Clock::now();
      const sim::RunResult res = sim::run_case(*scenes[i], scenes[i]->cases.at(2), no_trace);
      per_step[i].push_back(seconds_since(t0) / static_cast<double>(res.metrics.control_steps));
      last[i] = res.metrics;
    }
  for (auto& v : per_step) std::sort(v.begin(), v.end());
  for (int i = 1; i < 3; ++i) {
    Figure f;
    f.name = fmt::format(
        "(e) clutter: {} obstacles over 50 m x 50 m against the paper's one, "
        "time per control step",
        i == 1 ? "1,000" : "10,000");
    f.unit = "x";
    f.best = per_step[i].front() / per_step[0].front();
    f.median = per_step[i][per_step[i].size() / 2] / per_step[0][per_step[0].size() / 2];
    f.note = fmt::format("case 3: {} control steps, {}; paper: {} steps, {}", last[i].control_steps,
                         sim::to_string(last[i].outcome), last[0].control_steps,
                         sim::to_string(last[0].outcome));
    out.push_back(f);
  }
}

/// (f) The planner: case 3 (30 s) of the bench scene flown with `[guidance] kind = "grid_astar"`
/// (planner_scenario()) against the paper's guidance, the two runs interleaved within each
/// repetition; ratio of the time per control step (best against best, median against median).
void bench_planner(const BenchScene& b, const BenchOptions& opt, std::vector<Figure>& out) {
  const sim::Scenario planner = planner_scenario();
  const sim::Scenario* scenes[2] = {&b.sc, &planner};
  std::vector<double> per_step[2];
  sim::RunMetrics last[2];
  for (int r = 0; r < opt.repeats; ++r)
    for (int i = 0; i < 2; ++i) {
      const auto t0 = Clock::now();
      const sim::RunResult res = sim::run_case(*scenes[i], scenes[i]->cases.at(2), b.no_trace);
      per_step[i].push_back(seconds_since(t0) / static_cast<double>(res.metrics.control_steps));
      last[i] = res.metrics;
    }
  for (auto& v : per_step) std::sort(v.begin(), v.end());
  Figure f;
  f.name = "(f) planner: grid_astar against the paper's guidance, time per control step";
  f.unit = "x";
  f.best = per_step[1].front() / per_step[0].front();
  f.median = per_step[1][per_step[1].size() / 2] / per_step[0][per_step[0].size() / 2];
  f.note =
      fmt::format("case 3: grid_astar {} control steps, {}; paper {} steps, {}; target: under 3",
                  last[1].control_steps, sim::to_string(last[1].outcome), last[0].control_steps,
                  sim::to_string(last[0].outcome));
  out.push_back(f);
}

/// The paper run: three 30 s cases, default sensor, no traces and no figures.
void bench_paper_run(const BenchScene& b, const BenchOptions& opt, std::vector<Figure>& out) {
  const sim::Scenario& sc = b.sc;
  const sim::RunOptions& no_trace = b.no_trace;
  Figure par = measure(
      "paper run: 3 cases x 30 s in parallel (as `awquad paper --no-trace --no-figures`)", "s",
      false, opt.repeats, [&] {
        const auto t0 = Clock::now();
        // The run layer's path (run::run_cases), one thread per case.
        run::RunPlan plan;
        plan.jobs = static_cast<int>(sc.cases.size());
        plan.hold_traces = false;
        const run::CasesResult res = run::run_cases(sc, run::plan_cases(sc, std::nullopt, plan));
        for (const auto& r : res.runs) g_sink = g_sink + r.metrics.distance_m;
        return std::pair<double, double>(1.0, seconds_since(t0));
      });
  par.note = "run::run_cases only: excludes reading the scenario and writing the tables";
  out.push_back(par);
  out.push_back(
      measure("paper run: 3 cases x 30 s one after another (1 core)", "s", false, opt.repeats, [&] {
        const auto t0 = Clock::now();
        for (const auto& cs : sc.cases)
          g_sink = g_sink + sim::run_case(sc, cs, no_trace).metrics.distance_m;
        return std::pair<double, double>(1.0, seconds_since(t0));
      }));
}

/// Sweep throughput: closed-loop 30 s runs of a gust-magnitude sweep over `jobs` threads.
void bench_sweep(const BenchOptions& opt, int jobs, std::vector<Figure>& out) {
  // The bench scene as the sweep's scenario file (a study names its scenario by path), in a
  // fresh directory of its own under TMPDIR (mkdtemp: nothing planted there is written through).
  const io::ScratchDir scratch((std::filesystem::temp_directory_path() / "awquad-bench").string());
  const std::filesystem::path scene = std::filesystem::path(scratch.path()) / "bench.toml";
  io::write_file_atomic(scene.string(), std::string(io::paper_pillar_scenario_toml()));
  StudyDefinition def;
  def.name = "bench";
  def.scenario = scene.string();
  const int samples = std::max(1, (opt.sweep_runs + 2) / 3);
  def.params = {
      fmt::format("wind.magnitude=0:{}:{}", 3.0 / samples, 3.0 * (samples - 1) / samples)};
  const Sweep sweep(def, jobs);
  RunSettings rs;
  rs.jobs = jobs;
  Figure f = measure(fmt::format("sweep: closed-loop 30 s runs on {} thread(s)", jobs), "runs/s",
                     true, std::max(1, opt.repeats / 2), [&] {
                       const auto t0 = Clock::now();
                       const auto rows = run_sweep(sweep, rs);
                       return std::pair<double, double>(static_cast<double>(rows.size()),
                                                        seconds_since(t0));
                     });
  f.note = fmt::format(
      "{} runs ({} gust magnitudes x 3 cases) per repetition, scenario "
      "parsing included",
      sweep.run_count({}), sweep.sample_count());
  out.push_back(f);
}

}  // namespace

std::vector<Figure> run_benchmarks(const BenchOptions& opt, bool verbose) {
  const sim::Scenario sc = io::paper_pillar_scenario();
  const auto& S = sc.simulation;
  sim::RunOptions no_trace;
  no_trace.record_trace = false;
  const BenchScene b{sc,
                     sc.cases.at(2),
                     S.control_steps(),
                     S.control_dt(),
                     S.substeps(),
                     S.control_dt() / S.substeps(),
                     no_trace};
  std::vector<Figure> out;
  const auto say = [&](const std::string& s) {
    if (verbose) fmt::print(stderr, "awquad bench: {}\n", s);
  };
  say("plant alone");
  bench_plant(b, opt, out);
  say("plant + controller");
  bench_controller(b, opt, out);
  say("full closed loop");
  bench_closed_loop(b, opt, out);
  say("trace writing");
  bench_trace_writing(b, opt, out);
  say("clutter (1,000 and 10,000 obstacles)");
  bench_clutter(b, opt, out);
  say("planner (grid_astar)");
  bench_planner(b, opt, out);
  say("paper run");
  bench_paper_run(b, opt, out);
  const int jobs = opt.jobs > 0 ? opt.jobs : tbb::info::default_concurrency();
  say(fmt::format("sweep on {} thread(s)", jobs));
  bench_sweep(opt, jobs, out);
  return out;
}

std::string machine_description() {
  std::string model = "unknown CPU";
  std::ifstream cpu("/proc/cpuinfo");
  for (std::string line; std::getline(cpu, line);)
    if (line.rfind("model name", 0) == 0) {
      model = line.substr(line.find(':') + 2);
      break;
    }
  std::string load = "?";
  std::ifstream la("/proc/loadavg");
  if (la) std::getline(la, load);
  return fmt::format("CPU: {}; cores: {} (hardware_concurrency), {} for oneTBB; load average "
                     "(1, 5, 15 min; runnable/total; last pid): {}",
                     model, std::thread::hardware_concurrency(), tbb::info::default_concurrency(),
                     load);
}

std::string figures_markdown(const std::vector<Figure>& figures) {
  std::string s = "| measurement | best | median | unit |\n|---|---:|---:|---|\n";
  for (const Figure& f : figures) {
    const auto num = [&](double v) {
      if (f.unit == "s") return fmt::format("{:.3f}", v);
      if (f.unit.rfind("instr", 0) == 0) return fmt::format("{:.1f}", v);
      if (f.unit == "x") return fmt::format("{:.2f}", v);
      return fmt::format("{:.4g}", v);
    };
    s += fmt::format("| {}{} | {} | {} | {} |\n", f.name, f.note.empty() ? "" : " (" + f.note + ")",
                     num(f.best), num(f.median), f.unit);
  }
  return s;
}

}  // namespace awquad::study
