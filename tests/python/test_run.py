"""Runs from Python equal the CLI's outputs bit for bit; traces are views of one buffer."""
import csv
import threading

import numpy as np
import pytest

import awquad
from conftest import cli_error, run_cli


def read_trace_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    cols = np.array([[float(x) for x in r] for r in body]).T  # strtod == the CSV's shortest form
    return header, cols


def assert_trace_equal(result, trace_csv):
    header, cols = read_trace_csv(trace_csv)
    assert header == awquad.trace_columns()
    assert set(result.trace) == set(header)
    for i, name in enumerate(header):
        a = result.trace[name]
        assert a.dtype == np.float64 and a.shape == cols[i].shape, name
        # bit for bit: the same doubles (NaN where NaN), signs of zero aside as CSV prints them
        assert np.array_equal(a, cols[i], equal_nan=True), name


def test_run_case3_equals_cli(awquad_bin, source_dir, tmp_path):
    scen = source_dir / "scenarios" / "paper.toml"
    out = tmp_path / "cli"
    proc = run_cli(awquad_bin, "run", scen, "--case", "3", "--no-figures", "-q", "--out", out)
    assert proc.returncode == 0, proc.stderr
    r = awquad.run(awquad.Scenario.load(scen), case=3)
    assert r.summary_json == (out / "summary.json").read_text()
    assert r.case == "case3_saturation_awc"
    assert r.outcome == "arrived"
    assert_trace_equal(r, out / "case3_saturation_awc" / "trace.csv")
    assert r.units["T_cmd"] == "N" and r.units["t"] == "s"


def test_paper_equals_cli(awquad_bin, tmp_path):
    out = tmp_path / "paper"
    proc = run_cli(awquad_bin, "paper", "--no-figures", "-q", "--out", out)
    assert proc.returncode == 0, proc.stderr
    p = awquad.paper()
    assert p.summary_json == (out / "summary.json").read_text()
    assert p.table == (out / "table.md").read_text()
    assert p.table_csv == (out / "table.csv").read_text()
    for name, r in p.runs.items():
        assert_trace_equal(r, out / name / "trace.csv")
    assert p[1].case == "case1_no_saturation"


def test_overridden_run_equals_cli_set(awquad_bin, tmp_path):
    out = tmp_path / "cli"
    proc = run_cli(awquad_bin, "paper", "--no-figures", "-q", "--out", out,
                   "--set", "wind.magnitude=3.0", "--set", "simulation.duration=5")
    assert proc.returncode == 0, proc.stderr
    sc = awquad.Scenario.paper().set("wind.magnitude", 3.0).set("simulation.duration", 5)
    p = awquad.run_cases(sc)
    assert p.summary_json == (out / "summary.json").read_text()


def test_trace_is_one_buffer_without_python_objects():
    sc = awquad.Scenario.paper().set("simulation.duration", 2.0)
    r = awquad.run(sc, case=1)
    n = len(r.trace["t"])
    assert n == 2001
    base = r.array
    assert base.shape == (n, len(awquad.trace_columns()))
    assert all(np.shares_memory(a, base) for a in r.trace.values())  # views of one 2-D array
    assert not base.flags.owndata  # the C++ trace itself (owned by a capsule), not a copy
    assert base.nbytes == len(awquad.trace_columns()) * n * 8  # its doubles, nothing else


def test_to_pandas():
    pd = pytest.importorskip("pandas")
    r = awquad.run(awquad.Scenario.paper().set("simulation.duration", 1.0), case=2)
    df = r.to_pandas()
    assert list(df.columns) == awquad.trace_columns()
    assert np.array_equal(df["T_cmd"].to_numpy(), r.trace["T_cmd"])
    # the units travel with the frame, one per column, as awquad.units() gives them
    assert df.attrs["units"] == awquad.units()
    assert df.attrs["units"]["T_cmd"] == "N" and df.attrs["units"]["t"] == "s"


def test_no_trace_and_case_names():
    sc = awquad.Scenario.paper().set("simulation.duration", 1.0)
    r = awquad.run(sc, case="case2_saturation_no_awc", trace=False)
    assert r.trace == {} and r.metrics["name"] == "case2_saturation_no_awc"
    with pytest.raises(awquad.InputError, match="expected one of"):
        awquad.run(sc, case=7)


def test_threads_run_in_parallel_with_the_same_numbers():
    sc = awquad.Scenario.paper().set("simulation.duration", 3.0)
    ref = awquad.run(sc, case=3).metrics
    got = [None] * 4

    def work(i):
        got[i] = awquad.run(sc, case=3).metrics

    ts = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    assert all(g == ref for g in got)


def test_memory_check_is_the_clis(awquad_bin, tmp_path):
    sets = {"simulation.duration": 1e5, "simulation.dt": 1e-5, "simulation.control_rate_hz": 1e5}
    sc = awquad.Scenario.paper().update(sets)
    with pytest.raises(awquad.InputError) as e:
        awquad.run(sc, case=1)
    assert "simulation.duration" in str(e.value)
    args = [a for k, v in sets.items() for a in ("--set", f"{k}={v!r}")]
    proc = run_cli(awquad_bin, "run", source_dir_paper(), "--case", "1", "--jobs", "1",
                   "-q", "--out", tmp_path / "o", *args)  # figures: the trace is held
    assert str(e.value) == cli_error(proc)
    awquad.run(sc.copy().set("simulation.duration", 0.01), case=1)  # fits


def source_dir_paper():
    from conftest import SOURCE_DIR
    return SOURCE_DIR / "scenarios" / "paper.toml"


def test_a_case_given_twice_is_the_clis_message(awquad_bin, tmp_path):
    """One message (run::case_given_twice) from Python's run_cases and sweep and the CLI."""
    sc = awquad.Scenario.paper().set("simulation.duration", 0.01)
    expected = '--cases: case "case1_no_saturation" is given twice'
    with pytest.raises(awquad.InputError) as e:
        awquad.run_cases(sc, cases=[1, "case1_no_saturation"])
    assert str(e.value) == expected
    with pytest.raises(awquad.InputError) as s:
        awquad.sweep({"cases": ["1", "1"], "params": ["wind.magnitude={0}"],
                      "sets": ["simulation.duration=0.01"]})
    assert str(s.value) == expected
    for cmd in ("run", "compare"):
        proc = run_cli(awquad_bin, cmd, source_dir_paper(), "--cases", "1,case1_no_saturation",
                       "--no-trace", "--no-figures", "-q", "--out", tmp_path / cmd)
        assert cli_error(proc) == expected
    proc = run_cli(awquad_bin, "sweep", "--cases", "1,1", "--param", "wind.magnitude={0}",
                   "-q", "--no-plots", "--out", tmp_path / "sweep")
    assert cli_error(proc) == expected
    assert len(awquad.run_cases(sc, cases=[])) == 0  # an empty list: no case (None: all)
