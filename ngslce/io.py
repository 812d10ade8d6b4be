"""HDF5 results files: one per run, holding the scene, versions and results (SI units).

Everything a run produces is kept in memory and written by :meth:`ResultsFile.flush` to a temporary
file beside the target, which then atomically replaces it (``os.replace``). A run killed at any moment
therefore leaves either the previous complete file or the new complete one, never a half-written one.
The layout is documented in ``doc/results.md`` and needs nothing but h5py to read.
"""

from __future__ import annotations

import dataclasses
import datetime
import json
import os
import platform
import subprocess
from pathlib import Path

import h5py
import numpy as np

FORMAT = "ngslce-results"
FORMAT_VERSION = 1


def git_commit() -> str:
    """The commit of the ngslce source tree, or '' when it is not a git checkout."""
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True,
                             timeout=5, check=True)
        dirty = subprocess.run(["git", "status", "--porcelain"], cwd=here, capture_output=True, text=True,
                               timeout=5, check=True)
    except (OSError, subprocess.SubprocessError):
        return ""
    return out.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")


def versions() -> dict[str, str]:
    """Versions of ngslce and the libraries whose numbers it depends on."""
    import ngsolve
    import netgen
    import scipy

    from . import __version__

    return {"ngslce": __version__, "ngsolve": ngsolve.__version__, "netgen": netgen.__version__,
            "numpy": np.__version__, "scipy": scipy.__version__, "h5py": h5py.__version__,
            "python": platform.python_version()}


def scene_json(scene) -> str:
    """Every field of a scene, defaults included, as JSON (``null`` = physics off)."""
    return json.dumps(dataclasses.asdict(scene) | {"source": None}, default=list, indent=1)


def _restart_key(resolved: dict) -> dict:
    """The part of a resolved scene a restart must keep: all but the end time, the output and the name."""
    key = {k: v for k, v in resolved.items() if k not in ("output", "name", "description", "source")}
    key["analysis"] = {k: v for k, v in key["analysis"].items() if k != "end_time"}
    return key


class ResultsFile:
    """In-memory results of one run, flushed atomically to ``path``.

    Parameters
    ----------
    path : path-like
        Target HDF5 file.
    scene : ngslce.scene.Scene
        Stored as its TOML source and as JSON of every resolved field (defaults included).
    """

    def __init__(self, path, scene):
        self.path = Path(path)
        self.attrs: dict = {"format": FORMAT, "format_version": FORMAT_VERSION,
                            "created": datetime.datetime.now(datetime.timezone.utc).isoformat(),
                            "git_commit": git_commit(), "status": "running", "message": ""}
        self.attrs.update({f"version_{k}": v for k, v in versions().items()})
        self.scene_toml = scene.source
        self.scene_json = scene_json(scene)
        self.groups: dict[str, dict] = {}  # name -> {"attrs": {}, "data": {key: array}, "units": {}}
        self.series: dict[str, dict[str, list]] = {}  # appendable rows, written as arrays

    def group(self, name: str) -> dict:
        return self.groups.setdefault(name, {"attrs": {}, "data": {}, "units": {}})

    def set(self, group: str, key: str, value, unit: str = "") -> None:
        """Store an array (or scalar) ``group/key`` with its SI unit."""
        g = self.group(group)
        g["data"][key] = np.asarray(value)
        g["units"][key] = unit

    def set_attrs(self, group: str, **attrs) -> None:
        self.group(group)["attrs"].update(attrs)

    def append(self, group: str, units: dict[str, str] | None = None, **row) -> None:
        """Append one row of a time series (every key a scalar or array of fixed shape)."""
        series = self.series.setdefault(group, {})
        for key, value in row.items():
            series.setdefault(key, []).append(np.asarray(value))
        if units:
            self.group(group)["units"].update(units)

    def finish(self, status: str, message: str = "") -> None:
        """Record the final status ('completed' or 'failed') and flush."""
        self.attrs["status"], self.attrs["message"] = status, message
        self.flush()

    def flush(self) -> None:
        """Write everything to a temporary file and atomically move it onto ``path``."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.path.with_name(f".{self.path.name}.{os.getpid()}.tmp")
        try:
            self._write(tmp)
            with open(tmp, "rb") as fh:
                os.fsync(fh.fileno())  # on disk before it replaces the previous complete file
        except BaseException:
            tmp.unlink(missing_ok=True)
            raise
        os.replace(tmp, self.path)

    def _write(self, path) -> None:
        with h5py.File(path, "w") as f:
            f.attrs.update(self.attrs)
            f["scene"] = self.scene_toml
            f["scene_resolved"] = self.scene_json
            for name in sorted(set(self.groups) | set(self.series)):
                g = f.require_group(name)
                spec = self.groups.get(name, {"attrs": {}, "data": {}, "units": {}})
                g.attrs.update(spec["attrs"])
                data = dict(spec["data"])
                data.update({k: np.stack(v) for k, v in self.series.get(name, {}).items() if v})
                for key, value in data.items():
                    ds = g.create_dataset(key, data=value)
                    unit = spec["units"].get(key, "")
                    if unit:
                        ds.attrs["unit"] = unit


def read_results(path) -> dict:
    """Read a results file into nested dicts of numpy arrays (plus ``attrs`` and ``scene``)."""
    out: dict = {}
    with h5py.File(path, "r") as f:
        if f.attrs.get("format") != FORMAT:
            raise ValueError(f"{path}: not an ngslce results file")
        out["attrs"] = dict(f.attrs)
        out["scene"] = f["scene"][()].decode() if isinstance(f["scene"][()], bytes) else f["scene"][()]
        resolved = f["scene_resolved"][()]
        out["scene_resolved"] = json.loads(resolved.decode() if isinstance(resolved, bytes) else resolved)
        for name, g in f.items():
            if isinstance(g, h5py.Group):
                out[name] = {k: v[()] for k, v in g.items()} | {"attrs": dict(g.attrs)}
    return out


def read_checkpoint(path, scene) -> dict:
    """The checkpoint and the time series of a results file, to continue a run of ``scene`` from it."""
    with h5py.File(path, "r") as f:
        if "checkpoint" not in f:
            raise ValueError(f"{path}: has no checkpoint to restart from")
        stored = f["scene_resolved"][()]
        stored = json.loads(stored.decode() if isinstance(stored, bytes) else stored)
        if _restart_key(stored) != _restart_key(json.loads(scene_json(scene))):
            raise ValueError(f"{path}: was written by a different scene; a restart may change only "
                             "analysis.end_time and [output]")
        checkpoint = {k: v[()] for k, v in f["checkpoint"].items()}
        series = {}
        for group in ("timeseries", "snapshots", "remeshes"):
            if group in f:
                series[group] = {k: list(v[()]) for k, v in f[group].items()}
    return {"checkpoint": checkpoint, "series": series}
