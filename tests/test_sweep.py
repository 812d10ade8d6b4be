"""Sweeps (ngslce.sweep, ngslce.sweepspec) and the threshold search (ngslce.threshold)."""

import csv
import dataclasses

import pytest

from ngslce.sweepspec import SweepError, load_sweep
from ngslce.threshold import bisect

# a CI-sized dry lit beam: 10 ms cost a few seconds
BASE = """
[mesh]
beam_elements_along = 8
[heat]
[light]
peak_intensity = 3.5e5
[analysis]
kind = "transient"
end_time = 0.01
[time]
tolerance = 5e-3
[output]
png = false
"""


def sweep_file(tmp_path, body: str, base: str = BASE):
    (tmp_path / "base.toml").write_text(base)
    path = tmp_path / "sweep.toml"
    path.write_text('base = "base.toml"\nname = "t"\n' + body)
    return path


def test_cases_are_the_grid_times_the_zip_and_each_one_is_checked(tmp_path):
    path = sweep_file(tmp_path, """
[grid]
"geometry.beam_length" = [6e-3, 8e-3]
"light.peak_intensity" = { start = 1e5, stop = 3e5, num = 3 }
[zip]
"mesh.beam_elements_along" = [8, 12]
"time.tolerance" = [5e-3, 2e-3]
[set]
"gravity.acceleration" = 9.81
""")
    settings, cases = load_sweep(path)
    assert len(cases) == 2 * 3 * 2
    assert [c.index for c in cases] == list(range(12))
    first, last = cases[0].scene, cases[-1].scene
    assert first.geometry.beam_length == 6e-3 and first.light.peak_intensity == 1e5
    assert last.geometry.beam_length == 8e-3 and last.light.peak_intensity == pytest.approx(3e5)
    assert first.mesh.beam_elements_along == 8 and last.mesh.beam_elements_along == 12
    assert last.time.tolerance == 2e-3
    assert first.gravity is not None and first.gravity.acceleration == 9.81  # a [set] field switched it on
    assert first.solver.threads == 1  # the cases, not the threads, are the parallelism
    assert first.analysis.end_time == 0.01  # the base's
    assert set(settings["axes"]) == {"geometry.beam_length", "light.peak_intensity", "mesh.beam_elements_along",
                                     "time.tolerance"}


@pytest.mark.parametrize("body, message", [
    ('[grid]\n"light.peak_intensityy" = [1e5]\n', "light.peak_intensityy"),
    ('[grid]\n"light.peak_intensity" = []\n', "empty"),
    ('[grid]\n"light.peak_intensity" = [1e5, -2e5]\n', "case 1.*light.peak_intensity.*out of range"),
    ('[set]\n"analysis.end_time" = 1.0\n', "varies nothing"),
    ('[grid]\n"light.peak_intensity" = { start = 1e5, stop = 2e5 }\n', "start, stop, num"),
    ('[zip]\n"light.peak_intensity" = [1e5, 2e5]\n"light.sigma" = [1e-4]\n', "one length"),
    ('[grid]\n"light" = [1e5]\n', "dotted"),
    ('[grids]\n"light.peak_intensity" = [1e5]\n', "unknown key 'grids'"),
])
def test_bad_sweep_files_are_refused_naming_the_field(tmp_path, body, message):
    with pytest.raises(SweepError, match=message):
        load_sweep(sweep_file(tmp_path, body))


def test_a_missing_base_scene_is_refused(tmp_path):
    path = tmp_path / "sweep.toml"
    path.write_text('base = "nowhere.toml"\n[grid]\n"light.peak_intensity" = [1e5]\n')
    with pytest.raises(SweepError, match="nowhere.toml"):
        load_sweep(path)


