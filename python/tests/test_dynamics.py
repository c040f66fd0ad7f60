"""The Python path to braver-dynamics: airframe, derivatives, trim, modes, linearisation."""

import math

import numpy as np
import pytest

import braver


def test_airframe_is_the_papers_braver():
    af = braver.Aircraft().airframe()
    assert af["mass"]["mass_kg"] == 0.70
    assert af["wing"]["area_m2"] == 0.29
    assert af["wing"]["span_m"] == 1.32
    assert af["horizontal_tail"]["arm_m"] == 0.66


def test_derivatives_have_stable_signs():
    d = braver.Aircraft().derivatives()
    assert d["c_pitch_alpha"] < 0 and d["c_roll_beta"] < 0 and d["c_yaw_beta"] > 0
    assert d["c_roll_p"] < 0 and d["c_pitch_q"] < 0 and d["c_yaw_r"] < 0


def test_derivatives_at_an_airspeed_scale_with_dynamic_pressure():
    ac = braver.Aircraft()
    slow, fast = ac.derivatives_at(7.0), ac.derivatives_at(14.0)
    assert fast["dynamic_pressure_pa"] == pytest.approx(4 * slow["dynamic_pressure_pa"])
    assert fast["pitch_moment_per_alpha_nm_per_rad"] == pytest.approx(4 * slow["pitch_moment_per_alpha_nm_per_rad"])
    # Rate damping grows only with V (q̄ times 1/V).
    assert fast["roll_damping_nm_per_radps"] == pytest.approx(2 * slow["roll_damping_nm_per_radps"])
    assert slow["coefficients"] == ac.derivatives()


def test_trim_carries_the_weight():
    ac = braver.Aircraft()
    t = ac.trim(7.0)
    af = ac.airframe()
    rho = af["atmosphere"]["density_kgpm3"]
    weight = af["mass"]["mass_kg"] * 9.80665
    qs = 0.5 * rho * 7.0**2 * af["wing"]["area_m2"]
    # Lift plus the thrust's vertical share equals the weight in level flight.
    lift = weight - t["thrust_n"] * math.sin(t["alpha_rad"])
    assert t["lift_coefficient"] * qs == pytest.approx(lift, rel=0.02)
    assert abs(math.degrees(t["alpha_rad"]) - 5.0) < 4.0
    assert t["residual"] < 1e-9


def test_trim_below_stall_raises():
    with pytest.raises(ValueError, match="stall"):
        braver.Aircraft().trim(3.0)


def test_modes_and_linearisation_agree():
    ac = braver.Aircraft()
    modes = ac.modes(10.0)
    names = {m["name"] for m in modes["longitudinal"] + modes["lateral"]}
    assert {"short period", "phugoid", "roll subsidence", "spiral", "dutch roll"} <= names
    a, b = ac.linearize(10.0)
    assert a.shape == (13, 13) and b.shape == (13, 4)
    # Every named mode is an eigenvalue of the full linearisation, to what the decoupled blocks
    # leave out: the coupling through the propeller and the aileron that holds its torque moves
    # the short period by 4.3e-6 of its magnitude at 10 m/s.
    eig = np.linalg.eigvals(a)
    for m in modes["longitudinal"] + modes["lateral"]:
        lam = complex(m["real_per_s"], m["imag_radps"])
        assert np.min(np.abs(eig - lam)) < 1e-5 * max(1.0, abs(lam))
    # ṅ = u at level trim: the kinematic row is the identity on u (row-major layout check).
    assert a[0, 3] == pytest.approx(math.cos(0.0) * math.cos(ac.trim(10.0)["theta_rad"]), abs=1e-6)


def test_bad_airframe_file_names_field_and_line(tmp_path):
    text = braver.BRAVER_TOML.replace("mass_kg = 0.70", "mass_kg = -0.70")
    path = tmp_path / "bad.toml"
    path.write_text(text)
    line = next(i + 1 for i, l in enumerate(text.splitlines()) if "mass_kg = -0.70" in l)
    with pytest.raises(ValueError, match=rf"bad.toml:{line}:\d+: mass.mass_kg"):
        braver.Aircraft(str(path))


@pytest.mark.parametrize("method", ["derivatives_at", "trim", "modes", "linearize"])
@pytest.mark.parametrize(
    "v, error",
    [
        (-1.0, ValueError),
        (0.0, ValueError),
        (float("nan"), ValueError),
        (float("inf"), ValueError),
        (-float("inf"), ValueError),
        (1e308, ValueError),
        (101.0, ValueError),
        ("7", TypeError),
        (None, TypeError),
        ([7.0], TypeError),
    ],
)
def test_every_trim_based_method_names_a_bad_airspeed(method, v, error):
    with pytest.raises(error, match="airspeed_mps"):
        getattr(braver.Aircraft(), method)(v)


@pytest.mark.parametrize("gamma, error", [(float("nan"), ValueError), (2.0, ValueError),
                                          (-1e308, ValueError), ("up", TypeError)])
def test_trim_names_a_bad_flight_path(gamma, error):
    with pytest.raises(error, match="flight_path_rad"):
        braver.Aircraft().trim(7.0, gamma)


def test_an_absurd_airframe_is_refused_when_loaded(tmp_path):
    import pathlib

    text = (pathlib.Path(__file__).parents[2] / "configs" / "braver.toml").read_text()
    plane = tmp_path / "plane.toml"
    plane.write_text(text.replace("mass_kg = 0.70", "mass_kg = 1e308"))
    with pytest.raises(ValueError, match="mass.mass_kg"):
        braver.Aircraft(str(plane))
