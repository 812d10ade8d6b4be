"""Generalized-alpha: second-order accuracy and the rho_inf damping, on an oscillator and on the beam.

The oscillator m u'' + c u' + k u = 0 is posed on a one-dof NGSolve space and integrated by the same
TransientSolver as the simulations, in both variants.
"""

import math
from types import SimpleNamespace

import numpy as np
import ngsolve as ng
import pytest
from netgen.geom2d import unit_square

from ngslce.fields import FieldRequest, ProductSpace
from ngslce.scene_run import Solver, TimeStepping
from ngslce.timestepping import AlphaParameters, companion_requests
from ngslce.transient import TransientSolver

OMEGA = 2 * math.pi  # rad per internal time unit


class Oscillator:
    """A minimal model: one scalar unknown u(t) with m u'' + c u' + k u = 0 (unit-area mesh)."""

    def __init__(self, scheme, rho_inf, dt, damping=0.0, omega=OMEGA, adaptive=False):
        mesh = ng.Mesh(unit_square.GenerateMesh(maxh=2))
        reqs = [FieldRequest("u", "number", 0, (), (), 2, 1.0)]
        reqs += companion_requests(reqs, scheme)
        space = ng.FESpace([ng.NumberSpace(mesh) for _ in reqs])
        self.product = ProductSpace(space, {r.name: r for r in reqs}, {r.name: i for i, r in enumerate(reqs)})
        self.state = ng.GridFunction(space)
        self.scheme, self.solver_name = scheme, "umfpack"
        self.k, self.c = omega**2, damping
        # the scene's own tables (their defaults for what the test does not set), so that a new option
        # of the stepper needs no change here
        self.scene = SimpleNamespace(
            time=TimeStepping(rho_inf=rho_inf, dt_initial=dt * 1e-3, dt_min=1e-12, dt_max=1.0,
                              tolerance=1e-4, adaptive=adaptive, predictor="quadratic"),
            solver=Solver(newton_tolerance=1e-12, max_iterations=5, reuse_jacobian=True,
                          newton_step_fraction=0.05, krylov_iterations=0))

    def residual_form(self, view):
        form = ng.BilinearForm(self.product.space, symmetric=False)
        form += (view.acceleration("u") + self.c * view.velocity("u") + self.k * view.value("u")) * \
            view.test("u") * ng.dx
        return form

    # the rest of ngslce.contracts.SteppedModel: no mesh equation, no light, no remesh
    unmeasured_fields = ()
    static_rows = None
    self_shadowing = False

    def set_time(self, time):
        pass  # no time-dependent data

    def update_shadow(self, outline=None):
        return 0.0

    def shadow_outline(self):
        return None

    def reference_shift(self):
        return 0.0


def run_oscillator(scheme, rho_inf, steps, periods=2.0, **kwargs):
    """u(T) - exact, for u(0) = 1, u'(0) = 0 (units of the internal time, dt = T/steps)."""
    end = periods * 2 * math.pi / OMEGA
    model = Oscillator(scheme, rho_inf, end / steps, **kwargs)
    model.state.components[0].vec[:] = 1.0
    solver = TransientSolver(model)
    solver.dt = end / steps
    solver.initialize()
    values = [1.0]
    for _ in range(steps):
        solver.step()
        values.append(model.state.components[0].vec[0])
    return np.array(values), solver


@pytest.mark.parametrize("scheme", ["first-order", "second-order"])
@pytest.mark.parametrize("rho_inf", [0.0, 0.5, 1.0])
def test_second_order_convergence_on_an_oscillator(scheme, rho_inf):
    steps = [20, 40, 80, 160]
    errors = []
    for n in steps:
        values, _ = run_oscillator(scheme, rho_inf, n)
        errors.append(abs(values[-1] - 1.0))  # exact u(T) = cos(2 omega pi / omega * 2) = 1
    rate = -np.polyfit(np.log(steps), np.log(errors), 1)[0]
    assert rate >= 1.9, (errors, rate)


def measured_amplification(scheme, rho_inf, omega_dt):
    """The amplification matrix of ngslce's integrator, column by column: one step from each unit state
    (value, rate[, acceleration]) of the oscillator with dt = 1."""
    model = Oscillator(scheme, rho_inf, 1.0, omega=omega_dt)
    solver = TransientSolver(model)
    view = solver.view
    slots = [(view.prev, i) for i in range(len(model.state.vec))] + \
        [(view.prev_rate, i) for i in range(len(model.state.vec))]
    if scheme == "second-order":
        slots = [(view.prev, 0), (view.prev_rate, 0), (view.prev_accel, 0)]
    columns = []
    for gf, i in slots:
        for g in (view.prev, view.prev_rate, view.prev_accel):
            g.vec[:] = 0.0
        gf.vec[i] = 1.0
        solver.history.time, solver.history.dt, solver.history.last_dt = 0.0, 1.0, None
        solver.step()
        columns.append([g.vec[j] for g, j in slots])
    return np.array(columns).T


