"""Braver: flight dynamics, control analysis and sensor formats of the Braver mini airplane.

A thin Python front over the Rust core (``braver._braver``); SI units and radians unless a
name says otherwise.

- ``braver.Aircraft``: the airframe, its derived derivatives, trim, modes, linearisation;
- ``braver.simulate``: a closed-loop flight on the 6-DOF model, numpy arrays out, of the
  keywords or of a scenario (``braver.scenarios()`` lists the built-ins);
- ``braver.monte_carlo``: dispersed flights of a scenario on every core or a Dask cluster,
  one row per run; ``braver.refly`` flies one of them again exactly;
- ``braver.replay``: a flight log's sensor bytes through the controller again (changed gains);
- ``braver.control``: transfer-function analysis (margins, Bode, step), discretisation,
  second-order-section filters, the paper's range loop;
- ``braver.linear``: linear models about any steady trim (level, climb, turn) as
  python-control ``StateSpace`` systems with named states, inputs and outputs;
- ``braver.io``: the sensor wire formats (parse and encode) and MCAP logs;
- ``braver.frames``: pandas DataFrames indexed by time of flights, logs and Monte Carlo runs;
- ``braver.plot``: matplotlib figures of the above.

>>> import braver
>>> ac = braver.Aircraft()            # the Braver of the paper
>>> t = ac.trim(7.0)                  # level flight at 7 m/s
>>> 0.0 < t["throttle"] < 1.0
True
"""

from . import _braver, control, frames, io, linear, plot
from ._braver import (
    BRAVER_TOML,
    INPUT_NAMES,
    STATE_NAMES,
    Aircraft,
    Simulator,
    flight_options,
    replay,
    scenario,
    scenarios,
    simulate,
)
from .monte_carlo import monte_carlo, refly

__all__ = [
    "Aircraft",
    "BRAVER_TOML",
    "INPUT_NAMES",
    "STATE_NAMES",
    "Simulator",
    "control",
    "flight_options",
    "frames",
    "io",
    "linear",
    "monte_carlo",
    "plot",
    "refly",
    "replay",
    "scenario",
    "scenarios",
    "simulate",
]
