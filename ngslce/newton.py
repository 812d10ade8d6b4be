"""Newton and quasi-Newton iteration on an NGSolve nonlinear form, with failure reports.

The floor of an implicit step is one residual evaluation plus one back-substitution; a factorisation
costs 5-30x more (doc/design.md §3). So the solver keeps its factorised Jacobian across iterations and
across calls (``reuse_jacobian``) and refreshes it only when the residual stops contracting fast enough,
when a step with the old Jacobian fails to reduce the residual, or when the caller invalidates it
(e.g. after a large change of step size). A caller may keep several factorisations, one per key
(:meth:`NewtonSolver.select`: a time step keys them by its dt, and returns to one when dt returns). A
refresh refactorises in the ordering and symbolic analysis of the previous factorisation (the sparsity
does not change), at a fraction of the cost of a new one.
Every step is safeguarded by a backtracking line search on the residual norm (non-monotone: full
Newton steps on large rotations may raise the residual for a few iterations before it converges
quadratically). A failure raises :class:`NewtonFailure` carrying the residual norm of each field.

Two stopping tests. The residual test (statics, and the fallback everywhere) asks for a relative
reduction of the residual norm, or its stagnation at round-off. A time step needs less: its own
solution is only accurate to the step's local error tolerance, so the caller may pass an absolute
tolerance per field (``update_tolerance``), and the iteration stops once the estimated remaining error
of the iterate, theta / (1 - theta) |du| with theta the measured contraction rate of the updates, is
below it in every field (the test of RADAU5, Hairer & Wanner 1996 §IV.8, and of SUNDIALS' CVODE). With
a reused Jacobian the iteration contracts only linearly, so this saves most of the iterations a tight
residual reduction spends near round-off, and the residual of the last iterate is not even evaluated.
"""

from __future__ import annotations

import logging
import math
import sys
import time
from dataclasses import dataclass, field

import ngsolve as ng

from .factorizations import FactorizationCache

log = logging.getLogger(__name__)

#: Safety factor on the round-off level eps * |J|_F * |u| of a residual evaluation.
ROUNDOFF_FACTOR = 10.0
#: The contraction estimate never drops below this fraction of the previous one in one iteration, and
#: starts from 1 (unknown) at each refresh (CVODE's CRDOWN and its reset): a single lucky ratio must not
#: end the iteration.
THETA_MEMORY = 0.3
#: A call starts from the rate carried over from the previous one (same factorisation) raised to this
#: power, i.e. more pessimistic (RADAU5 does so to its FACCON each step): the reused Jacobian grows
#: staler from call to call, and a call that ends after two updates measures no new rate (below).
CARRIED_THETA_POWER = 0.8


class _Contraction:
    """Running estimate theta of the contraction rate |du_(k+1)| / |du_k| of one factorisation's updates.

    The ratio of the first two updates of a call never lowers theta: the first update mostly removes
    the predictor's error, where a reused Jacobian is accurate, and measured on a dry lit beam and on the
    submerged one that ratio was 0.008-0.05 while the later ones were 0.1-0.45 (taken at face value it
    ended steps with 6 times the error it promised). Later ratios lower it, by THETA_MEMORY at most.
    ``carried``: the rate at the end of the previous call with this factorisation (1: unknown).
    """

    def __init__(self, carried: float):
        self.theta = carried ** CARRIED_THETA_POWER
        self.last = None  # weighted size of the previous full update of this call
        self.ratios = 0

    def restart(self, theta: float = 1.0) -> None:
        """A new factorisation (theta unknown), or a damped step (no previous full update)."""
        self.theta, self.last, self.ratios = theta, None, 0

    def estimate(self, size: float) -> float:
        """theta for the update of weighted size ``size`` (also recorded as the previous update)."""
        if self.last is not None:
            ratio = size / self.last if self.last > 0 else 0.0
            self.theta = max(ratio, self.theta if self.ratios == 0 else THETA_MEMORY * self.theta)
            self.ratios += 1
        self.last = size
        return self.theta


