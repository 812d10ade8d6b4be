"""HDF5 results files: one per run, holding the scene, versions and results (SI units).

Everything a run produces is kept in memory and written by :meth:`ResultsFile.flush` to a temporary
file beside the target, which then atomically replaces it (``os.replace``). A run killed at any moment
therefore leaves either the previous complete file or the new complete one, never a half-written one.
The layout is documented in ``doc/results.md`` and needs nothing but h5py to read.
"""

from __future__ import annotations

import dataclasses
import datetime
import functools
import glob
import json
import os
import platform
import subprocess
from pathlib import Path

import h5py
import numpy as np

from .tomlwrite import scene_toml

FORMAT = "ngslce-results"
FORMAT_VERSION = 1

#: run statuses (root attr ``status``): written at the start, at the end, or when a run stopped early
STATUSES = ("running", "completed", "failed", "interrupted")


class ResultsFileError(ValueError):
    """A file is not a readable ngslce results file; the message names the file and says why."""


class RestartError(ResultsFileError):
    """A results file a run cannot continue from: no or a damaged checkpoint, another scene, another
    format version. The message names the file and what is wrong."""


class ResultsWriteError(OSError):
    """Writing a results file failed (disk full, no permission, ...). The previous complete version of
    the file, if any, is untouched."""


def descends_from(commit: str, ancestor: str, root: Path) -> bool:
    """Whether ``commit`` descends from (or is) ``ancestor`` in the git checkout at ``root``; False for
    no commit ('' or '-'). Raises RuntimeError when git cannot tell (an unknown commit, no checkout)."""
    if commit in ("", "-"):
        return False
    ask = subprocess.run(["git", "merge-base", "--is-ancestor", ancestor, commit], cwd=root,
                         capture_output=True, text=True, timeout=30)
    if ask.returncode not in (0, 1):  # 1: not an ancestor; anything else: git could not tell
        raise RuntimeError(f"cannot tell whether commit {commit} descends from {ancestor}: {ask.stderr.strip()}")
    return ask.returncode == 0


@functools.cache
def git_commit() -> str:
    """The commit of the ngslce source tree, or '' when it is not a git checkout.

    Read once per process: a process runs the code it imported, and a run continued hours later in the
    same process (the convergence study's extensions) must not take the commit that HEAD has moved to.
    """
    here = Path(__file__).resolve().parent
    try:
        # generous timeouts: on a loaded machine 5 s left runs of the convergence study without a commit;
        # tracked files only (scanning untracked run outputs in the tree is what is slow)
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True,
                             timeout=30, check=True)
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=here,
                               capture_output=True, text=True, timeout=30, check=True)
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


#: the [analysis] fields that say only how long to run: a restart may change them
RUN_LENGTH_FIELDS = ("end_time", "until_decided", "max_end_time")


def _restart_key(resolved: dict) -> dict:
    """The part of a resolved scene a restart must keep: all but how long to run (RUN_LENGTH_FIELDS),
    the output and the name."""
    key = {k: v for k, v in resolved.items() if k not in ("output", "name", "description", "source")}
    key["analysis"] = {k: v for k, v in key["analysis"].items() if k not in RUN_LENGTH_FIELDS}
    return key


def _section_defaults(scene) -> dict:
    """Each switched-on table's defaults, as JSON values (for fields a stored scene may lack)."""
    return {f.name: json.loads(json.dumps(dataclasses.asdict(type(value)()), default=list))
            for f in dataclasses.fields(scene) if dataclasses.is_dataclass(value := getattr(scene, f.name))}


