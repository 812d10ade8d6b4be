"""The speed targets of issue 11 against the last measurements, as one table for doc/performance.md.

What it shows: each target (a step against its floor, rejected steps, wall times, the FSI step against
the plain NGSolve path, the answer unchanged), its goal, the value measured and whether it is met, with
the commit and the machine's load average of the measurement. It measures nothing itself: it reads
what ``oscillation_cost.py --json`` (quick and default level) and ``fsi_step.py --json`` wrote to
doc/data/ and writes doc/data/speed_targets_table.md. A target whose measurement is missing is listed
as "not measured".

Cost: instantaneous. Run::

    python studies/benchmarks/speed_targets.py
"""

from __future__ import annotations

import json
from pathlib import Path

DATA = Path(__file__).resolve().parents[2] / "doc" / "data"
TABLE = DATA / "speed_targets_table.md"

#: key -> (label, goal, sense, unit): sense "max": the measured value must not exceed the goal, "min":
#: it must reach it
TARGETS = {
    "quick_step_over_floor": ("oscillating step / its in-run floor, quick mesh, whole 2 s run", 4.0, "max",
                              "x"),
    "quick_rejected_percent": ("rejected steps, % of accepted (quick)", 10.0, "max", "%"),
    "quick_wall": ("wall of the 2 s oscillating run, quick mesh (s)", 120.0, "max", "s"),
    "default_wall": ("wall of the 2 s oscillating run, default mesh (s)", 300.0, "max", "s"),
    "default_step_over_floor": ("oscillating step / its in-run floor, default mesh, whole 2 s run",
                                4.0, "max", "x"),
    "frequency_change_percent": ("second-half frequency, shipped vs before (%)", 0.5, "max", "%"),
    "fsi_ratio": ("fsi_step: plain / ngslce, 10 steps incl. the first", 40.0, "min", "x"),
    "fsi_step_over_floor": ("fsi_step: ngslce step / floor, incl. the first", 2.5, "max", "x"),
    # the same two without the first step, which pays the one-off symbolic analysis of the matrix
    "fsi_ratio_later": ("fsi_step: plain / ngslce, without the first step", 40.0, "min", "x"),
    "fsi_step_over_floor_later": ("fsi_step: ngslce step / floor, without the first step", 2.5, "max", "x"),
}


def measured_values(oscillation: dict | None, fsi: dict | None) -> dict:
    """Target key -> (value, where measured) from the two benchmarks' JSON documents (None: absent)."""
    out = {}
    records = {(r.get("level", "quick"), r["config"]): r for r in (oscillation or {}).get("records", [])}

    def where(r):
        load = r.get("load_average_start_end")
        commit = str(r.get("commit", "?"))
        commit = commit[:8] + ("-dirty" if commit.endswith("-dirty") else "")
        return f"{commit}, load {load[0]:.1f}-{load[1]:.1f}" if load else commit

    quick, default = records.get(("quick", "shipped")), records.get(("default", "shipped"))
    if quick is not None:
        # the in-run floor (the two operations at their average cost over the run) where recorded
        floor = quick.get("floor_in_run", quick["floor"])
        out["quick_step_over_floor"] = (quick["wall"] / quick["steps"] / floor, where(quick))
        out["quick_rejected_percent"] = (100.0 * quick["rejected"] / quick["steps"], where(quick))
        out["quick_wall"] = (quick["wall"], where(quick))
        before = records.get(("quick", "before"))
        if before is not None:
            change = 100.0 * abs(quick["frequency"] / before["frequency"] - 1.0)
            out["frequency_change_percent"] = (change, where(quick))
    if default is not None:
        out["default_wall"] = (default["wall"], where(default))
        if "floor_in_run" in default:
            out["default_step_over_floor"] = (default["wall"] / default["steps"] / default["floor_in_run"],
                                              where(default))
    if fsi is not None:
        out["fsi_ratio"] = (fsi["ratio"], where(fsi))
        out["fsi_step_over_floor"] = (fsi["step_over_floor"], where(fsi))
        out["fsi_ratio_later"] = (fsi["ratio_without_first_step"], where(fsi))
        out["fsi_step_over_floor_later"] = (fsi["step_over_floor_without_first_step"], where(fsi))
    return out


def table_rows(values: dict) -> list[str]:
    """Markdown rows: target, goal, measured, met, measurement."""
    rows = ["| target | goal | measured | met | measured at (commit, load average) |", "|---|---|---|---|---|"]
    for key, (label, goal, sense, unit) in TARGETS.items():
        bound = "<=" if sense == "max" else ">="
        if key not in values:
            rows.append(f"| {label} | {bound} {goal:g} {unit} | not measured | - | - |")
            continue
        value, where = values[key]
        met = value <= goal if sense == "max" else value >= goal
        rows.append(f"| {label} | {bound} {goal:g} {unit} | {value:.3g} {unit} | {'yes' if met else 'no'} | "
                    f"{where} |")
    return rows


def _load(name: str) -> dict | None:
    path = DATA / name
    return json.loads(path.read_text()) if path.exists() else None


def main() -> None:
    rows = table_rows(measured_values(_load("oscillation_cost.json"), _load("fsi_step.json")))
    TABLE.write_text("\n".join(rows) + "\n")
    print("\n".join(rows))
    print(f"wrote {TABLE}")


if __name__ == "__main__":
    main()
