"""Run summaries from results files: the tip's principal motion, its frequency and kind."""

import numpy as np
import pytest

from ngslce.io import ResultsFile
from ngslce.scene import loads_scene
from ngslce.summary import principal_motion, summarize


def fake_run(path, tip):
    """A results file with only the groups summarize() reads."""
    t = np.linspace(0, 2.0, len(tip))
    res = ResultsFile(path, loads_scene(""))
    res.set("mesh", "beam_x1", np.array([-30e-6, 30e-6]), "m")
    res.set("mesh", "beam_x2", np.linspace(0, 6e-3, 7), "m")
    for ti, di in zip(t, tip):
        res.append("timeseries", time=ti, tip_displacement=di)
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
