"""One table of flight options: the keywords of ``simulate`` and ``Simulator`` are the table's
(``braver.flight_options()``, which ``braver sim``'s flags come from too), the stubs list
exactly them, and a scenario reads the same from Python as from its TOML file."""

import ast
import pathlib
import numpy as np
import pytest

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    import tomli as tomllib

import braver

NAMED = {"scenario", "log_path", "airframe", "mission", "gains", "estimator", "self"}


def _stub_keywords(name, method=None):
    tree = ast.parse(pathlib.Path(braver.__file__).with_name("_braver.pyi").read_text())
    for node in tree.body:
        if method is None and isinstance(node, ast.FunctionDef) and node.name == name:
            fn = node
        elif method and isinstance(node, ast.ClassDef) and node.name == name:
            fn = next(n for n in node.body if isinstance(n, ast.FunctionDef) and n.name == method)
        else:
            continue
        return [a.arg for a in fn.args.args + fn.args.kwonlyargs if a.arg not in NAMED]
    raise AssertionError(name)


def test_the_stubs_list_the_tables_options_in_its_order():
    table = [o["keyword"] for o in braver.flight_options()]
    assert len(table) == 17
    assert _stub_keywords("simulate") == table
    assert _stub_keywords("Simulator", "__init__") == table


def test_every_option_has_a_flag_a_doc_and_the_default_scenarios_value():
    for o in braver.flight_options():
        assert o["flag"].startswith("--") and o["doc"], o
    defaults = {o["keyword"]: o["default"] for o in braver.flight_options()}
    assert defaults["bank_deg"] == 30.0
    assert defaults["duration_s"] == 30.0
    assert defaults["pilot"] == "cruise"
    assert defaults["wind_ned_mps"] == [0.0, 0.0, 0.0]
    # Every default given back flies the main job, sample for sample.
    main = braver.simulate(duration_s=2.0)
    again = braver.simulate(**{**defaults, "duration_s": 2.0})
    assert (main["down_m"] == again["down_m"]).all()


def _within(written, whole, at=""):
    """Every value the file writes is the value the whole scenario has."""
    for key, value in written.items():
        assert key in whole, f"{at}{key}"
        if isinstance(value, dict):
            _within(value, whole[key], f"{at}{key}.")
        elif isinstance(value, list) and value and isinstance(value[0], dict):
            assert len(value) == len(whole[key]), f"{at}{key}"
            for i, (w, h) in enumerate(zip(value, whole[key])):
                _within(w, h, f"{at}{key}[{i}].")
        else:
            assert whole[key] == pytest.approx(value) if isinstance(value, float) else whole[key] == value, f"{at}{key}"


@pytest.mark.parametrize("name", [s["name"] for s in braver.scenarios()])
def test_a_scenario_reads_the_same_from_python_as_from_its_toml(name):
    whole = braver.scenario(name)
    text = next(s["toml"] for s in braver.scenarios() if s["name"] == name)
    _within(tomllib.loads(text), whole)
    # And the defaults it leaves out are the default scenario's.
    default = braver.scenario("upset-recovery")
    assert set(whole) == set(default)
    assert whole["name"] == name


@pytest.mark.parametrize(
    "keyword, value, error, message",
    [
        ("duration_s", -1.0, ValueError, r"^--duration \(duration_s\) must be a number within"),
        ("bank_deg", float("nan"), ValueError, r"^--bank-deg \(bank_deg\) must be a number within .* got NaN"),
        ("airspeed_mps", 1e308, ValueError, r"^--airspeed \(airspeed_mps\) must be a number within"),
        ("seed", 10**40, OverflowError, r"^seed must be within 0..=18446744073709551615"),
        ("seed", -1, OverflowError, r"^seed must be within 0..=18446744073709551615, got -1"),
        ("seed", 1.5, TypeError, r"^seed must be an int, got float"),
        ("wind_ned_mps", range(10**9), ValueError, r"^wind_ned_mps must be three numbers north, east, down, got 1000000000"),
        ("wind_ned_mps", [], ValueError, r"^wind_ned_mps must be three numbers north, east, down, got 0"),
        ("wind_ned_mps", "1,2,3", TypeError, r"^wind_ned_mps must be a sequence of three numbers"),
        ("pilot", "", ValueError, r"^--pilot \(pilot\) must be cruise, level, auto, loiter, return, open-loop or range, got \"\""),
        ("sensors", 1, TypeError, r"^sensors must be a bool, got int"),
        ("barometer", "no", TypeError, r"^barometer must be a bool, got str"),
    ],
)
def test_a_bad_option_is_refused_by_name_before_it_flies(keyword, value, error, message):
    with pytest.raises(error, match=message):
        braver.simulate(**{keyword: value})
    with pytest.raises(error, match=message):
        braver.Simulator(**{keyword: value})


def test_the_barometer_is_an_option():
    # The realistic sensors without their BMP280: the GPS's slow vertical error is the altitude
    # (1.21 m rms over the main job's last 5 s, seed 1, as `braver sim --no-baro` flies it).
    (o,) = [o for o in braver.flight_options() if o["keyword"] == "barometer"]
    assert (o["flag"], o["field"], o["default"]) == ("--no-baro", "sensors.barometer", True)
    r = braver.simulate(barometer=False)
    late = r["t_s"] > r["t_s"][-1] - 5.0
    rms = float(np.sqrt(np.mean((-r["down_m"][late] - 50.0) ** 2)))
    assert rms == pytest.approx(1.21, abs=0.02)
    assert braver.scenario("upset-recovery")["sensors"]["barometer"] is True
