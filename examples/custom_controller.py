"""A custom controller through `braver.Simulator`: a hand-written PID on the pitch attitude
through the elevator, flown open loop on the 6-DOF model step by step.

    python examples/custom_controller.py

The simulator starts trimmed at 7 m/s with a 10 deg pitch upset; every 10 ms (100 Hz) the PID
reads the true pitch from `Simulator.state` and commands the elevator, the other controls
left out of `controls=` and so kept at the trim. Signs: a positive elevator is trailing edge
down, a nose-down moment, so the elevator is minus the gain times the pitch error.
"""

import math

import braver

sim = braver.Simulator(bank_deg=0.0, pitch_deg=10.0, turbulence_w20_mps=0.0, sensors=False)
trim = sim.trim_controls
theta_trim = braver.Aircraft().trim(7.0)["theta_rad"]
kp, ki, kd = 1.2, 0.6, 0.15  # rad of elevator per rad, per rad s, per rad/s
integral = 0.0
steps_per_cycle = 10  # the physics runs at 1 kHz
dt = steps_per_cycle * 1e-3
pitch_log = []
for _ in range(800):  # 8 s
    state = sim.state
    theta = state["pitch_rad"]
    q = state["omega_body_radps"][1]
    error = theta_trim - theta
    integral += error * dt
    elevator = trim["elevator_rad"] - (kp * error + ki * integral - kd * q)
    elevator = max(-0.4, min(0.4, elevator))
    sim.step(steps_per_cycle, controls={"elevator_rad": elevator})
    pitch_log.append(theta)
final_error_deg = math.degrees(theta_trim - pitch_log[-1])
print(f"pitch upset of 10 deg: error after 8 s {final_error_deg:+.3f} deg "
      f"(largest {max(abs(math.degrees(theta_trim - p)) for p in pitch_log):.2f} deg)")
