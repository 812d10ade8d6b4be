"""Quadrature audit: what each physics' extra integration order costs, and what lowering it changes.

Every nonlinear integrand of the monolithic system is integrated with a rule of the form's polynomial
degree plus a ``bonus``: the fluid (J, F^-1 and the convective term; ``Fluid.bonus_intorder``), the
mesh equation (the Yeoh energy with J^-2/3 and 1/area; ``MeshMotion.bonus_intorder``), the beam's
momentum balance (the stress and lambda(T); ``Elasticity.bonus_intorder``) and the light source
(Q decays over d_r = 5 um, a fraction of the face elements; ``Heat.source_bonus_intorder``).

What it does: the demo scene (quick mesh, 7.2k dofs, 35,000 mW/cm^2, the Korpas law) integrated with
fixed steps of ``--dt`` from rest for ``--steps`` steps (the beam bends and the water moves) for each
setting of :data:`SETTINGS`, each in a fresh process with that bonus set on the class: a reference with
generous bonuses, the shipped bonuses, and each bonus lowered in turn. For each it prints the median
time of one residual evaluation and of one Jacobian assembly, and the tip's distance to the reference's
at the end, relative to the tip and in units of the step-size control's tolerance on d
(``time.tolerance * (scale_d + |tip|)``), and the relative change of the heat the light has put into
the beam (the integral of T - T_0). A bonus is safe to lower
where that distance stays well below the shipped setting's own distance to the reference and far below
one tolerance unit.

Time it on a quiet machine (the residual and Jacobian times are the point): a second heavy process on
the 2 cores distorts them.

Cost: ~1 min per setting, ~10 min for all.

Run::

    python studies/benchmarks/integration_orders.py [--steps 40] [--dt 5e-4] [--settings a,b] [--json]

``--json`` writes doc/data/integration_orders.json. Last line: ``lowest safe bonuses: ... residual
<X>x, Jacobian <Y>x faster than shipped, tip <Z> tolerance units from the reference``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import multiprocessing
import os
import statistics
import time
import timeit
from importlib import resources
from pathlib import Path

JSON_PATH = Path(__file__).resolve().parents[2] / "doc" / "data" / "integration_orders.json"
#: the knobs: where each bonus lives (module, class, attribute)
KNOBS = {"fluid": ("ngslce.physics.fluid", "Fluid", "bonus_intorder"),
         "mesh_motion": ("ngslce.physics.mesh_motion", "MeshMotion", "bonus_intorder"),
         "elasticity": ("ngslce.physics.elasticity", "Elasticity", "bonus_intorder"),
         "source": ("ngslce.physics.heat", "Heat", "source_bonus_intorder")}
#: generous bonuses: the reference every setting is measured against
REFERENCE = {"fluid": 5, "mesh_motion": 5, "elasticity": 4, "source": 14}
SETTINGS = {"reference": REFERENCE, "shipped": {},
            "fluid 1": {"fluid": 1}, "fluid 0": {"fluid": 0},
            "mesh motion 1": {"mesh_motion": 1}, "mesh motion 0": {"mesh_motion": 0},
            "elasticity 0": {"elasticity": 0},
            "source 4": {"source": 4}, "source 2": {"source": 2},
            "all lowered": {"fluid": 0, "mesh_motion": 0, "elasticity": 0, "source": 4}}
INTENSITY = 3.5e5  # W/m^2: the demo's, on the Korpas law


def _set_bonuses(bonuses: dict) -> dict:
    """Set the bonuses on their classes; returns every knob's value in force."""
    import importlib

    in_force = {}
    for knob, (module, cls, attr) in KNOBS.items():
        klass = getattr(importlib.import_module(module), cls)
        if knob in bonuses:
            setattr(klass, attr, bonuses[knob])
        in_force[knob] = getattr(klass, attr)
    return in_force


def _median(action, repeats: int) -> float:
    """Median wall time (s) of one call of ``action`` over ``repeats`` calls."""
    return statistics.median(timeit.repeat(action, number=1, repeat=repeats))


