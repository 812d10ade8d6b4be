# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Fig. 9: the threshold intensity of self-oscillation against beam length, with and without gravity
#
# **What it shows.** The paper's Fig. 9: for beams of L = 6, 8, 10 and 15 mm on the Fig. 5 scene
# (`studies/scenes/fig5.toml`), the peak intensity J_o above which the beam self-oscillates instead of
# coming to rest, without gravity and with it (the `[gravity]` table: weight and buoyancy in the water,
# along -y). The paper finds gravity lowers the threshold, the more so the longer the beam. Per (L,
# gravity): the threshold (the middle of the final bracket), the bracket, the search's status
# (converged, no bracket, undecided) and every run's verdict, drawn as a plot and, in full mode, written
# to `doc/data/fig9_thresholds.csv` (and its short form, law, length_m, gravity, threshold_w_m2,
# bracket_low, bracket_high, to `doc/data/thresholds.csv`) from the search's results.
#
# **The law and the intensity axis.** As in Figs. 6 and 8 (`studies/fig6_fig8_regime_map.py`): by
# default the law calibrated to the paper's Fig. 5 (`--law paper-calibrated`, the scene's;
# doc/calibration.md), bracket 5e4-2.5e5 W/m^2; `--law korpas-fit` the measured law, which sets in at
# ~2-2.3x the paper's intensity, bracket 1.5e5-7e5 W/m^2 (the same brackets: the calibrated law at J_o
# moves as the Korpas fit, capped at 120 C, at 2.7 J_o). `LAW_SCALE` s (`--law-scale`) sets
# `solid.stretch_law.temperature_scale`; a scene with s at J_o moves exactly as the same law at s = 1 and
# s J_o (linear heat problem, T_0 = T_env = T_ref; tests/test_materials.py), so a threshold found with s
# is the unscaled law's divided by s: the default bracket is divided by s and the CSV gives both. The
# axes name the law used.
#
# **How.** `run(mode)` writes `fig9_sweep.toml` into the output folder (base: the Fig. 5 scene; `[grid]`:
# lengths x `gravity.enabled` false/true; `[set]`: the mode's mesh and end time, the law scale;
# `[threshold]`: `light.peak_intensity` between the bracket's ends) and runs
# `ngslce.threshold.run_threshold` on a dask LocalCluster (the rows in parallel, one single-threaded
# worker per core; "ci": one worker). Each evaluation is a results file named by its values, so a search
# run again reuses every finished run. `table()` reads the search's `thresholds.csv` and the verdict of
# every results file; `plot()` draws from that table.
#
# | mode | lengths | bracket (s = 1) | rel. width | mesh | end time |
# |---|---|---|---|---|---|
# | full | 6, 8, 10, 15 mm | 5e4-2.5e5 / Korpas 1.5e5-7e5 W/m^2 | 3 % | default level | 2 s, until decided (at most 4 s; `--max-end-time`) |
# | quick | 6, 8, 10, 15 mm | 5e4-2.5e5 / Korpas 1.5e5-7e5 W/m^2 | 10 % | 12 along, fluid 4 mm | 2 s |
# | ci | 6, 8 mm | 7e3-3.5e4 / Korpas 2e4-1e5 W/m^2 | 10 % | 8 along, order 2, fluid 6 mm | 0.02 s |
#
# In "ci" the runs are too short to cycle: the low end is static, the high end undecided, and the
# search stops there ("undecided"): the mode exercises the script, not the physics.
#
# **Result (full mode, 6 and 8 mm, 2026-12-23; `--lengths 0.006 --bracket 8e4 1e5` and `--lengths
# 0.008 --bracket 8e4 1.2e5`, doc/data/fig9_thresholds.csv).** Onsets 87,500-90,000 W/m^2 at 6 mm and
# 97,500-100,000 at 8 mm (8,750-9,000 and 9,750-10,000 mW/cm^2), each the same with and without
# gravity: gravity moves them by less than the 2.5-2.8 % brackets. Just above each onset a small edge
# oscillation (6 mm: 24.8 Hz, mode 2, growing; 8 mm: 38.4 Hz, mode 3, 0.06-0.07 mm); just below it a
# sway that dies out, more slowly with gravity (6 mm at 87,500: peak-to-peak 0.043 against 0.015 mm at
# 1.5-1.75 s). **10 mm (2026-12-24; `--lengths 0.01 --bracket 9e4 1.2e5 --max-end-time 8`):**
# 105,000-106,875 W/m^2 without gravity, 93,750-95,625 with it: gravity lowers the onset by 11 %.
# Above it, without gravity, a small 23 Hz edge oscillation after one or two large swings and a
# rest; with gravity, sustained large swings at 1.1-2.2 Hz. With the 4 s cap the search stopped
# undecided at both rows: the swings hold only 5 cycles in 4 s. **15 mm (2026-12-24, evening; off-centre as in
# the map; one search per row, each with its own bracket: `--lengths 0.015 --gravity off --bracket 6e4
# 1.4e5` and `--gravity on --bracket 4e4 8e4`, `--max-end-time 30`, `--rel-tol` 0.25, then narrowed to
# 0.02 going on from those runs):** 111,250-112,500 W/m^2 without gravity, 67,500-68,750 with it:
# gravity lowers the onset by 38-40 %, against 1-3 % at 6 and 8 mm and 9-12 % at 10 mm. (With gravity this
# beam carries 84 % of its self-weight buckling load; doc/results_paper.md.) Just above the onset the
# beam swings through its shadow at 0.41 Hz (with gravity, 3.1 mm) or 0.42 / 1.8 Hz (without, complex,
# 5.1 mm); just below it, 3-4 shadowed swings end in rest after 9-11 s. The low ends rest only after
# 18-26 s: the beam rings down about its bent shape with 4-5 s periods, each swing under half the last,
# which the verdict reads as one approach and calls static once the record's second half is still. A
# first search from 80,000 W/m^2, to 8 s, had stopped undecided at both rows. A length that
# stands off-centre puts lengths and clamp positions in the sweep's [zip], which renames every row's
# runs: search it on its own (`--lengths 0.015`), so that the other lengths' searches keep theirs.
# **6 and 8 mm to 1 % (2026-12-24; `--bracket 8.75e4 9e4 --rel-tol 0.01`, `--bracket 9.75e4 1e5
# --rel-tol 0.01 --max-end-time 8`, going on from the 3 % runs):** 89,375-90,000 and 99,375-100,000
# W/m^2 without gravity, 87,500-88,125 and 98,125-98,750 with it: gravity lowers the onset by 1.4-2.8
# and 0.6-1.9 %, against 8.9-12.3 % at 10 mm. 4 runs per length, ~7 min each on 2 workers.
#
# **Cost (measured, loaded 2-core machine, one thread per run).** Full searches: 6 mm, 10 runs (the
# ends, 3 midpoints per row) in 11.6 min on 2 workers beside a third heavy run; 8 mm, 12 runs in 22 min;
# 10 mm, 12 runs in about 50 min (two searches: to 4 s, then on to 8 s), beside a single-threaded fine run;
# 15 mm, 15 runs to at most 30 s in 97 min (one search process per row, one worker each; 111 min of step time).
# ci: 8 runs of 2-6 s, ~40 s with the
# cluster's start. Full (estimate): the 2 ends and ~5 midpoints per row, 8 rows: ~56 runs; static runs
# reach dt_max and are cheap (minutes), cycling 6 mm runs take 5-25 min per 2 s on the default mesh, and a
# 15 mm beam that swings widely remeshes every ~40 ms (20-60 s each before the compiled-code cache kept
# remeshed forms, less now: 13 min for 0.44 s on the quick mesh, `studies/fig6_fig8_regime_map.py`), so
# ~15-30 h on 2 cores; quick (10 %: ~4 midpoints): ~48 runs,
# ~5-10 h. Long beams at high intensity may reach the tank's wall: a failed run, which the search takes
# as undecided (the row ends there with its bracket) and the table's evaluations list as "failed".
# Run: `python studies/fig9_gravity_threshold.py [--ci | --full] [--law KIND] [--law-scale S] [--bracket LOW HIGH]
# [--lengths M ...] [--gravity {both,off,on}] [--rel-tol R] [--max-end-time S] [--workers N] [-o DIR]`.

