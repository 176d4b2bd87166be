// awquad._core: the compiled part of the Python module `awquad` (pybind11; docs/python.md).
//
// It binds the library as it is: scenarios are read by io::read_scenario (the `--set`
// overrides, their validation and messages are the CLI's), runs of cases are the run layer's
// run::plan_cases / run::run_cases (the CLI's selection, messages and memory check), metrics and
// tables are run::case_tables (the CLI's summary.json, table.md, table.csv), sweeps are
// study::run_sweep on one shard. The pure-Python part (python/awquad/__init__.py) builds dicts,
// numpy views, pandas frames and the Dask submission on top.
//
// The GIL is released while C++ runs. Long calls (runs, sweeps) run on a worker thread while
// the calling thread waits without the GIL and, between waits, runs Python's signal handlers
// (PyErr_CheckSignals): a KeyboardInterrupt sets the loop's stop_requested flag, the worker
// stops at its next check and the KeyboardInterrupt is re-raised.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "awquad/design/paper_lmis.hpp"
#include "awquad/io/input_file.hpp"
#include "awquad/io/outputs.hpp"
#include "awquad/io/scenario_file.hpp"
#include "awquad/math/error.hpp"
#include "awquad/run/cases.hpp"
#include "awquad/sim/closed_loop.hpp"
#include "awquad/sim/resolve_gains.hpp"
#include "awquad/sim/trace.hpp"
#include "awquad/study/course.hpp"
#include "awquad/study/sweep.hpp"
#include "awquad/world/course.hpp"
#include "awquad/version.hpp"
#include "allocators.hpp"
#include "batch.hpp"
#include "controllers.hpp"
#include "design.hpp"
#include "guidance.hpp"

namespace py = pybind11;
using namespace awquad;

namespace {

// ---- Scenarios -------------------------------------------------------------------------------

/// A scenario as the CLI builds one: TOML text, the name of its source in messages, and the
/// `--set` overrides applied in order; `resolved` is io::read_scenario of the three.
struct PyScenario {
  std::string text;
  std::string source;
  std::vector<io::Override> overrides;
  sim::Scenario resolved;

