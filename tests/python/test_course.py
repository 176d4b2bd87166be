"""awquad.course(): locally and on a Dask LocalCluster, equal to the CLI's `awquad course`
files (results.csv, table.md, table.csv, summary.json) byte for byte, with [course.vary]
trials (the same C++ course code: study::course_definition and summarize_course)."""
import pytest

import awquad
from conftest import run_cli

MASS = 'course.vary.mass={dist="uniform", low=0.9, high=1.1, relative=true}'
SETS = ["simulation.duration=3", MASS]
ARGS = dict(count=3, seed=5, cases=["1", "3"], trials=2, sets=SETS)
FILES = ("results.csv", "table.md", "table.csv", "summary.json", "scenario.toml", "sweep.toml")


@pytest.fixture(scope="module")
def cli_course(awquad_bin, tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "course"
    args = ["course", "--count", "3", "--seed", "5", "--cases", "1,3", "--trials", "2"]
    for s in SETS:
        args += ["--set", s]
    proc = run_cli(awquad_bin, *args, "-j", "2", "--no-plots", "-q", "--out", out)
    assert proc.returncode == 0, proc.stderr
    return out


def test_local_course_equals_cli(cli_course, tmp_path):
    res = awquad.course(**ARGS, jobs=2, out=tmp_path / "py")
    assert res.csv == (cli_course / "results.csv").read_text()
    assert res.table_md == (cli_course / "table.md").read_text()
    assert res.table_csv == (cli_course / "table.csv").read_text()
    assert res.summary_json == (cli_course / "summary.json").read_text()
    for f in FILES:
        assert (tmp_path / "py" / f).read_bytes() == (cli_course / f).read_bytes(), f
    assert len(res) == 3 * 2 * 2  # layouts x trials x cases
    assert res.summary["layouts"] == 6  # (layout, trial) pairs
    cols = list(res.results.columns) if hasattr(res.results, "columns") else list(res.results.dtype.names)
    assert cols[:4] == ["sample", "course.layout", "course.trial", "case"]
    assert cols[-1] == "vary.mass"
    # Both cases of a (layout, trial) fly the same vehicle; the trials of a layout differ.
    df = res.results
    if hasattr(df, "groupby"):
        assert (df.groupby(["course.layout", "course.trial"])["vary.mass"].nunique() == 1).all()
        assert df["vary.mass"].nunique() == 6
        assert list(res.table["case"]) == ["case1_no_saturation", "case3_saturation_awc"]


def test_course_study_is_the_cli_definition(cli_course):
    st = awquad.course_study(**ARGS)
    assert st.params == ["course.layout=0:1:2", "course.trial=0:1:1"]
    assert "course.vary.trials=2" in st.sets
    assert (cli_course / "sweep.toml").read_text().count("course.trial=0:1:1") == 1


def test_course_errors():
    for kwargs, message in [
        (dict(family="forst"), 'family = "forst"'),
        (dict(seeds="3:1"), "--seeds"),
        (dict(seeds=(1,)), "seeds = (1,)"),
        (dict(primary="speed"), 'primary = "speed"'),
        (dict(trials=0), "--trials = 0"),
        (dict(sets=["course.vary.mass={low=-1, high=1}"]), "course.vary.mass.low = -1"),
    ]:
        with pytest.raises(awquad.InputError) as e:
            awquad.course(count=1, **kwargs)
        assert message in str(e.value), (kwargs, str(e.value))


def test_dask_local_cluster_equals_cli(cli_course):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, silence_logs=40) as cluster, \
            distributed.Client(cluster) as client:
        res = awquad.course(**ARGS, client=client)
        assert res.csv == (cli_course / "results.csv").read_text()
        assert res.table_md == (cli_course / "table.md").read_text()
        res3 = awquad.course(**ARGS, client=client, shards=3)
        assert res3.csv == res.csv and res3.summary_json == res.summary_json
