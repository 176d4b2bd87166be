"""awquad: the quadrotor anti-windup simulator from Python (docs/python.md).

    import awquad
    sc = awquad.Scenario.paper()
    sc.set("wind.magnitude", 3.0)           # the keys, checks and messages of `--set`
    r = awquad.run(sc, case=3)              # one case; r.metrics, r.trace, r.units
    table = awquad.paper()                  # the three cases of Table I
    sim = awquad.ClosedLoop(sc, case=3)     # step by step
    res = awquad.sweep("studies/gust_magnitude.toml", client=None)   # or a dask Client

Numbers are those of the `awquad` CLI bit for bit: the same C++ runs them (awquad._core).
"""
from __future__ import annotations

import copy
import json
import math
import os
import tomllib

from . import _core
from ._core import (Allocator, Controller, InputError, OutputError, PaperController, Study, allocators,
                    register_allocator, trace_columns)
from ._core import Guidance, PaperGuidance, guidances, register_guidance  # guidance laws in Python

__all__ = [
    "Scenario", "Study", "Controller", "PaperController", "Allocator", "register_allocator", "allocators", "InputError", "OutputError", "Result", "Results", "ClosedLoop",
    "SweepResult", "run", "run_cases", "paper", "design", "sweep", "trace_columns", "units",
]
__all__ += ["Guidance", "PaperGuidance", "register_guidance", "guidances"]
__all__ += ["Batch", "Env", "VectorEnv"]  # many vehicles at once (env.py)
__version__ = _core.__version__

Scenario = _core.Scenario


# ---- Scenarios ----------------------------------------------------------------------------------

def _toml_key(k: str) -> str:
    bare = k and all(ch.isalnum() or ch in "_-" for ch in k)
    return k if bare else _toml_value(k)


class _TooLarge(Exception):
    """A value over the scenario reader's limits, found before converting it."""


def _check_size(v):
    """Raises _TooLarge for a sequence longer than the scenario reader takes (at any depth it
    is converted at) or a string longer than a scenario file may be: checked on len(), before
    any conversion, so a huge list is refused without building its text."""
    if isinstance(v, str):
        if len(v) > _core.MAX_TEXT_INPUT_BYTES:
            raise _TooLarge(f"a string of {len(v)} characters; a scenario value holds at most "
                            f"{_core.MAX_TEXT_INPUT_BYTES} bytes (the size limit of a scenario file)")
        return
    shape = getattr(v, "shape", None)  # numpy arrays: every axis
    lengths = list(shape) if shape is not None else [len(v)] if isinstance(v, (list, tuple, dict)) else []
    for n in lengths:
        if n > _core.MAX_ARRAY_ELEMENTS:
            raise _TooLarge(f"an array of {n} elements; a scenario value holds at most "
                            f"{_core.MAX_ARRAY_ELEMENTS}")


_MAX_NESTING = 256  # the scenario reader's limit on nested arrays and tables (TOML_MAX_NESTED_VALUES)


def _toml_value(v, depth: int = 0) -> str:
    """A Python value as TOML text, as one would write it after `--set KEY=`."""
    if depth > _MAX_NESTING:
        raise _TooLarge(f"a value nested more than {_MAX_NESTING} levels deep (or a list or dict "
                        f"that contains itself); a scenario value nests at most {_MAX_NESTING}")
    _check_size(v)
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)  # shortest round-trip form: the same double as the CLI's
    if isinstance(v, str):
        out = ['"']
        for ch in v:
            if ch in '"\\':
                out.append("\\" + ch)
            elif ord(ch) < 0x20 or ord(ch) == 0x7F:
                out.append("\\u%04X" % ord(ch))
            else:
                out.append(ch)
        out.append('"')
        return "".join(out)
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_toml_key(k)} = {_toml_value(x, depth + 1)}" for k, x in v.items()) + "}"
    if hasattr(v, "tolist"):  # numpy arrays and scalars
        return _toml_value(v.tolist(), depth)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x, depth + 1) for x in v) + "]"
    raise TypeError(f"cannot write a {type(v).__name__} as a scenario value")


def _value_text(key, value) -> str:
    try:
        return _toml_value(value)
    except _TooLarge as e:
        raise InputError(f"--set {key}=...: {e}") from None


