"""Ctrl-C while a file entry point waits on a FIFO that no one writes to: each call runs in a
subprocess that is sent SIGINT once it is inside the call, and must end with KeyboardInterrupt
within seconds (before, these calls blocked in open(2) and ignored it). A FIFO that is written
to is read as a file."""

import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import pytest

import braver

CALLS = {
    "Aircraft": "braver.Aircraft(path)",
    "read_log": "braver.io.read_log(path)",
    "iter_log": "list(braver.io.iter_log(path))",
    "replay": "braver.replay(path)",
    "simulate(airframe=)": "braver.simulate(duration_s=1.0, airframe=path)",
}


@pytest.mark.parametrize("call", CALLS.values(), ids=CALLS.keys())
def test_ctrl_c_ends_a_call_blocked_on_a_fifo(call, tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    script = textwrap.dedent(f"""
        import signal, sys
        import braver
        signal.signal(signal.SIGINT, signal.default_int_handler)
        path = sys.argv[1]
        print("ready", flush=True)
        try:
            {call}
        except KeyboardInterrupt:
            print("interrupted", flush=True)
            sys.exit(3)
        print("returned", flush=True)
    """)
    child = subprocess.Popen([sys.executable, "-c", script, str(fifo)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == "ready"
        time.sleep(0.5)  # inside the call, waiting for a writer
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=10)
    finally:
        child.kill()
    assert (child.returncode, out.strip()) == (3, "interrupted"), err


def test_a_fifo_that_is_written_to_is_read_as_a_file(tmp_path):
    fifo = tmp_path / "plane.toml"
    os.mkfifo(fifo)

    def write():
        # Opening for writing waits for the reader; the text, then the end of the file.
        with open(fifo, "w") as w:
            w.write(braver.BRAVER_TOML)

    writer = threading.Thread(target=write)
    writer.start()
    try:
        ac = braver.Aircraft(str(fifo))
    finally:
        writer.join(timeout=10)
    assert ac.airframe() == braver.Aircraft().airframe()
