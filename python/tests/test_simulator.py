"""The step-wise simulator: the same flight as `simulate`, a step at a time, open or closed loop."""

import math

import numpy as np
import pytest

import braver
from conftest import ctrl_c_stops_it


def test_run_is_the_flight_simulate_flies():
    sim = braver.Simulator()
    stepped = sim.run(5.0)
    whole = braver.simulate(duration_s=5.0)
    for key, values in whole.items():
        if isinstance(values, np.ndarray):
            np.testing.assert_array_equal(stepped[key], values, err_msg=key)
    assert sim.time_s == 5.0 and sim.steps_taken == 5000
    # Stepping on continues the same flight.
    more = sim.run(1.0)
    assert more["t_s"][0] == 5.0 and len(more["t_s"]) == 100


def test_open_loop_at_trim_stays_trimmed_and_reset_starts_over():
    sim = braver.Simulator(bank_deg=0.0, pitch_deg=0.0, turbulence_w20_mps=0.0, sensors=False)
    start = sim.state
    trim = sim.trim_controls
    sim.step(1000, controls=trim)
    s = sim.state
    assert sim.time_s == 1.0
    assert sim.controls == trim
    # Trimmed level flight: 7 m forward, no climb, no rotation (to the trim's tolerance).
    assert s["pos_ned_m"][0] - start["pos_ned_m"][0] == pytest.approx(7.0, abs=0.01)
    assert abs(s["pos_ned_m"][2] - start["pos_ned_m"][2]) < 1e-3
    assert max(abs(w) for w in s["omega_body_radps"]) < 1e-4
    # Full throttle climbs away from the trim; the surfaces left out of controls stay at trim.
    sim.step(2000, controls={"throttle": 1.0})
    assert sim.controls == {**trim, "throttle": 1.0}
    assert sim.state["pos_ned_m"][2] < s["pos_ned_m"][2] - 0.5
    sim.reset()
    assert sim.time_s == 0.0 and sim.state == start
    # The Euler angles by name, and as euler_rad in the paper's order (yaw, pitch, roll).
    assert (start["yaw_rad"], start["pitch_rad"], start["roll_rad"]) == start["euler_rad"]


def test_set_state_round_trips_and_normalises():
    sim = braver.Simulator()
    s = sim.state
    s["pos_ned_m"] = (10.0, -5.0, -80.0)
    s["q_body_to_ned_wxyz"] = tuple(2.0 * x for x in s["q_body_to_ned_wxyz"])
    sim.set_state(s)
    got = sim.state
    assert got["pos_ned_m"] == (10.0, -5.0, -80.0)
    assert math.fsum(x * x for x in got["q_body_to_ned_wxyz"]) == pytest.approx(1.0, abs=1e-12)
    sim.step(10)
    assert sim.state["pos_ned_m"][2] < -79.0


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda s: s.step(0), "n must be"),
        (lambda s: s.step(10**11), "n must be"),
        (lambda s: s.step(1, controls={"aileron_rad": 0.0, "elevatr_rad": 0.0}), "^controls has no key elevatr_rad;"),
        (lambda s: s.step(1, controls={**s.trim_controls, "throttle": float("nan")}), "controls"),
        (lambda s: s.step(1, controls={**s.trim_controls, "aileron_rad": 3.0}), "controls"),
        (lambda s: s.run(float("nan")), "duration_s"),
        (lambda s: s.run(1e7), "duration_s"),
        (lambda s: s.set_state({**s.state, "pos_ned_m": (0.0, float("nan"), 0.0)}), "state"),
        (lambda s: s.set_state({**s.state, "q_body_to_ned_wxyz": (0.0, 0.0, 0.0, 0.0)}), "state"),
        (lambda s: s.set_state({"pos_ned_m": (0.0, 0.0, 0.0)}), "q_body_to_ned_wxyz"),
    ],
)
def test_bad_arguments_are_named(call, name):
    sim = braver.Simulator()
    with pytest.raises(ValueError, match=name):
        call(sim)


def test_a_control_of_the_wrong_type_is_named():
    sim = braver.Simulator()
    with pytest.raises(TypeError, match=r'^controls\["rudder_rad"\] must be a number, got str$'):
        sim.step(1, controls={**sim.trim_controls, "rudder_rad": "x"})


def test_bad_construction_is_named_as_simulate_names_it():
    with pytest.raises(ValueError, match="bank_deg"):
        braver.Simulator(bank_deg=float("nan"))
    with pytest.raises(ValueError, match="pilot"):
        braver.Simulator(pilot="autopilot")


def test_ctrl_c_stops_a_long_run():
    sim = braver.Simulator()
    with ctrl_c_stops_it():
        sim.run(3600.0)
    assert 0.0 < sim.time_s < 3600.0


