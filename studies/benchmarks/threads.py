"""Where two threads pay: the four operations of an FSI step at 1 and 2 threads, per mesh level.

On the Fig. 5 scene (submerged 6 mm beam, Stokes, the light and its shadow) at the convergence study's
three space levels (quick 7.2k, default 10.6k, fine 26.3k dofs), after a few fixed steps (the state of
a bent, moving beam), each in a fresh process with the given thread count for NGSolve's task manager
and MKL (pardiso), the OpenBLAS pools at one (``ngslce.threads.hold_library_threads``):

* residual: one evaluation of the nonlinear form (``Apply``), what every Newton iteration pays;
* Jacobian: its assembly (``AssembleLinearization``);
* refactorisation: pardiso's numerical factorisation in the kept ordering (``Update``);
* solve: one back-substitution with that factorisation;
* step: a whole time step of the time loop (the mean over 8 steps, which take the same Newton, GMRES
  and refactorisation path at either thread count).

Prints each time (median of its repeats) and the ratio 1 thread / 2 threads per operation and level,
and as its last line ``2 threads pay (step 1T / 2T): quick <a>x, default <b>x, fine <c>x``. With
``--library-defaults`` every run leaves the BLAS / OpenMP pools (MKL, the OpenBLAS builds of ngsolve,
numpy and scipy) at their own defaults (all cores, spinning when idle), as runs did before
``ngslce.threads`` held them. ``--json`` writes doc/data/threads.json (with ``--library-defaults``:
doc/data/threads_library_defaults.json). Time it on a quiet machine: a second process on the 2 cores measures the load.

Cost: about 2 minutes on 2 cores (the fine level dominates).

Run::

    python studies/benchmarks/threads.py [--levels quick,default,fine] [--json]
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
from pathlib import Path

SCENE = Path(__file__).parents[1] / "scenes" / "fig5.toml"
JSON_PATH = Path(__file__).parents[2] / "doc" / "data" / "threads.json"
#: the convergence study's space levels (studies/convergence_self_oscillation.py)
LEVELS = {
    "quick": {"beam_elements_along": 12, "fluid_h_max": 4e-3},
    "default": {},
    "fine": {"beam_elements_along": 36, "beam_elements_across": 4, "fluid_order": 3, "fluid_h_beam": 0.2e-3},
}
WARMUP_STEPS, TIMED_STEPS, REPEATS = 4, 8, 5
DT = 5e-4  # s: fixed steps, the size the oscillating runs take between shadow switches
INTENSITY = 5e5  # W/m^2 on the Korpas law: the beam bends within the first steps


def _median(action, repeats: int = REPEATS) -> float:
    """Median wall time (s) of one call of ``action`` over ``repeats`` calls."""
    return statistics.median(timeit.repeat(action, number=1, repeat=repeats))


def measure(level: str, threads: int, library_defaults: bool = False) -> dict:
    """The operations' times (s) on ``level`` with ``threads`` threads (run in a fresh process)."""
    import ngsolve as ng

    from ngslce.scene import load_scene
    from ngslce.simulation import Model
    from ngslce.threads import hold_library_threads
    from ngslce.transient import TransientSolver

    held = "library pools at their defaults" if library_defaults else hold_library_threads(threads)
    base = load_scene(SCENE)
    base = base.with_stretch_law(kind="korpas-fit", temperature_scale=1.0)
    scene = base.replace(mesh=dataclasses.replace(base.mesh, **LEVELS[level]),
                         light=dataclasses.replace(base.light, peak_intensity=INTENSITY),
                         time=dataclasses.replace(base.time, adaptive=False, dt_initial=DT, dt_max=DT),
                         solver=dataclasses.replace(base.solver, threads=threads))
    ng.SetNumThreads(threads)
    with ng.TaskManager():
        model = Model(scene)
        solver = TransientSolver(model)
        solver.initialize()
        for _ in range(WARMUP_STEPS):
            solver.step()
        steps = []
        for _ in range(TIMED_STEPS):
            t0 = time.perf_counter()
            solver.step()
            steps.append(time.perf_counter() - t0)
        newton, u = solver.newton, model.state.vec
        res, du = u.CreateVector(), u.CreateVector()
        out = {"level": level, "threads": threads, "libraries": held, "dofs": model.product.space.ndof,
               "residual_s": _median(lambda: newton.form.Apply(u, res)),
               "jacobian_s": _median(lambda: newton.form.AssembleLinearization(u), 3)}
        newton.invalidate()
        newton.solve(model.state)  # a fresh factorisation of the current Jacobian, kept in newton
        factor = newton.inverse
        out["refactorisation_s"] = _median(factor.Update, 3)

        def back_substitution():
            du.data = factor * res

        out["solve_s"] = _median(back_substitution, REPEATS)
        out["step_s"] = sum(steps) / len(steps)  # the mean: plain, GMRES and refactorising steps alike
    return out


def _in_process(args):
    return measure(*args)


def run(levels, library_defaults: bool = False) -> list[dict]:
    """Every (level, threads) in its own process, so that no thread pool outlives its setting."""
    records = []
    ctx = multiprocessing.get_context("spawn")
    for level in levels:
        for threads in (1, 2):
            with ctx.Pool(1) as pool:
                records.append(pool.apply(_in_process, ((level, threads, library_defaults),)))
    return records


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--levels", default="quick,default,fine")
    parser.add_argument("--library-defaults", action="store_true", help="leave the BLAS / OpenMP pools at "
                        "their defaults")
    parser.add_argument("--json", action="store_true", help=f"write the records to {JSON_PATH}")
    args = parser.parse_args(argv)
    levels = args.levels.split(",")
    load_before = os.getloadavg()[0]
    records = run(levels, args.library_defaults)
    ops = ("residual_s", "jacobian_s", "refactorisation_s", "solve_s", "step_s")
    print(f"{'level':>8} {'dofs':>6} {'threads':>7} " + " ".join(f"{o[:-2]:>16}" for o in ops))
    for r in records:
        print(f"{r['level']:>8} {r['dofs']:>6} {r['threads']:>7} " + " ".join(f"{1e3 * r[o]:13.2f} ms" for o in ops))
    ratios = {}
    for level in levels:
        one, two = (next(r for r in records if r["level"] == level and r["threads"] == n) for n in (1, 2))
        ratios[level] = {o[:-2]: one[o] / two[o] for o in ops}
        print(f"{level:>8}: 1T / 2T " + ", ".join(f"{k} {v:.2f}x" for k, v in ratios[level].items()))
    if args.json:
        from ngslce.io import git_commit

        path = JSON_PATH.with_name("threads_library_defaults.json") if args.library_defaults else JSON_PATH
        path.write_text(json.dumps({"source": "studies/benchmarks/threads.py", "commit": git_commit(),
                                         "load_average_start_end": [load_before, os.getloadavg()[0]],
                                         "records": records, "ratios_1t_over_2t": ratios}, indent=1) + "\n")
        print(f"wrote {path}")
    print("2 threads pay (step 1T / 2T): " + ", ".join(f"{lv} {ratios[lv]['step']:.2f}x" for lv in levels))


if __name__ == "__main__":
    main()
