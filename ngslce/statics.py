"""Static equilibrium by load stepping and Newton.

The load factor s in [0, 1] scales what drives the beam: the prescribed spontaneous curvature of an
[actuation] table (and the exact-arc clamp values that go with it), gravity, and the light (a steady
lit state: heat at rest, dT/dt = 0). Increments start at
1/analysis.load_steps, grow after easy steps and are halved after a Newton failure, from the last
converged state, down to 1e-4.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

from .fields import FieldView
from .geometry.regions import CLAMP
from .newton import NewtonFailure, NewtonSolver
from .contact import ClearanceCheck
from .driver import remesh_if_due

log = logging.getLogger(__name__)

#: Fixed-point sweeps between the static shape and its self-shadowing, and their stopping tolerance
#: (largest change of a facet's lit fraction).
MAX_SHADOW_SWEEPS = 30
SHADOW_TOLERANCE = 1e-6


@dataclass
class StaticResult:
    """Load history of a static solve (internal units)."""

    load: list[float] = field(default_factory=list)
    tip_displacement: list[tuple[float, float]] = field(default_factory=list)
    iterations: list[int] = field(default_factory=list)
    factorizations: int = 0
    wall_time: float = 0.0
    #: the model at the end: a new one after each remesh of the water (ngslce.remesh)
    model: object = None
    #: one :class:`ngslce.driver.RemeshRecord` per remesh of the water
    remeshes: list = field(default_factory=list)
    #: why remeshing stopped helping or failed ("" while it goes on; :mod:`ngslce.driver`)
    remeshing_stopped: str = ""


def _apply_load(model, load: float) -> None:
    model.set_load(load)
    if model.scene.solid.clamp == "exact-arc":
        d = model.displacement()
        d.Set(model.actuation.exact_arc_displacement(load), definedon=model.mesh.Boundaries(CLAMP))


def _full_load_residual(model, newton) -> float:
    """Residual norm of the full load at the current state: the scale Newton's tolerances refer to."""
    saved = model.state.vec.CreateVector()
    saved.data = model.state.vec
    _apply_load(model, 1.0)
    norm = sum(v**2 for v in newton.field_residuals(model.state.vec).values()) ** 0.5
    model.state.vec.data = saved
    _apply_load(model, 0.0)
    return norm


def _newton(model, total=None):
    scene = model.scene
    return NewtonSolver(model.residual_form(FieldView(model.product)), model.product, model.solver_name,
                        scene.solver.newton_tolerance, scene.solver.max_iterations, reuse_jacobian=False,
                        total=total)


def solve_static(model, observer=None) -> StaticResult:
    """Bring ``model.state`` to equilibrium at full load; ``observer(load, result)`` after each step.

    With a fluid, a load step whose mesh quality falls below ``mesh_motion.remesh_min_det`` is followed
    by a remesh (:mod:`ngslce.remesh`); the model at the end is ``result.model``. A converged load step
    whose beam comes within the contact gap of a wall or of itself ends the solve with
    :class:`~ngslce.contact.ContactStop` (contact is not modelled), after the observer has seen it.
    """
    scene = model.scene
    newton = _newton(model)
    result = StaticResult(model=model)
    t0 = time.perf_counter()
    saved = model.state.vec.CreateVector()
    load, increment = 0.0, 1.0 / scene.analysis.load_steps
    reference = _full_load_residual(model, newton)
    clearance = None
    while load < 1.0 - 1e-12:
        target = min(1.0, load + increment)
        saved.data = model.state.vec
        _apply_load(model, target)
        try:
            stats = newton.solve(model.state, label=f"load {target:.4f}", reference_norm=reference)
        except NewtonFailure as err:
            model.state.vec.data = saved
            increment /= 2
            log.info("load step to %.4f failed (%s); increment halved to %.2e", target, err, increment)
            if increment < 1e-4:
                _apply_load(model, load)
                near = ClearanceCheck(model).approach()
                raise NewtonFailure(f"Newton failed: the static solve stalled at load {load:.4f}"
                                    + (f"; {near}" if near else ""), err.field_residuals, err.stats) from err
            continue
        load = target
        result.load.append(load)
        result.tip_displacement.append(model.tip_displacement())
        result.iterations.append(stats.iterations)
        if stats.iterations <= 4:
            increment *= 2
        # contact is not modelled (ngslce.contact): stop at the last load step that is clear of it
        clearance = ClearanceCheck(model) if clearance is None or clearance.model is not model else clearance
        contact = clearance.violation(f"load {load:.4f}")
        if contact is not None:
            if observer is not None:
                observer(load, result)
            raise contact
        event = remesh_if_due(model, result, step=len(result.load), load=load)
        if event is not None:
            model = result.model = event[0]
            _apply_load(model, load)
            newton = _newton(model, total=newton.total)
            saved = model.state.vec.CreateVector()
        if observer is not None:
            observer(load, result)
    # self-shadowing depends on the converged shape: iterate shadow and equilibrium to a fixed point
    for sweep in range(MAX_SHADOW_SWEEPS):
        if model.update_shadow() <= SHADOW_TOLERANCE:
            break
        stats = newton.solve(model.state, label=f"shadow sweep {sweep + 1}", reference_norm=reference)
        result.iterations.append(stats.iterations)
    else:
        raise NewtonFailure(f"self-shadowing did not settle in {MAX_SHADOW_SWEEPS} sweeps (the static "
                            "shape may be unstable; run it transient)", newton.field_residuals(model.state.vec),
                            newton.total)
    result.factorizations = newton.total.factorizations
    result.wall_time = time.perf_counter() - t0
    return result

