"""Linear models of the Braver about any steady trim, for python-control.

:func:`linearize` linearises the 6-DOF model (central differences on the full model) about a
steady trim, level, climbing or in a steady zero-sideslip turn at a bank, with the attitude
as Euler-angle perturbations (psi, theta, phi, eq. (3)'s eta), and returns a
``control.StateSpace`` whose states, inputs and outputs are named with their units when
python-control is installed, or a :class:`LinearModel` of numpy arrays when it is not.

``subsystem`` picks the states:

- ``"full"``: all 13, ``north_m east_m down_m u_mps v_mps w_mps psi_rad theta_rad phi_rad
  p_radps q_radps r_radps rotor_speed_radps`` (body velocities and rates, NED position);
  the position and the heading are neutral (nothing depends on them), so its DC gain is
  infinite;
- ``"reduced"``: without the neutral states (north, east, down, psi): the coupled 9-state
  system whose eigenvalues are :meth:`braver.Aircraft.modes`';
- ``"longitudinal"``: ``u_mps w_mps q_radps theta_rad rotor_speed_radps`` with the inputs
  ``elevator_rad, throttle``;
- ``"lateral"``: ``v_mps p_radps r_radps phi_rad`` with ``aileron_rad, rudder_rad``.

The subsystems are the blocks of the full matrices; at a symmetric (straight) trim the two sets
nearly decouple (the propeller's gyroscopic moment and the aileron holding its torque couple
them a little), in a turn they couple more: ``"reduced"`` keeps the coupling.

The outputs are the states and, where their states are in the subsystem, the linearised
``airspeed_mps`` (|v|), ``alpha_rad`` (atan2(w, u)) and ``beta_rad`` (asin(v / V)).
Signs are the model's (docs/model.md, "Frames and conventions"): body axes forward, right,
down; a positive aileron rolls right, a positive elevator is trailing edge down (nose down), a
positive rudder is trailing edge left (nose left); psi, theta, phi are yaw, pitch and roll.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Optional

import numpy as np

from . import _braver

#: The inputs' names, in order: the three surfaces (rad) and the throttle (0..1).
INPUT_NAMES = ("aileron_rad", "elevator_rad", "rudder_rad", "throttle")
#: The full model's states, in order.
STATE_NAMES = tuple(_braver.LINEAR_STATE_NAMES)

SUBSYSTEMS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "full": (STATE_NAMES, INPUT_NAMES),
    "reduced": (
        ("u_mps", "v_mps", "w_mps", "theta_rad", "phi_rad", "p_radps", "q_radps", "r_radps", "rotor_speed_radps"),
        INPUT_NAMES,
    ),
    "longitudinal": (("u_mps", "w_mps", "q_radps", "theta_rad", "rotor_speed_radps"), ("elevator_rad", "throttle")),
    "lateral": (("v_mps", "p_radps", "r_radps", "phi_rad"), ("aileron_rad", "rudder_rad")),
}


@dataclass
class LinearModel:
    """x' = A x + B u, y = C x + D u about a trim, in deviations from it (SI, radians)."""

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray
    state_names: list[str]
    input_names: list[str]
    output_names: list[str]
    #: The trim linearised about (:meth:`braver.Aircraft.trim_steady`'s dict).
    trim: dict[str, Any] = field(default_factory=dict)


