"""Flights longer than memory holds: `simulate` keeps at most an hour of samples and says how to
fly longer; a `Simulator` run in bounded chunks is the same flight as one long call."""

import numpy as np
import pytest

import braver


def test_simulate_past_an_hour_names_the_limit_and_the_way_round():
    with pytest.raises(ValueError, match=r"duration_s must be within \(0, 3600\] s") as e:
        braver.simulate(duration_s=3601.0)
    assert "Simulator.run in chunks" in str(e.value)


def test_chunks_of_a_simulator_are_one_flight():
    whole = braver.simulate(duration_s=4.0)
    sim = braver.Simulator()
    chunks = [sim.run(1.0) for _ in range(4)]
    for key, values in whole.items():
        if isinstance(values, np.ndarray):
            joined = np.concatenate([c[key] for c in chunks])
            np.testing.assert_array_equal(joined, values, err_msg=key)
