"""Run summaries from results files: the tip's principal motion, its frequency and kind."""

import math

import numpy as np
import pytest

from ngslce.io import ResultsFile
from ngslce.scene import loads_scene
from ngslce.summary import principal_motion, summarize


def fake_run(path, tip, power=None):
    """A results file with only the groups summarize() reads."""
    t = np.linspace(0, 2.0, len(tip))
    res = ResultsFile(path, loads_scene(""))
    res.set("mesh", "beam_x1", np.array([-30e-6, 30e-6]), "m")
    res.set("mesh", "beam_x2", np.linspace(0, 6e-3, 7), "m")
    for i, (ti, di) in enumerate(zip(t, tip)):
        extra = {} if power is None else {"absorbed_power": power[i]}
        res.append("timeseries", time=ti, tip_displacement=di, **extra)
    res.flush()
    return path


def test_symmetric_swing_is_analysed_at_its_fundamental(tmp_path):
    """A tip swinging left-right about the vertical rises twice per cycle; the principal direction of
    its motion is horizontal, so the 12 Hz fundamental is reported, not the 24 Hz of its height."""
    t = np.linspace(0, 2.0, 4001)
    phase = 2 * np.pi * 12.0 * t
    tip = np.column_stack([3e-3 * np.sin(phase), -1e-3 * (1 - np.cos(2 * phase))])
    run = summarize(fake_run(tmp_path / "r.h5", tip))
    assert run.kind == "oscillating"
    assert run.frequency == pytest.approx(12.0, rel=1e-3)  # analysis resolves a sine to 0.1 %
    assert run.amplitude == pytest.approx(3e-3, rel=0.05)


def test_decaying_motion_is_static(tmp_path):
    t = np.linspace(0, 2.0, 4001)
    tip = np.column_stack([1e-3 * np.exp(-3 * t) * np.sin(2 * np.pi * 9.5 * t), -1e-3 * np.ones_like(t)])
    assert summarize(fake_run(tmp_path / "r.h5", tip)).kind == "static"


def test_principal_direction_of_a_vertical_motion():
    t = np.linspace(0, 1, 101)
    tip = np.column_stack([0.1 * np.sin(t * 20), np.sin(t * 20) + 2])
    projected = principal_motion(t, tip, 0.25)
    assert np.allclose(projected - projected.mean(), (tip @ np.array([0.1, 1]) / np.hypot(0.1, 1))
                       - (tip @ np.array([0.1, 1]) / np.hypot(0.1, 1)).mean())


def test_verdict_with_shadows_and_its_row(tmp_path):
    """A 5.5 Hz swing shadowed near each lowest point: the absorbed power is read and every cycle counts
    as shadowed; the row for a regime map holds plain numbers and strings."""
    t = np.linspace(0, 2.0, 4001)
    phase = 2 * np.pi * 5.5 * t
    tip = np.column_stack([0.3e-3 * np.sin(phase), -4e-3 + 2e-3 * np.sin(phase)])
    power = np.where(np.sin(phase) < -0.9, 0.0, 225.0)
    run = summarize(fake_run(tmp_path / "r.h5", tip, power))
    assert run.kind == run.verdict.word == "oscillating"
    last = run.verdict.regimes[-1]
    assert last.cycles == 10 and last.shadowed == 10  # whole max-to-max cycles in 2 s from t = P/4
    row = run.as_row()
    assert row["verdict"] == "oscillating" and row["cycles"] == 10
    assert row["frequency_hz"] == pytest.approx(5.5, rel=1e-3)  # a sine: analysis's 0.1 % target
    # along the principal direction the swing is hypot(2, 0.3) mm; sampled at 2 kHz, exact to ~1e-4
    assert row["amplitude_mm"] == pytest.approx(np.hypot(2.0, 0.3), rel=1e-3)
    assert np.isnan(row["mode"])  # no snapshots in this file
    assert all(isinstance(v, (str, int, float)) for v in row.values())
    assert "verdict: oscillating" in run.as_text()


def test_a_regime_the_snapshots_do_not_resolve_has_no_mode(monkeypatch):
    """Snapshots 10 ms apart cannot tell a 47 Hz motion's shape (the calibration's s = 3.6 run read it
    as mode 1, the static bend): no mode; at 9 Hz (11 snapshots a period) the shapes are classified."""
    from types import SimpleNamespace

    from ngslce import summary

    res = {"snapshots": {"time": np.arange(0.0, 1.0, 0.01), "outline": np.zeros((100, 4, 2))}}
    classified = SimpleNamespace(mode=1, shares=np.array([0.9, 0.1]))
    monkeypatch.setattr(summary, "centre_line_angles", lambda r: (np.linspace(0, 1, 4), np.zeros((100, 4))))
    monkeypatch.setattr(summary, "classify_mode", lambda s, theta, quantity: classified)
    fast = SimpleNamespace(kind="cycles", t_start=0.2, t_end=0.3, frequency=47.0)
    slow = SimpleNamespace(kind="cycles", t_start=0.0, t_end=0.4, frequency=9.0)
    assert summary.regime_mode(res, fast) == (None, None)
    assert summary.regime_mode(res, slow) == (1, 0.9)


def test_band_shares_of_an_intermittent_record():
    """Time shares per frequency band after a start time: a regime is counted for its overlap only,
    rest and gaps count for no band (here 0.2 s of 30 Hz and 0.3 s of 90 Hz out of 1 s)."""
    from ngslce.cycles import Regime
    from ngslce.summary import band_shares

    regimes = [Regime("cycles", 0.0, 0.7, 6, 10.0, 1e-3, 6), Regime("rest", 0.7, 0.8, 0, math.nan, 0.0, 0),
               Regime("cycles", 0.8, 1.0, 6, 30.0, 2e-4, 0), Regime("cycles", 1.0, 1.5, 30, 90.0, 1e-4, 0)]
    bands = {"slow": (0.0, 20.0), "mid": (20.0, 70.0), "fast": (70.0, math.inf)}
    assert band_shares(regimes, 0.6, 1.6, bands) == {"slow": 0.1, "mid": 0.2, "fast": 0.5}
    assert band_shares(regimes, 0.6, 0.5, bands) is None  # ends before the start: nothing to share
