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
# the solid order (2, 3, 4), the beam elements along the length (12, 24, 36) and across it (3, 4), the
# fluid order (2, 3), the fluid's largest element (4, 2.5, 1.5 mm) and its element at the beam (0.25,
# 0.1 mm). For each run: dofs, steps, wall time, and the
# errors of the frequency and the amplitude of the tip's large cycles against the finest value of the same
# knob (all other knobs at the default). What is measured is the first regime of large (first-mode,
# shadowing) cycles: its frequency and amplitude, how many cycles it holds in the second and when it
# gives way to the third-mode state (see `measure`). A log-log figure puts error against wall time per knob;
# named levels follow from it (doc/accuracy_cost.md, written from doc/data/accuracy_cost.json).
#
# **How.** `run()` runs what is missing (a results file per run in `output_dir`), `table()` reads only
# the results files, `write_json()` writes doc/data/accuracy_cost.json with the machine's load average
# at each run's start (timings are comparable only on a quiet machine), `plot()` draws the figure. Modes:
# "full" (1 s per run), "ci" (coarse, 0.03 s, two values of two knobs: exercises the script).
#
# **Cost (measured).** "full": 10 runs of 1 s, ~2-3 h on one core (the fine knobs dominate); "ci": ~1 min.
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

SCENE = Path(__file__).resolve().parent / "scenes" / "fig5.toml"
DOC_DATA = Path(__file__).resolve().parents[1] / "doc" / "data"
INTENSITY = 5.0e5  # W/m^2: the convergence study's self-oscillating case
#: a regime of fewer cycles gives no frequency worth comparing (a period's median needs a few)
MIN_CYCLES = 3
#: knob -> (dotted scene field, values from coarse to fine); the default level is the scene's own
KNOBS = {
    "time tolerance": ("time.tolerance", (2e-3, 1e-3, 5e-4)),
    "solid order": ("mesh.solid_order", (2, 3, 4)),
    "beam elements along": ("mesh.beam_elements_along", (12, 24, 36)),
    "beam elements across": ("mesh.beam_elements_across", (3, 4)),
    "fluid order": ("mesh.fluid_order", (2, 3)),
    "fluid h_max": ("mesh.fluid_h_max", (4e-3, 2.5e-3, 1.5e-3)),
    "fluid h at the beam": ("mesh.fluid_h_beam", (0.25e-3, 0.1e-3)),
}
CI_KNOBS = {"time tolerance": ("time.tolerance", (2e-3, 1e-3)),
            "beam elements along": ("mesh.beam_elements_along", (6, 8))}
CI_MESH = {"beam_elements_along": 8, "fluid_h_max": 6e-3, "fluid_h_beam": 0.5e-3}
MODES = {"full": {"knobs": KNOBS, "end_time": 1.0, "mesh": {}},
         "ci": {"knobs": CI_KNOBS, "end_time": 0.03, "mesh": CI_MESH}}


def _name(field: str, value) -> str:
    return f"{field.rsplit('.', 1)[-1]}={value:g}"


def run_name(mode, field: str, value) -> str:
    """The results file stem of a knob's value: "default" when it is the default level's."""
    section, key = field.split(".")
    return "default" if getattr(getattr(_scene(mode), section), key) == value else _name(field, value)


def runs(mode="full") -> dict[str, tuple[str, object]]:
    """Every distinct run: name -> (field, value); the default level appears once."""
    out = {}
    for field, values in MODES[mode]["knobs"].values():
        for value in values:
            out.setdefault(run_name(mode, field, value), (field, value))
    return out


def _scene(mode, field=None, value=None):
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
    if field is not None:
        section, key = field.split(".")
        s = s.replace(**{section: dataclasses.replace(getattr(s, section), **{key: value})})
    return s


def _status(path: Path) -> str | None:
    from ngslce.sweep import results_status

    return results_status(path)


def _run_one(args) -> str:
    """Run one knob value; a finished run is kept, a killed or interrupted one goes on from its checkpoint."""
    name, field, value, mode, output_dir = args
    from ngslce.sweep import run_or_resume

    path = Path(output_dir) / f"{name}.h5"
    load = os.getloadavg()[0]
    state, _ = run_or_resume(_scene(mode, field, value), path, anew_if_other=True)
    if state in ("new", "resume"):  # a failed run is a result: table() leaves it out of the errors
        (Path(output_dir) / f"{name}.load").write_text(f"{load:.2f}\n")
    return str(path)


