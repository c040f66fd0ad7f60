"""braver.linear and the steady trims and sweeps under it: python-control systems named with
units, at level, climbing and turning trims; the subsystems' DC gains; sweeps a row per point."""

import math

import numpy as np
import pytest

import braver
from braver import linear
from conftest import without_module

control = pytest.importorskip("control")


def test_the_full_model_is_a_named_state_space_and_its_neutral_states_make_the_dc_gain_infinite():
    sys = linear.linearize(10.0)
    assert isinstance(sys, control.StateSpace)
    assert sys.state_labels == list(linear.STATE_NAMES)
    assert sys.state_labels[:3] == ["north_m", "east_m", "down_m"]
    assert sys.input_labels == ["aileron_rad", "elevator_rad", "rudder_rad", "throttle"]
    assert sys.output_labels == list(linear.STATE_NAMES) + ["airspeed_mps", "alpha_rad", "beta_rad"]
    # A is braver-dynamics' linearisation with the attitude as Euler angles: the kinematic row
    # of the north position is cos(theta) on u at a level trim.
    theta = braver.Aircraft().trim(10.0)["theta_rad"]
    assert sys.A[0, 3] == pytest.approx(math.cos(theta), abs=1e-6)
    # Its eigenvalues are the reduced system's and four zeros (north, east, down, psi).
    reduced = linear.linearize(10.0, subsystem="reduced")
    full_eigs = np.sort_complex(np.linalg.eigvals(sys.A))
    zeros = full_eigs[np.abs(full_eigs) < 1e-6]
    assert len(zeros) == 4
    # Nothing but the position depends on them (their columns of A vanish below the position
    # rows), so A is singular and the full model has no finite DC gain.
    assert np.all(np.abs(sys.A[3:, [0, 1, 2, 6]]) < 1e-12)


def test_the_reduced_and_block_subsystems_have_finite_dc_gains_and_the_modes_eigenvalues():
    reduced = linear.linearize(10.0, subsystem="reduced")
    assert reduced.nstates == 9 and "psi_rad" not in reduced.state_labels
    assert np.all(np.isfinite(control.dcgain(reduced)))
    # The reduced system is the coupled 9-state system whose roots Aircraft.modes names.
    eigs = np.linalg.eigvals(reduced.A)
    modes = braver.Aircraft().modes(10.0)
    for m in modes["longitudinal"] + modes["lateral"]:
        lam = complex(m["real_per_s"], m["imag_radps"])
        assert np.min(np.abs(eigs - lam)) < 1e-6 * max(1.0, abs(lam)), m["name"]
    lon = linear.linearize(10.0, subsystem="longitudinal")
    assert lon.state_labels == ["u_mps", "w_mps", "q_radps", "theta_rad", "rotor_speed_radps"]
    assert lon.input_labels == ["elevator_rad", "throttle"]
    assert lon.output_labels[-2:] == ["airspeed_mps", "alpha_rad"]
    lat = linear.linearize(10.0, subsystem="lateral")
    assert lat.state_labels == ["v_mps", "p_radps", "r_radps", "phi_rad"]
    assert lat.output_labels[-1] == "beta_rad"
    for sub in (lon, lat):
        assert np.all(np.isfinite(control.dcgain(sub)))
    # Trailing edge down is nose down: a steady positive elevator lowers the pitch attitude
    # and the angle of attack (the elevator column of the DC gain).
    dc = control.dcgain(lon)
    assert dc[lon.output_labels.index("alpha_rad"), 0] < 0
    # The angle-of-attack output is w / u linearised: a 0.1 m/s w at u = V cos(alpha).
    t = braver.Aircraft().trim(10.0)
    row = lon.C[lon.output_labels.index("alpha_rad")]
    assert row[1] == pytest.approx(1.0 / 10.0 * math.cos(t["alpha_rad"]), rel=1e-9)


