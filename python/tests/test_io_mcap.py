"""MCAP logs written by braver-io's logger are read by the official `mcap` Python reader with
every message and schema intact; a log cut short is read by braver-io's reader up to its last
complete chunk."""

import json
import random

import pytest
from mcap.reader import make_reader

from braver import _braver

SCHEMAS = {
    "/gps/fix": "foxglove.LocationFix",
    "/attitude": "foxglove.PoseInFrame",
    "/state": "braver.VehicleState",
    "/controller": "braver.ControllerOutput",
    "/actuators": "braver.ActuatorCommands",
    "/timing": "braver.LoopTiming",
    "/counters": "braver.ErrorCounters",
    "/raw/gps": "braver.RawBytes",
}


def _records(n):
    out = []
    for i in range(n):
        t = 1_000_000_000 + i * 5_000_000
        k = i % 8
        if k == 0:
            out.append({"kind": "gps", "t_ns": t, "lat_deg": 47.0 + i * 1e-6, "lon_deg": 8.5, "height_m": 500.0,
                        "h_acc_m": 2.0, "v_acc_m": 3.0, "fix_type": 3})
        elif k == 1:
            out.append({"kind": "attitude", "t_ns": t, "position_ned_m": [1.0, 2.0, -100.0],
                        "quaternion_wxyz": [1.0, 0.0, 0.0, 0.0]})
        elif k == 2:
            out.append({"kind": "state", "t_ns": t, "position_ned_m": [float(i), 0.0, -100.0],
                        "velocity_ned_mps": [18.0, 0.0, 0.0], "roll_pitch_yaw_rad": [0.1, 0.0, 1.0],
                        "body_rates_radps": [0.0, 0.0, 0.0], "airspeed_mps": 18.0})
        elif k == 3:
            out.append({"kind": "controller", "t_ns": t, "mode": 1, "roll_cmd_rad": 0.1, "pitch_cmd_rad": 0.0,
                        "heading_cmd_rad": 1.0, "airspeed_cmd_mps": 18.0, "altitude_cmd_m": 100.0,
                        "armed": True, "failsafe": 0})
        elif k == 4:
            out.append({"kind": "actuators", "t_ns": t, "aileron_rad": 0.01, "elevator_rad": -0.02,
                        "rudder_rad": 0.0, "throttle": 0.55})
        elif k == 5:
            out.append({"kind": "timing", "t_ns": t, "cycle": i, "period_ns": 10_000_000, "compute_ns": 90_000,
                        "overrun": False})
        elif k == 6:
            out.append({"kind": "counters", "t_ns": t, "source": "gps", "messages": i, "checksum_errors": 1,
                        "bad_length": 0, "unknown_messages": 2, "malformed": 0, "discarded_bytes": 17})
        else:
            out.append({"kind": "raw", "t_ns": t, "source": "gps", "len": 5, "data": [0xB5, 0x62, i % 256, 0, 255]})
    return out


