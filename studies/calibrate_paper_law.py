# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # A lambda_par(T) law calibrated to the paper: one parameter fitted to Fig. 5's 9.5 Hz
#
# **What it shows.** The paper's spontaneous-stretch law comes from experiments it does not publish.
# With our default, the Korpas et al. fit (doc/design.md §1), the paper's own Fig. 5 scene (L = 6 mm,
# 18,000 mW/cm^2, submerged, self-shadowing) bends to a static ~45 deg. This study fits ONE parameter to
# ONE observation of the paper: Fig. 5's first-mode self-oscillation at 9.5 Hz. The parameter is the
# law's temperature scale s (`solid.stretch_law.temperature_scale`): lambda_s(T) = lambda(T_ref +
# s (T - T_ref)), the Korpas material's contraction curve reached at s times less heating -- an LCE
# with the same total contraction (bounded by the Korpas data's ~41 % step plus the linear part) and a
# lower transition temperature (T_c - T_ref divided by s) and its total contraction held within the
# Korpas data's 52 % at 120 C (the law's effective temperature is capped smoothly there). The shape of
# the curve is kept: monotone, smooth, bounded contraction (tests/test_materials.py checks them).
#
# **Why one parameter is enough, and what it cannot change.** The heat problem is linear in T - T_env
# with a source proportional to J_o (ngslce/materials.py): the scene with s at J_o moves exactly as the
# Korpas scene at s J_o. So s is fixed by where the Korpas scenes reach 9.5 Hz, and every other
# result of the paper (thresholds in L, modes, gravity) is a prediction of the calibrated law, not a
# fit. Under any s the dynamics are those of the Korpas map, read on a rescaled intensity axis.
#
# **How.** `run()` runs the Fig. 5 scene (time tolerance 1e-3, 1 s) at the scales of each run set of
# `MODES` -- the fine level, on which s* is fitted; the default level, and the default level at
# tolerance 5e-4, for how s* moves with the resolution -- and measures in each run the three large
# shadowing cycles that follow the release from the initial bend (`measure`): 1 / their mean period,
# their mean amplitude, their mode shape (reported). A run *oscillates in the first mode*, the paper's
# observation, when it has those three cycles in a row, one motion, slower than the beam's first
# natural frequency in vacuum (water only lowers it). Among those runs, s* is where the frequency is
# 9.5 Hz, linear between two neighbouring scales that bracket it,
# rounded to three digits; if no pair brackets it (the family cannot reach 9.5 Hz in a sustained first
# mode), s* is the run closest to it, and the residual says by how much the family falls short.
# `ngslce.materials.PAPER_CALIBRATED_SCALE` (the law `kind = "paper-calibrated"`) is set to s* by hand
# (tests/test_materials.py checks that it is the value in doc/data/calibration.json); run again, the
# study runs the shipped law itself (its cap at 120 C included) to confirm it, and `write_json()` writes
# doc/data/calibration.json: the ladder, s*, the shipped law's frequency and its residual, the slope
# df/ds of the qualifying runs and the change of s that moves the frequency by 1 %. The shipped law's
# run over 2 s on the fine level is `studies/fig5_fine_long.py` (doc/data/calibration_long.json).
#
# **Result (fixed Stokes model, 2026-12-22; doc/calibration.md has the table).** The large cycles come
# in two kinds and neither passes through 9.5 Hz: slow ~7.9 Hz ones at s = 2.3-2.5 on the default level
# only (the fine level has none at 2.4), and fast 11.1-11.5 Hz ones from s = 2.7 (fine) / 2.8
# (default), converged in space; none at 2.6. The fine level's closest, s* = 2.7 (11.12 Hz, +17 %),
# is shipped.
#
# **Cost (measured, two or three runs sharing the 2-core machine, one core each).** "full": default
# level 1 s runs 4-8 min each (7 scales, plus 2 at tolerance 5e-4: 8-10 min), fine level 21-24 min
# each (4 scales and the shipped law's own run): ~3 h of one core in all, ~1.5 h on two cores.
# "ci": two 0.03 s runs on a coarse mesh (~1 min): exercises the script, no cycles yet.
# Run: `python studies/calibrate_paper_law.py [--ci] [--jobs 2] [-o DIR]`.

