"""``python -m braver.paper``: the four figures and the claims table, with the numbers the
report quotes (non-interactive Agg backend)."""

import json
import subprocess
import sys

import pytest

from braver import paper


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    return out, paper.write(str(out))


def test_the_figures_and_tables_are_written(written):
    out, paths = written
    for name in ("fig2", "fig3", "fig4", "fig5"):
        data = (out / f"{name}.png").read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000, name
    rows = json.loads((out / "claims.json").read_text())
    md = (out / "claims.md").read_text().splitlines()
    assert len(md) == 4 + len(rows)
    assert all(r["verdict"] in ("agrees", "differs", "input", "not stated") for r in rows)
    assert all(r["reason"] for r in rows if r["verdict"] != "agrees")


def test_the_claims_carry_our_numbers(written):
    rows = json.loads((written[0] / "claims.json").read_text())

    def ours(claim):
        (r,) = [r for r in rows if r["claim"] == claim]
        return r

    # With Table I's 0.7 kg the margins differ; with 0.5 kg they are the paper's.
    assert ours('loop crossover ("BW") (m = 0.7 kg)')["ours"] == pytest.approx(3.131, abs=1e-3)
    assert ours('loop crossover ("BW") (m = 0.7 kg)')["verdict"] == "differs"
    assert ours('phase margin (m = 0.7 kg)')["ours"] == pytest.approx(43.66, abs=0.01)
    assert ours('gain margin (m = 0.7 kg)')["ours"] == pytest.approx(20.02, abs=0.01)
    assert ours('loop crossover ("BW") (m = 0.5 kg)')["ours"] == pytest.approx(4.197, abs=1e-3)
    assert ours('phase margin (m = 0.5 kg)')["verdict"] == "agrees"
    assert ours('gain margin (m = 0.5 kg)')["ours"] == pytest.approx(17.10, abs=0.01)
    s1 = ours("turbulence rejected up to 1 Hz: sensitivity at 1 Hz at most 1")
    assert s1["ours"] == pytest.approx(1.358, abs=1e-3) and s1["verdict"] == "differs"
    assert ours("thrust the 5 m step asks (not stated by the paper)")["ours"] == pytest.approx(94.9, abs=0.1)
    # The step time at both masses, as the margins: 3.69 s at 0.7 kg is outside half a second
    # of the paper's "around 2.5 s", 2.88 s at 0.5 kg inside it.
    assert ours("step response time (m = 0.7 kg)")["ours"] == pytest.approx(3.69, abs=0.01)
    assert ours("step response time (m = 0.7 kg)")["verdict"] == "differs"
    assert ours("step response time (m = 0.5 kg)")["ours"] == pytest.approx(2.88, abs=0.01)
    assert ours("step response time (m = 0.5 kg)")["verdict"] == "agrees"
    # Fig. 2 is the plant with the simple integrator: phase -270 deg, margin exactly -90.
    fig2 = ours("phase margin of the plant with the simple integrator, G(s)/s = 1/(m s^3)")
    assert fig2["ours"] == pytest.approx(-90.0, abs=1e-9) and fig2["verdict"] == "agrees"
    # The wing trims at 5.18 deg at 7 m/s (alpha 3.55 deg plus the 1.63 deg incidence): the
    # paper's 5 deg within its whole degree's rounding.
    wing = ours("wing angle of attack carrying the weight at 7 m/s")
    assert wing["ours"] == pytest.approx(5.18, abs=0.01) and wing["verdict"] == "agrees"
    # Span, chord and aspect ratio are Table I's; every number the model takes from the paper
    # is an input, not a check.
    for claim in ("wing span", "wing chord", "aspect ratio", "minimum theoretical lift: the weight m g"):
        assert ours(claim)["where"] == "Table I" and ours(claim)["verdict"] == "input", claim
    inputs = [r for r in rows if r["verdict"] == "input"]
    assert len(inputs) == 14
    assert all(r["reason"].startswith("an input: ") for r in inputs)
    assert ours("minimum theoretical lift: the weight m g")["ours"] == pytest.approx(6.867, abs=0.005)
    checks = [r for r in rows if r["verdict"] in ("agrees", "differs")]
    assert sum(r["verdict"] == "agrees" for r in checks) == 12 and len(checks) == 19


