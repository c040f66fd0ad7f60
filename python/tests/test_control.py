"""braver-control against independent oracles: python-control and scipy.signal.

Functions under test are registered on the extension module ``braver._braver`` with the
prefixes ``tf_``, ``sos``, ``butter_`` and ``range_``.
"""

import numpy as np
import pytest
import scipy.signal as sig

import control
import braver
from braver import _braver as b

PAPER_K = 103510.0

# Open loops: the paper's range loop for both masses, and others covering the cases the issue
# names (stable, unstable, non-minimum-phase, with integrators).
LOOPS = {
    "paper_m0.7": b.range_loop(0.7),
    "paper_m0.5": b.range_loop(0.5),
    "stable_third_order": ([10.0], [1.0, 6.0, 11.0, 6.0]),
    "unstable_open_loop": ([10.0, 10.0], [1.0, -1.0, 0.0]),
    "non_minimum_phase": ([-2.0, 2.0], [1.0, 5.0, 6.0, 0.0]),
    "double_integrator_lead": ([1.0, 0.5], [1.0, 1.0, 0.0, 0.0]),
    "issue_example": ([1.0, 2.0], [1.0, 3.0, 2.0, 0.0]),
    "lightly_damped": ([4.0, 2.0], [1.0, 0.4, 4.0, 0.0]),
}


def rel(a, b_):
    return abs(a - b_) / max(abs(b_), 1e-300)


@pytest.mark.parametrize("name", sorted(LOOPS))
def test_margins_match_python_control(name):
    num, den = LOOPS[name]
    gm, pm, sm, wpc, wgc, wms = control.stability_margins(control.tf(num, den), returnall=True)
    ours = b.tf_margins(num, den)
    # Gain crossovers and phase margins: all of them.
    gc = ours["gain_crossovers"]
    assert len(gc) == len(wgc), (gc, wgc)
    for (w, p, _), w_ref, p_ref in zip(gc, np.sort(wgc), np.asarray(pm)[np.argsort(wgc)]):
        assert rel(w, w_ref) < 1e-6
        assert abs(p - p_ref) < 1e-6 * max(1.0, abs(p_ref))
    # Phase crossovers and gain margins: python-control's finite ones at w > 0.
    keep = (np.asarray(wpc) > 0) & np.isfinite(gm)
    wpc_ref, gm_ref = np.asarray(wpc)[keep], np.asarray(gm)[keep]
    pc = ours["phase_crossovers"]
    assert len(pc) == len(wpc_ref), (pc, wpc_ref)
    for (w, g, g_db), w_ref, g_ref in zip(pc, wpc_ref, gm_ref):
        assert rel(w, w_ref) < 1e-6
        assert rel(g, g_ref) < 1e-6
        assert abs(g_db - 20 * np.log10(g_ref)) < 1e-6
    # Peak sensitivity: python-control's stability margin is 1 / M_s where it finds a minimum.
    if len(sm):
        assert rel(ours["peak_sensitivity"], 1.0 / np.min(sm)) < 1e-6
        assert rel(ours["peak_sensitivity_omega_radps"], wms[np.argmin(sm)]) < 1e-5
    # And M_s bounds |S| on a dense grid, tightly.
    w = np.logspace(-3, 4, 200001)
    s_grid = np.abs(1.0 / (1.0 + control.tf(num, den)(1j * w)))
    assert ours["peak_sensitivity"] >= s_grid.max() - 1e-9
    assert ours["peak_sensitivity"] <= s_grid.max() * (1 + 1e-4)


