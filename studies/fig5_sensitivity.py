# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Fig. 5 sensitivity: what it takes our model to self-oscillate
#
# **What it shows.** The paper's Fig. 5 case (6 mm beam in water, 18,000 mW/cm^2) is *static* with our
# default lambda_par(T) law (a fit of Korpas et al. 2021, T_c = 105.1 C; doc/design.md §1): the clamp
# region reaches only ~76 C / 66 C (front / back), the beam settles with its tip at ~44 deg and never
# passes the light axis, so it is never shadowed. The paper's own law is unpublished. This study moves the
# law's transition temperature T_c by +-5 K (the question) and sweeps the peak intensity J_o to
# bracket the threshold of self-oscillation, all on the quick mesh. Output: one results file per case,
# a table (motion kind, frequency, amplitude, mode, whether the beam was shadowed, cost) and a figure
# with one panel per case: the tip's height against the light axis and the absorbed power.
#
# **How.** `run(quick=True, cases=...)` simulates the cases one after the other (never in parallel: the
# machine has 2 cores); every case is `studies/scenes/fig5.toml` with the Korpas law (`kind =
# "korpas-fit"`: this study is about that law; the scene ships the paper-calibrated one) and a few fields
# changed (`CASES`).
# `table()` and `plot()` read only the results files (`ngslce.summary.summarize` for the motion).
#
# **Cost (measured, 2 shared cores).** Quick mesh (12 beam elements along, fluid h_max 4 mm: 7.2k dofs,
# one thread), 2 s of physical time per case: 40-180 s for the static cases (dt reaches dt_max = 5 ms),
# 5-13 min for the oscillating ones (~0.7 ms steps while the shadow switches, 0.2-0.25 s per step); all
# ten cases ~45 min. Reference mesh (10.6k dofs): 0.4-0.8 s per step. Every case's numbers are in
# doc/results_paper.md. Run: `python studies/fig5_sensitivity.py [--full] [--case NAME ...] [-o DIR]`
# (the files are named by case only: give --full runs their own DIR).

# %%
from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import numpy as np

SCENE = Path(__file__).resolve().parent / "scenes" / "fig5.toml"
CELSIUS = 273.15

# name -> changes per scene table ("stretch_law" is solid.stretch_law); the base is fig5.toml
CASES = {
    "base": {},
    "tc100": {"stretch_law": {"transition_temperature": CELSIUS + 100.1}},
    "tc110": {"stretch_law": {"transition_temperature": CELSIUS + 110.1}},
    "tc90": {"stretch_law": {"transition_temperature": CELSIUS + 90.1}},
    "j2.5e5": {"light": {"peak_intensity": 2.5e5}},
    "j3.0e5": {"light": {"peak_intensity": 3.0e5}},
    "j3.5e5": {"light": {"peak_intensity": 3.5e5}},
    "j4.2e5": {"light": {"peak_intensity": 4.2e5}},
    "j5.0e5": {"light": {"peak_intensity": 5.0e5}},
    "tc80": {"stretch_law": {"transition_temperature": CELSIUS + 80.1}},
}


# %%
def variant(base, changes: dict, quick: bool = True, end_time: float | None = None):
    """``base`` with the Korpas law and the ``changes`` of a case; quick: the coarse mesh and one thread."""
    s = base.with_stretch_law(kind="korpas-fit", temperature_scale=1.0)
    for table, fields in changes.items():
        if table == "stretch_law":
            s = s.with_stretch_law(**fields)
        else:
            s = s.replace(**{table: dataclasses.replace(getattr(s, table), **fields)})
    if quick:
        s = s.replace(mesh=dataclasses.replace(s.mesh, beam_elements_along=12, fluid_h_max=4e-3),
                      solver=dataclasses.replace(s.solver, threads=1))
    if end_time is not None:
        s = s.replace(analysis=dataclasses.replace(s.analysis, end_time=end_time))
    return s


def scene(name: str, quick: bool = True, end_time: float | None = None):
    """The scene of case ``name`` (see ``CASES``)."""
    from ngslce.scene import load_scene

    return variant(load_scene(SCENE), CASES[name], quick, end_time).replace(name=f"fig5_{name}")


def results_path(name: str, output_dir=".") -> Path:
    return Path(output_dir) / f"fig5_{name}.h5"


def run(quick: bool = True, output_dir=".", cases=None, end_time: float | None = None) -> list[Path]:
    """Simulate the cases one after the other; returns the results files (a failed run keeps its file)."""
    from ngslce.run import RunFailed, run_scene

    paths = []
    for name in cases or CASES:
        path = results_path(name, output_dir)
        try:
            run_scene(scene(name, quick, end_time), path, progress=True)
        except RunFailed as err:
            print(f"{name}: {err}")
        paths.append(path)
    return paths


# %%
def shadow_episodes(res: dict, drop: float = 0.5, merge: float = 0.05) -> int:
    """How many times the absorbed power fell below ``1 - drop`` of its initial (unshadowed) value.

    The straight beam intercepts the whole light sheet, and tilting the lit face alone does not change
    the intercepted power while the face spans the sheet (J cos(theta) over the arclength is J over the
    projected height): a drop by half means the clamp region is shadowed. Drops starting within
    ``merge`` seconds of the previous one (a flicker of the shadow's edge) count once.
    """
    t, power = res["timeseries"]["time"], res["timeseries"]["absorbed_power"]
    dark = power < (1 - drop) * power[0]
    starts = t[1:][dark[1:] & ~dark[:-1]]
    count, last = 0, -np.inf
    for start in starts:
        if start - last > merge:
            count += 1
        last = start
    return count


