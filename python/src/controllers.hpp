#pragma once
// Controllers written in Python (awquad.Controller) for the C++ closed loop, and the paper's
// controller (control::AwcController) as one Python can call (awquad.PaperController).
//
// The loop calls control::Controller::step(in, out) every control period; PyLoopController,
// the control::Controller the loop holds, fills preallocated numpy arrays in place (no Python
// object per step besides the call itself) and calls the Python object's step(state, vel_c),
// which returns [T, tau1, tau2, tau3]. The GIL is held throughout (the loop runs in the
// calling thread): a Python exception in step() (KeyboardInterrupt included) ends the run and
// is re-raised.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <string>

#include "awquad/control/awc_controller.hpp"
#include "awquad/control/controller.hpp"
#include "awquad/sim/closed_loop.hpp"
#include "awquad/sim/scenario.hpp"

namespace awquad::python {

namespace py = pybind11;

/// awquad.Controller: the base class a Python controller subclasses (pybind11 trampoline).
/// state: dict of float64 arrays "p_W", "v_W", "q_WB" (w, x, y, z), "omega_B", "accel_W" and
/// the float "t" [SI, W z down], refilled in place every step (copy what you keep).
class PyController {
 public:
  virtual ~PyController() = default;
  /// A new run starts at the state given (at rest at the start pose).
  virtual void reset(const py::dict& /*state*/) {}
  /// The command [T, tau1, tau2, tau3] [N, N m] for the period from this state.
  virtual py::object step(const py::dict& state, const py::array_t<double>& vel_c_W) = 0;
  /// What the rotors achieved for the last command: dict of arrays u_cmd, u_app, deadzone (4
  /// channels each), s_cmd, s_app, w_app (N rotors each) and the bool any_rotor_saturated.
  virtual void commit(const py::dict& /*actuators*/) {}
};

class ControllerTrampoline : public PyController {
 public:
  using PyController::PyController;
  void reset(const py::dict& state) override { PYBIND11_OVERRIDE(void, PyController, reset, state); }
  py::object step(const py::dict& state, const py::array_t<double>& vel_c_W) override {
    PYBIND11_OVERRIDE_PURE(py::object, PyController, step, state, vel_c_W);
  }
  void commit(const py::dict& act) override { PYBIND11_OVERRIDE(void, PyController, commit, act); }
};

inline py::array_t<double> zeros(py::ssize_t n) {
  py::array_t<double> a(n);
  std::fill_n(a.mutable_data(), n, 0.0);
  return a;
}
inline void put(py::array_t<double>& a, const double* v, int n) {
  double* d = a.mutable_data();
  for (int i = 0; i < n; ++i) d[i] = v[i];
}
inline Vec3 vec3(const py::array_t<double>& a) {
  const double* d = a.data();
  return {d[0], d[1], d[2]};
}
inline Vec4 vec4(const py::array_t<double>& a) {
  const double* d = a.data();
  return {d[0], d[1], d[2], d[3]};
}

/// The state dict passed to Python, with arrays reused from step to step.
struct StateDict {
  py::dict d;
  py::array_t<double> p = zeros(3), v = zeros(3), q = zeros(4), w = zeros(3), a = zeros(3);
  StateDict() {
    d["t"] = 0.0;
    d["p_W"] = p;
    d["v_W"] = v;
    d["q_WB"] = q;
    d["omega_B"] = w;
    d["accel_W"] = a;
  }
  void fill(double t, const model::RigidBodyState& x, const Vec3& accel) {
    d["t"] = t;
    put(p, x.p_W.data(), 3);
    put(v, x.v_W.data(), 3);
    const double qq[4] = {x.q_WB.w(), x.q_WB.x(), x.q_WB.y(), x.q_WB.z()};
    put(q, qq, 4);
    put(w, x.omega_B.data(), 3);
    put(a, accel.data(), 3);
  }
  /// The state back from such a dict (exactly: the same doubles).
  static model::RigidBodyState read(const py::dict& d) {
    model::RigidBodyState x;
    x.p_W = vec3(d["p_W"].cast<py::array_t<double>>());
    x.v_W = vec3(d["v_W"].cast<py::array_t<double>>());
    const auto q = vec4(d["q_WB"].cast<py::array_t<double>>());
    x.q_WB = Quat(q[0], q[1], q[2], q[3]);
    x.omega_B = vec3(d["omega_B"].cast<py::array_t<double>>());
    return x;
  }
};

/// N (>= 1) numbers of a numpy array as a rotor vector (entries N.. zero).
inline RotorVec rotor_vec(const py::array_t<double>& a, py::ssize_t n) {
  const double* d = a.data();
  RotorVec r = RotorVec::Zero();
  for (py::ssize_t i = 0; i < n; ++i) r[i] = d[i];
  return r;
}

/// The actuators dict passed to commit(): the channel arrays hold 4 numbers, the rotor arrays
/// (s_cmd, s_app, w_app) one per rotor, N.
struct ActuatorDict {
  int n;
  py::dict d;
  py::array_t<double> u_cmd = zeros(4), s_cmd, s_app, w_app, u_app = zeros(4), dz = zeros(4);
  explicit ActuatorDict(int rotor_count = 4)
      : n(rotor_count), s_cmd(zeros(n)), s_app(zeros(n)), w_app(zeros(n)) {
    d["u_cmd"] = u_cmd;
    d["s_cmd"] = s_cmd;
    d["s_app"] = s_app;
    d["w_app"] = w_app;
    d["u_app"] = u_app;
    d["deadzone"] = dz;
    d["any_rotor_saturated"] = false;
  }
  void fill(const actuation::ActuatorOutput& act) {
    put(u_cmd, act.u_cmd.data(), 4);
    put(s_cmd, act.s_cmd.data(), n);
    put(s_app, act.s_app.data(), n);
    put(w_app, act.w_app.data(), n);
    put(u_app, act.u_app.data(), 4);
    put(dz, act.deadzone.data(), 4);
    d["any_rotor_saturated"] = act.any_rotor_saturated;
  }
  /// The record back from such a dict; the rotor arrays must hold rotor_count numbers.
  static actuation::ActuatorOutput read(const py::dict& d, int rotor_count) {
    actuation::ActuatorOutput act;
    const auto rotors = [&](const char* key) {
      const auto a = d[key].cast<py::array_t<double, py::array::c_style | py::array::forcecast>>();
      if (a.ndim() != 1 || a.shape(0) != rotor_count)
        throw std::runtime_error(std::string("actuators[\"") + key + "\"] must hold " +
                                 std::to_string(rotor_count) + " numbers, one per rotor");
      return rotor_vec(a, rotor_count);
    };
    act.u_cmd = vec4(d["u_cmd"].cast<py::array_t<double>>());
    act.s_cmd = rotors("s_cmd");
    act.s_app = rotors("s_app");
    act.w_app = rotors("w_app");
    act.u_app = vec4(d["u_app"].cast<py::array_t<double>>());
    act.deadzone = vec4(d["deadzone"].cast<py::array_t<double>>());
    act.any_rotor_saturated = d["any_rotor_saturated"].cast<bool>();
    return act;
  }
};

/// The control::Controller the C++ loop steps, forwarding to a Python awquad.Controller.
/// Only u_cmd comes from Python: it declares no signals, so the trace columns of the paper
/// controller's signals (groups "reference" and "awc") are zero, and so are beta and the
/// errors the Remark 1/2 checks read.
class PyLoopController final : public control::Controller {
 public:
  /// obj: an awquad.Controller; rotor_count: the vehicle's N (the rotor arrays of commit()).
  PyLoopController(py::object obj, int rotor_count)
      : obj_(std::move(obj)), ctl_(checked(obj_)), act_(rotor_count) {}
  void reset(const model::RigidBodyState& x0) override {
    py::gil_scoped_acquire gil;
    state_.fill(0.0, x0, Vec3::Zero());
    ctl_->reset(state_.d);
  }
  void step(const control::ControlInput& in, control::ControlOutput& out) override {
    py::gil_scoped_acquire gil;
    state_.fill(in.t_s, in.x, in.accel_meas_W);
    put(vel_c_, in.vel_c_W.data(), 3);
    const py::object r = ctl_->step(state_.d, vel_c_);
    const auto u = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(r);
    if (!u || u.ndim() != 1 || u.shape(0) != 4)
      throw std::runtime_error(
          "awquad.Controller.step() must return 4 numbers [T, tau1, tau2, tau3], got " +
          std::string(py::str(r)));
    out.u_cmd = vec4(u);  // a Python controller declares no signals
  }
  void commit(const actuation::ActuatorOutput& act) override {
    py::gil_scoped_acquire gil;
    act_.fill(act);
    ctl_->commit(act_.d);
  }