def test_the_data_tips_are_the_papers_at_half_a_kilogram_against_python_control():
    import numpy as np

    control = pytest.importorskip("control")
    from braver import _braver

    tips = paper.data_tips(0.5)
    assert [(t["figure"], t["omega_radps"], t["quantity"]) for t in tips] == [
        (f, float(w), q) for (f, w, q, _) in paper.DATA_TIPS
    ]
    k_c = control.tf(*_braver.range_compensator())
    systems = {"Fig. 3": k_c / 0.5, "Fig. 4": k_c * control.tf([1.0], [0.5, 0.0, 0.0])}
    for t in tips:
        # The oracle's value at the printed frequency: the magnitude exactly, the phase modulo
        # a turn (python-control's branch is its own).
        h = complex(systems[t["figure"]](1j * t["omega_radps"]))
        if t["quantity"] == "magnitude":
            assert t["ours"] == pytest.approx(20 * np.log10(abs(h)), abs=1e-9)
        else:
            turns = (t["ours"] - np.degrees(np.angle(h))) / 360.0
            assert turns == pytest.approx(round(turns), abs=1e-9)
    by = {(t["figure"], t["omega_radps"], t["quantity"]): t for t in tips}
    # The numbers the report quotes: Fig. 3's 16.93 dB at 0.842 rad/s and 0.038 dB at 451;
    # Fig. 4's 18.54, -17.09 and -0.032 dB, and -179.33, -179.76 and -134.28 deg.
    for key, value in {
        ("Fig. 3", 0.842, "magnitude"): 16.93,
        ("Fig. 3", 451.0, "magnitude"): 0.038,
        ("Fig. 4", 0.913, "magnitude"): 18.54,
        ("Fig. 4", 18.9, "magnitude"): -17.09,
        ("Fig. 4", 4.21, "magnitude"): -0.032,
        ("Fig. 4", 18.7, "phase"): -179.33,
        ("Fig. 4", 0.919, "phase"): -179.76,
        ("Fig. 4", 4.21, "phase"): -134.28,
    }.items():
        assert by[key]["ours"] == pytest.approx(value, abs=0.005), key
    # Six agree within the rounding of their printed digits; the two at the phase crossover
    # (18.7 and 18.9 rad/s) miss it, by 0.017 dB and 0.007 deg.
    assert [t["agrees"] for t in tips] == [True, True, True, False, True, False, True, True]
    assert by[("Fig. 4", 18.9, "magnitude")]["gap"] == pytest.approx(0.017, abs=0.001)
    assert by[("Fig. 4", 18.7, "phase")]["gap"] == pytest.approx(0.007, abs=0.001)
    # The paper's phase margin of Fig. 2 by python-control: -90 deg.
    _, pm, _, wc = control.margin(control.tf(*paper.figure_system("Fig. 2", paper.MASS_KG)))
    assert pm == pytest.approx(-90.0, abs=1e-9) and wc == pytest.approx(0.7 ** (-1 / 3), rel=1e-9)


def test_a_figure_and_a_mass_are_named_in_errors():
    with pytest.raises(ValueError, match="figure must be"):
        paper.figure_system("Fig. 9")
    with pytest.raises(ValueError, match="mass_kg must be a positive number of kg, got -1"):
        paper.figure_system("Fig. 4", -1)
    with pytest.raises(ValueError, match="step_t_s must be within"):
        paper.linear_fig5(duration_s=5.0, step_t_s=6.0)


