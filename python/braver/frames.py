"""pandas DataFrames of Braver's results, indexed by time (``pip install pandas``).

- :func:`to_frame` turns a flight's arrays, as :func:`braver.simulate`,
  :meth:`braver.Simulator.run`, :func:`braver.replay` and :func:`braver.refly` return them,
  into one DataFrame indexed by ``t_s`` (the flight's own time axis, s), a column per sample
  array; what is not a time series (``refly``'s ``"metrics"``) goes into ``DataFrame.attrs``;
- :func:`log_frames` turns :func:`braver.io.read_log`'s messages into one DataFrame per topic,
  indexed by ``t_s`` (the log time in seconds), a column per field (nested fields dotted);
- :func:`sweep_frame` turns :meth:`braver.Aircraft.sweep`'s rows into a row per point;
- :func:`run_histories` flies runs of a Monte Carlo campaign again from their rows (exactly:
  see :func:`braver.refly`) and returns their time histories as one DataFrame indexed by
  (``run``, ``t_s``).

pandas is an optional dependency: each function raises ImportError naming it if it is absent.
"""

from __future__ import annotations

import os
from typing import Any, Iterable, Mapping, Union

import numpy as np


def _pandas() -> Any:
    try:
        import pandas as pd
    except ImportError as exc:
        raise ImportError("braver's DataFrames need pandas: pip install pandas (or './python[frames]')") from exc
    return pd


def to_frame(result: Mapping[str, Any]) -> Any:
    """One flight's arrays as a DataFrame indexed by ``t_s``."""
    pd = _pandas()
    if not isinstance(result, Mapping):
        raise TypeError(f"result must be a dict of a flight's arrays, got {type(result).__name__}")
    if "t_s" not in result:
        raise ValueError(f"result must hold the time axis 't_s', got the keys {sorted(result)[:8]}")
    t = np.asarray(result["t_s"], dtype=float)
    columns: dict[str, Any] = {}
    attrs: dict[str, Any] = {}
    for key, value in result.items():
        if key == "t_s":
            continue
        if isinstance(value, np.ndarray) and value.ndim == 1 and len(value) == len(t):
            columns[key] = value
        else:
            attrs[key] = value
    frame = pd.DataFrame(columns, index=pd.Index(t, name="t_s"))
    frame.attrs.update(attrs)
    return frame


def log_frames(log: Mapping[str, Any]) -> dict[str, Any]:
    """:func:`braver.io.read_log`'s result as {topic: DataFrame indexed by ``t_s``}."""
    pd = _pandas()
    if not isinstance(log, Mapping) or "messages" not in log:
        raise TypeError("log must be what braver.io.read_log returns (a dict with 'messages')")
    by_topic: dict[str, list[Any]] = {}
    times: dict[str, list[float]] = {}
    for m in log["messages"]:
        by_topic.setdefault(m["topic"], []).append(m["data"])
        times.setdefault(m["topic"], []).append(m["log_time_ns"] * 1e-9)
    out = {}
    for topic, rows in by_topic.items():
        frame = pd.json_normalize(rows) if rows and isinstance(rows[0], Mapping) else pd.DataFrame({"data": rows})
        frame.index = pd.Index(times[topic], name="t_s")
        out[topic] = frame
    return out


def run_histories(
    scenario: Union[str, "os.PathLike[str]"],
    result: Any,
    runs: Union[int, Iterable[int]],
    airframe: Union[str, "os.PathLike[str]", None] = None,
) -> Any:
    """The time histories of runs ``runs`` (an index or several) of a :func:`braver.monte_carlo`
    ``result`` of ``scenario``, flown again from their rows: a DataFrame indexed by
    (``run``, ``t_s``), a column per sample array."""
    pd = _pandas()
    from .monte_carlo import refly, row

    n = len(result["index"])
    indices = [runs] if isinstance(runs, (int, np.integer)) else list(runs)
    if not indices:
        raise ValueError("runs must name at least one run")
    frames = []
    for i in indices:
        if isinstance(i, bool) or not isinstance(i, (int, np.integer)) or not 0 <= int(i) < n:
            raise ValueError(f"runs must be run indices within 0..{n - 1}, got {i!r}")
        frame = to_frame(refly(scenario, row(result, int(i)), airframe=airframe))
        frame.index = pd.MultiIndex.from_arrays(
            [np.full(len(frame), int(result["index"][int(i)])), frame.index], names=["run", "t_s"]
        )
        frames.append(frame)
    return pd.concat(frames)



def sweep_frame(rows: Iterable[Mapping[str, Any]]) -> Any:
    """:meth:`braver.Aircraft.sweep`'s rows as a DataFrame, a row per point: the point
    (airspeed_mps, flight_path_rad, bank_rad), ``trimmed`` (bool), ``reason`` (None where
    trimmed), every trim quantity, and per mode its ``NAME.natural_frequency_radps``,
    ``NAME.damping_ratio``, ``NAME.time_constant_s`` and ``NAME.real_per_s``."""
    pd = _pandas()
    records = []
    for r in rows:
        rec: dict[str, Any] = {
            "airspeed_mps": r["airspeed_mps"],
            "flight_path_rad": r["flight_path_rad"],
            "bank_rad": r["bank_rad"],
            "trimmed": r["trim"] is not None,
            "reason": r["reason"],
        }
        for key, value in (r["trim"] or {}).items():
            if not isinstance(value, (dict, list)):
                rec[key] = value
        modes = r.get("modes") or {}
        for mode in list(modes.get("longitudinal", [])) + list(modes.get("lateral", [])):
            for q in ("natural_frequency_radps", "damping_ratio", "time_constant_s", "real_per_s"):
                rec[f"{mode['name']}.{q}"] = mode[q]
        records.append(rec)
    return pd.DataFrame.from_records(records)


__all__ = ["log_frames", "run_histories", "sweep_frame", "to_frame"]
