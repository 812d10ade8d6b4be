"""Newton and quasi-Newton iteration on an NGSolve nonlinear form, with failure reports.

The floor of an implicit step is one residual evaluation plus one back-substitution; a factorisation
costs 5-30x more (design note §3). So the solver keeps its factorised Jacobian across iterations and
across calls (``reuse_jacobian``) and refreshes it only when the residual stops contracting fast enough,
when a step with the old Jacobian fails to reduce the residual, or when the caller invalidates it
(e.g. after a change of step size). Every step is safeguarded by a backtracking line search on the
residual norm (non-monotone: full Newton steps on large rotations may raise the residual for a few
iterations before it converges quadratically). A failure raises :class:`NewtonFailure` carrying the residual norm of each field.
"""

from __future__ import annotations

import logging
import math
import sys
import time
from dataclasses import dataclass, field

import ngsolve as ng

from .linalg import factorize

log = logging.getLogger(__name__)

#: Safety factor on the round-off level eps * |J|_F * |u| of a residual evaluation.
ROUNDOFF_FACTOR = 10.0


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
    """

    def __init__(self, form, product, solver: str, tolerance: float = 1e-9, max_iterations: int = 25,
                 reuse_jacobian: bool = True, slow_contraction: float = 0.25, max_growth: float = 10.0):
        self.form, self.product, self.solver = form, product, solver
        self.tolerance, self.max_iterations = tolerance, max_iterations
        self.reuse_jacobian, self.slow_contraction = reuse_jacobian, slow_contraction
        self.max_growth = max_growth
        self.freedofs = product.space.FreeDofs()
        self.projector = ng.Projector(self.freedofs, True)
        self.inverse = None
        self.matrix_norm = 0.0
        # a state's size below which round-off is judged at this size (the characteristic field scales)
        self.state_scale = sum(req.scale for req in product.requests.values())
        self.total = NewtonStats()

    def invalidate(self) -> None:
        """Forget the factorised Jacobian (the next iteration assembles and factorises anew)."""
        self.inverse = None

    def _residual(self, vec, out, stats) -> float:
        t0 = time.perf_counter()
        self.form.Apply(vec, out)
        out.data = self.projector * out
        stats.time_residual += time.perf_counter() - t0
        return ng.Norm(out)

    def _refresh(self, vec, stats) -> None:
        t0 = time.perf_counter()
        self.form.AssembleLinearization(vec)
        t1 = time.perf_counter()
        self.inverse = factorize(self.form.mat, self.freedofs, self.solver)
        self.matrix_norm = self.form.mat.AsVector().Norm()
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

    def solve(self, gf: ng.GridFunction, label: str = "", reference_norm: float = 0.0) -> NewtonStats:
        """Iterate on ``gf`` (its Dirichlet values are kept) until converged; raise NewtonFailure if not.

        ``reference_norm``: residual scale of the problem; convergence is reached when the residual is
        below ``tolerance * max(initial residual, reference_norm)``.
        """
        stats = NewtonStats()
        u = gf.vec
        res, trial_res, du, trial = (u.CreateVector() for _ in range(4))
        norm = self._residual(u, res, stats)
        stats.residuals.append(norm)
        target = self.tolerance * max(norm, reference_norm)
        roundoff = False
        while norm > target or not math.isfinite(norm):
            if stats.iterations >= self.max_iterations or not math.isfinite(norm):
                break
            fresh = self.inverse is None
            if fresh:
                self._refresh(u, stats)
            t0 = time.perf_counter()
            du.data = self.inverse * res
            stats.time_solve += time.perf_counter() - t0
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
            contraction = trial_norm / norm
            u.data = trial
            res.data = trial_res
            norm = trial_norm
            stats.residuals.append(norm)
            if contraction > 0.5 and norm <= self._roundoff_floor(u):
                # stagnating at the round-off level of evaluating the residual: nothing left to reduce
                # (the floor alone is pessimistic, so a still-contracting iteration goes on)
                roundoff = True
                break
            if not self.reuse_jacobian or contraction > self.slow_contraction:
                self.invalidate()
        stats.converged = norm <= target or roundoff
        self._accumulate(stats)
        if not stats.converged:
            self.invalidate()
            raise NewtonFailure(f"Newton did not converge{' at ' + label if label else ''} after "
                                f"{stats.iterations} iterations: residual {norm:.3e}, target {target:.3e}",
                                self.field_residuals(u), stats)
        log.debug("%s: %d iterations, %d factorisations, residual %.2e", label, stats.iterations,
                  stats.factorizations, norm)
        return stats

    def _accumulate(self, stats: NewtonStats) -> None:
        t = self.total
        t.iterations += stats.iterations
        t.factorizations += stats.factorizations
        for name in ("time_residual", "time_assembly", "time_factorization", "time_solve"):
            setattr(t, name, getattr(t, name) + getattr(stats, name))
