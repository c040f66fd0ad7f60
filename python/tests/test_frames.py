"""braver.frames: DataFrames indexed by time of a flight, a log, Monte Carlo runs and sweeps."""

import numpy as np
import pytest

import braver
from braver import frames
from braver.monte_carlo import row
from conftest import without_module

pd = pytest.importorskip("pandas")


def test_a_flight_is_a_frame_indexed_by_its_time_axis(tmp_path):
    r = braver.simulate(duration_s=2.0, log_path=str(tmp_path / "f.mcap"))
    f = frames.to_frame(r)
    assert f.index.name == "t_s"
    np.testing.assert_array_equal(f.index.to_numpy(), r["t_s"])
    np.testing.assert_array_equal(f["airspeed_mps"].to_numpy(), r["airspeed_mps"])
    # Every sample array is a column; the trim's numbers are in attrs.
    assert "t_s" not in f.columns and set(f.columns) | set(f.attrs) == set(r) - {"t_s"}
    assert f.attrs["trim_throttle"] == r["trim_throttle"]
    # The step-wise simulator's flight, the same.
    sim = braver.Simulator(duration_s=1.0)
    g = frames.to_frame(sim.run())
    assert g.index[0] == 0.0 and g.index.is_monotonic_increasing
    # The log: a frame per topic indexed by the log time in seconds.
    topics = frames.log_frames(braver.io.read_log(str(tmp_path / "f.mcap")))
    assert topics and all(t.index.name == "t_s" and t.index.is_monotonic_increasing for t in topics.values())


def test_monte_carlo_runs_give_their_time_histories_and_refly_its_metrics_in_attrs():
    runs = braver.monte_carlo("gust", n=3, dispersions={"mass": 0.05}, seed=2, progress=False)
    h = frames.run_histories("gust", runs, [0, 2])
    assert h.index.names == ["run", "t_s"]
    assert sorted(set(h.index.get_level_values("run"))) == [0, 2]
    one = frames.to_frame(braver.refly("gust", row(runs, 2)))
    assert one.attrs["metrics"]["outcome"] == runs["outcome"][2]
    np.testing.assert_array_equal(h.loc[2]["north_m"].to_numpy(), one["north_m"].to_numpy())
    with pytest.raises(ValueError, match=r"runs must be run indices within 0..2, got 3"):
        frames.run_histories("gust", runs, 3)


def test_bad_input_and_a_missing_pandas_are_named(monkeypatch):
    with pytest.raises(ValueError, match="'t_s'"):
        frames.to_frame({"x": np.zeros(3)})
    with pytest.raises(TypeError, match="braver.io.read_log"):
        frames.log_frames({"x": 1})
    without_module(monkeypatch, "pandas")
    with pytest.raises(ImportError, match="need pandas: pip install pandas"):
        frames.to_frame({"t_s": np.zeros(2)})
