# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Figs. 6 and 8a: the regime map over beam length and light intensity
#
# **What it shows.** The paper's parametric study: beams of L = 6, 8, 10 and 15 mm, each under a range of
# peak intensities J_o, on the Fig. 5 scene (`studies/scenes/fig5.toml`: Table 1, submerged, the light
# sheet near the clamp, self-shadowing, no gravity; a beam too long for the middle of the 25 mm tank, the
# 15 mm one, stands off-centre away from the light: `ngslce.regime_map.clamp_x`). Fig. 6: per (L, J_o) a few snapshots of the beam
# over the last quarter of the run (a) and the tip's vertical displacement over time (b). Fig. 8a: per
# (L, J_o) the frequency (colour) and the cantilever mode (one colour map per mode) of the run's last
# regime; static cells grey; a "complex" or "intermittent" cell split in two triangles with both frequencies; an
# "undecided" cell hatched and labelled so, with the simulated time its verdict still asks for (never
# counted as static); a failed run crossed out. In full mode the table behind the map is written to
# `doc/data/fig8_regime_map.csv`, and its short form (law, length_m, intensity_w_m2, gravity, verdict,
# frequency_hz, amplitude_mm, mode; the rows of other laws or of `--gravity` kept) to
# `doc/data/regime_map.csv`, the onset per length as the grid brackets it to `doc/data/thresholds.csv`
# and the map as Markdown to `doc/data/regime_map_table.md`, from the results files.
#
# **The law and the intensity axis.** The paper's lambda_par(T) is unpublished. By default (`--law
# paper-calibrated`, the scene's) the law is the one calibrated to the paper's own Fig. 5 (the Korpas
# fit at 2.7 x the temperature rise, capped at the data's 120 C; doc/calibration.md), so the axis is the
# paper's: 12,000-20,000 mW/cm^2. `--law korpas-fit` maps the measured law instead, whose onset lies at
# ~2-2.3x the paper's intensity (doc/results_paper.md), over 2.5e5-7e5 W/m^2. `LAW_SCALE` s
# (`--law-scale`) sets `solid.stretch_law.temperature_scale` (the law at T_ref + s (T - T_ref)). The heat
# problem is linear and T_0 = T_env = T_ref, so the scene with s at J_o moves exactly as the same law at
# s = 1 and s J_o (tests/test_materials.py): the map of one law is the map of every scaled law with its
# J_o axis divided by s (the default intensities are divided by s; the CSV gives s J_o too). The axes
# name the law used.
#
# **How.** `run(mode)` writes `fig6_fig8_sweep.toml` into the output folder (base: the Fig. 5 scene;
# `[grid]`: lengths x intensities; `[set]`: the mode's mesh, end time, law and its scale) and runs it with
# `ngslce.sweep.run_sweep` on a dask LocalCluster (one single-threaded worker per core; `--workers`,
# `--scheduler`); run again, it skips finished cases. "ci" runs its cases in this process
# (`ngslce.sweep.prepare`, `run_case`: what a worker does). `table()` reads only the results files
# (`ngslce.sweep.summary_row`, `ngslce.summary.summarize`); the plots draw from it and from them.
#
# | mode | lengths | intensities (s = 1): paper-calibrated / Korpas fit | mesh | end time |
# |---|---|---|---|---|
# | full | 6, 8, 10, 15 mm | 1.2e5-2e5 (6) and 6e4-1e5 (3, `onset/`) / 2.5e5-7e5 W/m^2 (8) | default level (10.6k dofs at 6 mm) | 2 s, until decided (at most 4 s; `--max-end-time`) |
# | quick | 6, 8, 10, 15 mm | 1.4e5, 1.8e5, 2e5 / 2.5e5, 4e5, 6e5 W/m^2 | 12 along, fluid 4 mm (7.2k dofs at 6 mm) | 2 s |
# | ci | 6, 8 mm | 7e3, 3.5e4 / 2e4, 1e5 W/m^2 | 8 along, order 2, fluid 6 mm | 0.02 s |
#
# **Result (full; every row run again on 2026-12-24, to 8 s at most, with the code of that day's
# sessions).** Onset from the grid: 6 and 8 mm 8,000-10,000 mW/cm^2; above it a converged
# small second/third-mode oscillation at the shadow's edge (6 mm: 26.8-30.9 Hz, rising with J_o; 8 mm:
# 38.9-43.6 Hz, mode 3), large first-mode shadowed swings whose frequency falls with the length (8 mm
# 3.0-6.1 Hz, 0.95-2.5 mm; 10 mm 3.5-4.0 Hz, 3.1-3.5 mm; 15 mm, off-centre, 0.65-1.32 Hz, 5.2-5.4 mm), or
# both in turn (complex, intermittent). At 6 mm the large swings come only in spells, and whether a cell
# ends in them or at the edge tips with the numerical path (6 mm / 18,000 and 8 mm / 14,000 changed
# between runs). The Markdown table gives each run's longest regime besides its verdict.
#
# **Cost (measured, 2 single-threaded workers, 2 cores).** full: 112 min for the 36 cells (stopped
# twice and resumed), 2-19 min per completed cell, 2.97 h of step time in all (doc/results_paper.md);
# the 15 mm row to 8 s: 94 min of step time, ~40 min on the two workers; the 10 mm row to 8 s: 114 min
# of step time, 66 min on the two workers; the 6 mm row's six cells (all decided at 2 s): 88 min of step
# time, 47 min on the two workers beside other work; the 8 mm row's nine (to 8 s at most): 104 min of
# step time, 58 min on the two workers;
# ci: 4 cases of 3-6 s (~20 s in all). A remesh costs its meshing and transfer only: the compiled-code
# cache (ngslce/compiled.py) keeps the forms, so a worker's later cases do not recompile either.
# Run: `python studies/fig6_fig8_regime_map.py [--ci | --full] [--law KIND] [--law-scale S] [--intensities J ...]
# [--lengths L ...] [--gravity] [--workers N] [-o DIR]`.

