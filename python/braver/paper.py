"""The paper reproduced: ``python -m braver.paper --out DIR``.

Writes the figures of Guerrero et al., *Mini Airplane: Design, Aerodynamic Modeling and
Stability* (CCE 2014), Section IV, from Braver's own model and laws, and a table of every
number the paper states beside ours with a verdict. Each figure is drawn as the paper drew it:

- ``fig2.png``: Bode of the plant with the simple integrator the text proposes before the
  compensator, G(s)/s = 1/(m s^3), m = 0.7 kg, over the paper's 0.1-10 rad/s: its phase is
  -270 deg at every frequency, so its phase margin is the paper's "MP = -90". The mass only
  moves the magnitude; 0.7 kg is the mass whose weight is Table I's minimum lift (6.867 N);
- ``fig3.png``: Bode of the compensator as the paper's data tips show it, K C(s)/m with
  m = 0.5 kg (the 1/m of the plant inside: 17 dB at 0.842 rad/s, 0.0252 dB at 451 rad/s),
  the paper's data tips labelled with ours beside them;
- ``fig4.png``: Bode of the loop K C(s) G(s) at m = 0.5 kg, the mass every data tip of Fig. 4
  and the margins of Section IV follow from, with the paper's data tips labelled, the loop at
  0.7 kg dashed beside it and every gain and phase crossover marked;
- ``fig5.png``: Fig. 5's panels in the paper's order and scales (error, perturbation, output,
  0-30 s): the linear loop as the paper simulated it (a 5 m reference step at 1 s, a 0.1 Hz
  wave of 7 N at the plant input, a 500 Hz wave of 2 m on the sensor; integrated exactly at
  5 kHz, which resolves the 500 Hz wave) and the ``paper-fig5`` scenario on the 6-DOF
  airplane, on one time axis (both step at 1 s). The paper writes the step as "5 dB", and its
  Output (0-10) and Error (-5 to 5) scales show a step of 5: its "dB" is the signals'
  magnitude in their own unit, and the wave's "7 dB" and the noise's "2 dB" are read the same
  way (7 N, 2 m). The 6-DOF airplane flies the same compensator closed on the range to a point
  moving at the trim's ground speed (a fixed-wing airplane cannot hold a fixed x), its thrust
  within the motor's [0, T_max], the altitude and heading holds giving law (15) its attitude;
- ``claims.md`` and ``claims.json``: the claims table. A row's verdict is "agrees" or
  "differs" where the paper's number is a result Braver computes independently, "input" where
  Braver takes the number from the paper (the compensator, the airframe's geometry, the air
  density, the airfoil's data), and "not stated" for our numbers the paper shows without one.

Uses matplotlib with the non-interactive Agg backend.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from typing import Any, Optional, Sequence

import numpy as np

from . import _braver
from .control import bode_db

#: The mass of the Braver, kg: the paper states none, only Table I's minimum theoretical lift
#: of 6.867 N, whose weight this is (6.867 N / g = 0.7002 kg).
MASS_KG = 0.7
#: The mass that the paper's Figs. 3-4 and its margins were computed with, kg (see claims).
IMPLIED_MASS_KG = 0.5
#: Table I's minimum theoretical lift, N.
TABLE_I_LIFT_N = 6.867
#: Standard gravity, m/s^2 (the model's).
G0_MPS2 = 9.80665

#: Fig. 5 as read here: the reference step, m; the 0.1 Hz wave at the plant input, N; the
#: 500 Hz wave on the sensor, m (the paper's "5 dB", "7 dB" and "2 dB", read as magnitudes in
#: the signals' own units, as the figure's scales show the step); the time of the step, s (the
#: ``paper-fig5`` scenario's, so both traces share one time axis).
FIG5_STEP_M = 5.0
FIG5_WAVE_N = 7.0
FIG5_NOISE_M = 2.0
FIG5_STEP_T_S = 1.0

#: The data tips the paper prints on its Bode plots: (figure, frequency as printed in rad/s,
#: "magnitude" in dB or "phase" in deg, the value as printed). Printed text, so that each
#: tip's tolerance is the rounding of its printed digits.
DATA_TIPS = (
    ("Fig. 3", "0.842", "magnitude", "17"),
    ("Fig. 3", "451", "magnitude", "0.0252"),
    ("Fig. 4", "0.913", "magnitude", "18.5"),
    ("Fig. 4", "18.9", "magnitude", "-17.2"),
    ("Fig. 4", "4.21", "magnitude", "-0.0432"),
    ("Fig. 4", "18.7", "phase", "-180"),
    ("Fig. 4", "0.919", "phase", "-180"),
    ("Fig. 4", "4.21", "phase", "-134"),
)


def _half_unit(printed: str) -> float:
    """Half a unit of the last digit printed: the rounding a printed number carries."""
    digits = len(printed.split(".")[1]) if "." in printed else 0
    return 0.5 * 10.0 ** (-digits)


def figure_system(figure: str, mass_kg: float = IMPLIED_MASS_KG) -> tuple[list, list]:
    """(num, den) of the system a Bode figure of the paper draws: ``"Fig. 2"`` G(s)/s =
    1/(m s^3), ``"Fig. 3"`` K C(s)/m, ``"Fig. 4"`` the loop K C(s) G(s)."""
    if not (isinstance(mass_kg, (int, float)) and math.isfinite(mass_kg) and mass_kg > 0):
        raise ValueError(f"mass_kg must be a positive number of kg, got {mass_kg!r}")
    if figure == "Fig. 2":
        return [1.0 / mass_kg], [1.0, 0.0, 0.0, 0.0]
    if figure == "Fig. 3":
        num, den = _braver.range_compensator()
        return [c / mass_kg for c in num], list(den)
    if figure == "Fig. 4":
        num, den = _braver.range_loop(mass_kg)
        return list(num), list(den)
    raise ValueError(f'figure must be "Fig. 2", "Fig. 3" or "Fig. 4", got {figure!r}')


def data_tips(mass_kg: float = IMPLIED_MASS_KG) -> list[dict[str, Any]]:
    """The paper's Bode data tips beside ours at ``mass_kg``: figure, omega_radps, quantity,
    unit, paper, ours (at the printed frequency), and the check. A printed tip stands for any
    frequency its printed digits round from and any value they round from, so it agrees when
    our curve, over the frequency's rounding interval (``lo`` to ``hi``), comes within half a
    unit of the value's last printed digit (``half_unit``); ``gap`` is by how much it misses
    (0 when it agrees) and ``tolerance`` the largest distance from ``ours`` that agrees."""
    out = []
    for figure, w_text, quantity, value_text in DATA_TIPS:
        num, den = figure_system(figure, mass_kg)
        w = float(w_text)
        dw = _half_unit(w_text)
        mag_db, phase_deg = bode_db(num, den, np.linspace(w - dw, w + dw, 21))
        curve = mag_db if quantity == "magnitude" else phase_deg
        ours = float(curve[10])
        lo, hi = float(curve.min()), float(curve.max())
        paper = float(value_text)
        half = _half_unit(value_text)
        gap = max(0.0, lo - half - paper, paper - hi - half)
        out.append(
            {
                "figure": figure,
                "omega_radps": w,
                "quantity": quantity,
                "unit": "dB" if quantity == "magnitude" else "deg",
                "paper": paper,
                "ours": ours,
                "lo": lo,
                "hi": hi,
                "half_unit": half,
                "gap": gap,
                "agrees": gap == 0.0,
                "tolerance": half + (hi - ours if paper > ours else ours - lo),
            }
        )
    return out


def _expm(a: np.ndarray) -> np.ndarray:
    """Matrix exponential by scaling and squaring with a 20-term Taylor series."""
    norm = np.linalg.norm(a, 1)
    s = max(0, int(math.ceil(math.log2(norm))) + 1) if norm > 0 else 0
    x = a / (2.0**s)
    out = np.eye(a.shape[0])
    term = np.eye(a.shape[0])
    for k in range(1, 21):
        term = term @ x / k
        out = out + term
    for _ in range(s):
        out = out @ out
    return out


def _companion(num: Sequence[float], den: Sequence[float]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Controllable canonical (A, B, C) of a strictly proper num/den (highest power first)."""
    den_a = np.asarray(den, dtype=float)
    num_a = np.asarray(num, dtype=float) / den_a[0]
    den_a = den_a / den_a[0]
    n = len(den_a) - 1
    a = np.zeros((n, n))
    a[0, :] = -den_a[1:]
    a[1:, :-1] = np.eye(n - 1)
    b = np.zeros((n, 1))
    b[0, 0] = 1.0
    c = np.zeros((1, n))
    c[0, n - len(num_a):] = num_a
    return a, b, c


