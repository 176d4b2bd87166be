"""Many vehicles at once (awquad.Batch) and gymnasium-style environments over them
(awquad.Env, awquad.VectorEnv); docs/python.md, "Many vehicles at once".

    b = awquad.Batch(sc, n=1024, case=3, seed=1)            # the scenario's own controller
    while not b.done.all():
        b.step()                                             # GIL released, all cores
    b.state, b.outcome                                       # (N, 13) view, (N,) names

    env = awquad.VectorEnv(sc, num_envs=64, action="thrust_body_rates")
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

The environments follow gymnasium's API contract (reset(seed=, options=) -> obs, info;
step(a) -> obs, reward, terminated, truncated, info; Box spaces; a vector env's autoreset in
gymnasium's default "next step" mode). gymnasium itself is not needed: when it is importable
the spaces are gymnasium.spaces.Box, else awquad.env.Box, which has the same attributes.
"""
from __future__ import annotations

import numpy as np

from . import _core

ACTION_MODES = ("none", "motor_speeds", "thrust_torque", "thrust_body_rates", "velocity")
OUTCOMES = tuple(_core.OUTCOMES)
_OUTCOME_NAMES = np.array(OUTCOMES, dtype=object)


def _scenario_of(sc):
    from . import _scenario_of as of  # the package's (None: the paper's; a path; a Scenario)
    return of(sc)


# ---- Spaces --------------------------------------------------------------------------------------

class Box:
    """A box in R^shape, as gymnasium.spaces.Box describes one: shape, dtype, low, high (arrays of
    that shape), seed(), sample() (uniform where bounded), contains()."""

    def __init__(self, low, high, shape=None, dtype=np.float64, seed=None):
        self.dtype = np.dtype(dtype)
        if shape is None:
            shape = np.shape(low)
        self.shape = tuple(int(s) for s in shape)
        self.low = np.broadcast_to(np.asarray(low, dtype=self.dtype), self.shape).copy()
        self.high = np.broadcast_to(np.asarray(high, dtype=self.dtype), self.shape).copy()
        self.np_random = np.random.default_rng(seed)

    def seed(self, seed=None):
        self.np_random = np.random.default_rng(seed)
        return [seed]

    def sample(self):
        lo, hi = self.low, self.high
        bounded = np.isfinite(lo) & np.isfinite(hi)
        x = self.np_random.normal(size=self.shape)
        u = self.np_random.uniform(size=self.shape)
        x = np.where(bounded, lo + u * (hi - lo), x)
        return x.astype(self.dtype)

    def contains(self, x) -> bool:
        x = np.asarray(x)
        return (x.shape == self.shape and np.can_cast(x.dtype, self.dtype)
                and bool(np.all(x >= self.low)) and bool(np.all(x <= self.high)))

    __contains__ = contains

    def __repr__(self):
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"


def _box(low, high, shape, dtype=np.float64):
    try:  # gymnasium's own Box when it is there (it is not a dependency)
        from gymnasium.spaces import Box as GymBox
        return GymBox(low=np.broadcast_to(low, shape).astype(dtype),
                      high=np.broadcast_to(high, shape).astype(dtype), shape=shape, dtype=dtype)
    except ImportError:
        return Box(low, high, shape, dtype)


# ---- The batch ---------------------------------------------------------------------------------