def _scene_differences(stored, current, defaults, path: str = "") -> list[str]:
    """Dotted names of the fields in which two resolved scenes differ. A field the stored scene lacks
    was added to ngslce after that run, with a default that keeps the behaviour it had: it differs only
    if the current scene sets another value."""
    names = []
    for key, value in current.items():
        default = defaults.get(key) if isinstance(defaults, dict) else None
        if key not in stored:
            if not isinstance(defaults, dict) or key not in defaults or value != default:
                names.append(path + key)
        elif isinstance(value, dict) and isinstance(stored[key], dict):
            names += _scene_differences(stored[key], value, default, f"{path}{key}.")
        elif value != stored[key]:
            names.append(path + key)
    return names + [path + key for key in stored if key not in current]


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
        self.scene_toml = scene_toml(scene)  # the TOML of the scene that ran (rewritten if it was changed)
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
        """Record the final status (one of :data:`STATUSES`) and flush."""
        if status not in STATUSES:
            raise ValueError(f"status {status!r} is not one of {STATUSES}")
        self.attrs["status"], self.attrs["message"] = status, message
        self.flush()

    def flush(self) -> None:
        """Write everything to a temporary file and atomically move it onto ``path``.

        Raises
        ------
        ResultsWriteError
            If writing fails (e.g. ENOSPC); ``path`` then still holds its previous complete version.
        """
        tmp = self.path.with_name(f".{self.path.name}.{os.getpid()}.tmp")
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            _remove_stale_temporaries(self.path)
            self._write(tmp)
            with open(tmp, "rb") as fh:
                os.fsync(fh.fileno())  # on disk before it replaces the previous complete file
            os.replace(tmp, self.path)
        except OSError as err:
            tmp.unlink(missing_ok=True)
            kept = "its previous version is intact" if self.path.exists() else "nothing was written"
            failure = ResultsWriteError(f"cannot write the results file {self.path}: {err.strerror or err}; "
                                        f"{kept}")
            failure.errno = err.errno
            raise failure from err
        except BaseException:
            tmp.unlink(missing_ok=True)
            raise
        _fsync_directory(self.path.parent)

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


def _remove_stale_temporaries(path: Path) -> None:
    """Temporary files of ``path`` left by writers that were killed (their process is gone)."""
    for tmp in path.parent.glob(f".{glob.escape(path.name)}.*.tmp"):
        try:
            pid = int(tmp.name[len(path.name) + 2:-len(".tmp")])
            os.kill(pid, 0)  # raises if no such process
        except ProcessLookupError:
            tmp.unlink(missing_ok=True)
        except (ValueError, PermissionError):
            continue  # not one of ours, or a live process of another user


def _fsync_directory(directory: Path) -> None:
    """Make the rename durable (a crash of the machine, not only of the process, keeps it)."""
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return  # e.g. a platform without directory descriptors: the rename is still atomic
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def open_results(path) -> h5py.File:
    """Open an ngslce results file for reading.

    Raises
    ------
    ResultsFileError
        If ``path`` does not exist, is a directory, cannot be read, is not HDF5 or not an ngslce file.
    """
    path = Path(path)
    if not path.exists():
        raise ResultsFileError(f"{path}: no such file")
    if path.is_dir():
        raise ResultsFileError(f"{path}: is a directory, not a results file")
    try:
        f = h5py.File(path, "r")
    except PermissionError:
        raise ResultsFileError(f"{path}: cannot be read (permission denied)") from None
    except OSError as err:  # h5py: "file signature not found" and the like
        raise ResultsFileError(f"{path}: not an HDF5 file ({err})") from None
    if f.attrs.get("format") != FORMAT:
        f.close()
        raise ResultsFileError(f"{path}: an HDF5 file, but not an ngslce results file")
    return f


def read_results(path) -> dict:
    """Read a results file into nested dicts of numpy arrays (plus ``attrs`` and ``scene``)."""
    out: dict = {}
    with open_results(path) as f:
        out["attrs"] = dict(f.attrs)
        out["scene"] = f["scene"][()].decode() if isinstance(f["scene"][()], bytes) else f["scene"][()]
        resolved = f["scene_resolved"][()]
        out["scene_resolved"] = json.loads(resolved.decode() if isinstance(resolved, bytes) else resolved)
        for name, g in f.items():
            if isinstance(g, h5py.Group):
                out[name] = _read_tree(g)
    return out


def _read_tree(g: h5py.Group) -> dict:
    """A group as a dict: datasets as arrays, subgroups (the field records) as dicts, ``attrs``."""
    return {k: _read_tree(v) if isinstance(v, h5py.Group) else v[()] for k, v in g.items()} | {
        "attrs": dict(g.attrs)}


def _read_groups(g: h5py.Group, prefix: str) -> dict:
    """Every subgroup below ``g`` as ResultsFile group specs, by full name (``prefix/...``)."""
    out = {}
    for key, value in g.items():
        if isinstance(value, h5py.Group):
            name = f"{prefix}/{key}"
            datasets = {k: v for k, v in value.items() if isinstance(v, h5py.Dataset)}
            out[name] = {"attrs": dict(value.attrs), "data": {k: v[()] for k, v in datasets.items()},
                         "units": {k: v.attrs["unit"] for k, v in datasets.items() if "unit" in v.attrs}}
            out.update(_read_groups(value, name))
    return out


