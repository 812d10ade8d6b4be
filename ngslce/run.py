"""Run a scene's analysis end to end and write its results file.

``run_scene`` builds the :class:`~ngslce.simulation.Model`, runs the analysis the scene asks for and
records it in one HDF5 file (:mod:`ngslce.io`). If the run fails mid-way (Newton divergence, an
inverted mesh), the file keeps the last good state with ``status = "failed"`` and a message saying what
happened, and :class:`RunFailed` is raised.
"""

from __future__ import annotations

import logging
import time
from pathlib import Path

import numpy as np
import ngsolve as ng

from . import units
from .diagnostics import deformed_outline, evaluate, outline_reference_points, tip_displacement_si
from .io import ResultsFile
from .modal import euler_bernoulli_frequencies, modal_analysis
from .newton import NewtonFailure
from .simulation import Model
from .statics import solve_static

log = logging.getLogger(__name__)


class RunFailed(RuntimeError):
    """A run stopped before its end; the results file holds what was reached."""


def _progress(total: float, desc: str, enabled: bool):
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, disable=not enabled, bar_format="{l_bar}{bar}| {n:.3g}/{total:.3g}")


def _record_static(results: ResultsFile, model, outline_ref, progress: bool):
    bar = _progress(1.0, "load", progress)

    def observer(load, result):
        results.append("static", units={"tip_displacement": "m", "outline": "m"}, load=load,
                       tip_displacement=tip_displacement_si(model),
                       newton_iterations=result.iterations[-1],
                       outline=deformed_outline(model, outline_ref))
        bar.update(load - bar.n)

    try:
        result = solve_static(model, observer)
    finally:
        bar.close()
    results.set_attrs("static", factorizations=result.factorizations, wall_time_s=result.wall_time)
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
        shape = evaluate(d, model.mesh, outline_ref)
        shapes.append(shape / np.abs(shape).max())
    results.set("modal", "outline_shapes", np.array(shapes), "-")
    results.set_attrs("modal", wall_time_s=time.perf_counter() - t0)
    log.info("frequencies (Hz): %s", np.array2string(modal.frequencies, precision=4))
    return modal


def run_scene(scene, output, progress: bool = True) -> Path:
    """Run ``scene`` and write its results to ``output`` (HDF5); returns the path."""
    output = Path(output)
    t0 = time.perf_counter()
    model = Model(scene)
    results = ResultsFile(output, scene)
    results.set_attrs("model", **model.summary())
    outline_ref = outline_reference_points(model.grid)
    results.set("mesh", "outline_reference", units.to_si(outline_ref, "length"), "m")
    results.set("mesh", "beam_x1", units.to_si(model.grid.x1, "length"), "m")
    results.set("mesh", "beam_x2", units.to_si(model.grid.x2, "length"), "m")
    results.flush()
    kind = scene.analysis.kind
    try:
        if kind == "static":
            _record_static(results, model, outline_ref, progress)
        elif kind == "modal":
            if scene.actuation is not None:  # vibration about the bent shape
                _record_static(results, model, outline_ref, progress)
            _record_modal(results, model, outline_ref)
        else:
            raise NotImplementedError("analysis.kind = 'transient' is provided by the time-stepping issue")
    except NewtonFailure as err:
        results.finish("failed", str(err))
        raise RunFailed(f"{scene.name}: {err}; the last converged state is in {output}") from err
    except KeyboardInterrupt:
        results.finish("failed", "interrupted")
        raise
    results.set_attrs("model", wall_time_s=time.perf_counter() - t0)
    results.finish("completed")
    log.info("wrote %s (%.1f s)", output, time.perf_counter() - t0)
    return output
