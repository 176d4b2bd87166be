"""awquad.Batch: every vehicle equals its own awquad.ClosedLoop bit for bit; bad actions are
clear errors (shape, dtype) or end only their vehicle (NaN, out of range); the memory budget
refuses a batch before it allocates; set_state / reset(options) start where asked."""
import os
import subprocess
import sys

import numpy as np
import pytest

import awquad


def noisy(duration=1.0):
    return (awquad.Scenario.paper().set("simulation.duration", duration)
            .set("noise.state.velocity_sigma", 0.02))


def state_row(sim):
    s = sim.state
    return np.concatenate([s["p_W"], s["v_W"], s["q_WB"], s["omega_B"]])


def test_vehicles_equal_their_closed_loops():
    sc = noisy(0.5)
    b = awquad.Batch(sc, n=4, case=3, seed=7, jobs=2)
    sims = [awquad.ClosedLoop(b.scenario(i), case=3) for i in range(4)]
    assert b.scenario(0).get("noise.state.seed") != b.scenario(1).get("noise.state.seed")
    state = b.state  # a view: updated in place by every step
    while not b.done.all():
        b.step()
        for i, s in enumerate(sims):
            if not s.done:
                s.step()
            assert np.array_equal(state[i], state_row(s)), (i, s.steps_taken)
    assert list(b.outcome) == [s.outcome for s in sims]
    assert (b.steps_taken == [s.steps_taken for s in sims]).all()
    assert not np.array_equal(state[0], state[1])
    with pytest.raises(ValueError):
        state[0, 0] = 1.0  # read-only


def test_actions_shape_dtype_and_bad_values():
    sc = noisy(0.3)
    b = awquad.Batch(sc, n=3, case=2, action="thrust_torque")
    assert b.action_dim == 4 and b.action_high[0] > 9.9
    hover = np.tile([1.01 * 9.81, 0.0, 0.0, 0.0], (3, 1))
    with pytest.raises(TypeError, match="float64"):
        b.step(hover.astype(np.int64))
    with pytest.raises(ValueError, match=r"shape \(3, 4\)"):
        b.step(hover[:2])
    with pytest.raises(TypeError, match="needs an array"):
        b.step(None)
    with pytest.raises(TypeError, match="numpy array"):
        b.step([[0.0] * 4] * 3)
    ref = awquad.Batch(sc, n=3, case=2, action="thrust_torque")
    bad = hover.copy()
    bad[1, 2] = np.nan
    bad[2, 0] = 1e3
    for _ in range(50):
        b.step(bad)
        ref.step(hover)
        assert np.array_equal(b.state[0], ref.state[0])
    assert b.done[1] and b.outcome[1] == "diverged" and b.steps_taken[1] == 0
    assert not b.done[2] and b.clipped[2] and not b.clipped[0]
    assert b.state[2, 5] < ref.state[2, 5]  # clipped to full thrust: climbs faster (z down)
    strict = awquad.Batch(sc, n=3, case=2, action="thrust_torque", invalid_action="diverge")
    strict.step(bad)
    assert list(strict.done) == [False, True, True]
    assert strict.outcome[2] == "diverged"
    # float32 actions are taken too (widened exactly)
    f = awquad.Batch(sc, n=3, case=2, action="thrust_torque")
    f.step(hover.astype(np.float32))
    assert f.steps_taken.tolist() == [1, 1, 1]


def test_bad_options():
    with pytest.raises(ValueError, match="motor_speeds"):
        awquad.Batch(n=2, action="rpm")
    with pytest.raises(ValueError, match="clip"):
        awquad.Batch(n=2, action="thrust_torque", invalid_action="ignore")
    with pytest.raises(ValueError, match="vehicles = 0"):
        awquad.Batch(n=0)


def test_memory_budget_refuses_before_allocating(tmp_path):
    # A separate process: the budget is read from the environment.
    code = ("import awquad\n"
            "try:\n"
            "    awquad.Batch(n=1000000)\n"
            "except awquad.InputError as e:\n"
            "    print('REFUSED', e)\n")
    env = dict(os.environ, AWQUAD_MEMORY_BUDGET="64M")
    p = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=60)
    assert "REFUSED" in p.stdout, p.stdout + p.stderr
    assert "MiB" in p.stdout and "AWQUAD_MEMORY_BUDGET" in p.stdout and "vehicles = 1000000" in p.stdout


def test_reset_to_given_states_and_mask():
    sc = awquad.Scenario.paper().set("simulation.duration", 0.2)
    b = awquad.Batch(sc, n=3, case=3)
    p = np.array([[0.0, 1.5, 3.0], [0.5, 1.0, 2.5], [0.2, 1.2, 2.8]])
    v = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.5, 0.0]])
    b.reset(p_W=p, v_W=v)
    assert np.array_equal(b.state[:, 0:3], p) and np.array_equal(b.state[:, 3:6], v)
    # vehicle 1 equals a ClosedLoop from the same start given in the scenario
    sc1 = sc.copy().set("mission.start", [0.5, 1.0, 2.5]).set("mission.start_velocity", [1.0, 0.0, 0.0])
    sim = awquad.ClosedLoop(sc1, case=3)
    for _ in range(100):
        b.step()
        sim.step()
    assert np.array_equal(b.state[1], state_row(sim))
    b.reset(mask=np.array([True, False, False]))
    assert b.steps_taken.tolist() == [0, 100, 100]
    with pytest.raises(ValueError, match=r"shape \(3, 3\)"):
        b.reset(p_W=p[:2])
    with pytest.raises(ValueError, match="finite"):
        b.reset(v_W=np.full((3, 3), np.nan))


def test_closed_loop_set_state_and_reset_options():
    sc = awquad.Scenario.paper().set("simulation.duration", 0.2)
    a = awquad.ClosedLoop(sc, case=3)
    a.set_state(p_W=[0.0, 1.4, 3.0], v_W=[0.3, 0.0, 0.0])
    assert np.array_equal(a.state["v_W"], [0.3, 0.0, 0.0])
    b = awquad.ClosedLoop(sc, case=3)
    b.reset(options={"p_W": [0.0, 1.4, 3.0], "v_W": [0.3, 0.0, 0.0]})
    a.step_n(-1)
    b.step_n(-1)
    assert a.metrics == b.metrics
    b.reset()
    assert np.array_equal(b.state["p_W"], [0.0, 1.5, 3.0]) and np.array_equal(b.state["v_W"], [0, 0, 0])
    with pytest.raises(ValueError, match="p_W"):
        a.set_state(p_W=[0.0, 1.0])


def test_step_n_and_run_equal_single_steps():
    sc = noisy(0.3)
    a = awquad.Batch(sc, n=5, case=3, seed=2)
    b = awquad.Batch(sc, n=5, case=3, seed=2)
    for _ in range(120):
        a.step()
    b.step(steps=120)
    assert np.array_equal(a.state, b.state)
    assert list(b.run()) == list(a.run())
    assert np.array_equal(a.state, b.state) and b.done.all()
    with pytest.raises(ValueError, match="steps = 0"):
        b.step(steps=0)
