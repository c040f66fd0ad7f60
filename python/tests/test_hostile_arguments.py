"""The hostile-argument sweep of every entry point of the ``braver`` package: each row is one
call with a wrong type, a value out of range or a contradiction, and the error it must raise,
whose message names the argument (and the value, or its type). No row may panic, abort, hang,
return quietly or raise an error that names nothing (``must be real number, not str``).

The keyword options of ``simulate`` and ``Simulator`` have their own table in
``test_flight_options.py``, the missions theirs in ``test_mission.py``; Ctrl-C while a FIFO
waits for its writer is in ``test_interrupts.py``."""

import os

import numpy as np
import pytest

import braver
import braver.paper
from braver import _braver

NAN = float("nan")
ROLL = 1 << 13  # the CHR-6dm mask bit of channel 2, roll


def _nav_pvt(**fields):
    """A NAV-PVT dict of a 3D fix on 29 September 2014, with `fields` changed."""
    payload = bytes(92)
    body = b"\x01\x07" + len(payload).to_bytes(2, "little") + payload
    a = b = 0
    for x in body:
        a = (a + x) & 0xFF
        b = (b + a) & 0xFF
    m = braver.io.parse(b"\xb5\x62" + body + bytes([a, b]), "ubx")["messages"][0]
    m.update(year=2014, month=9, day=29, hour=12, fix_type=3, lat_deg=25.65, lon_deg=-100.29)
    m.update(fields)
    return m


def _rmc(**fields):
    m = {"type": "Rmc", "talker": "GP", "utc_time_ms": 45_296_000, "valid": True,
         "lat_deg": 47.5, "lon_deg": 8.25, "speed_mps": 5.0, "course_deg": 45.0,
         "date": {"year": 2026, "month": 12, "day": 15}, "mag_var_deg": None, "mode": "A"}
    m.update(fields)
    return m


def _gga(**fields):
    m = {"type": "Gga", "talker": "GN", "utc_time_ms": 1000, "lat_deg": 47.5, "lon_deg": 8.25,
         "quality": 1, "num_sv": 8, "hdop": 1.0, "alt_msl_m": 500.0, "geoid_sep_m": 48.0,
         "diff_age_s": None, "diff_station": None}
    m.update(fields)
    return m


def _gsa(**fields):
    m = {"type": "Gsa", "talker": "GP", "op_mode": "A", "nav_mode": 3, "sv_ids": [None] * 12,
         "pdop": 1.5, "hdop": 1.0, "vdop": 1.2, "system_id": None}
    m.update(fields)
    return m


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """A short flight's log, the same log twice in one file, and an airframe file."""
    d = tmp_path_factory.mktemp("sweep")
    log = d / "flight.mcap"
    braver.simulate(duration_s=1.0, log_path=str(log))
    twice = d / "twice.mcap"
    twice.write_bytes(log.read_bytes() * 2)
    plane = d / "plane.toml"
    plane.write_text(braver.BRAVER_TOML)
    return {"log": str(log), "twice": str(twice), "plane": str(plane), "dir": d}


SOS = [[1.0, 0.0, 0.0, 1.0, 0.0, 0.0]]
STATE = {"pos_ned_m": [0.0, 0.0, -50.0], "vel_body_mps": [7.0, 0.0, 0.0],
         "q_body_to_ned_wxyz": [1.0, 0.0, 0.0, 0.0], "omega_body_radps": [0.0, 0.0, 0.0],
         "rotor_speed_radps": 500.0}
CONTROLS = {"aileron_rad": 0.0, "elevator_rad": 0.0, "rudder_rad": 0.0, "throttle": 0.5}

