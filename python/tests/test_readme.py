"""Every Python example of the README runs verbatim (the fenced ```python blocks, in order, in
one namespace), in a scratch directory holding the one file they read that they do not write:
``dump.bin``, a capture of UBX bytes (the u-blox start-up configuration)."""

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
    (tmp_path / "dump.bin").write_bytes(bytes(braver.io.ubx_startup_config(200)))
    namespace = {}
    for i, code in enumerate(blocks()):
        exec(compile(code, f"README.md python block {i}", "exec"), namespace)
    # What the examples wrote is there.
    assert (tmp_path / "flight.png").stat().st_size > 0
    assert (tmp_path / "flight.mcap").stat().st_size > 0
    assert os.path.exists("flight.mcap")
