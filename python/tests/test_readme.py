"""Every Python example of the README runs verbatim (the fenced ```python blocks, in order, in
one namespace) from an empty scratch directory, as a new user would run it, and mypy --strict
finds nothing in it."""

import os
import pathlib
import re

import braver

README = pathlib.Path(__file__).resolve().parents[2] / "README.md"


def blocks():
    return re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)


def test_the_readme_has_python_examples():
    assert len(blocks()) >= 1
    assert any("braver.plot.flight(r)" in b for b in blocks())


def test_every_readme_python_example_runs_verbatim(tmp_path, monkeypatch):
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.chdir(tmp_path)
    assert not any(tmp_path.iterdir())
    namespace = {}
    for i, code in enumerate(blocks()):
        exec(compile(code, f"README.md python block {i}", "exec"), namespace)
    # What the examples wrote is there.
    assert (tmp_path / "flight.png").stat().st_size > 0
    assert (tmp_path / "flight.mcap").stat().st_size > 0
    assert os.path.exists("flight.mcap")


def test_mypy_strict_passes_over_the_readme_examples(tmp_path):
    import subprocess
    import sys

    import pytest

    pytest.importorskip("mypy", reason="mypy is in the test extra")
    script = tmp_path / "readme_examples.py"
    script.write_text("\n".join(blocks()))
    r = subprocess.run([sys.executable, "-m", "mypy", "--strict", "--no-incremental", "--follow-imports=silent",
                        str(script)], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
