"""Fixtures of the awquad Python tests: the CLI binary (AWQUAD_BIN) and the source tree."""
import os
import subprocess
from pathlib import Path

import pytest

SOURCE_DIR = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def awquad_bin():
    b = os.environ.get("AWQUAD_BIN")
    if not b or not os.path.exists(b):
        pytest.skip("AWQUAD_BIN (the CLI binary) is not set")
    return b


@pytest.fixture(scope="session")
def source_dir():
    return SOURCE_DIR


def run_cli(awquad_bin, *args, cwd=None, timeout=600):
    """Runs the CLI in its own session under a timeout; returns the CompletedProcess."""
    return subprocess.run([awquad_bin, *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, cwd=cwd, start_new_session=True)


def cli_error(proc):
    """The message of `awquad: error: MESSAGE` (exit status 2)."""
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    prefix = "awquad: error: "
    line = proc.stderr.strip().splitlines()[-1] if proc.stderr.strip() else ""
    lines = [l for l in proc.stderr.splitlines() if l.startswith(prefix)]
    assert lines, proc.stderr
    return lines[0][len(prefix):]
