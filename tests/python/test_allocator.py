"""Allocators written in Python (awquad.Allocator), registered by name and named by a case."""
import numpy as np
import pytest

import awquad


class PyClip(awquad.Allocator):
    """The paper's rotor-by-rotor clip, in Python."""

    def __init__(self, ctx):
        super().__init__()
        self.M_inv = ctx["M_inv"].copy()
        self.s_max = ctx["s_max"]
        self.calls = 0

    def apply(self, u_cmd):
        self.calls += 1
        return np.clip(self.M_inv @ u_cmd, 0.0, self.s_max)


class Uniform(awquad.Allocator):
    """Shift all four rotors down by the excess of the largest (the Crazyflie's)."""

    def __init__(self, ctx):
        super().__init__()
        self.M_inv, self.s_max = ctx["M_inv"].copy(), ctx["s_max"]

    def apply(self, u_cmd):
        s = self.M_inv @ u_cmd
        excess = s.max() - self.s_max
        if excess > 0:
            s = s - excess
        return np.clip(s, 0.0, self.s_max)


class TooFast(awquad.Allocator):
    def __init__(self, ctx):
        super().__init__()
        self.s_max = ctx["s_max"]

    def apply(self, u_cmd):
        return np.full(4, 2.0 * self.s_max)


class Raises(awquad.Allocator):
    def apply(self, u_cmd):
        raise ZeroDivisionError("boom in apply")


MADE = []


def make_py_clip(ctx):
    a = PyClip(ctx)
    MADE.append(a)
    return a


awquad.register_allocator("py_clip", make_py_clip, "clip, in Python")
awquad.register_allocator("py_uniform", Uniform)
awquad.register_allocator("py_too_fast", TooFast)
awquad.register_allocator("py_raises", lambda ctx: Raises())


def with_allocation(name, duration=4.0):
    # Case 2 of the paper (saturation, no AWC) with the given allocator.
    return awquad.Scenario.paper().update({"simulation.duration": duration,
                                           "cases[1].allocation": name})


def test_registered_names_are_listed_and_unique():
    names = awquad.allocators()
    for n in ("clip", "px4", "px4_airmode", "uniform", "py_clip", "py_uniform"):
        assert n in names
    with pytest.raises(awquad.InputError, match="already registered"):
        awquad.register_allocator("py_clip", make_py_clip)
    with pytest.raises(awquad.InputError):
        awquad.register_allocator("../evil", make_py_clip)


def test_python_clip_flies_the_cpp_clip_run():
    # Without AWC the allocator is all that differs; a Python clip must fly the same run (to
    # rounding: numpy's M_inv @ u sums in another order than Eigen's product).
    ref = awquad.run(with_allocation("clip"), case=2)
    MADE.clear()
    got = awquad.run(with_allocation("py_clip"), case=2)
    assert len(MADE) == 1 and MADE[0].calls == len(got.trace["t"])
    for c in ("x", "y", "z", "phi", "theta", "psi"):
        np.testing.assert_allclose(got.trace[c], ref.trace[c], rtol=0, atol=1e-9, err_msg=c)
    for c in ("w1", "w2", "w3", "w4"):
        np.testing.assert_allclose(got.trace[c], ref.trace[c], rtol=1e-12, atol=1e-9, err_msg=c)
    assert np.array_equal(got.trace["any_sat"], ref.trace["any_sat"])
    assert got.outcome == ref.outcome
    assert abs(got.metrics["distance_m"] - ref.metrics["distance_m"]) < 1e-9


def test_python_uniform_equals_the_cpp_uniform_and_differs_from_clip():
    ref = awquad.run(with_allocation("uniform"), case=2)
    got = awquad.run(with_allocation("py_uniform"), case=2)
    clip = awquad.run(with_allocation("clip"), case=2)
    np.testing.assert_allclose(got.trace["w1"], ref.trace["w1"], rtol=0, atol=1e-6)
    assert not np.array_equal(got.trace["w1"], clip.trace["w1"])


def test_stepping_and_parallel_runs_use_the_python_allocator():
    sc = with_allocation("py_clip", duration=1.0)
    ref = awquad.run(sc, case=2)
    sim = awquad.ClosedLoop(sc, case=2)
    sim.step_n(-1)
    assert sim.outcome == ref.outcome
    # All cases at once: the loops run in worker threads and take the GIL for each call.
    res = awquad.run_cases(sc)
    assert res[2].metrics["distance_m"] == ref.metrics["distance_m"]  # same allocator: same bits


def test_a_bad_allocator_is_a_clear_error():
    with pytest.raises(RuntimeError, match=r"s_app\[0\] = .*expected a squared rotor speed in \[0, w_max\^2\]"):
        awquad.run(with_allocation("py_too_fast", 0.5), case=2)
    with pytest.raises(ZeroDivisionError, match="boom in apply"):
        awquad.run(with_allocation("py_raises", 0.5), case=2)
    with pytest.raises(awquad.InputError, match=r'did you mean "py_clip"'):
        with_allocation("py_clpi")


def hexa(source_dir, name, duration=2.0):
    # The hexarotor (six rotors) with case 2 (saturation, no AWC) on the given allocator.
    sc = awquad.Scenario.load(source_dir / "scenarios" / "hexa.toml")
    return sc.update({"simulation.duration": duration, "cases[1].allocation": name})


class FourOnly(awquad.Allocator):
    def apply(self, u_cmd):
        return np.zeros(4)


awquad.register_allocator("py_four_only", lambda ctx: FourOnly())


def test_a_python_allocator_gets_n_rotors(source_dir):
    # The context of a hexarotor: M 4x6, M_inv 6x4 (the pseudo-inverse: M M_inv = I); the same
    # Python clip flies the C++ clip run, and returning four speeds is a clear error.
    seen = {}

    def make(ctx):
        seen.update(ctx)
        return PyClip(ctx)

    awquad.register_allocator("py_clip_n", make)
    ref = awquad.run(hexa(source_dir, "clip"), case=2)
    got = awquad.run(hexa(source_dir, "py_clip_n"), case=2)
    assert seen["rotor_count"] == 6
    assert seen["M"].shape == (4, 6) and seen["M_inv"].shape == (6, 4)
    np.testing.assert_allclose(seen["M"] @ seen["M_inv"], np.eye(4), atol=1e-12)
    for c in ("x", "y", "z", "w1", "w4"):
        np.testing.assert_allclose(got.trace[c], ref.trace[c], rtol=1e-9, atol=1e-9, err_msg=c)
    with pytest.raises(RuntimeError, match="must return 6 squared rotor speeds"):
        awquad.run(hexa(source_dir, "py_four_only", 0.5), case=2)