def case_row(path) -> dict:
    """One table row from a results file (SI units; temperatures in C)."""
    from ngslce.io import read_results
    from ngslce.summary import summarize

    res = read_results(path)
    ts, attrs = res["timeseries"], res["timeseries"]["attrs"]
    sc = res["scene_resolved"]
    motion = summarize(path)
    late = ts["time"] >= 0.75 * ts["time"][-1]
    return {"case": Path(path).stem.removeprefix("fig5_"), "status": res["attrs"]["status"],
            "J_o (W/m^2)": sc["light"]["peak_intensity"],
            "T_c (C)": sc["solid"]["stretch_law"]["transition_temperature"] - CELSIUS,
            "dofs": res["model"]["attrs"]["dofs"], "t_end (s)": float(ts["time"][-1]),
            "steps": int(attrs.get("steps", len(ts["time"]) - 1)),
            "wall (s)": float(np.sum(ts["wall_time"])),
            "kind": motion.kind, "f (Hz)": motion.frequency, "amplitude (mm)": 1e3 * motion.amplitude,
            "mode": motion.mode, "shadow episodes": shadow_episodes(res),
            "T_front late (C)": float(ts["front_temperature"][late].mean() - CELSIUS),
            "T_back late (C)": float(ts["back_temperature"][late].mean() - CELSIUS),
            "k_s late (1/m)": float(ts["spontaneous_curvature"][late].mean()),
            "min tip y (mm)": 1e3 * float(ts["tip_position"][:, 1].min()),
            "min det": float(ts["mesh_min_det"].min())}


def table(paths) -> str:
    """A markdown table of the cases (rows from the results files)."""
    rows = [case_row(p) for p in paths if Path(p).exists()]
    if not rows:
        return "(no results)"
    keys = list(rows[0])

    def fmt(v):
        if isinstance(v, float):
            return f"{v:.4g}" if np.isfinite(v) else "-"
        return "-" if v is None else str(v)

    lines = ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    lines += ["| " + " | ".join(fmt(r[k]) for k in keys) + " |" for r in rows]
    return "\n".join(lines)


def plot(paths, output_dir=".") -> Path:
    """One panel per case: tip height with the light axis, and the absorbed power (right axis, relative
    to the unshadowed value); returns the PNG path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ngslce.io import read_results

    paths = [p for p in paths if Path(p).exists()]
    cols = 2
    rows = max(1, -(-len(paths) // cols))
    fig, axes = plt.subplots(rows, cols, figsize=(12, 2.2 * rows + 0.6), sharex=True, squeeze=False)
    for ax, path in zip(axes.flat, paths):
        res = read_results(path)
        ts, sc = res["timeseries"], res["scene_resolved"]
        ax.plot(ts["time"], 1e3 * ts["tip_position"][:, 1], lw=0.9, label="tip height")
        ax.axhline(1e3 * sc["light"]["center_height"], color="goldenrod", lw=0.8, ls="--", label="light axis")
        ax.set_ylabel("tip y (mm)")
        twin = ax.twinx()
        twin.plot(ts["time"], ts["absorbed_power"] / ts["absorbed_power"][0], color="0.5", lw=0.6)
        twin.set_ylim(-0.05, 1.1)  # 1: unshadowed, 0: the clamp region fully in the shadow
        twin.set_ylabel("P / P(0)", color="0.4")
        law = sc["solid"]["stretch_law"]["transition_temperature"] - CELSIUS
        ax.set_title(f"{Path(path).stem.removeprefix('fig5_')}: J_o = {sc['light']['peak_intensity']:.3g} W/m^2, "
                     f"T_c = {law:.1f} C", fontsize=8)
    for ax in axes.flat[len(paths):]:
        ax.set_visible(False)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    axes.flat[0].legend(fontsize=7, loc="upper right")
    fig.suptitle("Fig. 5 case: transition temperature and intensity sweep", fontsize=9)
    fig.tight_layout()
    out = Path(output_dir) / "fig5_sensitivity.png"
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


# %%
if __name__ == "__main__":
    parser = argparse.ArgumentParser(description="Fig. 5 case: T_c and J_o sensitivity")
    parser.add_argument("--full", action="store_true", help="the default (reference) mesh")
    parser.add_argument("--case", action="append", choices=sorted(CASES), help="run only these cases")
    parser.add_argument("--end-time", type=float, help="simulated time (s; default: the scene's 2 s)")
    parser.add_argument("--table-only", action="store_true", help="no runs: table and plot of existing files")
    parser.add_argument("-o", "--output-dir", default=".")
    args = parser.parse_args()
    names = args.case or list(CASES)
    if args.table_only:
        paths = [results_path(n, args.output_dir) for n in names]
    else:
        paths = run(quick=not args.full, output_dir=args.output_dir, cases=names, end_time=args.end_time)
    print(table(paths))
    print(plot(paths, args.output_dir))
