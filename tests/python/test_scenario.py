"""Scenarios from Python: built-in, file, text, --set overrides, TOML round trip, errors."""
import pickle

import pytest

import awquad
from conftest import cli_error, run_cli


def test_import_and_version(awquad_bin):
    out = run_cli(awquad_bin, "--version").stdout.strip()
    assert out == "awquad " + awquad.__version__


def test_paper_is_the_cli_resolved_scenario(awquad_bin):
    sc = awquad.Scenario.paper()
    assert sc.name == "paper"
    assert sc.cases == ["case1_no_saturation", "case2_saturation_no_awc", "case3_saturation_awc"]
    assert sc.to_toml() == run_cli(awquad_bin, "scenario", "--resolved").stdout


def test_round_trip(source_dir):
    sc = awquad.Scenario.load(source_dir / "scenarios" / "paper.toml")
    again = awquad.Scenario.from_toml(sc.to_toml())
    assert again.to_toml() == sc.to_toml()
    assert pickle.loads(pickle.dumps(sc)).to_toml() == sc.to_toml()


def test_set_writes_values():
    sc = awquad.Scenario.paper()
    sc.set("wind.magnitude", 3.0).set("gains.K_a[1]", 2.5).set("controller.derivatives", "command_filter")
    assert sc.get("wind.magnitude") == 3.0
    assert sc.get("gains.K_a")[1] == 2.5
    assert sc.get("controller.derivatives") == "command_filter"
    sc.set("obstacles[0].radius", 0.25)
    assert sc.get("obstacles[0].radius") == 0.25
    assert sc.overrides[0] == "wind.magnitude=3.0"


@pytest.mark.parametrize("key,value,cli", [
    ("wind.magnitud", 1.0, "wind.magnitud=1.0"),        # unknown key (did you mean)
    ("vehicle.mass", -1.0, "vehicle.mass=-1.0"),        # out of range
    ("gains.K_a[7]", 1.0, "gains.K_a[7]=1.0"),          # index out of range
    ("simulation.duration", "long", 'simulation.duration="long"'),  # wrong type
    ("wind..magnitude", 1.0, "wind..magnitude=1.0"),    # malformed key
])
def test_set_errors_are_the_cli_messages(awquad_bin, tmp_path, key, value, cli):
    sc = awquad.Scenario.paper()
    before = sc.to_toml()
    with pytest.raises(awquad.InputError) as e:
        sc.set(key, value)
    assert sc.to_toml() == before  # unchanged
    proc = run_cli(awquad_bin, "paper", "--no-figures", "-q", "--out", tmp_path / "o", "--set", cli)
    assert str(e.value) == cli_error(proc)
    assert isinstance(e.value, ValueError)


def test_set_refuses_deep_and_self_containing_values():
    sc = awquad.Scenario.paper()
    before = sc.to_toml()
    deep = 1.0
    for _ in range(100000):
        deep = [deep]
    looped = [1.0]
    looped.append(looped)
    table = {}
    table["a"] = table
    for value in (deep, looped, table):
        with pytest.raises(awquad.InputError, match=r"gains\.K_a=\.\.\.: a value nested more than 256 levels"):
            sc.set("gains.K_a", value)
    assert sc.to_toml() == before


def test_file_errors_name_line_and_column(awquad_bin, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[vehicle]\nmass = -2.0\n")
    with pytest.raises(awquad.InputError) as e:
        awquad.Scenario.load(bad)
    assert str(bad) + ":2:" in str(e.value)
    proc = run_cli(awquad_bin, "run", bad, "--no-figures", "-q", "--out", tmp_path / "o")
    assert str(e.value) == cli_error(proc)
    with pytest.raises(awquad.InputError) as e2:
        awquad.Scenario.from_toml("[vehicle]\nmass = -2.0\n", source="mine.toml")
    assert str(e2.value) == str(e.value).replace(str(bad), "mine.toml")
    with pytest.raises(awquad.InputError):
        awquad.Scenario.load(tmp_path / "missing.toml")