def _scenario_set(self, key: str, value):
    """Sets one key, exactly as `--set KEY=VALUE` does (the same key syntax, e.g.
    "wind.magnitude", "gains.K_a[0]", "obstacles[1].radius"; the same checks).

    Changes this scenario in place and returns it (the same object, not a copy), so calls
    chain: ``sc.set("wind.magnitude", 3.0).set("gains.K_a[0]", 2.0)``. Use ``sc.copy()``
    first to keep the original. Raises InputError with the CLI's message; on an error the
    scenario is unchanged. A list longer than the scenario reader takes (MAX_ARRAY_ELEMENTS)
    is refused before it is converted."""
    self._set_toml(key, _value_text(key, value))
    return self


def _scenario_update(self, values: dict):
    """Sets several keys at once, as several `--set`s on one command line (checked together:
    e.g. simulation.dt and simulation.control_rate_hz that only fit with each other). Changes
    this scenario in place and returns it; on an error nothing changes."""
    self._set_toml_many([(k, _value_text(k, v)) for k, v in values.items()])
    return self


def _scenario_get(self, key: str):
    """The resolved value of a dotted key ("wind.magnitude", "obstacles[0].radius")."""
    node = tomllib.loads(self.to_toml())
    for part in key.replace("]", "").replace("[", ".").split("."):
        node = node[int(part)] if isinstance(node, list) else node[part]
    return node


def _scenario_repr(self):
    return f"<awquad.Scenario {self.name!r} from {self.source}, {len(self.overrides)} override(s)>"


_scenario_load = Scenario.load
_study_load = Study.load


def _load_scenario(path) -> "Scenario":
    """Reads a scenario file (TOML); errors name the file, line and column."""
    return _scenario_load(os.fspath(path))


def _load_study(path) -> "Study":
    """Reads a study file ([study] table; docs/scaling.md)."""
    return _study_load(os.fspath(path))


Scenario.load = staticmethod(_load_scenario)
Study.load = staticmethod(_load_study)
Scenario.set = _scenario_set
Scenario.get = _scenario_get
Scenario.update = _scenario_update
Scenario.__repr__ = _scenario_repr


def _scenario_of(sc) -> Scenario:
    if sc is None:
        return Scenario.paper()
    if isinstance(sc, Scenario):
        return sc
    if isinstance(sc, (str, os.PathLike)):
        return Scenario.load(os.fspath(sc))
    raise TypeError("expected an awquad.Scenario, a scenario file path or None (the paper's)")


def units() -> dict:
    """Unit of every trace column, e.g. units()["T_cmd"] == "N"."""
    return dict(zip(_core.trace_columns(), _core.trace_units()))


# ---- Runs ---------------------------------------------------------------------------------------

class Result:
    """One case's run: `metrics` (dict, the case's entry of summary.json), `trace` (dict of
    numpy arrays, one per trace.csv column: views of the columns of `array`, the recorded rows
    x columns doubles, not copied), `units`, `to_pandas()`."""

    def __init__(self, case, metrics, trace_2d, summary_json=None):
        self.case = case
        self.metrics = metrics
        self.summary_json = summary_json  # == the CLI's summary.json for this case alone
        self._array = trace_2d
        self.array = trace_2d  # rows x columns (awquad.trace_columns() order), or None
        names = _core.trace_columns()
        self.trace = {} if trace_2d is None else {n: trace_2d[:, i] for i, n in enumerate(names)}
        self.units = units()

    @property
    def outcome(self) -> str:
        return self.metrics["outcome"]

    @property
    def distance_m(self) -> float:
        return self.metrics["distance_m"]

    def to_pandas(self):
        """The trace as a pandas DataFrame (needs pandas), one column per trace column; the
        units travel with it: `df.attrs["units"]` maps each column to its unit (as units())."""
        import pandas as pd
        if self._array is None:
            raise ValueError("this run recorded no trace (trace=False)")
        df = pd.DataFrame(self._array, columns=_core.trace_columns())
        df.attrs["units"] = dict(self.units)
        return df

    def __repr__(self):
        return (f"<awquad.Result {self.case}: {self.outcome}, distance {self.distance_m:.4f} m, "
                f"{len(next(iter(self.trace.values()))) if self.trace else 0} trace rows>")


