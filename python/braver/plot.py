"""Plots of Braver results with matplotlib (``pip install braver[plot]``).

Each function returns the matplotlib ``Figure`` so the caller can save or show it; nothing is
computed here that the core does not return.
"""

from __future__ import annotations

import math
from typing import Any, Iterable, Mapping, Optional, Sequence

import numpy as np

from . import _braver
from .control import bode_db


def _pyplot() -> Any:
    try:
        import matplotlib.pyplot as plt
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError("braver.plot needs matplotlib: pip install 'braver[plot]'") from exc
    return plt


def flight(result: Mapping[str, Any], title: str = "Braver simulation") -> Any:
    """Altitude, airspeed, attitude and commands of a :func:`braver.simulate` result against
    time, and its ground track (east against north, equal scales; a mission's path). The yaw is
    unwrapped, so a turn through north draws as one continuous curve, not a jump of 360 deg."""
    plt = _pyplot()
    t = result["t_s"]
    fig = plt.figure(figsize=(12, 9))
    grid = fig.add_gridspec(4, 2, width_ratios=(2.2, 1.0))
    ax = [fig.add_subplot(grid[0, 0])]
    ax += [fig.add_subplot(grid[i, 0], sharex=ax[0]) for i in range(1, 4)]
    ax[0].plot(t, -result["down_m"])
    ax[0].set_ylabel("altitude (m)")
    ax[1].plot(t, result["airspeed_mps"])
    ax[1].set_ylabel("airspeed (m/s)")
    for key, label in (("roll_rad", "roll"), ("pitch_rad", "pitch"), ("yaw_rad", "yaw")):
        angle = np.unwrap(result[key]) if key == "yaw_rad" else result[key]
        ax[2].plot(t, np.degrees(angle), label=label)
    ax[2].set_ylabel("attitude (deg)")
    ax[2].legend(loc="upper right")
    for key, label in (("aileron_rad", "aileron"), ("elevator_rad", "elevator"), ("rudder_rad", "rudder")):
        ax[3].plot(t, np.degrees(result[key]), label=label)
    ax[3].plot(t, 10.0 * result["throttle"], "k--", label="throttle x10")
    ax[3].set_ylabel("commands (deg)")
    ax[3].set_xlabel("time (s)")
    ax[3].legend(loc="upper right")
    track = fig.add_subplot(grid[:, 1])
    track.plot(result["east_m"], result["north_m"])
    track.plot(result["east_m"][0], result["north_m"][0], "go", label="start")
    track.plot(result["east_m"][-1], result["north_m"][-1], "rs", label="end")
    track.set_xlabel("east (m)")
    track.set_ylabel("north (m)")
    track.set_aspect("equal", adjustable="datalim")
    track.set_title("ground track", fontsize=9)
    track.legend(loc="best", fontsize=8)
    for a in ax + [track]:
        a.grid(True, alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def monte_carlo(result: Mapping[str, Any], x: str, y: str, title: Optional[str] = None) -> Any:
    """A Monte Carlo campaign's runs as a scatter of two of its columns (a drawn parameter
    against a metric: the dispersion's effect; two parameters: the success map), each run
    coloured by its outcome (success, hold_error, ground, diverged)."""
    plt = _pyplot()
    for name, column in (("x", x), ("y", y)):
        if column not in result:
            raise ValueError(f"{name} must be a column of the result, got {column!r}; it has {sorted(result)}")
    outcome = np.asarray(result["outcome"], dtype=object)
    xs = np.asarray(result[x], dtype=float)
    ys = np.asarray(result[y], dtype=float)
    fig, ax = plt.subplots(figsize=(7, 5))
    colours = {"success": "tab:green", "hold_error": "tab:orange", "ground": "tab:red", "diverged": "tab:purple"}
    for name, colour in colours.items():
        sel = outcome == name
        if sel.any():
            ax.scatter(xs[sel], ys[sel], s=14, color=colour, label=f"{name} ({int(sel.sum())})")
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    ax.set_title(title or f"{len(outcome)} runs: {y} against {x}")
    fig.tight_layout()
    return fig


def bode(
    num: Sequence[float],
    den: Sequence[float],
    omega_radps: Optional[Sequence[float]] = None,
    title: str = "Bode diagram",
    margins: bool = True,
    tips: Optional[Sequence[tuple[float, str, Optional[float]]]] = None,
    label: Optional[str] = None,
) -> Any:
    """Bode magnitude and phase of num/den, with every gain and phase crossover marked.

    ``tips`` are data tips, as MATLAB prints them on a curve: ``(omega_radps, "magnitude" or
    "phase", paper_value or None)``; each is a marker on the curve labelled with its frequency
    and our value, and the given value beside it ("paper"). The phase is drawn in the branch of
    :func:`braver.control.bode_db`.
    """
    plt = _pyplot()
    if omega_radps is None:
        omega_radps = np.logspace(-2, 3, 1000)
    w = np.asarray(omega_radps, dtype=float)
    mag_db, phase = bode_db(list(num), list(den), w)
    fig, (am, ap) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
    am.semilogx(w, mag_db, label=label)
    am.axhline(0.0, color="k", lw=0.5)
    am.set_ylabel("magnitude (dB)")
    ap.semilogx(w, phase)
    ap.axhline(-180.0, color="k", lw=0.5)
    ap.set_ylabel("phase (deg)")
    ap.set_xlabel("frequency (rad/s)")
    if margins:
        m = _braver.tf_margins(list(num), list(den))
        for item in m.get("gain_crossovers", []):
            if math.isfinite(item[0]):
                am.axvline(item[0], color="g", ls=":", lw=1)
                ap.axvline(item[0], color="g", ls=":", lw=1)
        for item in m.get("phase_crossovers", []):
            if math.isfinite(item[0]):
                am.axvline(item[0], color="r", ls=":", lw=1)
                ap.axvline(item[0], color="r", ls=":", lw=1)
    for i, (w_tip, quantity, given) in enumerate(tips or ()):
        if quantity not in ("magnitude", "phase"):
            raise ValueError(f'tips[{i}]: the quantity must be "magnitude" or "phase", got {quantity!r}')
        if not (isinstance(w_tip, (int, float)) and math.isfinite(w_tip) and w_tip > 0):
            raise ValueError(f"tips[{i}]: the frequency must be a positive number of rad/s, got {w_tip!r}")
        tip_db, tip_deg = bode_db(list(num), list(den), np.array([float(w_tip)]))
        ax, value, unit = (am, tip_db[0], "dB") if quantity == "magnitude" else (ap, tip_deg[0], "deg")
        text = f"{w_tip:g} rad/s: {value:.3g} {unit}"
        if given is not None:
            text += f"\n(paper {given:g})"
        ax.plot([w_tip], [value], "ko", ms=4)
        # Alternate the labels above and below their markers so neighbouring tips stay legible.
        ax.annotate(text, (w_tip, value), textcoords="offset points", xytext=(8, 12 if i % 2 == 0 else -24),
                    fontsize=7, bbox={"boxstyle": "round", "fc": "w", "alpha": 0.8})
    for a in (am, ap):
        a.grid(True, which="both", alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    return fig


#: The colours of the levels' bands: Level 1, 2, 3 and beyond Level 3.
_LEVEL_COLOURS = ("#b7e4b0", "#ffe9a8", "#f9c198", "#f4a3a3")


def handling(rows: Iterable[Mapping[str, Any]], title: str = "Flying qualities against MIL-F-8785C, Class I") -> Any:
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