# %%
from __future__ import annotations

import argparse
import csv
import math
import sys
from pathlib import Path

import numpy as np

from ngslce.regime_map import merged_rows, merged_thresholds

SCENE = Path(__file__).resolve().parent / "scenes" / "fig5.toml"
DOC_DATA = Path(__file__).resolve().parents[1] / "doc" / "data"
DOC_IMG = Path(__file__).resolve().parents[1] / "doc" / "img"
SWEEP_NAME = "fig9_sweep.toml"
LENGTHS = (6e-3, 8e-3, 10e-3, 15e-3)  # m: the paper's Fig. 9
LAW = "paper-calibrated"  # solid.stretch_law.kind: the scene's, fitted to the paper's Fig. 5
LAW_SCALE = 1.0  # solid.stretch_law.temperature_scale s (1: the law as it is)
# W/m^2, for s = 1: the 6 mm beam rests at 1.8e5 and cycles at 5e5 (doc/results_paper.md); gravity
# lowers the threshold, so the low end sits below the paper's whole range, the high end well above 5e5
KORPAS_BRACKET = (1.5e5, 7.0e5)
#: per law (for s = 1): the calibrated law at J_o moves as the (capped) Korpas fit at 2.7 J_o
BRACKETS = {"paper-calibrated": (5.0e4, 2.5e5), "korpas-fit": KORPAS_BRACKET}
#: the same for the ci mode's 0.02 s runs: static at the low end, moving without a cycle at the high one
CI_BRACKETS = {"paper-calibrated": (7e3, 3.5e4), "korpas-fit": (2e4, 1e5)}
# The regime map's level and length of run (studies/fig6_fig8_regime_map.py says why): the default level
# ({}), 2 s; undecided runs go on to at most FULL_MAX_END_TIME, since an undecided verdict ends a search
FULL_MESH: dict = {}
FULL_END_TIME = 2.0  # s
FULL_MAX_END_TIME = 4.0  # s
SNAPSHOT_INTERVAL = 5e-3  # s: the verdict needs the tip only; snapshots for a look at the shape
MODES = {
    "full": {"lengths": LENGTHS, "rel_tol": 0.03, "mesh": FULL_MESH,
             "end_time": FULL_END_TIME, "until_decided": True, "max_end_time": FULL_MAX_END_TIME},
    "quick": {"lengths": LENGTHS, "rel_tol": 0.1,
              "mesh": {"beam_elements_along": 12, "fluid_h_max": 4e-3}, "end_time": 2.0},
    # static at the low end and moving without a cycle at the high one within 0.02 s (CI_BRACKETS); ~5 s per run
    "ci": {"lengths": (6e-3, 8e-3), "rel_tol": 0.1, "end_time": 0.02, "workers": 1,
           "mesh": {"beam_elements_along": 8, "fluid_h_max": 6e-3, "fluid_h_beam": 0.5e-3, "solid_order": 2},
           "extra": {"solver.compile": "plain", "time.tolerance": 1e-2}},
}
#: --gravity: the rows of a search (one alone: a bracket of its own, in an output folder of its own)
GRAVITY_ROWS = {"both": (False, True), "off": (False,), "on": (True,)}
LAW_NAMES = {"korpas-fit": "Korpas fit", "paper-calibrated": "paper-calibrated", "table": "table law",
             "linear": "linear law"}
