"""The simulator through Python, and the plots."""

import math

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

import braver
from conftest import ctrl_c_stops_it
import braver.plot


def test_simulate_recovers_from_the_upset():
    # On the white-noise sensors: a test of the controller. On the realistic ones the CHR-6dm's
    # filter leans during the upset (its accelerometers see lift, not gravity) and the level
    # hold keeps up to 6.0° of true bank after 3 s (measured), decaying with its 10 s constant.
    r = braver.simulate(duration_s=8.0, turbulence_w20_mps=0.0, pilot="level", sensor_model="white")
    t = r["t_s"]
    assert len(t) == 800 and np.all(np.diff(t) > 0)
    assert r["roll_rad"][0] == pytest.approx(math.radians(30.0))
    late = t >= 3.0
    assert np.max(np.abs(r["roll_rad"][late])) < math.radians(2.0)
    # Every column has one value per sample.
    assert all(len(v) == len(t) for v in r.values() if isinstance(v, np.ndarray))


def test_sensor_path_estimate_follows_the_truth():
    r = braver.simulate(duration_s=10.0, sensor_model="white")
    err = np.degrees(r["est_roll_rad"] - r["roll_rad"])
    # The controller flies the AHRS attitude corrected by the estimator, which is tuned for the
    # realistic sensors (it compensates a 0.15 s GPS latency the white model does not have):
    # through the upset on white noise its correction errs, 1.03° rms over 10 s (measured,
    # seed 1; 1.12° with the strip-theory lateral derivatives; it was under 1° raw), 0.70°
    # after the first 3 s (0.58° while the tilt correction walked as slowly as the heading's:
    # the white model has no lean to follow, so the faster walk only lets in more noise).
    assert np.sqrt(np.mean(err**2)) == pytest.approx(1.03, abs=0.05)
    assert np.sqrt(np.mean(err[r["t_s"] >= 3.0] ** 2)) == pytest.approx(0.70, abs=0.05)
    alt_err = r["est_altitude_m"] + r["down_m"]
    assert np.sqrt(np.mean(alt_err**2)) < 2.0
    truth = braver.simulate(duration_s=10.0, sensors=False)
    np.testing.assert_array_equal(truth["est_roll_rad"], truth["roll_rad"])
    # The realistic CHR-6dm leans through the upset: 1.22° rms of roll error raw, 0.72° once
    # corrected by the estimator, as the controller flies it (measured, seed 1; 0.83° while the
    # tilt correction walked as slowly as the heading's and could not follow the lean).
    real = braver.simulate(duration_s=10.0)
    err = np.degrees(real["est_roll_rad"] - real["roll_rad"])
    assert np.sqrt(np.mean(err**2)) == pytest.approx(0.72, abs=0.05)