# %%
from __future__ import annotations

import argparse
import dataclasses
import json
import math
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import NamedTuple

from ngslce.cycles import Regime
from ngslce.resolution import RESOLUTION_LEVELS

SCENE = Path(__file__).resolve().parent / "scenes" / "fig5.toml"
DOC_DATA = Path(__file__).resolve().parents[1] / "doc" / "data"
DOC_FIGURE = Path(__file__).resolve().parents[1] / "doc" / "img" / "calibration.png"
TARGET_FREQUENCY = 9.5  # Hz: the paper's Fig. 5, L = 6 mm at 18,000 mW/cm^2, first mode
PAPER_INTENSITY = 1.8e5  # W/m^2 (18,000 mW/cm^2)
#: temperature scales run. On the fixed Stokes model (since 2026-12-22) the convergence study's Korpas
#: runs give the first shadowing cycles at 5.9-7.4 Hz at 3.5e5 W/m^2 (s = 1.94 at the paper's J_o; three
#: or four cycles, a transient) and 10.9 Hz at 5e5 (s = 2.78; five cycles), doc/data/convergence.json:
#: 9.5 Hz near s = 2.5 by interpolation. (Before the fix the same runs gave 8.3-8.4 Hz at s = 2.78 and
#: the ladder was 2.8-3.6.) Steps of 0.1: the large cycles come and go between neighbouring scales (at
#: 2.6 none, at 2.4 and 2.8 some), so the ladder is a map of where they are, not a curve to interpolate.
class Ladder(NamedTuple):
    """A set of runs: the [mesh] values, the scales, and the time tolerance (None: the scene's, 1e-3)."""

    mesh: dict
    scales: tuple[float, ...]
    tolerance: float | None = None
    #: False: a check of a few scales, not a ladder -- no s* of its own (a line between two scales far
    #: apart would cross the gaps a ladder shows)
    fitted: bool = True


LADDER = (2.2, 2.3, 2.4, 2.5, 2.6, 2.7, 2.8)
#: the level the law is fitted on, and its scales: the fine level, whose large cycles are within 0.12 %
#: of the extra-fine level's in frequency where the default level's are 2.5 % slow (at 50,000 mW/cm^2,
#: doc/accuracy_cost.md) -- a 2.5 % bias the fit would carry into s*. Its scales: first 2.4 and 2.6,
#: about the default ladder's 9.5 Hz; neither has large cycles on this level (the default level's slow
#: ~7.9 Hz ones at 2.3-2.5 do not survive the refinement), so 2.7 and 2.8 for the fast ones
FINE_LADDER = (2.4, 2.6, 2.7, 2.8)
#: the scales run again on the default level at half its time tolerance: the large swings at ~8 Hz
#: that a loose tolerance keeps in the strongly driven convergence runs vanish at 5e-4
#: (doc/convergence.md), so the large cycles the fit reads must survive it
TOLERANCE_CHECK = (2.4, 2.8)
#: mode -> run set -> Ladder; "fit": the set s* is fitted on (the others: how s* moves with the
#: resolution and the time tolerance)
MODES = {"full": {"levels": {"default": Ladder({}, LADDER),
                             "default, tolerance 5e-4": Ladder({}, TOLERANCE_CHECK, 5e-4, fitted=False),
                             "fine": Ladder(RESOLUTION_LEVELS["fine"], FINE_LADDER)},
                  "fit": "fine", "end_time": 1.0},
         "ci": {"levels": {"coarse": Ladder({"beam_elements_along": 8, "fluid_h_max": 6e-3, "fluid_h_beam": 0.5e-3},
                                            (2.8, 3.6))},
                "fit": "coarse", "end_time": 0.03}}
#: the cycles measured: this many large ones after the release from the initial bend, in a row -- the
#: paper's Fig. 5 shows the tip cycling steadily, and on the fixed Stokes model every scene of the family
#: keeps 4-5 large cycles before its motion changes (doc/convergence.md); the release itself (112 ms at
#: 50,000 mW/cm^2 against the 86-95 ms cycles after it) is a different swing. Two or three cycles in all
#: (e.g. 2 at s = 3.2 before the flutter, on the former model) are an overshoot and its rebound.
MEASURED_CYCLES = 3


