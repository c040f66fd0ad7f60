"""Braver: flight dynamics, control analysis and sensor formats of the Braver mini airplane.

A thin Python front over the Rust core (``braver._braver``). Everything is SI and radians
unless a name says otherwise.

>>> import braver
>>> ac = braver.Aircraft()            # the Braver of the paper
>>> t = ac.trim(7.0)                  # level flight at 7 m/s
>>> 0.0 < t["throttle"] < 1.0
True
"""

from . import _braver
from ._braver import Aircraft, BRAVER_TOML, INPUT_NAMES, STATE_NAMES

__all__ = ["Aircraft", "BRAVER_TOML", "INPUT_NAMES", "STATE_NAMES", "_braver"]
