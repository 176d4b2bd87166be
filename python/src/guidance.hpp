#pragma once
// Guidance laws written in Python (awquad.Guidance) for the C++ closed loop, registered by name
// (awquad.register_guidance) so that a scenario names them: `[guidance] kind = "<name>"`; and
// the paper's guidance (guidance::PotentialFieldGuidance) as one Python can call
// (awquad.PaperGuidance).
//
// The loop calls guidance::Guidance::command(in, out) every control period; PyLoopGuidance,
// the guidance::Guidance the loop holds, fills a dict of numpy arrays (refilled in place, but
// for points_B, whose row count changes) and calls the Python object's command(inp), which
// returns the velocity command vel_c_W [m/s] (3 numbers) or a dict with "vel_c_W" and
// optionally "rep_W", "attr_W" (3 numbers each) and "n_e" (an int), the trace's terms. The GIL
// is taken for the call (the loop may run in a worker thread of a parallel run); a Python
// exception ends the run and is re-raised.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "awquad/guidance/guidance.hpp"
#include "awquad/sim/scenario.hpp"
#include "controllers.hpp"

namespace awquad::python {

namespace py = pybind11;

/// awquad.Guidance: the base class a Python guidance law subclasses (pybind11 trampoline).
class PyGuidance {
 public:
  virtual ~PyGuidance() = default;
  /// A new run starts.
  virtual void reset() {}
  /// The command for the period from `inp`: dict with the float "t" [s] and float64 arrays
  /// "p_W" (3) [m], "v_W" (3) [m/s], "R_WB" (3x3, body to world), "goal_W" (3) [m] and
  /// "points_B" (n x 3) [m], the sensed obstacle points within sensing_radius_m() in B.
  virtual py::object command(const py::dict& inp) = 0;
  /// Points farther than this cannot change the command (asked once, when the loop is built)
  /// [m]. Default: infinity (all points are passed).
  virtual double sensing_radius_m() const { return std::numeric_limits<double>::infinity(); }
};

class GuidanceTrampoline : public PyGuidance {
 public:
  using PyGuidance::PyGuidance;
  void reset() override { PYBIND11_OVERRIDE(void, PyGuidance, reset, ); }
  py::object command(const py::dict& inp) override {
    PYBIND11_OVERRIDE_PURE(py::object, PyGuidance, command, inp);
  }
  double sensing_radius_m() const override {
    PYBIND11_OVERRIDE(double, PyGuidance, sensing_radius_m, );
  }
};

/// The input dict passed to Python, with arrays reused from step to step (points_B is a new
/// (n, 3) array each call).
struct GuidanceInputDict {
  py::dict d;
  py::array_t<double> p = zeros(3), v = zeros(3), goal = zeros(3), R = py::array_t<double>({3, 3});
  GuidanceInputDict() {
    d["t"] = 0.0;
    d["p_W"] = p;
    d["v_W"] = v;
    d["R_WB"] = R;
    d["goal_W"] = goal;
    d["points_B"] = points(std::vector<Vec3>{});
  }
  static py::array_t<double> points(const std::vector<Vec3>& pts) {
    py::array_t<double> a({static_cast<py::ssize_t>(pts.size()), py::ssize_t{3}});
    auto m = a.mutable_unchecked<2>();
    for (py::ssize_t i = 0; i < m.shape(0); ++i)
      for (py::ssize_t j = 0; j < 3; ++j) m(i, j) = pts[static_cast<std::size_t>(i)][j];
    return a;
  }
  void fill(const guidance::GuidanceInput& in) {
    d["t"] = in.t_s;
    put(p, in.p_W.data(), 3);
    if (in.v_W)
      put(v, in.v_W->data(), 3);
    else
      std::fill_n(v.mutable_data(), 3, 0.0);
    auto r = R.mutable_unchecked<2>();
    for (py::ssize_t i = 0; i < 3; ++i)
      for (py::ssize_t j = 0; j < 3; ++j) r(i, j) = in.R_WB(i, j);
    put(goal, in.goal_W.data(), 3);
    d["points_B"] = points(in.points_B);
  }
  /// What such a dict holds, as C++ values (exactly: the same doubles).
  struct Values {
    double t;
    Vec3 p_W, v_W, goal_W;
    Mat3 R_WB;
    std::vector<Vec3> points_B;
  };
  static Values read(const py::dict& d) {
    Values x;
    x.t = d["t"].cast<double>();
    x.p_W = vec3(d["p_W"].cast<py::array_t<double>>());
    x.v_W = vec3(d["v_W"].cast<py::array_t<double>>());
    x.goal_W = vec3(d["goal_W"].cast<py::array_t<double>>());
    const auto R =
        py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(d["R_WB"]);
    if (!R || R.ndim() != 2 || R.shape(0) != 3 || R.shape(1) != 3)
      throw py::value_error("guidance input: R_WB must be a 3x3 array");
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) x.R_WB(i, j) = R.at(i, j);
    const auto P =
        py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(d["points_B"]);
    if (!P || P.ndim() != 2 || P.shape(1) != 3)
      throw py::value_error("guidance input: points_B must be an (n, 3) array");
    x.points_B.reserve(static_cast<std::size_t>(P.shape(0)));
    for (py::ssize_t i = 0; i < P.shape(0); ++i)
      x.points_B.emplace_back(P.at(i, 0), P.at(i, 1), P.at(i, 2));
    return x;
  }
};

