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
    assert all(r["verdict"] in ("agrees", "differs", "not stated") for r in rows)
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
    assert ours("phase margin of the uncompensated plant G(s) = 1/(m s^2)")["ours"] == pytest.approx(0.0, abs=1e-9)
    s1 = ours("turbulence rejected up to 1 Hz: sensitivity at 1 Hz at most 1")
    assert s1["ours"] == pytest.approx(1.358, abs=1e-3) and s1["verdict"] == "differs"
    assert ours("thrust the 5 m step asks (not stated by the paper)")["ours"] == pytest.approx(99.0, abs=0.5)
    assert ours("stall angle of the wing")["verdict"] == "agrees"
    assert ours("step response time")["ours"] == pytest.approx(3.69, abs=0.01)


def test_the_linear_fig5_loop_matches_its_frequency_response():
    import math

    import numpy as np

    from braver import _braver

    run = paper.linear_fig5(duration_s=30.0)
    tail = run["t_s"] > 20.0
    # In steady state the error is the 0.1 Hz perturbation through G / (1 + L): its amplitude
    # from the frequency response (an independent route to the same loop), 0.66 m; the 500 Hz
    # sensor wave adds well under a millimetre.
    w = 2 * math.pi * 0.1
    mag, ph = _braver.tf_bode(*_braver.range_loop(paper.MASS_KG), np.array([w]))
    loop = mag[0] * complex(math.cos(math.radians(ph[0])), math.sin(math.radians(ph[0])))
    expected = 10 ** (7 / 20) / (paper.MASS_KG * w * w) / abs(1 + loop)
    amplitude = abs(run["error_m"][tail]).max()
    assert amplitude == pytest.approx(expected, rel=0.01)
    assert amplitude == pytest.approx(0.658, abs=0.005)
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
    # The linear loop overshoots by 42 % and never settles within 2 % under its perturbation.
    lin = paper.step_metrics(*(paper.linear_fig5()[k] for k in ("t_s", "output_m")), 0.0, 5.0)
    assert lin["overshoot_pct"] == pytest.approx(42.4, abs=0.1)
    assert lin["settling_s"] is None
    rows = json.loads((written[0] / "claims.json").read_text())
    by = {r["claim"]: r for r in rows}
    assert by["Fig. 5 step overshoot, 6-DOF airplane (paper-fig5)"]["ours"] == pytest.approx(m["overshoot_pct"])
    assert by["Fig. 5 step 2 % settling time, linear loop"]["ours"] is None
