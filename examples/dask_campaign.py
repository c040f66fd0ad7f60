"""A Monte Carlo campaign on a Dask cluster: the same runs as on this machine's cores.

    python examples/dask_campaign.py [N]

Starts a two-worker LocalCluster (for a real cluster pass its `distributed.Client`), flies N
dispersed runs of the `gust` scenario in chunks over its workers, checks that every column is
the one the local campaign gives, and prints the success rate.
"""

import sys

import numpy as np
from dask import distributed

import braver

n = int(sys.argv[1]) if len(sys.argv) > 1 else 8
dispersions = {"mass": 0.05, "aero": ("uniform", 0.9, 1.1), "wind": 1.0}
if __name__ == "__main__":
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        remote = braver.monte_carlo("gust", n=n, dispersions=dispersions, seed=7, executor=client, progress=False)
    local = braver.monte_carlo("gust", n=n, dispersions=dispersions, seed=7, progress=False)
    for key in local:
        np.testing.assert_array_equal(remote[key], local[key], err_msg=key)
    print(f"{n} runs on 2 Dask workers, identical to the local campaign in all {len(local)} columns; "
          f"success rate {remote['success'].mean():.0%}")