  static PyScenario make(std::string text, std::string source, std::vector<io::Override> ov = {}) {
    PyScenario s{std::move(text), std::move(source), std::move(ov), {}};
    s.resolved = io::read_scenario(s.text, s.source, s.overrides);
    return s;
  }
  /// `--set key=value` with value as TOML text; on an error nothing changes.
  void set(const std::string& key, const std::string& toml_value) {
    std::vector<io::Override> ov = overrides;
    ov.push_back({key, toml_value});
    resolved = io::read_scenario(text, source, ov);
    overrides = std::move(ov);
  }
  /// Several `--set`s at once, in order (each is checked against the scenario they make).
  void set_many(const std::vector<std::pair<std::string, std::string>>& kv) {
    std::vector<io::Override> ov = overrides;
    for (const auto& [k, v] : kv) ov.push_back({k, v});
    resolved = io::read_scenario(text, source, ov);
    overrides = std::move(ov);
  }
  /// The scenario a run uses: gains designed by the LMIs when [design] gains = "design".
  sim::Scenario for_run() const {
    sim::Scenario sc = resolved;
    sim::resolve_gains(sc);
    return sc;
  }
};

// ---- Interruptible calls ------------------------------------------------------------------------

/// Runs f() on a worker thread; the caller waits without the GIL and runs the Python signal
/// handlers whenever woken (every 50 ms). On a Python exception from them (KeyboardInterrupt)
/// `stop` is set, f is waited for and the exception is re-raised.
template <class F>
auto call_interruptible(F&& f, std::atomic<bool>& stop) -> decltype(f()) {
  auto fut = std::async(std::launch::async, std::forward<F>(f));
  for (;;) {
    std::future_status st;
    {
      py::gil_scoped_release nogil;
      st = fut.wait_for(std::chrono::milliseconds(50));
    }
    if (st == std::future_status::ready) return fut.get();
    if (PyErr_CheckSignals() != 0) {
      stop.store(true);
      {
        py::gil_scoped_release nogil;
        fut.wait();
      }
      try {
        (void)fut.get();
      } catch (...) {  // the run's own outcome does not matter any more
      }
      throw py::error_already_set();
    }
  }
}

// ---- Traces as numpy arrays ---------------------------------------------------------------------

// A trace is the library's own recording (sim::Trace, one sim::TraceRow of doubles per row, in
// registry order): the numpy array views it where it lies, owned by a capsule.
#define AWQUAD_COUNT_COLUMN(name, unit, group, value) +1
constexpr std::size_t kTraceColumns = 0 AWQUAD_TRACE_COLUMNS(AWQUAD_COUNT_COLUMN);
#undef AWQUAD_COUNT_COLUMN
static_assert(sizeof(sim::TraceRow) == kTraceColumns * sizeof(double) &&
                  std::is_standard_layout_v<sim::TraceRow>,
              "a TraceRow is its columns' doubles, in order, without padding");

/// Column c of the registry is the c-th double of a TraceRow (checked once at import).
void check_row_layout() {
  const auto& cols = sim::trace_columns();
  sim::TraceRow r{};
  const char* base = reinterpret_cast<const char*>(&r);
  if (cols.size() != kTraceColumns) throw std::logic_error("trace registry: column count");
  for (std::size_t c = 0; c < cols.size(); ++c)
    if (reinterpret_cast<const char*>(&(r.*(cols[c].member))) - base !=
        static_cast<std::ptrdiff_t>(c * sizeof(double)))
      throw std::logic_error(std::string("trace registry: column out of place: ") + cols[c].name);
}

/// A 2-D numpy array (rows x columns) viewing the trace, which a capsule owns: no copy, and no
/// Python object per element. trace[name] in Python is one column of it (a strided view).
py::array to_numpy(sim::Trace&& t) {
  auto* owned = new sim::Trace(std::move(t));
  py::capsule keep(owned, [](void* p) { delete static_cast<sim::Trace*>(p); });
  const auto item = static_cast<py::ssize_t>(sizeof(double));
  return py::array(py::dtype::of<double>(),
                   {static_cast<py::ssize_t>(owned->size()), static_cast<py::ssize_t>(kTraceColumns)},
                   {static_cast<py::ssize_t>(sizeof(sim::TraceRow)), item},
                   reinterpret_cast<const double*>(owned->data()), keep);
}

// ---- Runs ---------------------------------------------------------------------------------------

/// A case as the CLI's --case takes it: a Python int (any size: its decimal text, so that
/// Scenario::find_case checks the range and raises InputError) or a name.
std::string case_key(const py::handle& h) {
  if (py::isinstance<py::bool_>(h))
    throw InputError("case = " + std::string(py::str(h)) +
                     ": expected a 1-based case index or a case name");
  if (py::isinstance<py::int_>(h)) return std::string(py::str(h));
  if (!py::isinstance<py::str>(h))
    throw InputError("case: expected a 1-based case index or a case name, found a " +
                     std::string(py::str(py::type::of(h).attr("__name__"))));
  return h.cast<std::string>();
}

/// The cases of sc (validated, gains resolved) run by the run layer (run/cases.hpp), as
/// `awquad run --cases ...` runs them: the same selection and messages, the same memory check
/// (the traces are held), at most `jobs` threads. Returns the tables of the CLI's outputs
/// (summary.json, table.md, table.csv), the case names and the traces (none when not recorded).
py::tuple run_cases_py(const PyScenario& s, const py::object& case_keys, bool trace, int jobs) {
  const sim::Scenario sc = s.for_run();
  run::CaseKeys keys;
  if (!case_keys.is_none()) {
    keys.emplace();
    for (const auto& k : case_keys) keys->push_back(case_key(k));
  }
  std::atomic<bool> stop{false};
  run::RunPlan plan;
  plan.jobs = jobs;
  plan.hold_traces = trace;
  plan.stop_requested = &stop;
  const run::CaseBatch batch = run::plan_cases(sc, keys, std::move(plan));
  run::CasesResult res = call_interruptible([&] { return run::run_cases(sc, batch); }, stop);
  const run::CaseTables t = run::case_tables(sc, res.runs);
  std::vector<std::string> names;
  for (const auto& r : res.runs) names.push_back(r.case_spec.name);
  py::list arrays;
  if (trace)
    for (auto& r : res.runs) arrays.append(to_numpy(std::move(r.trace)));
  return py::make_tuple(t.summary_json, t.table_md, t.table_csv, names, arrays);
}

/// One case flown by a Python controller, in the calling thread (the controller needs the
/// GIL every step; a KeyboardInterrupt is raised in its step()). The case and the memory
/// check are the run layer's (run::plan_cases), the tables too.
py::tuple run_with_controller_py(const PyScenario& s, const py::handle& key, const py::object& controller,
                                 bool trace) {
  const sim::Scenario sc = s.for_run();
  run::RunPlan plan;
  plan.jobs = 1;
  plan.hold_traces = trace;
  const sim::CaseSpec cs =
      run::plan_cases(sc, std::vector<std::string>{case_key(key)}, plan).cases.at(0);
  python::PyLoopController ctl(controller, sc.vehicle.rotor_count());
  sim::ClosedLoop loop(sc, cs, ctl);
  std::vector<sim::RunResult> runs(1);
  sim::TraceRecorder rec(runs[0].trace);
  if (trace) loop.add_observer(rec);
  runs[0].case_spec = cs;
  runs[0].metrics = loop.run();
  const run::CaseTables t = run::case_tables(sc, runs);
  py::list arrays;
  if (trace) arrays.append(to_numpy(std::move(runs[0].trace)));
  return py::make_tuple(t.summary_json, t.table_md, t.table_csv, std::vector<std::string>{cs.name},
                        arrays);
}

// ---- Stepping -----------------------------------------------------------------------------------

/// sim::ClosedLoop of one case, for a Python loop.
class PyClosedLoop {
 public:
  /// controller: None (the scenario's, the paper's AWC controller) or an awquad.Controller.
  PyClosedLoop(const PyScenario& s, const std::string& key, const py::object& controller)
      : sc_(s.for_run()), cs_(sc_.find_case(key)) {
    sim::LoopOptions opt;
    opt.stop_requested = &stop_;
    if (controller.is_none()) {
      loop_ = std::make_unique<sim::ClosedLoop>(sc_, cs_, opt);
    } else {
      py_ctl_ = std::make_unique<python::PyLoopController>(controller, sc_.vehicle.rotor_count());
      loop_ = std::make_unique<sim::ClosedLoop>(sc_, cs_, *py_ctl_, opt);
    }
  }
  void reset() { loop_->reset(); }
  /// A new run from the given state (unset parts: the scenario's start; rotors at hover unless
  /// given), as sim::ClosedLoop::set_state.
  void set_state(const std::optional<std::vector<double>>& p_W,
                 const std::optional<std::vector<double>>& v_W,
                 const std::optional<std::vector<double>>& q_WB,
                 const std::optional<std::vector<double>>& omega_B,
                 const std::optional<std::vector<double>>& rotor_speeds) {
    const auto get = [](const std::optional<std::vector<double>>& a, const char* name,
                        std::size_t n) {
      if (a && a->size() != n)
        throw InputError(std::string(name) + ": expected " + std::to_string(n) +
                         " numbers, found " + std::to_string(a->size()));
      if (a)
        for (double d : *a)
          if (!std::isfinite(d)) throw InputError(std::string(name) + ": expected finite numbers");
      return a;
    };
    sim::StartState st;
    if (auto a = get(p_W, "p_W", 3)) st.p_W = Vec3((*a)[0], (*a)[1], (*a)[2]);
    if (auto a = get(v_W, "v_W", 3)) st.v_W = Vec3((*a)[0], (*a)[1], (*a)[2]);
    if (auto a = get(omega_B, "omega_B", 3)) st.omega_B = Vec3((*a)[0], (*a)[1], (*a)[2]);
    if (auto a = get(q_WB, "q_WB", 4)) {
      const Quat q((*a)[0], (*a)[1], (*a)[2], (*a)[3]);
      if (!(q.norm() > 1e-6)) throw InputError("q_WB: expected a nonzero quaternion (w, x, y, z)");
      st.q_WB = q.normalized();
    }
    const int n_rotors = loop_->mixer().rotor_count();
    if (auto a = get(rotor_speeds, "rotor_speeds", static_cast<std::size_t>(n_rotors))) {
      st.w_rad_s = RotorVec::Zero();
      for (int j = 0; j < n_rotors; ++j) (*st.w_rad_s)[j] = (*a)[static_cast<std::size_t>(j)];
    }
    loop_->set_state(sim::start_state_of(loop_->scenario(), st), st.w_rad_s);
  }
  void step() {
    if (loop_->done()) throw std::runtime_error("ClosedLoop.step(): the run is done; call reset()");
    loop_->step();
  }
  /// Steps until done() or n steps (n < 0: until done), without the GIL; returns the count.
  long step_n(long n) {
    long k = 0;
    // A Python controller needs the GIL every step: keep it then.
    std::optional<py::gil_scoped_release> nogil;
    if (!py_ctl_) nogil.emplace();
    while (!loop_->done() && (n < 0 || k < n)) {
      loop_->step();
      ++k;
    }
    return k;
  }
  double time() const { return loop_->time(); }
  bool done() const { return loop_->done(); }
  long steps_taken() const { return loop_->steps_taken(); }
  std::string outcome() const { return sim::to_string(loop_->outcome()); }
  py::dict state() const {
    const auto& x = loop_->state();
    py::dict d;
    d["p_W"] = vec(x.p_W);
    d["v_W"] = vec(x.v_W);
    py::array_t<double> q(4);
    auto qm = q.mutable_unchecked<1>();
    qm(0) = x.q_WB.w();
    qm(1) = x.q_WB.x();
    qm(2) = x.q_WB.y();
    qm(3) = x.q_WB.z();
    d["q_WB"] = q;
    d["omega_B"] = vec(x.omega_B);
    return d;
  }
  /// The last step's trace row (the row run() records for it), one double per column.
  py::array_t<double> last_row() const {
    sim::TraceRow r{};
    sim::fill_trace_row(r, loop_->last_step());
    const auto& cols = sim::trace_columns();
    py::array_t<double> a(static_cast<py::ssize_t>(cols.size()));
    auto m = a.mutable_unchecked<1>();
    for (std::size_t c = 0; c < cols.size(); ++c) m(static_cast<py::ssize_t>(c)) = r.*(cols[c].member);
    return a;
  }
  /// The last step's declared controller signals (Controller::signals()): name -> value.
  py::dict last_signals() const {
    const sim::StepView& v = loop_->last_step();
    py::dict d;
    for (std::size_t i = 0; i < v.signals.size(); ++i) d[v.signals[i].name] = v.control.signal[i];
    return d;
  }
  std::string metrics_json() const {
    std::vector<sim::RunResult> runs(1);
    runs[0].case_spec = cs_;
    runs[0].metrics = loop_->metrics();
    return io::summary_json(sc_, runs);
  }
  std::string case_name() const { return cs_.name; }