class Results:
    """Several cases of one scenario: `runs` (case name -> Result), `table` (table.md),
    `table_csv`, `summary_json` (== the CLI's summary.json, byte for byte)."""

    def __init__(self, summary_json, table_md, table_csv, names, arrays):
        self.summary_json = summary_json
        self.table = table_md
        self.table_csv = table_csv
        self.summary = json.loads(summary_json)
        metrics = self.summary["cases"]
        self.runs = {}
        for i, n in enumerate(names):
            self.runs[n] = Result(n, metrics[i], arrays[i] if arrays else None)

    def __getitem__(self, key):
        if isinstance(key, int):
            return list(self.runs.values())[key - 1]
        return self.runs[key]

    def __iter__(self):
        return iter(self.runs.values())

    def __len__(self):
        return len(self.runs)

    def to_pandas(self):
        """One row per case: the metrics (flat), as table.csv has them."""
        import pandas as pd
        return pd.DataFrame([{k: v for k, v in r.metrics.items() if k != "regimes"} for r in self])

    def __repr__(self):
        return self.table


def run_cases(scenario=None, cases=None, trace: bool = True, jobs: int = 0) -> Results:
    """Runs several cases (None: all of the scenario's) in parallel on `jobs` threads (0: all
    cores), as `awquad run SCENARIO --cases ...`. The GIL is released; Ctrl-C interrupts."""
    sc = _scenario_of(scenario)
    keys = None if cases is None else list(cases)
    return Results(*_core._run_cases(sc, keys, trace, jobs))


def run(scenario=None, case=3, trace: bool = True, controller=None) -> Result:
    """Runs one case (1-based index or name) of a scenario (None: the paper's), as
    `awquad run SCENARIO --case CASE`: the same numbers bit for bit. The GIL is released
    while it runs (threads run cases in parallel); Ctrl-C raises KeyboardInterrupt.

    controller: an awquad.Controller (a Python subclass) that replaces the paper's controller
    for this run; the C++ loop calls its step() every control period (in this thread)."""
    if controller is not None:
        rs = Results(*_core._run_with_controller(_scenario_of(scenario), case, controller, trace))
    else:
        rs = run_cases(scenario, [case], trace=trace, jobs=1)
    r = next(iter(rs))
    r.summary_json = rs.summary_json
    return r


def paper(trace: bool = True, jobs: int = 0) -> Results:
    """`awquad paper`: the three cases of Table I on the paper scenario."""
    return run_cases(Scenario.paper(), None, trace=trace, jobs=jobs)


# ---- Stepping -----------------------------------------------------------------------------------

class ClosedLoop:
    """One case as a steppable closed loop (sim::ClosedLoop):

        sim = awquad.ClosedLoop(sc, case=3)
        while not sim.done:
            sim.step()
            x = sim.state            # dict: p_W, v_W, q_WB (w, x, y, z), omega_B
        sim.outcome, sim.metrics

    `last_row()` is the last step's trace row (as run() records it), `last_signals()` the
    signals the controller declares (name -> value; the paper's: docs/architecture.md), `step_n(n)` takes n steps
    (all the rest for n < 0) without returning to Python. `controller`: an awquad.Controller
    that replaces the paper's (None): the loop calls its step() every period.
    """

    def __init__(self, scenario=None, case=3, controller=None):
        key = str(case)
        self._controller = controller
        self._scenario, self._key = _scenario_of(scenario), key
        self._loop = _core._ClosedLoop(self._scenario, key, controller)
        self.step = self._loop.step
        self.step_n = self._loop.step_n
        self.last_row = self._loop.last_row
        self.last_signals = self._loop.last_signals  # the controller's declared signals: name -> value

    def reset(self, seed=None, options=None):
        """A new run. seed: the scenario's random generators' seeds are drawn from it (as
        awquad.Batch(seed=seed).scenario(0); the loop is rebuilt); options: a start state,
        keys p_W, v_W, q_WB (w, x, y, z), omega_B, rotor_speeds (unset: the scenario's
        [mission] start; rotors at hover), as set_state()."""
        if seed is not None:
            sc = self._scenario.copy()
            sc._set_toml_many(_core._seed_overrides(self._scenario, int(seed), 0))
            self._loop = _core._ClosedLoop(sc, self._key, self._controller)
            self.step, self.step_n = self._loop.step, self._loop.step_n
            self.last_row, self.last_signals = self._loop.last_row, self._loop.last_signals
        opts = dict(options or {})
        allowed = {"p_W", "v_W", "q_WB", "omega_B", "rotor_speeds"}
        if set(opts) - allowed:
            raise ValueError(f"options: unknown keys {sorted(set(opts) - allowed)}; expected some of {sorted(allowed)}")
        if opts:
            self.set_state(**opts)
        else:
            self._loop.reset()

    def set_state(self, p_W=None, v_W=None, q_WB=None, omega_B=None, rotor_speeds=None):
        """A new run from this state [SI, W z down]: position p_W [m], velocity v_W [m/s],
        attitude q_WB (w, x, y, z; normalised), body rates omega_B [rad/s], rotor speeds [rad/s]
        (unset parts: the scenario's start; rotors at hover)."""
        conv = lambda a: None if a is None else [float(x) for x in a]  # noqa: E731
        self._loop.set_state(conv(p_W), conv(v_W), conv(q_WB), conv(omega_B), conv(rotor_speeds))

    time = property(lambda self: self._loop.time, doc="time of the state [s]")
    done = property(lambda self: self._loop.done)
    outcome = property(lambda self: self._loop.outcome)
    state = property(lambda self: self._loop.state, doc="true state at `time` (SI, W z down)")
    steps_taken = property(lambda self: self._loop.steps_taken)
    case = property(lambda self: self._loop.case)

    @property
    def metrics(self) -> dict:
        """Figures of merit so far (final once done), as Result.metrics."""
        return json.loads(self._loop._metrics_json())["cases"][0]

    columns = staticmethod(trace_columns)