def read_checkpoint(path, scene) -> dict:
    """The checkpoint and the time series of a results file, to continue a run of ``scene`` from it.

    Returns ``{"checkpoint": arrays, "checkpoint_attrs": attrs, "series": rows, "groups": specs}``,
    ``groups`` holding the field records (``/fields/*``, :mod:`ngslce.fieldstore`) to carry over.

    Raises
    ------
    RestartError
        If the file is not a results file (:class:`ResultsFileError`), was written in another format
        version or by a scene that differs in more than how long to run (``analysis.end_time``,
        ``until_decided``, ``max_end_time``) and ``[output]``, or its
        checkpoint is missing or damaged (keys missing, arrays of unequal length, NaN or inf).
    """
    try:
        f = open_results(path)
    except ResultsFileError as err:
        raise RestartError(str(err)) from None
    with f:
        version = f.attrs.get("format_version")
        if version != FORMAT_VERSION:
            raise RestartError(f"{path}: written in results format version {version}; this ngslce "
                               f"continues runs of version {FORMAT_VERSION} only")
        if "checkpoint" not in f:
            raise RestartError(f"{path}: has no checkpoint to restart from")
        stored = f["scene_resolved"][()]
        stored = json.loads(stored.decode() if isinstance(stored, bytes) else stored)
        differences = _scene_differences(_restart_key(stored), _restart_key(json.loads(scene_json(scene))),
                                         _section_defaults(scene))
        if differences:
            raise RestartError(f"{path}: was written by a different scene (it differs in "
                               f"{', '.join(differences[:5])}{', ...' if len(differences) > 5 else ''}); a "
                               f"restart may change only analysis.{', '.join(RUN_LENGTH_FIELDS)} and [output]")
        checkpoint = {k: v[()] for k, v in f["checkpoint"].items()}
        checkpoint_attrs = dict(f["checkpoint"].attrs)
        series = {}
        for group in ("timeseries", "snapshots", "remeshes", "fields"):
            if group in f:
                series[group] = {k: list(v[()]) for k, v in f[group].items() if isinstance(v, h5py.Dataset)}
        groups = _read_groups(f["fields"], "fields") if "fields" in f else {}
        if groups:
            groups["fields"] = {"attrs": dict(f["fields"].attrs), "data": {}, "units": {"time": "s"}}
    check_checkpoint(checkpoint, path)
    return {"checkpoint": checkpoint, "checkpoint_attrs": checkpoint_attrs, "series": series, "groups": groups}


def check_checkpoint(data: dict, path) -> None:
    """Raise :class:`RestartError` unless ``data`` is a complete, finite checkpoint (doc/results.md)."""
    from .history import VECTOR_KEYS

    missing = [k for k in (*VECTOR_KEYS.values(), "time", "dt", "last_dt") if k not in data]
    if missing:
        raise RestartError(f"{path}: the checkpoint lacks {', '.join(missing)}; it is damaged")
    sizes = {k: np.shape(data[k]) for k in VECTOR_KEYS.values()}
    if len(set(sizes.values())) != 1 or len(next(iter(sizes.values()))) != 1:
        shapes = ", ".join(f"{k} {v}" for k, v in sizes.items())
        raise RestartError(f"{path}: the checkpoint's vectors differ in shape ({shapes}); it is damaged")
    for key, value in data.items():
        value = np.asarray(value)
        if value.dtype.kind in "fc" and not np.isfinite(value).all():
            raise RestartError(f"{path}: the checkpoint's {key} holds NaN or inf; it is damaged")
    if not (float(data["time"]) >= 0 and float(data["dt"]) > 0):
        raise RestartError(f"{path}: the checkpoint's time {float(data['time'])!r} or step {float(data['dt'])!r} "
                           "is out of range; it is damaged")
    if "mesh_points" in data:
        points = len(np.asarray(data["mesh_points"]))
        for key, value in data.items():
            if key.startswith(("mesh_volume_", "mesh_segment_")):
                value = np.asarray(value)
                if value.dtype.kind not in "iu" or (value.size and not 0 <= value.min() <= value.max() < points):
                    raise RestartError(f"{path}: the checkpoint's {key} does not index its {points} mesh "
                                       "points; it is damaged")
