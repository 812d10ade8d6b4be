"""What the time stepper needs from a model, written down.

:class:`~ngslce.transient.TransientSolver` integrates anything that has these members;
:class:`~ngslce.simulation.Model` is the one the application builds, and the tests integrate small
models (an oscillator) through the same contract. Nothing here is looked up with defaults: a model
without a fluid says ``static_rows = None``, one without light says ``self_shadowing = False``.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import ngsolve as ng
import numpy as np

from .fields import FieldView, ProductSpace


@runtime_checkable
class SteppedModel(Protocol):
    """A model the transient solver can integrate (internal units: mm, ms, g, K).

    Attributes
    ----------
    scene
        Its scene; the solver reads ``scene.time``, ``scene.solver`` and, with self-shadowing,
        ``scene.light``.
    product : ProductSpace
        The unknowns.
    state : ngsolve.GridFunction
        U, overwritten by every step (U_{n+1} while a step is solved, U_n after it).
    solver_name : str
        A concrete direct solver (:func:`ngslce.linalg.resolve_solver`).
    scheme : str
        ``"first-order"`` or ``"second-order"`` generalized-alpha.
    unmeasured_fields : tuple of str
        Fields the step-size control does not measure, besides algebraic fields and companions.
    static_rows : ngsolve.BitArray or None
        Rows without a time derivative (the mesh equation), or None.
    self_shadowing : bool
        Whether lit fractions depend on the shape (then :meth:`update_shadow` and
        :meth:`shadow_outline` do the work).
    """

    scene: Any
    product: ProductSpace
    state: ng.GridFunction
    solver_name: str
    scheme: str
    unmeasured_fields: tuple[str, ...]
    static_rows: ng.BitArray | None
    self_shadowing: bool

    def residual_form(self, view: FieldView) -> Any:
        """The nonlinear residual written with ``view`` (an object with Apply/AssembleLinearization)."""

    def set_time(self, time: float) -> None:
        """Time-dependent data at ``time`` (ms). A step calls it after its predictor has written the
        initial guess of U_{n+1} into :attr:`state`, so time-dependent Dirichlet values (an inflow)
        set into the state here are the step's (Newton keeps them)."""

    def update_shadow(self, outline: np.ndarray | None = None) -> float:
        """Lit fractions from the state (or from ``outline``); returns their largest change."""

    def shadow_outline(self) -> np.ndarray | None:
        """Current positions (mm) of the outline the shadow is cast from (None without shadows)."""

    def reference_shift(self) -> float:
        """How far (mm) the computational reference has moved from the material one (0 before a
        remesh): the size of the displacement d is measured from the material configuration."""


@runtime_checkable
class StepNonlinearSolver(Protocol):
    """The nonlinear solver a :class:`~ngslce.transient.TransientSolver` drives each step
    (:class:`~ngslce.newton.NewtonSolver`; a benchmark may put another one in its place).

    Attributes
    ----------
    form
        The residual form (Apply, AssembleLinearization).
    total : ngslce.newton.NewtonStats
        The work of all solves.
    krylov : object or None
        The GMRES stepper on a kept factorisation, or None: the stepper then keeps a factorisation
        only within the chord iteration's step-size band.
    slow_contraction : float
        The residual ratio above which the solver refreshes a reused Jacobian (sets that band).
    stale_dt : bool
        Set by the stepper when the kept factorisation was made at another step size.
    """

    form: Any
    total: Any
    krylov: Any
    slow_contraction: float
    stale_dt: bool

    def solve(self, gf: ng.GridFunction, label: str = "", reference_norm: float = 0.0,
              update_tolerance: dict[str, float] | None = None) -> Any:
        """Iterate on ``gf`` until converged; returns the solve's NewtonStats, raises NewtonFailure."""

    def invalidate(self) -> None:
        """Forget the factorised Jacobian."""

    def forget_contraction(self) -> None:
        """Keep the Jacobian but not its measured contraction rate."""

    def select(self, key: Any) -> bool:
        """Go on with the factorisation kept under ``key`` (the stepper's dt); True if there is one."""