def test_official_reader_reads_every_message_and_schema(tmp_path):
    path = tmp_path / "flight.mcap"
    recs = _records(400)
    stats = _braver.io_write_log(str(path), recs, chunk_interval_ms=50)
    assert stats == {"written": 400, "dropped": 0, "chunks_closed": stats["chunks_closed"]}
    with open(path, "rb") as f:
        reader = make_reader(f)
        got = list(reader.iter_messages())
        summary = reader.get_summary()
    assert len(got) == len(recs)
    assert summary.statistics.message_count == len(recs)
    assert {s.name for s in summary.schemas.values()} >= set(SCHEMAS.values())
    for (schema, channel, message), rec in zip(got, recs):
        assert schema.name == SCHEMAS[channel.topic]
        assert schema.encoding == "jsonschema"
        assert channel.message_encoding == "json"
        assert json.loads(schema.data)["title"] == schema.name
        assert message.log_time == rec["t_ns"]
        body = json.loads(message.data)
        assert body["timestamp"] == {"sec": rec["t_ns"] // 10**9, "nsec": rec["t_ns"] % 10**9}
        kind = rec["kind"]
        if kind == "gps":
            assert (body["latitude"], body["longitude"], body["altitude"]) == (rec["lat_deg"], rec["lon_deg"], 500.0)
            assert body["position_covariance"][0] == 4.0 and body["position_covariance_type"] == 2
        elif kind == "attitude":
            assert body["pose"]["orientation"] == {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}
            assert body["pose"]["position"] == {"x": 1.0, "y": 2.0, "z": -100.0}
        elif kind == "raw":
            import base64
            assert list(base64.b64decode(body["data"])) == rec["data"]
        else:
            for key, value in rec.items():
                if key != "kind":
                    assert body[key] == value, (kind, key)
        # Every property the schema declares is in the message (Foxglove plots them by name).
        props = json.loads(schema.data)["properties"]
        assert set(props) <= set(body) | {"fix_type"}


def test_truncated_log_reads_to_last_complete_chunk(tmp_path):
    path = tmp_path / "full.mcap"
    recs = _records(300)
    stats = _braver.io_write_log(str(path), recs, chunk_max_messages=25)
    assert stats["chunks_closed"] == 12
    full = path.read_bytes()
    whole = _braver.io_read_log(str(path))
    assert whole["complete"] and len(whole["messages"]) == 300
    with open(path, "rb") as f:
        idx = make_reader(f).get_summary().chunk_indexes
    assert len(idx) >= 3
    r = random.Random(5)
    for _ in range(20):
        cut = r.randrange(8, len(full))
        part = tmp_path / "cut.mcap"
        part.write_bytes(full[:cut])
        got = _braver.io_read_log(str(part))
        assert not got["complete"]
        n = len(got["messages"])
        assert got["messages"] == whole["messages"][:n]
        # Exactly the messages of the chunks that end before the cut: the official reader's
        # chunk index gives each chunk's extent and time range (log times increase).
        complete = [c for c in idx if c.chunk_start_offset + c.chunk_length <= cut]
        last_t = max((c.message_end_time for c in complete), default=-1)
        assert n == sum(1 for rec in recs if rec["t_ns"] <= last_t)


@pytest.mark.parametrize(
    "pilot",
    [
        {},
        {"pilot": "level"},
        {"pilot": "loiter"},
        {"pilot": "return"},
        {"pilot": "open-loop"},
        {"mission": [{"north_m": 50.0, "east_m": 0.0}]},
    ],
)
def test_every_message_of_a_flight_meets_its_channels_schema(tmp_path, pilot):
    # The schemas are written by hand (braver-io schemas.rs): jsonschema, which no one here
    # wrote, checks each of a simulated flight's messages against its channel's schema, in
    # every pilot mode (a mode that commands no heading, altitude or airspeed logs null there),
    # and each field a message has is declared, so Foxglove's panels can name it.
    import jsonschema

    import braver

    path = tmp_path / "flight.mcap"
    braver.simulate(duration_s=2.0, log_path=str(path), **pilot)
    topics = {}
    validators = {}
    with open(path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages():
            if schema.id not in validators:
                declared = json.loads(schema.data)
                kind = jsonschema.validators.validator_for(declared)
                kind.check_schema(declared)
                validators[schema.id] = (declared, kind(declared))
            declared, validator = validators[schema.id]
            body = json.loads(message.data)
            errors = [f"{list(e.path)}: {e.message}" for e in validator.iter_errors(body)]
            assert not errors, (channel.topic, errors[:3])
            assert set(body) <= set(declared["properties"]), (channel.topic, set(body) - set(declared["properties"]))
            topics[channel.topic] = topics.get(channel.topic, 0) + 1
    # Every channel a simulated flight writes, at its rate over 2 s (100 Hz control, 5 Hz GPS);
    # /ground holds the mission the flight was given.
    every = {"/raw/gps", "/raw/ahrs", "/raw/airspeed", "/raw/baro", "/gps/fix", "/estimator", "/state",
             "/attitude", "/tf", "/controller", "/actuators", "/timing", "/counters"}
    assert set(topics) == every | ({"/ground"} if "mission" in pilot else set()), topics
    assert topics["/state"] == topics["/controller"] == 200 and topics["/gps/fix"] == 10
    # The realistic sensors' barometer at 20 Hz.
    assert topics["/raw/baro"] == 40
    if not pilot:
        # What the log writer carries (README's bench row): 847 messages a simulated second (827
        # before the barometer).
        assert sum(topics.values()) == 2 * 847, topics


def _zstd_bomb(path, chunks=2, per_chunk=600_000):
    """An MCAP file of a few kB whose zstd chunks hold `chunks` × `per_chunk` tiny messages
    (19 MB a chunk decompressed, under the reader's 64 MiB limit; the sweep's bomb had more
    chunks of the same kind): every chunk passes the reader's limits, so only the number of
    messages held can bound memory."""
    import struct

    import zstandard

    def record(op, body):
        return bytes([op]) + struct.pack("<Q", len(body)) + body

    def string(s):
        return struct.pack("<I", len(s)) + s

    magic = b"\x89MCAP0\r\n"
    schema = record(0x03, struct.pack("<H", 1) + string(b"s") + string(b"jsonschema") + string(b""))
    channel = record(0x04, struct.pack("<HH", 1, 1) + string(b"/t") + string(b"json") + struct.pack("<I", 0))
    message = record(0x05, struct.pack("<HIQQ", 1, 0, 0, 0))
    content = message * per_chunk
    packed = zstandard.ZstdCompressor(level=3).compress(content)
    chunk = record(0x06, struct.pack("<QQQI", 0, 0, len(content), 0) + string(b"zstd")
                   + struct.pack("<Q", len(packed)) + packed)
    footer = record(0x02, struct.pack("<QQI", 0, 0, 0))
    path.write_bytes(magic + schema + channel + chunk * chunks + footer + magic)


def test_a_zstd_bomb_is_refused_by_read_log_under_a_4_gb_limit(tmp_path):
    import subprocess
    import sys

    bomb = tmp_path / "bomb.mcap"
    _zstd_bomb(bomb)
    assert bomb.stat().st_size < 100_000
    script = (
        "import resource, sys\n"
        "resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))\n"
        "import braver\n"
        "try:\n"
        "    braver.io.read_log(sys.argv[1])\n"
        "except ValueError as e:\n"
        "    print(e)\n"
        "n = sum(1 for _ in braver.io.iter_log(sys.argv[1]))\n"
        "print(n)\n"
    )
    r = subprocess.run([sys.executable, "-c", script, str(bomb)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    refused, streamed = r.stdout.strip().splitlines()
    assert refused == (f"{bomb}: the log holds more than 1000000 messages (max_messages), which "
                       "read_log keeps in memory: read it a message at a time with braver.io.iter_log(path)")
    # Streamed, every message of every chunk is read in the memory of one chunk.
    assert int(streamed) == 1_200_000