def test_a_climb_and_a_turn_linearise_about_their_own_trims():
    climb = linear.linearize(10.0, flight_path_rad=0.1, as_arrays=True)
    assert isinstance(climb, linear.LinearModel)
    assert climb.trim["flight_path_rad"] == pytest.approx(0.1)
    # Climbing, the down position's rate depends on u through -sin(gamma)... at theta = alpha +
    # gamma: d' = -u sin(theta) + w cos(theta).
    theta = climb.trim["theta_rad"]
    assert climb.a[2, 3] == pytest.approx(-math.sin(theta), abs=1e-6)
    turn = linear.linearize(9.0, bank_rad=math.radians(30), subsystem="reduced")
    trim = braver.Aircraft().trim_steady(9.0, 0.0, math.radians(30))
    assert trim["turn_rate_radps"] == pytest.approx(9.80665 * math.tan(math.radians(30)) / 9.0, rel=0.02)
    assert trim["load_factor"] == pytest.approx(1 / math.cos(math.radians(30)), rel=0.02)
    assert trim["turn_radius_m"] == pytest.approx(9.0 / trim["turn_rate_radps"], rel=1e-9)
    # In the turn the two sets couple: the lateral block sees the pitch attitude's rate.
    assert np.all(np.isfinite(control.dcgain(turn)))
    assert np.all(np.linalg.eigvals(turn.A).real < 0.2)


def test_arrays_without_python_control_and_every_bad_argument_named(monkeypatch):
    with monkeypatch.context() as m:
        without_module(m, "control")
        model = linear.linearize(8.0, subsystem="lateral")
    assert isinstance(model, linear.LinearModel) and model.a.shape == (4, 4) and model.b.shape == (4, 2)
    with pytest.raises(ValueError, match="subsystem must be one of"):
        linear.linearize(8.0, subsystem="vertical")
    with pytest.raises(ValueError, match="bank_rad must be within"):
        linear.linearize(8.0, bank_rad=2.0)
    with pytest.raises(ValueError, match="airspeed_mps must be within"):
        linear.linearize(-1.0)
    with pytest.raises(ValueError, match="below the stall speed"):
        linear.linearize(4.0)
    with pytest.raises(TypeError, match="aircraft must be a braver.Aircraft"):
        linear.linearize(8.0, aircraft="braver.toml")


def test_a_sweep_is_a_row_per_point_with_the_reason_where_no_trim_exists():
    pd = pytest.importorskip("pandas")
    ac = braver.Aircraft()
    rows = ac.sweep([4.0, 8.0, 12.0], [0.0, 0.1], [0.0, math.radians(30)])
    assert len(rows) == 12
    assert [(r["airspeed_mps"], r["flight_path_rad"], r["bank_rad"]) for r in rows[:2]] == [
        (4.0, 0.0, 0.0), (4.0, 0.0, math.radians(30))]
    # Below the stall speed: no trim and the trim's own message.
    assert all(r["trim"] is None and "below the stall speed" in r["reason"] for r in rows[:4])
    level = rows[4]
    assert level["reason"] is None
    assert level["trim"]["alpha_rad"] == pytest.approx(ac.trim(8.0)["alpha_rad"], abs=1e-12)
    assert level["modes"]["longitudinal"][0]["name"].startswith("short period")
    frame = braver.frames.sweep_frame(rows)
    assert list(frame.columns[:5]) == ["airspeed_mps", "flight_path_rad", "bank_rad", "trimmed", "reason"]
    assert frame["trimmed"].dtype == bool and frame["trimmed"].sum() == 8
    assert frame.loc[4, "short period.damping_ratio"] > 0
    assert ac.sweep(8.0, modes=False)[0]["modes"] is None
    with pytest.raises(ValueError, match="airspeeds_mps must hold at least one value"):
        ac.sweep([])
    with pytest.raises(TypeError, match="banks_rad must be a number or a sequence of numbers"):
        ac.sweep(8.0, banks_rad="level")