# ---- Design -------------------------------------------------------------------------------------

def design(scenario=None, fix_K_omega_attitude=None, fix_K_omega_thrust=None, margin=0.0) -> dict:
    """`awquad design`: solves LMIs (21) and (40) with SDPA for the scenario's vehicle mass.
    Returns design.json as a dict (status, gains K_omega_i, K_a_i, K_omega_z, K_abar, the LMI
    eigenvalues under "attitude_lmi21" / "thrust_lmi40") plus "text", the CLI's printout."""
    sc = None if scenario is None else _scenario_of(scenario)
    js, text = _core._design(sc, fix_K_omega_attitude, fix_K_omega_thrust, float(margin))
    d = json.loads(js)
    d["text"] = text
    return d


def _regional_aw(A, B_psi, K, u_lower, u_upper, R=None, *, state_scale=None, shape=None,
                 state_bound=None, discrete=True, synthesise=None, global_design=False) -> dict:
    """`awquad.design.regional_aw`: static anti-windup synthesis with a certified region of
    attraction (generalized sector condition; docs/design.md) for your own loop
    x+ = A x + (B_psi + R E) psi(K x) (or x' = ... with discrete=False), psi the deadzone of the
    box u_lower < 0 < u_upper. numpy arrays in, a dict out: status ("Designed", "Infeasible",
    "SolverFailure", "InvalidInput"), message, P, E, G, T, eta, radius, check (the independent
    eigenvalue check). Without R (or synthesise=False) it certifies the loop as it is."""
    import numpy as np

    def mat(x):
        return None if x is None else np.atleast_2d(np.asarray(x, dtype=float))

    def vec(x):
        return None if x is None else np.asarray(x, dtype=float).reshape(-1)

    syn = (R is not None) if synthesise is None else bool(synthesise)
    return _core._design_regional_aw(mat(A), mat(B_psi), mat(K), mat(R), vec(u_lower), vec(u_upper),
                                     vec(state_scale), mat(shape), vec(state_bound), bool(discrete),
                                     syn, bool(global_design))


def _quadrotor_regional(scenario=None, speed=0.0, analysis=False, simulate=0) -> dict:
    """`awquad.design.quadrotor_regional`: `awquad design --antiwindup regional` as a dict: the
    loop model (A, B_psi, K, R, u_lower, u_upper as numpy arrays), the result of regional_aw,
    "text" (the CLI's printout) and, with simulate > 0, the simulation check."""
    toml = None if scenario is None else _scenario_of(scenario).to_toml()
    return _core._design_quadrotor_regional(toml, float(speed), bool(analysis), int(simulate))


def _linear_plant(scenario=None, speed=0.0) -> dict:
    """`awquad.design.linear_plant`: the rigid body linearised at hover (speed 0) or a trimmed
    level flight at `speed` m/s along W x (with the scenario's drag): A (12 x 12), B (12 x 4,
    rotor squared speeds in), the trim."""
    toml = None if scenario is None else _scenario_of(scenario).to_toml()
    return _core._linear_plant(toml, float(speed))


design.regional_aw = _regional_aw
design.quadrotor_regional = _quadrotor_regional
design.linear_plant = _linear_plant


