#pragma once
// Allocators written in Python (awquad.Allocator) for the C++ closed loop, registered by name
// (awquad.register_allocator) so that a scenario's case names them: `allocation = "<name>"`.
//
// The loop calls actuation::Allocator::apply(u_cmd, out) every control period; PyLoopAllocator, the
// actuation::Allocator the loop holds, fills a preallocated numpy array with u_cmd and calls
// the Python object's apply(u_cmd), which returns the applied squared rotor speeds s_app
// [rad^2/s^2], one per rotor (N of them). The rest of the record (s_cmd = M^+ u_cmd, w_app,
// u_app = M s_app, the deadzone
// u_cmd - u_app, the saturation flag) is derived in C++ as for every allocator. The GIL is
// taken for the call (the loop may run in a worker thread of a parallel run); a Python
// exception ends the run and is re-raised.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "awquad/actuation/allocator.hpp"
#include "controllers.hpp"

namespace awquad::python {

namespace py = pybind11;

/// awquad.Allocator: the base class a Python allocator subclasses (pybind11 trampoline).
class PyAllocator {
 public:
  virtual ~PyAllocator() = default;
  /// The applied squared rotor speeds s_app, N numbers in [0, w_max^2] [rad^2/s^2], for the
  /// command u_cmd = [T, tau1, tau2, tau3] [N, N m] (a float64 array refilled every call).
  virtual py::object apply(const py::array_t<double>& u_cmd) = 0;
};

class AllocatorTrampoline : public PyAllocator {
 public:
  using PyAllocator::PyAllocator;
  py::object apply(const py::array_t<double>& u_cmd) override {
    PYBIND11_OVERRIDE_PURE(py::object, PyAllocator, apply, u_cmd);
  }
};

/// The actuation::Allocator the C++ loop holds, forwarding to a Python awquad.Allocator.
class PyLoopAllocator final : public actuation::Allocator {
 public:
  /// Holds `obj` (an awquad.Allocator); the GIL must be held.
  PyLoopAllocator(py::object obj, const actuation::Mixer& mixer)
      : py_(std::make_unique<PyObjects>(std::move(obj))), mixer_(mixer) {}
  ~PyLoopAllocator() override {
    py::gil_scoped_acquire gil;  // the Python objects are released under the GIL
    py_.reset();
  }
  void apply(const Vec4& u_cmd, actuation::ActuatorOutput& out) const override {
    py::gil_scoped_acquire gil;
    put(py_->u, u_cmd.data(), 4);
    const py::object r = py_->alloc->apply(py_->u);
    const auto s = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(r);
    const int n = mixer_.rotor_count();
    if (!s || s.ndim() != 1 || s.shape(0) != n)
      throw std::runtime_error("awquad.Allocator.apply() must return " + std::to_string(n) +
                               " squared rotor speeds (one per rotor), got " +
                               std::string(py::str(r)));
    const RotorVec s_app = rotor_vec(s, n);
    for (int i = 0; i < n; ++i)
      if (!std::isfinite(s_app[i]) || s_app[i] < 0.0 || s_app[i] > mixer_.s_max())
        throw std::runtime_error("awquad.Allocator.apply() returned s_app[" + std::to_string(i) +
                                 "] = " + std::to_string(s_app[i]) +
                                 ": expected a squared rotor speed in [0, w_max^2] = [0, " +
                                 std::to_string(mixer_.s_max()) + "] rad^2/s^2");
    out = mixer_.output(u_cmd, mixer_.mix(u_cmd), s_app, mixer_.channels(s_app));
  }

 private:
  struct PyObjects {
    explicit PyObjects(py::object o) : obj(std::move(o)), alloc(checked(obj)) {}
    py::object obj;  // keeps the Python object alive
    PyAllocator* alloc;
    py::array_t<double> u = zeros(4);
  };
  static PyAllocator* checked(const py::object& o) {
    if (!py::isinstance<PyAllocator>(o))
      throw py::type_error("register_allocator: the factory must return an awquad.Allocator "
                           "(subclass it and override apply(u_cmd)), got " +
                           std::string(py::str(py::type::of(o))));
    return o.cast<PyAllocator*>();
  }
  std::unique_ptr<PyObjects> py_;
  actuation::Mixer mixer_;
};

/// What a Python allocator factory is given: the rotor count N, the mixer's M (4xN, eq. 55)
/// and its right inverse M_inv (Nx4: M^-1 for N = 4, the pseudo-inverse for N > 4), w_max
/// [rad/s], s_max = w_max^2 [rad^2/s^2] and the scenario's actuation.px4_yaw_headroom.
inline py::dict allocator_context(const actuation::AllocatorContext& ctx) {
  const py::ssize_t n = ctx.mixer.rotor_count();
  const auto mat = [](const auto& m, py::ssize_t rows, py::ssize_t cols) {
    py::array_t<double> a({rows, cols});
    auto v = a.mutable_unchecked<2>();
    for (py::ssize_t i = 0; i < rows; ++i)
      for (py::ssize_t j = 0; j < cols; ++j) v(i, j) = m(i, j);
    return a;
  };
  py::dict d;
  d["rotor_count"] = n;
  d["M"] = mat(ctx.mixer.effectiveness(), 4, n);
  d["M_inv"] = mat(ctx.mixer.effectiveness_inverse(), n, 4);
  d["s_max"] = ctx.mixer.s_max();
  d["w_max"] = std::sqrt(ctx.mixer.s_max());
  d["px4_yaw_headroom"] = ctx.px4_yaw_headroom;
  return d;
}

/// awquad.register_allocator(name, factory, doc=""): `factory(context)` returns an
/// awquad.Allocator; it is called once per case that names `name`, when the case's loop is
/// built. The registration lasts for the process (a name cannot be registered twice).
inline void register_python_allocator(const std::string& name, const py::object& factory,
                                      const std::string& doc) {
  if (!PyCallable_Check(factory.ptr())) throw py::type_error("register_allocator: factory must be callable");
  // The registry lives as long as the process; so does this reference (never released, so
  // never touched without the GIL at exit).
  PyObject* f = factory.inc_ref().ptr();
  actuation::register_allocator(name, doc.empty() ? "a Python allocator" : doc,
                                [f](const actuation::AllocatorContext& ctx) -> std::unique_ptr<actuation::Allocator> {
                                  py::gil_scoped_acquire gil;
                                  py::object obj = py::reinterpret_borrow<py::object>(f)(allocator_context(ctx));
                                  return std::make_unique<PyLoopAllocator>(std::move(obj), ctx.mixer);
                                });
}

}  // namespace awquad::python
