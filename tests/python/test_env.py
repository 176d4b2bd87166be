"""awquad.Env / awquad.VectorEnv against gymnasium's API contract, tested here (gymnasium is not
a dependency and is not packaged by Debian): spaces as gymnasium's Box describes them,
reset(seed=, options=) -> (obs, info), step -> 5-tuple, seeding determinism, autoreset in the
"next step" mode, rewards and terminations."""
import numpy as np
import pytest

import awquad


def short(duration=0.3):
    return awquad.Scenario.paper().set("simulation.duration", duration).set("noise.state.velocity_sigma", 0.02)


def hover(env):
    T = 1.01 * 9.81
    return np.tile([T, 0.0, 0.0, 0.0], (env.num_envs, 1))


def test_spaces_describe_the_box():
    env = awquad.VectorEnv(short(), num_envs=4, action="thrust_body_rates")
    s = env.single_action_space
    assert s.shape == (4,) and s.dtype == np.float64
    assert s.low.shape == (4,) and s.high.shape == (4,)
    assert s.low[0] == 0.0 and s.high[0] > 9.9 and s.low[1] == -s.high[1]
    assert env.action_space.shape == (4, 4)
    assert env.observation_space.shape == (4, 13) and env.single_observation_space.shape == (13,)
    obs, info = env.reset(seed=0)
    assert obs.shape == (4, 13) and obs.dtype == np.float64
    assert env.observation_space.contains(obs)
    a = env.action_space.sample()
    assert env.action_space.contains(a) and a.dtype == np.float64
    assert awquad.VectorEnv(short(), num_envs=2, action="velocity").single_action_space.shape == (3,)
    m = awquad.VectorEnv(short(), num_envs=2, action="motor_speeds").single_action_space
    assert (m.low == 0).all() and (m.high == 628.0).all()


def test_step_contract_and_seeding_determinism():
    def rollout(seed, n=3):
        env = awquad.VectorEnv(short(), num_envs=n, action="thrust_body_rates", start_spread=0.2)
        env.action_space.seed(seed)
        obs, _ = env.reset(seed=seed)
        out = [obs]
        for _ in range(50):
            obs, r, term, trunc, info = env.step(env.action_space.sample() * 0.0 + hover(env))
            assert r.shape == (n,) and term.dtype == bool and trunc.dtype == bool
            assert set(info) >= {"outcome", "saturated", "clipped", "time"}
            out.append(obs)
        return np.array(out)
    a, b, c = rollout(1), rollout(1), rollout(2)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)
    assert not np.array_equal(a[0, 0], a[0, 1])  # the starts are drawn per vehicle


def test_autoreset_next_step():
    env = awquad.VectorEnv(short(0.05), num_envs=2, action="thrust_torque", max_episode_steps=None)
    obs0, _ = env.reset(seed=3)
    n_steps = env.batch.control_steps
    for k in range(n_steps):
        obs, r, term, trunc, info = env.step(hover(env))
        assert not (term.any() or trunc.any()), k
    obs, r, term, trunc, info = env.step(hover(env))  # the last row: the run ends at its duration
    assert trunc.all() and not term.any() and list(info["outcome"]) == ["timeout", "timeout"]
    obs, r, term, trunc, info = env.step(hover(env))  # autoreset: start observation, reward 0
    assert np.array_equal(obs, obs0) and (r == 0).all() and not (term.any() or trunc.any())
    assert (info["steps"] == 0).all()
    obs, r, term, trunc, info = env.step(hover(env))
    assert (info["steps"] == 1).all()


def test_terminations_and_rewards():
    # Zero thrust from the start: the vehicle falls to the ground ([ground] on) -> collision.
    sc = short(3.0).set("ground.enabled", True)
    env = awquad.VectorEnv(sc, num_envs=2, action="thrust_torque", reward={"collision": -7.0, "progress": 0.0})
    env.reset(seed=0)
    a = hover(env)
    a[1, 0] = 0.0
    for _ in range(3000):
        obs, r, term, trunc, info = env.step(a)
        if term[1]:
            break
    assert term[1] and info["outcome"][1] == "collision" and r[1] == -7.0
    assert not term[0]
    env2 = awquad.VectorEnv(sc, num_envs=1, action="thrust_torque", terminate_on=())
    env2.reset(seed=0)
    z = np.zeros((1, 4))
    for _ in range(3000):
        obs, r, term, trunc, info = env2.step(z)
        if term[0] or trunc[0]:
            break
    assert trunc[0] and not term[0]  # a collision not in terminate_on ends as truncated
    with pytest.raises(ValueError, match="unknown keys"):
        awquad.VectorEnv(sc, reward={"speed": 1.0})
    with pytest.raises(ValueError, match="terminate_on"):
        awquad.VectorEnv(sc, terminate_on=("bored",))


def test_single_env_and_options():
    env = awquad.Env(short(0.05), action="velocity")
    obs, info = env.reset(seed=5, options={"p_W": [0.1, 1.5, 3.0], "v_W": [0.2, 0.0, 0.0]})
    assert obs.shape == (13,) and obs[3] == 0.2
    assert np.allclose(obs[0:3], np.array([0.1, 1.5, 3.0]) - env.batch.goal_W)
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(4))
    done = False
    while not done:
        obs, r, term, trunc, info = env.step(np.zeros(3))
        assert isinstance(r, float) and isinstance(term, bool)
        done = term or trunc
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(3))
    with pytest.raises(ValueError, match="options"):
        env.reset(options={"x": 1})