#: the results file of the shipped law's own run (kind = "paper-calibrated")
CONFIRMATION = "paper-calibrated"


def run_name(scale: float | None) -> str:
    return CONFIRMATION if scale is None else f"scale{scale:.4g}"


def scene(scale: float, mode="full", level: str | None = None):
    """The Fig. 5 scene with the Korpas fit scaled by ``scale``, the paper's intensity, one thread, on
    ``level`` (default: the mode's fitting level)."""
    from ngslce.scene import load_scene

    m = MODES[mode]
    runs = m["levels"][level or m["fit"]]
    s = load_scene(SCENE)
    s = s.with_stretch_law(kind="korpas-fit", temperature_scale=scale)
    if runs.tolerance is not None:
        s = s.replace(time=dataclasses.replace(s.time, tolerance=runs.tolerance))
    return s.replace(name=run_name(scale), mesh=dataclasses.replace(s.mesh, **runs.mesh),
                     light=dataclasses.replace(s.light, peak_intensity=PAPER_INTENSITY),
                     analysis=dataclasses.replace(s.analysis, end_time=m["end_time"]),
                     solver=dataclasses.replace(s.solver, threads=1),
                     output=dataclasses.replace(s.output, png=False))


def _status(path: Path) -> str | None:
    from ngslce.sweep import results_status

    return results_status(path)


def results_path(output_dir, level: str, scale: float | None) -> Path:
    """Where a run's results file is: ``output_dir/level/scale<s>.h5`` (None: the shipped law's)."""
    return Path(output_dir) / level.replace(", ", "_").replace(" ", "") / f"{run_name(scale)}.h5"


def _run_one(args) -> str:
    """Run one scale into ``output_dir``; a killed run goes on from its checkpoint, a finished one is kept."""
    scale, level, mode, output_dir = args
    from ngslce.sweep import run_or_resume

    path = results_path(output_dir, level, scale)
    path.parent.mkdir(parents=True, exist_ok=True)
    chosen = shipped_scene(mode, level) if scale is None else scene(scale, mode, level)
    run_or_resume(chosen, path, anew_if_other=True)
    return str(path)  # a failed run is kept as "failed": measure() says so


# %%
def measure(path: Path) -> dict:
    """The run's large shadowing cycles after the release: frequency (Hz, 1 / their mean period),
    amplitude (mm, their mean), their mode and its share, and whether they are the paper's first-mode
    oscillation (``qualifies``: MEASURED_CYCLES of them in a row, slower than the dry first mode).

    Slower than the dry first mode, not "mode 1" by the shape fit: the fixed model's large cycles bend
    the beam most at the lit band by the clamp, a shape that the cantilever modes share about evenly
    between the first two (angle shares 0.49 / 0.48 at 50,000 mW/cm^2 on the default and fine levels,
    which the fit then calls mode 1 on one and mode 2 on the other), while water only lowers the
    natural frequencies: a motion below the dry first one can only be the beam's slow, thermally
    paced cycling, which is what the paper's Fig. 5 shows. The shape fit is reported beside it.

    The first regime of cycles (ngslce.verdict) is reported beside them, not measured: its 1 / median
    period depended on where the verdict split a drifting sequence (doc/accuracy_cost.md).
    """
    from ngslce.io import read_results
    from ngslce.summary import regime_mode, release_cycles

    res = read_results(path)
    ts = res["timeseries"]
    out = {"status": _status(path), "end_time_s": float(ts["time"][-1]), "dofs": int(res["model"]["attrs"]["dofs"]),
           "wall_s": float(res["model"]["attrs"].get("wall_time_s", sum(ts["wall_time"]))),
           "frequency_hz": None, "amplitude_mm": None, "cycles": 0, "shadowed": 0, "mode": None, "mode_share": None,
           "regime": "", "measured": "", "cycle_periods_ms": [], "qualifies": False, "regimes": []}
    judged, first, measured = release_cycles(res, MEASURED_CYCLES)
    out["regimes"] = [r.describe() for r in judged.regimes]
    if first is None:
        return out
    out.update(cycles=int(first.cycles), shadowed=int(first.shadowed), regime=first.describe())
    if measured is None:
        return out
    period = measured.period
    span = Regime("cycles", float(measured.start[0]), float(measured.end[-1]), len(measured),
                  float(1 / period.mean()), float(measured.amplitude.mean()), int(measured.shadowed.sum()))
    mode, share = regime_mode(res, span)
    out.update(frequency_hz=span.frequency, amplitude_mm=1e3 * span.amplitude, mode=mode, mode_share=share,
               measured=span.describe(), cycle_periods_ms=[round(1e3 * float(x), 2) for x in period],
               qualifies=bool(span.frequency < _dry_first_mode(res)))
    return out


