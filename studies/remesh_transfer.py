# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # What a remesh does to the water at the instant it is made
#
# **What it shows.** When the ALE map degrades the water is meshed anew and its fields carried over
# (ngslce.remesh). A remesh happens once in a run, at an instant, and it changes the answer for the rest
# of the run: on the strongly driven Fig. 5 case the large first-mode cycles after one remesh ran 4 %
# faster and 8 % larger than without it (doc/accuracy_cost.md) when the water was sampled on the old mesh
# straightened at its vertices. This study makes the remesh of that run -- the 12-elements-along mesh
# at 50,000 mW/cm^2, at the step where min det of the ALE map first falls below 0.3 -- and measures the
# water's kinetic energy, momentum and divergence before and after, for the transfer as it is
# (sampled in the old mesh's curved, deformed geometry and projected in L2: ngslce.water_transfer) and
# for the former one (rebuilt here: the straightened copy's fields set onto the new water).
#
# **How.** The scene is accuracy_cost.py's (one knob changed: 12 elements along), run with remeshing
# off until min det < 0.3 (the default threshold), then `remesh_model`. The integrals are over the
# water's current configuration, int |v|^2 det(I + grad d) dx and int v det(I + grad d) dx (internal
# units: mm, ms; only ratios are quoted). Modes: "full" and "ci" (the coarse CI mesh, a few ms: the
# mesh is hardly deformed then, it exercises the script).
#
# **Result.** doc/accuracy_cost.md (the remesh paragraph), from doc/data/remesh_transfer.json.
#
# With ``--runs DIR`` it also makes (or reads) three of accuracy_cost.py's 1 s runs -- the default level,
# the 12-along mesh remeshed and not remeshed -- and records their first regime of large cycles
# (accuracy_cost.measure): whether a remesh moves them.
#
# **Cost (measured).** "full" ~8 min of one core (the 93 ms before the remesh), with ``--runs`` some
# 12 min more on the two cores; "ci" ~1 min.
# Run: `python studies/remesh_transfer.py [--ci] [--runs DIR]`.

# %%
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import accuracy_cost  # noqa: E402  (the scene of the measurement whose remesh this is)

DOC_DATA = Path(__file__).resolve().parents[1] / "doc" / "data"
#: min det of the ALE map at which the run remeshes (mesh_motion.remesh_min_det's default)
THRESHOLD = 0.3
MODES = {"full": {"changes": {"mesh.beam_elements_along": 12}, "longest": 0.3, "chunk": 1e-3},
         "ci": {"changes": {}, "longest": 2e-3, "chunk": 2e-3}}


def scene(mode="full"):
    """accuracy_cost.py's scene of the mode with remeshing off (the study remeshes by hand)."""
    s = accuracy_cost._scene(mode, MODES[mode]["changes"])
    return s.replace(mesh_motion=dataclasses.replace(s.mesh_motion, remesh_min_det=0.0))


def water_integrals(model, state=None) -> dict:
    """Kinetic energy (int |v|^2 J), momentum (int v J) and the divergence's L2 norm over the water."""
    import ngsolve as ng
    from ngslce.geometry.regions import FLUID

    gf = model.state if state is None else state
    v, d = model.product.component(gf, "v"), model.product.component(model.state, "d")
    F = ng.Id(2) + ng.Grad(d)
    J = ng.Det(F)
    div = ng.Trace(ng.Grad(v) * ng.Inv(F))
    integral = lambda cf: ng.Integrate(cf * ng.dx(FLUID), model.mesh)  # noqa: E731
    return {"kinetic": float(integral(J * ng.InnerProduct(v, v))),
            "momentum": [float(integral(J * v[i])) for i in range(2)],
            "divergence": float(integral(J * div * div)) ** 0.5}