@pytest.mark.parametrize("name", ["gust", "attitude-steps"])
def test_a_scenario_stepped_is_the_flight_simulate_flies(name):
    sim = braver.Simulator(scenario=name)
    stepped = sim.run()
    whole = braver.simulate(scenario=name)
    duration = next(s["duration_s"] for s in braver.scenarios() if s["name"] == name)
    assert sim.time_s == pytest.approx(duration, abs=1e-9)
    for key, values in whole.items():
        if isinstance(values, np.ndarray):
            np.testing.assert_array_equal(stepped[key], values, err_msg=key)


def test_a_scenario_file_and_its_seed():
    text = next(s["toml"] for s in braver.scenarios() if s["name"] == "cruise")
    import pathlib
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        path = pathlib.Path(d) / "cruise.toml"
        path.write_text(text)
        from_file = braver.Simulator(scenario=str(path)).run(2.0)
        by_name = braver.Simulator(scenario="cruise").run(2.0)
        reseeded = braver.Simulator(scenario="cruise", seed=99).run(2.0)
        # The seed replaces the scenario's own in both front ends alike.
        np.testing.assert_array_equal(
            reseeded["wind_n_mps"], braver.simulate(scenario="cruise", seed=99)["wind_n_mps"][:200]
        )
    np.testing.assert_array_equal(from_file["north_m"], by_name["north_m"])
    assert not np.array_equal(reseeded["wind_n_mps"], by_name["wind_n_mps"])


def test_keywords_change_a_scenario_and_a_bad_name_or_keyword_is_refused():
    # The bank keyword replaces the scenario's initial bank and nothing else.
    banked = braver.Simulator(scenario="gust", bank_deg=5.0)
    assert banked.state["euler_rad"][2] == pytest.approx(np.radians(5.0), abs=1e-12)
    assert banked.run()["t_s"][-1] == pytest.approx(19.99)
    assert braver.Simulator(scenario="gust", bank_deg=None).state["euler_rad"][2] == pytest.approx(0.0, abs=1e-12)
    with pytest.raises(TypeError, match=r"^Simulator\(\) got an unexpected keyword argument 'bank'"):
        braver.Simulator(bank=5.0)
    with pytest.raises(TypeError, match=r"^bank_deg must be a number, got str"):
        braver.simulate(bank_deg="5")
    with pytest.raises(TypeError, match=r"^seed must be an int, got bool"):
        braver.simulate(seed=True)
    with pytest.raises(ValueError, match="scenario"):
        braver.Simulator(scenario="no-such-scenario")


def test_the_integrator_keyword_steps_with_adams_bashforth_3():
    # One evaluation of the loads a step instead of RK4's four: the main job's flight is the
    # RK4 one to within 0.012 m over its 30 s (0.0094 m measured; 0.0085 m while the estimator's
    # tilt correction walked as slowly as its heading's; 0.021 m with the barometer and
    # the strip-theory lateral derivatives, 0.0145 m before the barometer, 0.040 m while the
    # rudder still flew the attitude law's yaw row).
    rk4 = braver.simulate()
    ab3 = braver.simulate(integrator="adams-bashforth-3")
    pos = lambda r: np.column_stack([r["north_m"], r["east_m"], r["down_m"]])  # noqa: E731
    gap_m = np.max(np.linalg.norm(pos(rk4) - pos(ab3), axis=1))
    assert abs(gap_m - 0.0094) < 0.0005, gap_m
    stepped = braver.Simulator(integrator="adams-bashforth-3").run(30.0)
    np.testing.assert_array_equal(pos(stepped), pos(ab3))
    for bad in ("euler", ""):
        with pytest.raises(ValueError, match=r"^--integrator \(integrator\) must be rk4 or adams-bashforth-3, got"):
            braver.simulate(integrator=bad)
        with pytest.raises(ValueError, match=r"^--integrator \(integrator\) must be rk4 or adams-bashforth-3, got"):
            braver.Simulator(integrator=bad)


