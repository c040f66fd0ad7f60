"""The ground link against an independent ground station: pymavlink (its own MAVLink 2
parser and CRC tables) talks to `braver sim --mavlink udpout:127.0.0.1:PORT --realtime` over
loopback UDP: it decodes every telemetry stream, uploads and downloads a mission, arms and
disarms, changes mode and speed, sets a parameter and reads it back, and sees the link-loss
action fire within its time-out once its heartbeats stop."""

import json
import math
import os
import pathlib
import socket
import subprocess
import time

import pytest

os.environ["MAVLINK20"] = "1"
from pymavlink import mavutil  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
HOME_LAT, HOME_LON, HOME_MSL = 25.7250, -100.3130, 540.0
M = mavutil.mavlink


def braver_binary():
    """The braver binary: $BRAVER_BIN, else the workspace's build (built if missing)."""
    if os.environ.get("BRAVER_BIN"):
        return os.environ["BRAVER_BIN"]
    for profile in ("debug", "release"):
        p = ROOT / "target" / profile / "braver"
        if p.exists():
            return str(p)
    subprocess.run(["cargo", "build", "--bin", "braver"], cwd=ROOT, check=True)
    return str(ROOT / "target" / "debug" / "braver")


def free_udp_port():
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


class Flight:
    """A `braver sim --mavlink` child (or, with `hil`, `braver hil --mavlink`: the world and a
    `braver fly` child whose `[mavlink]` table it writes) and a pymavlink ground station
    listening for it."""

    def __init__(self, *args, hil=False):
        port = free_udp_port()
        self.gcs = mavutil.mavlink_connection(
            f"udpin:127.0.0.1:{port}", source_system=255, source_component=190
        )
        job = ["hil", "--json"] if hil else ["sim", "--realtime", "--bank-deg", "0", "--pitch-deg", "0"]
        self.proc = subprocess.Popen(
            [braver_binary(), *job, "--mavlink", f"udpout:127.0.0.1:{port}", *args],
            stdout=subprocess.PIPE if hil else subprocess.DEVNULL,
            stderr=subprocess.PIPE,
        )
        self.seen = {}
        self.texts = []
        self.last_heartbeat = 0.0

    def beat(self):
        if time.monotonic() - self.last_heartbeat >= 0.5:
            self.gcs.mav.heartbeat_send(M.MAV_TYPE_GCS, M.MAV_AUTOPILOT_INVALID, 0, 0, 0)
            self.last_heartbeat = time.monotonic()

    def recv(self, type_=None, timeout=5.0, beat=True, where=lambda m: True):
        """The next message (of a type, satisfying `where`), sending our heartbeat meanwhile."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if beat:
                self.beat()
            m = self.gcs.recv_match(blocking=True, timeout=0.05)
            if m is None:
                continue
            t = m.get_type()
            self.seen[t] = self.seen.get(t, 0) + 1
            if t == "STATUSTEXT":
                self.texts.append((time.monotonic(), m.text))
            if (type_ is None or t == type_) and where(m):
                return m
        raise AssertionError(f"no {type_} within {timeout} s; seen {self.seen}")

    def text(self, pred, timeout=5.0, beat=True):
        """The time of the first STATUSTEXT (already seen or still to come) whose text fits."""
        for t, text in self.texts:
            if pred(text):
                return t
        self.recv("STATUSTEXT", timeout, beat, where=lambda m: pred(m.text))
        return self.texts[-1][0]

    def ack(self, command, timeout=3.0):
        return self.recv("COMMAND_ACK", timeout, where=lambda m: m.command == command)

    def close(self):
        out, err = self.proc.communicate(timeout=60)
        assert self.proc.returncode == 0, err.decode()
        return out.decode() if out else err.decode()


@pytest.fixture
def flight():
    f = Flight("--duration", "40")
    f.recv("HEARTBEAT", timeout=15)
    yield f
    f.proc.kill()


def test_every_stream_decodes_with_its_crc_and_fields(flight):
    end = time.monotonic() + 3.0
    while time.monotonic() < end:
        flight.recv(timeout=1.0)
    for t in ["HEARTBEAT", "SYS_STATUS", "ATTITUDE", "GLOBAL_POSITION_INT", "GPS_RAW_INT",
              "VFR_HUD", "SERVO_OUTPUT_RAW", "MISSION_CURRENT", "NAV_CONTROLLER_OUTPUT"]:
        assert flight.seen.get(t, 0) >= 1, (t, flight.seen)
    # Rates: attitude at 10 Hz, heartbeat at 1 Hz (3 s of each, one either way).
    assert 25 <= flight.seen["ATTITUDE"] <= 35, flight.seen
    assert 2 <= flight.seen["HEARTBEAT"] <= 5, flight.seen
    # pymavlink checked every frame's CRC (with the messages' CRC_EXTRA) and found no error.
    assert flight.gcs.mav.total_receive_errors == 0
    hb = flight.recv("HEARTBEAT")
    # An ArduPlane to every ground station: ArduPlane's mode numbers, by name in pymavlink.
    assert hb.type == M.MAV_TYPE_FIXED_WING and hb.autopilot == M.MAV_AUTOPILOT_ARDUPILOTMEGA
    assert hb.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED and hb.base_mode & M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
    assert hb.custom_mode == 7 and flight.gcs.flightmode == "CRUISE"
    ext = flight.recv("EXTENDED_SYS_STATE")
    assert ext.landed_state == M.MAV_LANDED_STATE_IN_AIR
    assert flight.gcs.mavlink20()
    st = flight.recv("SYS_STATUS")
    want = (M.MAV_SYS_STATUS_SENSOR_GPS | M.MAV_SYS_STATUS_SENSOR_3D_GYRO | M.MAV_SYS_STATUS_SENSOR_3D_ACCEL
            | M.MAV_SYS_STATUS_SENSOR_3D_MAG | M.MAV_SYS_STATUS_SENSOR_DIFFERENTIAL_PRESSURE)
    assert st.onboard_control_sensors_present == want and st.onboard_control_sensors_health == want
    p = flight.recv("GLOBAL_POSITION_INT")
    # Cruise at 50 m above home, heading north from it at about 7 m/s.
    assert abs(p.relative_alt - 50_000) < 3_000, p
    assert abs(p.alt - (HOME_MSL + 50) * 1000) < 3_000, p
    assert abs(p.lat / 1e7 - HOME_LAT) < 0.01 and abs(p.lon / 1e7 - HOME_LON) < 0.001, p
    assert 500 < p.vx < 900 and abs(p.vy) < 150, p
    g = flight.recv("GPS_RAW_INT")
    assert g.fix_type == M.GPS_FIX_TYPE_3D_FIX and g.satellites_visible > 0
    assert abs(g.lat / 1e7 - p.lat / 1e7) < 1e-3
    hud = flight.recv("VFR_HUD")
    # VFR_HUD.alt above mean sea level: 50 m above a home 540 m up.
    assert abs(hud.airspeed - 7.0) < 1.0 and abs(hud.alt - (HOME_MSL + 50.0)) < 3.0, hud
    a = flight.recv("ATTITUDE")
    assert abs(a.roll) < math.radians(10) and abs(a.pitch) < math.radians(15), a
    s = flight.recv("SERVO_OUTPUT_RAW")
    assert all(1000 <= v <= 2000 for v in (s.servo1_raw, s.servo2_raw, s.servo3_raw, s.servo4_raw)), s
    assert s.servo4_raw > 1000  # the motor runs


def test_standard_modes_and_a_long_statustext_as_pymavlink_decodes_them(flight):
    # AVAILABLE_MODES on request: every mode with ArduPlane's number, by pymavlink's own tables.
    flight.gcs.mav.command_long_send(1, 1, M.MAV_CMD_REQUEST_MESSAGE, 0,
                                     M.MAVLINK_MSG_ID_AVAILABLE_MODES, 0, 0, 0, 0, 0, 0)
    assert flight.ack(M.MAV_CMD_REQUEST_MESSAGE).result == M.MAV_RESULT_ACCEPTED
    modes = [flight.recv("AVAILABLE_MODES") for _ in range(8)]
    assert [m.mode_index for m in modes] == list(range(1, 9))
    assert {m.custom_mode: m.standard_mode for m in modes} == {
        2: 0, 7: M.MAV_STANDARD_MODE_CRUISE, 10: M.MAV_STANDARD_MODE_MISSION,
        12: M.MAV_STANDARD_MODE_POSITION_HOLD, 11: M.MAV_STANDARD_MODE_SAFE_RECOVERY,
        15: 0, 0: 0, 5: 0}
    assert [m.mode_name for m in modes if m.standard_mode == 0] == ["STABILIZE", "GUIDED", "MANUAL", "FBWA"]
    # CURRENT_MODE streams (0.5 Hz): cruise.
    c = flight.recv("CURRENT_MODE", timeout=5)
    assert (c.custom_mode, c.standard_mode) == (7, M.MAV_STANDARD_MODE_CRUISE)
    # DO_SET_STANDARD_MODE mission: AUTO, at once in a heartbeat and CURRENT_MODE.
    flight.gcs.mav.command_long_send(1, 1, M.MAV_CMD_DO_SET_STANDARD_MODE, 0,
                                     M.MAV_STANDARD_MODE_MISSION, 0, 0, 0, 0, 0, 0)
    assert flight.ack(M.MAV_CMD_DO_SET_STANDARD_MODE).result == M.MAV_RESULT_ACCEPTED
    flight.recv("CURRENT_MODE", where=lambda m: m.custom_mode == 10)
    # A refusal longer than 50 characters: two chunks of one id, in order, the last shorter.
    flight.gcs.mav.command_long_send(1, 1, M.MAV_CMD_DO_SET_HOME, 0, 0, 0, 0, 0,
                                     HOME_LAT + 0.6, HOME_LON, HOME_MSL)
    assert flight.ack(M.MAV_CMD_DO_SET_HOME).result == M.MAV_RESULT_DENIED
    first = flight.recv("STATUSTEXT", where=lambda m: m.text.startswith("set home refused"))
    second = flight.recv("STATUSTEXT", where=lambda m: m.id == first.id)
    assert first.id != 0 and (first.chunk_seq, second.chunk_seq) == (0, 1)
    assert len(first.text) == 50 and len(second.text) < 50
    assert (first.text + second.text).endswith("m from the flight's origin (at most 50000 m)")
    assert flight.gcs.mav.total_receive_errors == 0


def test_parameters_set_read_back_and_refuse_out_of_bounds(flight):
    flight.gcs.mav.param_request_list_send(1, 1)
    names = set()
    while len(names) < 18:
        v = flight.recv("PARAM_VALUE")
        assert v.param_count == 18
        names.add(v.param_id)
    assert {"ROLL_KS1", "BANK_LIM_DEG", "L1_PERIOD", "SP_AIRSPEED"} <= names
    flight.gcs.mav.param_set_send(1, 1, b"BANK_LIM_DEG", 30.0, M.MAV_PARAM_TYPE_REAL32)
    v = flight.recv("PARAM_VALUE", where=lambda m: m.param_id == "BANK_LIM_DEG")
    assert v.param_value == pytest.approx(30.0)
    flight.gcs.mav.param_request_read_send(1, 1, b"BANK_LIM_DEG", -1)
    v = flight.recv("PARAM_VALUE", where=lambda m: m.param_id == "BANK_LIM_DEG")
    assert v.param_value == pytest.approx(30.0)
    # Out of bounds: refused with the reason, the value unchanged.
    flight.gcs.mav.param_set_send(1, 1, b"BANK_LIM_DEG", float("nan"), M.MAV_PARAM_TYPE_REAL32)
    v = flight.recv("PARAM_VALUE", where=lambda m: m.param_id == "BANK_LIM_DEG")
    assert v.param_value == pytest.approx(30.0)
    flight.text(lambda t: "BANK_LIM_DEG" in t and "must be within" in t)


def armed(m):
    return bool(m.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED)


def test_a_disarm_in_flight_and_a_mode_braver_does_not_understand_are_refused(flight):
    g = flight.gcs.mav
    # In flight (cruise at 50 m, 7 m/s): a plain disarm is refused with the reason, and the
    # next 3 heartbeats are still armed.
    g.command_long_send(1, 1, M.MAV_CMD_COMPONENT_ARM_DISARM, 0, 0, 0, 0, 0, 0, 0, 0)
    ack = flight.ack(M.MAV_CMD_COMPONENT_ARM_DISARM)
    assert ack.result == M.MAV_RESULT_DENIED
    assert (ack.target_system, ack.target_component) == (255, 190)
    flight.text(lambda t: t.startswith("disarm refused: in flight"))
    for _ in range(3):
        assert armed(flight.recv("HEARTBEAT"))
    # MAVSDK's PX4 hold and mission (base 129, main mode 4, submodes 3 and 4), a custom
    # submode, the HIL flag and ArduPlane's ACRO: refused, and the mode stays CRUISE.
    for base, custom, sub, result in [(129, 4, 3, M.MAV_RESULT_UNSUPPORTED),
                                      (129, 4, 4, M.MAV_RESULT_UNSUPPORTED),
                                      (1, 12, 1, M.MAV_RESULT_UNSUPPORTED),
                                      (33, 12, 0, M.MAV_RESULT_UNSUPPORTED),
                                      (1, 4, 0, M.MAV_RESULT_DENIED),
                                      (1, 9, 0, M.MAV_RESULT_DENIED)]:
        g.command_long_send(1, 1, M.MAV_CMD_DO_SET_MODE, 0, base, custom, sub, 0, 0, 0, 0)
        assert flight.ack(M.MAV_CMD_DO_SET_MODE).result == result, (base, custom, sub)
    flight.text(lambda t: t == "mode 4 (ACRO): not a mode Braver flies")
    for _ in range(3):
        assert flight.recv("HEARTBEAT").custom_mode == 7
    # The same by COMMAND_INT and by SET_MODE's base mode 1 (a value pymavlink's MAV_MODE has
    # no name for): answered.
    g.command_int_send(1, 1, 0, M.MAV_CMD_DO_SET_MODE, 0, 0, 129, 4, 3, 0, 0, 0, 0)
    assert flight.ack(M.MAV_CMD_DO_SET_MODE).result == M.MAV_RESULT_UNSUPPORTED
    g.set_mode_send(1, 1, 12)
    flight.recv("HEARTBEAT", where=lambda m: m.custom_mode == 12)
    # Forced (21196): the motor stops in the air.
    g.command_long_send(1, 1, M.MAV_CMD_COMPONENT_ARM_DISARM, 0, 0, 21196, 0, 0, 0, 0, 0)
    assert flight.ack(M.MAV_CMD_COMPONENT_ARM_DISARM).result == M.MAV_RESULT_ACCEPTED
    hb = flight.recv("HEARTBEAT", where=lambda m: not armed(m))
    assert hb.system_status == M.MAV_STATE_STANDBY


def test_arm_disarm_mode_speed_and_a_mission_round_trip(flight):
    g = flight.gcs.mav
    g.command_long_send(1, 1, M.MAV_CMD_COMPONENT_ARM_DISARM, 0, 0, 21196, 0, 0, 0, 0, 0)
    assert flight.ack(M.MAV_CMD_COMPONENT_ARM_DISARM).result == M.MAV_RESULT_ACCEPTED
    flight.recv("HEARTBEAT", where=lambda m: not armed(m))
    g.command_long_send(1, 1, M.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0)
    assert flight.ack(M.MAV_CMD_COMPONENT_ARM_DISARM).result == M.MAV_RESULT_ACCEPTED
    flight.recv("HEARTBEAT", where=armed)
    # LOITER by ArduPlane's number (12), then by its name as pymavlink maps it.
    g.command_long_send(1, 1, M.MAV_CMD_DO_SET_MODE, 0, M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, 12, 0, 0, 0, 0, 0)
    assert flight.ack(M.MAV_CMD_DO_SET_MODE).result == M.MAV_RESULT_ACCEPTED
    flight.recv("HEARTBEAT", where=lambda m: m.custom_mode == 12)
    assert flight.gcs.flightmode == "LOITER"
    flight.text(lambda t: t == "mode loiter")
    g.command_long_send(1, 1, M.MAV_CMD_DO_CHANGE_SPEED, 0, 0, 8.5, -1, 0, 0, 0, 0)
    assert flight.ack(M.MAV_CMD_DO_CHANGE_SPEED).result == M.MAV_RESULT_ACCEPTED
    # The airspeed hold takes the new set-point: within 0.5 m/s of 8.5 m/s inside 10 s.
    flight.recv("VFR_HUD", timeout=10, where=lambda m: abs(m.airspeed - 8.5) < 0.5)
    flight.gcs.mav.param_request_read_send(1, 1, b"SP_AIRSPEED", -1)
    v = flight.recv("PARAM_VALUE", where=lambda m: m.param_id == "SP_AIRSPEED")
    assert v.param_value == pytest.approx(8.5)
    # Upload: home (item 0, as for every ArduPilot), 60 m north, then 60 m east of that, then
    # loiter; QGroundControl's exchange, each request addressed to us.
    items = [(0.0, 0.0, M.MAV_CMD_NAV_WAYPOINT),
             (60.0, 0.0, M.MAV_CMD_NAV_WAYPOINT), (60.0, 60.0, M.MAV_CMD_NAV_WAYPOINT),
             (0.0, 60.0, M.MAV_CMD_NAV_LOITER_UNLIM)]
    lat = lambda n: HOME_LAT + n / 110_790.0  # noqa: E731  (metres per degree at 25.7 deg N)
    lon = lambda e: HOME_LON + e / (111_320.0 * math.cos(math.radians(HOME_LAT)))  # noqa: E731
    g.mission_count_send(1, 1, len(items))
    for _ in items:
        req = flight.recv("MISSION_REQUEST_INT")
        assert (req.target_system, req.target_component) == (255, 190)
        n, e, cmd = items[req.seq]
        g.mission_item_int_send(1, 1, req.seq, M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, cmd, 0, 1,
                                0, 12, 0, float("nan"), int(lat(n) * 1e7), int(lon(e) * 1e7), 55.0)
    assert flight.recv("MISSION_ACK").type == M.MAV_MISSION_ACCEPTED
    # Download it back: the same items.
    g.mission_request_list_send(1, 1)
    assert flight.recv("MISSION_COUNT").count == 4
    for seq, (n, e, cmd) in enumerate(items):
        g.mission_request_int_send(1, 1, seq)
        it = flight.recv("MISSION_ITEM_INT", where=lambda m, s=seq: m.seq == s)
        assert it.command == cmd and abs(it.x - int(lat(n) * 1e7)) <= 1
        # Home is Braver's own, above mean sea level; the plan as uploaded.
        assert it.z == (HOME_MSL if seq == 0 else 55.0), it
    g.mission_ack_send(1, 1, M.MAV_MISSION_ACCEPTED)
    # Fly it: AUTO (10); the first waypoint (60 m at 8.5 m/s) is reached, item 2 is current.
    g.command_long_send(1, 1, M.MAV_CMD_DO_SET_MODE, 0, M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, 10, 0, 0, 0, 0, 0)
    assert flight.ack(M.MAV_CMD_DO_SET_MODE).result == M.MAV_RESULT_ACCEPTED
    assert flight.recv("MISSION_ITEM_REACHED", timeout=20).seq == 1
    flight.text(lambda t: t == "mission item 1 reached")
    cur = flight.recv("MISSION_CURRENT", where=lambda m: m.seq == 2)
    assert cur.total == 3 and cur.mission_state == M.MISSION_STATE_ACTIVE and cur.mission_mode == 1
    nav = flight.recv("NAV_CONTROLLER_OUTPUT")
    assert 0 < nav.wp_dist < 90, nav
    # Back to item 1 by MISSION_SET_CURRENT, then to 3 by DO_SET_MISSION_CURRENT.
    g.mission_set_current_send(1, 1, 1)
    flight.recv("MISSION_CURRENT", where=lambda m: m.seq == 1)
    g.command_long_send(1, 1, M.MAV_CMD_DO_SET_MISSION_CURRENT, 0, 3, 0, 0, 0, 0, 0, 0)
    assert flight.ack(M.MAV_CMD_DO_SET_MISSION_CURRENT).result == M.MAV_RESULT_ACCEPTED
    flight.recv("MISSION_CURRENT", where=lambda m: m.seq == 3)
    # A mission item Braver does not fly is refused with the reason.
    g.mission_count_send(1, 1, 2)
    flight.recv("MISSION_REQUEST_INT")
    g.mission_item_int_send(1, 1, 0, M.MAV_FRAME_GLOBAL, M.MAV_CMD_NAV_WAYPOINT, 0, 1,
                            0, 0, 0, 0, int(HOME_LAT * 1e7), int(HOME_LON * 1e7), HOME_MSL)
    flight.recv("MISSION_REQUEST_INT", where=lambda m: m.seq == 1)
    g.mission_item_int_send(1, 1, 1, M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, M.MAV_CMD_NAV_LAND, 0, 1,
                            0, 0, 0, 0, int(lat(0) * 1e7), int(lon(0) * 1e7), 0.0)
    assert flight.recv("MISSION_ACK").type == M.MAV_MISSION_UNSUPPORTED
    flight.text(lambda t: t.startswith("item 1: command: 21 is not one Braver flies"))
    # Clearing leaves no items.
    g.mission_clear_all_send(1, 1)
    assert flight.recv("MISSION_ACK").type == M.MAV_MISSION_ACCEPTED
    g.mission_request_list_send(1, 1)
    assert flight.recv("MISSION_COUNT").count == 1  # home alone


def test_two_ground_stations_are_each_served_and_answered_by_address():
    """`--mavlink udpin:`: every ground station that sent a message gets the telemetry, and
    each reply is addressed to the system that asked."""
    port = free_udp_port()
    proc = subprocess.Popen(
        [braver_binary(), "sim", "--realtime", "--duration", "30", "--bank-deg", "0", "--pitch-deg", "0",
         "--mavlink", f"udpin:127.0.0.1:{port}"],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
    )
    gcs = [mavutil.mavlink_connection(f"udpout:127.0.0.1:{port}", source_system=s, source_component=190)
           for s in (255, 254)]

    def recv(c, type_, where=lambda m: True, timeout=10.0):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            for k in gcs:
                k.mav.heartbeat_send(M.MAV_TYPE_GCS, M.MAV_AUTOPILOT_INVALID, 0, 0, 0)
            m = c.recv_match(type=type_, blocking=True, timeout=0.2)
            if m is not None and where(m):
                return m
        raise AssertionError(f"no {type_} within {timeout} s")

    try:
        for c in gcs:
            recv(c, "ATTITUDE")
        # The second station's upload is asked of it, by its address; the first sees the
        # request go by (UDP reaches both) and it is not for it.
        gcs[1].mav.mission_count_send(1, 1, 2)
        req = recv(gcs[1], "MISSION_REQUEST_INT")
        assert (req.target_system, req.seq) == (254, 0)
        # A fence or rally list is refused, the plan untouched.
        gcs[0].mav.mission_request_list_send(1, 1, M.MAV_MISSION_TYPE_FENCE)
        ack = recv(gcs[0], "MISSION_ACK", where=lambda m: m.mission_type == M.MAV_MISSION_TYPE_FENCE)
        assert ack.type == M.MAV_MISSION_UNSUPPORTED and ack.target_system == 255
        # A command number the common set has no name for, and a PARAM_SET of type 0: answered.
        gcs[0].mav.command_long_send(1, 1, 31999, 0, 0, 0, 0, 0, 0, 0, 0)
        ack = recv(gcs[0], "COMMAND_ACK", where=lambda m: m.command == 31999)
        assert ack.result == M.MAV_RESULT_UNSUPPORTED and ack.target_system == 255
        gcs[0].mav.param_set_send(1, 1, b"BANK_LIM_DEG", 99.0, 0)
        v = recv(gcs[0], "PARAM_VALUE", where=lambda m: m.param_id == "BANK_LIM_DEG")
        assert v.param_value != 99.0
        # The state ground stations ask for.
        gcs[0].mav.command_long_send(1, 1, M.MAV_CMD_REQUEST_MESSAGE, 0, 148, 0, 0, 0, 0, 0, 0)
        ver = recv(gcs[0], "AUTOPILOT_VERSION")
        want = (M.MAV_PROTOCOL_CAPABILITY_MISSION_INT | M.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
                | M.MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT | M.MAV_PROTOCOL_CAPABILITY_MAVLINK2)
        assert ver.capabilities & want == want
        gcs[1].mav.command_long_send(1, 1, M.MAV_CMD_GET_HOME_POSITION, 0, 0, 0, 0, 0, 0, 0, 0)
        home = recv(gcs[1], "HOME_POSITION")
        assert (home.latitude, home.longitude, home.altitude) == (
            round(HOME_LAT * 1e7), round(HOME_LON * 1e7), round(HOME_MSL * 1000))
        # "Go here" on the map (DO_REPOSITION, as MAVSDK's goto_location sends it): GUIDED, a
        # circle about a point 400 m north, 60 m above home, flown towards (north, where it
        # already heads).
        n = 400.0
        gcs[0].mav.command_int_send(1, 1, M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, M.MAV_CMD_DO_REPOSITION, 0, 0,
                                    -1, 1, 0, float("nan"), round((HOME_LAT + n / 110_790.0) * 1e7),
                                    round(HOME_LON * 1e7), 60.0)
        ack = recv(gcs[0], "COMMAND_ACK", where=lambda m: m.command == M.MAV_CMD_DO_REPOSITION)
        assert ack.result == M.MAV_RESULT_ACCEPTED
        recv(gcs[1], "HEARTBEAT", where=lambda m: m.custom_mode == 15)  # GUIDED
        nav = recv(gcs[1], "NAV_CONTROLLER_OUTPUT")
        assert nav.wp_dist > 100 and abs(nav.target_bearing) < 30, nav  # the circle, ahead
        # Attitude at 2 Hz instead of 10 for everyone: 8 to 12 in the next 5 s of a station's
        # messages (counted by the messages' own boot times, not the wall clock).
        gcs[0].mav.command_long_send(1, 1, M.MAV_CMD_SET_MESSAGE_INTERVAL, 0, 30, 500_000, 0, 0, 0, 0, 0)
        recv(gcs[0], "COMMAND_ACK", where=lambda m: m.command == M.MAV_CMD_SET_MESSAGE_INTERVAL)
        t0 = recv(gcs[1], "ATTITUDE").time_boot_ms
        n = 0
        while True:
            t = recv(gcs[1], "ATTITUDE").time_boot_ms
            if t - t0 > 5000:
                break
            n += 1
        assert 8 <= n <= 12, n
    finally:
        proc.kill()


def test_link_loss_returns_home_within_its_time_out():
    f = Flight("--duration", "10", "--link-loss-s", "2")
    f.recv("HEARTBEAT", timeout=15)
    # Heartbeats for 3 s, then silence.
    end = time.monotonic() + 3.0
    while time.monotonic() < end:
        f.recv(timeout=1.0)
    last = f.last_heartbeat
    dt = f.text(lambda t: t.startswith("ground link lost"), timeout=6.0, beat=False) - last
    # 2 s of silence, decided on the loop's clock (paced to the wall clock): 2.0 s to 2.5 s
    # after the last heartbeat (the 0.5 s heartbeat period of this ground station, and the
    # link thread's 5 ms polling).
    print(f"link loss noticed {dt:.3f} s after the last heartbeat")
    assert 1.9 <= dt <= 2.6, (dt, f.texts)
    f.recv("HEARTBEAT", beat=False, where=lambda m: m.custom_mode == 11)  # RTL
    f.text(lambda t: t == "mode return", beat=False)
    # Back again: regained, and the mode stays return until the ground changes it.
    f.text(lambda t: t == "link_regained")
    err = f.close()
    assert "commands applied" in err


def test_braver_fly_in_the_loop_is_flown_from_pymavlink(tmp_path):
    """`braver hil --mavlink`: the `braver fly` child's own link, on its real-time loop."""
    from mcap.reader import make_reader

    f = Flight("--duration", "14", "--work-dir", str(tmp_path), hil=True)
    try:
        # The child arms once its sensors (on the world's pseudo-terminals) are healthy.
        hb = f.recv("HEARTBEAT", timeout=20, where=lambda m: m.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED)
        assert hb.type == M.MAV_TYPE_FIXED_WING and hb.custom_mode == 7  # CRUISE
        att = f.recv("ATTITUDE")
        assert abs(att.roll) < math.radians(45) and abs(att.pitch) < math.radians(30), att
        pos = f.recv("GLOBAL_POSITION_INT")
        assert abs(pos.lat / 1e7 - HOME_LAT) < 0.01 and abs(pos.lon / 1e7 - HOME_LON) < 0.01, pos
        g = f.gcs.mav
        g.command_long_send(1, 1, M.MAV_CMD_DO_SET_MODE, 0, M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, 12, 0, 0, 0, 0, 0)
        assert f.ack(M.MAV_CMD_DO_SET_MODE).result == M.MAV_RESULT_ACCEPTED
        f.recv("HEARTBEAT", where=lambda m: m.custom_mode == 12)
        f.text(lambda t: t == "mode loiter")
        g.param_set_send(1, 1, b"BANK_LIM_DEG", 28.0, M.MAV_PARAM_TYPE_REAL32)
        v = f.recv("PARAM_VALUE", where=lambda m: m.param_id == "BANK_LIM_DEG")
        assert v.param_value == pytest.approx(28.0)
        g.param_request_read_send(1, 1, b"BANK_LIM_DEG", -1)
        v = f.recv("PARAM_VALUE", where=lambda m: m.param_id == "BANK_LIM_DEG")
        assert v.param_value == pytest.approx(28.0)
        # Keep the link alive to the end, so that no link loss is in the report.
        while f.proc.poll() is None:
            f.beat()
            f.gcs.recv_match(blocking=True, timeout=0.05)
        report = json.loads(f.close())
    finally:
        f.proc.kill()
    kinds = [t["kind"] for t in report["transitions"]]
    assert "armed" in kinds and "mode_changed" in kinds, kinds
    assert "link_lost" not in kinds, kinds
    # The parameter change is in the child's log, for replay: one gains record with the bank
    # limit (value 11 of the layout) at 28 degrees.
    with open(tmp_path / "hil-fly.mcap", "rb") as fh:
        ground = [json.loads(m.data) for _, ch, m in make_reader(fh).iter_messages(topics=["/ground"])]
    gains = [r for r in ground if r["change"] == "gains"]
    assert len(gains) == 1, ground
    assert gains[0]["values"][11] == pytest.approx(math.radians(28.0), rel=1e-6)


