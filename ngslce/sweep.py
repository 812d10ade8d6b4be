"""Running a sweep: one results file per case, on dask.distributed, resumable; the summary tables.

``ngslce sweep SWEEP.toml -o DIR`` (:mod:`ngslce.sweepspec` for the file) writes every case's scene to
``DIR/cases/<name>.toml`` and its results to ``DIR/<name>.h5``, and runs the cases on a dask cluster: by
default a ``LocalCluster`` of one single-threaded worker process per core (each case runs with
``solver.threads = 1`` unless the sweep sets it: the cases, not the threads, are the parallelism);
``--scheduler ADDRESS`` uses a running cluster instead, e.g. one of dask-jobqueue on SLURM
(doc/sweeps.md). Every case is checked before any runs.

Resuming: a case whose results file is complete (status "completed" to its end time) is not run
again; one that stopped (killed, interrupted, or completed to an earlier end time, or undecided at its
end time when the sweep now asks ``analysis.until_decided``) continues from its checkpoint; a failed
case keeps its error (``--retry-failed`` runs it anew). A case that fails records
its error in the summary and the sweep goes on.

Summary: ``DIR/summary.csv`` (one row per case: the swept values, status, the verdict with frequency,
amplitude, mode, cycles and the time still needed, the wall time, the error if any) and
``DIR/summary.nc`` (the same on a ``case`` dimension, NetCDF-3, which ``xarray.open_dataset`` reads
with its scipy engine; verdicts as integer codes with CF ``flag_values``/``flag_meanings``).
"""

from __future__ import annotations

import csv
import logging
import math
import os
from pathlib import Path

import numpy as np

from .sweepspec import Case, SweepError, load_sweep
from .verdict import WORDS

log = logging.getLogger(__name__)

VERDICTS = WORDS
#: summary columns after the swept values
COLUMNS = ("status", "verdict", "frequency_hz", "amplitude_mm", "mode", "cycles", "needed_time_s",
           "end_time_s", "wall_s", "error", "results")


def case_state(path: Path, scene) -> str:
    """What to do with a case's results file: "new", "done", "resume" or "failed"."""
    import h5py

    if not path.exists():
        return "new"
    try:
        with h5py.File(path, "r") as f:
            status = f.attrs.get("status", "")
            reached = float(f["timeseries/time"][-1]) if "timeseries/time" in f else 0.0
            checkpoint = "checkpoint" in f
            verdict = str(f["verdict"].attrs.get("verdict", "")) if "verdict" in f else ""
    except OSError:  # not a readable results file: run the case anew (atomic writes leave none such)
        return "new"
    if status == "failed":
        return "failed"
    end = scene.analysis.end_time
    if status == "completed" and (scene.analysis.kind != "transient" or reached >= end * (1 - 1e-9)):
        if not (scene.analysis.until_decided and checkpoint and verdict == "undecided"
                and reached < scene.analysis.longest_time * (1 - 1e-9)):
            return "done"  # else: a run to its end time, undecided, that may now go on until decided
    return "resume" if checkpoint else "new"


def results_status(path) -> str | None:
    """A results file's status attribute ("completed", "failed", "running", "interrupted"); None if
    there is no file."""
    import h5py

    if not Path(path).exists():
        return None
    with h5py.File(path, "r") as f:
        return str(f.attrs.get("status", ""))


def run_or_resume(scene, path, retry_failed: bool = False, anew_if_other: bool = False) -> tuple[str, str]:
    """Run ``scene`` into ``path``, go on from its checkpoint, or leave a finished file as it is.

    Parameters
    ----------
    scene : ngslce.scene.Scene
    path : path-like
        The results file (also the checkpoint a killed or interrupted run goes on from).
    retry_failed : bool
        Run a case the solver stopped ("failed") again from the start instead of keeping its result.
    anew_if_other : bool
        When the file's checkpoint is of another scene (:class:`ngslce.io.RestartError`), run from the
        start (logged) instead of raising.

    Returns
    -------
    (str, str)
        What was done, :func:`case_state`'s word ("new", "resume", "done", "failed"), and the message
        of a run that failed (:class:`ngslce.run.RunFailed`), else "".
    """
    import logging

    from .io import RestartError
    from .run import RunFailed, run_scene

    path = Path(path)
    state = case_state(path, scene)
    if state == "failed" and retry_failed:
        state = "new"
    try:
        if state == "resume":
            try:
                run_scene(scene, path, progress=False, restart_from=path)
            except RestartError as err:
                if not anew_if_other:
                    raise
                logging.getLogger(__name__).warning("%s: %s; running it from the start", path, err)
                state = "new"
        if state == "new":
            run_scene(scene, path, progress=False)
    except RunFailed as err:
        return state, str(err)
    return state, ""


def run_case(scene_path: str, results_path: str, retry_failed: bool = False) -> dict:
    """Run (or continue, or skip) one case; returns its summary row. Runs on a dask worker."""
    import time

    from .scene import load_scene

    t0 = time.perf_counter()
    state, error = run_or_resume(load_scene(scene_path), results_path, retry_failed)
    return summary_row(Path(results_path), error, time.perf_counter() - t0 if state in ("new", "resume") else None)


