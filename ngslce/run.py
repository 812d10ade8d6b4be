"""Run a scene's analysis end to end and write its results file.

``run_scene`` builds the :class:`~ngslce.simulation.Model`, runs the analysis the scene asks for and
records it in one HDF5 file (:mod:`ngslce.io`). If the run fails mid-way (Newton divergence, an
inverted mesh), the file keeps the last good state with ``status = "failed"`` and a message saying what
happened, and :class:`RunFailed` is raised. SIGINT and SIGTERM stop a transient run after the step in
progress with a final checkpoint and ``status = "interrupted"`` (:mod:`ngslce.interrupts`). Before
anything is assembled, a scene whose memory estimate exceeds the available memory is refused
(:mod:`ngslce.preflight`).
"""

from __future__ import annotations

import logging
import math
import time
from pathlib import Path

import numpy as np
import ngsolve as ng

from . import units
from .geometry import MeshingError
from .contact import ContactStop
from .diagnostics import Probes, deformed_outline, outline_reference_points, tip_displacement_si
from .fieldstore import FieldRecorder, trim as trim_field_records
from .interrupts import Interrupted, StopRequests
from .io import RestartError, ResultsFile, read_checkpoint
from .modal import euler_bernoulli_frequencies, modal_analysis
from .newton import NewtonFailure
from .preflight import refuse_if_too_large, requirements
from .pumping import control_lines
from .remesh import checkpoint_data, remeshed_from_checkpoint
from .run_totals import RunTotals
from .scene_checks import resolution_warnings
from .simulation import Model
from .statics import solve_static
from .threads import hold_library_threads
from .driver import REMESH_UNITS, MeshInverted, advance
from .step_records import StepRecord
from .transient import StepSizeUnderflow, TransientSolver
from .vtk import writer_for

log = logging.getLogger(__name__)


class RunFailed(RuntimeError):
    """A run stopped before its end; the results file holds what was reached."""


def _progress(total: float, desc: str, enabled: bool):
    from tqdm import tqdm

    # at most one update a second: logs of non-interactive runs stay short
    return tqdm(total=total, desc=desc, disable=not enabled, mininterval=1.0,
                bar_format="{l_bar}{bar}| {n:.3g}/{total:.3g}")


def _record_static(results: ResultsFile, model, outline_ref, progress: bool):
    bar = _progress(1.0, "load", progress)
    recorded = {"remeshes": 0}

    def observer(load, result):
        current = result.model  # a new model after a remesh of the water
        for record in result.remeshes[recorded["remeshes"]:]:
            results.append("remeshes", units=REMESH_UNITS, **record.as_row())
        recorded["remeshes"] = len(result.remeshes)
        results.append("static", units={"tip_displacement": "m", "outline": "m"}, load=load,
                       tip_displacement=tip_displacement_si(current),
                       newton_iterations=result.iterations[-1],
                       outline=deformed_outline(current, outline_ref))
        bar.update(load - bar.n)

    try:
        result = solve_static(model, observer)
    finally:
        bar.close()
    results.set_attrs("static", factorizations=result.factorizations, wall_time_s=result.wall_time,
                      remeshes=len(result.remeshes))
    if model.actuation is not None:
        tip = np.array(model.actuation.exact_tip(model.grid.length))
        results.set("static", "exact_arc_tip_displacement", units.to_si(tip, "length"), "m")
    return result


def _record_modal(results: ResultsFile, model, outline_ref):
    scene = model.scene
    t0 = time.perf_counter()
    modal = modal_analysis(model, scene.analysis.modes)
    results.set("modal", "frequencies", modal.frequencies, "Hz")
    results.set("modal", "euler_bernoulli_frequencies", euler_bernoulli_frequencies(scene, scene.analysis.modes),
                "Hz")
    shapes = []
    gf = ng.GridFunction(model.product.space)
    d = model.product.component(gf, "d")
    for vec in modal.shapes:
        gf.vec.FV().NumPy()[:] = vec
        shape = np.asarray(d(model.frame.locate(outline_ref))).reshape(len(outline_ref), -1)
        shapes.append(shape / np.abs(shape).max())
    results.set("modal", "outline_shapes", np.array(shapes), "-")
    results.set_attrs("modal", wall_time_s=time.perf_counter() - t0)
    log.info("frequencies (Hz): %s", np.array2string(modal.frequencies, precision=4))
    return modal


