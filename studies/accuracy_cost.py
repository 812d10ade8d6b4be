# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # What accuracy costs: error in frequency and amplitude against wall time, one knob at a time
#
# **What it shows.** The self-oscillating case of the convergence study (6 mm beam in water,
# 50,000 mW/cm^2, Korpas-fit law) for its first second (about eight shadowing cycles), with one
# resolution knob changed at a time from the default level: the time tolerance (2e-3, 1e-3, 5e-4),
# the solid order (2, 3, 4), the beam elements along the length (12, 24, 36) and across it (3, 4, 5), the
# fluid order (2, 3), the fluid's largest element (4, 2.5, 1.5 mm) and its element at the beam (0.25,
# 0.1 mm). For each run: dofs, steps, wall time, and the
# errors of the frequency and the amplitude of the tip's large cycles against the finest value of the same
# knob (all other knobs at the default). What is measured is the large shadowing cycles every run
# shares, the second to fourth (those opening in `WINDOW`), and, reported beside them, the first regime
# of large cycles: how many cycles it holds in the second, when it ends and what follows (see
# `measure`). A log-log figure puts error against wall time per knob;
# named levels follow from it (doc/accuracy_cost.md, written from doc/data/accuracy_cost.json).
#
# **How.** `run()` runs what is missing (a results file per run in `output_dir`), `table()` reads only
# the results files, `write_json()` writes doc/data/accuracy_cost.json with the machine's load average
# at each run's start (timings are comparable only on a quiet machine), `plot()` draws the figure. Modes:
# "full" (1 s per run), "ci" (coarse, 0.03 s, two values of two knobs: exercises the script).
#
# **Cost (measured 2026-12-22, fixed Stokes model).** "full": 16 distinct runs of 1 s (the knobs' and
# three whole levels), 3.1 h of one core in all, about 1 h 40 min on the two cores (`--jobs 2`): 261 s
# (tolerance 2e-3) to 1292 s (fine level) and 2651 s (extra-fine level) each; "ci": ~1 min.
# **Result.** The default level's large cycles are 2.5 % slow against the extra-fine level, mostly for
# its 3 beam elements across and its P2 water; the fine level is within 0.12 % at 3.7x the default
# level's wall time (doc/accuracy_cost.md).
# Run: `python studies/accuracy_cost.py [--ci] [--jobs 2] [-o DIR]`.

# %%
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from ngslce.resolution import RESOLUTION_LEVELS

SCENE = Path(__file__).resolve().parent / "scenes" / "fig5.toml"
DOC_DATA = Path(__file__).resolve().parents[1] / "doc" / "data"
DOC_FIGURE = Path(__file__).resolve().parents[1] / "doc" / "img" / "accuracy_cost.png"
INTENSITY = 5.0e5  # W/m^2: the convergence study's self-oscillating case
#: a regime of fewer cycles gives no frequency worth comparing (a period's median needs a few)
MIN_CYCLES = 3
#: s: the large cycles measured are those opening in this window -- at 50,000 mW/cm^2 every run's second
#: to fourth shadowing cycles (openings 0.163, 0.249, 0.338 s within 2 ms on the fixed Stokes model);
#: the first, from 0.051 s, is the release from the initial bend; the fifth opens where the runs part
WINDOW = (0.1, 0.4)
#: knob -> (dotted scene field, values from coarse to fine); the default level is the scene's own
KNOBS = {
    "time tolerance": ("time.tolerance", (2e-3, 1e-3, 5e-4)),
    "solid order": ("mesh.solid_order", (2, 3, 4)),
    "beam elements along": ("mesh.beam_elements_along", (12, 24, 36)),
    "beam elements across": ("mesh.beam_elements_across", (3, 4, 5)),
    "fluid order": ("mesh.fluid_order", (2, 3)),
    "fluid h_max": ("mesh.fluid_h_max", (4e-3, 2.5e-3, 1.5e-3)),
    "fluid h at the beam": ("mesh.fluid_h_beam", (0.25e-3, 0.1e-3)),
}
#: whole levels beside the knobs: name -> fields changed from the default level; each is compared with
#: REFERENCE, the finest. Before the Stokes fix (doc/status.md) the runs that remeshed the water were off
#: by 3-5 % and the checks kept the remesh out (remesh_min_det 0.1, kept); on the fixed model no run of
#: this study remeshes within its second (`remesh_times_s`). The fine level's large cycles run 2.7 %
#: faster than the default's, while each knob's finest value moves them by 0.1-2 %: the knobs do not
#: add, so the levels are measured whole, against one finer than the fine.
_UNREMESHED = {"mesh_motion.remesh_min_det": 0.1}
LEVEL_CHECKS = {
    "default level": {},
    # the two knobs that carry the default level's error (beam across 3 -> 4, fluid order 2 -> 3)
    "default level, 4 across, fluid P3": {"mesh.beam_elements_across": 4, "mesh.fluid_order": 3, **_UNREMESHED},
    "fine level": {**{f"mesh.{k}": v for k, v in RESOLUTION_LEVELS["fine"].items()}, **_UNREMESHED},
    "extra-fine level": {**{f"mesh.{k}": v for k, v in RESOLUTION_LEVELS["extra-fine"].items()}, **_UNREMESHED},
}
REFERENCE = "extra-fine level"
CI_KNOBS = {"time tolerance": ("time.tolerance", (2e-3, 1e-3)),
            "beam elements along": ("mesh.beam_elements_along", (6, 8))}
