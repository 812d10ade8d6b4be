# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # The fast small motion at the light axis ("chatter"): a limit cycle of the model, or of the integrator?
#
# **What it shows.** Near the onset of self-oscillation the shadowing cycles of the Fig. 5 family can
# give way to a fast, small motion of the tip at the edge of its own shadow. An earlier run found it at
# ~30 Hz with time tolerance 1e-3 and at ~88 Hz with 2.5e-4, a frequency that seemed to follow the step
# size (the signature of a delay in the feedback: the shadow was then lagged by one step). This study
# continues the end state of a run for 0.3 s with *fixed* steps of 0.2, 0.1 and 0.05 ms, with the shadow
# inside the step and with the lagged one, and reports the motion's frequency, amplitude and bending
# mode (from the outline at every step). If they do not move as dt shrinks four-fold and do not depend
# on the coupling, the motion is a limit cycle of the discretised-in-space model.
#
# **How.** `run(results, ...)` restores the checkpoint of a finished results file (the convergence
# study's, studies/convergence_self_oscillation.py) into a model of the same scene with other time
# settings, steps with ngslce.driver.advance and records the tip, the absorbed power and the outline at
# every step into an ``.npz`` per probe; `table()` reads only those files. Modes: "full" (the three dt,
# both couplings, 0.3 s), "ci" (one dt, 2 ms, exercises the script).
#
# **Result.** doc/convergence.md (the chatter section), from doc/data/chatter.json.
#
# **Cost (measured).** Per 0.3 s probe on the quick mesh, one core: 4, 8 and 16 min at dt = 0.2, 0.1 and
# 0.05 ms (2026-12-22, three runs sharing the 2-core machine); ~1.5-4 min at 0.1 ms on a quieter one.
# Run: `python studies/chatter_probes.py RESULTS.h5 [--ci] [-o DIR]`.

# %%
from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path

import numpy as np

DOC_DATA = Path(__file__).resolve().parents[1] / "doc" / "data"
STEPS = (2e-4, 1e-4, 5e-5)  # s
COUPLINGS = ("in-step", "lagged")
MODES = {"full": {"steps": STEPS, "couplings": COUPLINGS, "duration": 0.3},
         "ci": {"steps": (1e-4,), "couplings": ("in-step",), "duration": 2e-3}}


def probe_name(dt: float, coupling: str) -> str:
    return f"probe_dt{dt:g}_{coupling}"


def run_probe(results, dt: float, coupling: str, duration: float, output_dir=".", base=None) -> Path:
    """Continue ``results``'s checkpoint for ``duration`` s with fixed steps ``dt`` (s). ``base``: the
    scene that wrote ``results`` (default: the file's own /scene text), checked against the file."""
    import json

    import h5py
    import ngsolve as ng

    from ngslce.io import scene_json

    from ngslce.diagnostics import Probes
    from ngslce.driver import advance
    from ngslce.remesh import remeshed_from_checkpoint
    from ngslce.scene import loads_scene
    from ngslce.simulation import Model
    from ngslce.transient import TransientSolver

    with h5py.File(results, "r") as f:
        text = f["scene"][()]
        resolved = f["scene_resolved"][()]
        # the checkpoint as stored: the probe runs the same scene with other time settings, which a
        # restart (ngslce.io.read_checkpoint) rightly refuses
        checkpoint = {k: v[()] for k, v in f["checkpoint"].items()}
    if base is None:
        base = loads_scene(text.decode() if isinstance(text, bytes) else text)
    stored = json.loads(resolved.decode() if isinstance(resolved, bytes) else resolved)
    mine = json.loads(scene_json(base))
    for table in ("geometry", "mesh", "solid", "heat", "light", "fluid"):
        if stored.get(table) != mine.get(table):
            raise ValueError(f"{results}: the scene given for the probe differs from the file's in [{table}]")
    scene = base.replace(time=dataclasses.replace(base.time, adaptive=False, dt_initial=dt, dt_min=dt / 8,
                                                  dt_max=max(dt, base.time.dt_max)),
                         light=dataclasses.replace(base.light, shadow_coupling=coupling),
                         solver=dataclasses.replace(base.solver, threads=1))
    out = Path(output_dir) / f"{probe_name(dt, coupling)}.npz"
    ng.SetNumThreads(1)
    with ng.TaskManager():
        model = Model(scene, remeshed=remeshed_from_checkpoint(scene, checkpoint))
        solver = TransientSolver(model)
        solver.restore(checkpoint)
        solver.dt = dt * 1e3
        probes = Probes(model)
        rows, outlines = [], []

        def observer(s, record):
            row = probes.record()
            rows.append([s.time * 1e-3, *row["tip_displacement"], row["absorbed_power"]])
            outlines.append(probes.outline())

        start = solver.time
        solver = advance(solver, start + duration * 1e3, observer)
    grid = model.grid
    np.savez(out, series=np.array(rows), outlines=np.array(outlines), outline_reference=probes.outline_reference * 1e-3,
             beam_x1=grid.x1 * 1e-3, beam_x2=grid.x2 * 1e-3, dt=dt, coupling=coupling, start=start * 1e-3)
    return out