class Batch:
    """N vehicles of one case of a scenario, stepped in lock-step in C++ (sim::BatchLoop).

    Vehicle i flies scenario(i): the scenario with its random generators' seeds drawn from
    `seed` (None: the scenario's own seeds for every vehicle), bit for bit as
    awquad.ClosedLoop(b.scenario(i), case) would with the same commands.

    action: "none" (the scenario's guidance and controller fly; step() takes no actions),
    "motor_speeds" [rad/s] x4, "thrust_torque" [N, N m x3], "thrust_body_rates" [N, rad/s x3],
    "velocity" [m/s] x3 (flown by the scenario's controller). invalid_action: "clip" (an action
    outside [action_low, action_high] is clipped; `clipped` shows it) or "diverge" (that vehicle
    ends with outcome "diverged"); a NaN always ends its vehicle as diverged. No other vehicle
    is affected. jobs: threads (0: all cores). rate_gain: the body-rate loop's gains [1/s].

    The arrays are read-only numpy views of the batch's buffers, updated in place by every
    step() and reset(): state (N, 13: p_W, v_W, q_WB (w, x, y, z), omega_B) [SI, W z down],
    rotor_speeds (N, 4) [rad/s], u_app (N, 4) [N, N m], time (N,) [s], clearance, goal_distance
    (N,) [m] of the last step, steps_taken (N,), done, saturated, clipped, arrived (N,) bool,
    outcome_code (N,) int8 (names: awquad.env.OUTCOMES; `outcome` gives them as an array).
    """

    def __init__(self, scenario=None, n=1, case=3, seed=None, action="none", invalid_action="clip",
                 jobs=0, rate_gain=None):
        self._sc = _scenario_of(scenario)
        self._case = str(case)
        self._b = _core._Batch(self._sc, self._case, int(n), seed, str(action), str(invalid_action),
                               int(jobs), None if rate_gain is None else [float(g) for g in rate_gain])
        self.action = str(action)
        self.seed = seed
        b = self._b
        self.state, self.rotor_speeds, self.u_app, self.time = b.state, b.rotor_speeds, b.u_app, b.time
        self.clearance, self.goal_distance, self.steps_taken = b.clearance, b.goal_distance, b.steps_taken
        self.done, self.saturated, self.clipped, self.arrived = b.done, b.saturated, b.clipped, b.arrived
        self.outcome_code = b.outcome_code
        self.action_dim = b.action_dim
        self.action_low = np.array(b.action_low)
        self.action_high = np.array(b.action_high)
        self.goal_W = np.array(b.goal_W)
        self.control_dt = b.control_dt
        self.control_steps = b.control_steps

    def __len__(self):
        return len(self._b)

    @property
    def n(self) -> int:
        return len(self._b)

    @property
    def outcome(self):
        """Each vehicle's outcome name so far ("timeout" while flying and not yet arrived)."""
        return _OUTCOME_NAMES[self.outcome_code]

    def step(self, actions=None, active=None, steps=1):
        """One control period of every vehicle that is not done (and, when `active` (N,) bool is
        given, only of those with active[i]). actions: (N, action_dim) float64/float32.
        steps > 1: that many periods with the actions held, each vehicle stepping on in turn
        (the same trajectories as `steps` calls, at less cost per vehicle-step)."""
        self._b.step(actions, active, int(steps))

    def run(self):
        """Steps every vehicle to the end of its run (action "none"); returns `outcome`."""
        while not self.done.all():
            self._b.step(None, None, max(1, int(self.control_steps) + 1))
        return self.outcome

    def reset(self, mask=None, p_W=None, v_W=None, q_WB=None, omega_B=None, rotor_speeds=None):
        """Vehicles back to their start (mask (N,) bool: only those): the scenario's [mission]
        start, or the rows of the given (N, 3) / (N, 4) arrays [SI, W z down; q_WB (w, x, y, z)
        normalised; rotor speeds rad/s]."""
        self._b.reset(mask, p_W, v_W, q_WB, omega_B, rotor_speeds)

    def scenario(self, i: int):
        """Vehicle i's scenario (an awquad.Scenario: the batch's with vehicle i's seeds set)."""
        sc = self._sc.copy()
        ov = self._b._vehicle_overrides(int(i))
        if ov:
            sc._set_toml_many(ov)
        return sc

    def __repr__(self):
        return f"<awquad.Batch of {self.n} vehicles, action {self.action!r}, {int(self.done.sum())} done>"


# ---- Environments ------------------------------------------------------------------------------

DEFAULT_REWARD = {
    "progress": 1.0,    # per metre the goal distance shrinks in a step
    "time": 0.0,        # per second flown (negative: hurry)
    "arrival": 10.0,    # once, when the vehicle arrives (outcome arrived)
    "collision": -10.0,
    "flip": -10.0,
    "stall": -5.0,
    "diverged": -10.0,
}
DEFAULT_TERMINATE_ON = ("arrived", "collision", "flipped", "stalled", "diverged")
_OUTCOME_REWARD_KEY = {"arrived": "arrival", "collision": "collision", "flipped": "flip",
                       "stalled": "stall", "diverged": "diverged"}


