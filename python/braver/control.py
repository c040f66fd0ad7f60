"""Linear analysis and discrete compensators (braver-control), as MATLAB's Control Toolbox
was used in the paper. Transfer functions are given as coefficient lists, highest power first.
"""

from ._braver import (
    RangeController,
    butter_lowpass,
    range_compensator,
    range_discrete_margins,
    range_loop,
    sosfilt,
    tf_bode as bode,
    tf_discretize as discretize,
    tf_impulse as impulse,
    tf_margins as margins,
    tf_step as step,
    tf_step_info as step_info,
)

__all__ = [
    "RangeController",
    "bode",
    "butter_lowpass",
    "discretize",
    "impulse",
    "margins",
    "range_compensator",
    "range_discrete_margins",
    "range_loop",
    "sosfilt",
    "step",
    "step_info",
]
