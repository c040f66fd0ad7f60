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