class VectorEnv:
    """num_envs vehicles as one gymnasium-style vector environment over an awquad.Batch.

    Observation of a vehicle (13 float64): p_W - goal_W [m], v_W [m/s], q_WB (w, x, y, z),
    omega_B [rad/s] (W z down). Actions: see awquad.Batch (action must not be "none");
    action_space / single_action_space are Boxes of the mode's bounds.

    reward: weights over DEFAULT_REWARD's keys (progress per metre, time per second, and one
    amount when a vehicle ends arrived / in a collision / flipped / stalled / diverged).
    terminate_on: the outcomes that end an episode as terminated; a vehicle that ends otherwise
    (the scenario's duration: outcome timeout, or max_episode_steps) is truncated. With
    simulation.stop_at_arrival = false an arrival is scored but the vehicle flies on.
    start_spread [m]: each reset draws the start position uniformly within +-start_spread of
    [mission] start per axis (from the env's generator, seeded by reset(seed=)).

    Autoreset (gymnasium's default, "next step"): a vehicle that terminated or was truncated
    in step t is reset by step t+1, whose action for it is ignored; it returns its start
    observation with reward 0 and terminated = truncated = False.
    """

    metadata = {"render_modes": [], "autoreset_mode": "next_step"}

    def __init__(self, scenario=None, num_envs=1, case=3, action="thrust_body_rates",
                 invalid_action="clip", reward=None, terminate_on=DEFAULT_TERMINATE_ON,
                 max_episode_steps=None, start_spread=0.0, jobs=0, rate_gain=None):
        if action not in ACTION_MODES or action == "none":
            raise ValueError(f"action = {action!r}: expected one of {ACTION_MODES[1:]}")
        unknown = set(reward or {}) - set(DEFAULT_REWARD)
        if unknown:
            raise ValueError(f"reward: unknown keys {sorted(unknown)}; expected some of {sorted(DEFAULT_REWARD)}")
        bad = set(terminate_on) - set(_OUTCOME_REWARD_KEY)
        if bad:
            raise ValueError(f"terminate_on: unknown outcomes {sorted(bad)}; expected some of "
                             f"{sorted(_OUTCOME_REWARD_KEY)}")
        if not (start_spread >= 0.0 and np.isfinite(start_spread)):
            raise ValueError(f"start_spread = {start_spread}: expected a finite distance >= 0 [m]")
        self._args = dict(scenario=_scenario_of(scenario), n=int(num_envs), case=case, action=action,
                          invalid_action=invalid_action, jobs=jobs, rate_gain=rate_gain)
        self.num_envs = int(num_envs)
        self.reward_weights = {**DEFAULT_REWARD, **(reward or {})}
        self.terminate_on = tuple(terminate_on)
        self._term_codes = np.array([OUTCOMES.index(o) for o in self.terminate_on], dtype=np.int8)
        self._outcome_reward = np.zeros(len(OUTCOMES))
        for o, key in _OUTCOME_REWARD_KEY.items():
            self._outcome_reward[OUTCOMES.index(o)] = self.reward_weights[key]
        self.max_episode_steps = max_episode_steps
        self.start_spread = float(start_spread)
        self._batch = Batch(seed=None, **self._args)
        self._batch_seed = None
        self._rng = np.random.default_rng()
        b = self._batch
        obs_shape = (13,)
        self.single_observation_space = _box(-np.inf, np.inf, obs_shape)
        self.single_action_space = _box(b.action_low, b.action_high, (b.action_dim,))
        self.observation_space = _box(-np.inf, np.inf, (self.num_envs,) + obs_shape)
        self.action_space = _box(np.broadcast_to(b.action_low, (self.num_envs, b.action_dim)),
                                 np.broadcast_to(b.action_high, (self.num_envs, b.action_dim)),
                                 (self.num_envs, b.action_dim))
        self._obs = np.zeros((self.num_envs, 13))
        self._dist = np.zeros(self.num_envs)
        self._autoreset = np.zeros(self.num_envs, dtype=bool)
        self._started = False

    @property
    def batch(self) -> Batch:
        return self._batch

    def _observe(self):
        s = self._batch.state
        np.subtract(s[:, 0:3], self._batch.goal_W, out=self._obs[:, 0:3])
        self._obs[:, 3:13] = s[:, 3:13]
        return self._obs.copy()

    def _starts(self, mask, options):
        """The (N, 3) start positions (and the other parts given in options) for a reset."""
        opts = dict(options or {})
        allowed = {"p_W", "v_W", "q_WB", "omega_B", "rotor_speeds"}
        unknown = set(opts) - allowed
        if unknown:
            raise ValueError(f"options: unknown keys {sorted(unknown)}; expected some of {sorted(allowed)}")
        shape = {"p_W": 3, "v_W": 3, "omega_B": 3, "q_WB": 4, "rotor_speeds": 4}
        out = {}
        for k, v in opts.items():
            a = np.asarray(v, dtype=np.float64)
            if a.shape == (shape[k],):
                a = np.broadcast_to(a, (self.num_envs, shape[k]))
            if a.shape != (self.num_envs, shape[k]):
                raise ValueError(f"options[{k!r}]: expected shape ({shape[k]},) or ({self.num_envs}, {shape[k]}), "
                                 f"found {a.shape}")
            out[k] = np.ascontiguousarray(a)
        if self.start_spread > 0.0 and "p_W" not in out:
            start = np.array(self._args["scenario"].get("mission.start"), dtype=np.float64)
            n_draw = self.num_envs
            offs = self._rng.uniform(-self.start_spread, self.start_spread, size=(n_draw, 3))
            out["p_W"] = start + offs
        return out

    def reset(self, seed=None, options=None):
        """All vehicles back to a start: -> obs (N, 13), info. seed: reseeds the env's generator
        (start draws) and the vehicles' noise draws (vehicle i's seeds from `seed`, as
        awquad.Batch(seed=)); options: start parts p_W, v_W, q_WB, omega_B, rotor_speeds, each
        one row for every vehicle or (N, k)."""
        if seed is not None:
            self._rng = np.random.default_rng(seed)
            if seed != self._batch_seed:
                self._batch = Batch(seed=int(seed), **self._args)
                self._batch_seed = seed
        self._batch.reset(None, **self._starts(None, options))
        self._autoreset[:] = False
        self._started = True
        self._dist[:] = np.linalg.norm(self._batch.state[:, 0:3] - self._batch.goal_W, axis=1)
        return self._observe(), self._info()

    def _info(self):
        b = self._batch
        return {"outcome": b.outcome, "saturated": b.saturated.copy(), "clipped": b.clipped.copy(),
                "time": b.time.copy(), "steps": b.steps_taken.copy()}

    def step(self, actions):
        """-> obs (N, 13), reward (N,), terminated (N,), truncated (N,), info (dict of (N,)
        arrays: outcome, saturated, clipped, time, steps)."""
        if not self._started:
            raise RuntimeError("VectorEnv.step() before reset()")
        b = self._batch
        resetting = self._autoreset.copy()
        if resetting.any():
            b.reset(resetting, **self._starts(resetting, None))
        active = ~resetting
        was_done = b.done.copy()
        b.step(actions, active)
        d = np.linalg.norm(b.state[:, 0:3] - b.goal_W, axis=1)
        w = self.reward_weights
        stepped = active & ~was_done
        reward = np.where(stepped, w["progress"] * (self._dist - d) + w["time"] * b.control_dt, 0.0)
        ended = stepped & b.done
        reward += np.where(ended, self._outcome_reward[b.outcome_code.astype(np.intp)], 0.0)
        self._dist[:] = d
        terminated = ended & np.isin(b.outcome_code, self._term_codes)
        truncated = ended & ~terminated
        if self.max_episode_steps is not None:
            over = stepped & ~ended & (b.steps_taken >= self.max_episode_steps)
            truncated |= over
        self._autoreset = terminated | truncated
        reward[resetting] = 0.0
        return self._observe(), reward, terminated, truncated, self._info()

    def close(self):
        pass