@pytest.mark.parametrize("scheme", ["first-order", "second-order"])
@pytest.mark.parametrize("rho_inf", [0.0, 0.3, 0.6, 0.9, 1.0])
def test_damping_of_unresolved_modes_is_rho_inf(scheme, rho_inf):
    """For omega dt -> infinity the spectral radius of one step is rho_inf: the defining property."""
    radius = max(abs(np.linalg.eigvals(measured_amplification(scheme, rho_inf, 1e6))))
    # the first-order form approaches rho_inf like (omega dt)^(-1/2): 7e-4 at 1e6 for rho_inf = 0
    assert radius == pytest.approx(rho_inf, abs=1e-3)


#: The published coefficients, written out by hand for three rho_inf (not computed by ngslce):
#: Chung & Hulbert (1993) eq. (25), (17), (20): alpha_m = (2 rho - 1)/(rho + 1), alpha_f = rho/(rho + 1),
#: gamma = 1/2 - alpha_m + alpha_f, beta = (1 - alpha_m + alpha_f)^2 / 4; Jansen, Whiting & Hulbert
#: (2000) eq. (17)-(18): alpha_m = (3 - rho)/(2 (1 + rho)), alpha_f = 1/(1 + rho), gamma = 1/2 + alpha_m
#: - alpha_f. As (alpha_m, alpha_f, gamma[, beta]).
PUBLISHED = {("second-order", 0.0): (-1.0, 0.0, 1.5, 1.0), ("second-order", 0.5): (0.0, 1 / 3, 5 / 6, 4 / 9),
             ("second-order", 0.8): (1 / 3, 4 / 9, 11 / 18, 25 / 81),
             ("first-order", 0.0): (1.5, 1.0, 1.0), ("first-order", 0.5): (5 / 6, 2 / 3, 2 / 3),
             ("first-order", 0.8): (11 / 18, 5 / 9, 5 / 9)}


@pytest.mark.parametrize("key", sorted(PUBLISHED))
def test_coefficients_are_the_published_ones(key):
    scheme, rho_inf = key
    p = (AlphaParameters.second_order if scheme == "second-order" else AlphaParameters.first_order)(rho_inf)
    values = (p.alpha_m, p.alpha_f, p.gamma) + ((p.beta,) if scheme == "second-order" else ())
    assert values == pytest.approx(PUBLISHED[key], abs=1e-15)


def amplification_radius(scheme, rho_inf, omega_dt):
    """Spectral radius of the textbook amplification matrix with the published coefficients, written
    out independently in numpy."""
    if scheme == "second-order":  # Chung-Hulbert on u'' + w^2 u = 0, state (u, v, a), dt = 1
        am, af, g, b = PUBLISHED[scheme, rho_inf]
        w2 = omega_dt**2
        # u1 - b a1 = u0 + v0 + (1/2 - b) a0;  v1 - g a1 = v0 + (1 - g) a0;
        # (1 - am) a1 + w2 (1 - af) u1 = -am a0 - w2 af u0
        lhs = np.array([[1, 0, -b], [0, 1, -g], [w2 * (1 - af), 0, 1 - am]])
        rhs = np.array([[1, 1, 0.5 - b], [0, 1, 1 - g], [-w2 * af, 0, -am]])
    else:  # JWH on y' = A y, A = [[0, 1], [-w^2, 0]], state (y, r = y'), dt = 1
        am, af, g = PUBLISHED[scheme, rho_inf]
        A = np.array([[0, 1], [-omega_dt**2, 0]])
        eye = np.eye(2)
        # y1 - g r1 = y0 + (1 - g) r0;  am r1 - af A y1 = (1 - af) A y0 - (1 - am) r0
        lhs = np.block([[eye, -g * eye], [-af * A, am * eye]])
        rhs = np.block([[eye, (1 - g) * eye], [(1 - af) * A, -(1 - am) * eye]])
    return max(abs(np.linalg.eigvals(np.linalg.solve(lhs, rhs))))


@pytest.mark.parametrize("scheme", ["first-order", "second-order"])
@pytest.mark.parametrize("rho_inf", [0.0, 0.5, 0.8])
@pytest.mark.parametrize("omega_dt", [0.3, 1.0, 3.0, 30.0])
def test_damping_per_step_matches_the_formula(scheme, rho_inf, omega_dt):
    """Numerical damping per step (spectral radius) at resolved and unresolved omega dt equals the
    published scheme's, computed from its defining equations above (round-off tolerance)."""
    radius = max(abs(np.linalg.eigvals(measured_amplification(scheme, rho_inf, omega_dt))))
    assert radius == pytest.approx(amplification_radius(scheme, rho_inf, omega_dt), abs=1e-9)


def test_rho_inf_out_of_range_is_rejected():
    with pytest.raises(ValueError, match="rho_inf"):
        AlphaParameters.first_order(1.2)
    with pytest.raises(ValueError, match="rho_inf"):
        AlphaParameters.second_order(-0.1)