# ---- Sweeps -------------------------------------------------------------------------------------

class SweepResult:
    """A finished sweep: `csv` (== the CLI's results.csv, byte for byte), `header`, `rows`,
    `to_pandas()`, `write(dir)` (results.csv, sweep.toml, scenario.toml as `awquad sweep
    --no-plots` writes them)."""

    def __init__(self, study, header, rows, scenario_toml):
        self.study = study
        self.header = header
        self.rows = rows
        self.scenario_toml = scenario_toml
        self.csv = header + "".join(rows)

    def to_pandas(self):
        import io
        import pandas as pd
        return pd.read_csv(io.StringIO(self.csv))

    def write(self, out_dir):
        """Writes results.csv, scenario.toml and sweep.toml (last, as the CLI's marker) into
        out_dir (created when missing). Each file goes to a fresh temporary file in out_dir
        (O_CREAT | O_EXCL | O_NOFOLLOW) that is renamed over its name: a symbolic link there is
        replaced, never written through; a directory, FIFO, device or socket there is refused.
        Raises awquad.OutputError, and leaves no temporary file, when a file cannot be written.
        """
        out_dir = os.fspath(out_dir)
        try:
            os.makedirs(out_dir, exist_ok=True)
            dir_fd = os.open(out_dir, os.O_RDONLY | os.O_DIRECTORY | os.O_CLOEXEC)
        except OSError as e:
            raise OutputError(f"{out_dir}: cannot create or open the directory: {e.strerror}") from e
        try:
            for name, text in self._files():
                _write_file_atomic(dir_fd, out_dir, name, text.encode("utf-8"))
        finally:
            os.close(dir_fd)

    def _files(self):
        """(name, text) of every file write() writes, in order (sweep.toml last: the marker)."""
        return [("results.csv", self.csv), ("scenario.toml", self.scenario_toml),
                ("sweep.toml", _core._sweep_toml(self.study, self.rows))]

    def __len__(self):
        return len(self.rows)


def _unreplaceable_kind(dir_fd, name):
    """What `name` in dir_fd is when a new file must not replace it, or None (absent, a
    regular file, a symbolic link: lstat, never followed)."""
    import stat
    try:
        st = os.stat(name, dir_fd=dir_fd, follow_symlinks=False)
    except FileNotFoundError:
        return None
    m = st.st_mode
    if stat.S_ISREG(m) or stat.S_ISLNK(m):
        return None
    if stat.S_ISDIR(m):
        return "a directory"
    if stat.S_ISFIFO(m):
        return "a FIFO"
    if stat.S_ISCHR(m) or stat.S_ISBLK(m):
        return "a device"
    return "not a regular file"


def _write_file_atomic(dir_fd, out_dir, name, data):
    """io::write_file_atomic relative to an open directory: a fresh temporary file, renamed."""
    shown = os.path.join(out_dir, name)
    kind = _unreplaceable_kind(dir_fd, name)
    if kind:
        raise OutputError(f"{shown}: is {kind}; awquad replaces only a regular file (or a symbolic "
                          "link, never followed) there: remove it or choose another directory")
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW | os.O_CLOEXEC
    for attempt in range(100):
        tmp = f".{name}.tmp.{os.getpid()}.{attempt}"
        try:
            fd = os.open(tmp, flags, 0o666, dir_fd=dir_fd)
            break
        except FileExistsError:
            continue
        except OSError as e:
            raise OutputError(f"{shown}: cannot write: {e.strerror}") from e
    else:
        raise OutputError(f"{shown}: cannot write: no free temporary name")
    try:
        try:
            view = memoryview(data)
            while view:
                view = view[os.write(fd, view):]
        finally:
            os.close(fd)
        kind = _unreplaceable_kind(dir_fd, name)
        if kind:
            raise OutputError(f"{shown}: is {kind}; awquad replaces only a regular file there")
        os.replace(tmp, name, src_dir_fd=dir_fd, dst_dir_fd=dir_fd)
    except BaseException as e:
        try:
            os.unlink(tmp, dir_fd=dir_fd)
        except OSError:
            pass
        if isinstance(e, OSError) and not isinstance(e, OutputError):
            raise OutputError(f"{shown}: write failed: {e.strerror}") from e
        raise


_STUDY_FIELDS = {"name": str, "description": str, "scenario": str, "sets": list, "params": list,
                 "cases": list, "random": int, "seed": int}


