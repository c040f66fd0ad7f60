"""A linearisation into python-control and a loop-shaping check: a pitch-attitude loop on the
elevator, designed on the linear longitudinal model at 10 m/s and checked for its margins.

    python examples/linear_loop_shaping.py

The plant is theta/elevator of `braver.linear.linearize(10.0, subsystem="longitudinal")`, a
`control.StateSpace` named by its states and inputs. A PI compensator with a lead is closed on
it; python-control and `braver.control.margins` give the same margins, and the closed loop's
step settles.
"""

import control
import numpy as np

import braver

lon = braver.linear.linearize(10.0, subsystem="longitudinal")
plant = lon[lon.output_labels.index("theta_rad"), lon.input_labels.index("elevator_rad")]
g = control.ss2tf(plant)
# A positive elevator pitches the nose down: the loop feeds back minus the pitch error.
k = -control.tf([0.8, 1.6], [1.0, 0.0]) * control.tf([1.0, 4.0], [1.0, 20.0]) * 5.0
loop = control.minreal(k * g, verbose=False)
gm, pm, wcg, wcp = control.margin(loop)
ours = braver.control.margins(loop)
wc, pm_ours, _ = ours["gain_crossovers"][0]
print(f"pitch loop at 10 m/s: crossover {wcp:.3f} rad/s, phase margin {pm:.1f} deg "
      f"(braver.control: {wc:.3f} rad/s, {pm_ours:.1f} deg), gain margin {20 * np.log10(gm):.1f} dB")
closed = control.feedback(loop, 1)
info = control.step_info(closed)
print(f"closed-loop step: overshoot {info['Overshoot']:.1f} %, settling {info['SettlingTime']:.2f} s")
assert pm > 45.0 and abs(pm - pm_ours) < 0.1 and abs(wcp - wc) < 1e-3