def _number(name: str, value, lo: float, hi: float, unit: str) -> float:
    """``value`` as a float within lo..=hi, or an error naming the argument and the value."""
    if isinstance(value, (bool, str, bytes)) or not hasattr(value, "__float__"):
        raise TypeError(f"{name} must be a number, got {type(value).__name__}")
    x = float(value)
    if not (math.isfinite(x) and lo <= x <= hi):
        raise ValueError(f"{name} must be within {lo:g}..={hi:g} {unit}, got {x!r}")
    return x


def linear_fig5(
    mass_kg: float = MASS_KG,
    duration_s: float = 30.0,
    rate_hz: float = 5000.0,
    step_t_s: float = FIG5_STEP_T_S,
) -> dict[str, np.ndarray]:
    """The paper's Fig. 5 on its linear loop: m x'' = T + d, T = K C(s) (r - x - n), with r a
    step of FIG5_STEP_M at ``step_t_s``, d = FIG5_WAVE_N sin(2 pi 0.1 t) N and
    n = FIG5_NOISE_M sin(2 pi 500 t) m. Zero-order-hold exact discretisation at ``rate_hz``.
    Returns arrays t_s, reference_m, error_m, perturbation_n, output_m, thrust_n.
    ``mass_kg`` within 0.01..=100 kg, ``rate_hz`` within 1000..=100000 Hz (above twice the
    500 Hz noise), ``duration_s`` above 0 and at most 10 million samples at ``rate_hz``,
    ``step_t_s`` within [0, duration_s)."""
    mass_kg = _number("mass_kg", mass_kg, 0.01, 100.0, "kg")
    rate_hz = _number("rate_hz", rate_hz, 1000.0, 100000.0, "Hz")
    duration_s = _number("duration_s", duration_s, 0.0, 1e7 / rate_hz, "s")
    if duration_s == 0.0:
        raise ValueError("duration_s must be above 0 s, got 0.0")
    step_t_s = _number("step_t_s", step_t_s, 0.0, duration_s, "s")
    if step_t_s >= duration_s:
        raise ValueError(f"step_t_s must be below duration_s = {duration_s} s, got {step_t_s!r}")
    num, den = _braver.range_compensator()
    ac, bc, cc = _companion(num, den)
    n = ac.shape[0]
    # z = [x, v, xc]; u = [r, d, noise].
    a = np.zeros((n + 2, n + 2))
    b = np.zeros((n + 2, 3))
    a[0, 1] = 1.0
    a[1, 2:] = cc[0] / mass_kg
    b[1, 1] = 1.0 / mass_kg
    a[2:, 2:] = ac
    a[2:, 0] = -bc[:, 0]
    b[2:, 0] = bc[:, 0]
    b[2:, 2] = -bc[:, 0]
    dt = 1.0 / rate_hz
    m = np.zeros((n + 5, n + 5))
    m[: n + 2, : n + 2] = a * dt
    m[: n + 2, n + 2:] = b * dt
    e = _expm(m)
    ad, bd = e[: n + 2, : n + 2], e[: n + 2, n + 2:]
    steps = int(round(duration_s * rate_hz))
    t = np.arange(steps) * dt
    r = np.where(t >= step_t_s, FIG5_STEP_M, 0.0)
    d = FIG5_WAVE_N * np.sin(2 * math.pi * 0.1 * t)
    noise = FIG5_NOISE_M * np.sin(2 * math.pi * 500.0 * t + 0.5)
    u = np.stack([r, d, noise], axis=1) @ bd.T
    z = np.zeros(n + 2)
    x = np.empty(steps)
    thrust = np.empty(steps)
    c_t = np.concatenate([[0.0, 0.0], cc[0]])
    for k in range(steps):
        x[k] = z[0]
        thrust[k] = c_t @ z
        z = ad @ z + u[k]
    return {"t_s": t, "reference_m": r, "error_m": r - x, "perturbation_n": d, "output_m": x, "thrust_n": thrust}


