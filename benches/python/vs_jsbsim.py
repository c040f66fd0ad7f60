"""A 60 s flight at 1 kHz in JSBSim (its bundled c172x, output disabled, trimmed in cruise) and
in Braver (the `cruise` scenario, flown by its controller on its simulated sensors), in the
same process, timed with the wall clock; prints both and the ratio. Not a test and not in CI:

    pip install jsbsim './python'
    python benches/python/vs_jsbsim.py

JSBSim is stepped from Python (`run()` once per 1 ms step, as a user scripting it does);
Braver flies the whole minute inside one `braver.simulate` call. The medians of 5 repeats.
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


def braver_minute() -> float:
    # `cruise` is 30 s long: fly the flight of its options for 60 s instead.
    start = time.perf_counter()
    r = braver.simulate(duration_s=60.0, airspeed_mps=8.0, bank_deg=0.0, pitch_deg=0.0, wind_ned_mps=(0.0, 2.0, 0.0))
    elapsed = time.perf_counter() - start
    assert len(r["t_s"]) == 6000
    return elapsed


def main():
    j = statistics.median(jsbsim_minute() for _ in range(5))
    b = statistics.median(braver_minute() for _ in range(5))
    print(f"JSBSim c172x, 60 s at 1 kHz stepped from Python: {j * 1e3:.1f} ms")
    print(f"Braver, 60 s at 1 kHz (100 Hz control, sensors): {b * 1e3:.1f} ms")
    print(f"ratio (JSBSim / Braver): {j / b:.1f}x")


if __name__ == "__main__":
    main()
