#pragma once
// awquad._core bindings of the regional anti-windup synthesis (design/regional.hpp) and the
// linear models of the loop (linear/), numpy in and out (docs/python.md, "Design"). Registered
// from module.cpp by register_design_bindings(m).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>

#include "awquad/control/cascaded.hpp"
#include "awquad/design/regional_loop.hpp"
#include "awquad/io/scenario_file.hpp"
#include "awquad/sim/resolve_gains.hpp"

namespace awquad::python {

namespace py = pybind11;

inline py::dict regional_result_dict(const design::RegionalAwResult& r) {
  py::dict d;
  d["status"] = design::to_string(r.status);
  d["message"] = r.message;
  d["P"] = r.P;
  d["E"] = r.E;
  d["G"] = r.G;
  d["T"] = r.T;
  d["eta"] = r.eta;
  d["eta_optimum"] = r.eta_optimum;
  d["radius"] = r.radius;
  d["solve_seconds"] = r.solve_seconds;
  d["solve_cpu_seconds"] = r.solve_cpu_seconds;
  py::dict c;
  c["passed"] = r.check.passed;
  c["P_min_eigenvalue"] = r.check.P_min_eigenvalue;
  c["decrease_max_eigenvalue"] = r.check.decrease_max_eigenvalue;
  c["inclusion_worst"] = r.check.inclusion_worst;
  c["state_bound_worst"] = r.check.state_bound_worst;
  c["eta_certified"] = r.check.eta_certified;
  c["message"] = r.check.message;
  d["check"] = c;
  d["lmi_status"] = to_string(r.optimum.status);
  return d;
}

inline sim::Scenario scenario_or_paper(const std::optional<std::string>& toml) {
  return toml ? io::read_scenario(*toml, "<scenario>", {}) : io::paper_scenario();
}

inline void register_design_bindings(py::module_& m) {
  m.def(
      "_design_regional_aw",
      [](const Eigen::MatrixXd& A, const Eigen::MatrixXd& B_psi, const Eigen::MatrixXd& K,
         const std::optional<Eigen::MatrixXd>& R, const Eigen::VectorXd& u_lower,
         const Eigen::VectorXd& u_upper, const std::optional<Eigen::VectorXd>& state_scale,
         const std::optional<Eigen::MatrixXd>& shape,
         const std::optional<Eigen::VectorXd>& state_bound, bool discrete, bool synthesise,
         bool global) {
        design::RegionalAwRequest q;
        q.A = A;
        q.B_psi = B_psi;
        q.K = K;
        if (R) q.R = *R;
        q.u_lower = u_lower;
        q.u_upper = u_upper;
        if (state_scale) q.state_scale = *state_scale;
        if (shape) q.shape = *shape;
        if (state_bound) q.state_bound = *state_bound;
        q.domain = discrete ? design::TimeDomain::Discrete : design::TimeDomain::Continuous;
        q.synthesise = synthesise;
        q.global = global;
        design::RegionalAwResult r;
        {
          py::gil_scoped_release nogil;
          r = design::design_regional_aw(q);
        }
        return regional_result_dict(r);
      },
      py::arg("A"), py::arg("B_psi"), py::arg("K"), py::arg("R"), py::arg("u_lower"),
      py::arg("u_upper"), py::arg("state_scale"), py::arg("shape"), py::arg("state_bound"),
      py::arg("discrete"), py::arg("synthesise"), py::arg("global_"));

  m.def(
      "_design_quadrotor_regional",
      [](const std::optional<std::string>& toml, double speed, bool analysis, int simulate) {
        const sim::Scenario sc = scenario_or_paper(toml);
        const design::QuadrotorRegionalRequest q =
            sim::regional_design_request(sc, speed, !analysis);
        design::QuadrotorRegionalDesign d;
        std::optional<design::RegionSimulation> s;
        {
          py::gil_scoped_release nogil;
          d = design::design_quadrotor_regional(q);
          if (simulate > 0 && d.result.status == design::RegionalAwResult::Status::Designed)
            s = design::simulate_region(d, simulate, 2026);
        }
        py::dict out = regional_result_dict(d.result);
        py::dict loop;
        loop["A"] = d.loop.A;
        loop["B_psi"] = d.loop.B_psi;
        loop["K"] = d.loop.K;
        loop["R"] = d.loop.R_aw;
        loop["u_lower"] = d.loop.s_lower;
        loop["u_upper"] = d.loop.s_upper;
        loop["state_scale"] = d.loop.scale;
        loop["state_bound"] = d.loop.validity;
        loop["states"] = d.loop.states;
        loop["dt_s"] = d.loop.dt_s;
        out["loop"] = loop;
        if (s) {
          py::dict sd;
          sd["points"] = s->points;
          sd["linear_converged"] = s->linear_converged;
          sd["linear_monotone"] = s->linear_monotone;
          sd["nonlinear_converged"] = s->nonlinear_converged;
          sd["saturated"] = s->saturated;
          out["simulation"] = sd;
        }
        out["text"] = design::regional_text(d, s ? &*s : nullptr);
        return out;
      },
      py::arg("scenario_toml"), py::arg("speed"), py::arg("analysis"), py::arg("simulate"));

  m.def(
      "_linear_plant",
      [](const std::optional<std::string>& toml, double speed) {
        const sim::Scenario sc = scenario_or_paper(toml);
        const std::optional<model::DragConfig> drag =
            sc.drag.enabled() ? std::optional<model::DragConfig>(sc.drag) : std::nullopt;
        const linear::Trim t = speed > 0.0 ? linear::trim_forward(sc.vehicle, drag, speed)
                                           : linear::trim_hover(sc.vehicle);
        const linear::StateSpace p = linear::linearise_plant(sc.vehicle, t);
        py::dict d;
        d["A"] = p.A;
        d["B"] = p.B;
        d["states"] = p.states;
        d["inputs"] = p.inputs;
        d["v_W"] = Eigen::VectorXd(t.v_W);
        d["R_WB"] = Eigen::MatrixXd(t.R_WB);
        d["thrust_N"] = t.thrust_N;
        d["s0"] = Eigen::VectorXd(t.s_rad2_s2);
        d["inside_rotor_box"] = t.inside_rotor_box;
        return d;
      },
      py::arg("scenario_toml"), py::arg("speed"));
}

}  // namespace awquad::python
