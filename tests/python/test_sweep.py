"""awquad.sweep(): locally and on a Dask LocalCluster, equal to the CLI's results.csv bytes."""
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


def test_dask_local_cluster_equals_cli(cli_results, source_dir):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, silence_logs=40) as cluster, \
            distributed.Client(cluster) as client:
        res = awquad.sweep(small_study(source_dir), client=client)
        assert res.csv == (cli_results / "results.csv").read_text()
        res3 = awquad.sweep(small_study(source_dir), client=client, shards=3)
        assert res3.csv == res.csv
