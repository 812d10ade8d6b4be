"""Stepping a model through its analysis, with remeshing as an event between steps.

A remesh (:mod:`ngslce.remesh`) replaces the model: a new mesh, a new product space, a new state. So it
is not something a solver does to itself. The driver decides when it happens, after an accepted time
step or load step whose mesh quality (min det of the ALE map) fell below
``mesh_motion.remesh_min_det``; it builds the new model, hands the caller a new solver (transients) or
model (statics) and tells observers through ``on_remesh``. One record format serves both analyses
(:class:`RemeshRecord`, written to the results' /remeshes).

Remeshing stops, with a warning, when it no longer helps: when the mesh made one step ago is already
below the threshold (e.g. water squeezed between the beam and a wall: new meshes would not last
longer), or when Netgen cannot mesh the water (the run goes on with the old mesh, which is still valid).

After every accepted step the driver also stops a run that has left what the model covers: a beam that
comes within the contact gap of a wall or of itself (:class:`~ngslce.contact.ContactStop`: contact is not
modelled), and a water mesh that has inverted (:class:`MeshInverted`, min det <= 0: its residual is then
evaluated on a folded map and nothing it computes is a flow).
"""

from __future__ import annotations

import dataclasses
import logging
import time
from dataclasses import dataclass

from . import units
from .contact import ClearanceCheck, applies_to
from .geometry import MeshingError

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class RemeshRecord:
    """One remesh of the water (SI units)."""

    step: int  # accepted time steps (transient) or load steps (static) before it
    time: float  # s of simulated time (0 in a static run)
    load: float  # load factor (1 in a transient run)
    min_det_before: float  # mesh quality min det(I + grad d) before and after
    min_det_after: float
    dofs: int  # of the new model
    elements: int
    seconds: float  # wall clock of the remesh

    def as_row(self) -> dict:
        """The record as a /remeshes row."""
        return dataclasses.asdict(self)


#: units of the /remeshes columns
REMESH_UNITS = {"time": "s", "load": "-", "min_det_before": "-", "min_det_after": "-", "seconds": "s"}


class MeshInverted(MeshingError):
    """The water's mesh inverted (min det of the ALE map <= 0) in an accepted step. The state of that step
    is not a valid one: the run's results go back to the last checkpoint written before it."""


def remesh_threshold(model) -> float:
    """min det of the ALE map below which the water is meshed anew (0: never; no fluid: never)."""
    if model.mesh_motion is None:
        return 0.0
    return model.scene.mesh_motion.remesh_min_det


def remesh(model, log_owner, step: int, time_ms: float = 0.0, load: float = 1.0):
    """Mesh the water anew around ``model``'s current beam.

    ``log_owner`` (:class:`~ngslce.step_records.TransientStats` or :class:`~ngslce.statics.StaticResult`)
    gets the record in ``remeshes``, or ``remeshing_stopped`` (why) if Netgen failed. Returns
    (new model, transfer, record) or None.
    """
    from .geometry import MeshingError
    from .remesh import remesh_model

    t0 = time.perf_counter()
    before = model.mesh_min_det()
    try:
        new, transfer, _ = remesh_model(model)
    except MeshingError as err:
        log_owner.remeshing_stopped = f"remeshing failed at t = {units.to_si(time_ms, 'time'):.6f} s: {err}"
        log.warning("t = %.6f s, load %.4f: remeshing failed (%s); the run goes on with the old mesh (min det "
                    "%.3f)", units.to_si(time_ms, "time"), load, err, before)
        return None
    record = RemeshRecord(step=step, time=units.to_si(time_ms, "time"), load=load, min_det_before=before,
                          min_det_after=new.mesh_min_det(), dofs=new.product.space.ndof, elements=new.mesh.ne,
                          seconds=time.perf_counter() - t0)
    log_owner.remeshes.append(record)
    log.info("t = %.6f s, load %.4f: remeshed the water (min det %.3f -> %.3f), %d dofs", record.time, load,
             before, record.min_det_after, record.dofs)
    return new, transfer, record


