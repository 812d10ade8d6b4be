# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Turek–Hron CSM3 and FSI3: the transient solver on the field's standard
#
# **What it shows.** The transient solver that runs the paper's scenes (`ngslce.transient.TransientSolver`
# stepped by `ngslce.driver.advance`) reproduces the two transient Turek & Hron (2006) benchmarks: CSM3,
# the St. Venant–Kirchhoff bar swinging under gravity from rest (Chung–Hulbert, no fluid), and FSI3, the
# bar in the channel flow at Re = 200 with the benchmark's inflow ramp (monolithic first-order
# generalized-alpha, Navier–Stokes on the ALE domain, decoupled Yeoh mesh motion). For point A's ux, uy and,
# in FSI3, drag and lift it prints mean, amplitude (the benchmark's (max ± min)/2 over the last period)
# and frequency (strongest spectral line), their relative errors against the published values, the dofs
# and the wall time, per level; `ngslce.benchmarks.turek_hron_transient` holds the definitions.
#
# **How.** `run()` simulates each (benchmark, level) of `LEVELS` one after the other, single-threaded,
# and writes its time series to `OUTPUT/turek_hron_<benchmark>_<level>.npz`; `records()` evaluates the
# files, `write()` puts the records into doc/data/turek_hron_transient.json and the table into
# doc/validation.md (between its markers), `plot()` draws the series from the files. CSM3 runs 6 s
# (5.5 periods, frequency over the whole record), FSI3 from rest to `FSI3_END`, frequency over its last
# second (the bar's swing is periodic from ~3.5 s on the medium level, from ~8 s on the coarse one).
#
# **Result.** See doc/validation.md (written by this script).
#
# **Cost (measured, 1 thread on the shared 2-core machine).** CSM3: coarse (5.7k dofs, 1200 steps) ~75 s,
# fine (P3, h 2.5 mm, dt 2.5 ms) ~10 min. FSI3: coarse (13.7k dofs, dt 1 ms) 0.08 s per step, ~12 min
# for 8 s; medium (31k dofs, the FSI1 mesh) ~0.25 s per step, ~35 min. `--ci` (the test suite): CSM3 on
# a 10 mm mesh for 2.5 s and 30 ms of FSI3 on a 20 mm mesh, ~20 s, nothing written to doc/.
#
# Run: `python studies/turek_hron_transient.py [--ci] [--benchmark CSM3|FSI3] [--level NAME ...]
# [--table-only] [-o DIR]`

# %%
from __future__ import annotations

import argparse
import json
import subprocess
from pathlib import Path

import numpy as np

from ngslce.benchmarks.turek_hron_transient import REFERENCE, Resolution, TransientRun, compare
from ngslce.threads import hold_library_threads

ROOT = Path(__file__).resolve().parents[1]
JSON_PATH = ROOT / "doc" / "data" / "turek_hron_transient.json"
DOC_PATH = ROOT / "doc" / "validation.md"
MARKERS = ("<!-- turek-hron-transient:begin -->", "<!-- turek-hron-transient:end -->")
#: simulated time (s) of a full run
END_TIME = {"CSM3": 6.0, "FSI3": 8.0}
FSI3_END = END_TIME["FSI3"]
#: benchmark -> level -> resolution (lengths m, times s)
LEVELS = {
    "CSM3": {"coarse": Resolution(order=2, h_obstacle=0.005, dt=0.005),
             "coarse_halfdt": Resolution(order=2, h_obstacle=0.005, dt=0.0025),
             "fine": Resolution(order=3, h_obstacle=0.0025, dt=0.0025)},
    "FSI3": {"coarse": Resolution(order=2, h_max=0.06, h_obstacle=0.01, h_corner=0.002, dt=0.001),
             "medium": Resolution(order=2, h_max=0.04, h_obstacle=0.005, h_corner=0.001, dt=0.001)},
}
#: the CI mode: one tiny level per benchmark and its end time (s)
CI = {"CSM3": (Resolution(order=2, h_obstacle=0.01, dt=0.01), 3.0),
      "FSI3": (Resolution(order=2, h_max=0.1, h_obstacle=0.02, h_corner=None, dt=0.01), 0.03)}