def test_the_linear_fig5_loop_matches_its_frequency_response():
    import math

    import numpy as np

    from braver import _braver

    run = paper.linear_fig5(duration_s=30.0)
    tail = run["t_s"] > 20.0
    # In steady state the error is the 0.1 Hz perturbation of 7 N through G / (1 + L): its
    # amplitude from the frequency response (an independent route to the same loop), 2.06 m;
    # the 500 Hz sensor wave of 2 m adds under a micrometre (the loop gain there is 1e-9).
    w = 2 * math.pi * 0.1
    mag, ph = _braver.tf_bode(*_braver.range_loop(paper.MASS_KG), np.array([w]))
    loop = mag[0] * complex(math.cos(math.radians(ph[0])), math.sin(math.radians(ph[0])))
    expected = paper.FIG5_WAVE_N / (paper.MASS_KG * w * w) / abs(1 + loop)
    amplitude = abs(run["error_m"][tail]).max()
    assert amplitude == pytest.approx(expected, rel=0.01)
    assert amplitude == pytest.approx(2.058, abs=0.005)
    # The step is at 1 s, on the 6-DOF scenario's time axis.
    np.testing.assert_array_equal(run["reference_m"][run["t_s"] < 1.0], 0.0)
    assert np.all(run["reference_m"][run["t_s"] >= 1.0] == 5.0)
    assert abs(run["output_m"][tail].mean() - 5.0) < 0.05


def test_the_command_line_needs_an_out_directory():
    r = subprocess.run([sys.executable, "-m", "braver.paper"], capture_output=True, text=True)
    assert r.returncode != 0 and "--out" in r.stderr


def test_fig5_on_the_six_dof_airplane_is_the_papers_range_loop(written):
    import numpy as np

    six = paper.six_dof_fig5()
    t = six["t_s"]
    assert len(t) == 3000
    # The reference is the paper's 5 m step at 1 s; the output starts on the moving point.
    np.testing.assert_array_equal(six["reference_m"][t < 1.0], 0.0)
    assert np.allclose(six["reference_m"][t >= 1.0], 5.0, atol=1e-9)
    assert abs(six["output_m"][0]) < 1e-12
    # The numbers tests/scenarios.rs asserts on the same flight: thrust within the motor's
    # 2.97 N, 10-90 % in 2.35 s, 0.93 % over at most (the wind's push), within 2 % after 5.9 s;
    # the altitude held within 0.5 m.
    m = paper.step_metrics(t, six["output_m"], 1.0, 5.0)
    assert m["rise_s"] == pytest.approx(2.35, abs=0.05)
    assert m["overshoot_pct"] == pytest.approx(0.93, abs=0.1)
    assert m["settling_s"] == pytest.approx(5.9, abs=0.1)
    assert six["thrust_n"].max() == pytest.approx(2.97, abs=0.01) and six["thrust_n"].min() >= 0.0
    assert np.all(np.abs(six["altitude_m"] - 50.0) < 0.5)
    # The linear loop, its step on the 6-DOF one's time axis, rises in 0.33 s, overshoots by
    # 67 % (the closed loop's 39 % and the 7 N wave's push) and never settles within 2 % under
    # its perturbation; its error and output stay within the paper's scales (+-5 m, 0-10 m).
    run = paper.linear_fig5()
    lin = paper.step_metrics(run["t_s"], run["output_m"], 1.0, 5.0)
    assert lin["overshoot_pct"] == pytest.approx(67.2, abs=0.1)
    assert lin["rise_s"] == pytest.approx(0.33, abs=0.005)
    assert np.all(np.abs(run["error_m"]) < 5.0) and 0.0 <= run["output_m"].max() < 10.0
    assert lin["settling_s"] is None
    rows = json.loads((written[0] / "claims.json").read_text())
    by = {r["claim"]: r for r in rows}
    assert by["Fig. 5 step overshoot, 6-DOF airplane (paper-fig5)"]["ours"] == pytest.approx(m["overshoot_pct"])
    assert by["Fig. 5 step 2 % settling time, linear loop"]["ours"] is None
