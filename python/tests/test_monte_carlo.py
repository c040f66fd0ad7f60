"""Scenarios and Monte Carlo campaigns from Python: the same seed gives the same runs on one
machine and on a Dask cluster, a run flies again exactly, Ctrl-C stops a campaign, and bad
input names the argument."""

import numpy as np
import pytest

import braver
from conftest import ctrl_c_stops_it, without_module
from braver.monte_carlo import row

SHORT = 'name = "short"\ndescription = "upset recovery cut to 3 s"\nduration_s = 3\n'
DISPERSIONS = {"aero": ("uniform", 0.8, 1.2), "mass": 0.1, "cg": 0.02, "turbulence_seed": 1}


@pytest.fixture
def short(tmp_path):
    path = tmp_path / "short.toml"
    path.write_text(SHORT)
    return path


def test_scenarios_are_listed_and_flown():
    names = [s["name"] for s in braver.scenarios()]
    assert names == ["upset-recovery", "paper-fig5", "cruise", "gust", "attitude-steps", "climbing-turn"]
    # upset-recovery is the main job, array for array.
    a = braver.simulate(scenario="upset-recovery")
    b = braver.simulate()
    for key, values in b.items():
        if isinstance(values, np.ndarray):
            np.testing.assert_array_equal(a[key], values, err_msg=key)
    gust = braver.simulate(scenario="gust")
    assert gust["t_s"][-1] == pytest.approx(19.99)
    i = int(np.argmin(np.abs(gust["t_s"] - 6.0)))
    # The 1 - cos gust's 2 m/s updraft at its peak (still air otherwise).
    assert gust["wind_d_mps"][i] == pytest.approx(-2.0, abs=1e-9)
    # A keyword changes one value of the scenario and keeps the rest: the gust still blows.
    fast = braver.simulate(scenario="gust", airspeed_mps=9.0)
    assert fast["airspeed_mps"][0] == pytest.approx(9.0, abs=0.05)
    assert fast["wind_d_mps"][i] == pytest.approx(-2.0, abs=1e-9)
    assert fast["t_s"][-1] == pytest.approx(19.99)
    with pytest.raises(ValueError, match="no scenario"):
        braver.simulate(scenario="no-such")


def test_the_same_seed_gives_the_same_runs_whatever_the_workers(short):
    one = braver.monte_carlo(short, n=6, dispersions=DISPERSIONS, seed=5, workers=1, progress=False)
    two = braver.monte_carlo(short, n=6, dispersions=DISPERSIONS, seed=5, workers=2, progress=False)
    assert set(one) == set(two)
    for key in one:
        np.testing.assert_array_equal(one[key], two[key], err_msg=key)
    assert list(one["index"]) == list(range(6))
    assert len(set(one["seed"])) == 6
    assert set(one["outcome"]) <= {"success", "hold_error", "ground", "diverged"}
    # success is a bool per run; a run without a reason has None, as refly's metrics say it.
    assert one["success"].dtype == bool
    np.testing.assert_array_equal(one["success"], one["outcome"] == "success")
    assert all((r is None) == (o == "success") for r, o in zip(one["reason"], one["outcome"]))
    again = braver.refly(short, row(one, 0))["metrics"]
    assert again["reason"] == one["reason"][0] and again["success"] is bool(one["success"][0])
    assert all((0.8 <= one[f"aero_scale.{c}"]).all() and (one[f"aero_scale.{c}"] <= 1.2).all()
               for c in ("c_roll_p", "c_pitch_alpha"))
    other = braver.monte_carlo(short, n=6, dispersions=DISPERSIONS, seed=6, progress=False)
    assert not np.array_equal(other["mass_scale"], one["mass_scale"])
    df = braver.monte_carlo(short, n=3, dispersions=DISPERSIONS, seed=5, dataframe=True, progress=False)
    assert len(df) == 3
    np.testing.assert_array_equal(df["hold_rms_bank_deg"].to_numpy(), one["hold_rms_bank_deg"][:3])