CI_MESH = {"beam_elements_along": 8, "fluid_h_max": 6e-3, "fluid_h_beam": 0.5e-3}
MODES = {"full": {"knobs": KNOBS, "checks": LEVEL_CHECKS, "end_time": 1.0, "mesh": {}},
         "ci": {"knobs": CI_KNOBS, "checks": {}, "end_time": 0.03, "mesh": CI_MESH}}


def _field(s, field: str):
    section, key = field.split(".")
    return getattr(getattr(s, section), key)


def run_name(mode, changes: dict) -> str:
    """The results file stem of a set of field changes: "default" when they are the default level's."""
    base = _scene(mode)
    changed = {f: v for f, v in changes.items() if _field(base, f) != v}
    return ",".join(f"{f.rsplit('.', 1)[-1]}={v:g}" for f, v in changed.items()) or "default"


def runs(mode="full") -> dict[str, dict]:
    """Every distinct run: name -> field changes; the default level appears once."""
    out = {}
    for field, values in MODES[mode]["knobs"].values():
        for value in values:
            out.setdefault(run_name(mode, {field: value}), {field: value})
    for changes in MODES[mode]["checks"].values():
        out.setdefault(run_name(mode, changes), changes)
    return out


def _scene(mode, changes: dict | None = None):
    from ngslce.scene import load_scene

    s = load_scene(SCENE)
    m = MODES[mode]
    # the Korpas fit itself (INTENSITY is on its axis), whatever law the Fig. 5 scene ships
    s = s.with_stretch_law(kind="korpas-fit", temperature_scale=1.0)
    s = s.replace(mesh=dataclasses.replace(s.mesh, **m["mesh"]),
                  light=dataclasses.replace(s.light, peak_intensity=INTENSITY),
                  analysis=dataclasses.replace(s.analysis, end_time=m["end_time"]),
                  solver=dataclasses.replace(s.solver, threads=1),
                  output=dataclasses.replace(s.output, png=False))
    for field, value in (changes or {}).items():
        section, key = field.split(".")
        s = s.replace(**{section: dataclasses.replace(getattr(s, section), **{key: value})})
    return s


def _status(path: Path) -> str | None:
    from ngslce.sweep import results_status

    return results_status(path)


def _run_one(args) -> str:
    """Run one knob value; a finished run is kept, a killed or interrupted one goes on from its checkpoint."""
    name, changes, mode, output_dir = args
    from ngslce.sweep import run_or_resume

    path = Path(output_dir) / f"{name}.h5"
    load = os.getloadavg()[0]
    state, _ = run_or_resume(_scene(mode, changes), path, anew_if_other=True)
    if state in ("new", "resume"):  # a failed run is a result: table() leaves it out of the errors
        (Path(output_dir) / f"{name}.load").write_text(f"{load:.2f}\n")
    return str(path)


def run(mode="full", output_dir=".", jobs: int = 1) -> None:
    Path(output_dir).mkdir(parents=True, exist_ok=True)
    work = [(name, changes, mode, str(output_dir)) for name, changes in runs(mode).items()]
    if jobs <= 1:
        for w in work:
            _run_one(w)
    else:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            list(pool.map(_run_one, work))