def run(results, mode="full", output_dir=".", base=None) -> list[Path]:
    """Every probe of the mode (skipping those whose file exists); ``base`` as for :func:`run_probe`."""
    m = MODES[mode]
    Path(output_dir).mkdir(parents=True, exist_ok=True)
    out = []
    for coupling in m["couplings"]:
        for dt in m["steps"]:
            path = Path(output_dir) / f"{probe_name(dt, coupling)}.npz"
            out.append(path if path.exists() else run_probe(results, dt, coupling, m["duration"], output_dir, base))
    return out


# %%
def analyse(path, settle: float = 0.1) -> dict:
    """Frequency, amplitude (vertical tip motion) and bending mode of a probe after ``settle`` s."""
    from ngslce.analysis import dominant_frequencies
    from ngslce.modeshape import classify_mode
    from ngslce.summary import centre_line_angles

    data = np.load(path)
    t, y = data["series"][:, 0], data["series"][:, 2]
    keep = t >= t[0] + settle
    if keep.sum() < 16:
        keep = np.ones_like(t, dtype=bool)
    peaks = dominant_frequencies(t[keep], y[keep], discard_fraction=0.0)
    res = {"mesh": {"beam_x1": data["beam_x1"], "beam_x2": data["beam_x2"],
                    "outline_reference": data["outline_reference"]},
           "snapshots": {"outline": data["outlines"][keep]}}
    s, theta = centre_line_angles(res)
    mode = classify_mode(s, theta, quantity="angle")
    return {"dt_s": float(data["dt"]), "coupling": str(data["coupling"]), "start_s": float(data["start"]),
            "frequency_hz": float(peaks.frequencies[0]) if peaks.frequencies.size else None,
            "amplitude_mm": 1e3 * float(peaks.amplitudes[0]) if peaks.amplitudes.size else None,
            "mode": int(mode.mode), "mode_share": float(mode.shares[mode.mode - 1]),
            "power_min_w_per_m": float(data["series"][keep, 3].min()),
            "power_max_w_per_m": float(data["series"][keep, 3].max())}


def table(output_dir=".", mode="full") -> list[dict]:
    m = MODES[mode]
    paths = [Path(output_dir) / f"{probe_name(dt, c)}.npz" for c in m["couplings"] for dt in m["steps"]]
    settle = 0.1 if mode == "full" else 0.0
    return [analyse(p, settle) for p in paths if p.exists()]


def write_json(output_dir=".", results="", path=None) -> Path:
    """doc/data/chatter.json: the probes, and the scene and commit of the run they continue."""
    import h5py

    path = Path(path) if path is not None else DOC_DATA / "chatter.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    with h5py.File(results, "r") as f:
        text = f["scene"][()]
        source = {"file": Path(results).name, "scene": text.decode() if isinstance(text, bytes) else text,
                  "git_commit": str(f.attrs.get("git_commit", "")), "status": str(f.attrs.get("status", ""))}
    rows = table(output_dir)
    path.write_text(json.dumps({"from": source, "probes": rows}, indent=1) + "\n")
    lines = ["| dt (ms) | shadow | frequency (Hz) | tip amplitude (mm) | mode (share) |", "|---|---|---|---|---|"]
    lines += [f"| {1e3 * r['dt_s']:g} | {r['coupling']} | {r['frequency_hz']:.3f} | {r['amplitude_mm']:.4f} | "
              f"{r['mode']} ({100 * r['mode_share']:.0f} %) |" for r in rows]
    path.with_name("chatter_table.md").write_text("\n".join(lines) + "\n")
    return path


# %%
if __name__ == "__main__":
    parser = argparse.ArgumentParser(description="chatter at the light axis: fixed-step probes")
    parser.add_argument("results", help="a finished results file whose end state is in the chatter")
    parser.add_argument("--ci", action="store_true")
    parser.add_argument("-o", "--output-dir", default="chatter_probes")
    args = parser.parse_args()
    mode = "ci" if args.ci else "full"
    run(args.results, mode, args.output_dir)
    for row in table(args.output_dir, mode):
        print(row)
    if mode == "full":
        print(write_json(args.output_dir, args.results))
