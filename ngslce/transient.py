"""One time step: generalized-alpha with error-controlled step size, rejection and retry.

Each step solves the coupled residual at the alpha levels with (quasi-)Newton, reusing the factorised
Jacobian of its step size, to a fraction of the step's error tolerance (``solver.newton_step_fraction``).
Step sizes come from a ladder (``time.dt_ladder``) and a factorisation is kept per size
(``solver.factorizations``, :mod:`ngslce.factorizations`): a self-oscillating run's dt goes up and down
through the same few sizes every cycle, and a step returning to one reuses its factorisation. The
local error is estimated from the difference between the converged state and an explicit second-order
predictor built from the last two rates (Milne's device; the factor 1/6 is the trapezoidal rule's, an
indicator rather than an exact constant), per field in the max norm relative to the field's size:
``|e_f| / (tol * (scale_f + |U_f|))`` with a characteristic magnitude scale_f per field. A step
whose error exceeds 1 is rejected and retried smaller; a Newton failure halves the step. The next step size comes from :mod:`ngslce.stepsize` (PI control with a dead
band, so that the factorised Jacobian, which depends on dt, survives most steps).

Self-shadowing (``light.shadow_coupling``). The lit fractions are a function of the beam's shape that
the Jacobian does not contain. ``"in-step"`` (default) makes a step use the shadow of its own state:
the fractions are computed from the outline at the step's evaluation level, x_{n+a} = x_n + a (x_{n+1}
- x_n) (positions are affine in d; a is d's generalized-alpha level), first from the predictor, then
from each converged iterate, and the step is re-solved, warm-started with the same factorisation, until
no facet's fraction changes by more than ``light.shadow_tolerance``; a step that does not settle within
``light.shadow_iterations`` re-solves is rejected and retried with half the step. ``"lagged"`` takes the
fractions from the previous step's end, a one-step delay in the feedback loop (first order in dt). After
every accepted step the fractions are those of its end state, so that recorded powers are the state's.

The solver works on one model and its :class:`~ngslce.history.StepHistory`; stepping to an end time,
with remeshing as an event between steps, is :mod:`ngslce.driver`'s.
"""

from __future__ import annotations

import logging
import time

import numpy as np

from . import units
from .contracts import SteppedModel
from .history import StepHistory
from .initial_rates import set_consistent_rates
from .newton import NewtonFailure, NewtonSolver
from .step_records import StepRecord, TransientStats
from .stepsize import StepController
from .timestepping import COMPANION_SUFFIX, AlphaView

log = logging.getLogger(__name__)


#: Newton's residual ratio above which a step on a kept factorisation turns to GMRES steps (with
#: solver.krylov_iterations > 0), or a fresh factorisation is made again. Counted on the self-
#: oscillating demo (oscillation_cost.py's scene, quick mesh, 2 s, 12 kept factorisations; residual
#: evaluations + 8.5 x factorisations, a factorisation costing about 8.5 floors): 14,100 at 0.25,
#: 12,800 at 0.4, 12,100 at 0.6, 11,200 at 0.8, 13,400 at 0.95, the frequency within 0.03 %. But at 0.8
#: the near-vacuum water of tests/test_fsi.py stagnated in pf over 25 chord iterations (the step failed
#: and was halved, and the fixed-step comparisons there broke); 0.4 keeps it converging. The update
#: test's rate estimate accounts for a slower contraction (its promise per step: tests/test_newton.py).
CHORD_CONTRACTION_BEFORE_GMRES = 0.4
#: without GMRES the chord step alone: refreshed above this ratio (NewtonSolver's default)
CHORD_CONTRACTION = 0.25


class StepSizeUnderflow(RuntimeError):
    """The step size fell below time.dt_min."""


class _ShadowUnsettled(RuntimeError):
    """The in-step shadow iteration did not reach light.shadow_tolerance (the step is retried smaller)."""


