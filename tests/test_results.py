"""Results files: layout, provenance, and that an interrupted write never corrupts the file."""

import h5py
import numpy as np
import pytest

from ngslce.io import ResultsFile, read_results
from ngslce.run import run_scene
from ngslce.scene import loads_scene

STATIC = """
name = "arc"
[mesh]
beam_elements_along = 10
[actuation]
curvature = -200.0
[analysis]
kind = "static"
load_steps = 2
"""


def test_static_run_writes_a_self_describing_file(tmp_path):
    out = run_scene(loads_scene(STATIC), tmp_path / "r.h5", progress=False)
    with h5py.File(out) as f:  # readable with h5py alone
        assert f.attrs["format"] == "ngslce-results" and f.attrs["status"] == "completed"
        assert "curvature = -200.0" in f["scene"][()].decode()
        assert f.attrs["version_ngsolve"] and f.attrs["version_ngslce"]
        assert f["static/tip_displacement"].attrs["unit"] == "m"
        assert f["model"].attrs["linear_solver"] in ("pardiso", "umfpack")
    res = read_results(out)
    assert res["static"]["load"][-1] == pytest.approx(1.0)
    assert res["static"]["outline"].shape[1:] == res["mesh"]["outline_reference"].shape
    # the tip bends towards -x for negative curvature, and the file is in metres
    assert -6e-3 < res["static"]["tip_displacement"][-1][0] < 0


def test_interrupted_flush_keeps_the_previous_file(tmp_path, monkeypatch):
    scene = loads_scene(STATIC)
    results = ResultsFile(tmp_path / "r.h5", scene)
    results.set("group", "a", np.arange(3), "m")
    results.flush()

    def broken(*args, **kwargs):
        raise OSError("disk full")

    results.set("group", "a", np.arange(5), "m")
    monkeypatch.setattr(h5py.Group, "create_dataset", broken)
    with pytest.raises(OSError):
        results.flush()
    monkeypatch.undo()
    assert read_results(tmp_path / "r.h5")["group"]["a"].tolist() == [0, 1, 2]
    assert [p.name for p in tmp_path.iterdir()] == ["r.h5"]  # no temporary file left behind


def test_failed_run_keeps_the_last_good_state(tmp_path):
    """A Newton failure ends the run with status 'failed', a message and the converged steps so far."""
    from ngslce.run import RunFailed

    scene = loads_scene(STATIC.replace("load_steps = 2", "load_steps = 2\n[solver]\nmax_iterations = 1"))
    with pytest.raises(RunFailed, match="r.h5"):
        run_scene(scene, tmp_path / "r.h5", progress=False)
    res = read_results(tmp_path / "r.h5")
    assert res["attrs"]["status"] == "failed" and "Newton" in res["attrs"]["message"]