# (id, call, error, message): the call gets the fixture's files; the message is a regular
# expression the error's text must match from its start.
CASES = [
    # braver.Aircraft
    ("Aircraft(path=int)", lambda f: braver.Aircraft(5), TypeError,
     r"path must be a path \(str or os\.PathLike\), got int$"),
    ("derivatives_at(str)", lambda f: braver.Aircraft().derivatives_at("7"), TypeError,
     r"airspeed_mps must be a number, got str$"),
    ("trim(flight_path_rad=str)", lambda f: braver.Aircraft().trim(7.0, "up"), TypeError,
     r"flight_path_rad must be a number, got str$"),
    ("modes(None)", lambda f: braver.Aircraft().modes(None), TypeError,
     r"airspeed_mps must be a number, got NoneType$"),
    ("linearize(list)", lambda f: braver.Aircraft().linearize([7.0]), TypeError,
     r"airspeed_mps must be a number, got list$"),
    ("surface_moment_per_rad(nan)", lambda f: braver.Aircraft().surface_moment_per_rad(NAN),
     ValueError, r"dynamic_pressure_pa must be within 0\.\.=10000 Pa, got NaN$"),
    ("surface_moment_per_rad(1e308)", lambda f: braver.Aircraft().surface_moment_per_rad(1e308),
     ValueError, r"dynamic_pressure_pa must be within 0\.\.=10000 Pa, got 1e308$"),
    ("surface_moment_per_rad(str)", lambda f: braver.Aircraft().surface_moment_per_rad("1"),
     TypeError, r"dynamic_pressure_pa must be a number, got str$"),
    ("handling_qualities(str)", lambda f: braver.Aircraft().handling_qualities("7"), TypeError,
     r"airspeeds_mps must be a number or a sequence of numbers, got str$"),
    ("handling_qualities([7, str])", lambda f: braver.Aircraft().handling_qualities([7, "x"]),
     TypeError, r"airspeeds_mps\[1\] must be a number, got str$"),
    ("handling_qualities(phase=int)", lambda f: braver.Aircraft().handling_qualities(7, phase=1),
     TypeError, r"phase must be a str, got int$"),
    # braver.control
    ("margins(num=str)", lambda f: braver.control.margins("1", [1, 1]), TypeError,
     r"num must be a sequence of numbers, got str$"),
    ("margins(num=[1, str])", lambda f: braver.control.margins([1, "a"], [1, 1]), TypeError,
     r"num\[1\] must be a number, got str$"),
    ("margins(den=range(1e12))", lambda f: braver.control.margins([1], range(10**12)), ValueError,
     r"den must hold at most 10000000 numbers, got 1000000000000$"),
    ("bode(omega=str)", lambda f: braver.control.bode([1], [1, 1], "w"), TypeError,
     r"omega_radps must be a sequence of numbers, got str$"),
    ("discretize(rate_hz=str)", lambda f: braver.control.discretize([1], [1, 1], "100"), TypeError,
     r"rate_hz must be a number, got str$"),
    ("discretize(method=int)", lambda f: braver.control.discretize([1], [1, 1], 100.0, 3), TypeError,
     r"method must be a str, got int$"),
    ("discretize(method=euler)", lambda f: braver.control.discretize([1], [1, 1], 100.0, "euler"),
     ValueError, r"method must be 'tustin', 'zoh' or 'matched', got \"euler\"$"),
    ("discretize(prewarp=str)",
     lambda f: braver.control.discretize([1], [1, 1], 100.0, "tustin", prewarp_radps="x"),
     TypeError, r"prewarp_radps must be a number, got str$"),
    ("sosfilt(sos=str)", lambda f: braver.control.sosfilt("x", [1.0]), TypeError,
     r"sos must be rows of 6 numbers, got str$"),
    ("sosfilt(sos row of 5)", lambda f: braver.control.sosfilt([[1, 0, 0, 1, 0]], [1.0]), ValueError,
     r"sos\[0\] must be 6 numbers \(b0 b1 b2 a0 a1 a2\), got 5$"),
    ("sosfilt(x=str)", lambda f: braver.control.sosfilt(SOS, "abc"), TypeError,
     r"x must be a sequence of numbers, got str$"),
    ("sosfilt(min=str)", lambda f: braver.control.sosfilt(SOS, [1.0], min="a"), TypeError,
     r"min must be a number, got str$"),
    ("sosfilt(anti_windup=int)", lambda f: braver.control.sosfilt(SOS, [1.0], anti_windup=1),
     TypeError, r"anti_windup must be a bool, got int$"),
    ("butter_lowpass(order=-1)", lambda f: braver.control.butter_lowpass(-1, 10.0, 100.0),
     ValueError, r"order must be zero or more, got -1$"),
    ("butter_lowpass(order=float)", lambda f: braver.control.butter_lowpass(2.0, 10.0, 100.0),
     TypeError, r"order must be an integer, got float$"),
    ("butter_lowpass(rate_hz=1e308)", lambda f: braver.control.butter_lowpass(2, 10.0, 1e308),
     ValueError, r"rate_hz \(sample rate, Hz\): 1e308 Hz is above 1e9 Hz$"),
    ("butter_lowpass(cutoff=str)", lambda f: braver.control.butter_lowpass(2, "10", 100.0),
     TypeError, r"cutoff_hz must be a number, got str$"),
    ("range_loop(str)", lambda f: braver.control.range_loop("0.7"), TypeError,
     r"mass_kg must be a number, got str$"),
    ("range_loop(nan)", lambda f: braver.control.range_loop(NAN), ValueError,
     r"mass_kg must be within \[0\.01, 150\] kg \(a small airplane\), got NaN$"),
    ("range_discrete_margins(rate=str)", lambda f: braver.control.range_discrete_margins(0.7, "100"),
     TypeError, r"rate_hz must be a number, got str$"),
    ("RangeController(rate=str)", lambda f: braver.control.RangeController("100", 8.0), TypeError,
     r"rate_hz must be a number, got str$"),
    ("RangeController(anti_windup=str)",
     lambda f: braver.control.RangeController(100.0, 8.0, anti_windup="yes"), TypeError,
     r"anti_windup must be a bool, got str$"),
    ("RangeController.step(str)", lambda f: braver.control.RangeController(100.0, 8.0).step("a", 1.0),
     TypeError, r"range_ref_m must be a number, got str$"),
    # braver.io
    ("parse(data=str)", lambda f: braver.io.parse("abc", "ubx"), TypeError,
     r"data must be bytes, got str$"),
    ("parse(protocol=int)", lambda f: braver.io.parse(b"", 5), TypeError,
     r"protocol must be a str, got int$"),
    ("parse(protocol=xyz)", lambda f: braver.io.parse(b"", "xyz"), ValueError,
     r"protocol must be ubx, nmea, gps, chr6dm, sbus or crsf, got \"xyz\"$"),
    ("parse(chunk=-1)", lambda f: braver.io.parse(b"", "ubx", chunk=-1), ValueError,
     r"chunk must be zero or more, got -1$"),
    ("encode_ubx(list)", lambda f: braver.io.encode_ubx([1]), TypeError,
     r"message must be a dict, got list$"),
    ("encode_ubx(lat 1e308)", lambda f: braver.io.encode_ubx(_nav_pvt(lat_deg=1e308)), ValueError,
     r"message\.lat_deg must be a finite value whose count of DEG_1E7 fits the field's i32, got 1e308$"),
    ("encode_ubx(month 13)", lambda f: braver.io.encode_ubx(_nav_pvt(month=13)), ValueError,
     r"message\.month must be a month within 1\.\.=12, got 13$"),
    ("encode_ubx(second 61)", lambda f: braver.io.encode_ubx(_nav_pvt(sec=61)), ValueError,
     r"message\.sec must be a second within 0\.\.=60 \(60: a leap second\), got 61$"),
    ("encode_ubx(fix type 99)", lambda f: braver.io.encode_ubx(_nav_pvt(fix_type=99)), ValueError,
     r"message\.fix_type must be a fix type within 0\.\.=5 .*, got 99$"),
    ("encode_ubx(31 February)", lambda f: braver.io.encode_ubx(_nav_pvt(month=2, day=31)), ValueError,
     r"message\.day must be a day of its month .*, got 31$"),
    ("encode_nmea(speed 1e308)", lambda f: braver.io.encode_nmea(_rmc(speed_mps=1e308)), ValueError,
     r"NMEA field speed_mps is out of range$"),
    ("encode_nmea(31 February)",
     lambda f: braver.io.encode_nmea(_rmc(date={"year": 2026, "month": 2, "day": 31})), ValueError,
     r"NMEA field date is out of range$"),
    ("encode_nmea(23:59:60 on 15 December)", lambda f: braver.io.encode_nmea(_rmc(utc_time_ms=86_400_000)),
     ValueError, r"NMEA field utc_time_ms is out of range$"),
    ("encode_nmea(quality 10)", lambda f: braver.io.encode_nmea(_gga(quality=10)), ValueError,
     r"NMEA field quality is out of range$"),
    ("encode_nmea(system_id 99)", lambda f: braver.io.encode_nmea(_gsa(system_id=99)), ValueError,
     r"NMEA field system_id is out of range$"),
    ("encode_chr6dm(SI against raw)",
     lambda f: braver.io.encode_chr6dm({"type": "SensorData", "mask": ROLL, "raw": [0] * 15, "roll_rad": 0.5}),
     ValueError, r"message: roll_rad = 0\.5 is not what raw\[2\] = 0 gives \(0\)"),
    ("encode_chr6dm(SI off the mask)",
     lambda f: braver.io.encode_chr6dm({"type": "SensorData", "mask": ROLL, "pitch_rad": 0.5}),
     ValueError, r"message: pitch_rad is given but its channel is not in mask"),
    ("encode_chr6dm(SI past the counts)",
     lambda f: braver.io.encode_chr6dm({"type": "SensorData", "mask": ROLL, "roll_rad": 1e308}),
     ValueError, r"message: roll_rad = 1e308 is past what the channel's i16 counts carry"),
    ("ubx_startup_config(has_pvt=int)", lambda f: braver.io.ubx_startup_config(200, has_pvt=1),
     TypeError, r"has_pvt must be a bool, got int$"),
    ("chr6dm_startup_commands(rate=str)", lambda f: braver.io.chr6dm_startup_commands(14, "100"),
     TypeError, r"rate_hz must be a number, got str$"),
    ("write_log(path=int)", lambda f: braver.io.write_log(5, []), TypeError,
     r"path must be a path \(str or os\.PathLike\), got int$"),
    ("write_log(records=str)", lambda f: braver.io.write_log(str(f["dir"] / "w.mcap"), "abc"), TypeError,
     r"records must be a list of record dicts, got str$"),
    ("write_log(records[0]=bad kind)",
     lambda f: braver.io.write_log(str(f["dir"] / "w.mcap"), [{"kind": "nope"}]), ValueError,
     r"records\[0\]: unknown variant `nope`"),
    ("write_log(compress=int)", lambda f: braver.io.write_log(str(f["dir"] / "w.mcap"), [], compress=1),
     TypeError, r"compress must be a bool, got int$"),
    ("write_log(chunk_interval_ms=-5)",
     lambda f: braver.io.write_log(str(f["dir"] / "w.mcap"), [], chunk_interval_ms=-5), ValueError,
     r"chunk_interval_ms must be zero or more, got -5$"),
    ("read_log(path=int)", lambda f: braver.io.read_log(5), TypeError,
     r"path must be a path \(str or os\.PathLike\), got int$"),
    ("read_log(max_messages=-1)", lambda f: braver.io.read_log(f["log"], max_messages=-1), ValueError,
     r"max_messages must be zero or more, got -1$"),
    ("read_log(more than max_messages)", lambda f: braver.io.read_log(f["log"], max_messages=10),
     ValueError, r".*flight\.mcap: the log holds more than 10 messages \(max_messages\).*iter_log"),
    ("iter_log(path=list)", lambda f: braver.io.iter_log([f["log"]]), TypeError,
     r"path must be a path \(str or os\.PathLike\), got list$"),
    ("ms4525_decode(data=str)", lambda f: braver.io.ms4525_decode("ab"), TypeError,
     r"data must be bytes, got str$"),
    ("ms4525_decode(type_b=int)", lambda f: braver.io.ms4525_decode(b"\0\0\0\0", type_b=1), TypeError,
     r"type_b must be a bool, got int$"),
    ("true_airspeed_mps(temp 1e308)", lambda f: braver.io.true_airspeed_mps(100.0, 101325.0, 1e308),
     ValueError, r"temp_k must be a temperature within 100\.\.=500 K, got 1e308$"),
    ("true_airspeed_mps(dp=str)", lambda f: braver.io.true_airspeed_mps("1", 101325.0, 288.15),
     TypeError, r"dp_pa must be a number, got str$"),
    # simulate, replay, scenario
    ("simulate(scenario=int)", lambda f: braver.simulate(5), TypeError,
     r"scenario must be a str, got int$"),
    ("simulate(log_path=int)", lambda f: braver.simulate(log_path=5), TypeError,
     r"log_path must be a path \(str or os\.PathLike\), got int$"),
    ("simulate(airframe=int)", lambda f: braver.simulate(airframe=5), TypeError,
     r"airframe must be a path \(str or os\.PathLike\), got int$"),
    ("simulate(log_path=airframe)", lambda f: braver.simulate(airframe=f["plane"], log_path=f["plane"]),
     ValueError, r"log_path \".*plane\.toml\" is the same file as airframe: writing it would destroy the input$"),
    ("replay(log_path=int)", lambda f: braver.replay(5), TypeError,
     r"log_path must be a path \(str or os\.PathLike\), got int$"),
    ("replay(airspeed=str)", lambda f: braver.replay(f["log"], airspeed_mps="7"), TypeError,
     r"airspeed_mps must be a number, got str$"),
    ("replay(roll_gains=[1])", lambda f: braver.replay(f["log"], roll_gains=[1.0]), ValueError,
     r"roll_gains must be two gains \(k_s1, k_s2\), got 1$"),
    ("replay(pitch_gains=str)", lambda f: braver.replay(f["log"], pitch_gains="ab"), TypeError,
     r"pitch_gains must be a sequence of two gains \(k_s1, k_s2\), got str$"),
    ("replay(two logs in one file)", lambda f: braver.replay(f["twice"]), ValueError,
     r".*twice\.mcap: bytes follow the log's end at byte \d+, starting with the MCAP magic of another log"),
    ("scenario(int)", lambda f: braver.scenario(5), TypeError, r"name must be a str, got int$"),
    # braver.Simulator
    ("Simulator.step(n=str)", lambda f: braver.Simulator().step("1"), TypeError,
     r"n must be an integer, got str$"),
    ("Simulator.step(n=0)", lambda f: braver.Simulator().step(0), ValueError,
     r"n must be within 1\.\.=10000000 physics steps, got 0$"),
    ("Simulator.step(n=-1)", lambda f: braver.Simulator().step(-1), ValueError,
     r"n must be zero or more, got -1$"),
    ("Simulator.step(controls=list)", lambda f: braver.Simulator().step(1, controls=[1]), TypeError,
     r"controls must be a dict, got list$"),
    ("Simulator.step(controls[throttle]=str)",
     lambda f: braver.Simulator().step(1, controls={**CONTROLS, "throttle": "x"}), TypeError,
     r"controls\[\"throttle\"\] must be a number, got str$"),
    ("Simulator.run(duration=str)", lambda f: braver.Simulator().run("1"), TypeError,
     r"duration_s must be a number, got str$"),
    ("Simulator.set_state(int)", lambda f: braver.Simulator().set_state(5), TypeError,
     r"state must be a dict, got int$"),
    ("Simulator.set_state(pos of 2)",
     lambda f: braver.Simulator().set_state({**STATE, "pos_ned_m": [0.0, 0.0]}), ValueError,
     r"state\[\"pos_ned_m\"\] must be three numbers north, east, down, got 2$"),
    ("Simulator.set_state(pos[1]=str)",
     lambda f: braver.Simulator().set_state({**STATE, "pos_ned_m": [0.0, "a", 0.0]}), TypeError,
     r"state\[\"pos_ned_m\"\]\[1\] must be a number, got str$"),
    ("Simulator.set_state(q of 3)",
     lambda f: braver.Simulator().set_state({**STATE, "q_body_to_ned_wxyz": (1.0, 0.0, 0.0)}), ValueError,
     r"state\[\"q_body_to_ned_wxyz\"\] must be four numbers w, x, y, z, got 3$"),
    ("Simulator.set_state(rotor=str)",
     lambda f: braver.Simulator().set_state({**STATE, "rotor_speed_radps": "fast"}), TypeError,
     r"state\[\"rotor_speed_radps\"\] must be a number, got str$"),
    ("Simulator.range_reference_m(str)", lambda f: braver.Simulator().range_reference_m("1"), TypeError,
     r"t_s must be a number, got str$"),
    # braver.paper
    ("paper.linear_fig5(mass=nan)", lambda f: braver.paper.linear_fig5(mass_kg=NAN), ValueError,
     r"mass_kg must be within 0\.01\.\.=100 kg, got nan$"),
    ("paper.linear_fig5(rate=str)", lambda f: braver.paper.linear_fig5(rate_hz="x"), TypeError,
     r"rate_hz must be a number, got str$"),
    ("paper.linear_fig5(duration=1e308)", lambda f: braver.paper.linear_fig5(duration_s=1e308),
     ValueError, r"duration_s must be within 0\.\.=2000 s, got 1e\+308$"),
]


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_a_hostile_argument_is_refused_by_name(case, files):
    _, call, error, message = case
    with pytest.raises(error, match="^" + message):
        call(files)