def run(mode="full", output_dir=".", jobs: int = 1) -> None:
    Path(output_dir).mkdir(parents=True, exist_ok=True)
    work = [(name, field, value, mode, str(output_dir)) for name, (field, value) in runs(mode).items()]
    if jobs <= 1:
        for w in work:
            _run_one(w)
    else:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            list(pool.map(_run_one, work))


# %%
def measure(path: Path) -> dict:
    """Frequency and amplitude of the run's first regime of large cycles (the first-mode shadowing
    cycles), how many it holds and when it ends (None: still going at the run's end).

    Not a spectrum of a fixed window: at 50,000 mW/cm^2 the default level leaves the large cycles for the
    third-mode state between 0.86 and 1.10 s, depending on the tolerance (doc/data/convergence.json), so
    a window of the run's second half mixes the two states in some runs and not in others; the first
    regime is one state in every run. Its frequency is 1 / the median period, its amplitude the mean of
    its last three cycles (:class:`ngslce.cycles.Regime`).
    """
    from ngslce.io import read_results
    from ngslce.summary import summarize

    res = read_results(path)
    ts = res["timeseries"]
    summary = summarize(path)
    regimes = [] if summary.verdict is None else list(summary.verdict.regimes)
    large = next((r for r in regimes if r.kind == "cycles" and r.cycles >= MIN_CYCLES), None)
    ends = large is not None and large is not regimes[-1]
    return {"dofs": int(res["model"]["attrs"]["dofs"]), "steps": int(ts["attrs"]["steps"]),
            "wall_s": float(res["model"]["attrs"]["wall_time_s"]),
            "frequency_hz": large.frequency if large is not None else math.nan,
            "amplitude_mm": 1e3 * large.amplitude if large is not None else math.nan,
            "cycles": large.cycles if large is not None else 0,
            "cycles_end_s": float(large.t_end) if ends else None}


def table(output_dir=".", mode="full") -> list[dict]:
    """One record per (knob, value) whose run exists, with errors against the knob's finest value."""
    out = []
    for knob, (field, values) in MODES[mode]["knobs"].items():
        found = {}
        for value in values:
            path = Path(output_dir) / f"{run_name(mode, field, value)}.h5"
            if _status(path) == "completed":
                found[value] = measure(path) | {"load_average": _load(path)}
        if values[-1] not in found:
            continue
        ref = found[values[-1]]
        for value, m in found.items():
            out.append({"knob": knob, "field": field, "value": value, **m,
                        "frequency_error": abs(m["frequency_hz"] / ref["frequency_hz"] - 1),
                        "amplitude_error": abs(m["amplitude_mm"] / ref["amplitude_mm"] - 1)})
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
    """The records as the table doc/accuracy_cost.md includes (errors against the knob's finest value)."""
    lines = ["| knob | value | dofs | steps | wall (s) | load | frequency (Hz) | error | amplitude (mm) | error "
             "| large cycles | they end (s) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        load = "-" if r.get("load_average") is None else f"{r['load_average']:.1f}"
        lines.append(f"| {r['knob']} | {r['value']:g} | {r['dofs']} | {r['steps']} | {r['wall_s']:.0f} | {load} | "
                     f"{_fmt(r['frequency_hz'], '.3f')} | {_fmt(r['frequency_error'], '.2%')} | "
                     f"{_fmt(r['amplitude_mm'], '.3f')} | {_fmt(r['amplitude_error'], '.1%')} | "
                     f"{r['cycles']} | {_fmt(r['cycles_end_s'], '.3f')} |")
    return "\n".join(lines) + "\n"


def _fmt(value, spec: str) -> str:
    return "-" if value is None or (isinstance(value, float) and not math.isfinite(value)) else format(value, spec)


def plot(output_dir=".", mode="full") -> Path:
    """Error in frequency (left) and amplitude (right) against wall time, one line per knob."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = table(output_dir, mode)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for knob in MODES[mode]["knobs"]:
        pts = [r for r in rows if r["knob"] == knob and r["frequency_error"] > 0]
        for ax, key in zip(axes, ("frequency_error", "amplitude_error")):
            ax.loglog([r["wall_s"] for r in pts], [max(r[key], 1e-6) for r in pts], "o-", label=knob)
    for ax, what in zip(axes, ("frequency", "amplitude")):
        ax.set_xlabel("wall time (s)")
        ax.set_ylabel(f"relative error of the {what}")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    out = Path(output_dir) / "accuracy_cost.png"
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
    print(plot(args.output_dir, mode))
