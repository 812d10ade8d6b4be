"""Cost of monolithic FSI time steps: ngslce's stepping path against the plain NGSolve path, one run.

Both paths integrate the same scene (studies/scenes/fsi_paper.toml: the lit 6 mm beam in water, the
monolithic v-d-pf system of :mod:`ngslce.simulation`) with the same generalized-alpha forms and the same
fixed steps from the same initial state; they differ only in the nonlinear and linear solvers:

* ngslce: :class:`ngslce.newton.NewtonSolver` — quasi-Newton keeping its factorised Jacobian across
  iterations and steps (refreshed when the contraction slows), pardiso (MKL) where available;
* plain: ``ngsolve.solvers.Newton`` — assemble and factorise with umfpack at every iteration
  (the tutorial way).

Prints per path the wall time per step and its split (residuals, assembly, factorisation, solves),
Newton iterations and factorisations per step, the tip displacements at the end (they agree to the
Newton tolerances), and the ratio of the wall times. Only the steps are timed (not meshing or set-up).

Cost: about a minute on 2 cores with the defaults (the plain path dominates).

Run::

    python studies/benchmarks/fsi_step.py [--steps N] [--dt SECONDS] [--threads N]
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace
from pathlib import Path

import ngsolve as ng
from ngsolve.solvers import Newton

from ngslce.linalg import available_solvers
from ngslce.newton import NewtonStats
from ngslce.scene import load_scene
from ngslce.simulation import Model
from ngslce.transient import TransientSolver

SCENE = Path(__file__).parents[1] / "scenes" / "fsi_paper.toml"


class PlainNewton:
    """``ngsolve.solvers.Newton`` behind the interface the time loop uses (solve, invalidate, total)."""

    def __init__(self, form, product, maxerr: float, inverse: str = "umfpack"):
        self.form, self.freedofs, self.maxerr, self.inverse = form, product.space.FreeDofs(), maxerr, inverse
        self.total = NewtonStats()

    def invalidate(self) -> None:
        pass  # it refactorises every iteration anyway

    def solve(self, gf, label: str = "") -> NewtonStats:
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


def run(scene, steps: int, plain: bool, maxerr: float):
    """Integrate ``steps`` fixed steps; returns (model, solver, wall time of the steps)."""
    model = Model(scene)
    solver = TransientSolver(model)
    if plain:
        solver.newton = PlainNewton(solver.newton.form, model.product, maxerr)
    solver.initialize()
    t0 = time.perf_counter()
    for _ in range(steps):
        solver.step()
    return model, solver, time.perf_counter() - t0


def report(name, model, solver, wall, steps):
    t = solver.newton.total
    split = (f"residuals {t.time_residual / steps:.3f}, assembly {t.time_assembly / steps:.3f}, "
             f"factorisation {t.time_factorization / steps:.3f}, solves {t.time_solve / steps:.3f}")
    if isinstance(solver.newton, PlainNewton):
        split = "assembly + umfpack factorisation + solve, per ngsolve.solvers.Newton"
    tip = model.tip_displacement()
    print(f"{name:>7}: {wall / steps:7.3f} s/step ({split}); Newton {t.iterations / steps:.1f}/step, "
          f"factorisations {t.factorizations / steps:.1f}/step; tip ({tip[0]:+.6e}, {tip[1]:+.6e}) mm")


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=6)
    parser.add_argument("--dt", type=float, default=5e-4, help="fixed step (s)")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--newton-tolerance", type=float, default=None,
                        help="ngslce's relative Newton tolerance (default: the scene's)")
    args = parser.parse_args(argv)
    if "umfpack" not in available_solvers():
        raise SystemExit("the plain path needs umfpack")
    base = load_scene(SCENE)
    solver = replace(base.solver, threads=args.threads)
    if args.newton_tolerance is not None:
        solver = replace(solver, newton_tolerance=args.newton_tolerance)
    scene = base.replace(time=replace(base.time, adaptive=False, dt_initial=args.dt, dt_max=args.dt),
                         solver=solver)
    with ng.TaskManager():
        fast, fast_solver, fast_wall = run(scene, args.steps, plain=False, maxerr=0.0)
        # the plain path stops on sqrt(|<du, r>|); 1e-12 is below what ngslce's relative 1e-10 reaches
        plain, plain_solver, plain_wall = run(scene, args.steps, plain=True, maxerr=1e-12)
    print(f"{args.steps} steps of {args.dt:g} s, {fast.product.space.ndof} dofs "
          f"({', '.join(f'{n}: {fast.product.space.components[i].ndof}' for n, i in fast.product.index.items())}), "
          f"{args.threads} threads; ngslce: {fast.solver_name}, relative Newton tolerance "
          f"{scene.solver.newton_tolerance:g}")
    report("ngslce", fast, fast_solver, fast_wall, args.steps)
    report("plain", plain, plain_solver, plain_wall, args.steps)
    print(f"ratio plain / ngslce: {plain_wall / fast_wall:.1f}x")


if __name__ == "__main__":
    main()