def former_transfer(old, new, transfer):
    """The state as the transfer before 2026-12-22 carried it: the water's fields set (ngsolve's Set)
    from the old mesh straightened at its current vertices, the beam's dofs copied, the walls' zero."""
    import ngsolve as ng
    from ngslce.geometry.regions import FLUID

    moved = ng.GridFunction(transfer.moved_product.space)
    moved.vec.data = old.state.vec
    out = ng.GridFunction(new.product.space)
    out.vec.data = new.state.vec  # the relaxed d, the beam's copies
    for name in transfer.water:
        if name != "d":
            new.product.component(out, name).Set(transfer.moved_product.component(moved, name),
                                                 definedon=new.mesh.Materials(FLUID))
    data = out.vec.FV().NumPy()
    data[transfer.fixed_water] = 0.0
    data[transfer.new_idx] = old.state.vec.FV().NumPy()[transfer.old_idx]
    return out


def measure(mode="full") -> dict:
    import ngsolve as ng
    from ngslce.driver import advance
    from ngslce.remesh import remesh_model
    from ngslce.simulation import Model
    from ngslce.transient import TransientSolver

    setup = MODES[mode]
    solver = TransientSolver(Model(scene(mode)))
    with ng.TaskManager():
        solver.initialize()
        while solver.model.mesh_min_det() >= THRESHOLD and solver.history.time < setup["longest"] * 1e3:
            solver = advance(solver, solver.history.time + setup["chunk"] * 1e3)
        old = solver.model
        before = water_integrals(old)
        new, transfer, seconds = remesh_model(old)
        curved = water_integrals(new)
        straightened = water_integrals(new, former_transfer(old, new, transfer))
    speed = np.hypot(*before["momentum"])

    def change(after):
        return {"kinetic": after["kinetic"] / before["kinetic"] - 1,
                "momentum_x": after["momentum"][0] / before["momentum"][0] - 1,
                "momentum_y": after["momentum"][1] / before["momentum"][1] - 1,
                "momentum_change_of_its_magnitude": float(np.hypot(*np.subtract(after["momentum"],
                                                                                  before["momentum"])) / speed),
                "divergence": after["divergence"] / before["divergence"] - 1}

    return {"mode": mode, "time_s": solver.history.time * 1e-3, "min_det_before": old.mesh_min_det(),
            "min_det_after": new.mesh_min_det(), "dofs_before": old.product.space.ndof,
            "dofs_after": new.product.space.ndof, "seconds": seconds,
            "located_fraction": float(np.mean(transfer.placed[2])), "before": before, "curved": curved,
            "straightened": straightened, "change_curved": change(curved),
            "change_straightened": change(straightened)}


# %%
#: accuracy_cost.py's runs that tell a remesh's effect on the large cycles (1 s each): the default level,
#: the 12-along mesh remeshed (min det below 0.3) and not (remesh_min_det 0.1)
RUNS = ["default", "beam_elements_along=12", "beam_elements_along=12,remesh_min_det=0.1"]


def run_cycles(output_dir, jobs: int = 2) -> list[dict]:
    """Make the :data:`RUNS` that ``output_dir`` lacks (accuracy_cost's own runner: skipped when
    complete, resumed when interrupted) and measure each one's first regime of large cycles."""
    from concurrent.futures import ProcessPoolExecutor

    Path(output_dir).mkdir(parents=True, exist_ok=True)
    every = accuracy_cost.runs("full")
    work = [(name, every[name], "full", str(output_dir)) for name in RUNS]
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        paths = list(pool.map(accuracy_cost._run_one, work))
    rows = []
    for name, path in zip(RUNS, paths):
        m = accuracy_cost.measure(Path(path))
        rows.append({"run": name, **{k: m[k] for k in ("dofs", "steps", "wall_s", "frequency_hz", "amplitude_mm",
                                                        "cycles", "cycles_end_s", "remesh_times_s")}})
    return rows


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description="the water's energy and momentum across a remesh")
    parser.add_argument("--ci", action="store_true")
    parser.add_argument("--runs", metavar="DIR", help="also the 1 s runs of RUNS in DIR (made if missing, "
                        "two at a time): the large cycles with and without a remesh")
    args = parser.parse_args()
    result = measure("ci" if args.ci else "full")
    if args.runs and not args.ci:
        result["runs"] = run_cycles(args.runs)
    print(json.dumps(result, indent=1))
    if not args.ci:
        (DOC_DATA / "remesh_transfer.json").write_text(json.dumps(result, indent=1) + "\n")
