"""The ground link flown from the real MAVProxy, as an operator would: `braver sim --mavlink
udpout:...` with MAVProxy on the other end (its commands written to its console, what it
prints read back), and pymavlink on MAVProxy's `--out` port seeing what Braver sends. MAVProxy
reads Braver as an ArduPlane: it shows the modes by name and sets them by name (`mode LOITER`,
`rtl`, `auto`), uploads, downloads and saves a QGC WPL plan (home first, a DO_CHANGE_SPEED
kept), sets the current item (`wp set`), a parameter (`param set`), and disarms (refused in
flight unless forced) and arms."""

import os
import pathlib
import queue
import subprocess
import sys
import threading
import time

import pytest

os.environ["MAVLINK20"] = "1"
from pymavlink import mavutil  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from test_mavlink import HOME_LAT, HOME_LON, HOME_MSL, braver_binary, free_udp_port  # noqa: E402

import MAVProxy  # noqa: E402,F401  (one of the test extras: pip install ./python[test])

M = mavutil.mavlink

PLAN = f"""QGC WPL 110
0\t1\t0\t16\t0\t0\t0\t0\t{HOME_LAT:.6f}\t{HOME_LON:.6f}\t{HOME_MSL:.6f}\t1
1\t0\t3\t16\t0\t0\t0\t0\t25.725600\t-100.313000\t50.000000\t1
2\t0\t3\t178\t0\t9\t-1\t0\t0\t0\t0\t1
3\t0\t3\t16\t0\t0\t0\t0\t25.726000\t-100.312400\t50.000000\t1
4\t0\t3\t17\t0\t0\t0\t0\t25.725600\t-100.312400\t50.000000\t1
"""


def rows(text):
    """A QGC WPL file's items as numbers (the `current` column left out: MAVProxy marks the
    item the vehicle flies)."""
    lines = [ln.split() for ln in text.strip().splitlines()[1:]]
    return [[float(v) for k, v in enumerate(ln) if k != 1] for ln in lines]


class MavProxy:
    def __init__(self, tmp_path):
        vehicle, out = free_udp_port(), free_udp_port()
        self.sim = subprocess.Popen(
            [braver_binary(), "sim", "--realtime", "--duration", "120", "--bank-deg", "0",
             "--pitch-deg", "0", "--mavlink", f"udpout:127.0.0.1:{vehicle}"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        )
        self.watch = mavutil.mavlink_connection(f"udpin:127.0.0.1:{out}", source_system=254)
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "MAVProxy.mavproxy", f"--master=udpin:127.0.0.1:{vehicle}",
             f"--out=udpout:127.0.0.1:{out}", "--default-modules=mode,arm,wp,param,cmdlong",
             f"--state-basedir={tmp_path}"],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
            cwd=tmp_path,
        )
        self.lines = queue.Queue()
        self.printed = []
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        for line in self.proc.stdout:
            self.lines.put(line.rstrip())

    def cmd(self, line):
        self.proc.stdin.write(line + "\n")
        self.proc.stdin.flush()

    def printed_line(self, pred, timeout=15.0):
        """The first line MAVProxy prints (from now on) that fits."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            try:
                line = self.lines.get(timeout=0.1)
            except queue.Empty:
                continue
            self.printed.append(line)
            if pred(line):
                return line
        raise AssertionError(f"MAVProxy printed nothing fitting within {timeout} s: {self.printed[-30:]}")

    def seen(self, type_, pred=lambda m: True, timeout=10.0):
        """The next message of a type (that fits) Braver sends, as MAVProxy forwards it."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            m = self.watch.recv_match(type=type_, blocking=True, timeout=0.1)
            if m is not None and pred(m):
                return m
        raise AssertionError(f"no {type_} fitting within {timeout} s")

    def close(self):
        for p in (self.proc, self.sim):
            p.kill()
            p.wait()


@pytest.fixture
def mavproxy(tmp_path):
    mp = MavProxy(tmp_path)
    yield mp
    mp.close()