/// A 3-vector returned by Python (vel_c_W, rep_W, attr_W), checked finite.
inline Vec3 returned_vec3(const py::handle& h, const char* what) {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(h);
  if (!a || a.ndim() != 1 || a.shape(0) != 3)
    throw std::runtime_error(std::string("awquad.Guidance.command(): ") + what +
                             " must be 3 numbers [m/s], got " + std::string(py::str(h)));
  const Vec3 v = vec3(a);
  if (!v.allFinite())
    throw std::runtime_error(std::string("awquad.Guidance.command(): ") + what +
                             " must be finite, got " + std::string(py::str(h)));
  return v;
}

/// The command back from what command() returned: 3 numbers, or a dict with "vel_c_W" and
/// optionally "rep_W", "attr_W", "n_e" (the rest 0).
inline void read_command(const py::object& r, guidance::GuidanceCommand& out) {
  out = guidance::GuidanceCommand{};
  if (py::isinstance<py::dict>(r)) {
    const py::dict d = r.cast<py::dict>();
    if (!d.contains("vel_c_W"))
      throw std::runtime_error("awquad.Guidance.command() returned a dict without \"vel_c_W\"");
    for (const auto& kv : d) {
      const std::string k = py::str(kv.first);
      if (k == "vel_c_W")
        out.vel_c_W = returned_vec3(kv.second, "vel_c_W");
      else if (k == "rep_W")
        out.rep_W = returned_vec3(kv.second, "rep_W");
      else if (k == "attr_W")
        out.attr_W = returned_vec3(kv.second, "attr_W");
      else if (k == "n_e")
        out.n_e = kv.second.cast<int>();
      else
        throw std::runtime_error(
            "awquad.Guidance.command() returned a dict with the unknown key \"" + k +
            "\"; expected vel_c_W, rep_W, attr_W, n_e");
    }
  } else {
    out.vel_c_W = returned_vec3(r, "the command vel_c_W");
  }
}

/// The guidance::Guidance the C++ loop holds, forwarding to a Python awquad.Guidance.
class PyLoopGuidance final : public guidance::Guidance {
 public:
  /// Holds `obj` (an awquad.Guidance); the GIL must be held.
  explicit PyLoopGuidance(py::object obj)
      : py_(std::make_unique<PyObjects>(std::move(obj))), radius_m_(py_->g->sensing_radius_m()) {
    if (!(radius_m_ > 0.0))  // NaN too
      throw py::value_error(
          "awquad.Guidance.sensing_radius_m() must be > 0 (inf: all points), got " +
          std::to_string(radius_m_));
  }
  ~PyLoopGuidance() override {
    py::gil_scoped_acquire gil;  // the Python objects are released under the GIL
    py_.reset();
  }
  void reset() override {
    py::gil_scoped_acquire gil;
    py_->g->reset();
  }
  void command(const guidance::GuidanceInput& in, guidance::GuidanceCommand& out) override {
    py::gil_scoped_acquire gil;
    py_->inp.fill(in);
    read_command(py_->g->command(py_->inp.d), out);
  }
  double sensing_radius_m() const override { return radius_m_; }