# %%
def measure(path: Path) -> dict:
    """Frequency and amplitude of the large cycles that open in ``WINDOW`` (every run's second to fourth
    shadowing cycles), and the first regime of large cycles: how many it holds, when it ends (None:
    still going at the run's end) and what follows it.

    Not the first regime itself: its cycles' period drifts (86 -> 95 ms over cycles 2-4 at 50,000
    mW/cm^2, after a 112 ms release from the initial bend), so its 1 / median period depended on where
    the verdict split the drifting sequence (3, 4 or 5 cycles: 10.83-11.12 Hz among runs whose cycles
    agree within 1 % one by one), and the tolerance 5e-4 run's cycle detection missed the release. Nor a
    window of the run's second half: after 0.43 s the runs part (slow large cycles at 7.8-8.0 Hz in
    some, 29 Hz second-mode episodes in others), which is reported, not averaged. The window's cycles
    are one state in every run: frequency 1 / their mean period, amplitude their mean.
    """
    import numpy as np

    from ngslce.io import read_results
    from ngslce.summary import summarize

    res = read_results(path)
    ts = res["timeseries"]
    summary = summarize(path)
    verdict = summary.verdict
    regimes = [] if verdict is None else list(verdict.regimes)
    large = next((r for r in regimes if r.kind == "cycles" and r.cycles >= MIN_CYCLES), None)
    ends = large is not None and large is not regimes[-1]
    following = regimes[regimes.index(large) + 1] if ends else None
    window = _window_cycles(verdict)
    periods, amplitudes = (window.period, window.amplitude) if window is not None else (np.empty(0), np.empty(0))
    enough = len(periods) >= MIN_CYCLES
    return {"dofs": int(res["model"]["attrs"]["dofs"]), "steps": int(ts["attrs"]["steps"]),
            "wall_s": float(res["model"]["attrs"]["wall_time_s"]),
            "frequency_hz": float(1 / periods.mean()) if enough else math.nan,
            "amplitude_mm": float(1e3 * amplitudes.mean()) if enough else math.nan,
            "window_cycles": len(periods),
            "cycles": large.cycles if large is not None else 0,
            "cycles_end_s": float(large.t_end) if ends else None,
            "then": following.describe() if following is not None else None,
            # the water remeshed (mesh_motion.remesh_min_det): at what times (s)
            "remesh_times_s": [float(x) for x in res["remeshes"]["time"]] if res.get("remeshes") else [],
            # cycle by cycle, as the verdict found them: runs compare cycle for cycle
            "cycle_periods_ms": [round(1e3 * float(x), 2) for x in periods],
            "cycle_amplitudes_mm": [round(1e3 * float(x), 3) for x in amplitudes]}


def _window_cycles(verdict):
    """The record's cycles that open within WINDOW, the motion's large half only (None: no cycles)."""
    if verdict is None or len(verdict.record_cycles) == 0:
        return None
    cycles = verdict.record_cycles
    keep = (cycles.start >= WINDOW[0]) & (cycles.start < WINDOW[1])
    keep &= cycles.amplitude >= 0.5 * cycles.amplitude.max()
    return cycles.select(keep)


def table(output_dir=".", mode="full") -> list[dict]:
    """One record per (knob, value) whose run exists, with errors against the knob's finest value; then
    one per whole level (``field`` and ``value`` None, ``changes`` its fields), against REFERENCE."""
    out, finest = [], {}

    def record(knob, field, value, m, ref):
        return {"knob": knob, "field": field, "value": value, **m,
                "frequency_error": abs(m["frequency_hz"] / ref["frequency_hz"] - 1),
                "amplitude_error": abs(m["amplitude_mm"] / ref["amplitude_mm"] - 1)}

    def measured(changes):
        path = Path(output_dir) / f"{run_name(mode, changes)}.h5"
        return measure(path) | {"load_average": _load(path)} if _status(path) == "completed" else None

    for knob, (field, values) in MODES[mode]["knobs"].items():
        found = {value: m for value in values if (m := measured({field: value})) is not None}
        if values[-1] not in found:
            continue
        finest[knob] = found[values[-1]]
        out.extend(record(knob, field, value, m, finest[knob]) for value, m in found.items())
    checks = MODES[mode]["checks"]
    ref = measured(checks[REFERENCE]) if REFERENCE in checks else None
    for name, changes in checks.items():
        m = measured(changes)
        if m is None or ref is None:
            continue
        out.append(record(f"level: {name}", None, None, m, ref)
                   | {"changes": {f.rsplit(".", 1)[-1]: v for f, v in changes.items()}})
    return out


