"""The Newton solver's update test: the iterate it accepts is within the tolerance it was given.

The update test stops the quasi-Newton iteration when the estimated remaining error
theta / (1 - theta) |du| is below an absolute tolerance per field. These tests measure the true error
of the accepted iterate against the exact solution: of an algebraic problem whose discrete solution is
known in closed form, and of each step of a dry lit beam's transient (the exact step solution obtained
by continuing with full Newton to round-off), and the price of the rule on the beam's tip after several
steps.
"""

import numpy as np
import ngsolve as ng
import pytest
from netgen.geom2d import unit_square

from ngslce.fields import FieldRequest, ProductSpace
from ngslce.newton import NewtonSolver
from ngslce.scene import loads_scene
from ngslce.simulation import Model
from ngslce.transient import TransientSolver


def cubic_problem():
    """(u + u^3) v dx = (g + g^3) v dx with g in the FE space: the discrete solution is g itself (the
    integrand vanishes pointwise at u = g, and u -> u + u^3 is strictly monotone, so it is unique)."""
    mesh = ng.Mesh(unit_square.GenerateMesh(maxh=0.25))
    space = ng.FESpace([ng.H1(mesh, order=2)])
    request = FieldRequest("u", "h1", 2, (), (), 0, 1.0)
    product = ProductSpace(space, {"u": request}, {"u": 0})
    exact = ng.GridFunction(space.components[0])
    exact.Set(0.3 + 0.5 * ng.x * ng.y + 0.2 * ng.sin(3 * ng.x))
    u, v = space.TnT()
    form = ng.BilinearForm(space, symmetric=False)
    form += (u[0] + u[0] ** 3 - exact - exact ** 3) * v[0] * ng.dx
    return form, product, exact


def error(state, exact) -> float:
    return float(np.abs(state.components[0].vec.FV().NumPy() - exact.vec.FV().NumPy()).max())


def test_update_test_on_an_exact_solution():
    form, product, exact = cubic_problem()
    iterations = {}
    for tol in (1e-3, 1e-7):
        # a tiny residual tolerance: only the update test can end these solves
        newton = NewtonSolver(form, product, "umfpack", tolerance=1e-15, max_iterations=40)
        state = ng.GridFunction(product.space)  # u = 0: the first Jacobian is the mass matrix alone
        stats = newton.solve(state, update_tolerance={"u": tol})
        assert stats.criterion == "update"
        # the promise, in the max norm over the dofs, against the closed-form discrete solution
        # (measured: 0.22 and 0.70 of it, after 6 and 10 iterations with 3 factorisations)
        assert error(state, exact) <= tol, (tol, error(state, exact), stats.iterations)
        iterations[tol] = stats.iterations
        # a second call with the same factorisation, from a nearby guess (its contraction rate is
        # carried over): the promise holds there too
        values = state.vec.FV().NumPy()
        values += 10 * tol * np.sin(np.arange(len(values)))
        newton.solve(state, update_tolerance={"u": tol})
        assert error(state, exact) <= tol
    assert iterations[1e-3] < iterations[1e-7]
    with pytest.raises(ValueError, match="update_tolerance"):
        NewtonSolver(form, product, "umfpack").solve(ng.GridFunction(product.space), update_tolerance={"u": 0.0})
    with pytest.raises(KeyError, match="not a field"):
        NewtonSolver(form, product, "umfpack").solve(ng.GridFunction(product.space), update_tolerance={"w": 1.0})


class CountingForm:
    """A residual form that counts its evaluations (for NewtonSolver's own count of them)."""

    def __init__(self, form):
        self.form, self.applied = form, 0

    @property
    def mat(self):
        return self.form.mat

    def Apply(self, vec, out):  # noqa: N802 - the ngsolve BilinearForm interface
        self.applied += 1
        self.form.Apply(vec, out)

    def AssembleLinearization(self, vec):  # noqa: N802
        self.form.AssembleLinearization(vec)


def test_the_floor_operations_are_counted():
    # each residual evaluation and back-substitution of two solves, the second on the kept
    # factorisation with GMRES steps (one residual and one back-substitution per GMRES iteration),
    # against the form's own count and one back-substitution per Newton iteration
    form, product, _ = cubic_problem()
    counted = CountingForm(form)
    newton = NewtonSolver(counted, product, "umfpack", tolerance=1e-15, max_iterations=40, krylov_iterations=6)
    state = ng.GridFunction(product.space)
    first = newton.solve(state, update_tolerance={"u": 1e-3})
    newton.stale_dt = True  # as after a change of dt: GMRES from the first iteration on
    second = newton.solve(state, update_tolerance={"u": 1e-7})
    assert second.krylov_iterations > 0
    assert newton.total.residual_evaluations == counted.applied > 0
    total = newton.total  # (the first solve may take GMRES steps too, on a slowly contracting chord)
    assert total.iterations == first.iterations + second.iterations
    assert total.back_substitutions == total.iterations + total.krylov_iterations


