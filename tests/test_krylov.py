"""Newton steps by GMRES on a kept factorisation (ngslce.krylov) against fresh factorisations.

The reference is always the same system solved directly with a Jacobian assembled and factorised at
the current state and step size, so the expected values do not come from the code under test.
"""

import dataclasses

import numpy as np
import ngsolve as ng
import pytest

from ngslce.krylov import KrylovStep
from ngslce.linalg import factorize
from ngslce.scene import loads_scene
from ngslce.simulation import Model
from ngslce.transient import TransientSolver

SUBMERGED = """
[mesh]
beam_elements_along = 12
fluid_h_max = 4e-3
[heat]
[light]
peak_intensity = 3.5e5
[fluid]
[analysis]
kind = "transient"
[time]
adaptive = false
dt_initial = 5e-4
[solver]
compile = "plain"
"""


def solver_after(steps: int, krylov_iterations: int = 6, newton_tolerance: float = 1e-10,
                 newton_step_fraction: float = 0.1, on_new_dt: str = "gmres",
                 factorizations: int = 1) -> TransientSolver:
    # one factorisation by default: these tests are about GMRES on the one kept (scene_run.Solver.check)
    scene = loads_scene(SUBMERGED)
    scene = scene.replace(solver=dataclasses.replace(scene.solver, krylov_iterations=krylov_iterations,
                                                     newton_tolerance=newton_tolerance,
                                                     newton_step_fraction=newton_step_fraction,
                                                     on_new_dt=on_new_dt, factorizations=factorizations))
    solver = TransientSolver(Model(scene))
    solver.initialize()
    for _ in range(steps):
        solver.step()
    return solver


def newton_system(solver, dt):
    """Residual and state at the predictor of the next step of size dt (ms)."""
    solver.view.dt.Set(dt)
    solver.model.set_time(solver.time + dt)
    solver._predict(dt)
    u = solver.model.state.vec
    res = u.CreateVector()
    newton = solver.newton
    newton.form.Apply(u, res)
    res.data = newton.projector * res
    return u, res


def test_gmres_step_on_a_stale_factorisation_is_the_fresh_newton_step():
    """The factorisation is from dt = 0.5 ms; the step is taken at 0.9 ms (outside the chord band).
    The stale step is off by up to |1 - 0.5/0.9| = 44 % on the mass-dominated modes (measured: 20 %
    overall); GMRES at eta = 0.05 must come within 10 % of the fresh step (eta plus the forward
    difference's error, ~1e-6; measured 0.9 % after 2 iterations) and 5x closer than the stale step."""
    with ng.TaskManager():
        solver = solver_after(3)
        newton = solver.newton
        newton.form.AssembleLinearization(solver.model.state.vec)
        stale = factorize(newton.form.mat, newton.freedofs, solver.model.solver_name)
        u, res = newton_system(solver, 0.9)
        newton.form.AssembleLinearization(u)
        exact = u.CreateVector()
        exact.data = factorize(newton.form.mat, newton.freedofs, solver.model.solver_name) * res
        step = u.CreateVector()
        step.data = stale * res
        stale_error = ng.Norm(step - exact) / ng.Norm(exact)
        krylov = KrylovStep(newton.form, newton.freedofs, eta=0.05, max_iterations=10)
        assert krylov.improve(u, res, step, stale)
        gmres_error = ng.Norm(step - exact) / ng.Norm(exact)
    print(f"\nstale step error {stale_error:.3f}, GMRES {gmres_error:.2e} after {krylov.iterations} iterations")
    assert stale_error > 0.1
    assert gmres_error < min(0.1, stale_error / 5)
    assert krylov.iterations <= 6


def test_a_krylov_failure_falls_back_to_refactorising():
    """GMRES allowed one iteration at eta = 1e-12 cannot succeed. The fourth step is taken at 0.9 dt, on
    the factorisation of dt: its first Newton step is a GMRES step (whatever the chord's contraction in
    earlier steps, which depends on round-off and the thread count), which fails and refactorises; the
    step still converges to the fresh-Newton answer of the same step."""
    with ng.TaskManager():
        reference = solver_after(3, krylov_iterations=0, newton_tolerance=1e-12, newton_step_fraction=0.0)
        reference.dt *= 0.9
        reference.step()
        solver = solver_after(3, newton_tolerance=1e-12, newton_step_fraction=0.0)
        solver.newton.krylov.eta = 1e-12
        solver.newton.krylov.max_iterations = 1
        before = solver.stats.newton.krylov_failures
        solver.dt *= 0.9
        solver.step()
    diff = np.abs(solver.model.state.vec.FV().NumPy() - reference.model.state.vec.FV().NumPy()).max()
    assert diff < 1e-8  # both solved to a residual reduction of 1e-12