def _load(path: Path):
    f = path.with_suffix(".load")
    return float(f.read_text()) if f.exists() else None


def write_json(output_dir=".", mode="full", path=None) -> Path:
    path = Path(path) if path is not None else DOC_DATA / "accuracy_cost.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    rows = [{k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in r.items()}
            for r in table(output_dir, mode)]
    path.write_text(json.dumps(rows, indent=1) + "\n")
    path.with_name(path.stem + "_table.md").write_text(markdown_table(rows))
    return path


def markdown_table(rows: list[dict]) -> str:
    """The records as the table doc/accuracy_cost.md includes (errors against the knob's finest value, a
    whole level's against REFERENCE)."""
    lines = ["| knob | value | dofs | steps | wall (s) | load | frequency (Hz) | error | amplitude (mm) | error "
             "| first regime's cycles | it ends (s) | then | remeshed at (s) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        load = "-" if r.get("load_average") is None else f"{r['load_average']:.1f}"
        value = "-" if r["value"] is None else f"{r['value']:g}"
        lines.append(f"| {r['knob']} | {value} | {r['dofs']} | {r['steps']} | {r['wall_s']:.0f} | {load} | "
                     f"{_fmt(r['frequency_hz'], '.3f')} | {_fmt(r['frequency_error'], '.2%')} | "
                     f"{_fmt(r['amplitude_mm'], '.3f')} | {_fmt(r['amplitude_error'], '.1%')} | "
                     f"{r['cycles']} | {_fmt(r['cycles_end_s'], '.3f')} | {r.get('then') or '-'} | "
                     f"{', '.join(f'{x:.3f}' for x in r['remesh_times_s']) or '-'} |")
    return "\n".join(lines) + "\n"


def _fmt(value, spec: str) -> str:
    return "-" if value is None or (isinstance(value, float) and not math.isfinite(value)) else format(value, spec)


#: errors below this are drawn at it, so that the log axis shows the errors that matter (beam 4 and 5
#: elements across agree to 1e-6, far below the 1e-3 the other knobs differ by)
FLOOR = 1e-4


def plot(output_dir=".", mode="full", path=None) -> Path:
    """Error in frequency (left) and amplitude (right) against wall time, one line per knob, errors below
    FLOOR drawn at it; written to ``path`` (default ``output_dir/accuracy_cost.png``)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = table(output_dir, mode)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for knob in MODES[mode]["knobs"]:
        pts = [r for r in rows if r["knob"] == knob and r["frequency_error"] > 0]
        for ax, key in zip(axes, ("frequency_error", "amplitude_error")):
            line, = ax.loglog([r["wall_s"] for r in pts], [max(r[key], FLOOR) for r in pts], "o-", label=knob)
            for r in pts:  # the knob's value beside its point
                ax.annotate(f"{r['value']:g}", (r["wall_s"], max(r[key], FLOOR)), fontsize=7,
                            color=line.get_color(), xytext=(3, 3), textcoords="offset points")
    levels = [r for r in rows if r["knob"].startswith("level: ") and r["frequency_error"] > 0]
    for ax, key in zip(axes, ("frequency_error", "amplitude_error")):
        if levels:  # the whole levels, against REFERENCE
            ax.loglog([r["wall_s"] for r in levels], [max(r[key], FLOOR) for r in levels], "ks",
                      label=f"whole levels, against the {REFERENCE}")
        for r in levels:
            ax.annotate(r["knob"][len("level: "):], (r["wall_s"], max(r[key], FLOOR)), fontsize=7,
                        xytext=(3, -9), textcoords="offset points")
    for ax, what in zip(axes, ("frequency", "amplitude")):
        ax.set_xlabel("wall time (s)")
        ax.set_ylabel(f"relative error of the {what}")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    out = Path(path) if path is not None else Path(output_dir) / "accuracy_cost.png"
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


# %%
if __name__ == "__main__":
    parser = argparse.ArgumentParser(description="error against cost, one resolution knob at a time")
    parser.add_argument("--ci", action="store_true")
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("-o", "--output-dir", default="accuracy_cost_runs")
    args = parser.parse_args()
    mode = "ci" if args.ci else "full"
    run(mode, args.output_dir, args.jobs)
    for r in table(args.output_dir, mode):
        print(r)
    if mode == "full":
        print(write_json(args.output_dir, mode))
        print(plot(args.output_dir, mode, path=DOC_FIGURE))
    else:
        print(plot(args.output_dir, mode))
