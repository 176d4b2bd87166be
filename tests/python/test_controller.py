"""Controllers written in Python, called by the C++ loop (awquad.Controller)."""
import importlib.util

import numpy as np
import pytest

import awquad
from conftest import SOURCE_DIR


def example():
    spec = importlib.util.spec_from_file_location(
        "custom_controller", SOURCE_DIR / "examples" / "python" / "custom_controller.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


# Columns a Python controller drives (the state, commands, actuators, guidance); the paper
# controller's internal signals (groups reference, awc) and the regimes computed from them are
# not passed through u_cmd.
DRIVEN = ["t", "x", "y", "z", "vx", "vy", "vz", "phi", "theta", "psi", "p", "q", "r", "qw", "qx",
          "qy", "qz", "T_cmd", "tau1_cmd", "tau2_cmd", "tau3_cmd", "T_app", "tau1_app", "tau2_app",
          "tau3_app", "w1", "w2", "w3", "w4", "w1_cmd", "w2_cmd", "w3_cmd", "w4_cmd", "any_sat",
          "fx_ext", "fy_ext", "fz_ext", "u_c", "v_c", "w_c", "n_e", "clearance", "dist",
          "Dz_T", "Dz_tau1", "Dz_tau2", "Dz_tau3"]


@pytest.mark.parametrize("case", [1, 2, 3])
def test_paper_controller_from_python_reproduces_the_cpp_run(case):
    sc = awquad.Scenario.paper().set("simulation.duration", 12.0)
    ref = awquad.run(sc, case=case)
    got = awquad.run(sc, case=case, controller=example().Echo(sc, case))
    for c in DRIVEN:
        assert np.array_equal(got.trace[c], ref.trace[c]), c
    for k in ("outcome", "distance_m", "arrival_time_s", "min_clearance_m", "peak_rotor_speed_cmd",
              "peak_rotor_speed_applied", "saturated_percent", "final_goal_distance_m"):
        assert got.metrics[k] == ref.metrics[k], k


def test_python_pid_flies_the_paper_scenario():
    sc = awquad.Scenario.paper()
    r = awquad.run(sc, case=3, controller=example().RatePID(sc))
    assert r.outcome == "arrived", r.metrics
    assert r.metrics["min_clearance_m"] > 0.15


def test_stepping_with_a_python_controller_equals_run():
    ex = example()
    sc = awquad.Scenario.paper().set("simulation.duration", 2.0)
    ref = awquad.run(sc, case=3, controller=ex.RatePID(sc))
    sim = awquad.ClosedLoop(sc, case=3, controller=ex.RatePID(sc))
    rows = []
    while not sim.done:
        sim.step()
        rows.append(sim.last_row())
    got = np.array(rows).T
    for i, n in enumerate(awquad.trace_columns()):
        assert np.array_equal(got[i], ref.trace[n], equal_nan=True), n
    sim.reset()
    sim.step_n(-1)
    assert sim.metrics == ref.metrics


def test_controller_errors():
    sc = awquad.Scenario.paper().set("simulation.duration", 0.5)

    class Bad(awquad.Controller):
        def step(self, state, vel_c):
            return [1.0, 2.0]

    with pytest.raises(RuntimeError, match="4 numbers"):
        awquad.run(sc, case=1, controller=Bad())

    class Raises(awquad.Controller):
        def step(self, state, vel_c):
            raise ZeroDivisionError("boom")

    with pytest.raises(ZeroDivisionError, match="boom"):
        awquad.run(sc, case=1, controller=Raises())

    class NoStep(awquad.Controller):
        pass

    with pytest.raises(RuntimeError):
        awquad.run(sc, case=1, controller=NoStep())
    with pytest.raises(TypeError, match="awquad.Controller"):
        awquad.run(sc, case=1, controller=object())

    class Recorder(awquad.Controller):
        def __init__(self):
            super().__init__()
            self.calls = {"reset": 0, "step": 0, "commit": 0}
            self.t = []

        def reset(self, state):
            self.calls["reset"] += 1
            assert np.array_equal(state["p_W"], [0.0, 1.5, 3.0])

        def step(self, state, vel_c):
            self.calls["step"] += 1
            self.t.append(state["t"])
            return np.array([9.9081, 0.0, 0.0, 0.0])

        def commit(self, act):
            self.calls["commit"] += 1
            assert act["u_cmd"][0] == 9.9081

    rec = Recorder()
    r = awquad.run(sc, case=1, controller=rec)
    assert rec.calls["step"] == rec.calls["commit"] == len(r.trace["t"]) - 1 or \
        rec.calls["step"] == rec.calls["commit"] == len(r.trace["t"])
    assert rec.t[:3] == [0.0, 0.001, 0.002]
