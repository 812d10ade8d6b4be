"""The onset of self-oscillation: bisection of one scene field between a static and an oscillating run.

For every row of a sweep's grid (e.g. each beam length), the field named in the sweep's
``[threshold]`` table (e.g. the light's peak intensity) is bracketed between ``low`` (must be static)
and ``high`` (must self-oscillate: "oscillating", "complex" or "intermittent") and bisected until the bracket is
narrower than ``rel_tol`` of its upper end (default 2 %). Each evaluation is a case of its own (a
results file in the output folder, named by its values), so a search that is run again reuses every
finished run: bisection with the same verdicts visits the same values. An "undecided" verdict stops
that row's search with the bracket it had (set ``analysis.until_decided = true`` in the sweep's
``[set]`` to let such runs go on until they are decided). Rows run in parallel on the sweep's dask
cluster, one evaluation per row at a time.

Sweep file::

    [threshold]
    field = "light.peak_intensity"
    low = 1.0e5
    high = 6.0e5
    rel_tol = 0.02
"""

from __future__ import annotations

import copy
import csv
from dataclasses import dataclass, field
from pathlib import Path

from .sweepspec import SweepError
from .verdict import SELF_OSCILLATING

ABOVE, BELOW = SELF_OSCILLATING, ("static",)


@dataclass
class Bracket:
    """The state of one row's search."""

    low: float
    high: float
    rel_tol: float
    status: str = "searching"  # "searching", "converged", "no bracket", "undecided"
    evaluated: dict = field(default_factory=dict)  # value -> verdict
    reason: str = ""

    @property
    def threshold(self) -> float:
        return 0.5 * (self.low + self.high)

    def shown(self) -> tuple[float | None, float | None]:
        """The bracket's ends that runs have shown to be ends: ``low`` if it was static, ``high`` if it
        self-oscillated (None where the run was undecided, of the other side, or never made)."""
        return (self.low if self.evaluated.get(self.low) in BELOW else None,
                self.high if self.evaluated.get(self.high) in ABOVE else None)

    def next_value(self) -> float | None:
        """The next value to evaluate, or None when the search has ended."""
        if self.status != "searching":
            return None
        for end in (self.low, self.high):  # the two ends first
            if end not in self.evaluated:
                return end
        if (self.high - self.low) <= self.rel_tol * abs(self.high):
            self.status = "converged"
            return None
        return self.threshold

    def record(self, value: float, verdict: str) -> None:
        """Take the verdict of a run at ``value``."""
        self.evaluated[value] = verdict
        if value in (self.low, self.high) and len(self.evaluated) <= 2:
            want = BELOW if value == self.low else ABOVE
            if verdict == "undecided":
                self.status, self.reason = "undecided", f"undecided at the bracket's end {value:g}"
            elif verdict not in want:
                self.status = "no bracket"
                self.reason = (f"{verdict} at {'low' if value == self.low else 'high'} = {value:g}; "
                               f"needs {' or '.join(want)}")
            return
        if verdict in BELOW:
            self.low = value
        elif verdict in ABOVE:
            self.high = value
        else:
            self.status, self.reason = "undecided", f"undecided at {value:g}"


def bisect(verdict_of, low: float, high: float, rel_tol: float = 0.02) -> Bracket:
    """Sequential search with a callable ``verdict_of(value) -> verdict word`` (tests, scripts)."""
    bracket = Bracket(low, high, rel_tol)
    while (value := bracket.next_value()) is not None:
        bracket.record(value, verdict_of(value))
    return bracket


def threshold_settings(spec: dict, where: str) -> dict:
    """The checked [threshold] table of a sweep file."""
    table = spec.get("threshold")
    if not isinstance(table, dict):
        raise SweepError(f"{where}: a threshold search needs a [threshold] table with field, low, high")
    unknown = set(table) - {"field", "low", "high", "rel_tol"}
    if unknown:
        raise SweepError(f"{where}: [threshold] has unknown keys {sorted(unknown)}; it takes field, low, high, rel_tol")
    if not isinstance(table.get("field"), str):
        raise SweepError(f"{where}: threshold.field: the dotted scene field to bisect is required")
    for key in ("low", "high"):
        if isinstance(table.get(key), bool) or not isinstance(table.get(key), (int, float)):
            raise SweepError(f"{where}: threshold.{key}: a number is required")
    rel_tol = table.get("rel_tol", 0.02)
    if isinstance(rel_tol, bool) or not isinstance(rel_tol, (int, float)) or not 0 < rel_tol < 1:
        raise SweepError(f"{where}: threshold.rel_tol: must be a number in (0, 1), got {rel_tol!r}")
    if not table["low"] < table["high"]:
        raise SweepError(f"{where}: threshold.low = {table['low']!r} must be < threshold.high = {table['high']!r}")
    return {"field": table["field"], "low": float(table["low"]), "high": float(table["high"]),
            "rel_tol": float(rel_tol)}