# %%
from __future__ import annotations

import argparse
import csv
import math
import os
import shutil
import sys
from pathlib import Path

import numpy as np

from ngslce.regime_map import (LIGHT_SIDE_ROOM, MAP_NUMBER_COLUMNS, REGIME_MAP_COLUMNS, cell,  # noqa: F401 - API
                               clamp_x, clamped_by_length, grid_brackets, markdown_tables, merged_rows,
                               merged_thresholds, plot_fig6, plot_fig8, regime_map_rows, typed_rows)

SCENE = Path(__file__).resolve().parent / "scenes" / "fig5.toml"
DOC_DATA = Path(__file__).resolve().parents[1] / "doc" / "data"
DOC_IMG = DOC_DATA.parent / "img"
SWEEP_NAME = "fig6_fig8_sweep.toml"
LENGTHS = (6e-3, 8e-3, 10e-3, 15e-3)  # m: the paper's Figs. 6 and 8
LAW = "paper-calibrated"  # solid.stretch_law.kind: the scene's, fitted to the paper's Fig. 5
LAW_SCALE = 1.0  # solid.stretch_law.temperature_scale s (1: the law as it is)
# W/m^2, for s = 1, per law and mode. Paper-calibrated (the Korpas fit at 2.7 x the temperature rise, so
# the same motion as the Korpas fit at 2.7 J_o): the paper's grid, its quoted 18,000 and 19,000 mW/cm^2
# included; the 6 mm onset lies below it, at 8e4-1e5 on the default level (2026-12-23, ONSET_INTENSITIES).
# Korpas fit: chosen before that measurement around an onset expected at 3.5e5-4.2e5; the full map's
# 6 mm onset puts it at 2.16e5-2.7e5, so its lowest cells sit just above the onset
KORPAS_INTENSITIES = (2.5e5, 3.0e5, 3.5e5, 4.0e5, 4.5e5, 5.0e5, 6.0e5, 7.0e5)
# W/m^2, s = 1: full mode's cells below the paper's grid, in a sweep of their own (ONSET_FOLDER), so
# that the map brackets the onset: the 6 mm beam already self-oscillates at 1.2e5 on the default level
# (a second-mode limit cycle at the shadow's edge, 29.8 Hz). A sweep of its own, because the case
# names number the cases of a grid: cells added to the paper's grid would rename its finished cases
ONSET_INTENSITIES = {"paper-calibrated": (6e4, 8e4, 1e5), "korpas-fit": ()}
ONSET_FOLDER = "onset"
OFF_CENTRE_FOLDER = "off_centre"  # the sweeps of lengths whose clamp stands off-centre (clamp_x)
INTENSITIES = {"paper-calibrated": {"full": (1.2e5, 1.4e5, 1.6e5, 1.8e5, 1.9e5, 2.0e5),
                                    "quick": (1.4e5, 1.8e5, 2.0e5), "ci": (7e3, 3.5e4)},
               "korpas-fit": {"full": KORPAS_INTENSITIES, "quick": (2.5e5, 4.0e5, 6.0e5), "ci": (2e4, 1e5)}}
