# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Fig. 5 on the fine level for 2 s: does the long-time motion survive refinement?
#
# **What it shows.** The paper's Fig. 5 scene (`studies/scenes/fig5.toml`: L = 6 mm, 18,000 mW/cm^2,
# the shipped `paper-calibrated` law) run for 2 s on the fine level, its verdict and every regime of
# its record. The calibration (`studies/calibrate_paper_law.py`) reads the large cycles after the
# release in 1 s runs; the regime map's Fig. 5 cell (default level) reaches slow first-mode swings
# only after ~1 s, so whether the fine level reaches them too is what this run asks.
#
# **How.** `run()` runs the scene on the fine level (one thread; the level named in the scene) into
# `OUTPUT_DIR/fig5_fine_long.h5`, going on from its checkpoint when killed, keeping a finished file.
# `summary()` reads only the results file: the verdict (`ngslce.summary.summarize`), its regimes and
# the large cycles after the release (`ngslce.cycles.large_cycles_after`, as the calibration measures
# them); `write_json()` writes doc/data/calibration_long.json and calibration_long_table.md
# (doc/calibration.md includes the table). "ci": 0.03 s on a coarse mesh, which exercises the script.
#
# **Result (2026-12-23).** The fine level does not reach the default level's slow 8.1 Hz swings:
# after the release and three large cycles at 11.1 Hz it stays in the small fast motion at the
# shadow's edge for the whole 2 s (29.7 Hz, then 40-45 and 79-92 Hz spells, 0.2-0.46 mm, mode 2);
# verdict intermittent since the word exists (86 and 44 Hz bands; its one-cycle last spell alone is undecided).
# doc/calibration.md. **8 mm (2026-12-24, `--length
# 0.008 --end-time 2.6`):** ten large shadowed swings (5.2-6 Hz, 3.2-2.1 mm) where the default level
# makes nine, the same cycle by cycle within 2.1 % in amplitude but for one, then the same 15-55 Hz
# motion one swing later (doc/results_paper.md). 27.9k dofs, 2767 s on one thread.
#
# **Cost (measured).** Fine level (26.3k dofs), one thread: 3631 s for the 2 s beside two other
# single-threaded runs on the 2 cores; ci ~30 s. Run: `python studies/fig5_fine_long.py [--ci] [--length M]
# [--end-time S] [-o DIR]`; `--length 0.008` runs the same scene with an 8 mm beam (the regime map's 8 mm cell at the
# paper's intensity) into doc/data/fine_long_L8mm.json.

# %%
from __future__ import annotations

import argparse
import dataclasses
import json
import math
from pathlib import Path

from ngslce.resolution import RESOLUTION_LEVELS

SCENE = Path(__file__).resolve().parent / "scenes" / "fig5.toml"
DOC_DATA = Path(__file__).resolve().parents[1] / "doc" / "data"
NAME = "fig5_fine_long"
MEASURED_CYCLES = 3  # large cycles after the release, as studies/calibrate_paper_law.py measures them
MODES = {"full": {"level": "fine", "mesh": RESOLUTION_LEVELS["fine"], "end_time": 2.0},
         "ci": {"level": None, "mesh": {"beam_elements_along": 8, "fluid_h_max": 6e-3, "fluid_h_beam": 0.5e-3},
                "end_time": 0.03}}


def name(length=None) -> str:
    """The run's name: NAME for the scene's own 6 mm, else NAME_L<mm>mm."""
    return NAME if length is None else f"{NAME}_L{1e3 * length:g}mm"


def scene(mode="full", length=None, end_time=None):
    """The Fig. 5 scene (its shipped law) on the mode's mesh, one thread, to the mode's end time (or
    ``end_time``, s); ``length`` (m) another beam length (the regime map's, e.g. 0.008), all else the
    same. A finished run asked for a later end time goes on from its checkpoint."""
    from ngslce.scene import load_scene

    m = {**MODES[mode], **({} if end_time is None else {"end_time": float(end_time)})}
    s = load_scene(SCENE)
    if length is not None:
        s = s.replace(geometry=dataclasses.replace(s.geometry, beam_length=length))
    return s.replace(name=name(length), mesh=dataclasses.replace(s.mesh, **m["mesh"], level=m["level"]),
                     analysis=dataclasses.replace(s.analysis, end_time=m["end_time"]),
                     solver=dataclasses.replace(s.solver, threads=1),
                     output=dataclasses.replace(s.output, png=False))


def results_path(output_dir=".", length=None) -> Path:
    return Path(output_dir) / f"{name(length)}.h5"


def run(mode="full", output_dir=".", length=None, end_time=None) -> Path:
    """Run (or resume, or keep) the long run; returns its results file."""
    from ngslce.sweep import run_or_resume

    path = results_path(output_dir, length)
    path.parent.mkdir(parents=True, exist_ok=True)
    run_or_resume(scene(mode, length, end_time), path, anew_if_other=True)
    return path


