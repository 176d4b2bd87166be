"""The examples of examples/python/ run (small, fast variants) and write what they say."""
import os
import subprocess
import sys

import pytest

EXAMPLES = {
    "table1.py": (["--duration", "3"], ["fig2_top.png", "table.md"]),
    "sweep.py": (["--step", "1.5", "--duration", "3"], ["results.csv", "distance_vs_gust.png"]),
    "sweep.py --dask": (["--step", "1.5", "--duration", "3", "--dask", "2"], ["results.csv"]),
    "custom_controller.py": (["--duration", "3"], ["trajectories.png"]),
}


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_example_runs(name, source_dir, tmp_path):
    pytest.importorskip("matplotlib")
    pytest.importorskip("pandas")
    script = name.split()[0]
    args, files = EXAMPLES[name]
    if "--dask" in args:
        pytest.importorskip("distributed")
    env = dict(os.environ, MPLBACKEND="Agg")
    p = subprocess.run([sys.executable, str(source_dir / "examples" / "python" / script), "--out",
                        str(tmp_path / "out"), *args], capture_output=True, text=True, timeout=300,
                       env=env, start_new_session=True)
    assert p.returncode == 0, p.stdout + p.stderr
    for f in files:
        assert (tmp_path / "out" / f).stat().st_size > 0, f