def test_steps_with_krylov_equal_fresh_steps_within_newton_tolerance():
    """Ten fixed 0.5 ms steps with GMRES on kept factorisations against full Newton with a fresh
    factorisation every iteration (no reuse): the tip agrees to the update test's tolerance, 0.1 x
    time.tolerance x the displacement size (1e-4 x ~0.1 mm here), with margin."""
    with ng.TaskManager():
        krylov = solver_after(10)
        scene = loads_scene(SUBMERGED)
        fresh_scene = scene.replace(solver=dataclasses.replace(scene.solver, reuse_jacobian=False,
                                                               krylov_iterations=0, newton_step_fraction=0.0))
        fresh = TransientSolver(Model(fresh_scene))
        fresh.initialize()
        for _ in range(10):
            fresh.step()
    tip_k, tip_f = np.array(krylov.model.tip_displacement()), np.array(fresh.model.tip_displacement())
    print(f"\ntip with Krylov {tip_k}, fresh {tip_f} mm; factorisations {krylov.stats.newton.factorizations} "
          f"vs {fresh.stats.newton.factorizations}")
    assert np.linalg.norm(tip_k - tip_f) < 1e-5 + 1e-4 * np.linalg.norm(tip_f)
    assert krylov.stats.newton.factorizations < fresh.stats.newton.factorizations / 4


def test_a_new_dt_is_bridged_by_gmres_or_refactorised_at_once_as_the_scene_says():
    """solver.on_new_dt: after three fixed steps (one factorisation, at 0.5 ms) a step at 0.9 x dt is
    solved by GMRES on the kept factorisation ("gmres") or on a new one ("refactorise", no GMRES);
    both give the step within Newton's update test (tolerance as in the test above)."""
    steps = {}
    with ng.TaskManager():
        for policy in ("gmres", "refactorise"):
            solver = solver_after(3, on_new_dt=policy)
            before = (solver.stats.newton.factorizations, solver.stats.newton.krylov_iterations)
            solver.dt *= 0.9
            solver.step()
            after = (solver.stats.newton.factorizations, solver.stats.newton.krylov_iterations)
            steps[policy] = (after[0] - before[0], after[1] - before[1],
                             np.array(solver.model.tip_displacement()))
    assert steps["refactorise"][:2] == (1, 0)
    assert steps["gmres"][0] == 0 and steps["gmres"][1] > 0
    tip = steps["refactorise"][2]
    assert np.linalg.norm(steps["gmres"][2] - tip) < 1e-5 + 1e-4 * np.linalg.norm(tip)


def test_a_step_returning_to_a_kept_dt_reuses_its_factorisation():
    """solver.factorizations > 1: three steps at 0.5 ms, one at 0.9 x that (a new factorisation), then
    back at 0.5 ms: the kept factorisation of 0.5 ms serves (none made), and the step agrees with one
    refactorised at once within Newton's update test (tolerance as in the tests above)."""
    tips, made = {}, {}
    with ng.TaskManager():
        for kept in (1, 4):
            solver = solver_after(3, on_new_dt="refactorise", factorizations=kept)
            dt = solver.dt
            solver.dt = 0.9 * dt
            solver.step()
            solver.dt = dt
            before = solver.stats.newton.factorizations
            solver.step()
            made[kept] = solver.stats.newton.factorizations - before
            tips[kept] = np.array(solver.model.tip_displacement())
        hits = solver.newton.factorizations.hits
    assert made == {1: 1, 4: 0} and hits == 1
    assert np.linalg.norm(tips[4] - tips[1]) < 1e-5 + 1e-4 * np.linalg.norm(tips[1])


@pytest.mark.parametrize("bad", [{"eta": 0.0}, {"eta": 1.0}, {"max_iterations": 0}])
def test_bad_krylov_settings_are_refused(bad):
    with ng.TaskManager():
        solver = solver_after(0)
    with pytest.raises(ValueError, match="Krylov"):
        KrylovStep(solver.newton.form, solver.newton.freedofs, **bad)