MARKERS = {"static": ("o", "none"), "oscillating": ("o", None), "complex": ("D", None), "intermittent": ("s", None),
           "undecided": ("x", None)}


# %%
def sweep_settings(mode: str = "quick", law_scale: float = LAW_SCALE, bracket=None, lengths=None,
                   law: str = LAW, max_end_time: float | None = None, rel_tol: float | None = None,
                   gravity: tuple = (False, True)) -> dict:
    """The threshold search of a mode as a sweep dict (base, [grid], [set], [threshold]).

    Parameters
    ----------
    mode : {"full", "quick", "ci"}
    law_scale : float
        Temperature scale s of the stretch law (1).
    bracket : (float, float), optional
        Peak intensities (W/m^2) that must give a static and an oscillating run; default the mode's, for
        s = 1, divided by ``law_scale``.
    lengths : sequence of float, optional
        Beam lengths (m); default the mode's.
    max_end_time : float, optional
        Full mode: the longest run (s) an undecided verdict goes on to (default FULL_MAX_END_TIME). The
        verdict needs MIN_CYCLES cycles after the release: a 10 mm beam's 1.3-1.6 Hz swings hold only 5
        in 4 s. A search run again with a longer one continues its undecided runs from their ends.
    rel_tol : float, optional
        The bracket's final width relative to its upper end (default the mode's); a search run again
        with a smaller one goes on from the bracket its finished runs give.
    gravity : tuple of bool
        The rows' ``gravity.enabled`` (both by default); one of them alone lets each have its own
        bracket (two searches, each in its own output folder).
    """
    m = MODES[mode]
    fixed = {f"mesh.{k}": v for k, v in m["mesh"].items()}
    fixed.update({"analysis.end_time": m["end_time"], "solid.stretch_law.kind": law,
                  "solid.stretch_law.temperature_scale": float(law_scale),
                  "output.snapshot_interval": SNAPSHOT_INTERVAL, "output.png": False,
                  "output.fields_every": 0, **m.get("extra", {})})
    if m.get("until_decided"):
        longest = m["max_end_time"] if max_end_time is None else float(max_end_time)
        fixed.update({"analysis.until_decided": True, "analysis.max_end_time": longest})
    elif max_end_time is not None:
        from ngslce.sweepspec import SweepError

        raise SweepError(f"--max-end-time: used only in full mode (its runs go on until decided), not {mode!r}")
    if law not in BRACKETS:
        from ngslce.sweepspec import SweepError

        raise SweepError(f"--law: must be one of {', '.join(BRACKETS)}, got {law!r}")
    low, high = bracket if bracket else (j / law_scale for j in (CI_BRACKETS if mode == "ci" else BRACKETS)[law])
    from ngslce.regime_map import clamped_by_length

    # a beam too long for the middle of the tank stands off-centre, as in the map (ngslce.regime_map.clamp_x)
    return clamped_by_length({"base": str(SCENE), "name": f"fig9_{mode}",
                              "description": f"paper Fig. 9 ({mode}): threshold intensity per length, gravity "
                                             f"{'/'.join('on' if g else 'off' for g in gravity)}, law {law}, "
                                             f"s = {law_scale:g}",
                              "grid": {"geometry.beam_length": [float(v) for v in (lengths or m["lengths"])],
                                       "gravity.enabled": [bool(g) for g in gravity]},
                              "set": fixed,
                              "threshold": {"field": "light.peak_intensity", "low": float(low), "high": float(high),
                                            "rel_tol": m["rel_tol"] if rel_tol is None else float(rel_tol)}},
                             SCENE)