# %%
def summary(path) -> dict:
    """The run's law (from the file's own scene), verdict, regimes and large cycles after the release."""
    from ngslce.io import read_results
    from ngslce.scene import loads_scene
    from ngslce.summary import release_cycles, summarize

    res = read_results(path)
    law = loads_scene(res["scene"]).solid.stretch_law
    summarized = summarize(path)
    row = summarized.as_row()
    keep = ("verdict", "reason", "frequency_hz", "secondary_frequency_hz", "amplitude_mm", "mode", "mode_share",
            "cycles", "envelope",
            "a_inf_mm", "a_inf_sigma_mm", "needed_time_s", "end_time_s")
    out = {"law": law.kind, "scale": law.temperature_scale, "dofs": int(res["model"]["attrs"]["dofs"]),
           "wall_s": float(res["model"]["attrs"].get("wall_time_s", sum(res["timeseries"]["wall_time"]))),
           **{k: row[k] for k in keep}, "regime_split": [x for x in row["regime_split"].split("; ") if x],
           "large_cycles": ""}
    if not math.isfinite(out["mode"]):  # no mode fitted (too few snapshots in the regime)
        out.update(mode=None, mode_share=None)
    # the longest cycling regime cycle by cycle (s, mm), to hold against another level's record
    judged = summarized.verdict
    longest = judged.longest_cycling_regime() if judged else None
    if longest is not None:
        part = longest.cycles_in(judged.record_cycles)
        out["longest_regime_cycles"] = [{"middle_s": float(m), "period_s": float(p), "amplitude_mm": 1e3 * float(a)}
                                        for m, p, a in zip(part.middle, part.period, part.amplitude)]
    large = release_cycles(res, MEASURED_CYCLES)[2]  # as the calibration measures them
    if large is not None:
        out["large_cycles"] = (f"{len(large)} cycles {large.start[0]:.3f}-{large.end[-1]:.3f} s "
                               f"({1 / large.period.mean():.3g} Hz, {1e3 * large.amplitude.mean():.3g} mm)")
    return out


def _motion(r: dict) -> str:
    """What frequency and amplitude are of: the last regime, or an intermittent record's two bands."""
    if r["verdict"] == "intermittent":
        return (f"motions {r['frequency_hz']:.3f} Hz (latest spell {r['amplitude_mm']:.3f} mm) and "
                f"{r['secondary_frequency_hz']:.3f} Hz")
    return f"last regime {r['cycles']} cycles at {r['frequency_hz']:.3f} Hz, {r['amplitude_mm']:.3f} mm"


def table(r: dict, level: str) -> str:
    """The run's verdict and regimes as Markdown."""
    mode = "-" if r["mode"] is None else f"{r['mode']} ({r['mode_share']:.2f})"
    lines = [f"The {r['law']} law (s = {r['scale']:g}) over {r['end_time_s']:.3g} s on the {level} level "
             f"({r['dofs']} dofs, {r['wall_s']:.0f} s): verdict **{r['verdict']}** -- {r['reason']}; "
             f"{_motion(r)}, mode {mode}. Large cycles after the release: {r['large_cycles'] or 'none'}. "
             "Regimes:", ""]
    return "\n".join(lines + [f"- {x}" for x in r["regime_split"]]) + "\n"


def write_json(output_dir=".", mode="full", path=None, length=None) -> Path:
    """doc/data/calibration_long.json (another length: fine_long_L<mm>mm.json) and, beside it, its
    _table.md."""
    r = summary(results_path(output_dir, length))
    level = MODES[mode]["level"] or "coarse"
    default = "calibration_long.json" if length is None else f"fine_long_L{1e3 * length:g}mm.json"
    path = Path(path) if path is not None else DOC_DATA / default
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"source": "studies/fig5_fine_long.py", "level": level, **r}, indent=1,
                               default=lambda v: None if isinstance(v, float) and not math.isfinite(v) else str(v))
                    + "\n")
    path.with_name(path.stem + "_table.md").write_text(table(r, level))
    return path


# %%
if __name__ == "__main__":
    parser = argparse.ArgumentParser(description="the Fig. 5 scene on the fine level for 2 s")
    parser.add_argument("--ci", action="store_true")
    parser.add_argument("--length", type=float, help="another beam length (m), e.g. 0.008")
    parser.add_argument("--end-time", type=float, help="simulated time (s; default the mode's)")
    parser.add_argument("-o", "--output-dir", default="fig5_fine_long_runs")
    args = parser.parse_args()
    mode = "ci" if args.ci else "full"
    if args.length is not None and not 0 < args.length < 0.02:
        parser.error(f"--length: {args.length!r} m must lie in (0, 0.02) (the tank is 25 mm)")
    if args.end_time is not None and not 0 < args.end_time <= 20:
        parser.error(f"--end-time: {args.end_time!r} s must lie in (0, 20]")
    run(mode, args.output_dir, args.length, args.end_time)
    print(write_json(args.output_dir, mode, path=None if mode == "full" else Path(args.output_dir) / "long.json",
                     length=args.length))