def run_threshold(sweep_path, out_dir, scheduler=None, workers=None, progress=True) -> Path:
    """Search the threshold for every grid row of a sweep file; returns ``thresholds.csv``'s path."""
    from distributed import as_completed

    from .sweep import _client, run_case
    from .sweepspec import read_sweep_file

    spec = read_sweep_file(sweep_path)
    settings_t = threshold_settings(spec, str(sweep_path))
    name = settings_t["field"]
    if name in spec.get("grid", {}) or name in spec.get("zip", {}) or name in spec.get("set", {}):
        raise SweepError(f"{sweep_path}: threshold.field {name!r} must not also be in [grid], [zip] or [set]")
    out = Path(out_dir)
    (out / "cases").mkdir(parents=True, exist_ok=True)
    # the rows: the sweep's cases, every one checked at both ends of the bracket before anything runs
    settings, rows = _rows(sweep_path, spec, settings_t)
    brackets = [Bracket(settings_t["low"], settings_t["high"], settings_t["rel_tol"]) for _ in rows]
    client, cluster = _client(scheduler, workers)
    try:
        pending = {}
        for i, row in enumerate(rows):
            pending[_submit(client, run_case, out, i, row, name, brackets[i].next_value())] = (i, brackets[i].next_value())
        queue = as_completed(list(pending))
        for future in queue:
            i, value = pending.pop(future)
            result = future.result()
            brackets[i].record(value, result.get("verdict") or "undecided")
            nxt = brackets[i].next_value()
            if nxt is not None:
                new = _submit(client, run_case, out, i, rows[i], name, nxt)
                pending[new] = (i, nxt)
                queue.add(new)
            if progress:
                b = brackets[i]
                print(f"row {i} {rows[i][0]}: {name} = {value:g} -> {result.get('verdict')}; bracket "
                      f"[{b.low:g}, {b.high:g}] ({b.status})", flush=True)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    path = out / "thresholds.csv"
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        fields = list(settings["axes"])
        writer.writerow(fields + ["threshold", "bracket_low", "bracket_high", "status", "runs", "reason"])
        for (values, _), b in zip(rows, brackets):  # an end no run has shown is left empty: not a bracket
            low, high = ("" if end is None else end for end in b.shown())
            writer.writerow([values[k] for k in fields] + [b.threshold if b.status == "converged" else "",
                                                           low, high, b.status, len(b.evaluated), b.reason])
    return path


def _rows(sweep_path, spec: dict, settings_t: dict):
    """(values, scene dict) per grid row, each checked at both ends of the bracket."""
    import tomllib

    from .sweepspec import expand

    rows = None
    for end in ("low", "high"):
        ends = copy.deepcopy(spec)
        ends.setdefault("set", {})[settings_t["field"]] = settings_t[end]
        settings, cases = expand(ends, Path(sweep_path))
        if rows is None:
            rows = [(case.values, tomllib.loads(case.scene.source)) for case in cases]
    return settings, rows


def _submit(client, run_case, out: Path, row: int, row_data, name: str, value: float):
    """Write the scene of row ``row`` at ``name`` = ``value`` and submit its run."""
    from .scene import scene_from_dict
    from .sweepspec import _set_dotted, _short
    from .tomlwrite import dict_toml

    values, data = row_data
    data = copy.deepcopy(data)
    _set_dotted(data, name, value, f"threshold row {row}")
    stem = "_".join([f"t{row:02d}"] + [f"{k.rsplit('.', 1)[-1]}={_short(v)}" for k, v in values.items()]
                    + [f"{name.rsplit('.', 1)[-1]}={value:.6g}"])
    text = dict_toml(data)
    scene_from_dict(data, source=text)  # checked (the bracket's ends were; a midpoint lies between)
    scene_path = out / "cases" / f"{stem}.toml"
    scene_path.write_text(text)
    return client.submit(run_case, str(scene_path), str(out / f"{stem}.h5"), pure=False, key=f"ngslce-{stem}")
