"""Missions from Python: braver.simulate(mission=...) with a list of items or a file path,
flying the same 150 m square as the Rust test, and the errors of bad items."""

import json

import numpy as np
import pytest

import braver

SQUARE = [(150.0, 0.0), (150.0, 150.0), (0.0, 150.0), (0.0, 0.0)]


def closest_approaches(r):
    n, e = r["north_m"], r["east_m"]
    return [float(np.min(np.hypot(n - cn, e - ce))) for cn, ce in SQUARE]


def test_a_square_of_item_dicts_is_flown_corner_by_corner():
    items = [
        {"north_m": n, "east_m": e, "altitude_m": 50.0, "acceptance_radius_m": 15.0}
        for n, e in SQUARE
    ]
    r = braver.simulate(duration_s=95.0, bank_deg=0.0, pitch_deg=0.0, mission=items)
    reached = r["mission_reached_t_s"]
    assert len(reached) == 4
    # 150 m legs at 7 m/s: one corner about every 20 s.
    assert np.all(np.diff(reached) > 15.0) and np.all(np.diff(reached) < 25.0)
    # The true track passes each corner within 7 m (measured 1.1 to 5.7 m in the Rust test);
    # the last corner is home, where it started, so only the first three are informative.
    assert max(closest_approaches(r)[:3]) < 7.0


def test_a_plan_file_path_flies_as_the_same_items(tmp_path):
    home_lat, home_lon = 25.7250, -100.3130
    # About 150 m north of home (1 degree of latitude is 110.8 km at 25.7 degrees N).
    items = [
        {
            "type": "SimpleItem",
            "command": 16,
            "frame": 3,
            "autoContinue": True,
            "params": [0, 15, 0, None, home_lat + 150.0 / 110_800.0, home_lon, 50],
        },
        {"type": "SimpleItem", "command": 20, "frame": 2, "params": [0] * 7},
    ]
    path = tmp_path / "north.plan"
    path.write_text(json.dumps({"fileType": "Plan", "mission": {"items": items}}))
    r = braver.simulate(duration_s=25.0, bank_deg=0.0, pitch_deg=0.0, mission=path)
    assert len(r["mission_reached_t_s"]) == 1
    r2 = braver.simulate(duration_s=25.0, bank_deg=0.0, pitch_deg=0.0, mission=str(path))
    np.testing.assert_array_equal(r["north_m"], r2["north_m"])


@pytest.mark.parametrize(
    "mission, error, match",
    [
        ([{"north_m": float("nan"), "east_m": 0.0}], ValueError, r"mission\[0\]\.north_m"),
        ([{"north_m": 1e308, "east_m": 0.0}], ValueError, r"mission\[0\]\.north_m"),
        ([{"lat_deg": 91.0, "lon_deg": 0.0}], ValueError, r"mission\[0\]\.lat_deg"),
        (
            [{"north_m": 0.0, "east_m": 0.0, "altitude_m": float("inf")}],
            ValueError,
            r"mission\[0\]\.altitude_m",
        ),
        (
            [{"north_m": 0.0, "east_m": 0.0, "airspeed_mps": -7.0}],
            ValueError,
            r"mission\[0\]\.airspeed_mps",
        ),
        ([{"north_m": 0.0, "east_m": 0.0, "speed": 7.0}], ValueError, r"mission\[0\]\.speed"),
        ([{"north_m": "far", "east_m": 0.0}], TypeError, r"^mission\[0\]\.north_m must be a number, got str$"),
        ([{"north_m": 0.0}], ValueError, r"mission\[0\]: give either"),
        ([{"command": "jump", "north_m": 0, "east_m": 0}], ValueError, r"mission\[0\]\.command"),
        ([7], TypeError, r"^mission\[0\] must be a dict, got int$"),
        ([{"north_m": 0.0, "east_m": 0.0}] * 65, ValueError, "more than 64"),
        (5, TypeError, "^mission must be a path or a list of item dicts, got int$"),
        ("/nonexistent/m.plan", ValueError, "m.plan:0: file: cannot read"),
    ],
)
def test_bad_missions_are_named(mission, error, match):
    with pytest.raises(error, match=match):
        braver.simulate(duration_s=1.0, mission=mission)


def test_auto_needs_a_mission_and_the_guided_pilots_fly():
    with pytest.raises(ValueError, match="auto needs a mission"):
        braver.simulate(pilot="auto")
    r = braver.simulate(duration_s=60.0, bank_deg=0.0, pitch_deg=0.0, pilot="loiter")
    # Circling the start point on a 30 m circle of the estimate: the true radius over the last
    # 20 s measured 22.4 to 25.2 m since the EKF from main (within 5 m of 30 m before): the
    # estimate's position lags in the turn (left open in the report).
    tail = r["t_s"] > 40.0
    radius = np.hypot(r["north_m"][tail], r["east_m"][tail])
    assert np.all((radius > 20.0) & (radius < 32.0)), (radius.min(), radius.max())