class Env:
    """One vehicle as a gymnasium-style environment (awquad.VectorEnv of one, without
    autoreset): reset(seed=, options=) -> obs (13,), info; step(a) -> obs, reward (float),
    terminated, truncated (bool), info. After an episode ends, call reset()."""

    metadata = {"render_modes": []}

    def __init__(self, scenario=None, case=3, action="thrust_body_rates", **kw):
        self._v = VectorEnv(scenario, num_envs=1, case=case, action=action, **kw)
        self.observation_space = self._v.single_observation_space
        self.action_space = self._v.single_action_space
        self._over = True

    @property
    def batch(self) -> Batch:
        return self._v.batch

    def reset(self, seed=None, options=None):
        obs, info = self._v.reset(seed=seed, options=options)
        self._over = False
        return obs[0], {k: v[0] for k, v in info.items()}

    def step(self, action):
        if self._over:
            raise RuntimeError("Env.step(): the episode is over (or not started); call reset()")
        a = np.asarray(action)
        if a.shape != self.action_space.shape:
            raise ValueError(f"Env.step: action: expected shape {self.action_space.shape}, found {a.shape}")
        obs, r, term, trunc, info = self._v.step(a[None, :])
        self._over = bool(term[0] or trunc[0])
        return obs[0], float(r[0]), bool(term[0]), bool(trunc[0]), {k: v[0] for k, v in info.items()}

    def close(self):
        pass