def remesh_if_due(model, log_owner, step: int, time_ms: float = 0.0, load: float = 1.0,
                  quality: float | None = None):
    """:func:`remesh` if the mesh quality is below the threshold and remeshing still helps; else None.
    ``quality``: min det of the ALE map at the current state, if the caller has it already."""
    threshold = remesh_threshold(model)
    if threshold <= 0 or log_owner.remeshing_stopped:
        return None
    if quality is None:
        quality = model.mesh_min_det()
    if quality >= threshold:
        return None
    if log_owner.remeshes and log_owner.remeshes[-1].step == step - 1:
        log_owner.remeshing_stopped = (f"remeshing stopped at t = {units.to_si(time_ms, 'time'):.6f} s: min det "
                                       f"{quality:.3g} one step after a remesh")
        log.warning("t = %.6f s, load %.4f: min det %.3f below mesh_motion.remesh_min_det = %g one step after "
                    "a remesh; remeshing stops, the run goes on with this mesh", units.to_si(time_ms, "time"),
                    load, quality, threshold)
        return None
    return remesh(model, log_owner, step, time_ms, load)


def remesh_solver(solver, on_remesh=None):
    """Remesh now (whatever the quality) and return the solver on the new model (or ``solver`` if
    Netgen failed); ``on_remesh(new_solver, record)`` is told."""
    event = remesh(solver.model, solver.stats, len(solver.stats.steps), solver.time)
    if event is None:
        return solver
    new_model, transfer, record = event
    solver = solver.on_new_model(new_model, transfer)
    if on_remesh is not None:
        on_remesh(solver, record)
    return solver


def advance(solver, end_time: float, observer=None, on_remesh=None):
    """Step ``solver`` (a :class:`~ngslce.transient.TransientSolver`) until ``end_time`` (ms).

    After each accepted step, if the mesh quality calls for it (not after the last step), the water is
    remeshed and stepping goes on with a new solver: ``on_remesh(new_solver, record)`` first, then
    ``observer(solver, step_record)`` sees every step. Returns the solver in use at the end.

    Raises
    ------
    ngslce.contact.ContactStop
        The beam came within the contact gap of a wall or of itself; the observer has seen that step.
    MeshInverted
        The water's mesh inverted in the last step (not observed: the state is not valid).
    """
    scale = 1e-12 * max(1.0, end_time)
    clearance = None
    while solver.time < end_time - scale:
        remaining = end_time - solver.time
        # the last step ends exactly at end_time (it may be shorter than dt_min: not an underflow)
        solver.closing = remaining < 1.5 * solver.dt
        if solver.closing:
            solver.dt = min(solver.dt, remaining)
        record = solver.step()
        solver.closing = False
        clearance, contact, quality = _guard(solver, clearance)
        if contact is not None:  # a valid state: recorded, then the run stops there
            if observer is not None:
                observer(solver, record)
            raise contact
        if solver.time < end_time - scale:
            event = remesh_if_due(solver.model, solver.stats, len(solver.stats.steps), solver.time,
                                  quality=quality)
            if event is not None:
                new_model, transfer, remesh_record = event
                solver = solver.on_new_model(new_model, transfer)
                if on_remesh is not None:
                    on_remesh(solver, remesh_record)
        if observer is not None:
            observer(solver, record)
    return solver


def _guard(solver, clearance):
    """After an accepted step: raise :class:`MeshInverted` if the water's mesh inverted; return the
    model's :class:`~ngslce.contact.ClearanceCheck` (built anew after a remesh), a
    :class:`~ngslce.contact.ContactStop` if the beam is in contact (else None), and the mesh quality it
    measured (None without a moving mesh), so that the remeshing test does not measure it again."""
    model = solver.model
    quality = model.mesh_min_det() if model.mesh_motion is not None else None
    when = f"t = {units.to_si(solver.time, 'time'):.6f} s"
    if quality is not None and quality <= 0:
        threshold = remesh_threshold(model)
        why = (solver.stats.remeshing_stopped if solver.stats.remeshing_stopped else
               "mesh_motion.remesh_min_det = 0: the water is never remeshed" if threshold <= 0 else
               f"one step took it from above mesh_motion.remesh_min_det = {threshold:g} to inverted: lower "
               "time.dt_max")
        raise MeshInverted(f"{when}: the water's mesh inverted (min det {quality:.3g} <= 0); {why}")
    if not applies_to(model):
        return None, None, quality
    if clearance is None or clearance.model is not model:
        clearance = ClearanceCheck(model)
    return clearance, clearance.violation(when), quality