def _outputs(states: tuple[str, ...], vel: tuple[float, float, float]) -> tuple[list[str], np.ndarray]:
    """The output names and C: the states, then airspeed, alpha and beta where they are defined."""
    n = len(states)
    names = list(states)
    rows = [np.eye(n)]
    idx = {s: i for i, s in enumerate(states)}
    u0, v0, w0 = vel
    speed = math.sqrt(u0 * u0 + v0 * v0 + w0 * w0)

    def row(coeffs: dict[str, float]) -> np.ndarray:
        r = np.zeros((1, n))
        for s, c in coeffs.items():
            r[0, idx[s]] = c
        return r

    has = set(states)
    if {"u_mps", "w_mps"} <= has:
        dv = {"u_mps": u0 / speed, "w_mps": w0 / speed}
        if "v_mps" in has:
            dv["v_mps"] = v0 / speed
        names.append("airspeed_mps")
        rows.append(row(dv))
        names.append("alpha_rad")
        rows.append(row({"u_mps": -w0 / (u0 * u0 + w0 * w0), "w_mps": u0 / (u0 * u0 + w0 * w0)}))
    if "v_mps" in has:
        # beta = asin(v / V): d beta = (dv - v0 dV / V) / (V cos beta).
        cos_beta = math.sqrt(max(1.0 - (v0 / speed) ** 2, 1e-300))
        coeffs = {"v_mps": 1.0 / (speed * cos_beta)}
        if {"u_mps", "w_mps"} <= has:
            for s, c in (("u_mps", u0), ("v_mps", v0), ("w_mps", w0)):
                coeffs[s] = coeffs.get(s, 0.0) - v0 * c / (speed**3 * cos_beta)
        names.append("beta_rad")
        rows.append(row(coeffs))
    return names, np.vstack(rows)


def linearize(
    airspeed_mps: float = 7.0,
    flight_path_rad: float = 0.0,
    bank_rad: float = 0.0,
    subsystem: str = "full",
    aircraft: Optional[Any] = None,
    as_arrays: bool = False,
) -> Any:
    """The linear model about the steady trim at ``airspeed_mps``, ``flight_path_rad`` (positive
    climbs) and ``bank_rad`` (positive right wing down, a right turn; 0 flies straight).

    Returns a ``control.StateSpace`` named by its states, inputs and outputs (units in the
    names) when python-control is installed and ``as_arrays`` is false, else a
    :class:`LinearModel`. ``aircraft`` is a :class:`braver.Aircraft` (default: the Braver).
    A trim that does not exist raises ValueError with its reason.
    """
    if subsystem not in SUBSYSTEMS:
        raise ValueError(f"subsystem must be one of {sorted(SUBSYSTEMS)}, got {subsystem!r}")
    if not isinstance(as_arrays, bool):
        raise TypeError(f"as_arrays must be a bool, got {as_arrays!r}")
    if aircraft is None:
        aircraft = _braver.Aircraft()
    elif not isinstance(aircraft, _braver.Aircraft):
        raise TypeError(f"aircraft must be a braver.Aircraft, got {type(aircraft).__name__}")
    lin = aircraft.linear_model(airspeed_mps, flight_path_rad, bank_rad)
    states, inputs = SUBSYSTEMS[subsystem]
    si = [STATE_NAMES.index(s) for s in states]
    ui = [INPUT_NAMES.index(u) for u in inputs]
    a = np.asarray(lin["a"])[np.ix_(si, si)]
    b = np.asarray(lin["b"])[np.ix_(si, ui)]
    vel = tuple(float(x) for x in _trim_velocity(lin["trim"]))
    outputs, c = _outputs(states, vel)  # type: ignore[arg-type]
    d = np.zeros((c.shape[0], len(inputs)))
    model = LinearModel(a, b, c, d, list(states), list(inputs), outputs, lin["trim"])
    if as_arrays:
        return model
    try:
        import control
    except ImportError:
        return model
    return control.ss(a, b, c, d, states=list(states), inputs=list(inputs), outputs=outputs,
                      name=f"braver_{subsystem}")


def _trim_velocity(trim: dict[str, Any]) -> tuple[float, float, float]:
    """The trim's body velocity (u, v, w), m/s: zero sideslip, at the angle of attack."""
    v = trim["airspeed_mps"]
    alpha = trim["alpha_rad"]
    return (v * math.cos(alpha), 0.0, v * math.sin(alpha))


__all__ = ["INPUT_NAMES", "LinearModel", "STATE_NAMES", "SUBSYSTEMS", "linearize"]
