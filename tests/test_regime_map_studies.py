"""The parametric studies (paper Figs. 6, 8a and 9) in their CI modes, and what their map shows."""

import csv
import importlib.util
import math
from pathlib import Path

import pytest

STUDIES = Path(__file__).resolve().parents[1] / "studies"
VERDICTS = {"static", "oscillating", "complex", "intermittent", "undecided"}


def load(name):
    spec = importlib.util.spec_from_file_location(name, STUDIES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_regime_map_ci_mode(tmp_path):
    """Figs. 6 and 8a, ci: 2 lengths x 2 intensities of 0.02 s, the CSV and the three plots from the
    results; the lowest light leaves the beam at rest, the other moves without a cycle: undecided."""
    study = load("fig6_fig8_regime_map")
    assert study.main(["--ci", "-o", str(tmp_path)]) == 0
    with open(tmp_path / "fig8_regime_map.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    cases = {(float(r["beam_length_m"]), float(r["peak_intensity_w_m2"])) for r in rows}
    assert len(rows) == 4 and cases == {(6e-3, 7e3), (6e-3, 3.5e4), (8e-3, 7e3), (8e-3, 3.5e4)}
    for r in rows:
        assert r["status"] == "completed" and r["verdict"] in VERDICTS
        assert r["law"] == "paper-calibrated" and float(r["temperature_scale"]) == 1.0
        assert float(r["end_time_s"]) == pytest.approx(0.02)
        assert (tmp_path / r["results"]).exists()
    verdict = {(float(r["beam_length_m"]), float(r["peak_intensity_w_m2"])): r["verdict"] for r in rows}
    assert verdict[(6e-3, 7e3)] == "static" and verdict[(6e-3, 3.5e4)] == "undecided"
    # the short form (doc/data/regime_map.csv in full mode): the same cases and verdicts
    with open(tmp_path / "regime_map.csv", newline="") as f:
        short = list(csv.DictReader(f))
    assert list(short[0]) == ["law", "length_m", "intensity_w_m2", "gravity", "verdict", "frequency_hz",
                              "amplitude_mm", "mode"]
    assert {(float(r["length_m"]), float(r["intensity_w_m2"])): r["verdict"] for r in short} == verdict
    assert {r["gravity"] for r in short} == {"False"} and {r["law"] for r in short} == {"paper-calibrated"}
    # the onset as the grid brackets it: at rest at 7e3, nothing self-oscillates yet (undecided at 3.5e4)
    with open(tmp_path / "thresholds.csv", newline="") as f:
        onset = {float(r["length_m"]): r for r in csv.DictReader(f)}
    assert float(onset[6e-3]["bracket_low"]) == 7e3 and onset[6e-3]["bracket_high"] == ""
    assert onset[6e-3]["threshold_w_m2"] == "" and onset[6e-3]["between"] == "35000: undecided"
    assert (tmp_path / "regime_map_table.md").read_text().count("| L (mm) |") == 1
    # the case scenes are the Fig. 5 scene with the grid's values and the mode's mesh
    from ngslce.io import read_results

    res = read_results(tmp_path / rows[1]["results"])
    sc = res["scene_resolved"]
    assert sc["geometry"]["beam_length"] == float(rows[1]["beam_length_m"])
    assert sc["light"]["peak_intensity"] == float(rows[1]["peak_intensity_w_m2"])
    assert sc["light"]["center_height"] == pytest.approx(8.5e-3) and sc["mesh"]["beam_elements_along"] == 8
    for png in ("fig6a_snapshots.png", "fig6b_tip.png", "fig8_regime_map.png"):
        assert (tmp_path / png).stat().st_size > 10_000
    # run again: every case is finished, none runs anew
    stamps = {r["results"]: (tmp_path / r["results"]).stat().st_mtime_ns for r in rows}
    study.run("ci", tmp_path)
    assert {name: (tmp_path / name).stat().st_mtime_ns for name in stamps} == stamps
    # a run of one length replaces that length's rows only: the tables keep the 8 mm rows
    assert study.main(["--ci", "--lengths", "0.006", "--plot-only", "-o", str(tmp_path)]) == 0
    with open(tmp_path / "fig8_regime_map.csv", newline="") as f:
        again = list(csv.DictReader(f))
    eight = [r for r in rows if float(r["beam_length_m"]) == 8e-3]
    assert len(again) == 4 and [r for r in again if float(r["beam_length_m"]) == 8e-3] == eight
    with open(tmp_path / "regime_map.csv", newline="") as f:
        assert len(list(csv.DictReader(f))) == 4
    # a run of one cell (one length and one intensity) replaces that cell only: the 6 mm row keeps its
    # other cell (before, a run of a length replaced every row of that length)
    assert study.main(["--ci", "--lengths", "0.006", "--intensities", "7e3", "--plot-only", "-o", str(tmp_path)]) == 0

    def cells(name, length, intensity):
        with open(tmp_path / name, newline="") as f:
            return sorted((float(r[length]), float(r[intensity])) for r in csv.DictReader(f))

    expected = sorted((float(r["beam_length_m"]), float(r["peak_intensity_w_m2"])) for r in rows)
    assert cells("fig8_regime_map.csv", "beam_length_m", "peak_intensity_w_m2") == expected
    assert cells("regime_map.csv", "length_m", "intensity_w_m2") == expected


def test_regime_map_cells_say_what_the_verdict_says():
    """Undecided is shown as undecided (with the time it needs), never as static; complex shows both
    frequencies; a failed or missing run is said to be so."""
    study = load("fig6_fig8_regime_map")
    nan = math.nan
    row = {"status": "completed", "frequency_hz": nan, "secondary_frequency_hz": nan, "mode": nan,
           "needed_time_s": nan}
    assert study.cell({**row, "verdict": "static"}) == ("static", "static")
    kind, text = study.cell({**row, "verdict": "undecided", "needed_time_s": 1.25})
    assert kind == "undecided" and "undecided" in text and "1.2 s" in text and "static" not in text
    kind, text = study.cell({**row, "verdict": "complex", "frequency_hz": 6.3, "secondary_frequency_hz": 89.0,
                             "mode": 1})
    assert kind == "complex" and "6.3" in text and "89" in text and "mode 1" in text
    assert study.cell({**row, "verdict": "oscillating", "frequency_hz": 8.4, "mode": 2}) == (
        "oscillating", "8.4 Hz\nmode 2")
    assert study.cell({**row, "status": "failed", "verdict": "static"})[0] == "failed"
    assert study.cell({"status": "not run", "verdict": ""})[0] == "not run"
    # the law's scale divides the default intensities: the same map for a scaled law
    plain, scaled = study.sweep_settings("full"), study.sweep_settings("full", law_scale=2.5)
    assert scaled["grid"]["light.peak_intensity"] == pytest.approx(
        [j / 2.5 for j in plain["grid"]["light.peak_intensity"]])
    assert scaled["set"]["solid.stretch_law.temperature_scale"] == 2.5


def test_gravity_threshold_searches_of_some_lengths_add_up(tmp_path):
    """A search of 8 mm written after one of 6 mm keeps the 6 mm rows of fig9_thresholds.csv; a search
    of 6 mm again replaces them."""
    study = load("fig9_gravity_threshold")
    path = tmp_path / "fig9_thresholds.csv"

    def row(length, gravity, threshold):
        return {"beam_length_m": length, "gravity": gravity, "law": "paper-calibrated", "threshold_w_m2": threshold}

    study.write_csv(study.merged_searches(path, [row(6e-3, False, 8.875e4), row(6e-3, True, 8.875e4)]), path)
    study.write_csv(study.merged_searches(path, [row(8e-3, False, 1e5), row(8e-3, True, 9e4)]), path)
    study.write_csv(study.merged_searches(path, [row(6e-3, False, 8.6e4)]), path)
    with open(path, newline="") as f:
        got = [(float(r["beam_length_m"]), r["gravity"], float(r["threshold_w_m2"])) for r in csv.DictReader(f)]
    assert got == [(6e-3, "False", 8.6e4), (6e-3, "True", 8.875e4), (8e-3, "False", 1e5), (8e-3, "True", 9e4)]
    # the rows as read back draw the figure of every length searched (doc/img in full mode)
    with open(path, newline="") as f:
        typed = study.typed_rows([{**r, "bracket_low_w_m2": "8e4", "bracket_high_w_m2": "", "temperature_scale": "1",
                                   "status": "converged", "evaluations": "80000: static"} for r in csv.DictReader(f)])
    assert typed[1]["gravity"] is True and typed[0]["gravity"] is False and typed[2]["threshold_w_m2"] == 1e5
    assert math.isnan(typed[0]["bracket_high_w_m2"])
    assert study.plot(typed, tmp_path).stat().st_size > 10_000


def test_gravity_threshold_ci_mode(tmp_path):
    """Fig. 9, ci: per length, with and without gravity, the bracket's ends run through the threshold
    search (static at the low end; the high end moves without a cycle in 0.02 s: undecided)."""
    study = load("fig9_gravity_threshold")
    assert study.main(["--ci", "-o", str(tmp_path)]) == 0
    with open(tmp_path / "fig9_thresholds.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert sorted((float(r["beam_length_m"]), r["gravity"]) for r in rows) == [
        (6e-3, "False"), (6e-3, "True"), (8e-3, "False"), (8e-3, "True")]
    for r in rows:
        # the high end's run does not self-oscillate in 0.02 s: it is no end of a bracket, left empty
        low, high = float(r["bracket_low_w_m2"]), float(r["bracket_high_w_m2"] or "nan")
        assert low == 7e3 and math.isnan(high) and r["status"] in {"no bracket", "undecided"}
        runs = [item.split(": ") for item in r["evaluations"].split("; ")]
        assert int(r["runs"]) == len(runs) >= 1
        assert all(word in VERDICTS for _, word in runs)
        assert float(runs[0][0]) == low and runs[0][1] == "static"
    with open(tmp_path / "threshold_per_length.csv", newline="") as f:
        short = list(csv.DictReader(f))
    # the columns first, then how the row was found (the map's grid rows share the file)
    assert list(short[0])[:6] == ["law", "length_m", "gravity", "threshold_w_m2", "bracket_low", "bracket_high"]
    assert all(r["method"] == "bisection" for r in short)
    assert sorted((float(r["length_m"]), r["gravity"]) for r in short) == sorted(
        (float(r["beam_length_m"]), r["gravity"]) for r in rows)
    # a threshold only where the search converged
    status = {(float(r["beam_length_m"]), r["gravity"]): r["status"] for r in rows}
    assert all((r["threshold_w_m2"] != "") == (status[float(r["length_m"]), r["gravity"]] == "converged")
               for r in short)
    # the gravity axis reaches the scenes: [gravity] on in half of the runs
    from ngslce.io import read_results

    on, off = (list(tmp_path.glob(f"t*_enabled={flag}_*.h5")) for flag in (True, False))
    assert len(on) == len(off) >= 4
    assert all(read_results(p)["scene_resolved"]["gravity"]["acceleration"] == 9.81 for p in on)
    assert all(read_results(p)["scene_resolved"].get("gravity") is None for p in off)
    assert (tmp_path / "fig9_thresholds.png").stat().st_size > 10_000


def test_a_bad_option_is_one_line_without_traceback(tmp_path, capsys):
    study = load("fig9_gravity_threshold")
    assert study.main(["--ci", "--bracket", "1e5", "2e4", "-o", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "threshold.low" in err[0]
    assert load("fig6_fig8_regime_map").main(["--ci", "--law-scale", "-1", "-o", str(tmp_path)]) == 2
    from ngslce.sweepspec import SweepError

    for name in ("fig6_fig8_regime_map", "fig9_gravity_threshold"):
        with pytest.raises(SweepError, match="--law"):
            load(name).sweep_settings("quick", law="table")
    # the longest run: full mode only, from its end time on
    assert study.main(["--full", "--max-end-time", "1", "-o", str(tmp_path)]) == 2
    assert "--max-end-time" in capsys.readouterr().err
    with pytest.raises(SweepError, match="--max-end-time"):
        study.sweep_settings("quick", max_end_time=8.0)
    assert study.sweep_settings("full", max_end_time=8.0)["set"]["analysis.max_end_time"] == 8.0
    # a narrower final bracket; out of (0, 1) it is refused before anything runs
    assert study.sweep_settings("full", rel_tol=0.01)["threshold"]["rel_tol"] == 0.01
    assert study.main(["--ci", "--rel-tol", "2", "-o", str(tmp_path)]) == 2
    assert "rel_tol" in capsys.readouterr().err


def test_the_quick_and_full_searches_are_valid_sweeps(tmp_path):
    """Every case of the longer modes is checked now (a bad field would fail only hours into a run)."""
    from ngslce.sweepspec import load_sweep, read_sweep_file
    from ngslce.threshold import threshold_settings

    regime, threshold = load("fig6_fig8_regime_map"), load("fig9_gravity_threshold")
    for law, mode, n_cases in (("paper-calibrated", "full", 4 * 6), ("paper-calibrated", "quick", 4 * 3),
                               ("korpas-fit", "full", 4 * 8), ("korpas-fit", "quick", 4 * 3)):
        folder = tmp_path / law / mode
        _, cases = load_sweep(regime.write_sweep(mode, folder, law=law))
        assert len(cases) == n_cases and {c.scene.solver.threads for c in cases} == {1}
        assert {c.scene.solid.stretch_law.kind for c in cases} == {law}
        path = threshold.write_sweep(mode, folder, law_scale=2.0, law=law)
        _, rows = load_sweep(path)
        assert len(rows) == 4 * 2 and sum(c.scene.gravity is not None for c in rows) == 4
        assert {c.scene.solid.stretch_law.kind for c in rows} == {law}
        t = threshold_settings(read_sweep_file(path), str(path))
        assert (t["low"], t["high"]) == (threshold.BRACKETS[law][0] / 2, threshold.BRACKETS[law][1] / 2)
        assert {c.scene.solid.stretch_law.temperature_scale for c in rows} == {2.0}
    # the paper's quoted intensities (Figs. 5 and 7: 18,000 and 19,000 mW/cm^2) are cells of its map
    grid = regime.sweep_settings("full")["grid"]["light.peak_intensity"]
    assert 1.8e5 in grid and 1.9e5 in grid
    full = load_sweep(regime.write_sweep("full", tmp_path / "f"))[1][0].scene
    assert full.analysis.until_decided == regime.FULL_UNTIL_DECIDED
    assert full.analysis.end_time == regime.FULL_END_TIME and full.mesh.beam_elements_along == 24
    # full mode brackets the onset with cells below the paper's grid, in a sweep of their own (the grid's
    # case names stay); a grid the user names (--intensities) or another mode has no such cells
    grid_file, onset_file, off_file, off_onset = regime.write_sweeps("full", tmp_path / "o")
    onset = {c.values["light.peak_intensity"] for c in load_sweep(onset_file)[1]}
    assert onset_file.parent == tmp_path / "o" / regime.ONSET_FOLDER and max(onset) < min(grid)
    # the 15 mm beam, off-centre, has sweeps of its own: the centred cells keep the names of the map's
    # first run (doc/data/fig8_regime_map.csv of 2026-12-23: 000 ... 017, then 15 mm as 018 ... 023)
    names = [c.name for c in load_sweep(grid_file)[1]]
    assert len(names) == 18 and names[0] == "000_beam_length=0.006_peak_intensity=1.2e+05"
    assert names[17] == "017_beam_length=0.01_peak_intensity=2e+05"
    assert [c.name for c in load_sweep(onset_file)[1]][8] == "008_beam_length=0.01_peak_intensity=1e+05"
    assert off_file.parent == tmp_path / "o" / regime.OFF_CENTRE_FOLDER and off_onset.parent.name == "onset"
    assert {c.scene.geometry.clamp_x for c in load_sweep(off_file)[1]} == {17.5e-3}
    assert len(regime.write_sweeps("full", tmp_path / "u", intensities=[1e5])) == 2
    assert len(regime.write_sweeps("quick", tmp_path / "q", lengths=[6e-3, 8e-3])) == 1


def test_a_beam_too_long_for_the_middle_of_the_tank_stands_off_centre(tmp_path):
    """The 15 mm beam swings nearly as a rod hinged at the clamp: centred in the 25 mm tank its tip meets
    the light's wall at ~60 deg. It stands L + LIGHT_SIDE_ROOM from that wall; shorter ones stay centred."""
    from ngslce.sweepspec import SweepError, load_sweep

    regime = load("fig6_fig8_regime_map")
    cases = load_sweep(regime.write_sweep("full", tmp_path))[1]
    where = {c.values["geometry.beam_length"]: c.scene.geometry.clamp_x for c in cases}
    assert where == {6e-3: 12.5e-3, 8e-3: 12.5e-3, 10e-3: 12.5e-3, 15e-3: 17.5e-3}
    assert len(cases) == 4 * 6  # lengths and clamps zipped, not crossed
    assert "geometry.clamp_x" not in regime.sweep_settings("full", lengths=[6e-3, 8e-3])["grid"]
    with pytest.raises(SweepError, match="--lengths: 0.023"):
        regime.sweep_settings("full", lengths=[0.023])
    # the Fig. 9 search puts each length where the map does
    search = load("fig9_gravity_threshold").sweep_settings("full")
    assert dict(zip(search["zip"]["geometry.beam_length"], search["zip"]["geometry.clamp_x"])) == where


def test_the_map_runs_longer_when_asked(tmp_path, capsys):
    """--max-end-time: the 1.2 Hz swings of the 15 mm beam hold 4 cycles in the default 4 s, 6 needed."""
    regime = load("fig6_fig8_regime_map")
    assert regime.sweep_settings("full", max_end_time=8.0)["set"]["analysis.max_end_time"] == 8.0
    assert regime.sweep_settings("full")["set"]["analysis.max_end_time"] == 2 * regime.FULL_END_TIME
    for argv in (["--ci", "--max-end-time", "8"], ["--full", "--max-end-time", "1"]):
        assert regime.main([*argv, "-o", str(tmp_path)]) == 2
        assert "--max-end-time" in capsys.readouterr().err


def test_a_search_of_one_gravity_row(tmp_path):
    """--gravity on|off: one row per length, so that the two rows can have brackets of their own (the
    15 mm beam's onset is 6,750-6,875 mW/cm^2 with gravity, 11,125-11,250 without)."""
    from ngslce.sweepspec import load_sweep

    study = load("fig9_gravity_threshold")
    for word, flags in (("on", [True]), ("off", [False]), ("both", [False, True])):
        path = study.write_sweep("full", tmp_path / word, lengths=[6e-3], gravity=study.GRAVITY_ROWS[word])
        assert [c.values["gravity.enabled"] for c in load_sweep(path)[1]] == flags
