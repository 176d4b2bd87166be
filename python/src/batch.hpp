// awquad._core._Batch: sim::BatchLoop for Python (docs/python.md, "Many vehicles at once").
//
// The outputs are numpy arrays that view the batch's own (N, ...) buffers (no copy, no Python
// object per vehicle or step; a view stays valid while the _Batch lives and shows the newest
// step). step() checks the actions' shape and dtype, copies them into a preallocated N x 4
// buffer and steps every vehicle without the GIL.
#pragma once
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "awquad/io/memory_budget.hpp"
#include "awquad/math/error.hpp"
#include "awquad/sim/batch_loop.hpp"

namespace awquad::python {

namespace py = pybind11;

class PyBatch {
 public:
  PyBatch(sim::Scenario sc, const std::string& case_key, std::size_t n,
          std::optional<std::uint64_t> seed, const std::string& action,
          const std::string& invalid_action, int jobs,
          const std::optional<std::vector<double>>& rate_gain)
      : sc_(std::move(sc)), cs_(sc_.find_case(case_key)) {
    sim::BatchOptions opt;
    opt.vehicles = n;
    opt.seed = seed;
    opt.action = sim::parse_action_mode(action);
    opt.invalid_action = sim::parse_invalid_action(invalid_action);
    opt.jobs = jobs;
    if (rate_gain) {
      if (rate_gain->size() != 3)
        throw InputError("rate_gain: expected 3 gains [1/s], found " +
                         std::to_string(rate_gain->size()));
      opt.rate_gain_1_s = {(*rate_gain)[0], (*rate_gain)[1], (*rate_gain)[2]};
    }
    opt.memory_budget_bytes = io::memory_budget_bytes();
    opt.validate();
    {
      py::gil_scoped_release nogil;
      b_ = std::make_unique<sim::BatchLoop>(sc_, cs_, opt);
    }
    actions_.assign(n * sim::kActionColumns, 0.0);
    mask_.assign(n, 0);
    active_.assign(n, 0);
    starts_.resize(n);
  }

  std::size_t size() const { return b_->size(); }
  /// Columns of an action row the caller passes: 3 for velocity, else 4 (none: 0).
  int action_dim() const {
    switch (b_->options().action) {
      case sim::ActionMode::None:
        return 0;
      case sim::ActionMode::Velocity:
        return 3;
      default:
        return 4;
    }
  }

  void step(const py::object& actions, const py::object& active, long steps) {
    if (steps < 1 || steps > (long{1} << 40))
      throw InputError("steps = " + std::to_string(steps) + ": expected a count >= 1");
    const std::size_t n = b_->size();
    const std::uint8_t* act = nullptr;
    if (!active.is_none()) {
      auto m = py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(active);
      if (!m || m.ndim() != 1 || static_cast<std::size_t>(m.shape(0)) != n)
        throw InputError("active: expected booleans of shape (" + std::to_string(n) + ",)");
      for (std::size_t i = 0; i < n; ++i) active_[i] = m.data()[i] ? 1 : 0;
      act = active_.data();
    }
    const int dim = action_dim();
    if (dim == 0) {
      if (!actions.is_none())
        throw py::type_error("Batch.step: action = \"none\" takes no actions (pass None)");
    } else {
      if (actions.is_none())
        throw py::type_error(
            "Batch.step: action = \"" + std::string(sim::to_string(b_->options().action)) +
            "\" needs an array of shape (" + std::to_string(n) + ", " + std::to_string(dim) + ")");
      copy_actions(actions, n, dim);
    }
    py::gil_scoped_release nogil;
    if (steps == 1)
      b_->step(dim == 0 ? nullptr : actions_.data(), act);
    else
      b_->step_n(steps, dim == 0 ? nullptr : actions_.data(), act);
  }

