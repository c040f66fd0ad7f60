"""What several test files share: pressing Ctrl-C during a long call."""

import contextlib
import os
import signal
import threading

import pytest


@contextlib.contextmanager
def ctrl_c_stops_it(after_s: float = 0.3):
    """Presses Ctrl-C (SIGINT to this process) `after_s` into the block, which must then raise
    KeyboardInterrupt.

    Python's own SIGINT handler is installed for the block: a process started in the background
    by a non-interactive shell inherits SIGINT ignored, and Python then leaves it ignored, so a
    test run started that way would never see the press (a campaign of 100 000 flights ran on).
    """
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(after_s, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            yield
    finally:
        timer.cancel()
        timer.join()
        signal.signal(signal.SIGINT, previous)