def write_sweep(mode: str = "quick", output_dir=".", **options) -> Path:
    """Write the mode's sweep file into ``output_dir``; returns its path (options: see sweep_settings)."""
    from ngslce.tomlwrite import toml_value

    spec = sweep_settings(mode, **options)
    lines = [f"{k} = {toml_value(v)}" for k, v in spec.items() if not isinstance(v, dict)]
    for table, fields in spec.items():
        if isinstance(fields, dict):  # dotted scene fields are quoted keys in a sweep file
            lines += ["", f"[{table}]"] + [f'"{k}" = {toml_value(v)}' for k, v in fields.items()]
    out = Path(output_dir)
    out.mkdir(parents=True, exist_ok=True)
    path = out / SWEEP_NAME
    path.write_text("\n".join(lines) + "\n")
    return path


def run(mode: str = "quick", output_dir=".", workers: int | None = None, scheduler: str | None = None,
        **options) -> Path:
    """Write the sweep file and search every row's threshold (reusing finished runs); returns the
    search's ``thresholds.csv``. ``workers``: LocalCluster processes (default one per core; "ci": 1)."""
    from ngslce.threshold import run_threshold

    path = write_sweep(mode, output_dir, **options)
    if workers is None and scheduler is None:
        workers = MODES[mode].get("workers")
    return run_threshold(path, output_dir, scheduler=scheduler, workers=workers, progress=True)


