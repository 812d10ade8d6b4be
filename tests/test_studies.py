"""The study scripts run in quick mode, and what they plot is checked against the inputs."""

import importlib.util
import json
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


# the paper's own findings (Norouzikudiani et al., Figs. 5 and 7), which each study's summary must quote
PAPER_FINDING = {"fig5_self_oscillation": ("first mode", "9.5 Hz"),
                 "fig7_complex_oscillation": ("complex", "two distinct frequencies")}


# Fig. 7's CI mode is slow here (41 s): the documentation build, in the default run, executes the same
# `--ci` mode of both studies (tests/test_docs.py), so the default run still fails if it crashes; the
# checks of its scene and summary below run with -m slow
@pytest.mark.parametrize("name, length, intensity", [
    ("fig5_self_oscillation", 6e-3, 1.8e5),
    pytest.param("fig7_complex_oscillation", 10e-3, 1.9e5, marks=pytest.mark.slow)])
def test_paper_figure_studies_ci_mode(tmp_path, name, length, intensity):
    """Fig. 5 and Fig. 7 studies in their smallest mode (quick="ci": coarsest mesh, 0.04 s)."""
    study = load(name)
    results = study.run(quick="ci", output_dir=tmp_path)
    from ngslce.io import read_results

    res = read_results(results)
    assert res["attrs"]["status"] == "completed"
    sc = res["scene_resolved"]
    # the study runs the paper's case (Table 1 and §3), only on a coarser mesh and for a shorter time
    assert sc["geometry"]["beam_length"] == pytest.approx(length)
    assert sc["light"]["peak_intensity"] == pytest.approx(intensity)
    assert sc["light"]["center_height"] == pytest.approx(8.5e-3)
    assert sc["fluid"]["viscosity"] == pytest.approx(1e-3)
    assert res["timeseries"]["time"][-1] == pytest.approx(0.04)
    png = study.plot(results, tmp_path)
    assert png.exists() and png.stat().st_size > 20_000
    text = study.summary(results)
    # the summary gives the run's verdict from its results file and the paper's finding beside it
    from ngslce.summary import summarize

    assert summarize(results).as_text() in text
    paper = text.split("paper:", 1)[1]
    assert all(fact in paper for fact in PAPER_FINDING[name])


def test_fig7_phase_markers():
    """A-G on a synthetic period: A and G at successive k_s maxima, the rest inside and in time order."""
    fig7 = load("fig7_complex_oscillation")
    f = 5.0
    t = np.linspace(0, 1.05, 4201)
    k_s = 1000 + 500 * np.cos(2 * np.pi * f * t)  # maxima at t = n / f; the last interior pair: 0.8, 1.0
    tip = -1e-3 * np.sin(2 * np.pi * f * t + 0.3)
    marks, how = fig7.phase_markers(t, k_s, tip, f)
    assert len(marks) == 7 and np.all(np.diff(marks) > 0)
    assert marks[0] == pytest.approx(0.8, abs=1e-3) and marks[-1] == pytest.approx(1.0, abs=1e-3)
    assert "k_s maxima" in how
    # the k_s minimum (t = 0.9) and the tip's extrema inside the period are among the markers
    tip_extrema = (np.array([0.25, 0.75]) - 0.3 / (2 * np.pi)) / f + 0.8
    for tm in (0.9, *tip_extrema):
        assert np.min(np.abs(marks - tm)) < 1e-3
    static, how = fig7.phase_markers(t, np.full_like(t, 3.0), np.zeros_like(t), float("nan"))
    assert np.allclose(static, np.linspace(0.945, 1.05, 7)) and "static" in how