def test_gains_and_estimator_by_their_tables_names():
    # The keywords take the [gains] and [estimator] tables of braver fly's configuration, by
    # the same names and units; what they leave out keeps its default.
    turn = dict(duration_s=8.0, bank_deg=0.0, pitch_deg=0.0, heading_deg=90.0, turbulence_w20_mps=0.0,
                sensors=False)
    max_bank_deg = lambda r: np.degrees(np.max(np.abs(r["roll_rad"])))  # noqa: E731
    # The bank limit is flown: 22.9° under the default 25°, 10.0° under 10° (as tests/cli.rs;
    # 22.3° with the strip-theory lateral derivatives; 23.2° and 10.3° while the
    # natural-damping law damped the turn's own rates).
    assert abs(max_bank_deg(braver.simulate(**turn)) - 22.94) < 0.05
    limited = braver.simulate(**turn, gains={"bank_limit_deg": 10.0})
    assert abs(max_bank_deg(limited) - 10.00) < 0.05
    np.testing.assert_array_equal(
        braver.Simulator(**{k: v for k, v in turn.items() if k != "duration_s"},
                         gains={"bank_limit_deg": 10.0}).run(8.0)["roll_rad"],
        limited["roll_rad"])
    # The paper's law flies its own attitude gains (9, 4.8) unless others are given.
    paper = braver.simulate(duration_s=3.0, gains={"attitude_law": "paper"})
    explicit = braver.simulate(duration_s=3.0, gains={"attitude_law": "paper", "roll_ks1": 9, "pitch_ks1": 9.0})
    np.testing.assert_array_equal(paper["roll_rad"], explicit["roll_rad"])
    assert not np.array_equal(paper["roll_rad"], braver.simulate(duration_s=3.0)["roll_rad"])
    # A simulator says what it flies, by the same names: the law's own gains filled in.
    flown = braver.Simulator(gains={"attitude_law": "paper"}).gains
    assert flown["attitude_law"] == "paper"
    assert (flown["roll_ks1"], flown["roll_ks2"], flown["pitch_ks1"], flown["pitch_ks2"]) == (9.0, 4.8, 9.0, 4.8)
    assert flown["bank_limit_deg"] == pytest.approx(25.0, rel=1e-12)
    # Given back, they fly the same flight (to the degrees' round trip in the limits).
    again = braver.simulate(duration_s=3.0, gains=flown)
    np.testing.assert_allclose(again["roll_rad"], paper["roll_rad"], rtol=0, atol=1e-9)
    assert braver.Simulator(estimator={"gps_latency_s": 0.1}).estimator["gps_latency_s"] == 0.1
    assert braver.Simulator().estimator["fly_estimated_attitude"] is True
    # The estimator's switches: flying the raw AHRS attitude changes the flight.
    raw = braver.simulate(duration_s=3.0, estimator={"fly_estimated_attitude": False})
    assert not np.array_equal(raw["roll_rad"], braver.simulate(duration_s=3.0)["roll_rad"])
    np.testing.assert_array_equal(
        braver.simulate(duration_s=3.0, estimator={})["roll_rad"], braver.simulate(duration_s=3.0)["roll_rad"])


@pytest.mark.parametrize(
    "keyword, value, error, message",
    [
        ("gains", {"roll_ks": 1.0}, ValueError, "^gains.roll_ks: unknown field `roll_ks`"),
        ("gains", {"roll_ks1": "x"}, ValueError, "^gains.roll_ks1: invalid type: string"),
        ("gains", {"roll_ks1": float("nan")}, ValueError, "^gains.roll_ks1 must be finite, got NaN"),
        ("gains", {"roll_ks1": -9.0}, ValueError, r"^gains.roll_ks1: roll gains must be two numbers"),
        ("gains", {"bank_limit_deg": 1e9}, ValueError, r"^gains.bank_limit_deg: must be within 1..=60"),
        ("gains", {"attitude_law": "cancel"}, ValueError, "^gains.attitude_law: unknown variant `cancel`"),
        ("gains", {"roll_ks1": [1.0]}, TypeError, "^gains.roll_ks1 must be a number, a bool or a str"),
        ("gains", {1: 2.0}, TypeError, "^gains: the names must be str"),
        ("gains", [("roll_ks1", 9.0)], TypeError, r"^gains must be a dict of the \[gains\] table's names, got list"),
        ("estimator", {"gps_latency_s": 0.7}, ValueError, r"^estimator.gps_latency_s: must be within"),
        ("estimator", {"fly_estimated_attitude": 1.0}, ValueError, "^estimator.fly_estimated_attitude: invalid type"),
        ("estimator", "gps_latency_s=0.1", TypeError, r"^estimator must be a dict"),
    ],
)
def test_bad_gains_and_estimator_are_named(keyword, value, error, message):
    with pytest.raises(error, match=message):
        braver.simulate(duration_s=1.0, **{keyword: value})
    with pytest.raises(error, match=message):
        braver.Simulator(**{keyword: value})


def test_gains_and_estimator_replace_a_scenarios_own():
    s = braver.Simulator(scenario="gust", gains={"roll_ks1": 50.0}, estimator={"gps_latency_s": 0.1})
    assert s.gains["roll_ks1"] == 50.0
    assert s.estimator["gps_latency_s"] == 0.1
    # paper-fig5 flies the paper's law: gains without attitude_law take the default law.
    assert braver.Simulator(scenario="paper-fig5").gains["attitude_law"] == "paper"
    assert braver.Simulator(scenario="paper-fig5", gains={}).gains["attitude_law"] == "natural-damping"
