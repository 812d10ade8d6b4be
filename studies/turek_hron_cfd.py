"""Turek-Hron CFD1: drag and lift of the steady Re = 20 flow vs the published reference.

What it shows
    The fluid module (ngslce.physics.fluid, steady Navier-Stokes, Taylor-Hood P_k/P_k-1 on curved
    Netgen meshes graded towards the obstacle) reproduces the benchmark's drag 14.29 N/m and lift
    1.119 N/m (Turek & Hron 2006) on a few mesh levels and orders. For each level it prints the dofs,
    wall time, Newton iterations, and the forces from the variationally consistent residual
    (Babuska-Miller) and from the pointwise traction integral, with their relative errors. The residual
    forces converge faster; the lift is limited by the corner refinement of the bar, not the order.
    Relative errors below ~4e-4 are within the rounding of the four-digit reference.

Cost
    About 1 minute on 2 cores for the default levels (largest 63k dofs); ``--quick`` runs the two
    cheapest levels in about 10 s; ``--fine`` adds a P4 level (about 2 more minutes).

How to run
    /tmp/venv/bin/python studies/turek_hron_cfd.py [--quick | --fine] [--threads N]
"""

from __future__ import annotations

import argparse
import time

import ngsolve as ng

from ngslce import units
from ngslce.geometry.turek_hron import (FLUID_DENSITY, FLUID_VISCOSITY, OBSTACLE, REFERENCE, inflow_velocity,
                                        turek_hron_mesh)
from ngslce.physics.fluid import Fluid, reaction_force, steady_flow, traction_force

#: (order, h_obstacle, h_corner, h_max) in m
LEVELS = [(2, 0.01, 0.01, 0.05), (2, 0.005, 0.001, 0.04), (3, 0.01, 0.01, 0.05), (3, 0.005, 0.001, 0.04),
          (3, 0.0025, 0.0005, 0.03)]
FINE = [(4, 0.0025, 0.0005, 0.03)]


def run_level(order, h_obstacle, h_corner, h_max, benchmark="CFD1"):
    """One steady solve; returns a dict of sizes, times and forces (N/m)."""
    ref = REFERENCE[benchmark]
    t0 = time.perf_counter()
    mesh = turek_hron_mesh(h_max=h_max, h_obstacle=h_obstacle, h_corner=h_corner, order=order)
    t_mesh = time.perf_counter() - t0
    fluid = Fluid(units.to_internal(FLUID_DENSITY, "density"), units.to_internal(FLUID_VISCOSITY, "viscosity"),
                  model="navier-stokes", order=order, wall=("inlet", "wall") + OBSTACLE, outlet="outlet")
    t0 = time.perf_counter()
    flow = steady_flow(fluid, mesh, {"inlet": inflow_velocity(ref["mean_velocity"])})
    t_solve = time.perf_counter() - t0
    boundaries = "|".join(OBSTACLE)
    si = lambda f: [units.to_si(c, "force_per_length") for c in f]  # noqa: E731
    drag, lift = si(reaction_force(flow.form, flow.state, flow.product, boundaries))
    t_drag, t_lift = si(traction_force(mesh, flow.product.component(flow.state, "v"),
                                       flow.product.component(flow.state, "pf"), fluid.viscosity, boundaries))
    return {"order": order, "h": (h_obstacle, h_corner, h_max), "elements": mesh.ne,
            "dofs": flow.product.space.ndof, "newton": flow.stats.iterations, "t_mesh": t_mesh,
            "t_solve": t_solve, "drag": drag, "lift": lift, "t_drag": t_drag, "t_lift": t_lift}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="only the two cheapest levels")
    parser.add_argument("--fine", action="store_true", help="add a P4 level")
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args(argv)
    ng.SetNumThreads(args.threads)
    levels = LEVELS[:1] + LEVELS[2:3] if args.quick else LEVELS + (FINE if args.fine else [])
    ref = REFERENCE["CFD1"]
    print(f"Turek-Hron CFD1, reference drag {ref['drag']} N/m, lift {ref['lift']} N/m; "
          f"linear solver via resolve_solver('auto'), {args.threads} threads")
    print(f"{'k':>2} {'h obst/corner/max mm':>21} {'elems':>6} {'dofs':>7} {'its':>3} {'time s':>7} "
          f"{'drag':>9} {'err':>9} {'lift':>8} {'err':>9} | {'tr. drag':>9} {'err':>9} {'tr. lift':>8} {'err':>9}")
    for level in levels:
        with ng.TaskManager():
            r = run_level(*level)
        h = "/".join(f"{units.to_internal(v, 'length'):g}" for v in r["h"])
        err = lambda value, key: value / ref[key] - 1  # noqa: E731
        print(f"{r['order']:>2} {h:>21} {r['elements']:>6} {r['dofs']:>7} {r['newton']:>3} "
              f"{r['t_mesh'] + r['t_solve']:>7.1f} {r['drag']:>9.5f} {err(r['drag'], 'drag'):>+9.1e} "
              f"{r['lift']:>8.5f} {err(r['lift'], 'lift'):>+9.1e} | {r['t_drag']:>9.5f} "
              f"{err(r['t_drag'], 'drag'):>+9.1e} {r['t_lift']:>8.5f} {err(r['t_lift'], 'lift'):>+9.1e}",
              flush=True)


if __name__ == "__main__":
    main()
