"""Guidance laws written in Python (awquad.Guidance), registered by name and named by a scenario."""
import numpy as np
import pytest

import awquad


class Delegating(awquad.Guidance):
    """The paper's potential field, through Python: forwards to awquad.PaperGuidance."""

    def __init__(self, ctx, sc):
        super().__init__()
        self.paper = awquad.PaperGuidance(sc)
        self.resets = 0
        self.calls = 0

    def reset(self):
        self.resets += 1
        self.paper.reset()

    def command(self, inp):
        self.calls += 1
        return self.paper.command(inp)

    def sensing_radius_m(self):
        return self.paper.sensing_radius_m()


class Attraction(awquad.Guidance):
    """Eq. (50) alone, in numpy: the paper's guidance where no obstacle is sensed."""

    def __init__(self, ctx):
        super().__init__()
        self.goal = ctx["goal_W"].copy()
        self.s_d = ctx["potential_field"]["s_d"]
        self.d_s = ctx["potential_field"]["d_s"]

    def command(self, inp):
        p_g = self.goal - inp["p_W"]
        d = np.linalg.norm(p_g)
        return self.s_d * p_g / d if d >= self.d_s else self.s_d * p_g / self.d_s


class Constant(awquad.Guidance):
    def __init__(self, ctx):
        super().__init__()
        self.v = np.array([ctx["params"]["speed"], 0.0, 0.0])

    def command(self, inp):
        return {"vel_c_W": self.v, "n_e": len(inp["points_B"])}


class Raises(awquad.Guidance):
    def command(self, inp):
        raise ZeroDivisionError("boom in command")


class BadKey(awquad.Guidance):
    def command(self, inp):
        return {"vel_c_W": [0.0, 0.0, 0.0], "speed": 1.0}


MADE = []
PAPER = awquad.Scenario.paper()


def make_delegating(ctx):
    g = Delegating(ctx, PAPER)
    MADE.append(g)
    return g


awquad.register_guidance("py_paper", make_delegating, "the paper's guidance, through Python")
awquad.register_guidance("py_attraction", Attraction)
awquad.register_guidance("py_constant", Constant,
                         params=[("speed", 0.5, 0.0, 5.0, "m/s", "speed along +x")])
awquad.register_guidance("py_raises", lambda ctx: Raises())
awquad.register_guidance("py_bad_key", lambda ctx: BadKey())


def test_registered_names_are_listed_and_unique():
    names = awquad.guidances()
    for n in ("potential_field", "grid_astar", "py_paper", "py_attraction", "py_constant"):
        assert n in names
    with pytest.raises(awquad.InputError, match="already registered"):
        awquad.register_guidance("py_paper", make_delegating)
    with pytest.raises(awquad.InputError):
        awquad.register_guidance("../evil", make_delegating)


def test_python_guidance_equal_to_the_paper_flies_the_same_trajectory_bit_for_bit():
    # The pillar scene: obstacles are sensed, so the repulsion (48) and n_e are exercised.
    sc = awquad.Scenario.paper().set("simulation.duration", 6.0)
    ref = awquad.run(sc, case=3)
    named = sc.copy().set("guidance.kind", "py_paper")  # validating it builds one (unused)
    MADE.clear()
    got = awquad.run(named, case=3)
    flown = [g for g in MADE if g.calls > 0]
    assert len(flown) == 1 and flown[0].resets == 1
    assert flown[0].calls == len(ref.trace["t"])
    assert ref.trace["n_e"].max() > 0  # obstacle points reached the guidance
    for n in awquad.trace_columns():
        assert np.array_equal(got.trace[n], ref.trace[n], equal_nan=True), n
    assert got.metrics["distance_m"] == ref.metrics["distance_m"]


def test_numpy_attraction_flies_the_cpp_guidance_without_obstacles_to_rounding():
    sc = awquad.Scenario.paper().update({"simulation.duration": 5.0, "obstacles": []})
    ref = awquad.run(sc, case=3)
    got = awquad.run(sc.copy().set("guidance.kind", "py_attraction"), case=3)
    assert ref.trace["n_e"].max() == 0
    for n in ("x", "y", "z", "u_c", "v_c", "w_c"):
        np.testing.assert_allclose(got.trace[n], ref.trace[n], rtol=0, atol=1e-9, err_msg=n)


def test_params_and_dict_commands_and_stepping():
    sc = awquad.Scenario.paper().update({"simulation.duration": 1.0, "guidance.kind": "py_constant",
                                         "guidance.params.speed": 1.5})
    r = awquad.run(sc, case=1)
    assert np.all(r.trace["u_c"] == 1.5) and np.all(r.trace["v_c"] == 0.0)
    sim = awquad.ClosedLoop(sc, case=1)
    sim.step_n(10)
    assert sim.steps_taken == 10
    with pytest.raises(awquad.InputError, match="guidance.params.speed"):
        sc.copy().set("guidance.params.speed", 9.0)


def test_errors_in_python_guidance_end_the_run_and_are_raised():
    sc = awquad.Scenario.paper().set("simulation.duration", 1.0)
    with pytest.raises(ZeroDivisionError, match="boom in command"):
        awquad.run(sc.copy().set("guidance.kind", "py_raises"), case=1)
    with pytest.raises(RuntimeError, match="unknown key \"speed\""):
        awquad.run(sc.copy().set("guidance.kind", "py_bad_key"), case=1)
    with pytest.raises(TypeError, match="awquad.Guidance"):
        awquad.register_guidance("py_not_a_guidance", lambda ctx: object())
        awquad.run(sc.copy().set("guidance.kind", "py_not_a_guidance"), case=1)