QUANTITIES = {"CSM3": ("ux", "uy"), "FSI3": ("ux", "uy", "drag", "lift")}
SERIES = ("time", "ux", "uy", "force_time", "drag", "lift")
UNITS = {"ux": ("mm", 1e3), "uy": ("mm", 1e3), "drag": ("N/m", 1.0), "lift": ("N/m", 1.0)}


def window_start(benchmark: str, end: float) -> float:
    """Start (s) of the window the frequency is measured over: FSI3 the last second (the wake settles into
    its periodic state ~6 s after the ramp on the coarse level); CSM3 the whole record (nothing damps the
    bar: it swings periodically from its release)."""
    return end - 1.0 if benchmark == "FSI3" else 0.0


def results_path(benchmark: str, level: str, output_dir=".") -> Path:
    return Path(output_dir) / f"turek_hron_{benchmark}_{level}.npz"


# %%
def save(run: TransientRun, level: str, path: Path) -> Path:
    """The run's series, sizes and final checkpoint (to continue it) as one .npz file."""
    meta = {k: getattr(run, k) for k in ("benchmark", "resolution", "dofs", "steps", "rejected", "newton_iterations",
                                         "factorizations", "wall_time", "min_det")}
    meta["level"] = level
    arrays = {k: getattr(run, k) for k in SERIES}
    arrays.update({f"checkpoint_{k}": np.asarray(v) for k, v in (run.checkpoint or {}).items()})
    np.savez_compressed(path, meta=json.dumps(meta), **arrays)
    return path


def load(path) -> tuple[TransientRun, str]:
    """A run saved by :func:`save`, and its level name."""
    with np.load(path) as data:
        meta = json.loads(str(data["meta"]))
        checkpoint = {k.removeprefix("checkpoint_"): data[k] for k in data.files if k.startswith("checkpoint_")}
        arrays = {k: data[k] for k in SERIES}
    level = meta.pop("level")
    return TransientRun(**meta, **arrays, checkpoint=checkpoint or None), level


def run(quick=False, output_dir=".", benchmarks=("CSM3", "FSI3"), levels=None) -> list[Path]:
    """Simulate each (benchmark, level), one after the other on one thread; returns the .npz files.

    ``quick="ci"`` (or True): the tiny CI levels only.
    """
    import ngsolve as ng

    from ngslce.benchmarks.turek_hron_transient import run_transient

    threads = ng.GetNumThreads()
    ng.SetNumThreads(1)  # the machine's second core is someone else's
    hold_library_threads(1)  # and MKL's pool (pardiso) would take it and spin on it
    paths = []
    try:
        for benchmark in benchmarks:
            cases = ({"ci": CI[benchmark][0]} if quick else
                     {name: res for name, res in LEVELS[benchmark].items() if levels is None or name in levels})
            end = CI[benchmark][1] if quick else END_TIME[benchmark]
            for name, resolution in cases.items():
                with ng.TaskManager():
                    result = run_transient(benchmark, end, resolution)
                path = save(result, name, results_path(benchmark, name, output_dir))
                print(f"{benchmark} {name}: {result.dofs} dofs, {result.steps} steps, {result.wall_time:.0f} s "
                      f"-> {path}")
                paths.append(path)
    finally:
        ng.SetNumThreads(threads)
    return paths


def extend(path, end_time: float) -> Path:
    """Continue a saved run from its checkpoint to ``end_time`` (s) and save it, series joined, costs
    added (the continuation is the run that would have gone on, to Newton's tolerance)."""
    import ngsolve as ng

    from ngslce.benchmarks.turek_hron_transient import run_transient

    old, level = load(path)
    threads = ng.GetNumThreads()
    ng.SetNumThreads(1)
    hold_library_threads(1)
    try:
        with ng.TaskManager():
            new = run_transient(old.benchmark, end_time, Resolution(**old.resolution), start=old.checkpoint)
    finally:
        ng.SetNumThreads(threads)
    joined = {k: np.concatenate([getattr(old, k), getattr(new, k)]) for k in SERIES}
    costs = {k: getattr(old, k) + getattr(new, k) for k in ("steps", "rejected", "newton_iterations",
                                                            "factorizations", "wall_time")}
    result = TransientRun(old.benchmark, old.resolution, **joined, dofs=new.dofs, **costs, min_det=new.min_det,
                          checkpoint=new.checkpoint)
    return save(result, level, Path(path))


