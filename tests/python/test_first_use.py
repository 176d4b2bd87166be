"""What a new user meets in the first hour: messages that name what was typed, a table that
describes the controller that flew, --video without figures, and the docs' claims about
these. Every CLI child runs in its own process session under a timeout; whatever it leaves
in its process session is killed."""
import json
import os
import re
import resource
import shutil
import signal
import subprocess
import time
from pathlib import Path

import pytest

import awquad

SOURCE = Path(__file__).resolve().parents[2]


def cli(awquad_bin, *args, cwd=None, timeout=300, env=None):
    p = subprocess.Popen([awquad_bin, *map(str, args)], cwd=cwd, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, start_new_session=True,
                         env=dict(os.environ, **(env or {})))
    try:
        out, err = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        out, err = p.communicate()
        pytest.fail(f"awquad {' '.join(map(str, args))}: still running after {timeout} s")
    finally:
        try:
            os.killpg(p.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    return p.returncode, out, err


def error_of(rc, err):
    assert rc == 2, (rc, err)
    lines = [l for l in err.splitlines() if l.startswith("awquad: error: ")]
    assert lines, err
    return lines[0][len("awquad: error: "):]


# ---- The table, table.csv and summary.json describe the controller that flew --------------------

def table_rows(md):
    """The rows of table.md's table as dicts by header."""
    lines = [l for l in md.splitlines() if l.startswith("|")]
    header = [c.strip() for c in lines[0].strip("|").split("|")]
    return [dict(zip(header, [c.strip() for c in l.strip("|").split("|")])) for l in lines[2:]]


def paper_outputs(awquad_bin, tmp_path, *sets):
    out = tmp_path / "out"
    args = ["paper", "--out", out, "--no-figures", "-q", "--set", "simulation.duration=4"]
    for s in sets:
        args += ["--set", s]
    rc, _, err = cli(awquad_bin, *args)
    assert rc == 0, err
    return ((out / "table.md").read_text(), (out / "table.csv").read_text(),
            json.loads((out / "summary.json").read_text()))


def test_paper_controller_keeps_table_one(awquad_bin, tmp_path):
    md, csv, summary = paper_outputs(awquad_bin, tmp_path)
    assert md.startswith("## Table I: distance travelled"), md
    rows = table_rows(md)
    assert "paper [m]" in rows[0]
    assert [r["AWC"] for r in rows] == ["no", "no", "yes"]
    assert all(r["Remark 1/2 [% time]"] != "-" for r in rows)
    assert summary["settings"]["controller"] == "awc"
    assert [c["awc"] for c in summary["cases"]] == [False, False, True]
    assert summary["cases"][2]["paper_distance_m"] is not None


def test_another_controller_is_not_titled_table_one(awquad_bin, tmp_path):
    """The registered "cascaded" controller on the paper's cases: no "Table I", no paper
    column, the Remark 1/2 figures (the paper controller's) are "-", and AWC is what the
    controller applies (cascaded applies the case's scheme: static AWC in case 3)."""
    md, csv, summary = paper_outputs(awquad_bin, tmp_path, 'controller.kind="cascaded"')
    assert "Table I" not in md and "(paper)" not in md.splitlines()[0], md
    rows = table_rows(md)
    assert "paper [m]" not in rows[0], rows[0]
    assert [r["Remark 1/2 [% time]"] for r in rows] == ["-", "-", "-"]
    assert [r["online cond. failed"] for r in rows] == ["-", "-", "-"]
    assert [r["AWC"] for r in rows] == ["no", "no", "yes"]
    assert summary["settings"]["controller"] == "cascaded"
    assert all(c["paper_distance_m"] is None for c in summary["cases"])
    lines = csv.splitlines()
    cols = lines[0].split(",")
    for line in lines[1:]:
        cells = dict(zip(cols, line.split(",")))
        assert cells["paper_distance_m"] == "" and cells["remark_time_s"] == "", line


def test_a_python_controller_applies_no_awc(tmp_path):
    """A Python controller applies no AWC: case 3's AWC is "no", whatever the case asks."""
    sc = awquad.Scenario.paper().set("simulation.duration", 2.0)

    class Hover(awquad.Controller):
        def __init__(self):
            super().__init__()
            self.T = sc.get("vehicle.mass") * sc.get("vehicle.gravity")

        def step(self, state, vel_c_W):
            return [self.T, 0.0, 0.0, 0.0]

    r = awquad.run(sc, case=3, controller=Hover())
    case = json.loads(r.summary_json)["cases"][0]
    assert case["awc"] is False, case
    assert case["paper_distance_m"] is None


# ---- --video with --no-figures ----------------------------------------------------------------

def test_video_without_figures(awquad_bin, tmp_path):
    if not shutil.which("ffmpeg") or not shutil.which("gnuplot"):
        pytest.skip("needs ffmpeg and gnuplot")
    video = tmp_path / "v.mp4"
    rc, _, err = cli(awquad_bin, "paper", "--set", "simulation.duration=1", "--no-figures",
                     "--video", video, "--out", tmp_path / "out", "-q")
    assert rc == 0, err
    assert "no traces" not in err, err
    assert video.stat().st_size > 1000
    assert not (tmp_path / "out" / "figures").exists()
    assert not (tmp_path / "out" / "report.html").exists()


# ---- Messages name what the user typed -------------------------------------------------------

def test_course_family_names_the_option_and_suggests(awquad_bin, tmp_path):
    msg = error_of(*cli(awquad_bin, "course", "--family", "forrest", "--count", "2", "--out",
                        tmp_path / "c")[::2])
    assert msg.startswith('--family = "forrest"'), msg
    assert 'did you mean "forest"?' in msg, msg
    assert "--set" not in msg, msg


def test_course_count_help_and_check_agree(awquad_bin, tmp_path):
    rc, out, _ = cli(awquad_bin, "course", "--help")
    assert rc == 0
    m = re.search(r"--count UINT:UINT in \[1 - (\d+)\]", out)
    assert m, out
    limit = int(m.group(1))
    msg = error_of(*cli(awquad_bin, "course", "--count", limit + 1, "--out", tmp_path / "c")[::2])
    assert "--count" in msg and str(limit) in msg, msg
    # The help's limit itself passes every count check (course.layout's range included): with
    # a tiny memory budget the sweep then stops at its memory check, before any run.
    msg = error_of(*cli(awquad_bin, "course", "--count", limit, "--out", tmp_path / "c",
                        env={"AWQUAD_MEMORY_BUDGET": "1000000"})[::2])
    assert "memory budget" in msg, msg


@pytest.mark.parametrize("command", ["course", "sweep"])
def test_seed_range_is_stated(awquad_bin, tmp_path, command):
    args = [command, "--seed", str(2**64 - 1), "--out", tmp_path / "o"]
    if command == "sweep":
        args += ["--param", "wind.magnitude=uniform(0,1)", "--random", "2"]
    msg = error_of(*cli(awquad_bin, *args)[::2])
    assert "--seed" in msg and str(2**63 - 1) in msg, msg
    assert "string" not in msg, msg


def test_a_too_large_course_seed_says_so(awquad_bin, tmp_path):
    msg = error_of(*cli(awquad_bin, "paper", "--set", f"course.seed={2**64 - 1}", "--out",
                        tmp_path / "o")[::2])
    assert str(2**63 - 1) in msg and "too large" in msg, msg


def test_study_params_error_names_file_and_line(awquad_bin, tmp_path):
    study = tmp_path / "bad.toml"
    study.write_text('[study]\nname = "bad"\nparams = ["wind.magnitude=0:1:2",\n'
                     '          "wind.magnitud=0:1:2"]\n')
    msg = error_of(*cli(awquad_bin, "sweep", "--study", study, "--out", tmp_path / "o")[::2])
    assert msg.startswith(f"{study}:4:11: study.params: "), msg
    assert 'did you mean "magnitude"?' in msg, msg


def test_truncated_trace_in_report_names_the_file(awquad_bin, tmp_path):
    out = tmp_path / "out"
    rc, _, err = cli(awquad_bin, "paper", "--set", "simulation.duration=1", "--no-figures", "-q",
                     "--out", out)
    assert rc == 0, err
    trace = out / "case3_saturation_awc" / "trace.csv"
    text = trace.read_text()
    trace.write_text(text[: len(text) - len(text.splitlines()[-1]) // 2 - 1])  # half a row
    msg = error_of(*cli(awquad_bin, "report", out)[::2])
    assert msg.startswith(f"{trace}:"), msg
    assert "truncated" in msg, msg


# ---- At the Python boundary ------------------------------------------------------------------

@pytest.mark.parametrize("case", [2**70, -1, 0, True, 3.0])
def test_run_case_out_of_range_is_an_input_error(case):
    with pytest.raises(awquad.InputError):
        awquad.run(awquad.Scenario.paper(), case=case, trace=False)


def test_huge_list_is_refused_before_it_is_converted():
    sc = awquad.Scenario.paper()
    big = [0.5] * 10_000_000
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB
    t0 = time.perf_counter()
    with pytest.raises(awquad.InputError, match=r"gains\.K_a=.*10000000 elements.*at most"):
        sc.set("gains.K_a", big)
    assert time.perf_counter() - t0 < 1.0
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - rss0 < 100 * 1024
    assert sc.overrides == []


def test_scenario_reader_refuses_a_too_long_array():
    sc = awquad.Scenario.paper()
    n = awquad._core.MAX_ARRAY_ELEMENTS + 1
    with pytest.raises(awquad.InputError, match=f"an array of {n} elements"):
        sc._set_toml("gains.K_a", "[" + "0," * (n - 1) + "0]")


def test_set_changes_the_scenario_in_place_and_returns_it():
    sc = awquad.Scenario.paper()
    assert sc.set("wind.magnitude", 3.0) is sc
    assert sc.get("wind.magnitude") == 3.0
    assert "in place" in awquad.Scenario.set.__doc__


# ---- The docs say what the software does -----------------------------------------------------

def test_did_you_mean_in_python_md_is_the_message():
    doc = (SOURCE / "docs" / "python.md").read_text()
    m = re.search(r'>>> (sc\.set\("wind\.magnitud", 1\.0\))\nawquad\.InputError: (.*)', doc)
    assert m, "docs/python.md shows the InputError of a misspelt key"
    with pytest.raises(awquad.InputError) as e:
        awquad.Scenario.paper().set("wind.magnitud", 1.0)
    assert str(e.value) == m.group(2), (str(e.value), m.group(2))


@pytest.fixture(scope="module")
def paper_report(awquad_bin, tmp_path_factory):
    """report.html of `awquad paper` (the command docs/report.md measures)."""
    if not shutil.which("gnuplot"):
        pytest.skip("needs gnuplot")
    out = tmp_path_factory.mktemp("paper") / "p"
    rc, _, err = cli(awquad_bin, "paper", "--out", out, "-q", timeout=600)
    assert rc == 0, err
    return out / "report.html"


def test_report_md_states_the_measured_size(paper_report):
    """docs/report.md gives report.html's size for `awquad paper`; it is within 10 %."""
    doc = (SOURCE / "docs" / "report.md").read_text()
    m = re.search(r"The page is about ([0-9.]+) MB for the paper", doc)
    assert m, "docs/report.md states the size of report.html"
    size_mb = paper_report.stat().st_size / 1e6
    assert abs(size_mb - float(m.group(1))) <= 0.1 * size_mb, (size_mb, m.group(1))


def test_report_does_not_deny_the_sensed_points(paper_report):
    """The playback shows the range sensor's points (a count per frame); its note must not say
    that there are none."""
    html = paper_report.read_text()
    assert "sensed point" in html
    assert "no sensed points" not in html