def run_scene(scene, output, progress: bool = True, restart_from=None, memory_check: bool = True) -> Path:
    """Run ``scene`` and write its results to ``output`` (HDF5); returns the path.

    Parameters
    ----------
    scene : ngslce.scene.Scene
    output : path-like
        The results file (written atomically, :class:`~ngslce.io.ResultsFile`).
    progress : bool
        Show a progress bar.
    restart_from : path-like, optional
        A results file of the same scene whose checkpoint the run continues from (its time series
        are carried over); it may be ``output`` itself.
    memory_check : bool
        Refuse a scene whose memory estimate exceeds the available memory (before any file is written).

    Raises
    ------
    RunFailed
        The run stopped (Newton, step size, meshing, an inverted water mesh, contact with a wall or
        itself); ``output`` holds the last good state.
    ngslce.interrupts.Interrupted
        SIGINT or SIGTERM; ``output`` holds the final checkpoint, status "interrupted".
    ngslce.io.RestartError
        ``restart_from`` cannot be continued (another scene or format version, a damaged checkpoint).
    ngslce.io.ResultsWriteError
        ``output`` could not be written (e.g. disk full); its previous version is intact.
    ngslce.preflight.InsufficientMemory
        The memory estimate exceeds the available memory.
    """
    ng.SetNumThreads(scene.solver.threads)  # before the task manager starts, which then keeps it
    log.debug("%s", hold_library_threads(scene.solver.threads))  # else every pool takes every core
    with ng.TaskManager(), StopRequests() as stop:
        return _run_scene(scene, Path(output), progress, restart_from, stop, memory_check)


def _restart_model(scene, restart, restart_from):
    """The model a restart continues on: the checkpoint's mesh if the run had remeshed."""
    try:
        model = Model(scene, remeshed=remeshed_from_checkpoint(scene, restart["checkpoint"]))
    except (KeyError, ValueError, IndexError) as err:
        raise RestartError(f"{restart_from}: the checkpoint's mesh cannot be rebuilt ({err}); it is "
                           "damaged") from None
    stored, ndof = len(restart["checkpoint"]["prev"]), model.product.space.ndof
    if stored != ndof:
        raise RestartError(f"{restart_from}: the checkpoint has {stored} dofs, the scene's model {ndof}; "
                           "it is damaged or from another discretisation")
    return model


def _run_scene(scene, output: Path, progress: bool, restart_from, stop: StopRequests,
               memory_check: bool) -> Path:
    t0 = time.perf_counter()
    warnings = resolution_warnings(scene)  # before meshing: what the scene's mesh leaves unresolved
    for warning in warnings:
        log.warning("%s", warning)
    restart = read_checkpoint(restart_from, scene) if restart_from is not None else None
    totals = RunTotals(restart["checkpoint_attrs"] if restart is not None else None)
    model = Model(scene) if restart is None else _restart_model(scene, restart, restart_from)
    if memory_check:
        refuse_if_too_large(requirements(model))
    results = ResultsFile(output, scene)
    results.attrs["warnings"] = "\n".join(warnings)
    if restart is not None:
        results.series = restart["series"]
        # the file keeps the checkpoint it continues from until the run writes its own: a restart
        # killed before its first checkpoint (into the same file) can still be continued
        for key, value in restart["checkpoint"].items():
            results.set("checkpoint", key, value)
        results.set_attrs("checkpoint", **restart["checkpoint_attrs"])
        results.groups.update(restart["groups"])  # the field records up to the checkpoint
    results.set_attrs("model", **model.summary())
    outline_ref = outline_reference_points(model.grid)
    results.set("mesh", "outline_reference", units.to_si(outline_ref, "length"), "m")
    results.set("mesh", "beam_x1", units.to_si(model.grid.x1, "length"), "m")
    results.set("mesh", "beam_x2", units.to_si(model.grid.x2, "length"), "m")
    lines = control_lines(scene)
    if lines and scene.fluid is not None:  # the lines of /timeseries/control_flux (ngslce.pumping)
        results.set("mesh", "control_lines", np.asarray(lines, dtype=float), "m")
    results.flush()
    kind = scene.analysis.kind
    try:
        if kind == "static":
            model = _record_static(results, model, outline_ref, progress).model
        elif kind == "modal":
            if scene.actuation is not None:  # vibration about the bent shape
                model = _record_static(results, model, outline_ref, progress).model
            _record_modal(results, model, outline_ref)
        else:
            # a restart into its own results file continues that file's VTK series
            same_file = restart is not None and Path(restart_from).resolve() == output.resolve()
            _record_transient(results, model, outline_ref, progress, restart, stop, totals,
                              vtk_resume=same_file)
        if kind != "transient":
            _write_vtk_once(results, model)
            if scene.output.fields_every:  # the final state, at time 0 like the VTK file
                FieldRecorder(results, model, scene.output.fields_every, scene.output.fields_subdivision).record(0.0)
    except (NewtonFailure, StepSizeUnderflow, MeshingError, ContactStop) as err:
        stop.hold()
        results.finish("failed", str(err))
        raise RunFailed(f"{scene.name}: {err}; the last converged state is in {output}") from err
    except KeyboardInterrupt as err:  # Interrupted (SIGINT, SIGTERM) or a Ctrl-C without our handler
        stop.hold()
        name = err.signal_name if isinstance(err, Interrupted) else "KeyboardInterrupt"
        checkpoint = results.groups.get("checkpoint", {}).get("data", {})
        where = (f"; the checkpoint is at t = {units.to_si(float(checkpoint['time']), 'time'):.6g} s"
                 if "time" in checkpoint else "")
        results.finish("interrupted", f"interrupted by {name}{where}")
        raise
    results.set_attrs("model", wall_time_s=totals.wall_time())  # all segments of a continued run
    results.finish("completed")
    log.info("wrote %s (%.1f s)", output, time.perf_counter() - t0)
    return output


