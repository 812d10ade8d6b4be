"""Factorised Jacobians kept for later: one per key (a time step's size), least recently used dropped.

The Jacobian of a time step carries mass terms ~ 1/dt, so a factorisation suits the dt it was built at.
In a self-oscillating run the step size follows the shadow's sweep, up and down, through the same few
values every cycle (the controller chooses dt from a ladder, :mod:`ngslce.stepsize`): keeping the last
few factorisations, one per dt, lets a step that returns to a dt reuse the factorisation made there
instead of assembling and factorising anew. It was made at an earlier state, so it is a stale Jacobian
like any kept one: Newton's contraction test refreshes it when it stops contracting well
(:class:`ngslce.newton.NewtonSolver`).

Each kept factorisation owns a copy of the matrix it was made of, so that refreshing it refactorises in
its own ordering and symbolic analysis (the sparsity never changes) at a fraction of the cost of a new
analysis (measured, 10.6k dofs, pardiso: 0.07-0.19 s against 0.7-1.4 s). With room for one, the
assembled matrix itself is used, as before there was a cache. A key that is not kept recycles the least
recently used entry, analysis and all.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass
from typing import Hashable

from .linalg import factorize

#: NGSolve's pardiso wrapper allows 16 steps of iterative refinement per solve and MKL then does several
#: (measured on the submerged paper scene, 10.6k dofs: 4 steps, 0.036-0.047 s per solve, relative
#: residual 3e-15); with 0, MKL's default, it refines (2 steps) only after perturbing pivots, and the
#: same solves took 0.004-0.008 s to a residual of 2.5e-15. A solve is a quasi-Newton step's main cost.
PARDISO_FLAGS = {"refinement": 0}


def _perturbed_pivots(factor) -> int:
    """Pivots MKL pardiso perturbed in its last factorisation (iparm(14)); 0 for other solvers."""
    params = getattr(factor, "_params", None)  # ngsolve's python pardiso wrapper keeps iparm there
    return int(params[13]) if params is not None else 0


@dataclass
class Factorization:
    """One kept factorisation: its key, the matrix it was made of, and what Newton measured with it."""

    key: Hashable
    matrix: object = None
    factor: object = None
    #: pivots its analysis perturbed (pardiso): more of them at a refresh asks for a new analysis
    pivots: int = 0
    #: Frobenius norm of its matrix (the round-off level of a residual)
    norm: float = 0.0
    #: the contraction rate of its Newton updates at the end of its last use (1: unknown)
    theta: float = 1.0
    #: False until factorised, and again once Newton declared it stale
    ready: bool = False


class FactorizationCache:
    """Up to ``capacity`` factorisations of one form's matrix, selected by key.

    Parameters
    ----------
    solver : str
        A concrete direct solver name (:func:`ngslce.linalg.resolve_solver`).
    freedofs : ngsolve.BitArray
        The unknowns factorised for.
    capacity : int
        How many to keep (1: only the current one).
    """

    def __init__(self, solver: str, freedofs, capacity: int = 1):
        if capacity < 1:
            raise ValueError(f"capacity = {capacity!r} must be >= 1")
        self.solver, self.freedofs, self.capacity = solver, freedofs, capacity
        self._entries: OrderedDict[Hashable, Factorization] = OrderedDict()
        self.current = Factorization(key=None)
        self._entries[None] = self.current
        #: selections that found a ready factorisation, and those that did not
        self.hits = self.misses = 0

    def __len__(self) -> int:
        return sum(1 for entry in self._entries.values() if entry.ready)

    def select(self, key: Hashable) -> bool:
        """Make the entry of ``key`` the current one; True if it holds a ready factorisation.

        A key not kept takes over the least recently used entry (with its analysis), or a new one while
        there is room: the next :meth:`refresh` factorises into it.
        """
        if key == self.current.key:
            return self.current.ready
        if self.current.key is None:  # made before any key was given: unknown which it suits
            del self._entries[None]
            self.current.key, self.current.ready, self.current.theta = key, False, 1.0
            self._entries[key] = self.current
            self.misses += 1
            return False
        entry = self._entries.get(key)
        if entry is not None:
            self._entries.move_to_end(key)
            self.current = entry
            self.hits += entry.ready
            self.misses += not entry.ready
            return entry.ready
        self.misses += 1
        if len(self._entries) >= self.capacity:
            _, entry = self._entries.popitem(last=False)
            entry.key, entry.ready, entry.theta = key, False, 1.0
        else:
            entry = Factorization(key=key)
        self._entries[key] = entry
        self.current = entry
        return False

    def refresh(self, assembled) -> Factorization:
        """Factorise the freshly assembled matrix ``assembled`` into the current entry."""
        entry = self.current
        if self.capacity == 1:
            matrix = assembled  # nothing else is kept: no copy needed
        elif entry.matrix is None:
            matrix = assembled.CreateMatrix()  # same sparsity, the values copied
        else:
            matrix = entry.matrix
            matrix.AsVector().data = assembled.AsVector()
        if self.solver == "pardiso":
            matrix.inverse_flags = PARDISO_FLAGS
        if entry.factor is not None and entry.matrix is matrix:
            # same matrix object, new values: refactorise in the existing ordering and analysis
            entry.factor.Update()
            if _perturbed_pivots(entry.factor) > entry.pivots:
                entry.factor = None  # that pivoting no longer suits these values: analyse anew
        if entry.factor is None or entry.matrix is not matrix:
            entry.factor, entry.matrix = factorize(matrix, self.freedofs, self.solver), matrix
            entry.pivots = _perturbed_pivots(entry.factor)
        entry.norm = matrix.AsVector().Norm()
        entry.ready, entry.theta = True, 1.0
        return entry

    def drop_current(self) -> None:
        """Forget the current entry's factorisation and analysis (a retry after a failure starts anew)."""
        self.current.factor = self.current.matrix = None
        self.current.ready, self.current.theta = False, 1.0
