"""Stepping from Python: a loop of sim.step() to the end equals run(), row for row."""
import numpy as np
import pytest

import awquad


def short_paper(duration=3.0):
    return awquad.Scenario.paper().set("simulation.duration", duration)


@pytest.mark.parametrize("case", [1, 3])
def test_step_loop_equals_run(case):
    sc = short_paper()
    ref = awquad.run(sc, case=case)
    sim = awquad.ClosedLoop(sc, case=case)
    rows = []
    while not sim.done:
        sim.step()
        rows.append(sim.last_row())
    got = np.array(rows).T
    names = awquad.trace_columns()
    for i, n in enumerate(names):
        assert np.array_equal(got[i], ref.trace[n], equal_nan=True), n
    assert sim.metrics == ref.metrics
    assert sim.outcome == ref.outcome
    assert sim.steps_taken == len(ref.trace["t"])


def test_state_time_reset():
    sim = awquad.ClosedLoop(short_paper(1.0), case=3)
    assert sim.time == 0.0 and not sim.done
    s0 = sim.state
    assert set(s0) == {"p_W", "v_W", "q_WB", "omega_B"}
    assert np.array_equal(s0["p_W"], [0.0, 1.5, 3.0])
    for _ in range(10):
        sim.step()
    assert sim.time == pytest.approx(0.010)
    p10 = sim.state["p_W"].copy()
    assert sim.step_n(-1) > 0 and sim.done
    with pytest.raises(RuntimeError, match="done"):
        sim.step()
    final = sim.metrics
    sim.reset()
    assert sim.time == 0.0 and np.array_equal(sim.state["p_W"], s0["p_W"])
    sim.step_n(10)
    assert np.array_equal(sim.state["p_W"], p10)  # reset restarts the same run
    sim.step_n(-1)
    assert sim.metrics == final


def test_last_signals_are_the_controllers_declared_signals():
    sc = awquad.Scenario.paper().set("simulation.duration", 1.0)
    sim = awquad.ClosedLoop(sc, case=3)
    sim.step_n(100)
    sig = sim.last_signals()
    row = dict(zip(awquad.trace_columns(), sim.last_row()))
    # The paper controller's signals are the trace columns of their names ...
    for n in ("u_d", "phi_d", "omega1_d_dot", "T_nom", "T_beta", "tau3_A", "T_model"):
        assert sig[n] == row[n], n
    # ... and the errors the Remark 1/2 checks read, which the trace does not hold.
    assert set(sig) - set(row) == {"e_w", "e_omega1", "e_omega2", "e_omega3"}