def test_paper_loop_has_two_phase_crossovers_and_the_claimed_values_at_half_a_kilogram():
    m5 = b.tf_margins(*LOOPS["paper_m0.5"])
    assert len(m5["phase_crossovers"]) == 2
    (w1, _, gm1_db), (w2, _, gm2_db) = m5["phase_crossovers"]
    assert abs(w1 - 0.919) < 0.01 and abs(w2 - 18.9) < 0.1
    assert abs(gm2_db - 16.8) < 0.5 and abs(gm1_db + 18.5) < 0.1
    (wc, pm, _), = m5["gain_crossovers"]
    assert abs(wc - 4.21) < 0.02 and abs(pm - 46.0) < 0.5
    # Table I's 0.7 kg does not give the claim.
    (wc7, pm7, _), = b.tf_margins(*LOOPS["paper_m0.7"])["gain_crossovers"]
    assert abs(wc7 - 4.21) > 1.0


@pytest.mark.parametrize("name", sorted(LOOPS))
def test_closed_loop_bandwidth_matches_python_control(name):
    num, den = LOOPS[name]
    L = control.tf(num, den)
    T = control.feedback(L, 1)
    ours = b.tf_margins(num, den)["closed_loop_bandwidth_radps"]
    ref = control.bandwidth(T)
    assert ours is not None
    assert rel(ours, ref) < 1e-6


@pytest.mark.parametrize("name", sorted(LOOPS))
def test_bode_matches_python_control(name):
    num, den = LOOPS[name]
    w = np.logspace(-2, 3, 500)
    mag, phase = b.tf_bode(num, den, w)
    resp = control.tf(num, den)(1j * w)
    np.testing.assert_allclose(mag, np.abs(resp), rtol=1e-12)
    # Same complex value; the unwrapped phase differs from numpy's angle by whole turns.
    np.testing.assert_allclose(mag * np.exp(1j * np.radians(phase)), resp, rtol=1e-9)
    turns = (phase - np.degrees(np.angle(resp))) / 360.0
    np.testing.assert_allclose(turns, np.round(turns), atol=1e-9)
    assert np.all(np.abs(np.diff(phase)) < 90.0)  # continuous


STABLE = {
    "closed_paper_m0.7": control.feedback(control.tf(*LOOPS["paper_m0.7"]), 1),
    "closed_paper_m0.5": control.feedback(control.tf(*LOOPS["paper_m0.5"]), 1),
    "second_order": control.tf([4.0], [1.0, 1.2, 4.0]),
    "non_minimum_phase": control.tf([-1.0, 2.0], [1.0, 3.0, 2.0]),
    "third_order_zero": control.tf([3.0, 6.0], [1.0, 4.0, 6.0, 4.0]),
}


def coeffs(sys):
    return list(np.asarray(sys.num[0][0], float)), list(np.asarray(sys.den[0][0], float))


@pytest.mark.parametrize("name", sorted(STABLE))
def test_step_and_impulse_are_exact(name):
    sys = STABLE[name]
    num, den = coeffs(sys)
    t_final, n = 12.0, 2401
    t, y = b.tf_step(num, den, t_final, n)
    t_ref = np.linspace(0.0, t_final, n)
    np.testing.assert_allclose(t, t_ref, rtol=0, atol=1e-12)
    _, y_ref = control.step_response(sys, T=t_ref)
    scale = np.max(np.abs(y_ref))
    np.testing.assert_allclose(y, y_ref, rtol=0, atol=1e-9 * scale)
    # Impulse: python-control's is exact too (no feed-through in these systems).
    _, yi = b.tf_impulse(num, den, t_final, n)
    _, yi_ref = control.impulse_response(sys, T=t_ref)
    np.testing.assert_allclose(yi, yi_ref, rtol=0, atol=1e-9 * np.max(np.abs(yi_ref)))