def six_dof_fig5() -> dict[str, np.ndarray]:
    """The ``paper-fig5`` scenario on the 6-DOF airplane, as Fig. 5's quantities: t_s,
    reference_m and output_m (the step, and the range gained on the point moving at the trim's
    ground speed), error_m (reference - output), perturbation_mps (the wind along the path),
    thrust_n and altitude_m."""
    sim = _braver.Simulator(scenario="paper-fig5")
    r = sim.run()
    t = r["t_s"]
    x0 = sim.range_reference_m(0.0)
    # Before the step the reference is the moving point itself.
    speed = (sim.range_reference_m(0.5) - x0) / 0.5
    point = x0 + speed * t
    reference = np.array([sim.range_reference_m(float(x)) for x in t]) - point
    output = r["north_m"] - point
    return {
        "t_s": t,
        "reference_m": reference,
        "output_m": output,
        "error_m": reference - output,
        "perturbation_mps": r["wind_n_mps"],
        "thrust_n": r["thrust_n"],
        "altitude_m": -r["down_m"],
    }


def step_metrics(t_s: Any, output: Any, step_t_s: float, step: float, band: float = 0.02) -> dict[str, Optional[float]]:
    """Overshoot (% of the step, from the largest output after the step), 10-90 % rise time
    and settling time (the last sample outside ``band`` of the step, from the step; None when
    the response is still outside at its end) of a step response."""
    t_s = np.asarray(t_s)
    output = np.asarray(output)
    after = t_s >= step_t_s
    y, t = output[after], t_s[after]
    peak = float(np.max(y))
    outside = np.abs(y - step) > band * abs(step)
    rise = float(t[np.argmax(y >= 0.9 * step)] - t[np.argmax(y >= 0.1 * step)])
    settling: Optional[float]
    if outside[-1]:
        settling = None
    else:
        settling = float(t[outside][-1] - step_t_s) if outside.any() else 0.0
    return {"overshoot_pct": (peak - step) / step * 100.0, "rise_s": rise, "settling_s": settling}


