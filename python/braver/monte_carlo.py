"""Monte Carlo campaigns of dispersed flights of a scenario (``braver.monte_carlo``).

The runs fly in Rust on every core with the GIL released (``braver monte-carlo`` on the
command line is the same campaign). Run ``i`` of a campaign seeded ``seed`` draws its
parameters from its own generator seeded by ``seed`` and ``i``, so the results do not depend on
the workers, on the chunking, or on whether a Dask cluster flew them; and every run records
the parameters it drew, so :func:`refly` flies it again exactly.

Dispersions (of the simulated airplane, the wind, the sensors, and the controller's gains and
estimator settings; the flight controller keeps its nominal model of the airplane), a dict of name -> law, where a law is a number ``sigma`` (normal: a factor
``1 + sigma * N(0, 1)``), ``("normal", sigma)`` or ``("uniform", lo, hi)`` (a factor drawn
uniformly):

==================  ===============================================================
``mass``            factor on the mass
``inertia``         factor on every inertia
``cg``              C.G. shift aft in chord fractions (``sigma`` and the range are absolute)
``aero``            every aerodynamic coefficient by its own factor
``aero.NAME``       one coefficient (``aero.c_roll_p``), instead of ``aero``'s draw
``wind``            mean wind north and east added, m/s (absolute)
``turbulence``      factor on the Dryden intensity
``turbulence_seed`` each run its own turbulence and sensor-noise seed (value ignored)
``sensors``         the ``white`` sensor model: one factor on every noise (``sensor_scale``);
                    the ``realistic`` model: each of its error parameters by its own factor
                    (``sensor_scale.gps.horizontal_sigma_m``, ... ``sensor_scale.pitot.scale``:
                    the GPS's Gauss-Markov and white sigma, the gyro and accelerometer bias
                    sigma and noise, the magnetometer's offset and hard iron, the Pitot's scale,
                    offset sigma and noise)
``sensors.NAME``    one realistic-model parameter (``sensors.pitot.scale``), instead of
                    ``sensors``' draw
``gains.NAME``      factor on one of the controller's gains, by its ``[gains]`` key or L1
                    parameter (``gains.roll_ks1``, column ``gain_scale.roll_ks1``), kept
                    within the gain's range: a gain study is a campaign
``estimator.NAME``  factor on one of the estimator's settings, by its ``[estimator]`` key
                    (``estimator.gps_latency_s``, column ``estimator_scale.gps_latency_s``)
==================  ===============================================================

The realistic model's constant errors (the biases, the Pitot's offset) follow from the run's
seed and its dispersed sigma, so a row's factors and seed fly it again exactly.

>>> import braver
>>> r = braver.monte_carlo("gust", n=2, dispersions={"mass": 0.05}, seed=3, progress=False)
>>> len(r["success"])
2
"""

from __future__ import annotations

import math
import os
from typing import Any, Mapping, Optional, Union

import numpy as np

from . import _braver

#: The most runs in one campaign.
MAX_RUNS = 10_000_000

_BUILT_IN = None


def _built_in_names():
    global _BUILT_IN
    if _BUILT_IN is None:
        _BUILT_IN = [s["name"] for s in _braver.scenarios()]
    return _BUILT_IN


def _scenario_arg(scenario) -> tuple:
    """(text or name, is_toml): a file is read here so that cluster workers need not see it."""
    if isinstance(scenario, os.PathLike):
        scenario = os.fspath(scenario)
    if not isinstance(scenario, str):
        raise TypeError(f"scenario must be a built-in name or a file path, got {type(scenario).__name__}")
    if scenario in _built_in_names():
        return scenario, False
    if os.path.isfile(scenario):
        with open(scenario, encoding="utf-8") as f:
            return f.read(), True
    return scenario, False  # the core names the built-ins in its error