def test_fig5_sensitivity_cases_and_episodes():
    """The sweep's scenes change only the named fields; shadow episodes are counted from the power."""
    sens = load("fig5_sensitivity")
    base = sens.scene("base", quick=False)
    tc = sens.scene("tc100", quick=True, end_time=0.1)
    assert tc.solid.stretch_law.transition_temperature == pytest.approx(273.15 + 100.1)
    assert tc.mesh.beam_elements_along == 12 and tc.solver.threads == 1 and tc.analysis.end_time == 0.1
    assert tc.light == base.light and tc.fluid == base.fluid and tc.geometry == base.geometry
    j = sens.scene("j5.0e5", quick=False)
    assert j.light.peak_intensity == 5.0e5 and j.solid == base.solid and j.mesh == base.mesh
    t = np.linspace(0, 1, 1001)
    power = np.full_like(t, 100.0)
    for start in (0.2, 0.5, 0.52, 0.8):  # the drop at 0.52 follows 0.5 within 50 ms: one episode
        power[(t >= start) & (t < start + 0.01)] = 10.0
    power[(t >= 0.9) & (t < 0.95)] = 60.0  # a partial shade above half the power is not counted
    assert sens.shadow_episodes({"timeseries": {"time": t, "absorbed_power": power}}) == 3


def test_convergence_criterion_words_and_second_lines():
    """Runs agree on the state when their words are equal, or when "complex" and "oscillating" are one
    two-line motion whose second line sits about the 10 % that separates the words (the measured
    near-threshold runs: 31.5 Hz at 7-9 % on the default mesh, 31.6 Hz at 8-25 % on the fine one)."""
    conv = load("convergence_self_oscillation")
    base = {"mode": 3, "frequency_hz": 88.0, "amplitude_mm": 0.25}
    oscillating = dict(base, verdict="oscillating", second_line_hz=31.52, second_line_share_min=0.073,
                       second_line_share_max=0.09)
    complex_ = dict(base, verdict="complex", second_line_hz=31.60, second_line_share_min=0.081,
                    second_line_share_max=0.247)
    assert conv._agree(oscillating, complex_) and conv._agree(complex_, oscillating)
    # shares that do not overlap: a weak line against a strong one is a different motion
    assert not conv._agree(oscillating, dict(complex_, second_line_share_min=0.12))
    # another second line, or none at all (a record without the keys: an older run's)
    assert not conv._agree(oscillating, dict(complex_, second_line_hz=35.0))
    assert not conv._agree(dict(base, verdict="oscillating"), complex_)
    assert not conv._agree(dict(oscillating, verdict="static"), complex_)
    # the numbers still have to agree
    assert not conv._agree(oscillating, dict(complex_, amplitude_mm=0.28))
    assert not conv._agree(oscillating, dict(complex_, mode=2))


def test_convergence_criterion_with_a_run_missing():
    """A pair that disagrees decides "not converged" though the other pair's run is missing; agreeing
    pairs with a run missing leave it undecided (None)."""
    conv = load("convergence_self_oscillation")
    run = {"case": "sustained", "verdict": "undecided", "mode": 3, "amplitude_mm": 0.2}
    default = dict(run, level="default", tolerance=5e-4, frequency_hz=93.8)
    fine = dict(run, level="fine", tolerance=5e-4, frequency_hz=29.3)
    assert conv.converged([default, fine], "sustained") is False
    assert conv.converged([default, dict(fine, frequency_hz=93.0)], "sustained") is None
    # an interrupted run does not count
    assert conv.converged([default, dict(fine, status="interrupted")], "sustained") is None


