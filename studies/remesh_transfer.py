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
# (ngslce.remesh). A remesh happens at an instant and should change the rest of the run by a spatial
# error only. On the strongly driven Fig. 5 case, one remesh moved the following large first-mode cycles
# by +4 % in frequency and +8 % in amplitude (doc/accuracy_cost.md, before 2026-12-22). Two things were
# found: the water was sampled on the old mesh straightened at its vertices (it lost 2.8 % of its kinetic
# energy), and -- the cause of the shift -- Stokes' inertia followed the mesh points (ngslce.physics.fluid),
# so a remesh, which changes how the mesh moves, changed the model. This study measures both, on the
# 12-elements-along mesh at 50,000 mW/cm^2: (1) at the step where min det of the ALE map first falls
# below 0.3 (or at 0.12 s), the water's kinetic energy, momentum and divergence before and after the
# remesh, for the transfer as it is (sampled in the old mesh's curved, deformed geometry and projected
# in L2: ngslce.water_transfer) and for the former one (rebuilt here: the straightened copy's fields
# set onto the new water); (2) the same run remeshed by hand at 0.06 s against itself unremeshed to
# 0.25 s: the tip's largest difference, against the range it sweeps.
#
# **How.** The scene is accuracy_cost.py's (one knob changed: 12 elements along), run with remeshing
# off until min det < 0.3 (the default threshold), then `remesh_model`. The integrals are over the
# water's current configuration, int |v|^2 det(I + grad d) dx and int v det(I + grad d) dx (internal
# units: mm, ms; only ratios are quoted). Modes: "full" and "ci" (the coarse CI mesh, a few ms: the
# mesh is hardly deformed then, it exercises the script).
#
# **Result.** doc/status.md (the Stokes inertia section), from doc/data/remesh_transfer.json.
#
# **Cost (measured).** "full" ~8 min of one core (the 93 ms before the remesh), the invariance
# pair ~5 min on the two cores; "ci" ~2 min.
# Run: `python studies/remesh_transfer.py [--ci]`.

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
MODES = {"full": {"changes": {"mesh.beam_elements_along": 12}, "longest": 0.12, "chunk": 1e-3},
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
#: s: the forced remesh of :func:`remesh_invariance` and the end of its comparison
INVARIANCE = {"full": (0.06, 0.25), "ci": (2e-3, 4e-3)}


def tip_history(mode: str, remesh_at: float | None) -> np.ndarray:
    """(time s, tip x, tip y mm) after every step to the mode's end, remeshed by hand at ``remesh_at``."""
    import ngsolve as ng
    from ngslce.driver import advance, remesh_solver
    from ngslce.simulation import Model
    from ngslce.transient import TransientSolver

    start, end = INVARIANCE[mode]
    solver = TransientSolver(Model(scene(mode)))
    rows = []

    def observe(s, _record):
        rows.append((1e-3 * s.history.time, *s.model.tip_displacement()))

    with ng.TaskManager():
        solver.initialize()
        solver = advance(solver, start * 1e3, observer=observe)
        if remesh_at is not None:
            solver = remesh_solver(solver)
        solver = advance(solver, end * 1e3, observer=observe)
    return np.array(rows)


def remesh_invariance(mode="full", jobs: int = 2) -> dict:
    """The same run remeshed by hand at the mode's start time and not at all (on ``jobs`` processes):
    the tip's largest difference after the remesh, against the range it sweeps there (mm)."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    start, end = INVARIANCE[mode]
    if jobs <= 1:
        plain, remeshed = tip_history(mode, None), tip_history(mode, start)
    else:
        # spawned, not forked: the parent has run NGSolve's task manager (measure()), and forked children
        # of a threaded parent hung before their first step (seen: both at 0 s of CPU for 20 min)
        with ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
            plain, remeshed = pool.map(tip_history, [mode, mode], [None, start])
    t = np.linspace(start, end, 200)
    track = lambda h: np.column_stack([np.interp(t, h[:, 0], h[:, c]) for c in (1, 2)])  # noqa: E731
    difference = np.linalg.norm(track(remeshed) - track(plain), axis=1)
    sweep = np.ptp(track(plain), axis=0)
    return {"remesh_at_s": start, "until_s": end, "max_tip_difference_mm": float(difference.max()),
            "tip_difference_at_end_mm": float(difference[-1]), "tip_range_mm": [float(x) for x in sweep]}


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description="the water's energy and momentum across a remesh")
    parser.add_argument("--ci", action="store_true")
    args = parser.parse_args()
    result = measure("ci" if args.ci else "full")
    result["invariance"] = remesh_invariance("ci" if args.ci else "full")
    print(json.dumps(result, indent=1))
    if not args.ci:
        (DOC_DATA / "remesh_transfer.json").write_text(json.dumps(result, indent=1) + "\n")
