"""A gain study: the altitude hold's proportional gain against the hold errors of the main job.

    python examples/gain_study.py

Each value flies the same 20 s upset recovery (same seed, same turbulence) with only that gain
changed, through `braver.simulate(gains=...)`, the `[gains]` table of a scenario file.

Then the same kind of study as a Monte Carlo campaign: the roll loop's k_s1 dispersed
(`gains.roll_ks1`, a factor from 0.25 to 4) over 16 runs of the `upset-recovery` scenario, each
row holding its factor (`gain_scale.roll_ks1`) beside its metrics; `braver.refly` flies any
row again with its gains.
"""

import numpy as np

import braver

print(f"{'altitude_kp_rad_per_m':>22s} {'rms altitude error m':>21s} {'rms bank deg':>13s}")
results = {}
for kp in (0.02, 0.05, 0.1):
    r = braver.simulate(duration_s=20.0, gains={"altitude_kp_rad_per_m": kp}, sensors=False)
    last = r["t_s"] >= 15.0
    alt_err = np.sqrt(np.mean((-r["down_m"][last] - 50.0) ** 2))
    bank = np.degrees(np.sqrt(np.mean(r["roll_rad"][last] ** 2)))
    results[kp] = alt_err
    print(f"{kp:22.3f} {alt_err:21.3f} {bank:13.3f}")
best = min(results, key=results.get)
print(f"least altitude error with altitude_kp_rad_per_m = {best}")

runs = braver.monte_carlo(
    "upset-recovery", n=16, dispersions={"gains.roll_ks1": ("uniform", 0.25, 4.0)}, progress=False
)
k, bank = runs["gain_scale.roll_ks1"], runs["hold_rms_bank_deg"]
print(
    f"campaign of {len(k)} runs, roll_ks1 x {k.min():.2f} to {k.max():.2f}: rms bank {bank.min():.3f} "
    f"to {bank.max():.3f} deg (largest at x {k[np.argmax(bank)]:.2f}), {runs['success'].sum()} succeed"
)