  /// Resets the vehicles of mask (None: all) to their start, or to the parts given (arrays of
  /// shape (N, 3), (N, 4) for q_WB (w, x, y, z) and rotor speeds; rows of unmasked vehicles
  /// are ignored).
  void reset(const py::object& mask, const py::object& p_W, const py::object& v_W,
             const py::object& q_WB, const py::object& omega_B, const py::object& rotor_speeds) {
    const std::size_t n = b_->size();
    const bool any_start = !(p_W.is_none() && v_W.is_none() && q_WB.is_none() &&
                             omega_B.is_none() && rotor_speeds.is_none());
    if (any_start) {
      for (auto& s : starts_) s = {};
      fill_start(p_W, "p_W", 3, n,
                 [](sim::StartState& s, const double* r) { s.p_W = Vec3(r[0], r[1], r[2]); });
      fill_start(v_W, "v_W", 3, n,
                 [](sim::StartState& s, const double* r) { s.v_W = Vec3(r[0], r[1], r[2]); });
      fill_start(omega_B, "omega_B", 3, n,
                 [](sim::StartState& s, const double* r) { s.omega_B = Vec3(r[0], r[1], r[2]); });
      fill_start(q_WB, "q_WB", 4, n, [](sim::StartState& s, const double* r) {
        const double norm = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3]);
        if (!(norm > 1e-6) || !std::isfinite(norm))
          throw InputError("q_WB: expected nonzero finite quaternions (w, x, y, z)");
        s.q_WB = Quat(r[0], r[1], r[2], r[3]).normalized();
      });
      fill_start(rotor_speeds, "rotor_speeds", 4, n, [](sim::StartState& s, const double* r) {
        s.w_rad_s = RotorVec::Zero();
        s.w_rad_s->head<4>() = Vec4(r[0], r[1], r[2], r[3]);
      });
    }
    const sim::StartState* start = any_start ? starts_.data() : nullptr;
    if (mask.is_none()) {
      py::gil_scoped_release nogil;
      b_->reset(start);
      return;
    }
    auto m = py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(mask);
    if (!m || m.ndim() != 1 || static_cast<std::size_t>(m.shape(0)) != n)
      throw InputError("mask: expected booleans of shape (" + std::to_string(n) + ",)");
    for (std::size_t i = 0; i < n; ++i) mask_[i] = m.data()[i] ? 1 : 0;
    py::gil_scoped_release nogil;
    b_->reset_masked(mask_.data(), start);
  }

  /// A (rows, cols) numpy view of one of the batch's buffers, kept alive by `self`.
  /// Read-only: the batch writes them, the caller reads them (copy to keep a step's values).
  template <class T>
  static py::array view(const T* data, std::size_t rows, std::size_t cols, const py::object& self) {
    py::array a = cols == 0
                      ? py::array(py::dtype::of<T>(), {static_cast<py::ssize_t>(rows)},
                                  {static_cast<py::ssize_t>(sizeof(T))}, data, self)
                      : py::array(py::dtype::of<T>(),
                                  {static_cast<py::ssize_t>(rows), static_cast<py::ssize_t>(cols)},
                                  {static_cast<py::ssize_t>(cols * sizeof(T)),
                                   static_cast<py::ssize_t>(sizeof(T))},
                                  data, self);
    a.attr("setflags")(py::arg("write") = false);
    return a;
  }
  /// A 0/1 byte buffer viewed as numpy booleans (read-only).
  static py::array bool_view(const std::uint8_t* data, std::size_t rows, const py::object& self) {
    py::array a(py::dtype("bool"), {static_cast<py::ssize_t>(rows)}, {py::ssize_t{1}}, data, self);
    a.attr("setflags")(py::arg("write") = false);
    return a;
  }

  const sim::BatchLoop& loop() const { return *b_; }
  const sim::Scenario& scenario() const { return sc_; }
  /// The `--set` overrides that make vehicle i's scenario from the batch's (its seeds).
  std::vector<std::pair<std::string, std::string>> vehicle_overrides(std::size_t i) const {
    if (i >= b_->size()) throw py::index_error("vehicle index out of range");
    if (!b_->options().seed) return {};
    const sim::Scenario& v = b_->vehicle_scenario(i);
    return {{"turbulence.seed", std::to_string(v.turbulence.seed)},
            {"noise.range.seed", std::to_string(v.range_noise.seed)},
            {"noise.state.seed", std::to_string(v.state_noise.seed)}};
  }

 private:
  void copy_actions(const py::object& actions, std::size_t n, int dim) {
    if (!py::isinstance<py::array>(actions))
      throw py::type_error("Batch.step: actions: expected a numpy array of shape (" +
                           std::to_string(n) + ", " + std::to_string(dim) + "), found " +
                           std::string(py::str(py::type::of(actions).attr("__name__"))));
    const py::array a = py::reinterpret_borrow<py::array>(actions);
    const char kind = a.dtype().kind();
    if (kind != 'f')
      throw py::type_error(
          "Batch.step: actions: expected a float64 (or float32) array, found dtype " +
          std::string(py::str(a.dtype())));
    if (a.ndim() != 2 || static_cast<std::size_t>(a.shape(0)) != n || a.shape(1) != dim)
      throw py::value_error("Batch.step: actions: expected shape (" + std::to_string(n) + ", " +
                            std::to_string(dim) + "), found " + shape_text(a));
    // One pass, no allocation: read each element through the array's strides.
    const auto* base = static_cast<const char*>(a.data());
    const py::ssize_t s0 = a.strides(0), s1 = a.strides(1);
    const bool f64 = a.itemsize() == 8, f32 = a.itemsize() == 4;
    if (!f64 && !f32)
      throw py::type_error("Batch.step: actions: expected float64 or float32, found dtype " +
                           std::string(py::str(a.dtype())));
    for (std::size_t i = 0; i < n; ++i)
      for (int j = 0; j < sim::kActionColumns; ++j) {
        double v = 0.0;
        if (j < dim) {
          const char* p = base + static_cast<py::ssize_t>(i) * s0 + j * s1;
          v = f64 ? *reinterpret_cast<const double*>(p)
                  : static_cast<double>(*reinterpret_cast<const float*>(p));
        }
        actions_[i * sim::kActionColumns + static_cast<std::size_t>(j)] = v;
      }
  }
  static std::string shape_text(const py::array& a) {
    std::string s = "(";
    for (py::ssize_t d = 0; d < a.ndim(); ++d) s += (d ? ", " : "") + std::to_string(a.shape(d));
    return s + (a.ndim() == 1 ? ",)" : ")");
  }
  template <class F>
  void fill_start(const py::object& arr, const char* name, int cols, std::size_t n, F&& set) {
    if (arr.is_none()) return;
    auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(arr);
    if (!a || a.ndim() != 2 || static_cast<std::size_t>(a.shape(0)) != n || a.shape(1) != cols)
      throw InputError(std::string(name) + ": expected an array of shape (" + std::to_string(n) +
                       ", " + std::to_string(cols) + ")");
    const double* d = a.data();
    for (std::size_t i = 0; i < n * static_cast<std::size_t>(cols); ++i)
      if (!std::isfinite(d[i])) throw InputError(std::string(name) + ": expected finite numbers");
    for (std::size_t i = 0; i < n; ++i) set(starts_[i], d + i * static_cast<std::size_t>(cols));
  }

  sim::Scenario sc_;
  sim::CaseSpec cs_;
  std::unique_ptr<sim::BatchLoop> b_;
  std::vector<double> actions_;
  std::vector<std::uint8_t> mask_, active_;
  std::vector<sim::StartState> starts_;
};