# The default level ({}): near the onset its limit cycle is the fine level's within 0.09 % in frequency
# (doc/convergence.md) and its onset of the large cycles at 6 mm lies within ~4 % in J_o of the fine
# level's (doc/calibration.md: s 2.7-2.8 against 2.6-2.7), at a quarter of the fine level's cost. 2 s,
# and until decided up to 4 s: at 1 s the first 6 mm cells were undecided, asking for 0.14-0.61 s more;
# at 2 s the 8 and 10 mm beams' slow swings (1.5-4 Hz near the onset) still asked for up to 1.8 s more.
# No further: the strongly driven states stay undecided however long they run (doc/convergence.md)
FULL_MESH: dict = {}
FULL_END_TIME = 2.0  # s
FULL_UNTIL_DECIDED = True
SNAPSHOT_INTERVAL = 2e-3  # s: >= 8 snapshots per period up to ~60 Hz, for the mode of a fast motion
MODES = {
    "full": {"lengths": LENGTHS, "mesh": FULL_MESH,
             "end_time": FULL_END_TIME, "until_decided": FULL_UNTIL_DECIDED, "max_end_time": 2 * FULL_END_TIME},
    "quick": {"lengths": LENGTHS,
              "mesh": {"beam_elements_along": 12, "fluid_h_max": 4e-3}, "end_time": 2.0},
    # one case that stays at rest (Korpas 2e4) and one that moves but has not cycled (1e5) in 0.02 s;
    # solid order 2, no C++ compilation and a loose tolerance halve the cost of a case (~5 s)
    "ci": {"lengths": (6e-3, 8e-3), "end_time": 0.02,
           "mesh": {"beam_elements_along": 8, "fluid_h_max": 6e-3, "fluid_h_beam": 0.5e-3, "solid_order": 2},
           "extra": {"solver.compile": "plain", "time.tolerance": 1e-2}},
}
LAW_NAMES = {"korpas-fit": "Korpas fit", "paper-calibrated": "paper-calibrated", "table": "table law",
             "linear": "linear law"}


# %%
def sweep_settings(mode: str = "quick", law_scale: float = LAW_SCALE, intensities=None, lengths=None,
                   law: str = LAW, gravity: bool = False, max_end_time: float | None = None) -> dict:
    """The sweep file of a mode as a dict: the base scene, the [grid] and the [set] fields.

    Parameters
    ----------
    mode : {"full", "quick", "ci"}
    law_scale : float
        Temperature scale s of the stretch law (1).
    intensities : sequence of float, optional
        Peak intensities J_o (W/m^2); default the law's and mode's, for s = 1, divided by ``law_scale``.
    lengths : sequence of float, optional
        Beam lengths (m); default the mode's.
    law : {"paper-calibrated", "korpas-fit"}
        ``solid.stretch_law.kind``.
    gravity : bool
        Weight and buoyancy on (the scene's ``[gravity]`` table, along -y; Fig. 9's question).
    max_end_time : float, optional
        Full mode: the longest run (s) while undecided (default twice the end time). A finished case
        asked for more goes on from its checkpoint.
    """
    m = MODES[mode]
    fixed = {f"mesh.{k}": v for k, v in m["mesh"].items()}
    fixed.update({"analysis.end_time": m["end_time"], "solid.stretch_law.kind": law,
                  "solid.stretch_law.temperature_scale": float(law_scale),
                  "output.snapshot_interval": SNAPSHOT_INTERVAL, "output.png": False,
                  "output.fields_every": 0, **m.get("extra", {})})  # the plots need outlines only
    from ngslce.sweepspec import SweepError

    if m.get("until_decided"):
        longest = m["max_end_time"] if max_end_time is None else float(max_end_time)
        if not m["end_time"] <= longest <= 60.0:
            raise SweepError(f"--max-end-time: must lie in [{m['end_time']:g}, 60] s, got {max_end_time!r}")
        fixed.update({"analysis.until_decided": True, "analysis.max_end_time": longest})
    elif max_end_time is not None:
        raise SweepError(f"--max-end-time: used only in full mode (its runs go on until decided), not {mode!r}")
    if gravity:
        fixed["gravity.enabled"] = True
    if law not in INTENSITIES:
        raise SweepError(f"--law: must be one of {', '.join(INTENSITIES)}, got {law!r}")
    js = [float(j) for j in intensities] if intensities else [j / law_scale for j in INTENSITIES[law][mode]]
    ls = [float(v) for v in (lengths or m["lengths"])]
    spec = {"base": str(SCENE), "name": f"fig6_{mode}{'_gravity' if gravity else ''}",
            "description": f"paper Figs. 6 and 8a ({mode}): lengths x peak intensities, law {law}, "
                           f"scale {law_scale:g}",
            "grid": {"geometry.beam_length": ls, "light.peak_intensity": js}, "set": fixed}
    return clamped_by_length(spec, SCENE)