def test_mavproxy_flies_braver_by_arduplanes_names(mavproxy, tmp_path):
    mp = mavproxy
    mp.printed_line(lambda ln: "online system 1" in ln, timeout=30)
    mp.printed_line(lambda ln: ln.endswith("Mode CRUISE"))
    # Modes by name: MAVProxy's `mode LOITER`, `rtl`, and (after the plan) `auto`.
    mp.cmd("mode LOITER")
    assert "ACCEPTED" in mp.printed_line(lambda ln: "COMMAND_ACK: DO_SET_MODE" in ln)
    mp.seen("HEARTBEAT", lambda m: m.custom_mode == 12)
    mp.printed_line(lambda ln: ln.endswith("Mode LOITER"))
    mp.cmd("rtl")
    mp.seen("HEARTBEAT", lambda m: m.custom_mode == 11)
    mp.printed_line(lambda ln: ln.endswith("Mode RTL"))
    # A parameter.
    mp.cmd("param set BANK_LIM_DEG 28")
    v = mp.seen("PARAM_VALUE", lambda m: m.param_id == "BANK_LIM_DEG")
    assert v.param_value == pytest.approx(28.0)
    # The plan: home, a waypoint, a speed change, a waypoint, a loiter; uploaded, accepted,
    # downloaded and saved back with every item as it was.
    (tmp_path / "plan.txt").write_text(PLAN)
    mp.cmd("wp load plan.txt")
    mp.printed_line(lambda ln: "Sent all 5 waypoints" in ln)
    assert "ACCEPTED" in mp.printed_line(lambda ln: "MISSION_ACK" in ln)
    mp.cmd("wp save back.txt")
    mp.printed_line(lambda ln: "Saved 5 waypoints to back.txt" in ln)
    back = (tmp_path / "back.txt").read_text()
    got, want = rows(back), rows(PLAN)
    assert len(got) == len(want) == 5, back
    for g, w in zip(got, want):
        # Latitude and longitude to 1e-7 degrees (1 cm: MISSION_ITEM_INT's degE7).
        assert g == pytest.approx(w, abs=1e-7), back
    # And the file MAVProxy saved flies in `braver sim --mission`.
    r = subprocess.run([braver_binary(), "sim", "--duration", "1", "--mission", str(tmp_path / "back.txt")],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    mp.cmd("auto")
    mp.seen("HEARTBEAT", lambda m: m.custom_mode == 10)
    mp.printed_line(lambda ln: ln.endswith("Mode AUTO"))
    mp.cmd("wp set 3")
    assert "ACCEPTED" in mp.printed_line(lambda ln: "COMMAND_ACK: DO_SET_MISSION_CURRENT" in ln)
    mp.seen("MISSION_CURRENT", lambda m: m.seq == 3)
    # In flight a disarm is refused; forced it is taken; `arm throttle` arms again.
    mp.cmd("disarm")
    assert "DENIED" in mp.printed_line(lambda ln: "COMMAND_ACK: COMPONENT_ARM_DISARM" in ln)
    mp.printed_line(lambda ln: "disarm refused: in flight" in ln)
    mp.cmd("disarm force")
    mp.seen("HEARTBEAT", lambda m: not m.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED)
    mp.cmd("arm throttle")
    mp.seen("HEARTBEAT", lambda m: m.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED)
    # Home moved by `command_int GLOBAL DO_SET_HOME`, 300 m north and 20 m higher: accepted,
    # HOME_POSITION says so at once, and `rtl` flies to it (the guidance's distance is the one
    # to the new home, within 5 m: a cycle of flight and the message's whole metres).
    north_deg = 300 / 110_800  # a degree of latitude is about 110.8 km at 25.7 degrees N
    x, y = round((HOME_LAT + north_deg) * 1e7), round(HOME_LON * 1e7)
    mp.cmd(f"command_int GLOBAL DO_SET_HOME 0 0 0 0 0 0 {x} {y} {HOME_MSL + 20}")
    assert "ACCEPTED" in mp.printed_line(lambda ln: "COMMAND_ACK: DO_SET_HOME" in ln)
    h = mp.seen("HOME_POSITION", lambda m: m.latitude == x)
    assert (h.longitude, h.altitude) == (y, round((HOME_MSL + 20) * 1000))
    mp.cmd("rtl")
    mp.seen("HEARTBEAT", lambda m: m.custom_mode == 11)
    pos = mp.seen("GLOBAL_POSITION_INT")
    nav = mp.seen("NAV_CONTROLLER_OUTPUT")
    dn = (x - pos.lat) * 1e-7 * 110_800
    de = (y - pos.lon) * 1e-7 * 110_800 * 0.9009  # cos(25.7 deg)
    assert nav.wp_dist == pytest.approx((dn**2 + de**2) ** 0.5, abs=5.0)
    # The relative altitude is above the new home (20 m higher), the altitude above sea level
    # unchanged.
    assert pos.alt - pos.relative_alt == pytest.approx((HOME_MSL + 20) * 1000, abs=1)
    # A home 60 km away is refused; MAVProxy prints the whole reason, which came in two
    # STATUSTEXT chunks (72 characters).
    far = round((HOME_LAT + 60_000 / 110_800) * 1e7)
    mp.cmd(f"command_int GLOBAL DO_SET_HOME 0 0 0 0 0 0 {far} {y} {HOME_MSL}")
    assert "DENIED" in mp.printed_line(lambda ln: "COMMAND_ACK: DO_SET_HOME" in ln)
    line = mp.printed_line(lambda ln: "set home refused" in ln)
    assert "from the flight's origin (at most 50000 m)" in line, line
    # "Here" (`long DO_SET_HOME 1`): home where the airplane is.
    mp.cmd("long DO_SET_HOME 1")
    assert "ACCEPTED" in mp.printed_line(lambda ln: "COMMAND_ACK: DO_SET_HOME" in ln)
    h = mp.seen("HOME_POSITION", lambda m: m.latitude != x)
    here = mp.seen("GLOBAL_POSITION_INT")
    # Within 3 m (3e-5 degrees): the airplane flies on at 7 m/s between the two messages.
    assert (h.latitude, h.longitude) == (pytest.approx(here.lat, abs=300), pytest.approx(here.lon, abs=300))