 private:
  struct PyObjects {
    explicit PyObjects(py::object o) : obj(std::move(o)), g(checked(obj)) {}
    py::object obj;  // keeps the Python object alive
    PyGuidance* g;
    GuidanceInputDict inp;
  };
  static PyGuidance* checked(const py::object& o) {
    if (!py::isinstance<PyGuidance>(o))
      throw py::type_error(
          "register_guidance: the factory must return an awquad.Guidance "
          "(subclass it and override command(inp)), got " +
          std::string(py::str(py::type::of(o))));
    return o.cast<PyGuidance*>();
  }
  std::unique_ptr<PyObjects> py_;
  double radius_m_;
};

/// awquad.PaperGuidance(scenario): the paper's potential-field guidance (eqs. 45-50, with the
/// scenario's [guidance] keys) as an awquad.Guidance: a Python guidance can call it, or the
/// loop can. command() returns the dict of vel_c_W, rep_W, attr_W and n_e.
class PaperGuidance final : public PyGuidance {
 public:
  PaperGuidance(const guidance::GuidanceParams& gp, double control_dt_s) : g_(gp, control_dt_s) {}
  void reset() override { g_.reset(); }
  py::object command(const py::dict& inp) override {
    const GuidanceInputDict::Values x = GuidanceInputDict::read(inp);
    guidance::GuidanceCommand c;
    g_.command({x.t, x.p_W, x.R_WB, x.goal_W, x.points_B, &x.v_W}, c);
    py::dict r;
    const auto arr = [](const Vec3& v) {
      py::array_t<double> a(3);
      put(a, v.data(), 3);
      return a;
    };
    r["vel_c_W"] = arr(c.vel_c_W);
    r["rep_W"] = arr(c.rep_W);
    r["attr_W"] = arr(c.attr_W);
    r["n_e"] = c.n_e;
    return r;
  }
  double sensing_radius_m() const override { return g_.sensing_radius_m(); }

 private:
  guidance::PotentialFieldGuidance g_;
};

/// What a Python guidance factory is given: the mission ("start_W", "goal_W" [m]), the timing
/// and vehicle ("control_dt_s" [s], "gravity_m_s2" [m/s^2], "vehicle_radius_m" [m]), the
/// resolved [guidance.params] ("params": name -> value) and the scenario's potential-field keys
/// ("potential_field": s_d, d_s, U_max [m/s, m, m/s], inner_axes_m, outer_axes_m [m]).
inline py::dict guidance_context(const guidance::GuidanceSettings& s) {
  const auto arr = [](const Vec3& v) {
    py::array_t<double> a(3);
    put(a, v.data(), 3);
    return a;
  };
  py::dict params;
  for (const auto& [k, v] : s.params.values()) params[py::str(k)] = v;
  py::dict pf;
  pf["s_d"] = s.potential_field.s_d;
  pf["d_s"] = s.potential_field.d_s;
  pf["U_max"] = s.potential_field.U_max;
  pf["inner_axes_m"] = arr(s.potential_field.inner_axes_m);
  pf["outer_axes_m"] = arr(s.potential_field.outer_axes_m);
  py::dict d;
  d["start_W"] = arr(s.start_W);
  d["goal_W"] = arr(s.goal_W);
  d["control_dt_s"] = s.control_dt_s;
  d["gravity_m_s2"] = s.gravity_m_s2;
  d["vehicle_radius_m"] = s.vehicle_radius_m;
  d["params"] = params;
  d["potential_field"] = pf;
  return d;
}

/// awquad.register_guidance(name, factory, doc="", params=()): `factory(context)` returns an
/// awquad.Guidance; it is called once per case of a scenario whose [guidance] kind is `name`,
/// when the case's loop is built. params: (name, default, min, max, unit, doc) tuples, the
/// [guidance.params] keys the scenario may give (checked against them). The registration lasts
/// for the process (a name cannot be registered twice).
inline void register_python_guidance(const std::string& name, const py::object& factory,
                                     const std::string& doc, const std::vector<PartParam>& params) {
  if (!PyCallable_Check(factory.ptr()))
    throw py::type_error("register_guidance: factory must be callable");
  // The registry lives as long as the process; so does this reference (never released, so
  // never touched without the GIL at exit).
  PyObject* f = factory.inc_ref().ptr();
  guidance::register_guidance(
      name, doc.empty() ? "a Python guidance" : doc, params,
      [f](const guidance::GuidanceSettings& s) -> std::unique_ptr<guidance::Guidance> {
        py::gil_scoped_acquire gil;
        py::object obj = py::reinterpret_borrow<py::object>(f)(guidance_context(s));
        return std::make_unique<PyLoopGuidance>(std::move(obj));
      });
}

}  // namespace awquad::python