@dataclass
class NewtonStats:
    """What one solve did (times in seconds of wall clock)."""

    iterations: int = 0
    factorizations: int = 0
    residuals: list[float] = field(default_factory=list)
    time_residual: float = 0.0
    time_assembly: float = 0.0
    time_factorization: float = 0.0
    time_solve: float = 0.0
    converged: bool = False
    #: which test ended a converged solve: "residual", "round-off" or "update"
    criterion: str = ""
    #: Newton steps taken by GMRES on a kept factorisation, their GMRES iterations, and the GMRES
    #: solves that missed their accuracy (then refactorised)
    krylov_steps: int = 0
    krylov_iterations: int = 0
    krylov_failures: int = 0
    #: the two operations of a step's floor, counted (GMRES iterations included: one of each), so that
    #: their average cost within a run is time_residual / residual_evaluations etc.
    residual_evaluations: int = 0
    back_substitutions: int = 0


class NewtonFailure(RuntimeError):
    """Newton did not converge; ``field_residuals`` names the residual norm of each field."""

    def __init__(self, message: str, field_residuals: dict[str, float], stats: NewtonStats):
        self.field_residuals = field_residuals
        self.stats = stats
        worst = ", ".join(f"{k}: {v:.3e}" for k, v in field_residuals.items())
        super().__init__(f"{message} (residual by field: {worst})")


