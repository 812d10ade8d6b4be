"""The study scripts run in quick mode, and what they plot is checked against the inputs."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

STUDIES = Path(__file__).resolve().parents[1] / "studies"


def load(name):
    spec = importlib.util.spec_from_file_location(name, STUDIES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_fig4_light_profile(tmp_path):
    fig4 = load("fig4_light_profile")
    results = fig4.run(quick=True, output_dir=tmp_path)
    png = fig4.plot(results, tmp_path)
    assert png.exists() and png.stat().st_size > 10_000
    from ngslce.io import read_results

    res = read_results(results)
    j0, mid = fig4.boundary_intensity(res["mesh"]["outline_reference"], res["scene_resolved"]["light"])
    # straight beam: only the front (x = clamp_x - H/2) is lit, peaking at J_o at the sheet's centre
    lit = j0 > 0
    assert np.allclose(mid[lit, 0], 12.5e-3 - 30e-6)
    peak = mid[np.argmax(j0), 1]
    # segment midpoints lie within half a sample spacing (<= 0.04 mm) of the centre: exp(-(0.04/0.265)^2/2)
    assert j0.max() == pytest.approx(1.8e5, rel=1.5e-2)
    assert peak == pytest.approx(8.5e-3, abs=0.1e-3)
