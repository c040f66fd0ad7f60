"""Files of any kind given where a file is read: a device that never ends (/dev/zero,
/dev/urandom), a FIFO fed forever and a /proc file (whose size the file system reports as 0)
are refused with an error naming the keyword and the file, after reading at most the 1 MiB a
configuration or mission file may hold, never by growing until memory runs out."""

import math
import os
import subprocess

import pytest

import braver

LIMIT = "more than the 1048576 bytes"


@pytest.fixture
def fed_fifo(tmp_path):
    """A FIFO with a writer that writes until the reader closes its end. The writer is another
    process: a thread of this one would wait for the interpreter lock that the reading call
    holds."""
    path = tmp_path / "fifo"
    os.mkfifo(path)
    writer = subprocess.Popen(["sh", "-c", 'exec yes "x = 1" > "$0"', str(path)])
    yield str(path)
    try:
        # SIGPIPE ends it once the reader has closed the FIFO.
        writer.wait(timeout=5)
    except subprocess.TimeoutExpired:
        writer.kill()
        writer.wait()
        pytest.fail("the reader stopped reading but kept the FIFO open")


@pytest.fixture(scope="module")
def log_path(tmp_path_factory):
    path = tmp_path_factory.mktemp("log") / "flight.mcap"
    braver.simulate(duration_s=0.5, log_path=str(path))
    return str(path)


ENTRY_POINTS = {
    "Aircraft": ("airframe", lambda f, log: braver.Aircraft(f)),
    "simulate(airframe=)": ("airframe", lambda f, log: braver.simulate(duration_s=0.5, airframe=f)),
    "simulate(mission=)": ("mission", lambda f, log: braver.simulate(duration_s=0.5, mission=f)),
    "simulate(scenario=)": ("scenario", lambda f, log: braver.simulate(f)),
    "Simulator(scenario=)": ("scenario", lambda f, log: braver.Simulator(scenario=f)),
    "monte_carlo(airframe=)": ("airframe", lambda f, log: braver.monte_carlo(n=1, airframe=f)),
    "replay(airframe=)": ("airframe", lambda f, log: braver.replay(log, airframe=f)),
}


@pytest.mark.parametrize("entry", sorted(ENTRY_POINTS))
@pytest.mark.parametrize("device", ["/dev/zero", "/dev/urandom"])
def test_an_endless_device_is_refused_naming_the_keyword(entry, device, log_path):
    keyword, call = ENTRY_POINTS[entry]
    with pytest.raises((ValueError, OSError)) as e:
        call(device, log_path)
    message = str(e.value)
    assert message.startswith(f"{keyword}: "), message
    assert device in message and LIMIT in message, message


@pytest.mark.parametrize("entry", ["Aircraft", "simulate(mission=)", "Simulator(scenario=)"])
def test_a_fifo_fed_forever_is_refused_at_the_limit(entry, fed_fifo, log_path):
    keyword, call = ENTRY_POINTS[entry]
    with pytest.raises((ValueError, OSError)) as e:
        call(fed_fifo, log_path)
    message = str(e.value)
    assert message.startswith(f"{keyword}: ") and LIMIT in message, message


@pytest.mark.parametrize(
    "entry, where",
    [
        # /proc reports a size of 0: the bytes are read (far below the limit) and parsed.
        ("Aircraft", "/proc/self/maps:1:"),
        ("simulate(mission=)", "/proc/self/maps:1: header"),
        ("Simulator(scenario=)", "/proc/self/maps:1:"),
    ],
)
def test_a_proc_file_is_read_and_refused_as_what_it_is(entry, where, log_path):
    keyword, call = ENTRY_POINTS[entry]
    with pytest.raises(ValueError) as e:
        call("/proc/self/maps", log_path)
    message = str(e.value)
    assert message.startswith(f"{keyword}: ") and where in message, message


def test_the_polynomial_degree_is_bounded_in_the_core_naming_the_argument():
    # The bound lives in braver-control, so `margins` gets it with `braver analyze --den`:
    # 1000 coefficients took a minute, 20 000 ran out of memory.
    for n in (66, 1000, 20_000):
        with pytest.raises(ValueError) as e:
            braver.control.margins([1.0], [1.0] * n)
        message = str(e.value)
        assert "den" in message and f"{n} coefficients" in message and "64" in message, message
    # Degree 64 itself is analysed: (s + 1)^64 has its 64 roots at -1.
    stable = [float(math.comb(64, k)) for k in range(65)]
    assert braver.control.margins([1.0], stable)["phase_crossovers"] is not None