def test_flight_log_reads_in_the_official_mcap_reader(tmp_path):
    from mcap.reader import make_reader
    import json

    path = tmp_path / "flight.mcap"
    r = braver.simulate(duration_s=3.0, log_path=str(path))
    counts, schemas = {}, {}
    with open(path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            schemas[channel.topic] = (schema.name, schema.encoding, channel.message_encoding)
            if channel.topic == "/actuators":
                last_actuators = json.loads(message.data)
            if channel.topic == "/estimator":
                last_estimator = json.loads(message.data)
    cycles = len(r["t_s"])
    for topic in ("/state", "/attitude", "/controller", "/actuators", "/timing", "/raw/ahrs", "/estimator"):
        assert counts[topic] == cycles
    assert schemas["/estimator"] == ("braver.EstimatorState", "jsonschema", "json")
    assert len(last_estimator["variances"]) == 17 and min(last_estimator["variances"]) > 0.0
    assert last_estimator["wind_ne_mps"] == [r["est_wind_n_mps"][-1], r["est_wind_e_mps"][-1]]
    assert counts["/gps/fix"] == 15 and counts["/raw/airspeed"] == 30
    assert schemas["/gps/fix"] == ("foxglove.LocationFix", "jsonschema", "json")
    assert schemas["/attitude"][0] == "foxglove.PoseInFrame"
    # The log holds the same commands as the returned arrays.
    assert last_actuators["elevator_rad"] == r["elevator_rad"][-1]
    assert last_actuators["throttle"] == r["throttle"][-1]


def test_flight_log_is_stamped_with_the_wall_clock_and_reads_back_from_zero(tmp_path):
    from mcap.reader import make_reader
    import json
    import time

    path = tmp_path / "flight.mcap"
    before_ns = time.time_ns()
    r = braver.simulate(duration_s=3.0, log_path=str(path))
    after_ns = time.time_ns()
    with open(path, "rb") as f:
        reader = make_reader(f)
        (meta,) = [m for m in reader.iter_metadata() if m.name == "braver.time"]
        origin_ns = int(meta.metadata["log_time_origin_unix_ns"])
        states = [
            (message.log_time, message.publish_time, json.loads(message.data)["t_ns"])
            for _, _, message in reader.iter_messages(topics=["/state"])
        ]
    # The origin is the wall clock when the flight started: between the call and its return.
    assert before_ns <= origin_ns <= after_ns
    # Each message is stamped the origin plus its flight time, which the message keeps.
    assert len(states) == len(r["t_s"])
    for log_time, publish_time, t_ns in states:
        assert log_time == publish_time == origin_ns + t_ns
    assert states[0][2] == 0
    # Our readers give the flight's own time axis from 0, the same as the returned arrays.
    log = braver.io.read_log(str(path))
    assert log["log_time_origin_unix_ns"] == origin_ns
    t_state = [m["log_time_ns"] for m in log["messages"] if m["topic"] == "/state"]
    assert t_state == [t_ns for _, _, t_ns in states]
    np.testing.assert_allclose(np.array(t_state) * 1e-9, r["t_s"], rtol=0, atol=1e-9)
    # Replay reads the same time axis: the log flies again identically.
    same = braver.replay(str(path))
    assert same["first_difference_s"] is None
    np.testing.assert_array_equal(same["replayed_elevator_rad"], r["elevator_rad"])


def test_simulate_returns_the_wind_estimate():
    # 40 s of the main job in a 3 m/s wind blowing east, straight ahead after the upset.
    r = braver.simulate(duration_s=40.0, wind_ned_mps=(0.0, 3.0, 0.0))
    late = r["t_s"] >= 30.0
    east, north = np.mean(r["est_wind_e_mps"][late]), np.mean(r["est_wind_n_mps"][late])
    assert abs(east - 3.0) < 0.5 and abs(north) < 0.5, (north, east)
    white = braver.simulate(duration_s=1.0, sensor_model="white")
    assert np.all(np.isfinite(white["est_wind_e_mps"]))
    truth = braver.simulate(duration_s=1.0, sensors=False)
    assert np.all(np.isnan(truth["est_wind_e_mps"]))


def test_simulate_is_repeatable_and_seeded():
    a = braver.simulate(duration_s=3.0, seed=5)
    b = braver.simulate(duration_s=3.0, seed=5)
    c = braver.simulate(duration_s=3.0, seed=6)
    np.testing.assert_array_equal(a["down_m"], b["down_m"])
    assert not np.array_equal(a["wind_d_mps"], c["wind_d_mps"])


def test_simulate_rejects_bad_input():
    with pytest.raises(ValueError, match="pilot"):
        braver.simulate(pilot="autopilot")
    with pytest.raises(ValueError, match="stall"):
        braver.simulate(airspeed_mps=3.0)
    # A 10 Hz step flies open loop into the ground (as tests/cli.rs; it diverged while the
    # strip-theory roll damping put the roll mode at dt λ = −2.9, outside RK4's −2.785).
    with pytest.raises(RuntimeError, match="hit the ground at t = 3.70 s"):
        braver.simulate(physics_rate_hz=10, control_rate_hz=10, pilot="open-loop")


def test_flight_plot_has_four_time_panels_and_the_ground_track_with_the_yaw_unwrapped(tmp_path):
    r = braver.simulate(duration_s=40.0, pilot="loiter", sensors=False)
    fig = braver.plot.flight(r)
    assert len(fig.axes) == 5
    track = fig.axes[4].lines[0]
    np.testing.assert_array_equal(track.get_xdata(), r["east_m"])
    np.testing.assert_array_equal(track.get_ydata(), r["north_m"])
    # The loiter circles through +-180 deg of yaw: the drawn yaw has no jump of a turn.
    (yaw,) = [ln for ln in fig.axes[2].lines if ln.get_label() == "yaw"]
    assert np.max(np.abs(np.diff(r["yaw_rad"]))) > np.pi
    assert np.max(np.abs(np.diff(yaw.get_ydata()))) < 10.0
    path = tmp_path / "flight.png"
    fig.savefig(path)
    assert path.stat().st_size > 10_000


def test_bode_data_tips_are_labelled_on_the_curve(tmp_path):
    num, den = braver.control.range_loop(0.5)
    fig = braver.plot.bode(num, den, tips=[(4.21, "phase", -134.0), (0.913, "magnitude", None)])
    texts = [t.get_text() for a in fig.axes for t in a.texts]
    # The magnitude's tips on the upper axes, the phase's on the lower.
    assert texts == ["0.913 rad/s: 18.5 dB", "4.21 rad/s: -134 deg\n(paper -134)"]
    with pytest.raises(ValueError, match=r"tips\[0\]: the quantity must be"):
        braver.plot.bode(num, den, tips=[(1.0, "gain", None)])


def test_monte_carlo_plot_colours_each_run_by_its_outcome(tmp_path):
    runs = braver.monte_carlo("gust", n=4, dispersions={"mass": 0.1}, seed=1, progress=False)
    fig = braver.plot.monte_carlo(runs, "mass_scale", "hold_rms_altitude_error_m")
    points = sum(len(c.get_offsets()) for c in fig.axes[0].collections)
    assert points == 4
    fig.savefig(tmp_path / "mc.png")
    with pytest.raises(ValueError, match="x must be a column of the result, got 'mass'"):
        braver.plot.monte_carlo(runs, "mass", "flown_s")


def test_bode_plot_marks_every_crossover(tmp_path):
    num, den = braver.control.range_loop(0.5)
    fig = braver.plot.bode(num, den)
    lines = [ln for ln in fig.axes[0].lines if ln.get_linestyle() == ":"]
    m = braver.control.margins(num, den)
    assert len(lines) == len(m["gain_crossovers"]) + len(m["phase_crossovers"])
    # The paper's loop is conditionally stable: two phase crossovers.
    assert len(m["phase_crossovers"]) == 2
    fig.savefig(tmp_path / "bode.png")


def test_replay_reproduces_the_log_and_shows_a_gain_change(tmp_path):
    path = str(tmp_path / "flight.mcap")
    r = braver.simulate(duration_s=3.0, log_path=path)
    same = braver.replay(path)
    assert same["first_difference_s"] is None
    np.testing.assert_array_equal(same["replayed_elevator_rad"], r["elevator_rad"])
    stiffer = braver.replay(path, roll_gains=(20.0, 8.0))
    assert stiffer["first_difference_s"] == 0.0
    assert np.max(np.abs(stiffer["replayed_aileron_rad"] - stiffer["logged_aileron_rad"])) > 1e-3
    with pytest.raises(OSError):
        braver.replay(str(tmp_path / "missing.mcap"))


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"duration_s": 1e7}, "duration_s"),
        ({"duration_s": 1e308}, "duration_s"),
        ({"duration_s": float("nan")}, "duration_s"),
        ({"duration_s": -1.0}, "duration_s"),
        ({"climb_m": float("nan")}, "climb_m"),
        ({"climb_m": 1e308}, "climb_m"),
        ({"heading_deg": float("nan")}, "heading_deg"),
        ({"turbulence_w20_mps": -1.0}, "turbulence_w20_mps"),
        ({"turbulence_w20_mps": float("nan")}, "turbulence_w20_mps"),
        ({"bank_deg": 1e308}, "bank_deg"),
        ({"bank_deg": float("nan")}, "bank_deg"),
        ({"wind_ned_mps": (0.0, float("inf"), 0.0)}, "wind_ned_mps"),
        ({"control_rate_hz": 0}, "control_rate_hz"),
        ({"pilot": "auto"}, "pilot"),
        ({"mission": [{"north_m": float("nan"), "east_m": 0.0}]}, "mission"),
        ({"mission": [{"lat_deg": 0.0, "lon_deg": 1e308}]}, "mission"),
        ({"sensor_model": "gaussian"}, "sensor_model"),
        ({"sensor_model": ""}, "sensor_model"),
        ({"sensor_model": "WHITE"}, "sensor_model"),
    ],
)
def test_simulate_names_the_argument_out_of_bounds(kwargs, name):
    # The same bounds as `braver sim` (one check in the core, shared by both).
    with pytest.raises(ValueError, match=name):
        braver.simulate(**kwargs)