def _study_of(study) -> Study:
    if isinstance(study, Study):
        return study
    if isinstance(study, (str, os.PathLike)):
        return Study.load(os.fspath(study))
    if isinstance(study, dict):
        st = Study()
        for k, v in study.items():
            if not isinstance(k, str) or k not in _STUDY_FIELDS:
                raise InputError(f"study: unknown key \"{k}\" (expected name, description, "
                                 "scenario, sets, params, cases, random, seed)")
            kind = _STUDY_FIELDS[k]
            if k == "scenario" and isinstance(v, os.PathLike):
                v = os.fspath(v)
            if kind is str:
                ok = isinstance(v, str)
                expected = "a string"
            elif kind is list:
                ok = isinstance(v, (list, tuple)) and all(isinstance(x, str) for x in v)
                expected = "a list of strings"
            else:
                ok = isinstance(v, int) and not isinstance(v, bool) and 0 <= v < 2**64
                expected = "a whole number from 0 to 2**64 - 1"
            if not ok:
                found = f"found type {type(v).__name__}"
                if kind is list and isinstance(v, (list, tuple)):
                    i = next(i for i, x in enumerate(v) if not isinstance(x, str))
                    found = f"element {i} has type {type(v[i]).__name__}"
                elif isinstance(v, int) and not isinstance(v, bool):
                    found = f"found {v}" if abs(v) < 10**30 else "found a larger number"
                raise InputError(f"study: key \"{k}\": expected {expected}, {found}")
            setattr(st, k, list(v) if kind is list else v)
        return st
    raise TypeError("expected an awquad.Study, a study file path or a dict of its keys")


def _shard_task(study, index, count, jobs):
    """One shard on a Dask worker (module-level so that workers import it by name)."""
    header, rows, scenario_toml = _core._run_shard(study, index, count, jobs)
    return header, rows, scenario_toml


def sweep(study, client=None, shards=None, jobs: int = 0) -> SweepResult:
    """Runs a study (a study file path, an awquad.Study or a dict of its [study] keys).

    client=None: here, on `jobs` threads (0: all cores), as `awquad sweep --study`.
    client=a dask.distributed.Client: `shards` tasks (default: one per worker), each the CLI's
    `--shard I/N`, run on the cluster's workers and merged as `awquad merge` does. Either way
    the result's `csv` equals the CLI's results.csv byte for byte. Workers need awquad
    importable and the scenario file readable (a shared file system; docs/scaling.md).
    """
    st = _study_of(study)
    if client is None:
        header, rows, scen = _core._run_shard(st, 0, 1, jobs)
        return SweepResult(st, header, rows, scen)
    # Workers may run elsewhere: send the scenario path as an absolute one.
    shipped = copy.copy(st)
    if shipped.scenario:
        shipped.scenario = os.path.abspath(shipped.scenario)
    n = shards or max(1, len(client.scheduler_info().get("workers", {})))
    futures = [client.submit(_shard_task, shipped, i, n, jobs, pure=False) for i in range(n)]
    try:
        parts = client.gather(futures)
    except KeyboardInterrupt:
        client.cancel(futures)
        raise
    header, scen = parts[0][0], parts[0][2]
    for h, _, s in parts[1:]:
        if h != header or s != scen:
            raise RuntimeError("sweep: the shards disagree on the header or the scenario "
                               "(different awquad versions on the workers?)")
    # Rows are sorted by (sample, case) within a shard and sample s is in shard s % n: a stable
    # sort on the sample index keeps each sample's case order.
    rows = sorted((r for _, rs, _ in parts for r in rs), key=lambda r: int(r.split(",", 1)[0]))
    return SweepResult(st, header, rows, scen)


# ---- Courses ------------------------------------------------------------------------------------

def _frame(csv_text):
    """A CSV text as a pandas DataFrame, or, without pandas, a numpy structured array (one
    field per column; empty cells are NaN in float columns)."""
    import io
    try:
        import pandas as pd
    except ImportError:
        import numpy as np
        return np.genfromtxt(io.StringIO(csv_text), delimiter=",", names=True, dtype=None,
                             encoding="utf-8", deletechars="", replace_space="_")
    return pd.read_csv(io.StringIO(csv_text))