def summary_row(path: Path, error: str = "", wall: float | None = None) -> dict:
    """The verdict and costs of a finished (or failed) case, from its results file."""
    import h5py

    row = {key: "" for key in COLUMNS}
    row["results"] = path.name
    with h5py.File(path, "r") as f:
        row["status"] = str(f.attrs.get("status", ""))
        row["error"] = (error or str(f.attrs.get("message", ""))) if row["status"] != "completed" else ""
        model = f["model"].attrs if "model" in f else {}
        row["wall_s"] = float(model.get("wall_time_s", math.nan)) if wall is None else wall
        verdict = dict(f["verdict"].attrs) if "verdict" in f else {}
    if verdict:
        row.update(verdict=str(verdict.get("verdict", "")), frequency_hz=float(verdict.get("frequency_hz", math.nan)),
                   amplitude_mm=float(verdict.get("amplitude_mm", math.nan)), cycles=int(verdict.get("cycles", 0)),
                   needed_time_s=float(verdict.get("needed_time_s", math.nan)),
                   end_time_s=float(verdict.get("end_time_s", math.nan)))
    if row["status"] == "completed" and verdict:
        from .summary import summarize

        mode = summarize(path).mode  # from the snapshots of the last regime
        row["mode"] = "" if mode is None else int(mode)
    return row


def _client(scheduler: str | None, workers: int | None):
    from distributed import Client, LocalCluster

    if scheduler:
        return Client(scheduler), None
    cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                           dashboard_address=None)
    return Client(cluster), cluster


def prepare(sweep_path, out_dir) -> tuple[dict, list[Case], list[tuple[str, str]]]:
    """Check the sweep and write its case scenes; returns (settings, cases, (scene, results) paths)."""
    settings, cases = load_sweep(sweep_path)
    out = Path(out_dir)
    (out / "cases").mkdir(parents=True, exist_ok=True)
    jobs = []
    for case in cases:
        scene_path = out / "cases" / f"{case.name}.toml"
        scene_path.write_text(case.scene.source)
        jobs.append((str(scene_path), str(out / f"{case.name}.h5")))
    return settings, cases, jobs


def run_sweep(sweep_path, out_dir, scheduler: str | None = None, workers: int | None = None,
              retry_failed: bool = False, progress: bool = True) -> Path:
    """Run every case of ``sweep_path`` into ``out_dir``; returns the summary CSV's path."""
    from distributed import as_completed
    from tqdm import tqdm

    from .sweepspec import read_sweep_file

    if "threshold" in read_sweep_file(sweep_path):
        raise SweepError(f"{sweep_path}: has a [threshold] table: run it with `ngslce threshold`")
    settings, cases, jobs = prepare(sweep_path, out_dir)
    client, cluster = _client(scheduler, workers)
    rows: dict[int, dict] = {}
    try:
        futures = {client.submit(run_case, s, r, retry_failed, pure=False, key=f"ngslce-case-{c.name}"): c.index
                   for c, (s, r) in zip(cases, jobs)}
        with tqdm(total=len(futures), desc="cases", disable=not progress) as bar:
            for future in as_completed(futures):
                index = futures[future]
                try:
                    rows[index] = future.result()
                except Exception as err:  # a worker died or the case raised: recorded, the sweep goes on
                    rows[index] = {**{k: "" for k in COLUMNS}, "status": "failed", "error": repr(err),
                                   "results": Path(jobs[index][1]).name}
                bar.update(1)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return write_summary(out_dir, settings, cases, [rows[c.index] for c in cases])


def write_summary(out_dir, settings: dict, cases: list[Case], rows: list[dict]) -> Path:
    """summary.csv and summary.nc in ``out_dir``; returns the CSV's path."""
    out = Path(out_dir)
    fields = list(settings["axes"])
    csv_path = out / "summary.csv"
    with open(csv_path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["case"] + fields + list(COLUMNS))
        for case, row in zip(cases, rows):
            writer.writerow([case.index] + [case.values[k] for k in fields] + [row.get(k, "") for k in COLUMNS])
    _write_netcdf(out / "summary.nc", settings, cases, rows)
    return csv_path


def _number(value) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def _write_netcdf(path: Path, settings: dict, cases: list[Case], rows: list[dict]) -> None:
    from scipy.io import netcdf_file

    n = len(cases)
    with netcdf_file(path, "w", version=2) as nc:
        nc.title = f"ngslce sweep {settings['name']}"
        nc.createDimension("case", n)
        index = nc.createVariable("case", "i4", ("case",))
        index[:] = [c.index for c in cases]
        for key in settings["axes"]:
            values = [c.values[key] for c in cases]
            if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
                var = nc.createVariable(key.replace(".", "__"), "f8", ("case",))
                var[:] = np.array(values, dtype=float)
                var.long_name = key
        code = nc.createVariable("verdict", "i1", ("case",))
        code[:] = [VERDICTS.index(r["verdict"]) if r.get("verdict") in VERDICTS else -1 for r in rows]
        code.flag_values = np.arange(len(VERDICTS), dtype="i1")
        code.flag_meanings = " ".join(VERDICTS)
        code._FillValue = np.int8(-1)
        for key, unit in (("frequency_hz", "Hz"), ("amplitude_mm", "mm"), ("mode", "1"), ("cycles", "1"),
                          ("needed_time_s", "s"), ("wall_s", "s")):
            var = nc.createVariable(key, "f8", ("case",))
            var[:] = [_number(r.get(key)) for r in rows]
            var.units = unit


__all__ = ["SweepError", "case_state", "prepare", "results_status", "run_case", "run_or_resume", "run_sweep",
           "summary_row", "write_summary"]