def test_vectors_are_any_sequence_of_numbers():
    sim = braver.Simulator()
    # Lists, tuples and numpy arrays of any numeric dtype are vectors.
    sim.set_state({**STATE, "pos_ned_m": np.array([0, 0, -50]), "vel_body_mps": (7, 0, 0)})
    assert sim.state["pos_ned_m"] == (0.0, 0.0, -50.0)
    assert sim.state["vel_body_mps"] == (7.0, 0.0, 0.0)
    a = braver.simulate(duration_s=1.0, wind_ned_mps=[1, 0, 0])
    b = braver.simulate(duration_s=1.0, wind_ned_mps=np.array([1.0, 0.0, 0.0]))
    assert (a["down_m"] == b["down_m"]).all()
    r = braver.control.margins(np.array([1], dtype=np.int32), (1, 2, 1))
    assert r["closed_loop_stable"]


def test_concatenated_logs_are_reported_by_read_log_and_iter_log(files):
    one = braver.io.read_log(files["log"])
    assert one["complete"] and one["stopped_by"] is None
    two = braver.io.read_log(files["twice"])
    # The first log whole, and the second reported where it starts.
    assert len(two["messages"]) == len(one["messages"])
    assert not two["complete"]
    start = os.path.getsize(files["log"])
    assert two["stopped_by"] == (f"bytes follow the log's end at byte {start}, starting with the MCAP "
                                 "magic of another log: one file holds one log (are two logs concatenated?)")
    it = braver.io.iter_log(files["twice"])
    assert it.stopped_by is None and it.messages == 0
    streamed = list(it)
    assert streamed == one["messages"]
    assert it.messages == len(one["messages"]) and it.stopped_by == two["stopped_by"]


def test_iter_log_streams_what_read_log_holds(files):
    it = braver.io.iter_log(files["log"])
    assert iter(it) is it
    topics = {m["topic"] for m in it}
    assert it.complete and "/state" in topics


def _executor(result):
    class Future:
        def result(self):
            return result

    class Executor:
        def submit(self, *args, **kwargs):
            return Future()

    return Executor()


@pytest.mark.parametrize("drop, message", [
    (lambda c: c.pop("success"), r"^the executor's result for runs 0\.\.2 has no 'success' column$"),
    (lambda c: c.update(success=np.array([], dtype=bool)),
     r"^the executor's result for runs 0\.\.2: column 'success' has 0 rows, not 2$"),
])
def test_monte_carlo_refuses_an_executors_results_without_success(drop, message):
    good = _braver._monte_carlo_range("upset-recovery", False, [], 1, 0, 2, None, None, None)
    assert len(good["success"]) == 2
    drop(good)
    with pytest.raises(ValueError, match=message):
        braver.monte_carlo("upset-recovery", n=2, executor=_executor(good), chunk_size=2)