def write_sweep(mode: str = "quick", output_dir=".", **options) -> Path:
    """Write the mode's sweep file into ``output_dir``; returns its path (options: see sweep_settings)."""
    from ngslce.tomlwrite import toml_value

    spec = sweep_settings(mode, **options)
    lines = [f"{k} = {toml_value(v)}" for k, v in spec.items() if not isinstance(v, dict)]
    for table, fields in spec.items():
        if isinstance(fields, dict):  # dotted scene fields are quoted keys in a sweep file
            lines += ["", f"[{table}]"] + [f'"{k}" = {toml_value(v)}' for k, v in fields.items()]
    Path(output_dir).mkdir(parents=True, exist_ok=True)
    path = Path(output_dir) / SWEEP_NAME
    path.write_text("\n".join(lines) + "\n")
    return path


def run(mode: str = "quick", output_dir=".", workers: int | None = None, scheduler: str | None = None,
        **options) -> Path:
    """Write and run the sweep (resuming: finished cases are skipped); returns the sweep file's path.

    ``workers`` single-threaded processes of a LocalCluster (default: one per core), or the cluster at
    ``scheduler``; ``workers=0`` (the default of "ci") runs the cases in this process, one by one.
    """
    from ngslce.sweep import prepare, run_case, run_sweep, write_summary

    if workers is None and scheduler is None and mode == "ci":
        workers = 0  # seconds per case: a cluster's start would cost more than it saves
    sweeps = write_sweeps(mode, output_dir, **options)
    for path in sweeps:
        if workers == 0:
            settings, cases, jobs = prepare(path, path.parent)
            rows = [run_case(scene, results) for scene, results in jobs]
            write_summary(path.parent, settings, cases, rows)
        else:
            run_sweep(path, path.parent, scheduler=scheduler, workers=workers, progress=True)
    return sweeps[0]


def write_sweeps(mode: str = "quick", output_dir=".", **options) -> list[Path]:
    """The mode's sweep files: its grid's in ``output_dir`` and, in full mode with the default
    intensities, the onset cells' (ONSET_INTENSITIES) in ``output_dir/ONSET_FOLDER``. Lengths that
    stand off-centre (:func:`ngslce.regime_map.clamp_x`) get sweeps of their own in
    ``output_dir/OFF_CENTRE_FOLDER``, so that the centred lengths' case names stay those of the grid
    without them (the 15 mm row came last in it)."""
    from ngslce.scene import load_scene

    width = load_scene(SCENE).geometry.tank_width
    lengths = [float(v) for v in (options.get("lengths") or MODES[mode]["lengths"])]
    try:
        off = [v for v in lengths if clamp_x(v, width) != 0.5 * width]
    except ValueError as err:
        from ngslce.sweepspec import SweepError

        raise SweepError(str(err)) from None
    groups = [(Path(output_dir), [v for v in lengths if v not in off]), (Path(output_dir) / OFF_CENTRE_FOLDER, off)]
    onset = ONSET_INTENSITIES.get(options.get("law", LAW), ())
    paths = []
    for folder, group in groups:
        if not group:
            continue
        paths.append(write_sweep(mode, folder, **{**options, "lengths": group}))
        if mode == "full" and not options.get("intensities") and onset:
            scale = options.get("law_scale", LAW_SCALE)
            paths.append(write_sweep(mode, folder / ONSET_FOLDER,
                                     **{**options, "lengths": group, "intensities": [j / scale for j in onset]}))
    return paths