def _dry_first_mode(res: dict) -> float:
    """The scene's first cantilever frequency in vacuum (Hz, Euler-Bernoulli; 18.6 Hz for Table 1).

    Water's added mass lowers every natural frequency, so a regime faster than this is not the first
    mode, whatever the shape fit says: the s = 3.6 run's 47 Hz cycles ride on the beam's bending
    towards the light, which the snapshots (4.3 a period) read as mode 1.
    """
    from ngslce.modal import euler_bernoulli_frequencies
    from ngslce.scene import loads_scene

    return float(euler_bernoulli_frequencies(loads_scene(res["scene"]), 1)[0])


def fit(points: list[tuple[float, float | None]], target: float = TARGET_FREQUENCY) -> dict | None:
    """s* from (scale, frequency in Hz) of a level's runs, None for a run that does not oscillate in
    the first mode.

    Linear between two neighbouring scales that both oscillate and bracket ``target`` (``reached``
    True): a run between them that does not oscillate says the family is not one curve there, so no
    line is drawn across it. If no such pair exists, the oscillating scale whose frequency is closest
    to it (``reached`` False: the family falls short; no extrapolation). The slope df/ds is that of
    the oscillating neighbours of s*; None without one. None when no run oscillates.
    """
    pts = sorted(points)
    good = [(s, f) for s, f in pts if f is not None]
    if not good:
        return None
    for (s0, f0), (s1, f1) in zip(pts, pts[1:]):
        if f0 is not None and f1 is not None and (f0 - target) * (f1 - target) <= 0 and f0 != f1:
            slope = (f1 - f0) / (s1 - s0)
            return {"scale": s0 + (target - f0) / slope, "slope_hz_per_unit_scale": slope,
                    "bracket": [s0, s1], "reached": True}
    best = min(good, key=lambda p: abs(p[1] - target))
    i = pts.index(best)
    near = [p for p in pts[max(i - 1, 0):i + 2] if p[1] is not None]
    slope = (near[-1][1] - near[0][1]) / (near[-1][0] - near[0][0]) if len(near) > 1 else None
    return {"scale": best[0], "slope_hz_per_unit_scale": slope, "bracket": None, "reached": False}


def calibrated_scale(fitted: dict) -> float:
    """s* rounded to three significant digits: the value shipped and confirmed by its own run."""
    return float(f"{fitted['scale']:.3g}")


def shipped_scene(mode="full", level: str | None = None):
    """The Fig. 5 scene with the shipped law, ``kind = "paper-calibrated"``, at the paper's intensity."""
    s = scene(1.0, mode, level)
    return s.with_stretch_law(kind="paper-calibrated", temperature_scale=1.0).replace(name=CONFIRMATION)


def run(mode="full", output_dir=".", jobs: int = 1) -> dict:
    """The ladders (the cheaper levels first), then, once ngslce ships s* as PAPER_CALIBRATED_SCALE,
    the confirmation run of the shipped law on the fitting level; returns :func:`results`."""
    from ngslce.materials import PAPER_CALIBRATED_SCALE

    m = MODES[mode]
    work = [(s, level, mode, str(output_dir)) for level, runs in m["levels"].items() for s in runs.scales]
    if jobs <= 1:
        for w in work:
            _run_one(w)
    else:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            list(pool.map(_run_one, work))
    fitted = fit(_points(_measured(output_dir, mode), m["fit"]))
    if fitted is not None:
        if calibrated_scale(fitted) == PAPER_CALIBRATED_SCALE:
            _run_one((None, m["fit"], mode, str(output_dir)))
        else:
            print(f"the ladder fits s* = {calibrated_scale(fitted):g}; ngslce.materials ships "
                  f"PAPER_CALIBRATED_SCALE = {PAPER_CALIBRATED_SCALE:g}: set it to s*, then run again to "
                  "confirm the shipped law")
    return results(output_dir, mode)