# %%
def record(path) -> dict:
    """The JSON record of one saved run: sizes, cost and, if the record holds an oscillation, per quantity
    mean / amplitude / frequency (SI), the reference and the relative errors."""
    result, level = load(path)
    end = float(result.time[-1])
    rec = {"benchmark": result.benchmark, "level": level, "resolution": result.resolution, "dofs": result.dofs,
           "steps": result.steps, "newton_iterations": result.newton_iterations,
           "factorizations": result.factorizations, "wall_s": round(result.wall_time, 1), "end_time_s": end,
           "window_start_s": window_start(result.benchmark, end), "quantities": None}
    try:
        rec["quantities"] = {q: {"mean": c["measured"][0], "amplitude": c["measured"][1],
                                 "frequency_hz": c["measured"][2], "reference": list(c["reference"]),
                                 "relative_error": list(c["error"])}
                             for q, c in compare(result, t_start=rec["window_start_s"]).items()}
    except ValueError as err:  # too short (CI) or not oscillating
        rec["note"] = f"not evaluated: {err}"
    return rec


def table(records) -> str:
    """A markdown table: per run and quantity the measured values and their relative errors."""
    lines = ["| benchmark | level | dofs | steps | wall | quantity | mean | amplitude | frequency (Hz) | "
             "error mean / amplitude / frequency |", "|" + "---|" * 10]
    for r in records:
        head = f"| {r['benchmark']} | {r['level']} | {r['dofs']} | {r['steps']} | {r['wall_s']:.0f} s |"
        if r["quantities"] is None:
            lines.append(head + " – | – | – | – | " + r.get("note", "") + " |")
            continue
        for q, v in r["quantities"].items():
            unit, scale = UNITS[q]
            errors = " / ".join(f"{e:+.1e}" for e in v["relative_error"])
            lines.append(f"{head} {q} ({unit}) | {scale * v['mean']:.5g} | {scale * v['amplitude']:.5g} | "
                         f"{v['frequency_hz']:.5g} | {errors} |")
            head = "| | | | | |"
    levels = "; ".join(f"{r['benchmark']} {r['level']}: {describe(r)}" for r in records)
    refs = "; ".join(f"{b} " + ", ".join(f"{q} {UNITS[q][1] * m:.5g} ± {UNITS[q][1] * a:.5g} [{f}]"
                                          for q, (m, a, f) in REFERENCE[b].items()) for b in REFERENCE)
    return ("\n".join(lines) + f"\n\nLevels: {levels}.\n\nReference (Turek & Hron 2006, mm, N/m, Hz): "
            f"{refs}.")


def describe(rec: dict) -> str:
    """A level's resolution in words: order, mesh sizes (mm), time step, end time."""
    res = rec["resolution"]
    mm = lambda key: "-" if res[key] is None else f"{1e3 * res[key]:g}"  # noqa: E731
    mesh = (f"h {mm('h_obstacle')} mm" if rec["benchmark"] == "CSM3" else
            f"h {mm('h_max')} / {mm('h_obstacle')} / {mm('h_corner')} mm (max / obstacle / bar corners)")
    steps = f"dt {1e3 * res['dt']:g} ms" + (" adaptive" if res["adaptive"] else "")
    return f"P{res['solid_order'] or res['order']}, {mesh}, {steps}, rho_inf {res['rho_inf']:g}, {rec['end_time_s']:g} s"


def write(records, json_path=JSON_PATH, doc_path=DOC_PATH) -> None:
    """The records into ``json_path`` and the table into ``doc_path`` between :data:`MARKERS`."""
    commit = subprocess.run(["git", "describe", "--always", "--dirty"], cwd=ROOT, capture_output=True,
                            text=True).stdout.strip()
    json_path.parent.mkdir(parents=True, exist_ok=True)
    json_path.write_text(json.dumps({"source": "studies/turek_hron_transient.py", "commit": commit,
                                     "records": records}, indent=1) + "\n")
    text = doc_path.read_text()
    begin, end = (text.index(m) for m in MARKERS)
    block = f"{MARKERS[0]}\n<!-- written by studies/turek_hron_transient.py ({commit}) -->\n{table(records)}\n"
    doc_path.write_text(text[:begin] + block + text[end:])


