"""Every script of examples/ runs as a researcher would start it, from an empty directory,
and prints what its docstring promises."""

import os
import pathlib
import subprocess
import sys

import pytest

EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "examples"


def run(name, *args, cwd):
    r = subprocess.run([sys.executable, str(EXAMPLES / name), *args], capture_output=True, text=True, cwd=cwd,
                       timeout=120, env={**os.environ, "MPLBACKEND": "Agg"})
    assert r.returncode == 0, r.stdout + r.stderr
    return r.stdout


def test_every_example_has_a_test():
    tested = {"reproduce_paper.py", "gain_study.py", "custom_controller.py", "dask_campaign.py",
              "linear_loop_shaping.py"}
    assert {p.name for p in EXAMPLES.glob("*.py")} == tested


def test_reproduce_the_paper(tmp_path):
    out = run("reproduce_paper.py", "figs", cwd=tmp_path)
    assert "12 of 19 checks agree" in out
    assert (tmp_path / "figs" / "fig4.png").stat().st_size > 10_000


def test_a_gain_study(tmp_path):
    out = run("gain_study.py", cwd=tmp_path)
    assert out.count("\n") == 6 and "least altitude error with altitude_kp_rad_per_m" in out
    assert "campaign of 16 runs, roll_ks1 x " in out


def test_a_custom_controller_through_the_simulator(tmp_path):
    out = run("custom_controller.py", cwd=tmp_path)
    error = float(out.split("error after 8 s ")[1].split(" deg")[0])
    assert abs(error) < 0.5, out


def test_a_campaign_on_dask(tmp_path):
    pytest.importorskip("dask.distributed", reason="dask[distributed] is in the test extra")
    out = run("dask_campaign.py", "4", cwd=tmp_path)
    assert "4 runs on 2 Dask workers, identical to the local campaign" in out


def test_a_linearisation_into_python_control(tmp_path):
    pytest.importorskip("control")
    out = run("linear_loop_shaping.py", cwd=tmp_path)
    assert "phase margin" in out and "closed-loop step" in out
