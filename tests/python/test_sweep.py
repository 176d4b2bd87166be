"""awquad.sweep(): locally and on a Dask LocalCluster, equal to the CLI's results.csv bytes."""
import os
import stat

import pytest

import awquad
from conftest import run_cli

PARAM = "wind.magnitude=0:1.5:3"
CASES = ["1", "3"]
SETS = ["simulation.duration=8"]


def small_study(source_dir):
    st = awquad.Study.load(str(source_dir / "studies" / "gust_magnitude.toml"))
    st.params = [PARAM]
    st.cases = CASES
    st.sets = SETS
    return st


@pytest.fixture(scope="module")
def cli_results(awquad_bin, source_dir, tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "sweep"
    proc = run_cli(awquad_bin, "sweep", "--study", source_dir / "studies" / "gust_magnitude.toml",
                   "--param", PARAM, "--cases", ",".join(CASES), "--set", SETS[0], "--no-plots",
                   "-q", "--out", out)
    assert proc.returncode == 0, proc.stderr
    return out


def test_local_sweep_equals_cli(cli_results, source_dir, tmp_path):
    res = awquad.sweep(small_study(source_dir), jobs=2)
    assert res.csv == (cli_results / "results.csv").read_text()
    assert len(res) == 3 * 2
    res.write(tmp_path / "py")
    for f in ("results.csv", "scenario.toml", "sweep.toml"):
        assert (tmp_path / "py" / f).read_bytes() == (cli_results / f).read_bytes(), f


def test_dict_study_and_errors(source_dir):
    with pytest.raises(awquad.InputError):
        awquad.sweep({"params": ["wind.magnitud=0:1:2"]})
    with pytest.raises(awquad.InputError):
        awquad.sweep({"paramz": []})
    # Field types are checked here, naming the key and what was expected.
    for study, message in [
        ({"params": [1, None]}, 'key "params": expected a list of strings, element 0 has type int'),
        ({"params": "wind.magnitude=0:1:2"}, 'key "params": expected a list of strings, found type str'),
        ({"cases": ["1", None]}, 'key "cases": expected a list of strings, element 1 has type NoneType'),
        ({"name": 3}, 'key "name": expected a string, found 3'),
        ({"random": -1}, 'key "random": expected a whole number from 0 to 2**64 - 1, found -1'),
        ({"seed": 1.5}, 'key "seed": expected a whole number from 0 to 2**64 - 1, found type float'),
        ({"seed": True}, 'key "seed": expected a whole number'),
        ({1: "x"}, 'unknown key "1"'),
    ]:
        with pytest.raises(awquad.InputError) as e:
            awquad.sweep(study)
        assert message in str(e.value)


def test_dask_local_cluster_equals_cli(cli_results, source_dir):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, silence_logs=40) as cluster, \
            distributed.Client(cluster) as client:
        res = awquad.sweep(small_study(source_dir), client=client)
        assert res.csv == (cli_results / "results.csv").read_text()
        res3 = awquad.sweep(small_study(source_dir), client=client, shards=3)
        assert res3.csv == res.csv


def tiny_result(source_dir):
    st = small_study(source_dir)
    st.params = ["wind.magnitude={0.0, 1.0}"]
    st.cases = ["1"]
    st.sets = ["simulation.duration=0.3"]
    return awquad.sweep(st, jobs=1)


def test_write_replaces_a_planted_link_never_its_target(source_dir, tmp_path):
    """A results.csv symlink planted in the directory was written through (its target
    overwritten); the link is replaced now, and no temporary file is left."""
    res = tiny_result(source_dir)
    out = tmp_path / "out"
    out.mkdir()
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    (out / "results.csv").symlink_to(victim)
    (out / "sweep.toml").symlink_to(victim)
    res.write(out)
    assert victim.read_text() == "precious"
    assert not (out / "results.csv").is_symlink()
    assert (out / "results.csv").read_text() == res.csv
    assert not (out / "sweep.toml").is_symlink()
    assert sorted(p.name for p in out.iterdir()) == ["results.csv", "scenario.toml", "sweep.toml"]


def test_write_failures_raise_output_error_and_leave_no_temporary_file(source_dir, tmp_path):
    """A directory (or FIFO, device) in the way raised a built-in OSError; now awquad.OutputError
    naming the file, and the special file is left as it was."""
    res = tiny_result(source_dir)
    out = tmp_path / "out"
    (out / "results.csv").mkdir(parents=True)
    with pytest.raises(awquad.OutputError, match="results.csv: is a directory"):
        res.write(out)
    assert sorted(p.name for p in out.iterdir()) == ["results.csv"]
    fifo_dir = tmp_path / "fifo"
    fifo_dir.mkdir()
    os.mkfifo(fifo_dir / "scenario.toml")
    with pytest.raises(awquad.OutputError, match="scenario.toml: is a FIFO"):
        res.write(fifo_dir)
    assert stat.S_ISFIFO(os.lstat(fifo_dir / "scenario.toml").st_mode)
    assert not any(".tmp" in p.name for p in fifo_dir.iterdir())
    not_a_dir = tmp_path / "file"
    not_a_dir.write_text("x")
    with pytest.raises(awquad.OutputError):
        res.write(not_a_dir)
