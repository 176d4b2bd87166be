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


# --- The ```python blocks of README.md and docs/*.md, each run as a script ---------------------
#
# Each block is written to its own file in a scratch folder and run with this interpreter in
# its own process session under a timeout; a nonzero exit status or a timeout fails. The
# scratch folder holds `scenarios/` and `studies/` (links to the source tree's) and the
# outputs of `awquad paper` in `out/paper/` (what the loading examples read), so the paths
# the docs use work as written. A block preceded by `<!-- not-a-script: why -->` is a
# fragment that cannot run here (a remote scheduler, Slurm); blocks that import a module
# this Python lacks are skipped.
import ast
import importlib.util
import re
import signal

from pathlib import Path

SOURCE = Path(__file__).resolve().parents[2]
DOC_FILES = ["README.md"] + sorted(f"docs/{p.name}" for p in (SOURCE / "docs").glob("*.md"))
NOT_A_SCRIPT = re.compile(r"^<!--\s*not-a-script\b.*-->\s*$")
SCRIPT_TIMEOUT_S = 180


def python_blocks(text):
    """(first line number, code, marked not-a-script) of every ```python block of a Markdown text."""
    lines = text.splitlines()
    out, i = [], 0
    while i < len(lines):
        if lines[i].strip() == "```python":
            j = i - 1
            while j >= 0 and not lines[j].strip():
                j -= 1
            marked = j >= 0 and bool(NOT_A_SCRIPT.match(lines[j].strip()))
            k = i + 1
            while k < len(lines) and lines[k].strip() != "```":
                k += 1
            out.append((i + 1, "\n".join(lines[i + 1:k]) + "\n", marked))
            i = k
        i += 1
    return out


def doc_blocks():
    params = []
    for name in DOC_FILES:
        for line, code, marked in python_blocks((SOURCE / name).read_text()):
            params.append(pytest.param(name, line, code, marked, id=f"{name}:{line}"))
    return params


def missing_modules(code):
    """Top-level modules the code imports that this Python cannot find."""
    names = set()
    for node in ast.walk(ast.parse(code)):
        if isinstance(node, ast.Import):
            names.update(a.name.split(".")[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module.split(".")[0])
    return sorted(n for n in names if importlib.util.find_spec(n) is None)


def run_script(path, cwd, timeout):
    """Runs `python path` in its own session; kills the whole session at the end (a timeout or
    leftover worker processes). Returns (status or None on timeout, output)."""
    env = dict(os.environ, MPLBACKEND="Agg")
    p = subprocess.Popen([sys.executable, str(path)], cwd=cwd, env=env, stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True, start_new_session=True)
    try:
        out, _ = p.communicate(timeout=timeout)
        status = p.returncode
    except subprocess.TimeoutExpired:
        status = None
        os.killpg(p.pid, signal.SIGKILL)
        out, _ = p.communicate()
    try:
        os.killpg(p.pid, signal.SIGKILL)  # whatever the script left running
    except ProcessLookupError:
        pass
    return status, out


@pytest.fixture(scope="module")
def docs_workdir(tmp_path_factory, awquad_bin, source_dir):
    d = tmp_path_factory.mktemp("docs")
    for sub in ("scenarios", "studies"):
        (d / sub).symlink_to(source_dir / sub)
    p = subprocess.run([awquad_bin, "paper", "--out", "out/paper", "--format", "both",
                        "--trace-format", "both", "--no-figures", "-q"], cwd=d, capture_output=True,
                       text=True, timeout=600, start_new_session=True)
    assert p.returncode == 0, p.stderr
    return d


def test_doc_blocks_found():
    blocks = doc_blocks()
    assert len(blocks) >= 10
    marked = [b for b in blocks if b.values[3]]
    assert len(marked) <= 3, [b.id for b in marked]  # the fragments stay few


@pytest.mark.parametrize("doc,line,code,marked", doc_blocks())
def test_doc_python_block_runs_as_script(doc, line, code, marked, docs_workdir, tmp_path):
    if marked:
        pytest.skip("marked <!-- not-a-script -->")
    if missing := missing_modules(code):
        pytest.skip(f"needs {', '.join(missing)}")
    script = tmp_path / "example.py"
    script.write_text(code)
    status, out = run_script(script, docs_workdir, SCRIPT_TIMEOUT_S)
    assert status is not None, f"{doc}:{line}: still running after {SCRIPT_TIMEOUT_S} s\n{out[-3000:]}"
    assert status == 0, f"{doc}:{line}: exit status {status}\n{out[-3000:]}"