def measure(name: str, steps: int, dt: float) -> dict:
    """One setting, in this (fresh) process: times (s) and the end state."""
    import ngsolve as ng

    from ngslce.geometry.regions import BEAM
    from ngslce.scene import load_scene
    from ngslce.simulation import Model
    from ngslce.threads import hold_library_threads
    from ngslce.transient import TransientSolver

    in_force = _set_bonuses(SETTINGS[name])
    base = load_scene(resources.files("ngslce") / "data" / "demo.toml")
    base = base.with_stretch_law(kind="korpas-fit", temperature_scale=1.0)
    scene = base.replace(light=dataclasses.replace(base.light, peak_intensity=INTENSITY),
                         time=dataclasses.replace(base.time, adaptive=False, dt_initial=dt, dt_max=dt),
                         solver=dataclasses.replace(base.solver, threads=1))
    ng.SetNumThreads(1)
    hold_library_threads(1)
    with ng.TaskManager():
        model = Model(scene)
        solver = TransientSolver(model)
        solver.initialize()
        t0 = time.perf_counter()
        for _ in range(steps):
            solver.step()
        wall = time.perf_counter() - t0
        newton, u = solver.newton, model.state.vec
        res = u.CreateVector()
        residual = _median(lambda: newton.form.Apply(u, res), 15)
        jacobian = _median(lambda: newton.form.AssembleLinearization(u), 5)
        # the heat the light has put into the beam: integral of T - T_0 over the beam (K mm^2)
        T = model.product.component(model.state, "T")
        heat = ng.Integrate(T - scene.heat.initial_temperature, model.mesh, order=2 * scene.mesh.solid_order + 14,
                            definedon=model.mesh.Materials(BEAM))
        return {"setting": name, "bonuses": in_force, "dofs": model.product.space.ndof, "steps": steps,
                "dt_s": dt, "wall_s": wall, "residual_s": residual, "jacobian_s": jacobian,
                "tip_mm": list(model.tip_displacement()), "scale_d_mm": float(solver.scales["d"]),
                "tolerance": scene.time.tolerance, "heat_content": float(heat)}


def _child(args):
    return measure(*args)


def run(names, steps: int, dt: float) -> list[dict]:
    """Each setting in its own spawned process (the bonuses are class attributes read at set-up)."""
    ctx = multiprocessing.get_context("spawn")
    records = []
    for name in names:
        with ctx.Pool(1) as pool:
            records.append(pool.apply(_child, ((name, steps, dt),)))
        print(f"  {name}: {records[-1]['bonuses']} done", flush=True)
    return records


def compare(records: list[dict]) -> list[dict]:
    """Each record with its distance to the reference and its speed-up over the shipped setting."""
    import numpy as np

    ref = next(r for r in records if r["setting"] == "reference")
    shipped = next(r for r in records if r["setting"] == "shipped")
    tip_ref = np.array(ref["tip_mm"])
    size = float(np.linalg.norm(tip_ref))
    unit = ref["tolerance"] * (ref["scale_d_mm"] + size)
    out = []
    for r in records:
        diff = float(np.linalg.norm(np.array(r["tip_mm"]) - tip_ref))
        out.append(r | {"tip_error_rel": diff / size, "tip_error_tolerance_units": diff / unit,
                        "heat_error_rel": abs(r["heat_content"] / ref["heat_content"] - 1),
                        "residual_speedup": shipped["residual_s"] / r["residual_s"],
                        "jacobian_speedup": shipped["jacobian_s"] / r["jacobian_s"]})
    return out


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=40)
    parser.add_argument("--dt", type=float, default=5e-4, help="fixed step (s)")
    parser.add_argument("--settings", default=",".join(SETTINGS), help=f"of {', '.join(SETTINGS)}")
    parser.add_argument("--json", action="store_true", help=f"write {JSON_PATH}")
    args = parser.parse_args(argv)
    names = args.settings.split(",")
    for required in ("shipped", "reference"):
        if required not in names:
            names.insert(0, required)
    load_before = os.getloadavg()[0]
    rows = compare(run(names, args.steps, args.dt))
    print(f"\n{'setting':>14} {'residual':>10} {'Jacobian':>10} {'x res':>6} {'x Jac':>6} "
          f"{'tip error':>10} {'tol units':>10} {'heat err':>10}")
    for r in rows:
        print(f"{r['setting']:>14} {1e3 * r['residual_s']:7.2f} ms {1e3 * r['jacobian_s']:7.2f} ms "
              f"{r['residual_speedup']:5.2f}x {r['jacobian_speedup']:5.2f}x {r['tip_error_rel']:10.2e} "
              f"{r['tip_error_tolerance_units']:10.2e} {r['heat_error_rel']:10.2e}")
    shipped = next(r for r in rows if r["setting"] == "shipped")
    # safe: no further from the reference than the shipped setting is, and below 1 % of a tolerance unit
    bound = max(shipped["tip_error_tolerance_units"], 1e-2)
    safe = [r for r in rows if r["setting"] not in ("reference", "shipped")
            and r["tip_error_tolerance_units"] <= bound]
    if args.json:
        from ngslce.io import git_commit

        JSON_PATH.write_text(json.dumps({"source": "studies/benchmarks/integration_orders.py",
                                         "commit": git_commit(), "load_average_start_end":
                                         [load_before, os.getloadavg()[0]], "records": rows}, indent=1) + "\n")
        print(f"wrote {JSON_PATH}")
    print("safe to lower (tip within " + f"{bound:.1e} tolerance units of the reference): " +
          (", ".join(f"{r['setting']} (residual {r['residual_speedup']:.2f}x, Jacobian "
                     f"{r['jacobian_speedup']:.2f}x)" for r in safe) or "none"))


if __name__ == "__main__":
    main()