def test_a_dask_cluster_flies_the_same_runs_in_chunks(short):
    distributed = pytest.importorskip("dask.distributed", reason="dask[distributed] is in the test extra")
    local = braver.monte_carlo(short, n=6, dispersions=DISPERSIONS, seed=5, progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        assert len(client.scheduler_info()["workers"]) == 2
        for chunk in (1, 4):
            remote = braver.monte_carlo(short, n=6, dispersions=DISPERSIONS, seed=5, executor=client,
                                        chunk_size=chunk, progress=False)
            for key in local:
                np.testing.assert_array_equal(remote[key], local[key], err_msg=f"{key}, chunk {chunk}")


def test_a_run_flies_again_exactly(short):
    runs = braver.monte_carlo(short, n=3, dispersions=DISPERSIONS, seed=9, progress=False)
    for i in range(3):
        again = braver.refly(short, row(runs, i))
        m = again["metrics"]
        assert m["outcome"] == runs["outcome"][i]
        for key in ("hold_rms_altitude_error_m", "hold_rms_bank_deg", "max_alpha_deg", "min_stall_margin_mps"):
            assert m[key] == runs[key][i], key
        assert len(again["t_s"]) == 300


def test_ctrl_c_stops_a_campaign_with_keyboard_interrupt():
    with ctrl_c_stops_it(after_s=0.5):
        braver.monte_carlo("upset-recovery", n=100000, progress=False)
    assert len(braver.monte_carlo("gust", n=1, progress=False)["success"]) == 1


@pytest.mark.parametrize(
    "kwargs, error, name",
    [
        ({"n": 0}, ValueError, "n must be"),
        ({"n": -1}, ValueError, "n must be"),
        ({"n": 10**12}, ValueError, "n must be"),
        ({"n": 1.5}, TypeError, "n must be an integer"),
        ({"n": "3"}, TypeError, "n must be an integer"),
        ({"n": True}, TypeError, "n must be an integer"),
        ({"seed": -1}, ValueError, "seed must be"),
        ({"workers": 0}, ValueError, "workers must be"),
        ({"workers": 2.0}, TypeError, "workers must be an integer"),
        ({"dispersions": {"mass": float("nan")}}, ValueError, 'dispersion "mass"'),
        ({"dispersions": {"mass": float("inf")}}, ValueError, 'dispersion "mass"'),
        ({"dispersions": {"mass": -0.1}}, ValueError, 'dispersion "mass"'),
        ({"dispersions": {"mass": 1e308}}, ValueError, 'dispersion "mass"'),
        ({"dispersions": {"mass": "big"}}, TypeError, r"dispersions\['mass'\]"),
        ({"dispersions": {"mass": ("gamma", 2)}}, TypeError, r"dispersions\['mass'\]"),
        ({"dispersions": {"aero": ("uniform", 1.2, 0.8)}}, ValueError, "uniform needs"),
        ({"dispersions": {"wings": 0.1}}, ValueError, 'dispersion "wings": unknown'),
        ({"dispersions": [("mass", 0.1)]}, TypeError, "dispersions must be a dict"),
        ({"scenario": "no-such"}, ValueError, "no scenario"),
        ({"scenario": 3}, TypeError, "scenario must be"),
        ({"chunk_size": 0, "executor": object()}, ValueError, "chunk_size must be"),
    ],
)
def test_bad_campaigns_name_the_argument(kwargs, error, name):
    args = {"scenario": "gust", "n": 1, "progress": False, **kwargs}
    with pytest.raises(error, match=name):
        braver.monte_carlo(**args)


def test_bad_scenario_files_name_file_line_and_field(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[initial]\nairspeed_mps = nan\n")
    with pytest.raises(ValueError, match=r"bad.toml:2:16: initial.airspeed_mps: must be a number"):
        braver.simulate(scenario=str(path))
    with pytest.raises(ValueError, match=r"initial.airspeed_mps: must be a number"):
        braver.monte_carlo(path, n=1, progress=False)
    params = {"seed": 1, "mass_scale": float("nan")}
    with pytest.raises(ValueError, match="params"):
        braver.refly("gust", params)


def test_handling_qualities_against_mil_f_8785c():
    ac = braver.Aircraft()
    rows = ac.handling_qualities([7.0, 12.0], phase="C")
    assert [r["airspeed_mps"] for r in rows] == [7.0, 12.0]
    slow, fast = rows
    assert all(r["phase"] == "C" for r in rows)
    # At 7 m/s the spiral doubles in under 4 s: beyond Level 3, and it is the limiting mode.
    assert slow["level"] is None and slow["limiting"].startswith("spiral: time to double")
    spiral = [c for c in slow["checks"] if c["requirement"]["mode"] == "spiral"][0]
    assert 1.0 < spiral["value"] < 4.0
    assert spiral["requirement"]["levels"][0]["min"] == 20.0
    sp = [c for c in fast["checks"] if c["requirement"]["mode"] == "short period"][0]
    assert sp["level"] == 1 and sp["requirement"]["levels"][0] == {"min": 0.35, "max": 1.3}
    # The same numbers as the modes themselves.
    modes = ac.modes(12.0)
    short = [m for m in modes["longitudinal"] if m["name"] == "short period"][0]
    assert sp["value"] == pytest.approx(short["damping_ratio"], rel=1e-12)
    assert ac.handling_qualities(12.0)[0]["phase"] == "B"
    # Beside the verdict, the Froude-scaled levels (a model of a 10 m airplane): at 10 m/s
    # the short period's CAP of about 20 (Level 3) is about 2.65 scaled, Level 1.
    ten = ac.handling_qualities(10.0)[0]
    scaled = ten["froude_scaled"]
    assert scaled["reference_span_m"] == 10.0
    assert scaled["cap_per_g_s2"] == pytest.approx(ten["cap_per_g_s2"] * 1.32 / 10.0, rel=1e-9)
    assert scaled["short_period_frequency_level"] == 1
    assert ten["level"] == 3 and scaled["level"] in (1, 2)


@pytest.mark.parametrize(
    "args, error, match",
    [
        ((float("nan"),), ValueError, "airspeeds_mps must be within"),
        ((1e308,), ValueError, "airspeeds_mps must be within"),
        ((-7.0,), ValueError, "airspeeds_mps must be within"),
        (([],), ValueError, "1..=1000 airspeeds"),
        (("fast",), TypeError, "airspeeds_mps must be a number"),
        ((3.0,), ValueError, "airspeeds_mps 3: no trim"),
        ((10.0, "D"), ValueError, "phase must be"),
    ],
)
def test_handling_qualities_bad_input_names_the_argument(args, error, match):
    with pytest.raises(error, match=match):
        braver.Aircraft().handling_qualities(*args)


def test_the_realistic_sensors_are_dispersed_per_parameter_and_reflown_exactly(short):
    laws = {"sensors": 0.3, "sensors.pitot.scale": ("uniform", 0.9, 1.1), "turbulence_seed": 1}
    runs = braver.monte_carlo(short, n=3, dispersions=laws, seed=4, progress=False)
    factors = [k for k in runs if k.startswith("sensor_scale.")]
    assert len(factors) == 15 and "sensor_scale.ahrs.gyro_bias_sigma_radps" in factors
    for k in factors:
        assert np.all(runs[k] != 1.0), k
    assert np.all((0.9 <= runs["sensor_scale.pitot.scale"]) & (runs["sensor_scale.pitot.scale"] <= 1.1))
    # The white model's one factor is not drawn for the realistic model.
    assert np.all(runs["sensor_scale"] == 1.0)
    for i in range(3):
        m = braver.refly(short, row(runs, i))["metrics"]
        for key in ("hold_rms_altitude_error_m", "hold_rms_airspeed_error_mps", "max_bank_deg"):
            assert m[key] == runs[key][i], key
    # The dispersed sensors reach the flight.
    assert len(set(runs["hold_rms_airspeed_error_mps"])) == 3
    with pytest.raises(ValueError, match="sensor_scale.pitot.scale out of range"):
        braver.refly(short, {**row(runs, 0), "sensor_scale.pitot.scale": 11.0})


def test_the_cli_writes_the_same_runs_as_parquet_and_as_csv(tmp_path, short):
    import subprocess

    import pyarrow.parquet as pq
    import pandas as pd

    from test_mavlink import braver_binary

    out = {}
    for ext in ("csv", "parquet"):
        path = tmp_path / f"runs.{ext}"
        subprocess.run([braver_binary(), "monte-carlo", "--scenario", str(short), "-n", "3", "--seed", "2",
                        "-d", "mass=0.1", "-d", "sensors=0.2", "--quiet", "--out", str(path)],
                       check=True, capture_output=True)
        out[ext] = path
    table = pq.read_table(out["parquet"])
    assert str(table.schema.field("seed").type) == "uint64"
    assert str(table.schema.field("outcome").type) == "string"
    # The success column, as the Python result has it: a boolean.
    assert str(table.schema.field("success").type) == "bool"
    from_parquet = table.to_pandas()
    from_csv = pd.read_csv(out["csv"], keep_default_na=False)
    assert list(from_parquet.columns) == list(from_csv.columns)
    assert len(from_parquet) == 3
    for col in from_csv.columns:
        if from_parquet[col].dtype.kind in "fu":
            # The CSV holds each number's shortest round-trip text (1.0 as "1"): the same numbers.
            np.testing.assert_array_equal(from_parquet[col].to_numpy(),
                                          from_csv[col].to_numpy().astype(from_parquet[col].dtype), err_msg=col)
        else:
            assert [str(v) for v in from_parquet[col]] == [str(v) for v in from_csv[col]], col


def test_without_tqdm_a_progress_bar_asked_for_says_how_to_get_one(monkeypatch, short):
    without_module(monkeypatch, "tqdm")
    with pytest.warns(UserWarning, match="pip install tqdm"):
        braver.monte_carlo(short, n=1, progress=True)


def test_a_gain_study_is_a_campaign_and_its_rows_fly_again_with_their_gains(short):
    # The roll loop's k_s1 dispersed with the estimator's GPS latency (seed 17: factors across
    # the range); everything else as the scenario flies it.
    laws = {"gains.roll_ks1": ("uniform", 0.25, 4.0), "estimator.gps_latency_s": ("uniform", 0.5, 1.5)}
    runs = braver.monte_carlo(short, n=4, dispersions=laws, seed=17, progress=False)
    k = runs["gain_scale.roll_ks1"]
    assert np.all((0.25 <= k) & (k <= 4.0)) and len(set(k)) == 4
    latency = runs["estimator_scale.gps_latency_s"]
    assert np.all((0.5 <= latency) & (latency <= 1.5))
    # Every gain and estimator setting has its column; the undispersed ones stay 1.
    assert np.all(runs["gain_scale.pitch_ks1"] == 1.0) and np.all(runs["estimator_scale.gps_gate_chi2"] == 1.0)
    # The weakest roll gain leaves the largest bank error.
    assert runs["hold_rms_bank_deg"][np.argmin(k)] == max(runs["hold_rms_bank_deg"])
    for i in range(4):
        m = braver.refly(short, row(runs, i))["metrics"]
        assert m["hold_rms_bank_deg"] == runs["hold_rms_bank_deg"][i]
    with pytest.raises(ValueError, match="gain_scale.roll_ks1 out of range"):
        braver.refly(short, {**row(runs, 0), "gain_scale.roll_ks1": 11.0})
    with pytest.raises(ValueError, match="estimator.gps_latency_s"):
        braver.refly(short, {**row(runs, 0), "estimator_scale.gps_latency_s": 10.0})
    with pytest.raises(ValueError, match="gains.airspeed_mps.*unknown"):
        braver.monte_carlo(short, n=1, dispersions={"gains.airspeed_mps": 0.1}, progress=False)