TIMESERIES_UNITS = {"time": "s", "dt": "s", "tip_displacement": "m", "tip_position": "m",
                    "point_p_position": "m", "front_temperature": "K", "back_temperature": "K",
                    "spontaneous_curvature": "1/m", "absorbed_power": "W/m", "absorbed_power_sources": "W/m",
                    "control_flux": "m^2/s", "wall_time": "s", "mesh_min_det": "-"}


def _write_vtk_once(results: ResultsFile, model) -> None:
    """Static and modal runs: the final state as a one-file VTK series at time 0 (if [output] vtk)."""
    vtk = writer_for(model, results.path)
    if vtk is not None:
        results.set_attrs("vtk", **vtk.attrs(results.path))
        vtk.write(0.0)
        vtk.close()


def _series_lengths(results: ResultsFile) -> dict:
    return {group: {key: len(rows) for key, rows in cols.items()} for group, cols in results.series.items()}


def _rewind(results: ResultsFile, lengths: dict) -> None:
    """Drop the rows appended after ``lengths`` (:func:`_series_lengths` at the last checkpoint)."""
    for group, cols in results.series.items():
        for key, rows in cols.items():
            del rows[lengths.get(group, {}).get(key, 0):]
    trim_field_records(results)  # and the field records of the dropped snapshots


#: simulated time (s) a run that is still undecided is extended by at least, at most its end time
DECISION_CHUNK = 0.5


def _decision_time(results: ResultsFile, scene, now: float) -> float | None:
    """With analysis.until_decided: the end (internal time) of the next chunk while the verdict on the
    series so far is "undecided" and time is left; else None. The verdict's own estimate of the time it
    needs sets the chunk, within [DECISION_CHUNK, end_time] (its estimate can be short when the
    amplitudes scatter, doc/verdicts.md, so the run is judged again after every chunk)."""
    analysis = scene.analysis
    latest = units.to_internal(analysis.longest_time, "time")
    if not analysis.until_decided or now >= latest - 1e-9 * latest:
        return None
    judged = _judge(results, scene)
    results.set_attrs("verdict", **{f"at_{now * 1e-3:.4f}s": "undecided" if judged is None else judged.word})
    if judged is not None and judged.decided:
        return None
    needed = analysis.end_time if judged is None or not math.isfinite(judged.needed_time) else judged.needed_time
    chunk = min(max(needed, DECISION_CHUNK), analysis.end_time)
    log.info("t = %.3f s: %s; extending by %.3f s (analysis.until_decided)", now * 1e-3,
             "too few samples to judge" if judged is None else judged.reason, chunk)
    return min(latest, now + units.to_internal(chunk, "time"))


def _judge(results: ResultsFile, scene):
    """The verdict on the time series so far, or None if it has too few samples to be judged."""
    from .analysis import MIN_SAMPLES
    from .summary import judge_series

    ts = results.series["timeseries"]
    if len(ts["time"]) < MIN_SAMPLES:
        return None
    return judge_series(ts["time"], ts["tip_displacement"], ts.get("absorbed_power"), scene.geometry.beam_length)


def _store_verdict(results: ResultsFile, scene) -> None:
    """The run's verdict with its evidence (ngslce.verdict) as attributes of /verdict."""
    judged = _judge(results, scene)
    if judged is None:
        results.set_attrs("verdict", verdict="undecided", reason="too few samples to judge")
    else:
        results.set_attrs("verdict", **judged.as_row())


