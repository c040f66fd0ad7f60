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


def without_module(monkeypatch, prefix: str) -> None:
    """Makes every import of a module named ``prefix`` (or below it) fail as if it were not
    installed, for the rest of the test."""
    import builtins

    real_import = builtins.__import__

    def refuse(name, *args, **kwargs):
        if name == prefix or name.startswith(prefix + "."):
            raise ImportError(f"no {prefix} (the test hides it)")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", refuse)