 private:
  static py::array_t<double> vec(const Vec3& v) {
    py::array_t<double> a(3);
    auto m = a.mutable_unchecked<1>();
    for (py::ssize_t i = 0; i < 3; ++i) m(i) = v[static_cast<Eigen::Index>(i)];
    return a;
  }
  sim::Scenario sc_;
  sim::CaseSpec cs_;
  std::atomic<bool> stop_{false};
  std::unique_ptr<python::PyLoopController> py_ctl_;  // outlives loop_
  std::unique_ptr<sim::ClosedLoop> loop_;
};

// ---- Design -------------------------------------------------------------------------------------

py::tuple design_py(const PyScenario* s, std::optional<double> fix_att, std::optional<double> fix_thr,
                    double margin) {
  design::GainDesignRequest req;
  req.mass_kg = s ? s->resolved.vehicle.mass_kg : io::paper_scenario().vehicle.mass_kg;
  req.attitude.fixed_K_omega = fix_att;
  req.thrust.fixed_K_omega = fix_thr;
  req.attitude.margin = req.thrust.margin = margin;
  req.validate();
  design::GainDesignReport rep;
  {
    py::gil_scoped_release nogil;
    rep = design::design_gains(req);
  }
  return py::make_tuple(io::design_json(rep, req.mass_kg), io::design_text(rep, req.mass_kg));
}

// ---- Sweeps -------------------------------------------------------------------------------------

/// One shard of a study (the CLI's `--shard index/count`): results.csv header and rows,
/// sweep.toml of the unsharded sweep for these rows when count == 1, and the base scenario.
py::tuple run_shard_py(const study::StudyDefinition& def, std::size_t index, std::size_t count,
                       int jobs) {
  if (count == 0 || index >= count)
    throw InputError("shard " + std::to_string(index) + "/" + std::to_string(count) +
                     ": expected 0 <= index < count");
  const study::Shard shard{index, count};
  std::atomic<bool> stop{false};
  struct Out {
    std::string header, scenario_toml;
    std::vector<std::string> rows;
  };
  Out out = call_interruptible(
      [&] {
        const study::Sweep sweep(def, jobs, shard);
        study::RunSettings rs;
        rs.jobs = jobs;
        rs.shard = shard;
        rs.stop_requested = &stop;
        Out o;
        try {
          o.rows = study::run_sweep(sweep, rs);
        } catch (const study::SweepInterrupted&) {
        }
        o.header = sweep.csv_header();
        o.scenario_toml = sweep.base_scenario_toml();
        return o;
      },
      stop);
  return py::make_tuple(out.header, out.rows, out.scenario_toml);
}

/// sweep.toml of the unsharded sweep with these rows (what `awquad sweep` and `awquad merge`
/// write).
std::string sweep_toml_py(const study::StudyDefinition& def, const std::vector<std::string>& rows) {
  const study::Sweep sweep(def, 1, study::Shard{0, std::size_t{1} << 30});
  return sweep.sweep_toml(study::Shard{}, rows);
}

// ---- Courses ------------------------------------------------------------------------------------

/// The sweep of `awquad course` for these options (study::course_definition): the same
/// StudyDefinition the CLI builds, so the course runs as a sweep (locally or as shards).
study::StudyDefinition course_definition_py(
    const std::string& scenario, std::uint64_t count, std::uint64_t seed,
    const std::optional<std::string>& seeds, const std::string& family,
    std::optional<double> density, std::optional<double> gap, std::optional<int> trials,
    const std::string& primary, const std::vector<std::string>& cases,
    const std::vector<std::string>& sets, bool stall, bool ground, bool keep_obstacles) {
  study::CourseOptions o;
  o.scenario = scenario;
  o.count = count;
  o.seed = seed;
  if (seeds) o.seeds = study::parse_seed_range(*seeds);
  world::parse_course_family("family", family);  // the names, as --family checks them
  o.family = family;
  o.density_per_m2 = density;
  o.gap_m = gap;
  o.trials = trials;
  o.primary = study::parse_primary("primary", primary);
  o.cases = cases;
  o.sets = sets;
  o.stall = stall;
  o.ground = ground;
  o.keep_obstacles = keep_obstacles;
  return study::course_definition(o);
}

/// table.md, table.csv and summary.json of a course's results.csv (what the CLI writes).
py::tuple course_tables_py(const study::StudyDefinition& def, const std::string& csv) {
  const study::CourseSummary s = study::summarize_course(csv, study::course_primary(def));
  return py::make_tuple(study::course_table_md(s, def), study::course_table_csv(s),
                        study::course_summary_json(s, def));
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "awquad compiled core (see the awquad package and docs/python.md)";
  m.attr("__version__") = kVersion;
  // The limits Scenario.set checks before converting a value (the scenario reader's).
  m.attr("MAX_ARRAY_ELEMENTS") = io::kMaxArrayElements;
  m.attr("MAX_TEXT_INPUT_BYTES") = io::kMaxTextInputBytes;
  check_row_layout();

  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  static py::exception<io::OutputError> output_error(m, "OutputError", PyExc_OSError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(input_error.ptr(), e.what());
    } catch (const io::OutputError& e) {
      PyErr_SetString(output_error.ptr(), e.what());
    }
  });

  py::class_<PyScenario>(m, "Scenario")
      .def_static("paper",
                  [] { return PyScenario::make(std::string(io::paper_scenario_toml()),
                                               "<builtin scenarios/paper.toml>"); },
                  "The paper scenario (scenarios/paper.toml, built in).")
      .def_static("load",
                  [](const std::string& path) {
                    return PyScenario::make(io::read_input_file(path, "scenario file"), path);
                  },
                  py::arg("path"), "Reads a scenario file (TOML).")
      .def_static("from_toml",
                  [](const std::string& text, const std::string& source) {
                    return PyScenario::make(text, source);
                  },
                  py::arg("text"), py::arg("source") = "<string>",
                  "Reads a scenario from TOML text; `source` names it in error messages.")
      .def("_set_toml", &PyScenario::set, py::arg("key"), py::arg("toml_value"))
      .def("_set_toml_many", &PyScenario::set_many, py::arg("pairs"))
      .def("to_toml", [](const PyScenario& s) { return io::write_scenario(s.resolved); },
           "The fully resolved scenario (every key) as TOML, as `awquad scenario --resolved`.")
      .def_property_readonly("name", [](const PyScenario& s) { return s.resolved.name; })
      .def_property_readonly("cases",
                             [](const PyScenario& s) {
                               std::vector<std::string> n;
                               for (const auto& c : s.resolved.cases) n.push_back(c.name);
                               return n;
                             })
      .def_property_readonly("source", [](const PyScenario& s) { return s.source; })
      .def_property_readonly("overrides",
                             [](const PyScenario& s) {
                               std::vector<std::string> o;
                               for (const auto& ov : s.overrides) o.push_back(ov.key + "=" + ov.value);
                               return o;
                             })
      .def("warnings", [](const PyScenario& s) { return s.resolved.warnings(); })
      .def("copy", [](const PyScenario& s) { return s; })
      .def(py::pickle(
          [](const PyScenario& s) {
            std::vector<std::pair<std::string, std::string>> ov;
            for (const auto& o : s.overrides) ov.emplace_back(o.key, o.value);
            return py::make_tuple(s.text, s.source, ov);
          },
          [](const py::tuple& t) {
            std::vector<io::Override> ov;
            for (const auto& [k, v] : t[2].cast<std::vector<std::pair<std::string, std::string>>>())
              ov.push_back({k, v});
            return PyScenario::make(t[0].cast<std::string>(), t[1].cast<std::string>(), ov);
          }));

  m.def("_run_cases", &run_cases_py, py::arg("scenario"), py::arg("cases"), py::arg("trace") = true,
        py::arg("jobs") = 0);
  m.def("trace_columns", [] {
    std::vector<std::string> n;
    for (const auto& c : sim::trace_columns()) n.emplace_back(c.name);
    return n;
  }, "Trace column names, in trace.csv order.");
  m.def("trace_units", [] {
    std::vector<std::string> u;
    for (const auto& c : sim::trace_columns()) u.emplace_back(c.unit);
    return u;
  });
  m.def("trace_groups", [] {
    std::vector<std::string> g;
    for (const auto& c : sim::trace_columns()) g.emplace_back(c.group);
    return g;
  });

  py::class_<python::PyController, python::ControllerTrampoline>(m, "Controller")
      .def(py::init<>())
      .def("reset", &python::PyController::reset, py::arg("state"))
      .def("step", &python::PyController::step, py::arg("state"), py::arg("vel_c_W"))
      .def("commit", &python::PyController::commit, py::arg("actuators"));
  py::class_<python::PaperController, python::PyController>(m, "PaperController")
      .def(py::init([](const PyScenario& s, const py::handle& key) {
             const sim::Scenario sc = s.for_run();
             return std::make_unique<python::PaperController>(sc, sc.find_case(case_key(key)));
           }),
           py::arg("scenario"), py::arg("case") = 3);
  py::class_<python::PyAllocator, python::AllocatorTrampoline>(m, "Allocator")
      .def(py::init<>())
      .def("apply", &python::PyAllocator::apply, py::arg("u_cmd"));
  m.def("register_allocator", &python::register_python_allocator, py::arg("name"), py::arg("factory"),
        py::arg("doc") = "",
        "Registers a Python allocator: factory(context) returns an awquad.Allocator; a case names "
        "it with allocation = \"<name>\".");
  m.def("allocators", [] { return actuation::allocator_registry().names(); },
        "The registered allocators' names (those a case's allocation may name).");
  py::class_<python::PyGuidance, python::GuidanceTrampoline>(m, "Guidance")
      .def(py::init<>())
      .def("reset", &python::PyGuidance::reset)
      .def("command", &python::PyGuidance::command, py::arg("inp"))
      .def("sensing_radius_m", &python::PyGuidance::sensing_radius_m);
  py::class_<python::PaperGuidance, python::PyGuidance>(m, "PaperGuidance")
      .def(py::init([](const PyScenario& s) {
             const sim::Scenario sc = s.for_run();
             return std::make_unique<python::PaperGuidance>(sc.guidance, sc.simulation.control_dt());
           }),
           py::arg("scenario"));
  m.def(
      "register_guidance",
      [](const std::string& name, const py::object& factory, const std::string& doc,
         const std::vector<std::tuple<std::string, double, double, double, std::string, std::string>>&
             params) {
        PartSchema schema;
        for (const auto& [n, def, lo, hi, unit, pdoc] : params) schema.push_back({n, def, lo, hi, unit, pdoc});
        python::register_python_guidance(name, factory, doc, schema);
      },
      py::arg("name"), py::arg("factory"), py::arg("doc") = "",
      py::arg("params") = std::vector<std::tuple<std::string, double, double, double, std::string, std::string>>{},
      "Registers a Python guidance law: factory(context) returns an awquad.Guidance; a scenario "
      "names it with [guidance] kind = \"<name>\"; params: (name, default, min, max, unit, doc) "
      "tuples, its [guidance.params] keys.");
  m.def("guidances", [] { return guidance::guidance_registry().names(); },
        "The registered guidance laws' names (those [guidance] kind may name).");
  m.def("_run_with_controller", &run_with_controller_py, py::arg("scenario"), py::arg("case"),
        py::arg("controller"), py::arg("trace") = true);

  py::class_<PyClosedLoop>(m, "_ClosedLoop")
      .def(py::init<const PyScenario&, const std::string&, const py::object&>())
      .def("reset", &PyClosedLoop::reset)
      .def("set_state", &PyClosedLoop::set_state, py::arg("p_W") = py::none(),
           py::arg("v_W") = py::none(), py::arg("q_WB") = py::none(),
           py::arg("omega_B") = py::none(), py::arg("rotor_speeds") = py::none())
      .def("step", &PyClosedLoop::step)
      .def("step_n", &PyClosedLoop::step_n)
      .def_property_readonly("time", &PyClosedLoop::time)
      .def_property_readonly("done", &PyClosedLoop::done)
      .def_property_readonly("steps_taken", &PyClosedLoop::steps_taken)
      .def_property_readonly("outcome", &PyClosedLoop::outcome)
      .def_property_readonly("state", &PyClosedLoop::state)
      .def_property_readonly("case", &PyClosedLoop::case_name)
      .def("last_row", &PyClosedLoop::last_row)
      .def("last_signals", &PyClosedLoop::last_signals)
      .def("_metrics_json", &PyClosedLoop::metrics_json);

  python::register_batch<PyScenario>(m);  // awquad._core._Batch (batch.hpp)

  m.def("_design", &design_py, py::arg("scenario"), py::arg("fix_K_omega_attitude"),
        py::arg("fix_K_omega_thrust"), py::arg("margin"));
  python::register_design_bindings(m);

  py::class_<study::StudyDefinition>(m, "Study")
      .def(py::init<>())
      .def_static("load", &study::read_study_file, py::arg("path"), "Reads a study file.")
      .def_readwrite("name", &study::StudyDefinition::name)
      .def_readwrite("description", &study::StudyDefinition::description)
      .def_readwrite("scenario", &study::StudyDefinition::scenario)
      .def_readwrite("sets", &study::StudyDefinition::sets)
      .def_readwrite("params", &study::StudyDefinition::params)
      .def_readwrite("cases", &study::StudyDefinition::cases)
      .def_readwrite("random", &study::StudyDefinition::random)
      .def_readwrite("seed", &study::StudyDefinition::seed)
      .def(py::pickle(
          [](const study::StudyDefinition& d) {
            return py::make_tuple(d.name, d.description, d.scenario, d.sets, d.params, d.cases,
                                  d.random, d.seed);
          },
          [](const py::tuple& t) {
            study::StudyDefinition d;
            d.name = t[0].cast<std::string>();
            d.description = t[1].cast<std::string>();
            d.scenario = t[2].cast<std::string>();
            d.sets = t[3].cast<std::vector<std::string>>();
            d.params = t[4].cast<std::vector<std::string>>();
            d.cases = t[5].cast<std::vector<std::string>>();
            d.random = t[6].cast<std::uint64_t>();
            d.seed = t[7].cast<std::uint64_t>();
            return d;
          }));
  m.def("_run_shard", &run_shard_py, py::arg("study"), py::arg("index"), py::arg("count"),
        py::arg("jobs") = 0);
  m.def("_sweep_toml", &sweep_toml_py, py::arg("study"), py::arg("rows"));
  m.def("_course_definition", &course_definition_py, py::arg("scenario"), py::arg("count"),
        py::arg("seed"), py::arg("seeds"), py::arg("family"), py::arg("density"), py::arg("gap"),
        py::arg("trials"), py::arg("primary"), py::arg("cases"), py::arg("sets"), py::arg("stall"),
        py::arg("ground"), py::arg("keep_obstacles"));
  m.def("_course_tables", &course_tables_py, py::arg("study"), py::arg("csv"));
}