DRY = """
[mesh]
beam_elements_along = 16
[heat]
[light]
[analysis]
kind = "transient"
[time]
adaptive = false
dt_initial = 1e-3
dt_max = 1e-3
"""
STEPS = 10  # 10 ms of the paper's light on the dry 6 mm beam: the tip whips 0.5 mm towards the light


class Checked:
    """Wraps a TransientSolver's Newton: after each solve ended by the update test, finds the exact
    solution of the same step (full Newton from there to round-off, with its own factorisation) and
    records the true error per field over the tolerance it was given; then restores the solve's
    result, so the run goes on exactly as without the check."""

    def __init__(self, newton):
        self.newton = newton
        self.exact = NewtonSolver(newton.form, newton.product, newton.solver, 1e-13, 30, reuse_jacobian=False)
        self.ratios = []

    def __getattr__(self, name):
        # everything but solve() is the wrapped solver's own (krylov, stale_dt, invalidate, ...)
        return getattr(self.newton, name)

    def solve(self, gf, label="", update_tolerance=None):
        stats = self.newton.solve(gf, label=label, update_tolerance=update_tolerance)
        accepted = gf.vec.CreateVector()
        accepted.data = gf.vec
        self.exact.solve(gf)
        difference = accepted.FV().NumPy() - gf.vec.FV().NumPy()
        for name, tol in update_tolerance.items():
            rng = self.newton.product.dof_range(name)
            self.ratios.append(float(np.abs(difference[rng.start:rng.stop]).max()) / tol)
        gf.vec.data = accepted
        return stats


def dry_run(fraction=None, check=False):
    """The dry beam's STEPS steps, with ``solver.newton_step_fraction`` = ``fraction`` (None: default)."""
    model = Model(loads_scene(DRY + ("" if fraction is None else f"[solver]\nnewton_step_fraction = {fraction}\n")))
    solver = TransientSolver(model)
    if check:
        solver.newton = Checked(solver.newton)
    solver.initialize()
    for _ in range(STEPS):
        solver.step()
    return model, solver


@pytest.mark.parametrize("fraction", [None, 0.02])
def test_each_transient_step_is_within_its_newton_tolerance(fraction):
    _, solver = dry_run(fraction, check=True)
    ratios = solver.newton.ratios
    assert len(ratios) == 2 * STEPS  # d and T measured in every step
    # true error of the accepted iterate over its tolerance, fraction * tol (scale_f + |U_f|), in every
    # step (measured at most 0.64 with the default, 0.1; an estimate taking the first ratio of
    # updates at face value reached 6.3)
    assert max(ratios) <= 1.0, ratios


def test_update_test_costs_little_accuracy_and_saves_iterations():
    tight_model, tight = dry_run(0.0)  # the residual test alone (1e-10 relative, or round-off)
    fast_model, fast = dry_run()
    fraction = fast.newton_step_fraction
    tip_tight, tip_fast = np.array(tight_model.tip_displacement()), np.array(fast_model.tip_displacement())
    # Each step leaves an error below fraction * tol (scale_d + |d|) (the test above); STEPS of them,
    # carried on by a stable scheme without growth, stay below STEPS * fraction of the step tolerance.
    # (Measured: 0.044 with fraction 0.1, 0.0034 with 0.05; accepting the first update of every step
    # gives 4.6.)
    step_tolerance = tight.tolerance * (tight.scales["d"] + np.abs(tip_tight).max())
    assert np.linalg.norm(tip_fast - tip_tight) < STEPS * fraction * step_tolerance
    # iterations are counted, not timed: the tight run spends many near round-off (measured 60 vs 33)
    assert fast.newton.total.iterations < 0.75 * tight.newton.total.iterations


def test_a_selected_factorisation_serves_again_and_keeps_the_promise():
    # two keys (as two step sizes): returning to the first solves on its kept factorisation, with the
    # contraction rate measured with it, and the update test's promise still holds
    form, product, exact = cubic_problem()
    newton = NewtonSolver(form, product, "umfpack", tolerance=1e-15, max_iterations=40, factorizations=2)
    state = ng.GridFunction(product.space)
    assert not newton.select("a")
    assert newton.solve(state, update_tolerance={"u": 1e-7}).factorizations >= 1
    values = state.vec.FV().NumPy()
    assert not newton.select("b")
    values += 1e-3 * np.sin(np.arange(len(values)))
    assert newton.solve(state, update_tolerance={"u": 1e-7}).factorizations >= 1
    assert newton.select("a")
    values += 1e-3 * np.cos(np.arange(len(values)))
    again = newton.solve(state, update_tolerance={"u": 1e-7})
    assert again.factorizations == 0 and again.criterion == "update"
    assert error(state, exact) <= 1e-7
