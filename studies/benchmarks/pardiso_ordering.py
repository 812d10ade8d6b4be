"""Pardiso's fill-reducing ordering: what each costs in the first factorisation, a refactorisation and a
back-substitution of the monolithic FSI Jacobian.

What it shows: on the paper's submerged scene (studies/scenes/fsi_paper.toml, 10.6k dofs) after two
steps, the Jacobian is assembled (timed, median of 5) and factorised by MKL pardiso with each ordering NGSolve's wrapper
offers (``inverse_flags["ordering"]``: minimum degree, its default; METIS nested dissection; the
parallel METIS), with the flags ngslce uses (``ngslce.factorizations.PARDISO_FLAGS``). Per ordering it prints the
first factorisation (symbolic analysis included), the refactorisation in the same analysis (what a
refresh of the Jacobian costs; median of 5), the back-substitution (median of 20), the nonzeros of the
factors and the perturbed pivots; umfpack's first factorisation and back-substitution for reference.
A refresh happens every 3-4 steps of an oscillating run and a back-substitution 3-4 times per step
(studies/benchmarks/oscillation_cost.py), so an ordering pays if it saves more in the latter than it
costs in the former. ``--json`` writes doc/data/pardiso_ordering.json.

Time it on a quiet machine. Cost: about 1 minute.

Run::

    python studies/benchmarks/pardiso_ordering.py [--threads 2] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from pathlib import Path

import ngsolve as ng

from ngslce.factorizations import PARDISO_FLAGS
from ngslce.scene import load_scene
from ngslce.simulation import Model
from ngslce.threads import hold_library_threads
from ngslce.transient import TransientSolver

SCENE = Path(__file__).parents[1] / "scenes" / "fsi_paper.toml"
JSON_PATH = Path(__file__).resolve().parents[2] / "doc" / "data" / "pardiso_ordering.json"
ORDERINGS = ("minimum_degree", "metis", "parallel_metis")


def _median_time(action, repeat: int) -> float:
    samples = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        action()
        samples.append(time.perf_counter() - t0)
    return statistics.median(samples)


def measure() -> dict:
    """Build the scene, take two steps, and time each ordering on the Jacobian at that state."""
    model = Model(load_scene(SCENE))
    solver = TransientSolver(model)
    solver.initialize()
    for _ in range(2):
        solver.step()
    form, u, free = solver.newton.form, model.state.vec, solver.newton.freedofs
    assembly = _median_time(lambda: form.AssembleLinearization(u), 5)
    matrix = form.mat
    res, du = u.CreateVector(), u.CreateVector()
    form.Apply(u, res)
    out = {"dofs": matrix.height, "free_dofs": sum(1 for i in range(len(free)) if free[i]),
           "matrix_nonzeros": matrix.nze, "assembly_s": assembly, "orderings": {}}
    for ordering in ORDERINGS:
        matrix.inverse_flags = {**PARDISO_FLAGS, "ordering": ordering}
        t0 = time.perf_counter()
        inverse = matrix.Inverse(free, inverse="pardiso")
        first = time.perf_counter() - t0

        def solve():
            du.data = inverse * res

        out["orderings"][ordering] = {
            "first_factorisation_s": first, "refactorisation_s": _median_time(inverse.Update, 5),
            "back_substitution_s": _median_time(solve, 20), "factor_nonzeros": int(inverse._params[17]),
            "perturbed_pivots": int(inverse._params[13])}
        del inverse
    t0 = time.perf_counter()
    inverse = matrix.Inverse(free, inverse="umfpack")
    first = time.perf_counter() - t0

    def solve_umfpack():
        du.data = inverse * res

    out["umfpack"] = {"first_factorisation_s": first, "back_substitution_s": _median_time(solve_umfpack, 20)}
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--json", action="store_true", help=f"write the results to {JSON_PATH}")
    args = parser.parse_args()
    load_before = os.getloadavg()
    ng.SetNumThreads(args.threads)
    print(hold_library_threads(args.threads))
    with ng.TaskManager():
        r = measure()
    print(f"{r['dofs']} dofs ({r['free_dofs']} free), {r['matrix_nonzeros']} nonzeros, {args.threads} threads; "
          f"Jacobian assembly {1e3 * r['assembly_s']:.1f} ms")
    for name, o in r["orderings"].items():
        print(f"  pardiso {name:>15}: first {1e3 * o['first_factorisation_s']:6.1f} ms, refactorisation "
              f"{1e3 * o['refactorisation_s']:5.1f} ms, back-substitution {1e3 * o['back_substitution_s']:5.2f} ms, "
              f"factors {o['factor_nonzeros']} nonzeros, perturbed pivots {o['perturbed_pivots']}")
    u = r["umfpack"]
    print(f"  umfpack: first {1e3 * u['first_factorisation_s']:6.1f} ms, back-substitution "
          f"{1e3 * u['back_substitution_s']:5.2f} ms")
    if args.json:
        from ngslce.io import git_commit

        JSON_PATH.write_text(json.dumps({"source": "studies/benchmarks/pardiso_ordering.py", "commit": git_commit(),
                                         "threads": args.threads,
                                         "load_average_start_end": [load_before[0], os.getloadavg()[0]],
                                         **r}, indent=1) + "\n")
        print(f"wrote {JSON_PATH}")


if __name__ == "__main__":
    main()