@pytest.mark.parametrize("name", sorted(STABLE))
def test_step_info_matches_python_control(name):
    sys = STABLE[name]
    num, den = coeffs(sys)
    t_final, n = 40.0, 400001
    dt = t_final / (n - 1)
    ours = b.tf_step_info(num, den, t_final, n)
    ref = control.step_info(sys, T=np.linspace(0.0, t_final, n))
    # python-control reads crossing times off the grid (no interpolation): agree within a step.
    assert abs(ours["rise_time_s"] - ref["RiseTime"]) <= 2 * dt
    assert abs(ours["settling_time_s"] - ref["SettlingTime"]) <= 2 * dt
    assert abs(ours["peak_time_s"] - ref["PeakTime"]) <= 2 * dt
    assert rel(ours["peak"], ref["Peak"]) < 1e-9
    assert abs(ours["overshoot_pct"] - ref["Overshoot"]) < 1e-6
    assert rel(ours["steady_state"], ref["SteadyStateValue"]) < 1e-9


CONTINUOUS = {
    "compensator": b.range_compensator(),
    "first_order": ([1.0], [1.0, 3.0]),
    "lead": ([2.0, 1.0], [0.1, 1.0]),
    "resonant": ([1.0, 0.0, 4.0], [1.0, 0.2, 9.0]),
    "integrators": ([1.0, 0.5], [1.0, 1.0, 0.0, 0.0]),
}


def normalised(num, den):
    num = np.atleast_1d(np.squeeze(np.asarray(num, float)))
    den = np.asarray(den, float)
    pad = len(den) - len(num)
    num = np.concatenate([np.zeros(pad), num])
    return num / den[0], den / den[0]


@pytest.mark.parametrize("method,scipy_method", [("tustin", "bilinear"), ("zoh", "zoh")])
@pytest.mark.parametrize("name", sorted(CONTINUOUS))
def test_discretisation_matches_scipy(name, method, scipy_method):
    num, den = CONTINUOUS[name]
    rate = 100.0
    d = b.tf_discretize(num, den, rate, method)
    num_ref, den_ref, dt = sig.cont2discrete((num, den), 1.0 / rate, method=scipy_method)
    assert dt == d["dt_s"]
    n_ref, d_ref = normalised(num_ref, den_ref)
    n_ours, d_ours = normalised(d["num"], d["den"])
    np.testing.assert_allclose(d_ours, d_ref, rtol=0, atol=1e-9 * np.max(np.abs(d_ref)))
    np.testing.assert_allclose(n_ours, n_ref, rtol=0, atol=1e-9 * np.max(np.abs(n_ref)))


@pytest.mark.parametrize("name", sorted(CONTINUOUS))
def test_prewarped_tustin_matches_python_control(name):
    num, den = CONTINUOUS[name]
    w0 = 15.0
    d = b.tf_discretize(num, den, 100.0, "tustin", w0)
    ref = control.sample_system(control.tf(num, den), 0.01, method="tustin", prewarp_frequency=w0)
    n_ref, d_ref = normalised(ref.num[0][0], ref.den[0][0])
    n_ours, d_ours = normalised(d["num"], d["den"])
    np.testing.assert_allclose(d_ours, d_ref, rtol=0, atol=1e-9 * np.max(np.abs(d_ref)))
    np.testing.assert_allclose(n_ours, n_ref, rtol=0, atol=1e-9 * np.max(np.abs(n_ref)))


def test_matched_without_integrator_matches_python_control():
    # With equal degrees and no pole at s = 0, python-control's matched and ours coincide
    # (python-control matches the DC gain only, so it cannot handle an integrator).
    num, den = [2.0, 4.0], [1.0, 5.0]
    d = b.tf_discretize(num, den, 50.0, "matched")
    ref = control.sample_system(control.tf(num, den), 0.02, method="matched")
    n_ref, d_ref = normalised(ref.num[0][0], ref.den[0][0])
    n_ours, d_ours = normalised(d["num"], d["den"])
    np.testing.assert_allclose(n_ours, n_ref, rtol=1e-12)
    np.testing.assert_allclose(d_ours, d_ref, rtol=1e-12)