class NewtonSolver:
    """Damped (quasi-)Newton for ``form(u) = 0`` on the free dofs of a product space.

    Parameters
    ----------
    form : ngsolve.BilinearForm
        The nonlinear residual form.
    product : ngslce.fields.ProductSpace
        Its space (for free dofs and per-field reports).
    solver : str
        A concrete direct solver name (see :func:`ngslce.linalg.resolve_solver`).
    tolerance : float
        Converged when the residual norm falls below ``tolerance`` times the reference norm, or when
        it stagnates below the round-off level eps |J|_F |u| of evaluating it.
    max_iterations : int
        Iterations per call.
    reuse_jacobian : bool
        Keep the factorisation across iterations and calls.
    slow_contraction : float
        A residual ratio above this refreshes a reused Jacobian.
    max_growth : float
        A step with a fresh Jacobian is accepted while the residual stays below this multiple of the
        initial residual or the reference norm (a non-monotone safeguard); otherwise it is halved.
    freedofs : ngsolve.BitArray, optional
        The unknowns solved for (default: the space's free dofs).
    total : NewtonStats, optional
        Where the work of all solves is added up (default: a new record).
    krylov_iterations : int
        When the reused factorisation's (chord) step contracts slowly, or when the caller says the
        factorisation is for another step size (:attr:`stale_dt`), solve the Newton steps by up to this
        many GMRES iterations on the current Jacobian (:mod:`ngslce.krylov`) instead of refactorising;
        0: never. The factorisation is refreshed when GMRES misses its accuracy or needs more than half
        of these iterations. A chord step costs one back-substitution, a GMRES step a residual and a
        back-substitution per iteration: chord steps are kept while they contract well.
    factorizations : int
        How many factorisations to keep, one per key the caller selects (:meth:`select`; a time step
        selects its dt): :class:`ngslce.factorizations.FactorizationCache`. 1: only the current one.
    """

    def __init__(self, form, product, solver: str, tolerance: float = 1e-9, max_iterations: int = 25,
                 reuse_jacobian: bool = True, slow_contraction: float = 0.25, max_growth: float = 10.0,
                 freedofs=None, total: NewtonStats | None = None, krylov_iterations: int = 0,
                 factorizations: int = 1):
        self.form, self.product, self.solver = form, product, solver
        self.tolerance, self.max_iterations = tolerance, max_iterations
        self.reuse_jacobian, self.slow_contraction = reuse_jacobian, slow_contraction
        self.max_growth = max_growth
        # the unknowns solved for (default: the space's free dofs; a subset, e.g. the mesh rows)
        self.freedofs = product.space.FreeDofs() if freedofs is None else freedofs
        self.projector = ng.Projector(self.freedofs, True)
        # a state's size below which round-off is judged at this size (the characteristic field scales)
        self.state_scale = sum(req.scale for req in product.requests.values())
        #: the work of all solves (a caller may pass its own to go on counting, e.g. after a remesh)
        self.total = NewtonStats() if total is None else total
        #: the kept factorisations (one per key, e.g. per step size; see select): the current entry holds
        #: the factorisation in use, its matrix norm and the contraction rate measured with it
        self.factorizations = FactorizationCache(solver, self.freedofs, factorizations)
        self.krylov = None
        #: set by the caller when the factorisation was made at another step size (the mass terms
        #: differ): the solve then starts with GMRES steps, if it has them
        self.stale_dt = False
        if krylov_iterations > 0 and reuse_jacobian:
            from .krylov import KrylovStep

            self.krylov = KrylovStep(form, self.freedofs, max_iterations=krylov_iterations)

    @property
    def inverse(self):
        """The factorised Jacobian in use (an NGSolve inverse operator); None until the current entry is
        factorised, and after :meth:`invalidate` or a :meth:`select` that found none."""
        entry = self.factorizations.current
        return entry.factor if entry.ready else None

    @property
    def matrix_norm(self) -> float:
        """Frobenius norm of the factorised Jacobian's matrix (the round-off level of a residual); read
        only once the current entry is factorised (:attr:`inverse` not None)."""
        return self.factorizations.current.norm

    def invalidate(self) -> None:
        """Forget the factorised Jacobian (the next iteration assembles and factorises anew)."""
        self.factorizations.current.ready = False
        self.factorizations.current.theta = 1.0

    def select(self, key) -> bool:
        """Go on with the factorisation kept under ``key`` (e.g. a step size), with the contraction rate
        measured with it; True if there is one, else the next iteration factorises anew under ``key``."""
        return self.factorizations.select(key)

    def forget_contraction(self) -> None:
        """Keep the Jacobian but not its measured contraction rate (the problem changed, e.g. dt)."""
        self.factorizations.current.theta = 1.0

    def _residual(self, vec, out, stats) -> float:
        t0 = time.perf_counter()
        self.form.Apply(vec, out)
        out.data = self.projector * out
        stats.time_residual += time.perf_counter() - t0
        stats.residual_evaluations += 1
        return ng.Norm(out)

    def _refresh(self, vec, stats) -> None:
        t0 = time.perf_counter()
        self.form.AssembleLinearization(vec)
        t1 = time.perf_counter()
        self.factorizations.refresh(self.form.mat)
        stats.time_assembly += t1 - t0
        stats.time_factorization += time.perf_counter() - t1
        stats.factorizations += 1

    def _roundoff_floor(self, u) -> float:
        """Residual norm that round-off alone produces at ``u`` (eps |J|_F |u|, times a safety factor)."""
        return ROUNDOFF_FACTOR * sys.float_info.epsilon * self.matrix_norm * max(ng.Norm(u), self.state_scale)

    def field_residuals(self, vec) -> dict[str, float]:
        """Residual norm of each field at ``vec`` (free dofs only)."""
        res = vec.CreateVector()
        self.form.Apply(vec, res)
        res.data = self.projector * res
        return {name: ng.Norm(res[self.product.dof_range(name)]) for name in self.product.index}

    def _update_ranges(self, update_tolerance) -> list[tuple[slice, float]]:
        """(dof range, absolute tolerance) per field of an ``update_tolerance`` mapping."""
        ranges = []
        for name, tol in update_tolerance.items():
            if name not in self.product.index:
                raise KeyError(f"update_tolerance names {name!r}, not a field of this space "
                               f"(fields: {', '.join(self.product.index)})")
            if not (tol > 0 and math.isfinite(tol)):
                raise ValueError(f"update_tolerance[{name!r}] = {tol!r} must be a finite number > 0")
            rng = self.product.dof_range(name)
            if rng.stop > rng.start:
                ranges.append((rng, float(tol)))
        return ranges

    @staticmethod
    def _weighted(vec, ranges) -> float:
        """max over fields of |vec_f|_max / tol_f (<= 1: within the tolerances)."""
        array = vec.FV().NumPy()
        return max(float(abs(array[rng.start:rng.stop]).max()) / tol for rng, tol in ranges)

    def solve(self, gf: ng.GridFunction, label: str = "", reference_norm: float = 0.0,
              update_tolerance=None) -> NewtonStats:
        """Iterate on ``gf`` (its Dirichlet values are kept) until converged; raise NewtonFailure if not.

        Parameters
        ----------
        gf : ngsolve.GridFunction
            Initial guess; holds the solution on return.
        label : str
            Names the solve in messages.
        reference_norm : float
            Residual scale of the problem: the residual test is met when the residual is below
            ``tolerance * max(initial residual, reference_norm)`` (or stagnates at round-off).
        update_tolerance : dict of str to float, optional
            Absolute tolerance per field (the field's internal units, max norm over its dofs). When
            given, the solve also ends when the estimated remaining error theta / (1 - theta) |du_f|
            of the updated iterate is below ``update_tolerance[f]`` in every field named (theta: the
            contraction rate of the updates, see :class:`_Contraction`: unknown after each
            factorisation, carried over between calls with the same one; fields not named are not
            measured).
        """
        stats = NewtonStats()
        u = gf.vec
        res, trial_res, du, trial = (u.CreateVector() for _ in range(4))
        ranges = self._update_ranges(update_tolerance) if update_tolerance else []
        norm = self._residual(u, res, stats)
        stats.residuals.append(norm)
        target = self.tolerance * max(norm, reference_norm)
        rate = _Contraction(self.factorizations.current.theta if self.inverse is not None else 1.0)
        krylov_active = self.krylov is not None and self.stale_dt
        chord_ratio = None  # the residual ratio of the last full step without GMRES
        while norm > target or not math.isfinite(norm):
            if stats.iterations >= self.max_iterations or not math.isfinite(norm):
                break
            fresh = self.inverse is None
            if fresh:
                self._refresh(u, stats)
                rate.restart()
                krylov_active = self.stale_dt = False  # a Jacobian of this state and step size
            t0 = time.perf_counter()
            du.data = self.inverse * res
            stats.time_solve += time.perf_counter() - t0
            stats.back_substitutions += 1
            krylov_iterations = self._krylov_step(u, res, du, stats) if krylov_active and not fresh else 0
            if krylov_iterations < 0:  # GMRES missed its accuracy: refactorise at u
                self._refresh(u, stats)
                rate.restart()
                fresh, krylov_active, self.stale_dt = True, False, False
                krylov_iterations = 0
                t0 = time.perf_counter()
                du.data = self.inverse * res
                stats.time_solve += time.perf_counter() - t0
                stats.back_substitutions += 1
            if ranges:
                size = self._weighted(du, ranges)
                theta = rate.estimate(size)
                if chord_ratio is not None and not fresh and krylov_iterations == 0:
                    # the residual's last ratio on this factorisation measures the same contraction: a
                    # slow chord (a kept factorisation of an earlier state) is not judged by its updates
                    # alone, whose first ratios underestimate it
                    theta = max(theta, chord_ratio)
                # theta / (1 - theta) |du|: the geometric tail of the remaining updates, the error
                # after this one; accepted without evaluating its residual
                if theta < 1.0 and theta / (1.0 - theta) * size <= 1.0:
                    u.data = u - du
                    stats.iterations += 1
                    stats.criterion = "update"
                    break
            step, accepted = 1.0, False
            while step >= 1 / 64:
                trial.data = u - step * du
                trial_norm = self._residual(trial, trial_res, stats)
                # Full Newton steps may raise the residual for a while on large rotations: accept
                # them unless it grows past max_growth times the initial one. With a reused
                # Jacobian, only a decrease is accepted.
                bound = self.max_growth * max(stats.residuals[0], reference_norm) if fresh else norm
                if math.isfinite(trial_norm) and trial_norm < bound:
                    accepted = True
                    break
                if not fresh:
                    break  # first suspect the old Jacobian, not the step length
                step /= 2
            stats.iterations += 1
            if not accepted:
                if fresh:
                    break
                self.invalidate()
                continue
            if step < 1.0:
                rate.restart(rate.theta)  # a damped step tells nothing about the full step's contraction
            contraction = trial_norm / norm
            chord_ratio = contraction if krylov_iterations == 0 and step == 1.0 else None
            u.data = trial
            res, trial_res = trial_res, res  # no copy
            norm = trial_norm
            stats.residuals.append(norm)
            if contraction > 0.5 and norm <= self._roundoff_floor(u):
                # stagnating at the round-off level of evaluating the residual: nothing left to reduce
                # (the floor alone is pessimistic, so a still-contracting iteration goes on)
                stats.criterion = "round-off"
                break
            if krylov_iterations > 0:
                # a GMRES step is (nearly) the current Jacobian's: slow contraction is the problem's
                # nonlinearity, not staleness. Refactorise when GMRES starts to cost more than the
                # fresh factorisation would save.
                if 2 * krylov_iterations > self.krylov.max_iterations:
                    self.invalidate()
                    krylov_active = self.stale_dt = False
            elif not self.reuse_jacobian or contraction > self.slow_contraction:
                if self.krylov is not None and not fresh:
                    krylov_active = True  # the stale chord: GMRES from the next iteration on
                else:
                    self.invalidate()  # the next iteration refreshes
        if not stats.criterion and norm <= target:
            stats.criterion = "residual"
        stats.converged = bool(stats.criterion)
        self._accumulate(stats)
        if not stats.converged:
            self.invalidate()
            self.factorizations.drop_current()  # a retry starts from a fresh analysis too
            raise NewtonFailure(f"Newton did not converge{' at ' + label if label else ''} after "
                                f"{stats.iterations} iterations: residual {norm:.3e}, target {target:.3e}",
                                self.field_residuals(u), stats)
        if self.inverse is not None:
            # A call that needed GMRES found the chord slow, and its rate drifts as the factorisation
            # ages: the next call measures it afresh (1: unknown). Carrying the GMRES rate (0.07, near
            # Newton's) or the last chord rate over let a chord step end at 1.18 times its tolerance
            # on the dry beam (tests/test_newton.py).
            self.factorizations.current.theta = 1.0 if stats.krylov_steps else rate.theta
        log.debug("%s: %d iterations, %d factorisations, residual %.2e (%s test)", label, stats.iterations,
                  stats.factorizations, norm, stats.criterion)
        return stats

    def _krylov_step(self, u, res, du, stats) -> int:
        """GMRES on the current Jacobian from the stale step ``du`` (in place); returns its iterations,
        0 without Krylov, -1 if it missed its accuracy (``du`` then still the stale step)."""
        if self.krylov is None:
            return 0
        krylov = self.krylov
        residual0, solve0 = krylov.time_residual, krylov.time_solve
        ok = krylov.improve(u, res, du, self.inverse)
        stats.time_residual += krylov.time_residual - residual0
        stats.time_solve += krylov.time_solve - solve0
        stats.krylov_iterations += krylov.iterations
        stats.residual_evaluations += krylov.iterations  # one matrix-free product each
        stats.back_substitutions += krylov.iterations  # one preconditioning each
        if not ok:
            stats.krylov_failures += 1
            return -1
        stats.krylov_steps += 1
        return max(krylov.iterations, 1)

    def _accumulate(self, stats: NewtonStats) -> None:
        t = self.total
        t.iterations += stats.iterations
        t.factorizations += stats.factorizations
        t.krylov_steps += stats.krylov_steps
        t.krylov_iterations += stats.krylov_iterations
        t.krylov_failures += stats.krylov_failures
        t.residual_evaluations += stats.residual_evaluations
        t.back_substitutions += stats.back_substitutions
        for name in ("time_residual", "time_assembly", "time_factorization", "time_solve"):
            setattr(t, name, getattr(t, name) + getattr(stats, name))