def claims(
    linear_run: Optional[dict[str, np.ndarray]] = None, six_dof_run: Optional[dict[str, np.ndarray]] = None
) -> list[dict[str, Any]]:
    """Every number the paper states that Braver computes or takes, ours beside it, the
    verdict ("agrees", "differs", "input", "not stated") and, where not "agrees", the reason.
    ``linear_run`` and ``six_dof_run`` are :func:`linear_fig5` and :func:`six_dof_fig5` at
    their defaults, when the caller has them already."""
    out: list[dict[str, Any]] = []

    def claim(what, paper, ours, unit, tol, reason_if_differs, where, verdict=None, reason=""):
        if verdict is None:
            agrees = ours is not None and paper is not None and abs(ours - paper) <= tol
            verdict = "agrees" if agrees else "differs"
            reason = "" if agrees else reason_if_differs
        out.append(
            {
                "claim": what,
                "where": where,
                "paper": paper,
                "ours": None if ours is None else float(ours),
                "unit": unit,
                "tolerance": tol,
                "verdict": verdict,
                "reason": reason,
            }
        )

    def given(what, paper, ours, unit, tol, where, source):
        # A number the model takes from the paper: the row shows it is used as stated.
        if ours is None or abs(ours - paper) > tol:
            raise AssertionError(f"{what}: the model's {ours} is not the paper's {paper}")
        claim(what, paper, ours, unit, tol, "", where, "input", f"an input: {source}")

    num, den = _braver.range_compensator()
    k = num[0]
    zeros = sorted(np.roots(np.asarray(num) / k).real)
    poles = sorted(np.roots(den).real)
    given("compensator gain K", 103510, k, "", 0, "Section IV", "the compensator as the paper gives it")
    for z, ours in zip([-0.945, -0.75], zeros):
        given("compensator zero", z, ours, "1/s", 5e-4, "Section IV", "the compensator as the paper gives it")
    for p, ours in zip([-52.0, -48.0, -20.0, 0.0], poles):
        given("compensator pole", p, ours, "1/s", 1e-6, "Section IV", "the compensator as the paper gives it")
    g = _braver.tf_margins(*figure_system("Fig. 2", MASS_KG))
    pm_plant = g["gain_crossovers"][0][1] if g["gain_crossovers"] else None
    claim("phase margin of the plant with the simple integrator, G(s)/s = 1/(m s^3)", -90.0, pm_plant, "deg", 1e-6,
          "", "Fig. 2")
    why_mass = (
        f"with {MASS_KG} kg (the weight of Table I's lift) the loop gain K/m is 1.48e5; the paper's numbers follow "
        f"from K/m = 2.07e5, i.e. m = {IMPLIED_MASS_KG} kg (the rows at {IMPLIED_MASS_KG} kg)"
    )
    for mass in (MASS_KG, IMPLIED_MASS_KG):
        n_l, d_l = _braver.range_loop(mass)
        m = _braver.tf_margins(n_l, d_l)
        wc, pm, _ = m["gain_crossovers"][0]
        gms = [gm for (_, _, gm) in m["phase_crossovers"]]
        upper = max(gms)
        at = f" (m = {mass} kg)"
        claim("loop crossover (\"BW\")" + at, 4.21, wc, "rad/s", 0.05, why_mass, "Section IV, Fig. 4")
        claim("phase margin" + at, 46.0, pm, "deg", 1.0, why_mass, "Section IV, Fig. 4")
        claim("gain margin" + at, 16.8, upper, "dB", 0.5,
              why_mass + "; the loop is conditionally stable: there is also a lower gain margin of "
              f"{min(gms):.1f} dB at {m['phase_crossovers'][0][0]:.3f} rad/s", "Section IV, Fig. 4")
        info = _braver.tf_step_info(list(n_l), list(np.polyadd(d_l, n_l)), 20.0, 20001)
        claim("step response time" + at, 2.5, info.get("settling_time_s"), "s", 0.5,
              "the paper's 'time response around 2.5 s' is not defined; ours is the 2 % settling time of the "
              f"closed loop, and {why_mass}", "Section IV")
    for tip in data_tips(IMPLIED_MASS_KG):
        what = f"{tip['figure']} data tip: {tip['quantity']} at {tip['omega_radps']:g} rad/s (m = {IMPLIED_MASS_KG} kg)"
        unit = tip["unit"]
        reason = (
            f"over the printed frequency's rounding our curve spans {tip['lo']:.3f} to {tip['hi']:.3f} {unit}, which "
            f"the printed value's rounding (+-{tip['half_unit']:g}) misses by {tip['gap']:.2g} {unit}"
        )
        if tip["quantity"] == "phase":
            reason += " (the loop's phase does not depend on the mass: this is the compensator's)"
        claim(what, tip["paper"], tip["ours"], unit, tip["tolerance"], "", tip["figure"],
              "agrees" if tip["agrees"] else "differs", "" if tip["agrees"] else reason)
    n_l, d_l = _braver.range_loop(MASS_KG)
    w1 = 2 * math.pi * 1.0
    mag, ph = _braver.tf_bode(n_l, d_l, np.array([w1]))
    # |S(j w)| = 1 / |1 + L(j w)|, from L's magnitude and phase.
    lj = mag[0] * complex(math.cos(math.radians(ph[0])), math.sin(math.radians(ph[0])))
    s1 = abs(1.0 / (1.0 + lj))
    claim("turbulence rejected up to 1 Hz: sensitivity at 1 Hz at most 1", 1.0, s1, "", 0.0,
          f"at 1 Hz the loop gain is {mag[0]:.2f}: the sensitivity is {s1:.2f} > 1, so a 1 Hz disturbance is amplified, "
          "not rejected", "Section IV, requirements")
    if s1 <= 1.0:
        out[-1]["verdict"], out[-1]["reason"] = "agrees", ""
    ac = _braver.Aircraft()
    af = ac.airframe()
    aero = ac.derivatives()
    mass_kg = af["mass"]["mass_kg"]
    given("minimum theoretical lift: the weight m g", TABLE_I_LIFT_N, mass_kg * G0_MPS2, "N", 0.005, "Table I",
          f"the paper states no mass; the model's {mass_kg} kg is the mass this lift carries")
    given("wing span", 1.32, af["wing"]["span_m"], "m", 1e-9, "Table I", "the airframe's geometry")
    given("wing chord", 0.22, af["wing"]["chord_m"], "m", 1e-9, "Table I", "the airframe's geometry")
    given("aspect ratio", 6.0, af["wing"]["span_m"] / af["wing"]["chord_m"], "", 0.05, "Table I",
          "the airframe's span over its chord")
    given("air density", 1.1549, ac.derivatives_at(7.0)["dynamic_pressure_pa"] / (0.5 * 49.0), "kg/m^3", 1e-6,
          "Section V-A", "the model's air")
    wing_cl = aero["wing_lift_slope_per_rad"] * (math.radians(5.0) - aero["wing_zero_lift_alpha_rad"])
    given("wing lift coefficient at 5 deg", 0.83, wing_cl, "", 1e-9, "Section V-A",
          "the GOE 256 airfoil's data the wing's lift curve is fitted to")
    # Ours is the airplane's angle of attack at the lift peak; the wing meets the air at that
    # plus its incidence.
    given("stall angle of the wing", 15.0, math.degrees(aero["alpha_stall_rad"]) + af["wing"]["incidence_deg"],
          "deg", 0.01, "Section V-A", "the GOE 256 airfoil's data")
    # The paper: "the lift that supports the weight of the airplane is obtained at alpha = 5 deg"
    # at the take-off speed of 7 m/s. Ours: the level trim, whose wing meets the air at the
    # airplane's angle of attack plus the wing's incidence; the tail's down-load and the
    # thrust's share of the lift are in it.
    trim7 = ac.trim(7.0)
    wing_deg = math.degrees(trim7["alpha_rad"]) + af["wing"]["incidence_deg"]
    claim("wing angle of attack carrying the weight at 7 m/s", 5.0, wing_deg, "deg", 0.5,
          "beyond the rounding of the paper's whole degree", "Section V-A")
    step = linear_fig5(MASS_KG, duration_s=FIG5_STEP_T_S + 5.0)
    claim("thrust the 5 m step asks (not stated by the paper)", None, float(np.max(np.abs(step["thrust_n"]))),
          "N", 0.0, "", "Fig. 5", "not stated",
          "the paper gives no thrust; this is the linear loop's peak in the Fig. 5 run, beyond any motor of a "
          "0.7 kg airplane: a real loop saturates (the controller's anti-windup)")
    lin_run = linear_fig5(MASS_KG) if linear_run is None else linear_run
    lin = step_metrics(lin_run["t_s"], lin_run["output_m"], FIG5_STEP_T_S, FIG5_STEP_M)
    six = six_dof_fig5() if six_dof_run is None else six_dof_run
    dof = step_metrics(six["t_s"], six["output_m"], FIG5_STEP_T_S, FIG5_STEP_M)
    tail = lin_run["t_s"] > 20.0
    lin_error = float(np.max(np.abs(lin_run["error_m"][tail])))
    why = {
        "overshoot_pct": ("the 6-DOF loop's thrust saturates (the motor gives at most "
                          f"{float(np.max(six['thrust_n'])):.2f} N and cannot pull back): the step is flown "
                          "at full throttle and then with none, without the linear loop's overshoot; its "
                          "peak is the 0.1 Hz wind's push"),
        "rise_s": "the saturated thrust accelerates the 0.7 kg airplane at about 3 m/s^2, not 140",
        "settling_s": "the saturated approach, then the 0.1 Hz wind moving the airplane within the 2 % band",
    }
    names = {"overshoot_pct": ("step overshoot", "%"), "rise_s": ("step 10-90 % rise time", "s"),
             "settling_s": ("step 2 % settling time", "s")}
    for key, (what, unit) in names.items():
        reason = "the paper shows Fig. 5 without the number; the linear loop as it simulated it"
        if lin[key] is None:
            reason = (f"never within 2 % of the 5 m: the 0.1 Hz force of {FIG5_WAVE_N:g} N keeps the linear loop's "
                      f"error at +-{lin_error:.2f} m (the closed loop alone settles in the row 'step response time')")
        claim(f"Fig. 5 {what}, linear loop", None, lin[key], unit, 0.0, "", "Fig. 5", "not stated", reason)
        claim(f"Fig. 5 {what}, 6-DOF airplane (paper-fig5)", None, dof[key], unit, 0.0, "", "Fig. 5", "not stated",
              why[key])
    return out