@pytest.mark.parametrize("method", ["tustin", "zoh", "matched"])
@pytest.mark.parametrize("rate", [100.0, 1000.0])
def test_sos_impulse_response_matches_scipy_sosfilt(method, rate):
    num, den = b.range_compensator()
    d = b.tf_discretize(num, den, rate, method)
    sos = d["sos"]
    # The integrator is the last section, alone: 1 - z^-1.
    np.testing.assert_array_equal(sos[-1, 3:], [1.0, -1.0, 0.0])
    x = np.zeros(400)
    x[0] = 1.0
    ours = b.sosfilt(sos, x)
    ref = sig.sosfilt(sos, x)
    np.testing.assert_allclose(ours, ref, rtol=1e-12, atol=1e-12 * np.max(np.abs(ref)))
    # The cascade is the coefficient form (at 100 Hz, where the latter is well conditioned).
    if rate == 100.0:
        f = np.linspace(0.01, 49.0, 200)
        _, h_sos = sig.sosfreqz(sos, worN=f, fs=rate)
        _, h_tf = sig.freqz(d["num"], d["den"], worN=f, fs=rate)
        np.testing.assert_allclose(h_sos, h_tf, rtol=1e-9)


def test_sosfilt_random_input_and_saturation():
    rng = np.random.default_rng(7)
    sos = b.butter_lowpass(4, 10.0, 100.0)
    x = rng.standard_normal(2000)
    np.testing.assert_allclose(b.sosfilt(sos, x), sig.sosfilt(sos, x), rtol=1e-11, atol=1e-12)
    y = b.sosfilt(sos, 5 * x, -0.5, 0.5)
    assert np.all(np.abs(y) <= 0.5)
    # A NaN sample holds the last output.
    x[100] = np.nan
    y = b.sosfilt(sos, x)
    assert np.all(np.isfinite(y)) and y[100] == y[99]


@pytest.mark.parametrize("order", [1, 2, 3, 4, 5, 6])
def test_butterworth_matches_scipy(order):
    ours = b.butter_lowpass(order, 10.0, 100.0)
    ref = sig.butter(order, 10.0, fs=100.0, output="sos")
    f = np.linspace(0.0, 49.9, 300)
    _, h_ours = sig.sosfreqz(ours, worN=f, fs=100.0)
    _, h_ref = sig.sosfreqz(ref, worN=f, fs=100.0)
    np.testing.assert_allclose(h_ours, h_ref, rtol=1e-9, atol=1e-12)


def test_discrete_loop_margins_match_python_control():
    # Discrete paper loop at 100 Hz: compensator by Tustin, plant by ZOH, one sample of delay,
    # against python-control's own discretisation and discrete-time margins.
    rate, mass = 100.0, 0.7
    C = control.sample_system(control.tf(*b.range_compensator()), 1 / rate, method="tustin")
    G = control.sample_system(control.tf([1.0], [mass, 0.0, 0.0]), 1 / rate, method="zoh")
    z = control.tf([1.0], [1.0, 0.0], 1 / rate)
    # python-control warns that its polynomial method is inaccurate here and interpolates a
    # frequency-response grid instead ("frd"), so it is not exact: 1e-5 relative.
    with pytest.warns(UserWarning, match="frd"):
        gm, pm, sm, wpc, wgc, wms = control.stability_margins(C * G * z, returnall=True)
    ours = b.range_discrete_margins(mass, rate, "tustin", 1)
    (w, p, _), = ours["gain_crossovers"]
    assert rel(w, wgc[0]) < 1e-5 and abs(p - pm[0]) < 1e-4
    # Below 1e-3 rad/s the loop's phase sits on -180° to rounding (a double integrator under a
    # gain of 1e8): python-control 0.10.2's frequency-grid fallback reports "crossings" there
    # with gain margins of 1e-8, which are rounding, not crossings; the margins compared are
    # the loop's own, above.
    keep = np.isfinite(gm) & (np.asarray(wpc) > 1e-3)
    pcs = [pc for pc in ours["phase_crossovers"] if pc[0] < np.pi * rate]
    ref = sorted(zip(np.asarray(wpc)[keep], np.asarray(gm)[keep]))
    assert len(pcs) == len(ref), (pcs, ref)
    for (w, g, _), (w_ref, g_ref) in zip(pcs, ref):
        assert rel(w, w_ref) < 1e-5 and rel(g, g_ref) < 1e-5


