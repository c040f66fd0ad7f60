"""Linear analysis and discrete compensators (braver-control), as MATLAB's Control Toolbox
was used in the paper. Transfer functions are given as coefficient lists, highest power first
(``margins(num, den)``), or as one continuous-time SISO system of python-control
(``control.TransferFunction``, or anything with ``.num``/``.den`` of that shape) or
scipy.signal (``lti``, ``TransferFunction``, ``ZerosPolesGain``, ``StateSpace``) in place of
``num, den`` (``margins(sys)``, ``bode(sys, omega)``); :func:`to_scipy` and :func:`to_control`
convert coefficients back.
"""

from __future__ import annotations

import math
from typing import Any, Optional

import numpy as np

from . import _braver
from ._braver import (
    RangeController,
    butter_lowpass,
    range_compensator,
    range_discrete_margins,
    range_loop,
    sosfilt,
)


def _is_system(obj: Any) -> bool:
    return hasattr(obj, "to_tf") or (hasattr(obj, "num") and hasattr(obj, "den"))


def coefficients(system: Any) -> tuple[list[float], list[float]]:
    """(num, den) of a continuous-time SISO python-control or scipy.signal system."""
    dt = getattr(system, "dt", None)
    if dt not in (None, 0, 0.0):
        raise ValueError(f"system must be continuous-time, got a discrete one (dt = {dt})")
    if not hasattr(system, "num") and hasattr(system, "to_tf"):
        system = system.to_tf()
    num, den = system.num, system.den
    # python-control keeps one polynomial per output and input: num[0][0].
    if isinstance(num, (list, tuple)) and num and isinstance(num[0], (list, tuple)):
        if len(num) != 1 or len(num[0]) != 1:
            raise ValueError("system must be single-input single-output")
        num, den = num[0][0], den[0][0]
    num, den = np.atleast_1d(np.asarray(num, dtype=float)), np.atleast_1d(np.asarray(den, dtype=float))
    if num.ndim != 1 or den.ndim != 1:
        raise ValueError("system must be single-input single-output")
    return [float(x) for x in num], [float(x) for x in den]


def _split(num: Any, den: Any, rest: tuple[Any, ...]) -> tuple[Any, ...]:
    """(num, den, *rest) whether the caller gave coefficients or one system."""
    if _is_system(num):
        n, d = coefficients(num)
        return (n, d) + tuple(a for a in (den,) + rest if a is not _UNSET)
    return (num, den) + tuple(a for a in rest if a is not _UNSET)


_UNSET: Any = object()


def margins(num: Any, den: Any = _UNSET) -> dict[str, Any]:
    """Every gain and phase crossover, delay margin, peak sensitivity, closed-loop bandwidth of
    the loop num/den (or of one system)."""
    return _braver.tf_margins(*_split(num, den, ()))


def bode(num: Any, den: Any = _UNSET, omega_radps: Any = _UNSET) -> tuple[np.ndarray, np.ndarray]:
    """(magnitude, phase in degrees) of num/den (or of one system) at ``omega_radps``."""
    return _braver.tf_bode(*_split(num, den, (omega_radps,)))


def bode_db(num: Any, den: Any = _UNSET, omega_radps: Any = _UNSET) -> tuple[np.ndarray, np.ndarray]:
    """(magnitude in dB, phase in degrees) of num/den (or of one system) at ``omega_radps``,
    the phase in the branch a Bode plot draws: followed continuously from a hundredth of the
    lowest frequency asked (at most 0.01 rad/s), where it is put within (-360, 0] deg (a type-3
    loop starts at -270 deg, not +90). The same at any set of frequencies, one or many."""
    n, d, omega = _split(num, den, (omega_radps,))
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    if w.ndim != 1 or w.size == 0 or not np.all(np.isfinite(w)) or np.any(w <= 0):
        raise ValueError(f"omega_radps must be positive finite frequencies in rad/s, got {omega!r}")
    w_ref = min(float(w.min()), 1.0) * 1e-2
    # The phase is unwrapped along a dense grid from w_ref through every asked frequency.
    grid = np.union1d(np.logspace(math.log10(w_ref), math.log10(float(w.max())), 2000), w)
    mag, phase = _braver.tf_bode(n, d, grid)
    phase = phase - 360.0 * math.ceil(phase[0] / 360.0)
    at = np.searchsorted(grid, w)
    return 20.0 * np.log10(mag[at]), phase[at]


def step(num: Any, den: Any = _UNSET, t_final_s: Any = _UNSET, n: Any = _UNSET) -> tuple[np.ndarray, np.ndarray]:
    """(t_s, y): the exact unit-step response on n samples up to t_final_s."""
    return _braver.tf_step(*_split(num, den, (t_final_s, n)))


def impulse(num: Any, den: Any = _UNSET, t_final_s: Any = _UNSET, n: Any = _UNSET) -> tuple[np.ndarray, np.ndarray]:
    """(t_s, y): the exact unit-impulse response."""
    return _braver.tf_impulse(*_split(num, den, (t_final_s, n)))


def step_info(num: Any, den: Any = _UNSET, t_final_s: Any = _UNSET, n: Any = _UNSET) -> dict[str, Any]:
    """Rise time (10-90 %), settling time (2 %), overshoot, peak and steady state of the step."""
    return _braver.tf_step_info(*_split(num, den, (t_final_s, n)))


def discretize(
    num: Any, den: Any = _UNSET, rate_hz: Any = _UNSET, method: str = "tustin", prewarp_radps: Optional[float] = None
) -> dict[str, Any]:
    """Discretise num/den (or one system) at ``rate_hz`` by ``method`` (tustin, zoh, matched):
    the coefficients and the second-order sections."""
    if _is_system(num):
        n, d = coefficients(num)
        return _braver.tf_discretize(n, d, den, method if rate_hz is _UNSET else rate_hz, prewarp_radps)
    return _braver.tf_discretize(num, den, rate_hz, method, prewarp_radps)


def to_scipy(num: Any, den: Any) -> Any:
    """num/den as a ``scipy.signal.TransferFunction``."""
    from scipy import signal

    return signal.TransferFunction(num, den)


def to_control(num: Any, den: Any) -> Any:
    """num/den as a ``control.TransferFunction`` (python-control)."""
    import control

    return control.tf(list(num), list(den))

__all__ = [
    "RangeController",
    "bode",
    "bode_db",
    "butter_lowpass",
    "coefficients",
    "discretize",
    "impulse",
    "margins",
    "range_compensator",
    "range_discrete_margins",
    "range_loop",
    "sosfilt",
    "step",
    "step_info",
    "to_control",
    "to_scipy",
]