class CourseResult(SweepResult):
    """A finished course: as a SweepResult (`csv` == the CLI's results.csv byte for byte,
    `header`, `rows`), plus `table_md`, `table_csv`, `summary_json` (== the CLI's table.md,
    table.csv, summary.json) and `summary` (that JSON as a dict); `results` and `table` are
    results.csv and table.csv as pandas DataFrames (numpy structured arrays without pandas).
    `write(dir)` writes every file `awquad course --no-plots` writes."""

    def __init__(self, study, header, rows, scenario_toml):
        super().__init__(study, header, rows, scenario_toml)
        self.table_md, self.table_csv, self.summary_json = _core._course_tables(study, self.csv)
        self.summary = json.loads(self.summary_json)
        self.results = _frame(self.csv)
        self.table = _frame(self.table_csv)

    def _files(self):
        """results.csv, scenario.toml, table.md, table.csv, summary.json and sweep.toml (last):
        write(dir), as SweepResult.write, writes each atomically."""
        return [("results.csv", self.csv), ("scenario.toml", self.scenario_toml),
                ("table.md", self.table_md), ("table.csv", self.table_csv),
                ("summary.json", self.summary_json),
                ("sweep.toml", _core._sweep_toml(self.study, self.rows))]

    def __repr__(self):
        return self.table_md


def _seed_range(seeds):
    if seeds is None:
        return None
    if isinstance(seeds, str):
        return seeds
    if isinstance(seeds, range) and seeds.step == 1 and len(seeds) > 0:
        return f"{seeds.start}:{seeds.stop - 1}"
    if (isinstance(seeds, (tuple, list)) and len(seeds) == 2
            and all(isinstance(x, int) and not isinstance(x, bool) for x in seeds)):
        return f"{seeds[0]}:{seeds[1]}"
    raise InputError(f"seeds = {seeds!r}: expected \"A:B\", (A, B) or range(A, B + 1)")


def course_study(scenario=None, count: int = 200, seed: int = 1, seeds=None, cases=None,
                 family: str = "forest", density=None, gap=None, trials=None,
                 primary: str = "success", sets=None, stall: bool = True, ground: bool = True,
                 keep_obstacles: bool = False) -> Study:
    """The sweep `awquad course` runs for these options (an awquad.Study): the same C++
    definition (study::course_definition), for awquad.sweep or a cluster of your own."""
    if scenario is not None and not isinstance(scenario, (str, os.PathLike)):
        raise TypeError("scenario: expected a scenario file path or None (the paper's)")
    scen = "" if scenario is None else os.fspath(scenario)
    case_list = [] if cases is None else [str(c) for c in cases]
    set_list = [] if sets is None else list(sets)
    if isinstance(sets, dict):
        set_list = [f"{k}={_value_text(k, v)}" for k, v in sets.items()]
    return _core._course_definition(scen, count, seed, _seed_range(seeds), family, density, gap,
                                    trials, primary, case_list, set_list, stall, ground,
                                    keep_obstacles)


def course(scenario=None, count: int = 200, seed: int = 1, seeds=None, cases=None,
           family: str = "forest", density=None, gap=None, trials=None, primary: str = "success",
           sets=None, stall: bool = True, ground: bool = True, keep_obstacles: bool = False,
           jobs: int = 0, client=None, shards=None, out=None) -> CourseResult:
    """Runs the obstacle-course benchmark, as `awquad course` (docs/course.md), and returns
    its per-run results and tables (CourseResult).

    scenario: a scenario file path (None: the paper's); count, seed, seeds ("A:B", (A, B) or a
    range), cases (names or 1-based indices), family, density, gap, trials ([course.vary]),
    primary, sets (a list of "KEY=VALUE" or a dict), stall, ground, keep_obstacles: the CLI's
    options of the same names. jobs, client, shards: as awquad.sweep (client: a
    dask.distributed.Client, the layouts sharded over its workers and merged as `awquad merge`
    does). out: a directory to write the files into (as `awquad course --no-plots --out`).
    """
    st = course_study(scenario, count, seed, seeds, cases, family, density, gap, trials, primary,
                      sets, stall, ground, keep_obstacles)
    res = sweep(st, client=client, shards=shards, jobs=jobs)
    result = CourseResult(res.study, res.header, res.rows, res.scenario_toml)
    if out is not None:
        result.write(out)
    return result


__all__ += ["CourseResult", "course", "course_study"]


# ---- Many vehicles at once ----------------------------------------------------------------------

from .env import Batch, Env, VectorEnv  # noqa: E402  (env.py uses _scenario_of above)