def _measured(output_dir, mode: str) -> list[dict]:
    """:func:`measure` of every run of the mode's run sets whose results file exists, with its set
    (``level``) and ``scale``: each file read once."""
    return [{"level": level, "scale": s, **measure(results_path(output_dir, level, s))}
            for level, runs in MODES[mode]["levels"].items() for s in runs.scales
            if results_path(output_dir, level, s).exists()]


def _points(records: list[dict], level: str) -> list[tuple[float, float | None]]:
    """(scale, frequency) of the set's completed runs; frequency None where a run does not oscillate
    in the first mode."""
    return [(x["scale"], x["frequency_hz"] if x["qualifies"] else None) for x in records
            if x["level"] == level and x["status"] == "completed"]


def results(output_dir=".", mode="full") -> dict:
    """Everything calibration.json holds, from the results files alone: every level's ladder and fit,
    s* from the fitting level's, and the shipped law's own run."""
    m = MODES[mode]
    runs = _measured(output_dir, mode)
    out = {"target_frequency_hz": TARGET_FREQUENCY, "paper_intensity_w_m2": PAPER_INTENSITY,
           "law": "korpas-fit", "fitted_on": m["fit"], "measured_cycles": MEASURED_CYCLES, "ladder": runs,
           "fits": {}, "fitted_scale": None, "scale": None, "confirmation": None}
    for level, ladder in m["levels"].items():
        if ladder.fitted:
            fitted = fit(_points(runs, level))
            out["fits"][level] = fitted and dict(fitted, rounded=calibrated_scale(fitted))
    fitted = out["fits"][m["fit"]]
    if fitted is None:
        return out
    s_star = calibrated_scale(fitted)
    slope = fitted["slope_hz_per_unit_scale"]  # None with one qualifying run: no slope is invented
    out.update(fitted_scale=fitted["scale"], scale=s_star, bracket=fitted["bracket"], reached=fitted["reached"],
               slope_hz_per_unit_scale=slope,
               scale_change_per_percent_frequency=None if not slope else 0.01 * TARGET_FREQUENCY / slope,
               korpas_equivalent_intensity_w_m2=s_star * PAPER_INTENSITY)
    path = results_path(output_dir, m["fit"], None)
    if path.exists():
        from ngslce.materials import PAPER_CALIBRATED_SCALE

        measured = measure(path)
        out["confirmation"] = {"law": "paper-calibrated", "level": m["fit"], "scale": PAPER_CALIBRATED_SCALE,
                               **measured}
        if measured["frequency_hz"] is not None:
            out["residual_hz"] = measured["frequency_hz"] - TARGET_FREQUENCY
    return out


def write_json(output_dir=".", mode="full", path=None) -> Path:
    """doc/data/calibration.json and, beside it, calibration_table.md (doc/calibration.md includes it)."""
    path = Path(path) if path is not None else DOC_DATA / "calibration.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    r = results(output_dir, mode)
    path.write_text(json.dumps(r, indent=1, default=_plain) + "\n")
    path.with_name(path.stem + "_table.md").write_text(markdown_table(r))
    return path