def test_a_two_case_sweep_runs_resumes_and_skips(tmp_path):
    """On a LocalCluster: both cases run and are summarised; a case that stopped early (completed to
    half its end time, as after a kill and an earlier run) continues from its checkpoint; a second
    sweep runs nothing."""
    from ngslce.io import read_results
    from ngslce.run import run_scene
    from ngslce.sweep import prepare, run_sweep

    path = sweep_file(tmp_path, '[grid]\n"light.peak_intensity" = [2e5, 3.5e5]\n')
    out = tmp_path / "out"
    _, cases, jobs = prepare(path, out)
    half = cases[1].scene.replace(analysis=dataclasses.replace(cases[1].scene.analysis, end_time=0.005))
    run_scene(half, jobs[1][1], progress=False)
    summary = run_sweep(path, out, workers=2, progress=False)
    rows = list(csv.DictReader(open(summary)))
    assert [r["status"] for r in rows] == ["completed", "completed"]
    assert [float(r["light.peak_intensity"]) for r in rows] == [2e5, 3.5e5]
    resumed = read_results(jobs[1][1])["timeseries"]["time"]
    assert resumed[0] == 0.0 and resumed[-1] == pytest.approx(0.01)  # the early part kept, then continued
    stamps = [p.stat().st_mtime_ns for p in (out / f"{c.name}.h5" for c in cases)]
    run_sweep(path, out, workers=1, progress=False)
    assert [p.stat().st_mtime_ns for p in (out / f"{c.name}.h5" for c in cases)] == stamps  # skipped
    xarray = pytest.importorskip("xarray")
    with xarray.open_dataset(out / "summary.nc", engine="scipy") as ds:
        assert ds.sizes["case"] == 2
        assert list(ds["light__peak_intensity"].values) == [2e5, 3.5e5]


def test_bisection_finds_a_known_threshold():
    """A synthetic onset at 2.345e5: static below, oscillating above."""
    calls = []

    def verdict_of(value):
        calls.append(value)
        return "oscillating" if value >= 2.345e5 else "static"

    b = bisect(verdict_of, 1e5, 6e5, rel_tol=0.02)
    assert b.status == "converged"
    assert b.low < 2.345e5 <= b.high
    assert b.high - b.low <= 0.02 * b.high
    # bisection of a 5e5 bracket to 2 % of ~2.4e5 (4.7e3): ceil(log2(5e5 / 4.7e3)) = 7 midpoints + 2 ends
    assert len(calls) <= 9


def test_bisection_reports_a_bracket_that_does_not_bracket():
    assert bisect(lambda v: "oscillating", 1e5, 6e5).status == "no bracket"
    assert bisect(lambda v: "static", 1e5, 6e5).status == "no bracket"
    undecided = bisect(lambda v: "undecided" if 2e5 < v < 4e5 else ("static" if v < 3e5 else "oscillating"),
                       1e5, 6e5)
    assert undecided.status == "undecided" and undecided.low == 1e5 and undecided.high == 6e5
    assert undecided.shown() == (1e5, 6e5)  # both ends were run and are ends; the midpoint was undecided
    # an undecided or wrong-sided end is no end of a bracket: thresholds.csv leaves it empty
    assert bisect(lambda v: "undecided", 1e5, 6e5).shown() == (None, None)
    assert bisect(lambda v: "static", 1e5, 6e5).shown() == (1e5, None)
    assert bisect(lambda v: "intermittent" if v > 3e5 else "static", 1e5, 6e5).shown()[1] is not None


def test_the_command_refuses_a_bad_sweep_in_one_line(tmp_path):
    import subprocess
    import sys

    path = sweep_file(tmp_path, '[grid]\n"light.peak_intensity" = [-1.0]\n')
    out = subprocess.run([sys.executable, "-m", "ngslce.cli", "-q", "sweep", str(path), "-o", str(tmp_path / "o")],
                         capture_output=True, text=True)
    err = out.stderr.strip().splitlines()
    assert out.returncode == 2
    assert len(err) == 1 and "light.peak_intensity" in err[0] and "Traceback" not in out.stderr
