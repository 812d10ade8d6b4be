"""Cost of monolithic FSI time steps: ngslce's stepping path against the plain NGSolve path, one run.

Four runs integrate the same scene (studies/scenes/fsi_paper.toml: the lit 6 mm beam in water, the
monolithic v-d-pf system of :mod:`ngslce.simulation`) with the same generalized-alpha forms and the same
fixed steps from the same initial state; they differ only in the nonlinear and linear solvers:

* ngslce: :class:`ngslce.newton.NewtonSolver` as the scene configures it — quasi-Newton keeping its
  factorised Jacobian across iterations and steps (refreshed when the contraction slows), pardiso
  (MKL) where available, each step's iteration ended by the update test (``solver.newton_step_fraction``
  of the step's error tolerance);
* tight: the same solver ended by the residual test alone (relative reduction ``solver.newton_tolerance``
  or round-off), the accuracy reference for the update test;
* plain: ``ngsolve.solvers.Newton`` — assemble and factorise with umfpack at every iteration (the
  tutorial way), stopping on sqrt(|<du, r>|) < 1e-12;
* uncompiled: ngslce's path with the integrands not compiled to C++ (``solver.compile = "plain"``,
  :mod:`ngslce.compiled`), for the line ``floor ratio uncompiled / compiled``.

The runs advance in lockstep, one step each in turn, so that the varying load of a shared machine
weighs on all of them alike. Prints per run the wall time per step and per simulated millisecond with
its split, Newton iterations and factorisations per step and the tip displacement at the end; then the
ratio plain / ngslce of the wall times, the floor of a step (one residual
evaluation plus one back-substitution with the reused factorisation, sampled on ngslce's state after
every step, median) and ngslce's average step cost over it (also without the first step,
which pays the one-off symbolic analysis of the matrix), and the price in accuracy: the tip's distance
to the tight run, relative to the tip and in units of the step's error tolerance on d
(time.tolerance * (scale_d + |tip|), the step-size control's weighting), both of which must stay well
below 1. Only the steps are timed (not meshing or set-up).

Targets (issue 11): plain / ngslce >= 40x over the window including the first step, ngslce's step
<= 2.5x the floor. ``--json`` writes the ratios to doc/data/fsi_step.json (with the commit and the
machine's load average at the start and the end). Peak memory is printed.

Cost: about 1 minute on 2 quiet cores with the defaults (the plain path dominates).

Run::

    python studies/benchmarks/fsi_step.py [--steps N] [--dt SECONDS] [--threads N]
        [--newton-tolerance TOL] [--step-fraction F] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import ngsolve as ng
from ngsolve.solvers import Newton

from ngslce.contracts import StepNonlinearSolver
from ngslce.linalg import available_solvers
from ngslce.newton import NewtonStats
from ngslce.scene import load_scene
from ngslce.simulation import Model
from ngslce.threads import hold_library_threads
from ngslce.transient import TransientSolver

SCENE = Path(__file__).parents[1] / "scenes" / "fsi_paper.toml"
JSON_PATH = Path(__file__).resolve().parents[2] / "doc" / "data" / "fsi_step.json"
FLOOR_SAMPLES = 3  # of the floor's two operations after each step (median over all)


class PlainNewton:
    """``ngsolve.solvers.Newton`` behind the interface the time loop uses
    (:class:`ngslce.contracts.StepNonlinearSolver`)."""

    slow_contraction = 0.25  # read by the time loop's Jacobian-keeping rule; irrelevant here
    krylov = None  # no kept factorisation to precondition with

    def __init__(self, form, product, maxerr: float, inverse: str = "umfpack"):
        self.form, self.freedofs, self.maxerr, self.inverse = form, product.space.FreeDofs(), maxerr, inverse
        self.total = NewtonStats()
        self.stale_dt = False

    def invalidate(self) -> None:
        pass  # it refactorises every iteration anyway

    forget_contraction = invalidate

    def select(self, key) -> bool:
        return False  # keeps no factorisation

    def solve(self, gf, label: str = "", reference_norm: float = 0.0, update_tolerance=None) -> NewtonStats:
        t0 = time.perf_counter()
        status, iterations = Newton(self.form, gf, freedofs=self.freedofs, maxit=25, maxerr=self.maxerr,
                                    inverse=self.inverse, printing=False)
        if status != 0:
            raise RuntimeError(f"plain Newton did not converge at {label}")
        stats = NewtonStats(iterations=iterations, factorizations=iterations, converged=True)
        stats.time_factorization = time.perf_counter() - t0  # all of it: not split by ngsolve
        self.total.iterations += iterations
        self.total.factorizations += iterations
        self.total.time_factorization += stats.time_factorization
        return stats


class Run:
    """One path: its model and time loop, and the wall time of its steps."""

    def __init__(self, scene, plain: bool = False):
        self.model = Model(scene)
        self.solver = TransientSolver(self.model)
        if plain:
            self.solver.newton = PlainNewton(self.solver.newton.form, self.model.product, maxerr=1e-12)
            if not isinstance(self.solver.newton, StepNonlinearSolver):
                raise TypeError("PlainNewton lacks members of ngslce.contracts.StepNonlinearSolver")
        self.solver.initialize()
        self.wall = 0.0

    def step(self) -> None:
        t0 = time.perf_counter()
        self.solver.step()
        self.wall += time.perf_counter() - t0


class Floor:
    """Samples of one residual evaluation and one back-substitution at a run's current state, taken
    the way the Newton iteration does them (with the factorisation it holds)."""

    def __init__(self, run: Run):
        self.newton, self.u = run.solver.newton, run.model.state.vec
        self.res, self.du = self.u.CreateVector(), self.u.CreateVector()
        self.residuals, self.solves = [], []

    def sample(self) -> None:
        newton, res = self.newton, self.res
        t0 = time.perf_counter()
        newton.form.Apply(self.u, res)
        res.data = newton.projector * res
        ng.Norm(res)
        self.residuals.append(time.perf_counter() - t0)
        if newton.inverse is not None:  # (not after a step that left its Jacobian stale)
            t0 = time.perf_counter()
            self.du.data = newton.inverse * res
            self.solves.append(time.perf_counter() - t0)

    def times(self) -> tuple[float, float]:
        return statistics.median(self.residuals), statistics.median(self.solves)


def report(name, model, solver, wall, steps, ms):
    t = solver.newton.total
    split = (f"residuals {t.time_residual / steps:.3f}, assembly {t.time_assembly / steps:.3f}, "
             f"factorisation {t.time_factorization / steps:.3f}, solves {t.time_solve / steps:.3f}, "
             f"shadow {solver.stats.time_shadow / steps:.3f}")
    if isinstance(solver.newton, PlainNewton):
        split = "assembly + umfpack factorisation + solve, per ngsolve.solvers.Newton"
    tip = model.tip_displacement()
    print(f"{name:>7}: {wall / steps:7.3f} s/step, {wall / ms:7.3f} s per simulated ms ({split}); "
          f"Newton {t.iterations / steps:.2f}/step, factorisations {t.factorizations / steps:.2f}/step; "
          f"tip ({tip[0]:+.6e}, {tip[1]:+.6e}) mm")


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=10)
    parser.add_argument("--dt", type=float, default=5e-4, help="fixed step (s)")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--newton-tolerance", type=float, default=None,
                        help="ngslce's relative residual reduction (default: the scene's)")
    parser.add_argument("--step-fraction", type=float, default=None,
                        help="ngslce's solver.newton_step_fraction (default: the scene's; 0: residual test)")
    parser.add_argument("--json", action="store_true", help=f"write the ratios to {JSON_PATH}")
    args = parser.parse_args(argv)
    load_before = os.getloadavg()[0]
    if "umfpack" not in available_solvers():
        raise SystemExit("the plain path needs umfpack")
    base = load_scene(SCENE)
    solver = replace(base.solver, threads=args.threads)
    if args.newton_tolerance is not None:
        solver = replace(solver, newton_tolerance=args.newton_tolerance)
    if args.step_fraction is not None:
        solver = replace(solver, newton_step_fraction=args.step_fraction)
    scene = base.replace(time=replace(base.time, adaptive=False, dt_initial=args.dt, dt_max=args.dt),
                         solver=solver)
    tight_scene = scene.replace(solver=replace(solver, newton_step_fraction=0.0))
    ms = args.steps * args.dt * 1e3  # simulated milliseconds
    ng.SetNumThreads(args.threads)
    blas = hold_library_threads(args.threads)  # umfpack's OpenBLAS spins on a loaded machine
    with ng.TaskManager():
        uncompiled_scene = scene.replace(solver=replace(solver, compile="plain"))
        runs = {"ngslce": Run(scene), "tight": Run(tight_scene), "plain": Run(scene, plain=True),
                "uncompiled": Run(uncompiled_scene)}
        floor, floor_uncompiled = Floor(runs["ngslce"]), Floor(runs["uncompiled"])
        # in lockstep, so that the load of a shared machine weighs on all paths alike
        for _ in range(args.steps):
            for run in runs.values():
                run.step()
            for _ in range(FLOOR_SAMPLES):
                floor.sample()
                floor_uncompiled.sample()
    fast, fast_solver, fast_wall = runs["ngslce"].model, runs["ngslce"].solver, runs["ngslce"].wall
    tight, plain_wall = runs["tight"].model, runs["plain"].wall
    print(f"{args.steps} steps of {args.dt:g} s ({ms:g} ms), {fast.product.space.ndof} dofs "
          f"({', '.join(f'{n}: {fast.product.space.components[i].ndof}' for n, i in fast.product.index.items())}), "
          f"{args.threads} threads; ngslce: {fast.solver_name}, update test at {solver.newton_step_fraction:g} "
          f"of time.tolerance {scene.time.tolerance:g}, residual test {solver.newton_tolerance:g}; {blas}")
    for name, run in runs.items():
        report(name, run.model, run.solver, run.wall, args.steps, ms)
    walls = {name: [r.wall_time for r in run.solver.stats.steps] for name, run in runs.items()}
    steady, record = "", {}
    if args.steps > 1:  # what a long run tends to: ngslce's first step pays the one-off analysis
        record["ratio_without_first_step"] = (statistics.mean(walls['plain'][1:])
                                              / statistics.mean(walls['ngslce'][1:]))
        steady = f"; without the first steps {record['ratio_without_first_step']:.1f}x"
    record["ratio"] = plain_wall / fast_wall
    print(f"ratio plain / ngslce (per simulated ms): {plain_wall / fast_wall:.1f}x (target >= 40){steady}; "
          f"tight / ngslce: {runs['tight'].wall / fast_wall:.1f}x")
    walls = walls["ngslce"]
    residual_time, solve_time = floor.times()
    cost = residual_time + solve_time
    later = f"{statistics.mean(walls[1:]) / cost:.2f}x without the first step" if len(walls) > 1 else ""
    print(f"floor (median of {len(floor.residuals)} samples): residual {residual_time:.4f} s + back-substitution "
          f"{solve_time:.4f} s = {cost:.4f} s; ngslce's step / floor: {fast_wall / args.steps / cost:.2f}x "
          f"(target <= 2.5), {later}; its first step {walls[0]:.3f} s")
    record.update(step_over_floor=fast_wall / args.steps / cost, floor_s=cost, first_step_s=walls[0],
                  step_over_floor_without_first_step=statistics.mean(walls[1:]) / cost if len(walls) > 1 else None)
    residual_plain, solve_plain = floor_uncompiled.times()
    note = "" if runs["ngslce"].model.compiled else "; NOTE: the ngslce path could not compile either"
    print(f"uncompiled forms (solver.compile = 'plain'{note}): residual {residual_plain:.4f} s + back-substitution "
          f"{solve_plain:.4f} s; its step {runs['uncompiled'].wall / args.steps:.3f} s")
    record["floor_ratio_uncompiled_compiled"] = (residual_plain + solve_plain) / cost
    print(f"floor ratio uncompiled / compiled: {(residual_plain + solve_plain) / cost:.2f}x "
          f"(residual alone {residual_plain / residual_time:.2f}x)")
    reference = np.array(tight.tip_displacement())
    diff = np.linalg.norm(np.array(fast.tip_displacement()) - reference)
    size = np.linalg.norm(reference)
    step_tol = scene.time.tolerance * (fast_solver.scales["d"] + size)
    plain_diff = np.linalg.norm(np.array(runs["plain"].model.tip_displacement()) - reference)
    print(f"accuracy: |tip - tip_tight| = {diff:.3e} mm = {diff / size:.2e} of |tip| = "
          f"{diff / step_tol:.2e} of the step tolerance on d ({step_tol:.3e} mm); plain vs tight "
          f"{plain_diff / size:.2e} of |tip|")
    print(f"peak memory {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6:.2f} GB (all four paths)")
    if args.json:
        from ngslce.io import git_commit

        record.update(tip_error_of_step_tolerance=diff / step_tol, steps=args.steps, dt_s=args.dt,
                      dofs=fast.product.space.ndof, threads=args.threads,
                      newton_per_step=fast_solver.stats.newton.iterations / args.steps)
        JSON_PATH.write_text(json.dumps({"source": "studies/benchmarks/fsi_step.py", "commit": git_commit(),
                                         "load_average_start_end": [load_before, os.getloadavg()[0]],
                                         **record}, indent=1) + "\n")
        print(f"wrote {JSON_PATH}")


if __name__ == "__main__":
    main()