def tables(sweeps: list[Path], output_dir) -> list[dict]:
    """The rows of every sweep's table, their ``results`` relative to ``output_dir`` (the plots'
    folder)."""
    rows = []
    for path in sweeps:
        for row in table(path):
            row["results"] = os.path.relpath(path.parent / row["results"], output_dir)
            rows.append(row)
    return rows


# %%
def table(sweep_path, output_dir=None) -> list[dict]:
    """One row per case of the sweep file, from the results files only (SI; amplitudes in mm).

    A case without a results file has status "not run" and no verdict; a failed run keeps the verdict of
    the record it reached (its status says it failed).
    """
    from ngslce.summary import summarize
    from ngslce.sweep import summary_row
    from ngslce.sweepspec import load_sweep

    out = Path(output_dir) if output_dir is not None else Path(sweep_path).parent
    _, cases = load_sweep(sweep_path)
    walls = {}  # a failed run's file has no wall time; the sweep measured it (summary.csv)
    if (out / "summary.csv").exists():
        with open(out / "summary.csv", newline="") as f:
            walls = {r["results"]: float(r["wall_s"] or "nan") for r in csv.DictReader(f)}
    rows = []
    for case in cases:
        law = case.scene.solid.stretch_law
        row = {"beam_length_m": case.values["geometry.beam_length"], "clamp_x_m": case.scene.geometry.clamp_x,
               "peak_intensity_w_m2": case.values["light.peak_intensity"],
               "law": LAW_NAMES.get(law.kind, law.kind), "temperature_scale": law.temperature_scale,
               "gravity": case.scene.gravity is not None,
               # the same motion with the unscaled law (tests/test_materials.py)
               "plain_law_intensity_w_m2": law.temperature_scale * case.values["light.peak_intensity"],
               "status": "not run", "verdict": ""}
        path = out / f"{case.name}.h5"
        if path.exists():
            sweep_row = summary_row(path)
            wall = sweep_row["wall_s"] if np.isfinite(sweep_row["wall_s"]) else walls.get(path.name, math.nan)
            row.update(status=sweep_row["status"], wall_s=wall, error=sweep_row["error"])
            if _has_series(path):
                summary = summarize(path)
                motion = summary.as_row()
                row.update({k: motion[k] for k in ("verdict", "frequency_hz", "secondary_frequency_hz",
                                                   "amplitude_mm", "mode", "mode_share", "cycles",
                                                   "needed_time_s", "leaning", "end_time_s", "reason")})
                # the verdict is on the last regime, which may be one cycle after a long one
                longest = summary.verdict.longest_cycling_regime() if summary.verdict else None
                row["longest_regime"] = longest.describe() if longest is not None else ""
        row["results"] = path.name
        rows.append(row)
    return rows


def _has_series(path: Path) -> bool:
    import h5py

    with h5py.File(path, "r") as f:
        return "timeseries/time" in f and len(f["timeseries/time"]) > 1


def merged_map_rows(path, rows: list[dict], by_cell: bool = True) -> list[dict]:
    """``rows`` (short form) and the rows of the CSV at ``path`` of another cell (law, gravity flag,
    length, intensity; with ``by_cell`` False, of another length: a whole row's grid run replaces its
    old cells): the maps with and without gravity, of both laws, and runs of some cells share
    doc/data/regime_map.csv."""
    def key(r):
        row = (str(r["law"]), str(r["gravity"]) == "True", float(r["length_m"]))
        return row + (float(r["intensity_w_m2"]),) if by_cell else row

    return merged_rows(path, rows, key)


def _map_key(row) -> tuple:
    """A full table row's cell (law, its scale, gravity, length, intensity): what a run replaces. A run
    of some lengths or intensities (say a row's grid run again without its onset cells) keeps the
    table's other cells."""
    return (str(row["law"]), float(row["temperature_scale"]), str(row["gravity"]) == "True",
            float(row["beam_length_m"]), float(row["peak_intensity_w_m2"]))