 private:
  static PyController* checked(const py::object& o) {
    if (!py::isinstance<PyController>(o))
      throw py::type_error("controller: expected an awquad.Controller (subclass it and override "
                           "step(state, vel_c_W)), got " + std::string(py::str(py::type::of(o))));
    return o.cast<PyController*>();
  }
  py::object obj_;  // keeps the Python object alive
  PyController* ctl_;
  StateDict state_;
  ActuatorDict act_;
  py::array_t<double> vel_c_ = zeros(3);
};

/// awquad.PaperController(scenario, case): the paper's AWC controller (control::AwcController)
/// for a case, as an awquad.Controller: a Python controller can call it, or the loop can.
class PaperController final : public PyController {
 public:
  PaperController(const sim::Scenario& sc, const sim::CaseSpec& cs)
      : mixer_(sc.vehicle),
        ctl_(control::ControllerContext{sc.vehicle, mixer_, sc.simulation.control_dt(),
                                        cs.saturation, cs.awc,
                                        sim::exact_awc_loop_applies(cs, mixer_.rotor_count())},
             sc.controller) {}
  void reset(const py::dict& state) override { ctl_.reset(StateDict::read(state)); }
  py::object step(const py::dict& state, const py::array_t<double>& vel_c_W) override {
    control::ControlInput in;
    in.t_s = state["t"].cast<double>();
    in.x = StateDict::read(state);
    in.vel_c_W = vec3(vel_c_W);
    in.accel_meas_W = vec3(state["accel_W"].cast<py::array_t<double>>());
    ctl_.step(in, out_);
    py::array_t<double> u(4);
    put(u, out_.u_cmd.data(), 4);
    return u;
  }
  void commit(const py::dict& act) override {
    ctl_.commit(ActuatorDict::read(act, mixer_.rotor_count()));
  }

 private:
  actuation::Mixer mixer_;
  control::AwcController ctl_;
  control::ControlOutput out_;
};

}  // namespace awquad::python
