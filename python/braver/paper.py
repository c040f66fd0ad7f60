"""The paper reproduced: ``python -m braver.paper --out DIR``.

Writes the figures of Guerrero et al., *Mini Airplane: Design, Aerodynamic Modeling and
Stability* (CCE 2014), Section IV, from Braver's own model and laws, and a table of every
number the paper states beside ours with a verdict:

- ``fig2.png``: Bode of the uncompensated range plant G(s) = 1/(m s^2), m = 0.7 kg (Table I);
- ``fig3.png``: Bode of the compensator K C(s), K = 103510;
- ``fig4.png``: Bode of the loop K C(s) G(s) with every gain and phase crossover marked;
- ``fig5.png``: the Fig. 5 experiment: error, perturbation and output of the linear loop as the
  paper simulated it (a 5 m reference step, a 0.1 Hz wave of 7 dB at the plant input, a 500 Hz
  wave of 2 dB on the sensor; integrated exactly at 5 kHz, which resolves the 500 Hz wave), and
  the ``paper-fig5`` scenario on the 6-DOF airplane: the same compensator closed on the range
  to a point moving at the trim's ground speed (a fixed-wing airplane cannot hold a fixed x;
  see ``src/range_pilot.rs``), its thrust within the motor's [0, T_max], the altitude and
  heading holds giving law (15) its attitude;
- ``claims.md`` and ``claims.json``: the claims table.

Uses matplotlib with the non-interactive Agg backend.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from typing import Optional, Sequence

import numpy as np

from . import _braver

#: Table I's mass, kg.
MASS_KG = 0.7
#: The mass that the paper's margins imply, kg (see claims).
IMPLIED_MASS_KG = 0.5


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


def _companion(num: Sequence[float], den: Sequence[float]):
    """Controllable canonical (A, B, C) of a strictly proper num/den (highest power first)."""
    den = np.asarray(den, dtype=float)
    num = np.asarray(num, dtype=float) / den[0]
    den = den / den[0]
    n = len(den) - 1
    a = np.zeros((n, n))
    a[0, :] = -den[1:]
    a[1:, :-1] = np.eye(n - 1)
    b = np.zeros((n, 1))
    b[0, 0] = 1.0
    c = np.zeros((1, n))
    c[0, n - len(num):] = num
    return a, b, c


def _number(name: str, value, lo: float, hi: float, unit: str) -> float:
    """``value`` as a float within lo..=hi, or an error naming the argument and the value."""
    if isinstance(value, (bool, str, bytes)) or not hasattr(value, "__float__"):
        raise TypeError(f"{name} must be a number, got {type(value).__name__}")
    x = float(value)
    if not (math.isfinite(x) and lo <= x <= hi):
        raise ValueError(f"{name} must be within {lo:g}..={hi:g} {unit}, got {x!r}")
    return x


def linear_fig5(mass_kg: float = MASS_KG, duration_s: float = 30.0, rate_hz: float = 5000.0) -> dict:
    """The paper's Fig. 5 on its linear loop: m x'' = T + d, T = K C(s) (r - x - n), with r a
    5 m step at t = 0, d = 10^(7/20) sin(2 pi 0.1 t) N and n = 10^(2/20) sin(2 pi 500 t) m.
    Zero-order-hold exact discretisation at ``rate_hz``. Returns arrays t_s, error_m,
    perturbation_n, output_m, thrust_n. ``mass_kg`` within 0.01..=100 kg, ``rate_hz`` within
    1000..=100000 Hz (above twice the 500 Hz noise), ``duration_s`` above 0 and at most
    10 million samples at ``rate_hz``."""
    mass_kg = _number("mass_kg", mass_kg, 0.01, 100.0, "kg")
    rate_hz = _number("rate_hz", rate_hz, 1000.0, 100000.0, "Hz")
    duration_s = _number("duration_s", duration_s, 0.0, 1e7 / rate_hz, "s")
    if duration_s == 0.0:
        raise ValueError("duration_s must be above 0 s, got 0.0")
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
    r = np.full(steps, 5.0)
    d = 10 ** (7 / 20) * np.sin(2 * math.pi * 0.1 * t)
    noise = 10 ** (2 / 20) * np.sin(2 * math.pi * 500.0 * t + 0.5)
    u = np.stack([r, d, noise], axis=1) @ bd.T
    z = np.zeros(n + 2)
    x = np.empty(steps)
    thrust = np.empty(steps)
    c_t = np.concatenate([[0.0, 0.0], cc[0]])
    for k in range(steps):
        x[k] = z[0]
        thrust[k] = c_t @ z
        z = ad @ z + u[k]
    return {"t_s": t, "error_m": r - x, "perturbation_n": d, "output_m": x, "thrust_n": thrust}


def six_dof_fig5() -> dict:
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


def step_metrics(t_s, output, step_t_s: float, step: float, band: float = 0.02) -> dict:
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
    if outside[-1]:
        settling = None
    else:
        settling = float(t[outside][-1] - step_t_s) if outside.any() else 0.0
    return {"overshoot_pct": (peak - step) / step * 100.0, "rise_s": rise, "settling_s": settling}


def claims() -> list:
    """Every number the paper states that Braver computes, ours beside it, and the verdict."""
    out = []

    def claim(what, paper, ours, unit, tol, reason_if_differs, where):
        agrees = ours is not None and paper is not None and abs(ours - paper) <= tol
        out.append(
            {
                "claim": what,
                "where": where,
                "paper": paper,
                "ours": None if ours is None else float(ours),
                "unit": unit,
                "tolerance": tol,
                "verdict": "agrees" if agrees else "differs",
                "reason": "" if agrees else reason_if_differs,
            }
        )

    num, den = _braver.range_compensator()
    k = num[0]
    zeros = sorted(np.roots(np.asarray(num) / k).real)
    poles = sorted(np.roots(den).real)
    claim("compensator gain K", 103510, k, "", 0, "", "Section IV")
    claim("compensator zero", -0.945, zeros[0], "1/s", 5e-4, "", "Section IV")
    claim("compensator zero", -0.75, zeros[1], "1/s", 5e-4, "", "Section IV")
    for p, ours in zip([-52.0, -48.0, -20.0, 0.0], poles):
        claim("compensator pole", p, ours, "1/s", 1e-6, "", "Section IV")
    g = _braver.tf_margins([1.0 / MASS_KG], [1.0, 0.0, 0.0])
    pm_plant = g["gain_crossovers"][0][1] if g["gain_crossovers"] else None
    claim(
        "phase margin of the uncompensated plant G(s) = 1/(m s^2)",
        -90.0,
        pm_plant,
        "deg",
        1.0,
        "a double integrator has a phase of -180 deg at every frequency, so its phase margin is 0 deg, not -90",
        "Fig. 2",
    )
    for mass in (MASS_KG, IMPLIED_MASS_KG):
        n_l, d_l = _braver.range_loop(mass)
        m = _braver.tf_margins(n_l, d_l)
        wc, pm, _ = m["gain_crossovers"][0]
        gms = [gm for (_, _, gm) in m["phase_crossovers"]]
        upper = max(gms)
        why = (
            f"with Table I's {MASS_KG} kg the loop gain K/m is 1.48e5; the paper's numbers follow from "
            f"K/m = 2.07e5, i.e. m = {IMPLIED_MASS_KG} kg (the rows at {IMPLIED_MASS_KG} kg)"
        )
        at = f" (m = {mass} kg)"
        claim("loop crossover (\"BW\")" + at, 4.21, wc, "rad/s", 0.05, why, "Section IV, Fig. 4")
        claim("phase margin" + at, 46.0, pm, "deg", 1.0, why, "Section IV, Fig. 4")
        claim("gain margin" + at, 16.8, upper, "dB", 0.5,
              why + "; the loop is conditionally stable: there is also a lower gain margin of "
              f"{min(gms):.1f} dB at {m['phase_crossovers'][0][0]:.3f} rad/s", "Section IV, Fig. 4")
    n_l, d_l = _braver.range_loop(MASS_KG)
    cl_num = list(n_l)
    cl_den = list(np.polyadd(d_l, n_l))
    info = _braver.tf_step_info(cl_num, cl_den, 20.0, 20001)
    settling = info.get("settling_time_s")
    claim("step response time", 2.5, settling, "s", 0.5,
          "the paper's 'time response' is not defined; ours is the 2 % settling time of the closed loop at 0.7 kg",
          "Section IV")
    w1 = 2 * math.pi * 1.0
    mag_l = _braver.tf_bode(n_l, d_l, np.array([w1]))[0][0]
    # |S(j w)| = 1 / |1 + L(j w)|, from L's magnitude and phase.
    mag, ph = _braver.tf_bode(n_l, d_l, np.array([w1]))
    lj = mag[0] * complex(math.cos(math.radians(ph[0])), math.sin(math.radians(ph[0])))
    s1 = abs(1.0 / (1.0 + lj))
    claim("turbulence rejected up to 1 Hz: sensitivity at 1 Hz at most 1", 1.0, s1, "", 0.0,
          f"at 1 Hz the loop gain is {mag_l:.2f}: the sensitivity is {s1:.2f} > 1, so a 1 Hz disturbance is amplified, not rejected",
          "Section IV, requirements")
    if s1 <= 1.0:
        out[-1]["verdict"], out[-1]["reason"] = "agrees", ""
    ac = _braver.Aircraft()
    af = ac.airframe()
    aero = ac.derivatives()
    claim("mass", 0.7, af["mass"]["mass_kg"], "kg", 1e-9, "", "Table I")
    claim("wing span", 1.32, af["wing"]["span_m"], "m", 1e-9, "", "Table II")
    claim("wing chord", 0.22, af["wing"]["chord_m"], "m", 1e-9, "", "Table II")
    claim("aspect ratio", 6.0, af["wing"]["span_m"] / af["wing"]["chord_m"], "", 0.05, "", "Table II")
    claim("air density", 1.1549, ac.derivatives_at(7.0)["dynamic_pressure_pa"] / (0.5 * 49.0), "kg/m^3", 1e-6, "",
          "Section V-A")
    wing_cl = aero["wing_lift_slope_per_rad"] * (math.radians(5.0) - aero["wing_zero_lift_alpha_rad"])
    claim("wing lift coefficient at 5 deg", 0.83, wing_cl, "", 1e-9, "", "Section V-A")
    # Ours is the airplane's angle of attack at the lift peak; the wing meets the air at that
    # plus its incidence.
    claim("stall angle of the wing", 15.0, math.degrees(aero["alpha_stall_rad"]) + af["wing"]["incidence_deg"],
          "deg", 0.01, "", "Section V-A")
    step = linear_fig5(MASS_KG, duration_s=5.0)
    claim("thrust the 5 m step asks (not stated by the paper)", None, float(np.max(np.abs(step["thrust_n"]))),
          "N", 0.0,
          "",
          "Fig. 5")
    out[-1]["verdict"] = "not stated"
    out[-1]["reason"] = ("the paper gives no thrust; this is the linear loop's peak in the Fig. 5 run, "
                         "beyond any motor of a 0.7 kg airplane: a real loop saturates (the controller's "
                         "anti-windup)")
    lin = step_metrics(*(linear_fig5(MASS_KG)[k] for k in ("t_s", "output_m")), 0.0, 5.0)
    six = six_dof_fig5()
    dof = step_metrics(six["t_s"], six["output_m"], 1.0, 5.0)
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
        claim(f"Fig. 5 {what}, linear loop", None, lin[key], unit, 0.0, "", "Fig. 5")
        out[-1]["verdict"] = "not stated"
        out[-1]["reason"] = "the paper shows Fig. 5 without the number; the linear loop as it simulated it"
        if lin[key] is None:
            out[-1]["reason"] = ("never within 2 % of the 5 m: the 0.1 Hz force of 7 dB keeps the linear loop's "
                                 "error at +-0.66 m (the closed loop alone settles in 3.69 s, the row 'step "
                                 "response time')")
        claim(f"Fig. 5 {what}, 6-DOF airplane (paper-fig5)", None, dof[key], unit, 0.0, "", "Fig. 5")
        out[-1]["verdict"] = "not stated"
        out[-1]["reason"] = why[key]
    return out


def _markdown(rows: list) -> str:
    lines = [
        "# The paper's claims, reproduced",
        "",
        "| claim | where | paper | ours | unit | verdict | reason |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        paper = "-" if r["paper"] is None else f"{r['paper']:g}"
        ours = "-" if r["ours"] is None else f"{r['ours']:.4g}"
        lines.append(f"| {r['claim']} | {r['where']} | {paper} | {ours} | {r['unit']} | {r['verdict']} | {r['reason']} |")
    return "\n".join(lines) + "\n"


def write(out_dir: str, scenario_seconds: Optional[float] = None) -> dict:
    """Writes the four figures and the claims table into ``out_dir``; returns the paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from . import plot

    os.makedirs(out_dir, exist_ok=True)
    paths = {}
    w = np.logspace(-2, 3, 800)
    figs = {
        "fig2": plot.bode([1.0 / MASS_KG], [1.0, 0.0, 0.0], w, title="Fig. 2: G(s) = 1/(m s^2), m = 0.7 kg",
                          margins=False),
        "fig3": plot.bode(*_braver.range_compensator(), w, title="Fig. 3: compensator K C(s)", margins=False),
        "fig4": plot.bode(*_braver.range_loop(MASS_KG), w,
                          title="Fig. 4: loop K C(s) G(s), m = 0.7 kg, crossovers marked"),
    }
    lin = linear_fig5(MASS_KG)
    six = six_dof_fig5()
    fig, ax = plt.subplots(3, 1, sharex=True, figsize=(8, 8))
    ax[0].plot(lin["t_s"], lin["output_m"], label="linear loop (paper's Simulink model)")
    ax[0].plot(six["t_s"], six["output_m"], label="6-DOF, paper-fig5: range gained on the moving point")
    ax[0].set_ylabel("output (m)")
    ax[0].legend(fontsize=8)
    ax[1].plot(lin["t_s"], lin["error_m"], label="linear loop")
    ax[1].plot(six["t_s"], six["error_m"], label="6-DOF")
    ax[1].set_ylabel("error (m)")
    ax[2].plot(lin["t_s"], lin["perturbation_n"], label="linear: force at the plant input (N)")
    ax[2].plot(six["t_s"], six["perturbation_mps"], label="6-DOF: wind along the path (m/s)")
    ax[2].set_ylabel("perturbation")
    ax[2].set_xlabel("time (s)")
    ax[2].legend(fontsize=8)
    fig.suptitle("Fig. 5: a 5 m step under a 0.1 Hz perturbation and sensor noise")
    fig.tight_layout()
    figs["fig5"] = fig
    for name, f in figs.items():
        path = os.path.join(out_dir, f"{name}.png")
        f.savefig(path, dpi=100)
        plt.close(f)
        paths[name] = path
    rows = claims()
    paths["claims.json"] = os.path.join(out_dir, "claims.json")
    with open(paths["claims.json"], "w", encoding="utf-8") as f:
        json.dump(rows, f, indent=2)
    paths["claims.md"] = os.path.join(out_dir, "claims.md")
    with open(paths["claims.md"], "w", encoding="utf-8") as f:
        f.write(_markdown(rows))
    return paths


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``python -m braver.paper --out DIR``."""
    parser = argparse.ArgumentParser(prog="python -m braver.paper", description=__doc__.split("\n")[0])
    parser.add_argument("--out", required=True, help="directory for the figures and the claims table")
    args = parser.parse_args(argv)
    paths = write(args.out)
    for name, path in paths.items():
        print(f"{name}: {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
