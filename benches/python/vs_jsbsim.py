"""A 60 s flight at 1 kHz in JSBSim (its bundled c172x, output disabled, trimmed in cruise) and
in Braver, in the same process, timed with the wall clock; prints each and the ratios. Not a
test and not in CI:

    pip install jsbsim './python'
    python benches/python/vs_jsbsim.py

Like for like: JSBSim's `run()` is its flight dynamics with the c172x's flight control system
(no autopilot engaged), stepped from Python once per 1 ms step as a user scripting it does.
Braver's comparable job is its bare 6-DOF model flown open loop on fixed controls, which
`braver.Simulator.step(controls=...)` does (no turbulence, the controller on the true state,
whose commands are then ignored: a 100 Hz cycle rides along):

- `Braver bare, stepped`: `Simulator.step(1, controls)` from Python 60 000 times (JSBSim's way);
- `Braver bare, one call`: `Simulator.step(60000, controls)`: the same steps in one call;
- the same two with `integrator="adams-bashforth-3"`: like JSBSim's own integrators (by default
  Adams–Bashforth 2 and 3 and rectangular Euler, FGPropagate), one evaluation of the loads a
  step where RK4 takes four;
- `Braver closed loop`: `braver.simulate`, the whole closed loop of the `cruise` flight: the
  6-DOF model with Dryden turbulence, the sensors' bytes, their parsers, the estimator and the
  flight controller, which JSBSim's run does not do.

The medians of 5 repeats.
"""

import statistics
import time

import braver


def jsbsim_minute() -> float:
    import jsbsim

    fdm = jsbsim.FGFDMExec(None)
    fdm.set_debug_level(0)
    fdm.disable_output()
    fdm.load_model("c172x")
    fdm.set_dt(0.001)
    fdm["ic/h-sl-ft"] = 3000.0
    fdm["ic/vc-kts"] = 100.0
    fdm["ic/gamma-deg"] = 0.0
    fdm.run_ic()
    fdm["propulsion/set-running"] = -1
    fdm["simulation/do_simple_trim"] = 1
    start = time.perf_counter()
    for _ in range(60_000):
        fdm.run()
    elapsed = time.perf_counter() - start
    assert fdm.get_sim_time() > 59.9, fdm.get_sim_time()
    return elapsed


def _bare(integrator: str = "rk4") -> "braver.Simulator":
    return braver.Simulator(
        airspeed_mps=8.0, bank_deg=0.0, pitch_deg=0.0, turbulence_w20_mps=0.0, sensors=False, integrator=integrator
    )


def braver_bare_stepped(integrator: str = "rk4") -> float:
    sim = _bare(integrator)
    controls = sim.trim_controls
    step = sim.step
    start = time.perf_counter()
    for _ in range(60_000):
        step(1, controls)
    elapsed = time.perf_counter() - start
    assert sim.steps_taken == 60_000
    return elapsed


def braver_bare_one_call(integrator: str = "rk4") -> float:
    sim = _bare(integrator)
    start = time.perf_counter()
    sim.step(60_000, controls=sim.trim_controls)
    elapsed = time.perf_counter() - start
    assert sim.steps_taken == 60_000
    return elapsed


def braver_closed_loop() -> float:
    # `cruise` is 30 s long: fly the flight of its options for 60 s instead.
    start = time.perf_counter()
    r = braver.simulate(duration_s=60.0, airspeed_mps=8.0, bank_deg=0.0, pitch_deg=0.0, wind_ned_mps=(0.0, 2.0, 0.0))
    elapsed = time.perf_counter() - start
    assert len(r["t_s"]) == 6000
    return elapsed


def main():
    j = statistics.median(jsbsim_minute() for _ in range(5))
    print(f"JSBSim c172x, 60 s at 1 kHz, run() stepped from Python:        {j * 1e3:7.1f} ms")
    for name, job in (
        ("Braver bare 6-DOF, Simulator.step(1) stepped from Python", braver_bare_stepped),
        ("Braver bare 6-DOF, Simulator.step(60000) in one call     ", braver_bare_one_call),
        ("Braver closed loop (sensors, estimator, controller)      ", braver_closed_loop),
        ("Braver bare, Adams-Bashforth 3, step(1) from Python      ", lambda: braver_bare_stepped("adams-bashforth-3")),
        ("Braver bare, Adams-Bashforth 3, step(60000) in one call  ", lambda: braver_bare_one_call("adams-bashforth-3")),
    ):
        b = statistics.median(job() for _ in range(5))
        print(f"{name}: {b * 1e3:7.1f} ms, JSBSim / Braver {j / b:5.1f}x")


if __name__ == "__main__":
    main()