# %%
def evaluations(output_dir, length: float, gravity: bool) -> list[tuple[float, str]]:
    """(J_o in W/m^2, verdict) of every search run of the beam ``length`` (m) with or without gravity,
    from the results files (by their scenes, not their names: a search with other rows leaves others)."""
    import json

    import h5py

    found = []
    for path in sorted(Path(output_dir).glob("t*_*.h5")):
        with h5py.File(path, "r") as f:
            scene = json.loads(f["scene_resolved"][()])
            word = str(f["verdict"].attrs.get("verdict", "")) if "verdict" in f else ""
            status = str(f.attrs.get("status", ""))
        if scene["geometry"]["beam_length"] == length and (scene.get("gravity") is not None) == gravity:
            found.append((float(scene["light"]["peak_intensity"]), word if status == "completed" and word else status))
    return sorted(found)


def table(sweep_path, output_dir=None) -> list[dict]:
    """One row per (length, gravity): the search's result (``thresholds.csv``), the law, the plain-law
    equivalents (s times the intensities) and the runs' verdicts (from the results files)."""
    from ngslce.sweepspec import SweepError, load_sweep

    out = Path(output_dir) if output_dir is not None else Path(sweep_path).parent
    _, cases = load_sweep(sweep_path)  # the rows of the search
    with open(out / "thresholds.csv", newline="") as f:
        found = {(float(r["geometry.beam_length"]), r["gravity.enabled"] == "True"): r for r in csv.DictReader(f)}
    rows = []
    for case in cases:
        key = (case.values["geometry.beam_length"], bool(case.values["gravity.enabled"]))
        if key not in found:
            raise SweepError(f"{out / 'thresholds.csv'}: no row for L = {key[0]:g} m, gravity {key[1]} "
                             "(a search with other settings: run this one)")
        res, law = found[key], case.scene.solid.stretch_law
        s = law.temperature_scale
        number = {k: float(res[k]) if res[k] else math.nan for k in ("threshold", "bracket_low", "bracket_high")}
        rows.append({"beam_length_m": key[0], "gravity": key[1],
                     "law": LAW_NAMES.get(law.kind, law.kind), "temperature_scale": s,
                     "threshold_w_m2": number["threshold"], "bracket_low_w_m2": number["bracket_low"],
                     "bracket_high_w_m2": number["bracket_high"],
                     "plain_law_threshold_w_m2": s * number["threshold"],
                     "plain_law_bracket_low_w_m2": s * number["bracket_low"],
                     "plain_law_bracket_high_w_m2": s * number["bracket_high"],
                     "status": res["status"], "runs": int(res["runs"]), "reason": res["reason"],
                     "evaluations": "; ".join(f"{j:.6g}: {w}" for j, w in evaluations(out, *key))})
    return rows