def test_the_serial_transport_over_a_pty_carries_mavlink_both_ways():
    """`--mavlink serial:DEVICE:BAUD` on a pseudo-terminal (a telemetry radio's stand-in):
    pymavlink's parser decodes what braver writes, and braver answers what pymavlink writes."""
    import fcntl
    import tty

    master, slave = os.openpty()
    tty.setraw(slave)
    device = os.ttyname(slave)
    fcntl.fcntl(master, fcntl.F_SETFL, fcntl.fcntl(master, fcntl.F_GETFL) | os.O_NONBLOCK)
    proc = subprocess.Popen(
        [braver_binary(), "sim", "--realtime", "--duration", "8", "--bank-deg", "0",
         "--pitch-deg", "0", "--mavlink", f"serial:{device}:57600"],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
    )
    parser = M.MAVLink(None, srcSystem=255, srcComponent=190)
    parser.robust_parsing = False
    seen = {}

    def pump(until, timeout=10.0):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            try:
                data = os.read(master, 4096)
            except BlockingIOError:
                time.sleep(0.01)
                continue
            for m in parser.parse_buffer(data) or []:
                seen[m.get_type()] = seen.get(m.get_type(), 0) + 1
                if until(m):
                    return m
        raise AssertionError(f"nothing fitting within {timeout} s; seen {seen}")

    try:
        hb = pump(lambda m: m.get_type() == "HEARTBEAT")
        assert hb.type == M.MAV_TYPE_FIXED_WING and hb.get_srcSystem() == 1
        os.write(master, parser.heartbeat_encode(M.MAV_TYPE_GCS, M.MAV_AUTOPILOT_INVALID, 0, 0, 0).pack(parser))
        os.write(master, parser.param_request_read_encode(1, 1, b"L1_PERIOD", -1).pack(parser))
        v = pump(lambda m: m.get_type() == "PARAM_VALUE" and m.param_id == "L1_PERIOD")
        assert v.param_value == pytest.approx(15.0)
        os.write(master, parser.command_long_encode(
            1, 1, M.MAV_CMD_DO_SET_MODE, 0, M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, 12, 0, 0, 0, 0, 0).pack(parser))
        ack = pump(lambda m: m.get_type() == "COMMAND_ACK" and m.command == M.MAV_CMD_DO_SET_MODE)
        assert ack.result == M.MAV_RESULT_ACCEPTED
        pump(lambda m: m.get_type() == "HEARTBEAT" and m.custom_mode == 12)
        # Every frame so far had a good CRC (robust parsing off: a bad one would have raised).
        assert seen.get("BAD_DATA", 0) == 0 and seen["ATTITUDE"] >= 5, seen
        _, err = proc.communicate(timeout=30)
        assert proc.returncode == 0, err.decode()
    finally:
        proc.kill()
        os.close(master)
        os.close(slave)