# %%
def plot(paths, output_dir=".") -> Path:
    """One row per benchmark and quantity: the time series of each level (left: the whole run, right: its
    last periods), the published mean ± amplitude dashed, the analysed window shaded."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = [load(p) for p in paths if Path(p).exists()]
    panels = [(b, q) for b in QUANTITIES for q in QUANTITIES[b] if any(r.benchmark == b for r, _ in runs)]
    fig, axes = plt.subplots(len(panels), 2, figsize=(12, 1.9 * len(panels) + 0.6), squeeze=False,
                             gridspec_kw={"width_ratios": (2, 1)})
    for row, (benchmark, quantity) in zip(axes, panels):
        unit, scale = UNITS[quantity]
        zoom = 3.0 / REFERENCE[benchmark]["uy"][2]  # three periods of the bar's swing
        mean, amplitude, _ = REFERENCE[benchmark][quantity]
        low, high = scale * (mean - amplitude), scale * (mean + amplitude)
        for result, level in runs:
            if result.benchmark != benchmark:
                continue
            t, y = result.series(quantity)
            end = float(result.time[-1])
            for ax in row:
                ax.plot(t, scale * y, lw=0.7, label=f"{level} ({result.dofs} dofs)")
            row[1].set_xlim(max(end - zoom, 0.0), end)
            shown = scale * y[t >= end - zoom]
            low, high = min(low, shown.min()), max(high, shown.max())
            if window_start(benchmark, end) > 0:
                row[0].axvspan(window_start(benchmark, end), end, color="0.9", zorder=0)
        row[1].set_ylim(low - 0.05 * (high - low), high + 0.05 * (high - low))
        for ax in row:
            for value in (mean - amplitude, mean + amplitude):
                ax.axhline(scale * value, color="k", lw=0.6, ls="--")
        row[0].set_ylabel(f"{quantity} ({unit})")
        row[0].set_title(f"{benchmark}: {quantity} (dashed: published mean ± amplitude)", fontsize=8)
        row[1].set_title("last periods", fontsize=8)
        row[0].legend(fontsize=7, loc="lower left")
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    fig.tight_layout()
    out = Path(output_dir) / "turek_hron_transient.png"
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


# %%
if __name__ == "__main__":
    parser = argparse.ArgumentParser(description="Turek-Hron CSM3 and FSI3 against the published values")
    parser.add_argument("--ci", action="store_true", help="the tiny CI levels; nothing written to doc/")
    parser.add_argument("--benchmark", action="append", choices=sorted(LEVELS), help="only these benchmarks")
    parser.add_argument("--level", action="append", help="only these levels (names in LEVELS)")
    parser.add_argument("--table-only", action="store_true", help="no runs: evaluate the existing files")
    parser.add_argument("--extend", type=float, metavar="END", help="continue the existing files to END (s)")
    parser.add_argument("-o", "--output-dir", default=".")
    args = parser.parse_args()
    benchmarks = args.benchmark or list(LEVELS)
    if args.table_only or args.extend:
        paths = [results_path(b, n, args.output_dir) for b in benchmarks
                 for n in (["ci"] if args.ci else LEVELS[b]) if args.level is None or n in args.level]
        paths = [p for p in paths if p.exists()]
        if args.extend:
            paths = [extend(p, args.extend) for p in paths]
    else:
        paths = run(quick=args.ci, output_dir=args.output_dir, benchmarks=benchmarks, levels=args.level)
    records = [record(p) for p in paths]
    print(table(records))
    if not args.ci:
        # the doc holds every level run so far: merge with the records already written
        old = json.loads(JSON_PATH.read_text())["records"] if JSON_PATH.exists() else []
        keys = {(r["benchmark"], r["level"]) for r in records}
        merged = [r for r in old if (r["benchmark"], r["level"]) not in keys] + records
        merged.sort(key=lambda r: (r["benchmark"], list(LEVELS[r["benchmark"]]).index(r["level"])
                                   if r["level"] in LEVELS[r["benchmark"]] else 99))
        write(merged)
    print(plot(paths, args.output_dir))