def threshold_rows(rows: list[dict]) -> list[dict]:
    """The table in the columns of doc/data/thresholds.csv: law, length_m, gravity, threshold_w_m2,
    bracket_low, bracket_high (W/m^2; no threshold where the search did not converge, no end where no run
    showed one: empty, as the grid's rows leave them)."""
    def end(v):
        return v if isinstance(v, (int, float)) and math.isfinite(v) else ""

    return [{"law": r["law"], "length_m": r["beam_length_m"], "gravity": r["gravity"],
             "threshold_w_m2": r["threshold_w_m2"] if r["status"] == "converged" else "",
             "bracket_low": end(r["bracket_low_w_m2"]), "bracket_high": end(r["bracket_high_w_m2"]),
             "method": "bisection", "between": "", "static_above": ""} for r in rows]


def merged_searches(path, rows: list[dict]) -> list[dict]:
    """The rows of the CSV at ``path`` (fig9_thresholds.csv) of another (law, length, gravity), then
    ``rows``, in that order: searches of some lengths at a time add up instead of replacing each other."""
    def key(r):
        return (str(r["law"]), float(r["beam_length_m"]), str(r["gravity"]) == "True")

    return sorted(merged_rows(path, rows, key), key=key)


def write_csv(rows: list[dict], path) -> Path:
    """The table as CSV."""
    path = Path(path)
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    return path