def test_convergence_and_chatter_studies_ci_mode(tmp_path):
    """The convergence study (three runs of 0.04 s) and the chatter probes from one of its end states in
    their CI modes: files, records and the criterion's bookkeeping."""
    conv = load("convergence_self_oscillation")
    conv.run("ci", tmp_path / "conv")
    records = conv.table(tmp_path / "conv", "ci")
    assert [(r["level"], r["tolerance"]) for r in records] == [("coarse", 1e-3), ("coarse", 5e-4), ("quick", 5e-4)]
    assert all(r["end_time_s"] == pytest.approx(0.04) and r["dofs"] > 0 and r["steps"] > 0 for r in records)
    # the criterion compares the pairs it names; a missing run makes it undecidable (None)
    assert conv.converged(records, "near-threshold", "ci") in (True, False)
    assert conv.converged(records[:1], "near-threshold", "ci") is None
    written = conv.write_json(tmp_path / "conv", "ci", path=tmp_path / "convergence.json")
    import json

    saved = json.loads(written.read_text())
    assert {"case", "level", "dofs", "tolerance", "steps", "wall_s", "verdict", "frequency_hz", "amplitude_mm",
            "mode", "converged"} <= set(saved[0])
    # written again from a folder that lacks a run (runs are made over several sessions): its record
    # stays as it was, the others are rewritten from their files, in the study's order
    moved = tmp_path / "conv" / "near-threshold_coarse_tol0.001.h5"
    moved.rename(tmp_path / "elsewhere.h5")
    saved[0]["wall_s"] = -1.0  # a marker: only the kept record can carry it
    (tmp_path / "convergence.json").write_text(json.dumps(saved))
    # the record is of the current model (a checkout that is no git clone could not tell: the rule that
    # asks git is stood in for here, and checked on a record that names no commit below)
    of_model = conv._of_current_model
    conv._of_current_model = lambda commit: True
    try:
        again = json.loads(conv.write_json(tmp_path / "conv", "ci", path=tmp_path / "convergence.json").read_text())
    finally:
        conv._of_current_model = of_model
    assert [(r["level"], r["tolerance"]) for r in again] == [("coarse", 1e-3), ("coarse", 5e-4), ("quick", 5e-4)]
    assert again[0]["wall_s"] == -1.0 and all(r["wall_s"] > 0 for r in again[1:])
    # a kept record that names no commit cannot be shown to be of the current model: it is dropped
    again[0]["commit"] = "-"
    (tmp_path / "convergence.json").write_text(json.dumps(again))
    dropped = json.loads(conv.write_json(tmp_path / "conv", "ci", path=tmp_path / "convergence.json").read_text())
    assert [(r["level"], r["tolerance"]) for r in dropped] == [("coarse", 5e-4), ("quick", 5e-4)]
    (tmp_path / "elsewhere.h5").rename(moved)
    chatter = load("chatter_probes")
    chatter.run(tmp_path / "conv" / "near-threshold_quick_tol0.0005.h5", "ci", tmp_path / "probes")
    probe = chatter.table(tmp_path / "probes", "ci")
    assert len(probe) == 1 and probe[0]["dt_s"] == 1e-4 and probe[0]["start_s"] == pytest.approx(0.04)


@pytest.mark.slow  # 68 s of runs; run_scene and the verdict it reads run in the other studies' CI modes
def test_accuracy_cost_study_ci_mode(tmp_path):
    """The accuracy-cost study in its CI mode: one row per knob value, the finest its own reference."""
    cost = load("accuracy_cost")
    cost.run("ci", tmp_path / "cost")
    rows = cost.table(tmp_path / "cost", "ci")
    assert {r["knob"] for r in rows} == {"time tolerance", "beam elements along"}
    finest = [r for r in rows if r["value"] in (1e-3, 8)]
    assert all(r["frequency_error"] == 0 or np.isnan(r["frequency_error"]) for r in finest)
    assert cost.plot(tmp_path / "cost", "ci").exists()
    table = cost.write_json(tmp_path / "cost", "ci", path=tmp_path / "accuracy_cost.json").with_name(
        "accuracy_cost_table.md").read_text().splitlines()
    assert len(table) == 2 + len(rows) and table[2].startswith(f"| {rows[0]['knob']} |")


@pytest.mark.slow  # 63 s: two runs; the calibrated law itself is checked in tests/test_materials.py
def test_calibration_study_ci_mode(tmp_path):
    """The calibration study's CI mode (two 0.03 s runs on a coarse mesh: no cycles yet, so no fit)."""
    cal = load("calibrate_paper_law")
    out = cal.run("ci", tmp_path)
    assert [x["scale"] for x in out["ladder"]] == [2.8, 3.6]
    assert all(x["status"] == "completed" and not x["qualifies"] for x in out["ladder"])
    assert out["scale"] is None  # nothing to fit: the table says so, no value is invented
    assert "| coarse | korpas-fit, scaled | 2.8 |" in cal.markdown_table(out)
    assert out["fits"] == {"coarse": None} and (tmp_path / "coarse" / "scale2.8.h5").exists()
    assert cal.plot(tmp_path, "ci").exists()


