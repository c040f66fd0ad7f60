"""MIL-F-8785C's short-period frequency requirement through Python, and the handling plot."""

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

import braver
import braver.plot


def _check(row, clause):
    return next(c for c in row["checks"] if c["requirement"]["clause"].startswith(clause))


def test_the_short_period_frequency_is_checked_against_the_cap_lines():
    ac = braver.Aircraft()
    for phase in ("B", "C"):
        for row in ac.handling_qualities([7.0, 10.0, 14.0], phase=phase):
            c = _check(row, "3.2.2.1.1")
            assert c["requirement"]["mode"] == "short period"
            wn = c["value"]
            # The CAP the row reports is the frequency squared over n/alpha ...
            assert row["cap_per_g_s2"] == pytest.approx(wn * wn / row["n_per_alpha_g_per_rad"], rel=1e-12)
            # ... and the Level 1 bounds are the CAP lines of Figures 2 and 3 at that n/alpha.
            lo, hi = {"B": (0.085, 3.6), "C": (0.16, 3.6)}[phase]
            bounds = c["requirement"]["levels"][0]
            na = row["n_per_alpha_g_per_rad"]
            assert bounds["max"] == pytest.approx((hi * na) ** 0.5, rel=1e-12)
            assert bounds["min"] == pytest.approx(max((lo * na) ** 0.5, 0.87 if phase == "C" else 0.0), rel=1e-12)
            # The level follows the CAP.
            cap = row["cap_per_g_s2"]
            expect = 1 if lo <= cap <= 3.6 else 2 if {"B": 0.038, "C": 0.096}[phase] <= cap <= 10.0 else 3
            assert c["level"] == expect
            # The overall level is never better than this requirement's.
            assert row["level"] is None or row["level"] >= c["level"]


def test_the_handling_plot_draws_every_requirement_over_its_bands():
    rows = braver.Aircraft().handling_qualities(list(np.arange(7.0, 15.0, 1.0)), phase="C")
    fig = braver.plot.handling(rows)
    panels = [a for a in fig.axes if a.get_visible()]
    assert len(panels) == len(rows[0]["checks"]) == 9
    titles = [a.get_title() for a in panels]
    assert any(t.startswith("short period: natural frequency") and "3.2.2.1.1" in t for t in titles)
    for a, j in zip(panels, range(9)):
        airplane = [ln for ln in a.get_lines() if ln.get_label() == "airplane"]
        assert len(airplane) == 1
        x, y = airplane[0].get_data()
        np.testing.assert_array_equal(x, [r["airspeed_mps"] for r in rows])
        values = [np.nan if r["checks"][j]["value"] is None else r["checks"][j]["value"] for r in rows]
        np.testing.assert_array_equal(y, values)
        # Three level bands over the red of beyond Level 3.
        bands = [c for c in a.collections if c.get_label().startswith("Level")]
        assert [b.get_label() for b in bands] == ["Level 3", "Level 2", "Level 1"]
        assert len(a.patches) == 1
    assert "phase C" in fig._suptitle.get_text()
    import matplotlib.pyplot as plt

    plt.close(fig)
    with pytest.raises(ValueError, match="one flight phase"):
        braver.plot.handling(rows + braver.Aircraft().handling_qualities(7.0, phase="B"))
    with pytest.raises(ValueError, match="at least one"):
        braver.plot.handling([])
