"""Ctrl-C interrupts a long run or sweep from Python: KeyboardInterrupt, promptly."""
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

CHILD = {
    "run": """
        import awquad
        sc = awquad.Scenario.paper().set("simulation.duration", 20000.0)
        print("started", flush=True)
        try:
            awquad.run(sc, case=3, trace=False)
            print("finished")
        except KeyboardInterrupt:
            print("interrupted", flush=True)
    """,
    "sweep": """
        import awquad
        st = awquad.Study()
        st.name = "long"
        st.sets = ["simulation.duration=20000"]
        st.params = ["wind.magnitude={1,2}"]
        print("started", flush=True)
        try:
            awquad.sweep(st, jobs=2)
            print("finished")
        except KeyboardInterrupt:
            print("interrupted", flush=True)
    """,
}


@pytest.mark.parametrize("what", sorted(CHILD))
def test_sigint_raises_keyboard_interrupt(what):
    p = subprocess.Popen([sys.executable, "-c", textwrap.dedent(CHILD[what])], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, start_new_session=True, env=os.environ)
    try:
        assert p.stdout.readline().strip() == "started"
        time.sleep(1.0)  # inside the C++ run
        t0 = time.monotonic()
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=60)
        assert time.monotonic() - t0 < 30
        assert out.strip() == "interrupted", (out, err)
        assert p.returncode == 0, err
    finally:
        try:
            os.killpg(p.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