def _markdown(rows: list[dict[str, Any]]) -> str:
    lines = [
        "# The paper's claims, reproduced",
        "",
        "| claim | where | paper | ours | unit | tolerance | verdict | reason |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        paper = "-" if r["paper"] is None else f"{r['paper']:g}"
        ours = "-" if r["ours"] is None else f"{r['ours']:.4g}"
        tol = "-" if r["verdict"] == "not stated" else f"{r['tolerance']:.2g}"
        lines.append(
            f"| {r['claim']} | {r['where']} | {paper} | {ours} | {r['unit']} | {tol} | {r['verdict']} | {r['reason']} |"
        )
    return "\n".join(lines) + "\n"


def write(out_dir: str) -> dict[str, str]:
    """Writes the four figures and the claims table into ``out_dir``; returns the paths."""
    if not isinstance(out_dir, (str, os.PathLike)):
        raise TypeError(f"out_dir must be a path, got {type(out_dir).__name__}")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from . import plot

    os.makedirs(out_dir, exist_ok=True)
    paths: dict[str, str] = {}
    w = np.logspace(-2, 3, 800)

    def tips_of(figure: str) -> list[tuple[float, str, float]]:
        return [(float(wt), q, float(v)) for (f, wt, q, v) in DATA_TIPS if f == figure]

    fig4 = plot.bode(*figure_system("Fig. 4", IMPLIED_MASS_KG), w,
                     title=f"Fig. 4: loop K C(s) G(s), m = {IMPLIED_MASS_KG} kg (the paper's data tips); "
                           f"dashed m = {MASS_KG} kg",
                     tips=tips_of("Fig. 4"), label=f"m = {IMPLIED_MASS_KG} kg")
    mag7, ph7 = bode_db(*figure_system("Fig. 4", MASS_KG), w)
    fig4.axes[0].semilogx(w, mag7, "--", color="0.5", label=f"m = {MASS_KG} kg")
    fig4.axes[1].semilogx(w, ph7, "--", color="0.5")
    fig4.axes[0].legend(fontsize=8, loc="upper right")
    figs = {
        "fig2": plot.bode(*figure_system("Fig. 2", MASS_KG), np.logspace(-1, 1, 400),
                          title=f"Fig. 2: G(s)/s = 1/(m s^3), m = {MASS_KG} kg: phase -270 deg, MP = -90 deg"),
        "fig3": plot.bode(*figure_system("Fig. 3", IMPLIED_MASS_KG), w,
                          title=f"Fig. 3: compensator K C(s)/m, m = {IMPLIED_MASS_KG} kg (the paper's data tips)",
                          margins=False, tips=tips_of("Fig. 3")),
        "fig4": fig4,
    }
    lin = linear_fig5(MASS_KG)
    six = six_dof_fig5()
    fig, ax = plt.subplots(3, 1, sharex=True, figsize=(8, 8))
    ax[0].plot(lin["t_s"], lin["error_m"], label="linear loop (the paper's Simulink model)")
    ax[0].plot(six["t_s"], six["error_m"], label="6-DOF airplane, paper-fig5")
    ax[0].set_ylabel("Error (m)")
    ax[0].set_ylim(-5.0, 5.0)
    ax[0].legend(fontsize=8, loc="upper right")
    ax[1].plot(lin["t_s"], lin["perturbation_n"], label=f"linear: {FIG5_WAVE_N:g} N at the plant input (N)")
    ax[1].plot(six["t_s"], six["perturbation_mps"], label="6-DOF: wind along the path (m/s)")
    ax[1].set_ylabel("Perturbation")
    ax[1].legend(fontsize=8, loc="upper right")
    ax[2].plot(lin["t_s"], lin["output_m"], label="linear loop")
    ax[2].plot(six["t_s"], six["output_m"], label="6-DOF: range gained on the moving point")
    ax[2].plot(lin["t_s"], lin["reference_m"], "k:", lw=1, label="reference")
    ax[2].set_ylabel("Output (m)")
    ax[2].set_ylim(0.0, 10.0)
    ax[2].set_xlabel("time (s)")
    ax[2].set_xlim(0.0, 30.0)
    ax[2].legend(fontsize=8, loc="upper right")
    for a in ax:
        a.grid(True, alpha=0.3)
    fig.suptitle(f"Fig. 5: a {FIG5_STEP_M:g} m step at {FIG5_STEP_T_S:g} s under a 0.1 Hz perturbation and sensor noise")
    fig.tight_layout()
    figs["fig5"] = fig
    for name, f in figs.items():
        path = os.path.join(out_dir, f"{name}.png")
        f.savefig(path, dpi=100)
        plt.close(f)
        paths[name] = path
    rows = claims(lin, six)
    paths["claims.json"] = os.path.join(out_dir, "claims.json")
    with open(paths["claims.json"], "w", encoding="utf-8") as fh:
        json.dump(rows, fh, indent=2)
    paths["claims.md"] = os.path.join(out_dir, "claims.md")
    with open(paths["claims.md"], "w", encoding="utf-8") as fh:
        fh.write(_markdown(rows))
    return paths


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``python -m braver.paper --out DIR``."""
    parser = argparse.ArgumentParser(prog="python -m braver.paper", description=(__doc__ or "").split("\n")[0])
    parser.add_argument("--out", required=True, help="directory for the figures and the claims table")
    args = parser.parse_args(argv)
    paths = write(args.out)
    for name, path in paths.items():
        print(f"{name}: {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