def test_calibration_fit_rule():
    """The calibration's fit rule on given points: linear between the bracketing first-mode runs, else
    the closest run."""
    cal = load("calibrate_paper_law")
    reached = cal.fit([(2.8, 8.4), (3.0, 8.8), (3.4, 9.6)])
    assert reached["reached"] and reached["bracket"] == [3.0, 3.4]
    assert reached["scale"] == pytest.approx(3.0 + 0.7 / 2.0)  # 8.8 Hz + 2 Hz per unit of s
    short = cal.fit([(2.8, 8.4), (3.0, 8.8)])
    assert not short["reached"] and short["scale"] == 3.0 and short["slope_hz_per_unit_scale"] == pytest.approx(2.0)
    assert cal.fit([]) is None and cal.fit([(2.6, None)]) is None
    # no line across a run that does not oscillate (measured on the default level: 7.9 Hz at s = 2.4,
    # none at 2.6, 11.2 Hz at 2.8): the closest oscillating run, without a slope
    gap = cal.fit([(2.4, 7.9), (2.6, None), (2.8, 11.2)])
    assert not gap["reached"] and gap["scale"] == 2.4 and gap["slope_hz_per_unit_scale"] is None


@pytest.mark.slow  # 26 s of runs; the verdict's regimes it reports are checked in tests/test_verdict*.py
def test_fig5_fine_long_study_ci_mode(tmp_path):
    """The long Fig. 5 run's study in CI mode (0.03 s, coarse mesh): its run, and its report read from
    the results file alone -- the law from the file's own scene, the verdict's regimes. Full mode is
    the fine level to 2 s with the shipped law."""
    study = load("fig5_fine_long")
    path = study.run("ci", tmp_path)
    written = study.write_json(tmp_path, "ci", path=tmp_path / "long.json")
    r = json.loads(written.read_text())
    assert path.exists() and (r["law"], r["scale"]) == ("paper-calibrated", 1.0)
    assert r["end_time_s"] == pytest.approx(0.03) and r["verdict"] in ("static", "undecided")
    assert r["regime_split"] and r["dofs"] > 0
    assert "The paper-calibrated law (s = 1) over 0.03 s on the coarse level" in written.with_name(
        "long_table.md").read_text()
    full = study.scene("full")
    assert full.mesh.level == "fine" and full.analysis.end_time == 2.0 and full.solver.threads == 1
    # another length: the same scene but for the beam, in its own file
    longer = study.scene("full", 0.008)
    assert longer.geometry.beam_length == 0.008 and longer.replace(geometry=full.geometry, name=full.name) == full
    assert study.results_path(tmp_path, 0.008).name == "fig5_fine_long_L8mm.h5"


def test_remesh_transfer_study_ci_mode():
    """The remesh study on the CI mesh (2 ms in: the mesh hardly deformed, but the water already moving):
    every sample point located on the curved old mesh, and the L2 projection keeping the water's
    momentum where the former straightened sampling did not."""
    study = load("remesh_transfer")
    result = study.measure("ci")
    assert result["located_fraction"] == 1.0 and result["dofs_after"] > 0
    curved, former = result["change_curved"], result["change_straightened"]
    print(f"\nmomentum changes by {curved['momentum_change_of_its_magnitude']:.2%} (former "
          f"{former['momentum_change_of_its_magnitude']:.2%}), kinetic energy by {curved['kinetic']:.2%}")
    # the projection conserves int v . w for every free w; the constants are not among them (the
    # interface's and the walls' dofs are fixed), so momentum changes by the interface layer's share:
    # measured 0.98 % of its magnitude (the former transfer 5.4 %); the bound leaves 3x for the mesh
    assert curved["momentum_change_of_its_magnitude"] < 0.03
    assert former["momentum_change_of_its_magnitude"] > 2 * curved["momentum_change_of_its_magnitude"]
    # the kinetic energy: the projection's error of a field the new mesh represents (measured -0.5 %)
    assert abs(curved["kinetic"]) < 0.02
    # remeshed by hand at 2 ms against unremeshed to 4 ms: a change of the coarse CI mesh's size
    # (measured 3.6 % of the range the tip sweeps; the full mode's 12-along mesh: doc/data)
    pair = study.remesh_invariance("ci", jobs=1)
    assert pair["max_tip_difference_mm"] < 0.1 * max(pair["tip_range_mm"])