def test_range_controller_holds_thrust_and_rejects_nan():
    c = b.RangeController(100.0, 8.0)
    c.bumpless_start(1.5)
    assert all(abs(c.step(10.0, 10.0) - 1.5) < 1e-12 for _ in range(50))
    t = c.step(20.0, 10.0)
    assert 0.0 <= t <= 8.0
    assert c.step(float("nan"), 10.0) == t
    with pytest.raises(ValueError):
        b.RangeController(0.0, 8.0)


def test_bad_input_raises_value_error():
    with pytest.raises(ValueError, match="leading coefficient"):
        b.tf_margins([1.0], [0.0, 1.0, 2.0])
    with pytest.raises(ValueError, match="sample rate"):
        b.tf_discretize([1.0], [1.0, 1.0], 0.0)
    with pytest.raises(ValueError, match="sample rate"):
        b.tf_discretize([1.0], [1.0, 1.0], -5.0, "zoh")
    with pytest.raises(ValueError):
        b.tf_discretize([1.0], [1.0, 1.0], 10.0, "euler")
    with pytest.raises(ValueError):
        b.tf_step([1.0], [1.0, 1.0], -1.0, 100)
    with pytest.raises(ValueError):
        b.butter_lowpass(2, 60.0, 100.0)


def test_sizes_are_bounded_with_the_argument_named():
    import braver

    num, den = [1.0], [1.0, 1.0]
    for n in (10**9, 10**11):
        with pytest.raises(ValueError, match=rf"^number of samples n: must be in 2\.\.=10000000, got {n}$"):
            braver.control.step(num, den, 1.0, n)
    with pytest.raises(ValueError, match=r"^number of samples n: must be in 2\.\.=10000000, got 1$"):
        b.tf_impulse(num, den, 1.0, 1)
    with pytest.raises(ValueError, match=r"^delay_samples: at most 24, got 1000000000$"):
        b.range_discrete_margins(0.7, 100.0, "tustin", delay_samples=10**9)
    assert b.range_discrete_margins(0.7, 100.0, "tustin", delay_samples=24)["gain_crossovers"]
    # Wrong types and signs name the argument.
    with pytest.raises(TypeError, match="^n must be an integer, got float$"):
        braver.control.step(num, den, 1.0, 1.5)
    with pytest.raises(ValueError, match="^n must be zero or more, got -1$"):
        braver.control.step(num, den, 1.0, -1)
    with pytest.raises(ValueError, match=f"^n must be at most 18446744073709551615, got {10**30}$"):
        braver.control.step(num, den, 1.0, 10**30)
    with pytest.raises(ValueError, match="^delay_samples must be zero or more, got -1$"):
        b.range_discrete_margins(0.7, 100.0, "tustin", delay_samples=-1)
    with pytest.raises(TypeError, match="^t_final_s must be a number, got str$"):
        braver.control.step(num, den, "1", 100)
    with pytest.raises(TypeError, match="^mass_kg must be a number, got NoneType$"):
        b.range_discrete_margins(None, 100.0)
    with pytest.raises(TypeError, match="^n must be an integer, got bool$"):
        b.tf_step_info(num, den, 1.0, True)
    # numpy scalars are numbers.
    t, y = braver.control.step(num, den, np.float64(1.0), np.int64(11))
    assert len(t) == 11 and t[-1] == pytest.approx(1.0)