def markdown_table(r: dict) -> str:
    """The runs (ladder and the shipped law's own) as a markdown table, then the fit."""
    def cell(x, fmt):
        return "" if x is None else format(x, fmt)

    lines = ["| level | law | s | Korpas-equivalent J_o (W/m^2) | status | cycles measured | periods (ms) "
             "| frequency (Hz) | amplitude (mm) | mode (share) | first-mode oscillation | dofs | wall (s) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    rows = [("korpas-fit, scaled", x) for x in r["ladder"]]
    if r.get("confirmation"):
        rows.append(("paper-calibrated (shipped)", r["confirmation"]))
    for law, x in rows:
        lines.append(f"| {x['level']} | {law} | {x['scale']:g} | {x['scale'] * r['paper_intensity_w_m2']:.3g} "
                     f"| {x['status']} "
                     f"| {x['measured']} | {', '.join(f'{v:g}' for v in x['cycle_periods_ms'])} "
                     f"| {cell(x['frequency_hz'], '.3f')} | {cell(x['amplitude_mm'], '.3f')} "
                     f"| {_mode(x)} | {'yes' if x['qualifies'] else 'no'} | {x['dofs']} "
                     f"| {x['wall_s']:.0f} |")
    lines += ["", "Regimes of each run (from t = 0):", ""]
    lines += [f"- {x['level']}, s = {x['scale']:g}: " + "; ".join(x["regimes"]) for x in r["ladder"]]
    if r.get("scale") is not None:
        slope = r["slope_hz_per_unit_scale"]
        how = (f"between s = {r['bracket'][0]:g} and {r['bracket'][1]:g}" if r["reached"] else
               f"no pair of first-mode runs brackets {r['target_frequency_hz']:g} Hz: the closest run")
        lines += ["", f"- s* = {r['fitted_scale']:.4f} ({how}), shipped as {r['scale']:g}"
                  + ("" if not slope else f"; slope df/ds = {slope:.3f} Hz"
                     + f"; 1 % of the frequency is a change of {r['scale_change_per_percent_frequency']:.4f} in s")
                  + f", on the {r['fitted_on']} level."]
        lines += [f"- the {level} level's ladder alone would fit s* = {f['scale']:.4f}"
                  + ("" if f["reached"] else " (not bracketed: its closest run)") + "."
                  for level, f in r["fits"].items() if level != r["fitted_on"] and f is not None]
        if r.get("residual_hz") is not None:
            lines.append(f"- the shipped law's own run: {r['confirmation']['frequency_hz']:.3f} Hz, residual "
                         f"{r['residual_hz']:+.3f} Hz ({100 * r['residual_hz'] / r['target_frequency_hz']:+.2f} %) "
                         f"against the paper's {r['target_frequency_hz']:g} Hz.")
    return "\n".join(lines) + "\n"


def _mode(x: dict) -> str:
    return "" if x["mode"] is None else f"{x['mode']} ({x['mode_share']:.2f})"


def _plain(value):
    return None if isinstance(value, float) and not math.isfinite(value) else str(value)


def plot(output_dir=".", mode="full", path=None) -> Path:
    """Frequency of the measured cycles against s per run set (markers only: the ladder has gaps, runs
    without large cycles, drawn as crosses on the lower edge), the target and the shipped law's run."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    r = results(output_dir, mode)
    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    markers = iter("osD^v")
    floor = min([x["frequency_hz"] for x in r["ladder"] if x["frequency_hz"] is not None] + [TARGET_FREQUENCY]) - 0.5
    for level in MODES[mode]["levels"]:
        runs = [x for x in r["ladder"] if x["level"] == level]
        mark = next(markers)
        pts = [(x["scale"], x["frequency_hz"]) for x in runs if x["qualifies"]]
        line = ax.plot(*zip(*pts), mark, ls="none", label=f"{level} level")[0] if pts else None
        none = [x["scale"] for x in runs if not x["qualifies"]]
        if none:
            ax.plot(none, [floor] * len(none), "x", color=line.get_color() if line else None,
                    label=f"{level}: no large cycles")
    ax.axhline(TARGET_FREQUENCY, color="k", lw=0.8, ls="--", label="paper: 9.5 Hz")
    conf = r.get("confirmation")
    if conf and conf["frequency_hz"] is not None:
        ax.plot([conf["scale"]], [conf["frequency_hz"]], "r*", ms=12, label=f"shipped law, s* = {conf['scale']:g}")
    ax.set_xlabel("temperature scale s of the Korpas fit")
    ax.set_ylabel("frequency of large cycles 2-4 (Hz)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    out = Path(path) if path is not None else Path(output_dir) / "calibration.png"
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


# %%
if __name__ == "__main__":
    parser = argparse.ArgumentParser(description="fit the law's temperature scale to the paper's Fig. 5")
    parser.add_argument("--ci", action="store_true")
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("-o", "--output-dir", default="calibration_runs")
    args = parser.parse_args()
    mode = "ci" if args.ci else "full"
    print(json.dumps(run(mode, args.output_dir, args.jobs), indent=1, default=_plain))
    if mode == "full":
        print(write_json(args.output_dir, mode))
    print(plot(args.output_dir, mode, path=DOC_FIGURE if mode == "full" else None))