def _law(name: str, law) -> str:
    if isinstance(law, bool):
        raise TypeError(f"dispersions[{name!r}] must be a number or a (law, ...) tuple, got bool")
    if isinstance(law, (int, float)):
        return f"{name}={float(law)!r}"
    if isinstance(law, (tuple, list)) and law and law[0] == "normal" and len(law) == 2:
        return f"{name}=normal:{float(law[1])!r}"
    if isinstance(law, (tuple, list)) and law and law[0] == "uniform" and len(law) == 3:
        return f"{name}=uniform:{float(law[1])!r}:{float(law[2])!r}"
    raise TypeError(
        f"dispersions[{name!r}] must be sigma, ('normal', sigma) or ('uniform', lo, hi), got {law!r}"
    )


def _specs(dispersions) -> list:
    if dispersions is None:
        return []
    if not isinstance(dispersions, Mapping):
        raise TypeError(f"dispersions must be a dict of name -> law, got {type(dispersions).__name__}")
    specs = []
    for name, law in dispersions.items():
        if not isinstance(name, str):
            raise TypeError(f"dispersions keys must be names, got {name!r}")
        try:
            specs.append(_law(name, law))
        except (TypeError, ValueError) as exc:
            raise TypeError(str(exc)) from None
    return specs


def _int(name: str, value, lo: int, hi: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an integer, got {type(value).__name__}")
    if not lo <= int(value) <= hi:
        raise ValueError(f"{name} must be within {lo}..={hi}, got {value}")
    return int(value)


def _chunk(scenario, is_toml, specs, seed, start, stop, workers, airframe):
    """One chunk of runs (what a Dask worker flies)."""
    return _braver._monte_carlo_range(scenario, is_toml, specs, seed, start, stop, workers, None, airframe)


def _checked_chunk(chunk, a: int, b: int):
    """An executor's result for runs a..b as ``_monte_carlo_range`` returns it: a dict of
    columns with one row per run, ``success`` among them; anything else is refused, naming the
    runs and the column, rather than read as a campaign with runs missing."""
    runs = f"the executor's result for runs {a}..{b}"
    if not isinstance(chunk, Mapping):
        raise TypeError(f"{runs} must be a dict of columns, got {type(chunk).__name__}")
    for key in ("index", "seed", "outcome", "success"):
        if key not in chunk:
            raise ValueError(f"{runs} has no '{key}' column")
    for key, column in chunk.items():
        rows = len(column) if hasattr(column, "__len__") else None
        if rows != b - a:
            raise ValueError(f"{runs}: column '{key}' has {rows} rows, not {b - a}")
    return chunk


def _concat(chunks: list) -> dict:
    out = {}
    for key in chunks[0]:
        parts = [c[key] for c in chunks]
        if isinstance(parts[0], np.ndarray):
            out[key] = np.concatenate(parts)
        else:
            out[key] = np.array([x for p in parts for x in p], dtype=object)
    return out


def _progress_bar(n: int, progress: Optional[bool]) -> Any:
    if progress is False:
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        # Asked for, or a campaign long enough to want one: say how to get it.
        if progress is True or n >= _HINT_RUNS:
            import warnings

            warnings.warn("monte_carlo shows a progress bar with tqdm: pip install tqdm (progress=False silences this)",
                          stacklevel=3)
        return None
    return tqdm(total=n, unit="run", desc="monte carlo")


#: From how many runs a campaign without tqdm says how to get a progress bar.
_HINT_RUNS = 100


def monte_carlo(
    scenario: Union[str, "os.PathLike[str]"] = "upset-recovery",
    n: int = 100,
    dispersions: Optional[Mapping[str, Any]] = None,
    seed: int = 1,
    workers: Optional[int] = None,
    executor: Any = None,
    chunk_size: Optional[int] = None,
    progress: Optional[bool] = None,
    dataframe: bool = False,
    airframe: Optional[Union[str, "os.PathLike[str]"]] = None,
) -> Any:
    """Flies ``n`` dispersed runs of ``scenario`` and returns one row per run.

    ``scenario`` is a built-in name (``braver.scenarios()``) or a scenario TOML file;
    ``dispersions`` as in the module's table; ``workers`` the threads (default every core);
    ``executor`` a ``dask.distributed.Client``, over whose workers chunks of ``chunk_size`` runs
    are spread (each chunk on every core of its worker); ``progress`` shows a tqdm bar when tqdm
    is installed (``False``: never); ``airframe`` the flight controller's model (default the
    Braver). Returns a dict of numpy arrays (``dataframe=True``: a pandas DataFrame): ``index``,
    ``seed``, ``outcome`` (success, hold_error, ground, diverged), ``reason``, ``success``, the
    metrics (hold errors, largest bank and alpha, least airspeed margin to the stall, saturated
    time) and every drawn parameter. Ctrl-C stops a campaign with KeyboardInterrupt.
    """
    n = _int("n", n, 1, MAX_RUNS)
    seed = _int("seed", seed, 0, 2**64 - 1)
    if workers is not None:
        workers = _int("workers", workers, 1, 1024)
    text, is_toml = _scenario_arg(scenario)
    specs = _specs(dispersions)
    airframe = None if airframe is None else os.fspath(airframe)
    bar = _progress_bar(n, progress)
    try:
        if executor is None:
            last = [0]

            def tick(done):
                if bar is not None:
                    bar.update(done - last[0])
                    last[0] = done

            columns = _braver._monte_carlo_range(text, is_toml, specs, seed, 0, n, workers, tick, airframe)
            if bar is not None:
                bar.update(n - last[0])
        else:
            if chunk_size is None:
                try:
                    n_workers = max(1, len(executor.scheduler_info()["workers"]))
                except Exception:  # any executor with submit/result
                    n_workers = 1
                chunk_size = max(1, math.ceil(n / (4 * n_workers)))
            chunk_size = _int("chunk_size", chunk_size, 1, MAX_RUNS)
            bounds = [(a, min(a + chunk_size, n)) for a in range(0, n, chunk_size)]
            futures = [
                executor.submit(_chunk, text, is_toml, specs, seed, a, b, workers, airframe, pure=False)
                for a, b in bounds
            ]
            chunks = []
            for (a, b), fut in zip(bounds, futures):
                chunks.append(_checked_chunk(fut.result(), a, b))
                if bar is not None:
                    bar.update(b - a)
            columns = _concat(chunks)
    finally:
        if bar is not None:
            bar.close()
    for key in ("outcome", "reason"):
        columns[key] = np.asarray(columns[key], dtype=object)
    if dataframe:
        try:
            import pandas as pd
        except ImportError as exc:  # pragma: no cover - depends on the environment
            raise ImportError("dataframe=True needs pandas: pip install pandas") from exc
        return pd.DataFrame(columns)
    return columns


def row(result: Any, i: int) -> dict[str, Any]:
    """Run ``i`` of a :func:`monte_carlo` result (dict of arrays or DataFrame) as a dict."""
    if hasattr(result, "iloc"):
        return {k: v for k, v in result.iloc[i].items()}
    return {k: v[i] for k, v in result.items()}


def refly(
    scenario: Union[str, "os.PathLike[str]"],
    run: Mapping[str, Any],
    airframe: Optional[Union[str, "os.PathLike[str]"]] = None,
) -> dict[str, Any]:
    """Flies one run of a campaign again from the parameters it recorded (``run``: a row of
    the result, see :func:`row`): the flight's arrays as :func:`braver.simulate` returns them,
    and its metrics (the same as the campaign's) under ``"metrics"``."""
    text, is_toml = _scenario_arg(scenario)
    if not isinstance(run, Mapping) and not hasattr(run, "__getitem__"):
        raise TypeError(f"run must be a row of a monte_carlo result, got {type(run).__name__}")
    params = {k: (int(v) if k == "seed" else float(v)) for k, v in dict(run).items()
              if k == "seed" or k.startswith(_SCALED) or k in _PARAMS}
    return _braver._fly_params(text, is_toml, params, None if airframe is None else os.fspath(airframe))


_SCALED = ("aero_scale.", "sensor_scale.", "gain_scale.", "estimator_scale.")

_PARAMS = {
    "mass_scale",
    "inertia_scale",
    "cg_shift_chord",
    "wind_n_mps",
    "wind_e_mps",
    "turbulence_scale",
    "sensor_scale",
}
