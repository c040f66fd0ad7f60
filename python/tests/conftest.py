"""What several test files share: pressing Ctrl-C during a long call."""

import contextlib
import gc
import os
import signal
import threading

import pytest


@contextlib.contextmanager
def ctrl_c_stops_it(after_s: float = 0.3):
    """Presses Ctrl-C (SIGINT to this process) `after_s` into the block, and again every 0.5 s
    until the block raises KeyboardInterrupt, which it must.

    Pressed again because CPython can lose one: a finalizer that runs while the signal is
    pending (garbage of an earlier test, a Dask client's say) takes the KeyboardInterrupt as its
    own and prints "Exception ignored". The garbage is collected first so that this is rare; a
    user whose first Ctrl-C is lost presses it again too.
    """
    gc.collect()
    stop = threading.Event()

    def press():
        if stop.wait(after_s):
            return
        for _ in range(40):
            os.kill(os.getpid(), signal.SIGINT)
            if stop.wait(0.5):
                return

    presser = threading.Thread(target=press, daemon=True)
    presser.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            yield
    finally:
        stop.set()
        presser.join()