def _record_transient(results: ResultsFile, model, outline_ref, progress: bool, restart,
                      stop: StopRequests, totals: RunTotals, vtk_resume: bool = False) -> None:
    scene = model.scene
    solver = TransientSolver(model)
    probes = Probes(model)
    end = units.to_internal(scene.analysis.end_time, "time")
    interval = units.to_internal(scene.output.snapshot_interval, "time")
    if restart is None:
        solver.initialize()
    else:
        solver.restore(restart["checkpoint"])
    if restart is not None and not vtk_resume and scene.output.vtk:
        log.warning("restart into another results file: its VTK series starts at t = %g s",
                    units.to_si(solver.time, "time"))
    # the dry second-order scheme keeps the velocity beside the state, in the rates of the last step
    vtk = writer_for(model, results.path, rate=solver.view.prev_rate,
                     resume_at=units.to_si(solver.time, "time") if vtk_resume else None)
    if vtk is not None:
        results.set_attrs("vtk", **vtk.attrs(results.path))
    out = scene.output
    fields = (FieldRecorder(results, model, out.fields_every, out.fields_subdivision, rate=solver.view.prev_rate)
              if out.fields_every else None)
    # the solver in use (a new one after each remesh), its probes, and the output schedule
    # "written": the rows of the time series at the last checkpoint, which a stop mid-step goes back to
    state = {"solver": solver, "probes": probes, "next_snapshot": solver.time, "steps": 0,
             "written": _series_lengths(results)}
    bar = _progress(units.to_si(end, "time"), "time (s)", progress)
    bar.update(units.to_si(solver.time, "time"))

    def write_checkpoint():
        current = state["solver"]
        data = current.checkpoint()
        data.update(checkpoint_data(current.model))
        for key, value in data.items():
            results.set("checkpoint", key, value)
        results.set_attrs("checkpoint", step=state["steps"], internal_units="mm, ms, g, K",
                          **totals.checkpoint_attrs(current))
        results.flush()
        state["written"] = _series_lengths(results)

    def on_remesh(solver_, record):
        state["solver"] = solver_
        state["probes"] = Probes(solver_.model)
        results.append("remeshes", units=REMESH_UNITS, **record.as_row())
        if vtk is not None:
            vtk.follow(solver_.model, rate=solver_.view.prev_rate)
        if fields is not None:
            fields.follow(solver_.model, rate=solver_.view.prev_rate)

    def observer(solver_, record):
        probes = state["probes"]
        row = probes.record()
        results.append("timeseries", units=TIMESERIES_UNITS, time=units.to_si(solver_.time, "time"),
                       dt=units.to_si(record.dt, "time"), newton_iterations=record.iterations,
                       factorizations=record.factorizations, error_estimate=record.error,
                       rejected_steps=record.rejected, shadow_resolves=record.shadow_iterations,
                       wall_time=record.wall_time, **row)
        if solver_.time >= state["next_snapshot"] - 1e-9 * interval:
            results.append("snapshots", units={"time": "s", "outline": "m"},
                           time=units.to_si(solver_.time, "time"), outline=probes.outline())
            if vtk is not None:
                vtk.write(units.to_si(solver_.time, "time"))
            if fields is not None:
                fields.on_snapshot(units.to_si(solver_.time, "time"))
            state["next_snapshot"] += interval * max(1, int((solver_.time - state["next_snapshot"]) / interval) + 1)
        state["steps"] += 1
        if state["steps"] % scene.output.checkpoint_steps == 0:
            write_checkpoint()
        bar.update(units.to_si(solver_.time, "time") - bar.n)
        stop.check()  # a requested stop ends the run here, where the state is a whole checkpoint

    if restart is None:
        observer(solver, _initial_record())
        state["steps"] = 0
        write_checkpoint()  # at t = 0: a run killed before its first periodic one can be continued
    consistent = True  # whether the solver's state may be checkpointed at the end
    stop.graceful = True
    try:
        advance(solver, end, observer, on_remesh)
        while (extended := _decision_time(results, scene, state["solver"].time)) is not None:
            bar.total = units.to_si(extended, "time")
            advance(state["solver"], extended, observer, on_remesh)
        _store_verdict(results, scene)
    except MeshInverted:
        consistent = False  # that step's state is not valid: keep the last checkpoint before it
        _rewind(results, state["written"])
        raise
    except KeyboardInterrupt as err:
        if not getattr(err, "at_step_boundary", False):
            # stopped mid-step, where the history may be half updated: keep the last checkpoint
            consistent = False
            _rewind(results, state["written"])
        raise
    finally:
        stop.graceful = False
        stop.hold()  # from here on the run only writes its results
        bar.close()
        if vtk is not None:
            vtk.close()
        if consistent:
            write_checkpoint()
        current = state["solver"]
        # the whole run's counters, earlier segments' included (ngslce.run_totals)
        results.set_attrs("timeseries", remeshes=current.model.remesh_count, **totals.counters(current))


def _initial_record():
    return StepRecord(time=0.0, dt=0.0, iterations=0, factorizations=0, error=0.0, rejected=0, wall_time=0.0)