class TransientSolver:
    """Integrates a model in time, step by step.

    Parameters
    ----------
    model : SteppedModel
        Built for a transient scene (its product space holds the companion velocity fields).
    stats : TransientStats, optional
        The run's counters to continue (after a remesh); a new run starts empty.
    """

    def __init__(self, model: SteppedModel, stats: TransientStats | None = None):
        if not isinstance(model, SteppedModel):
            raise TypeError(f"{type(model).__name__} lacks members of ngslce.contracts.SteppedModel")
        self.model = model
        scene = model.scene
        ts = scene.time
        self.history = StepHistory.on(model.product.space, units.to_internal(ts.dt_initial, "time"))
        self.view = AlphaView(model.product, model.scheme, ts.rho_inf, self.history)
        form = model.residual_form(self.view)
        regions = {n: "|".join(r.regions) for n, r in model.product.requests.items()}
        kinematics = self.view.kinematics(regions)
        if kinematics is not None:
            form += kinematics
        self.stats = stats if stats is not None else TransientStats()
        self.newton = NewtonSolver(form, model.product, model.solver_name, scene.solver.newton_tolerance,
                                   scene.solver.max_iterations, reuse_jacobian=scene.solver.reuse_jacobian,
                                   total=self.stats.newton, krylov_iterations=scene.solver.krylov_iterations,
                                   factorizations=scene.solver.factorizations,
                                   slow_contraction=(CHORD_CONTRACTION_BEFORE_GMRES
                                                     if scene.solver.krylov_iterations else CHORD_CONTRACTION))
        #: factorisations kept per step size (solver.factorizations): a step returning to one reuses it
        self.keep_factorizations = scene.solver.factorizations > 1
        # dt / dt_J within which a kept factorisation is used: with GMRES on the current Jacobian it
        # only preconditions, and the spread of its eigenvalues, ~dt_J/dt on the mass-dominated modes,
        # costs a few iterations up to a factor 2; the chord step alone contracts at |1 - dt_J/dt| and
        # is kept within the solver's own refresh threshold (slow_contraction: [0.8, 1.33])
        if self.newton.krylov is not None:
            self._jacobian_band = (0.5, 2.0)
        else:
            band = self.newton.slow_contraction
            self._jacobian_band = (1.0 / (1.0 + band), 1.0 / (1.0 - band))
        #: Newton's update test: the fields the step-size control measures (as in _error), each to
        #: newton_step_fraction of the step's tolerance there; 0 switches it off (residual test only)
        self.newton_step_fraction = scene.solver.newton_step_fraction
        self.dt_min = units.to_internal(ts.dt_min, "time")
        self.dt_max = units.to_internal(ts.dt_max, "time")
        self.tolerance, self.adaptive = ts.tolerance, ts.adaptive
        self.quadratic_predictor = ts.predictor == "quadratic"
        self.controller = StepController(ts.min_growth, ts.dt_ladder, units.to_internal(1e-3, "time"))
        #: at a new dt, refactorise at once rather than bridge the step with GMRES (solver.on_new_dt)
        self.refactorise_on_new_dt = scene.solver.on_new_dt == "refactorise"
        self.scales = {name: req.scale for name, req in model.product.requests.items()}
        self._dt_used_by_jacobian = None
        #: the in-step shadow fixed point (see the module docstring); off without shadows or when lagged
        self.shadow_in_step = model.self_shadowing and scene.light.shadow_coupling == "in-step"
        if self.shadow_in_step:
            light = scene.light
            self.shadow_tolerance = (light.shadow_tolerance if light.shadow_tolerance is not None
                                     else 10.0 * ts.tolerance)
            self.shadow_iterations = light.shadow_iterations
            self._shadow_level = self.view.level("d")
        self._outline_prev = None  # the beam outline at U_n (mm), for the in-step shadow
        self.closing = False  # the step to come ends a stretch of integration (may be below dt_min)
        self._measured = self._measured_dofs()
        #: the product space's Dirichlet (non-free) dofs
        self._fixed = model.product.fixed_dofs()
        # a field's size is measured from the material configuration: after a remesh d starts from the
        # current reference, and its (much smaller) remainder would tighten the tolerance on d
        self._size_offset = {"d": model.reference_shift()}

    # the history's scalars, as the solver's (read by observers and tests)
    @property
    def time(self) -> float:
        """t_n (ms)."""
        return self.history.time

    @property
    def dt(self) -> float:
        """The step size the next step tries (ms)."""
        return self.history.dt

    @dt.setter
    def dt(self, value: float) -> None:
        # a python float: numpy.float64 * BaseVector silently yields a numpy array, not an expression
        self.history.dt = float(value)

    def _measured_dofs(self) -> dict:
        """The dof indices whose local error the step-size control measures, per field.

        Not measured: algebraic fields (no local error of their own), companion velocities (the rate of
        a displacement whose error is measured; their stiff, damped high modes would otherwise dictate
        the step), fields the model names as unmeasured (the shared velocity v with a fluid), and the
        mesh equation's rows (the water's interior d follows the interface algebraically; it is not a
        physical unknown), and Dirichlet dofs.
        """
        product, rows = self.model.product, self.model.static_rows
        excluded = set() if rows is None else {i for i in range(len(rows)) if rows[i]}
        excluded |= set(product.fixed_dofs().tolist())  # Dirichlet dofs: no error of their own
        out = {}
        for name, order in self.view.orders.items():
            if order == 0 or name.endswith(COMPANION_SUFFIX) or name in self.model.unmeasured_fields:
                continue
            rng = product.dof_range(name)
            idx = np.array([i for i in range(rng.start, rng.stop) if i not in excluded], dtype=np.int64)
            if len(idx):
                out[name] = idx
        return out

    def _size(self, name: str, values: np.ndarray) -> float:
        """max |U_f| over a field's measured dofs, from the material configuration."""
        return float(np.abs(values[self._measured[name]]).max()) + self._size_offset.get(name, 0.0)

    # ------------------------------------------------------------------ start and continuation
    def initialize(self) -> None:
        """Take the model's state as U(0), at rest, and compute consistent initial rates."""
        h = self.history
        h.state.vec.data = self.model.state.vec
        self.model.set_time(h.time)
        set_consistent_rates(self.model, self.view)
        h.older_rate.vec.data = h.rate.vec
        self._shadow_of_state()

    def checkpoint(self) -> dict:
        """Everything needed to continue exactly from the current step (numpy arrays, internal units)."""
        return self.history.as_arrays()

    def restore(self, data: dict) -> None:
        """Continue from :meth:`checkpoint` data (same scene, same dofs)."""
        self.history.load(data)
        self.model.state.vec.data = self.history.state.vec
        self.model.set_time(self.history.time)
        self._shadow_of_state()

    # ------------------------------------------------------------------ shadow
    def _shadow_of_state(self) -> None:
        """Lit fractions of the current (accepted) state, which is U_n of the next step."""
        t0 = time.perf_counter()
        self.model.update_shadow()
        if self.shadow_in_step:
            self._outline_prev = self.model.shadow_outline()
        self.stats.time_shadow += time.perf_counter() - t0

    def _shadow_in_step(self) -> float:
        """Lit fractions from the outline of the current iterate at the step's evaluation level; returns
        the largest change of a facet's fraction."""
        t0 = time.perf_counter()
        outline = self.model.shadow_outline()
        if self._shadow_level != 1.0:
            outline = self._outline_prev + self._shadow_level * (outline - self._outline_prev)
        change = self.model.update_shadow(outline)
        self.stats.time_shadow += time.perf_counter() - t0
        return change

    def _settle_shadow(self, stats, label, update_tolerance) -> tuple[int, float]:
        """Re-solve the step while its own shadow changes (warm start, same factorisation); returns the
        number of re-solves and the last change, and adds their Newton work to ``stats``. Raises
        _ShadowUnsettled."""
        for resolves in range(self.shadow_iterations + 1):
            change = self._shadow_in_step()
            if change <= self.shadow_tolerance:
                return resolves, change
            if resolves == self.shadow_iterations:
                break
            more = self.newton.solve(self.model.state, label=f"{label} (shadow re-solve {resolves + 1})",
                                     update_tolerance=update_tolerance)
            stats.iterations += more.iterations
            stats.factorizations += more.factorizations
        raise _ShadowUnsettled(f"lit fractions still changed by {change:.3g} > light.shadow_tolerance = "
                               f"{self.shadow_tolerance:g} after {self.shadow_iterations} re-solves")

    # ------------------------------------------------------------------ one step
    def _predict(self, dt: float) -> None:
        """Initial guess for U_{n+1} of the dynamic fields: with ``time.predictor = "quadratic"`` (and a
        step before) the error estimate's predictor, U_n + dt dU/dt_n + dt^2 / (2 dt_(n-1)) (dU/dt_n -
        dU/dt_(n-1)), else U_n + dt dU/dt_n; U_n for the algebraic ones."""
        h, state = self.history, self.model.state
        if self.quadratic_predictor and h.last_dt is not None:
            # the converged step lies within ~6 tol of this guess (the error test), while the linear
            # guess is off by dt^2/2 d2U/dt2: Newton's first update is smaller, and so is the shadow's
            self._extrapolate(dt, state.vec)
        else:
            state.vec.data = h.state.vec + dt * h.rate.vec
        for name, order in self.view.orders.items():
            if order == 0:
                rng = self.model.product.dof_range(name)
                state.vec[rng] = h.state.vec[rng]
        # Dirichlet dofs keep U_n (a model with time-dependent boundary data writes them in set_time,
        # after this): Newton never updates them, so a rate left on them (a remesh projects the water's
        # rates onto the new walls) would move walls and clamp at every step -- on the fine level the
        # tank's bottom drifted at ~2 mm/ms and forced a remesh every few steps
        values = state.vec.FV().NumPy()
        values[self._fixed] = h.state.vec.FV().NumPy()[self._fixed]

    def _extrapolate(self, dt: float, out) -> None:
        """``out`` = the explicit second-order predictor of U_{n+1} from the last two rates."""
        h = self.history
        out.data = h.state.vec + dt * h.rate.vec + (0.5 * dt * dt / h.last_dt) * (h.rate.vec - h.older_rate.vec)

    def _error(self, dt: float) -> float:
        """Weighted local-error indicator of the converged step (<= 1: acceptable)."""
        h = self.history
        if h.last_dt is None:
            return 0.0  # no history for the predictor on the first step
        pred = h.state.vec.CreateVector()
        self._extrapolate(dt, pred)
        diff = pred.CreateVector()
        diff.data = self.model.state.vec - pred
        diff_values, state = diff.FV().NumPy(), self.model.state.vec.FV().NumPy()
        worst = 0.0
        for name, idx in self._measured.items():  # see _measured_dofs
            err = float(np.abs(diff_values[idx]).max()) / 6.0
            worst = max(worst, err / (self.tolerance * (self.scales[name] + self._size(name, state))))
        return worst

    def _accept(self, dt: float) -> None:
        h = self.history
        rate, accel = self.view.new_rates(self.model.state, dt)
        h.older_rate.vec.data = h.rate.vec
        h.state.vec.data = self.model.state.vec
        h.rate.vec.data = rate
        h.accel.vec.data = accel
        h.last_dt = dt
        h.time += dt
        # the state's own shadow: recorded powers are the state's; lagged, the next step uses it
        self._shadow_of_state()

    def _reject(self, dt: float, factor: float) -> None:
        self.model.state.vec.data = self.history.state.vec
        # adaptive: the retry's size on the controller's ladder; fixed steps stay a plain fraction
        self.dt = self.controller.on_ladder(dt * factor) if self.adaptive else dt * factor
        self.stats.rejected += 1

    def step(self) -> StepRecord:
        """Advance by one accepted step (retrying smaller ones as needed)."""
        h = self.history
        rejected = 0
        t0 = time.perf_counter()
        update_tolerance = None
        if self.newton_step_fraction > 0:
            # the step's own error scale per field, tol * (scale_f + |U_f|), taken at U_n
            previous = h.state.vec.FV().NumPy()
            update_tolerance = {name: self.newton_step_fraction * self.tolerance
                                * (self.scales[name] + self._size(name, previous)) for name in self._measured}
        while True:
            dt = self.dt
            if dt < self.dt_min and not (self.closing and rejected == 0):
                raise StepSizeUnderflow(f"time step {units.to_si(dt, 'time'):.3e} s fell below time.dt_min "
                                        f"at t = {units.to_si(h.time, 'time'):.6f} s")
            # The Jacobian carries the mass terms ~ 1/dt: built at dt_J, it is kept while dt/dt_J
            # stays in the band (see __init__), else refactorised now rather than after a wasted iteration
            built = self._dt_used_by_jacobian
            kept = False
            if self.keep_factorizations and dt != built:
                # one factorisation per dt: the one kept for this dt, made at an earlier state, with the
                # contraction rate measured with it (carried more pessimistically, as from step to
                # step: ngslce.newton.CARRIED_THETA_POWER), else a new one at this dt
                kept = self.newton.select(dt)
                built = self._dt_used_by_jacobian = dt if kept else None
            # A new dt refactorises at once (solver.on_new_dt = "refactorise"), or GMRES bridges its
            # first step ("gmres") and a dt that is kept (the step before used it too) gets its own
            # factorisation; after it, chord steps cost one back-substitution
            new_dt = built is not None and dt != built
            kept_new_dt = self.newton.krylov is not None and new_dt and dt == h.last_dt
            if (built is None or kept_new_dt or (new_dt and self.refactorise_on_new_dt)
                    or not self._jacobian_band[0] <= dt / built <= self._jacobian_band[1]):
                self.newton.invalidate()
            elif dt != h.last_dt and not kept:
                self.newton.forget_contraction()  # its rate was measured at the old dt
            # a kept factorisation of another dt: GMRES steps (if enabled) rather than chord steps
            self.newton.stale_dt = built is not None and dt != built
            self.view.dt.Set(dt)
            self._predict(dt)
            # after the predictor: a model may write boundary values at t_{n+1} into the state here
            self.model.set_time(h.time + dt)
            label = f"t = {units.to_si(h.time + dt, 'time'):.6f} s"
            shadow_solves, shadow_change = 0, 0.0
            try:
                if self.shadow_in_step:
                    self._shadow_in_step()  # the predictor's shadow: a first guess of the step's own
                stats = self.newton.solve(self.model.state, label=label, update_tolerance=update_tolerance)
                if self.shadow_in_step:
                    shadow_solves, shadow_change = self._settle_shadow(stats, label, update_tolerance)
            except NewtonFailure as err:
                self._dt_used_by_jacobian = None  # the solver dropped its factorisation
                self._reject(dt, 0.5)
                rejected += 1
                log.info("step %.3e s failed (%s); retrying with half", units.to_si(dt, "time"), err)
                continue
            except _ShadowUnsettled as err:
                self._reject(dt, 0.5)
                rejected += 1
                self.stats.shadow_rejected += 1
                log.info("step %.3e s at %s: %s; retrying with half", units.to_si(dt, "time"), label, err)
                continue
            if stats.factorizations:
                self._dt_used_by_jacobian = dt  # refactorised during this solve, at this dt
            error = self._error(dt) if self.adaptive else 0.0
            if self.adaptive and error > 1.0:
                retry = self.controller.after_rejection(dt, error)
                self._reject(dt, max(retry, 0.5 * self.dt_min) / dt)
                rejected += 1
                continue
            previous_error = h.last_error
            self._accept(dt)
            h.last_error = error
            if self.adaptive:
                proposed = self.controller.after_acceptance(dt, error, previous_error, rejected > 0)
                if proposed != dt:
                    self.dt = min(self.dt_max, max(proposed, self.dt_min))
            record = StepRecord(h.time, dt, stats.iterations, stats.factorizations, error, rejected,
                                time.perf_counter() - t0, shadow_solves, shadow_change)
            self.stats.steps.append(record)
            return record

    # ------------------------------------------------------------------ a new model (remesh)
    def on_new_model(self, model: SteppedModel, transfer) -> "TransientSolver":
        """A solver for ``model`` (the remeshed water; its state already transferred, mesh equation
        solved) that goes on from this one's history: same time, step sizes and predictor, so the next
        step is an ordinary one. ``transfer(vector, "rate")`` carries rates to the new space."""
        fresh = TransientSolver(model, stats=self.stats)
        fresh.history.load(self.history.transferred(transfer, model.state.vec.FV().NumPy()))
        fresh.model.state.vec.data = fresh.history.state.vec
        fresh.model.set_time(fresh.history.time)
        fresh._shadow_of_state()
        return fresh