def write_csv(rows: list[dict], path) -> Path:
    """The table as CSV (every column of every row; empty where a row has no value)."""
    keys = list(dict.fromkeys(k for r in rows for k in r))
    path = Path(path)
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, keys, restval="")
        writer.writeheader()
        writer.writerows(rows)
    return path


# %%
def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description="paper Figs. 6 and 8a: lengths x light intensities")
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--full", action="store_true", help="the paper's grid (writes doc/data/fig8_regime_map.csv)")
    group.add_argument("--ci", action="store_true", help="the tests' smallest run (4 cases of 0.02 s)")
    parser.add_argument("--law", default=LAW, choices=sorted(INTENSITIES), help="solid.stretch_law.kind")
    parser.add_argument("--law-scale", type=float, default=LAW_SCALE, help="stretch law temperature_scale s")
    parser.add_argument("--intensities", type=float, nargs="+", help="peak intensities J_o (W/m^2)")
    parser.add_argument("--lengths", type=float, nargs="+", help="beam lengths (m)")
    parser.add_argument("--gravity", action="store_true", help="weight and buoyancy on (Fig. 9's question)")
    parser.add_argument("--max-end-time", type=float, help="full mode: the longest run in s while undecided "
                        f"(default {2 * FULL_END_TIME:g})")
    parser.add_argument("--workers", type=int, help="worker processes (0: in this process)")
    parser.add_argument("--scheduler", help="address of a running dask scheduler")
    parser.add_argument("--plot-only", action="store_true", help="no runs: table and plots of existing files")
    parser.add_argument("-o", "--output-dir", default=".")
    args = parser.parse_args(argv)
    mode = "full" if args.full else ("ci" if args.ci else "quick")
    from ngslce.sweepspec import SweepError

    options = {"law_scale": args.law_scale, "intensities": args.intensities, "lengths": args.lengths,
               "law": args.law, "gravity": args.gravity, "max_end_time": args.max_end_time}
    try:
        if not args.law_scale > 0:
            raise SweepError(f"--law-scale: must be > 0, got {args.law_scale!r}")
        if not args.plot_only:
            run(mode, args.output_dir, workers=args.workers, scheduler=args.scheduler, **options)
        sweeps = write_sweeps(mode, args.output_dir, **options)
    except (SweepError, OSError) as err:  # a bad option or folder: one line, no traceback
        print(f"fig6_fig8_regime_map: {err}", file=sys.stderr)
        return 2
    rows = tables(sweeps, args.output_dir)
    folder = DOC_DATA if mode == "full" else Path(args.output_dir)
    table_path = folder / f"fig8_regime_map{'_gravity' if args.gravity else ''}.csv"
    # a run of some lengths or intensities replaces only its cells: the map keeps the other cells' runs
    partial = bool(args.lengths or args.intensities)
    whole = typed_rows(merged_rows(table_path, rows, _map_key), MAP_NUMBER_COLUMNS) if partial else rows
    print(write_csv(whole, table_path))
    shown = merged_map_rows(folder / "regime_map.csv", [{**r, "longest_regime": row.get("longest_regime", "")}
                                                    for r, row in zip(regime_map_rows(whole), whole)],
                            by_cell=partial)
    short = [{k: r[k] for k in REGIME_MAP_COLUMNS} for r in shown]  # the CSV's columns only
    print(write_csv(short, folder / "regime_map.csv"))
    print(write_csv(merged_thresholds(folder / "thresholds.csv", grid_brackets(short)), folder / "thresholds.csv"))
    (folder / "regime_map_table.md").write_text(markdown_tables(shown))  # doc/results_paper.md includes it
    ours = {_map_key(r)[:3] for r in rows}  # the map drawn is of this run's law, scale and gravity
    for png in [*plot_fig6(rows, args.output_dir), plot_fig8([r for r in whole if _map_key(r)[:3] in ours],
                                                             args.output_dir)]:
        print(png)
    if mode == "full" and not args.gravity:  # doc/results_paper.md shows the map
        print(shutil.copy(Path(args.output_dir) / "fig8_regime_map.png", DOC_IMG))
    return 0


if __name__ == "__main__" and (status := main()):
    sys.exit(status)
