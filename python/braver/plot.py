"""Plots of Braver results with matplotlib (``pip install braver[plot]``).

Each function returns the matplotlib ``Figure`` so the caller can save or show it; nothing is
computed here that the core does not return.
"""

from __future__ import annotations

import math

import numpy as np

from . import _braver


def _pyplot():
    try:
        import matplotlib.pyplot as plt
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError("braver.plot needs matplotlib: pip install 'braver[plot]'") from exc
    return plt


def flight(result: dict, title: str = "Braver simulation"):
    """Altitude, airspeed, attitude and commands of a :func:`braver.simulate` result."""
    plt = _pyplot()
    t = result["t_s"]
    fig, ax = plt.subplots(4, 1, sharex=True, figsize=(8, 9))
    ax[0].plot(t, -result["down_m"])
    ax[0].set_ylabel("altitude (m)")
    ax[1].plot(t, result["airspeed_mps"])
    ax[1].set_ylabel("airspeed (m/s)")
    for key, label in (("roll_rad", "roll"), ("pitch_rad", "pitch"), ("yaw_rad", "yaw")):
        ax[2].plot(t, np.degrees(result[key]), label=label)
    ax[2].set_ylabel("attitude (deg)")
    ax[2].legend(loc="upper right")
    for key, label in (("aileron_rad", "aileron"), ("elevator_rad", "elevator"), ("rudder_rad", "rudder")):
        ax[3].plot(t, np.degrees(result[key]), label=label)
    ax[3].plot(t, 10.0 * result["throttle"], "k--", label="throttle x10")
    ax[3].set_ylabel("commands (deg)")
    ax[3].set_xlabel("time (s)")
    ax[3].legend(loc="upper right")
    for a in ax:
        a.grid(True, alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def bode(num, den, omega_radps=None, title: str = "Bode diagram", margins: bool = True):
    """Bode magnitude and phase of num/den, with every gain and phase crossover marked."""
    plt = _pyplot()
    if omega_radps is None:
        omega_radps = np.logspace(-2, 3, 1000)
    omega_radps = np.asarray(omega_radps, dtype=float)
    mag, phase = _braver.tf_bode(list(num), list(den), omega_radps)
    # Draw the phase in the usual branch, starting within (-360, 0] deg (a type-3 loop starts
    # at -270 deg, not +90); the shift is a whole number of turns, so nothing else changes.
    phase = phase - 360.0 * math.ceil(phase[0] / 360.0)
    fig, (am, ap) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
    am.semilogx(omega_radps, 20.0 * np.log10(mag))
    am.axhline(0.0, color="k", lw=0.5)
    am.set_ylabel("magnitude (dB)")
    ap.semilogx(omega_radps, phase)
    ap.axhline(-180.0, color="k", lw=0.5)
    ap.set_ylabel("phase (deg)")
    ap.set_xlabel("frequency (rad/s)")
    if margins:
        m = _braver.tf_margins(list(num), list(den))
        for item in m.get("gain_crossovers", []):
            w = item[0]
            if math.isfinite(w):
                am.axvline(w, color="g", ls=":", lw=1)
                ap.axvline(w, color="g", ls=":", lw=1)
        for item in m.get("phase_crossovers", []):
            w = item[0]
            if math.isfinite(w):
                am.axvline(w, color="r", ls=":", lw=1)
                ap.axvline(w, color="r", ls=":", lw=1)
    for a in (am, ap):
        a.grid(True, which="both", alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    return fig


#: The colours of the levels' bands: Level 1, 2, 3 and beyond Level 3.
_LEVEL_COLOURS = ("#b7e4b0", "#ffe9a8", "#f9c198", "#f4a3a3")


def handling(rows, title: str = "Flying qualities against MIL-F-8785C, Class I"):
    """Each requirement of :meth:`braver.Aircraft.handling_qualities` over its airspeed sweep.

    ``rows`` is the list that method returns (one phase). One panel per requirement: the
    airplane's value against airspeed, over the bands of Levels 1, 2 and 3 (green, yellow,
    orange; red beyond Level 3) that the specification's bounds give at each airspeed (the
    short-period frequency's bounds move with n/alpha). A stable mode's time to double is
    infinite and drawn as a marker at the top of its panel.
    """
    plt = _pyplot()
    rows = list(rows)
    if not rows:
        raise ValueError("rows must hold at least one airspeed's flying qualities")
    phases = {r["phase"] for r in rows}
    if len(phases) != 1:
        raise ValueError(f"rows must be of one flight phase, got {sorted(phases)}")
    v = np.array([r["airspeed_mps"] for r in rows], dtype=float)
    n_req = len(rows[0]["checks"])
    cols = 3
    nrows = int(math.ceil(n_req / cols))
    fig, axes = plt.subplots(nrows, cols, sharex=True, figsize=(4.2 * cols, 2.8 * nrows), squeeze=False)
    big = 1e12
    for j in range(n_req):
        ax = axes[j // cols][j % cols]
        req = rows[0]["checks"][j]["requirement"]
        values = np.array(
            [np.nan if r["checks"][j]["value"] is None else r["checks"][j]["value"] for r in rows],
            dtype=float,
        )
        stable = np.array([r["checks"][j]["value"] is None for r in rows])

        def bound(level, key, missing):
            return np.array(
                [
                    missing if r["checks"][j]["requirement"]["levels"][level][key] is None
                    else r["checks"][j]["requirement"]["levels"][level][key]
                    for r in rows
                ],
                dtype=float,
            )

        finite = [x for x in values if math.isfinite(x)]
        for level in range(3):
            for key in ("min", "max"):
                finite += [x for x in bound(level, key, np.nan) if math.isfinite(x)]
        lo, hi = (min(finite), max(finite)) if finite else (0.0, 1.0)
        pad = 0.15 * (hi - lo) if hi > lo else max(abs(hi), 1.0) * 0.5
        y0, y1 = lo - pad, hi + pad
        ax.axhspan(y0, y1, color=_LEVEL_COLOURS[3], lw=0)
        for level in (2, 1, 0):
            ax.fill_between(
                v, bound(level, "min", -big), bound(level, "max", big),
                color=_LEVEL_COLOURS[level], lw=0, label=f"Level {level + 1}",
            )
        ax.plot(v, values, "k.-", label="airplane")
        if stable.any():
            ax.plot(v[stable], np.full(stable.sum(), y1 - 0.5 * pad), "k^", label="stable")
        ax.set_ylim(y0, y1)
        ax.set_xlim(v.min(), v.max() if v.max() > v.min() else v.min() + 1.0)
        ax.set_title(f"{req['mode']}: {req['quantity']}\n({req['clause']})", fontsize=8)
        ax.tick_params(labelsize=7)
        if j // cols == nrows - 1:
            ax.set_xlabel("airspeed (m/s)", fontsize=8)
    for j in range(n_req, nrows * cols):
        axes[j // cols][j % cols].set_visible(False)
    axes[0][0].legend(fontsize=6, loc="best")
    fig.suptitle(f"{title}, phase {rows[0]['phase']}")
    fig.tight_layout()
    return fig
