"""The two-laser study (issue 16) in its CI mode: three 0.04 s runs, what they record, the plot, the
table and its JSON."""

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

STUDY = Path(__file__).resolve().parents[1] / "studies" / "two_lasers_pumping.py"


def load():
    spec = importlib.util.spec_from_file_location("two_lasers_pumping", STUDY)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


# 71 s (three runs): slow. The two light sheets and their shadows are checked in the default run by
# tests/test_light_sources.py, the pumping measures by tests/test_pumping.py; the study's own plot,
# table and JSON, and a two-sheet Navier-Stokes run, only with -m slow
@pytest.mark.slow
def test_two_lasers_study_ci_mode(tmp_path):
    study = load()
    paths = study.run("ci", tmp_path)
    from ngslce.io import read_results

    runs = [read_results(p) for p in paths]
    assert [r["attrs"]["status"] for r in runs] == ["completed"] * 3
    single, two, navier = runs
    # the study runs the Fig. 5 beam and light, with the second sheet from above where asked
    for res, n_sheets, model in ((single, 1, "stokes"), (two, 2, "stokes"), (navier, 2, "navier-stokes")):
        sc = res["scene_resolved"]
        assert sc["geometry"]["beam_length"] == pytest.approx(6e-3)
        assert sc["fluid"]["model"] == model
        sources = sc["light"]["sources"]
        assert len(sources) == n_sheets and sources[0]["peak_intensity"] == pytest.approx(1.8e5)
        assert sources[0]["offset"] == pytest.approx(0.5e-3) and sources[0]["direction_deg"] == 0.0
        if n_sheets == 2:
            assert sources[1]["direction_deg"] == -90.0 and sources[1]["peak_intensity"] == pytest.approx(1.8e5)
        ts = res["timeseries"]
        assert ts["time"][-1] == pytest.approx(0.04)
        assert ts["absorbed_power_sources"].shape == (len(ts["time"]), n_sheets)
        assert np.allclose(ts["absorbed_power_sources"].sum(axis=1), ts["absorbed_power"], rtol=1e-12)
        assert ts["control_flux"].shape == (len(ts["time"]), 2) and np.isfinite(ts["control_flux"]).all()
        assert res["mesh"]["control_lines"].shape == (2, 4)
    # the second sheet heats too (its share is small on the nearly straight beam: the tip, then the back)
    assert two["timeseries"]["absorbed_power_sources"][-1, 1] > 0
    # the same first sheet: its power is that of the single sheet's run to within the shape's difference
    assert two["timeseries"]["absorbed_power_sources"][-1, 0] == pytest.approx(
        single["timeseries"]["absorbed_power"][-1], rel=0.05)
    png = study.plot(paths, tmp_path)
    assert png.exists() and png.stat().st_size > 30_000
    rows = json.loads(study.write_json(paths, tmp_path / "two_lasers.json").read_text())["cases"]
    assert [(r["model"], r["J2_W_m2"]) for r in rows] == [("stokes", 0.0), ("stokes", 1.8e5),
                                                          ("navier-stokes", 1.8e5)]
    text = study.summary(paths)
    assert text.count("\n") == 2 and "J2 = 180000 W/m^2" in text