def test_array_arguments_take_any_sequence_of_numbers():
    import braver

    num, den = [1.0], [1.0, 1.0]
    w = [0.1, 1.0, 10.0]
    mag, ph = braver.control.bode(num, den, w)
    assert list(mag) == pytest.approx([1 / np.sqrt(1 + x * x) for x in w])
    for seq in (tuple(w), np.array(w), np.array([1, 10])):
        m2, _ = braver.control.bode(tuple(num), np.array(den), seq)
        assert list(m2) == pytest.approx([1 / np.sqrt(1 + x * x) for x in np.asarray(seq, float)])
    sos = [[0.5, 0.5, 0.0, 1.0, 0.0, 0.0]]
    assert list(braver.control.sosfilt(sos, [1.0, 1.0, 1.0])) == [0.5, 1.0, 1.0]
    assert list(braver.control.sosfilt(np.array(sos), (1, 1, 1))) == [0.5, 1.0, 1.0]
    with pytest.raises(TypeError, match="^num must be a sequence of numbers, got str$"):
        b.tf_margins("1", den)
    with pytest.raises(TypeError, match="^den\\[1\\] must be a number, got str$"):
        b.tf_margins(num, [1.0, "s"])
    with pytest.raises(TypeError, match="^omega_radps must be a sequence of numbers, got float$"):
        braver.control.bode(num, den, 1.0)
    with pytest.raises(TypeError, match="^x must be a sequence of numbers, got NoneType$"):
        braver.control.sosfilt(sos, None)
    with pytest.raises(TypeError, match="^sos must be rows of 6 numbers, got int$"):
        braver.control.sosfilt(3, [1.0])
    with pytest.raises(ValueError, match=r"^sos\[0\] must be 6 numbers \(b0 b1 b2 a0 a1 a2\), got 2$"):
        braver.control.sosfilt([[1.0, 2.0]], [1.0])


def test_systems_of_python_control_and_scipy_stand_for_coefficients():
    import control
    from scipy import signal

    num, den = braver.control.range_loop(0.7)
    ref = braver.control.margins(num, den)
    w = np.logspace(-1, 2, 50)
    mag, ph = braver.control.bode(num, den, w)
    k = num[0]
    zpk = signal.ZerosPolesGain(np.roots(np.asarray(num) / k), np.roots(den), k / den[0])
    for system in (control.tf(num, den), signal.lti(num, den), signal.TransferFunction(num, den), zpk):
        m = braver.control.margins(system)
        assert m["gain_crossovers"][0][0] == pytest.approx(ref["gain_crossovers"][0][0], rel=1e-9)
        assert len(m["phase_crossovers"]) == 2
        m2, p2 = braver.control.bode(system, w)
        np.testing.assert_allclose(m2, mag, rtol=1e-8)
        np.testing.assert_allclose(p2, ph, rtol=1e-8, atol=1e-9)
    t, y = braver.control.step(control.tf([1.0], [1.0, 1.0]), 5.0, 101)
    assert y[-1] == pytest.approx(1.0 - np.exp(-5.0), rel=1e-9)
    d = braver.control.discretize(signal.lti([1.0], [1.0, 1.0]), 100.0, "zoh")
    ref_d = braver.control.discretize([1.0], [1.0, 1.0], 100.0, "zoh")
    assert set(d) == set(ref_d)
    for key, value in ref_d.items():
        np.testing.assert_array_equal(d[key], value, err_msg=key)
    # And back: the same loop in scipy and python-control.
    back = braver.control.to_scipy(num, den)
    np.testing.assert_allclose(back.den, np.asarray(den) / den[0])
    assert braver.control.to_control(num, den).num[0][0][0] == pytest.approx(num[0])
    with pytest.raises(ValueError, match="continuous-time"):
        braver.control.margins(control.tf([1.0], [1.0, -0.5], 0.01))
    with pytest.raises(ValueError, match="single-input single-output"):
        braver.control.margins(control.tf([[[1.0], [1.0]]], [[[1.0, 1.0], [1.0, 2.0]]]))