/// Registers awquad._core._Batch; Scenario is the module's scenario type (its for_run() gives
/// the validated scenario with its gains resolved).
template <class Scenario>
void register_batch(py::module_& m) {
  py::class_<PyBatch>(m, "_Batch")
      .def(py::init([](const Scenario& s, const std::string& key, std::size_t n,
                       std::optional<std::uint64_t> seed, const std::string& action,
                       const std::string& invalid_action, int jobs,
                       const std::optional<std::vector<double>>& rate_gain) {
             return std::make_unique<PyBatch>(s.for_run(), key, n, seed, action, invalid_action,
                                              jobs, rate_gain);
           }),
           py::arg("scenario"), py::arg("case"), py::arg("n"), py::arg("seed"), py::arg("action"),
           py::arg("invalid_action"), py::arg("jobs"), py::arg("rate_gain"))
      .def("step", &PyBatch::step, py::arg("actions") = py::none(), py::arg("active") = py::none(),
           py::arg("steps") = 1)
      .def("reset", &PyBatch::reset, py::arg("mask") = py::none(), py::arg("p_W") = py::none(),
           py::arg("v_W") = py::none(), py::arg("q_WB") = py::none(),
           py::arg("omega_B") = py::none(), py::arg("rotor_speeds") = py::none())
      .def("__len__", &PyBatch::size)
      .def_property_readonly("action_dim", &PyBatch::action_dim)
      .def("_vehicle_overrides", &PyBatch::vehicle_overrides, py::arg("i"))
      .def_property_readonly("action_low",
                             [](const PyBatch& b) {
                               const Vec4& l = b.loop().bounds().low;
                               return std::vector<double>(l.data(), l.data() + b.action_dim());
                             })
      .def_property_readonly("action_high",
                             [](const PyBatch& b) {
                               const Vec4& h = b.loop().bounds().high;
                               return std::vector<double>(h.data(), h.data() + b.action_dim());
                             })
      .def_property_readonly("goal_W",
                             [](const PyBatch& b) {
                               const Vec3& g = b.scenario().goal_W;
                               return std::vector<double>{g.x(), g.y(), g.z()};
                             })
      .def_property_readonly("control_dt",
                             [](const PyBatch& b) { return b.scenario().simulation.control_dt(); })
      .def_property_readonly(
          "control_steps", [](const PyBatch& b) { return b.scenario().simulation.control_steps(); })
      .def_property_readonly("state",
                             [](py::object self) {
                               const auto& b = self.cast<const PyBatch&>();
                               return PyBatch::view(b.loop().state(), b.size(),
                                                    sim::BatchLoop::kStateColumns, self);
                             })
      .def_property_readonly("rotor_speeds",
                             [](py::object self) {
                               const auto& b = self.cast<const PyBatch&>();
                               return PyBatch::view(b.loop().rotor_speeds(), b.size(), 4, self);
                             })
      .def_property_readonly("u_app",
                             [](py::object self) {
                               const auto& b = self.cast<const PyBatch&>();
                               return PyBatch::view(b.loop().u_app(), b.size(), 4, self);
                             })
      .def_property_readonly("time",
                             [](py::object self) {
                               const auto& b = self.cast<const PyBatch&>();
                               return PyBatch::view(b.loop().time_s(), b.size(), 0, self);
                             })
      .def_property_readonly("clearance",
                             [](py::object self) {
                               const auto& b = self.cast<const PyBatch&>();
                               return PyBatch::view(b.loop().clearance_m(), b.size(), 0, self);
                             })
      .def_property_readonly("goal_distance",
                             [](py::object self) {
                               const auto& b = self.cast<const PyBatch&>();
                               return PyBatch::view(b.loop().goal_distance_m(), b.size(), 0, self);
                             })
      .def_property_readonly("steps_taken",
                             [](py::object self) {
                               const auto& b = self.cast<const PyBatch&>();
                               return PyBatch::view(b.loop().steps_taken(), b.size(), 0, self);
                             })
      .def_property_readonly("outcome_code",
                             [](py::object self) {
                               const auto& b = self.cast<const PyBatch&>();
                               return PyBatch::view(b.loop().outcome(), b.size(), 0, self);
                             })
      .def_property_readonly("done",
                             [](py::object self) {
                               const auto& b = self.cast<const PyBatch&>();
                               return PyBatch::bool_view(b.loop().done(), b.size(), self);
                             })
      .def_property_readonly("saturated",
                             [](py::object self) {
                               const auto& b = self.cast<const PyBatch&>();
                               return PyBatch::bool_view(b.loop().saturated(), b.size(), self);
                             })
      .def_property_readonly("clipped",
                             [](py::object self) {
                               const auto& b = self.cast<const PyBatch&>();
                               return PyBatch::bool_view(b.loop().clipped(), b.size(), self);
                             })
      .def_property_readonly("arrived", [](py::object self) {
        const auto& b = self.cast<const PyBatch&>();
        return PyBatch::bool_view(b.loop().arrived(), b.size(), self);
      });
  m.def(
      "_seed_overrides",
      [](const Scenario& s, std::uint64_t seed, std::size_t i) {
        const sim::Scenario v = sim::vehicle_scenario(s.resolved, seed, i);
        return std::vector<std::pair<std::string, std::string>>{
            {"turbulence.seed", std::to_string(v.turbulence.seed)},
            {"noise.range.seed", std::to_string(v.range_noise.seed)},
            {"noise.state.seed", std::to_string(v.state_noise.seed)}};
      },
      py::arg("scenario"), py::arg("seed"), py::arg("i") = 0,
      "The --set overrides of vehicle i's seeds drawn from `seed` (as awquad.Batch(seed=)).");
  // Outcome codes -> names (static_cast<int>(sim::Outcome) order).
  std::vector<std::string> names;
  for (int o = 0; o <= static_cast<int>(sim::Outcome::Interrupted); ++o)
    names.emplace_back(sim::to_string(static_cast<sim::Outcome>(o)));
  m.attr("OUTCOMES") = names;
}

}  // namespace awquad::python