# %%
def plot(rows, output_dir=".") -> Path:
    """Threshold against length with and without gravity: the final brackets (bars), the thresholds of
    converged searches (joined), every run's verdict (markers); returns the PNG path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    seen = set()
    for gravity, colour, shift in ((False, "C0", -0.12), (True, "C3", 0.12)):
        mine = sorted((r for r in rows if r["gravity"] == gravity), key=lambda r: r["beam_length_m"])
        label = "with gravity" if gravity else "without gravity"
        x = np.array([1e3 * r["beam_length_m"] for r in mine]) + shift  # side by side, not on top
        done = [(xi, r["threshold_w_m2"]) for xi, r in zip(x, mine) if r["status"] == "converged"]
        if done:
            ax.plot(*zip(*done), "-s", color=colour, ms=5, label=f"threshold, {label}")
        for xi, r in zip(x, mine):
            ax.plot([xi, xi], [r["bracket_low_w_m2"], r["bracket_high_w_m2"]], color=colour, lw=3, alpha=0.35,
                    label=None if gravity in seen else f"final bracket, {label}")
            seen.add(gravity)
            runs = [item.split(": ") for item in filter(None, r["evaluations"].split("; "))]
            if r["status"] != "converged":  # above the bracket, or above the runs where it has no top
                top = r["bracket_high_w_m2"]
                top = top if np.isfinite(top) else max((float(j) for j, _ in runs), default=math.nan)
                ax.annotate(r["status"], (xi, top), textcoords="offset points", xytext=(0, 4),
                            ha="left" if gravity else "right", fontsize=7, color=colour)  # side by side
            for item in filter(None, r["evaluations"].split("; ")):
                j, word = item.split(": ")
                marker, face = MARKERS.get(word, ("+", None))
                ax.plot(xi, float(j), marker, color=colour, mfc=face or colour, ms=4)
    r0 = rows[0]
    law = f"{r0['law']}, s = {r0['temperature_scale']:g}"
    ax.set(xlabel="beam length L (mm)", ylabel=f"peak intensity J_o (W/m^2); law: {law}")
    twin = ax.secondary_yaxis("right", functions=(lambda j: 0.1 * j, lambda m: 10 * m))
    twin.set_ylabel("J_o (mW/cm²)")
    ax.set_title("Fig. 9: threshold of self-oscillation (markers: runs; o static, ● oscillating, "
                 "◆ complex, ■ intermittent, x undecided)", fontsize=8)
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    path = Path(output_dir) / "fig9_thresholds.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


# %%
def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description="paper Fig. 9: threshold intensity per length, gravity off/on")
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--full", action="store_true", help="the paper's lengths (writes doc/data/fig9_thresholds.csv)")
    group.add_argument("--ci", action="store_true", help="the tests' smallest search (runs of 0.02 s)")
    parser.add_argument("--law", default=LAW, choices=sorted(BRACKETS), help="solid.stretch_law.kind")
    parser.add_argument("--law-scale", type=float, default=LAW_SCALE, help="stretch law temperature_scale s")
    parser.add_argument("--bracket", type=float, nargs=2, metavar=("LOW", "HIGH"), help="J_o bracket (W/m^2)")
    parser.add_argument("--lengths", type=float, nargs="+", help="beam lengths (m)")
    parser.add_argument("--rel-tol", type=float, help="final bracket width relative to its upper end (default: "
                        "the mode's; threshold.rel_tol checks it)")
    parser.add_argument("--max-end-time", type=float, help=f"full mode: the longest run in s (default "
                        f"{FULL_MAX_END_TIME:g}; >= {FULL_END_TIME:g})")
    parser.add_argument("--gravity", choices=sorted(GRAVITY_ROWS), default="both",
                        help="the rows searched: without gravity (off), with it (on), or both")
    parser.add_argument("--workers", type=int, help="worker processes")
    parser.add_argument("--scheduler", help="address of a running dask scheduler")
    parser.add_argument("--plot-only", action="store_true", help="no runs: table and plot of the last search")
    parser.add_argument("-o", "--output-dir", default=".")
    args = parser.parse_args(argv)
    mode = "full" if args.full else ("ci" if args.ci else "quick")
    from ngslce.sweepspec import SweepError

    options = {"law_scale": args.law_scale, "bracket": args.bracket, "lengths": args.lengths, "law": args.law,
               "max_end_time": args.max_end_time, "rel_tol": args.rel_tol, "gravity": GRAVITY_ROWS[args.gravity]}
    try:
        if not args.law_scale > 0:
            raise SweepError(f"--law-scale: must be > 0, got {args.law_scale!r}")
        if args.max_end_time is not None and not FULL_END_TIME <= args.max_end_time <= 60.0:
            raise SweepError(f"--max-end-time: must lie in [{FULL_END_TIME:g}, 60] s, got {args.max_end_time!r}")
        if args.plot_only:
            sweep = write_sweep(mode, args.output_dir, **options)
            if not (Path(args.output_dir) / "thresholds.csv").exists():
                raise SweepError(f"{args.output_dir}: no thresholds.csv (run the search first)")
        else:
            run(mode, args.output_dir, workers=args.workers, scheduler=args.scheduler, **options)
            sweep = Path(args.output_dir) / SWEEP_NAME
        rows = table(sweep, args.output_dir)
    except (SweepError, OSError) as err:  # a bad option or folder, a stale table: one line, no traceback
        print(f"fig9_gravity_threshold: {err}", file=sys.stderr)
        return 2
    folder = DOC_DATA if mode == "full" else Path(args.output_dir)
    every = merged_searches(folder / "fig9_thresholds.csv", rows)
    print(write_csv(every, folder / "fig9_thresholds.csv"))
    # the short form; in the output folder of a shorter mode, beside the search's own thresholds.csv
    short = folder / ("thresholds.csv" if mode == "full" else "threshold_per_length.csv")
    print(write_csv(merged_thresholds(short, threshold_rows(rows)), short))  # the map's grid rows kept
    print(plot(rows, args.output_dir))
    if mode == "full":  # doc/results_paper.md shows every length searched so far
        print(plot(typed_rows(every), DOC_IMG))
    return 0


def typed_rows(rows: list[dict]) -> list[dict]:
    """fig9_thresholds.csv's rows (strings, as read back) with the numbers and flags ``plot`` uses."""
    from ngslce.regime_map import typed_rows as typed

    return typed(rows, ("beam_length_m", "threshold_w_m2", "bracket_low_w_m2", "bracket_high_w_m2",
                        "temperature_scale"))


if __name__ == "__main__" and (status := main()):
    sys.exit(status)