def test_simulate_wrong_types_name_the_argument():
    with pytest.raises(TypeError, match="duration_s"):
        braver.simulate(duration_s="long")
    with pytest.raises((TypeError, OverflowError), match="seed"):
        braver.simulate(seed=-1)
    with pytest.raises(TypeError, match="sensor_model"):
        braver.simulate(sensor_model=3)


def test_a_flight_with_other_gains_and_estimator_replays_with_them(tmp_path):
    path = str(tmp_path / "flight.mcap")
    gains = {"attitude_law": "paper", "bank_limit_deg": 10.0}
    estimator = {"fly_estimated_attitude": False, "gps_latency_s": 0.1}
    braver.simulate(duration_s=3.0, log_path=path, gains=gains, estimator=estimator)
    assert braver.replay(path, gains=gains, estimator=estimator)["first_difference_s"] is None
    # Either table left at its defaults, the commands differ from the first cycle on.
    assert braver.replay(path, gains=gains)["first_difference_s"] == 0.0
    assert braver.replay(path, estimator=estimator)["first_difference_s"] == 0.0
    with pytest.raises(ValueError, match="^gains.roll_ks9: unknown field"):
        braver.replay(path, gains={"roll_ks9": 1.0})


def test_replay_gains_are_checked_as_on_the_command_line(tmp_path):
    path = str(tmp_path / "flight.mcap")
    braver.simulate(duration_s=1.0, log_path=path)
    for gains in [(float("nan"), 4.8), (0.0, 0.0), (-9.0, -4.8)]:
        with pytest.raises(ValueError, match="roll_gains"):
            braver.replay(path, roll_gains=gains)


def test_ctrl_c_stops_a_long_simulation_with_keyboard_interrupt():
    # SIGINT to this process while an hour-long flight runs with the GIL released.
    with ctrl_c_stops_it():
        braver.simulate(duration_s=3600.0)
    # The module still works afterwards.
    assert len(braver.simulate(duration_s=0.5)["t_s"]) == 50


def test_replay_of_a_cut_log_says_so(tmp_path):
    path = tmp_path / "flight.mcap"
    # 10 s: about 9 000 messages, in chunks of at most 4 096.
    braver.simulate(duration_s=10.0, log_path=str(path))
    data = path.read_bytes()
    whole = braver.replay(str(path))
    assert whole["stopped_by"] is None
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) * 2 // 3])
    part = braver.replay(str(cut))
    assert part["stopped_by"] is not None
    assert 0 < len(part["t_s"]) < len(whole["t_s"])
    assert part["first_difference_s"] is None
    tiny = tmp_path / "tiny.mcap"
    tiny.write_bytes(data[:200])
    with pytest.raises(ValueError, match="cut short"):
        braver.replay(str(tiny))
