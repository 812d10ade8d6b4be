"""Throughput of a sweep with one and with two dask workers on this machine's 2 cores.

The regime maps (Figs. 6, 8, 9) are sweeps: many independent runs, one single-threaded worker per
core (``ngslce sweep``, ``ngslce.sweep.run_sweep``). This benchmark runs the same small sweep twice,
into fresh folders, once on a LocalCluster of one worker and once on two, and prints the cases per hour
of each and their ratio. The cases: the Fig. 5 scene (submerged 6 mm beam, Stokes, light with its
shadow, the paper-calibrated law) on the quick mesh of the map study (12 elements along, fluid 4 mm),
at ``CASES`` intensities across the map's range, each for ``END_TIME`` s: long enough that the first
large swing and its shadow switching are inside, so the step sizes and refactorisations are those of
a map cell. Before the two sweeps one case runs in this process for a few steps, so that the compiled
forms are on disk (ngslce/compiled.py) and neither sweep compiles them (each process still compiles
NGSolve's small unit of pointers).

Each case's own wall (the summary's ``wall_s``: what ``ngslce.sweep.run_case`` took on its worker --
reading the scene, meshing, building the forms, the time steps, writing the results file) summed over
the cases and divided by the workers' wall says how much of the cores the sweep kept busy; the rest is
starting the workers, a worker waiting for the other's last case, and what a case does after its
timing (the summary row's mode fit).

Prints per worker count the wall, the cases per hour and the sum of the cases' own wall, and as the
last line ``sweep throughput 2 workers / 1 worker: <X>x (<A> against <B> cases per hour)``. ``--json``
writes doc/data/sweep_throughput.json. Time it on a quiet machine: a second heavy process on the 2
cores takes one of the two workers' cores.

Cost: about 10 minutes on 2 cores (the one-worker sweep is two thirds of it).

Run::

    python studies/benchmarks/sweep_throughput.py [--cases 4] [--end-time 0.4] [--json]
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import platform
import tempfile
import time
from pathlib import Path

SCENE = Path(__file__).parents[1] / "scenes" / "fig5.toml"
JSON_PATH = Path(__file__).parents[2] / "doc" / "data" / "sweep_throughput.json"
#: the map study's quick mesh (studies/fig6_fig8_regime_map.py, mode "quick")
MESH = {"beam_elements_along": 12, "fluid_h_max": 4e-3}
#: 4 cases: two per worker, so that the two-worker sweep is not bounded by one case left over
CASES = 4
#: s of simulated time: the beam is released, bends into its shadow and swings back by then
END_TIME = 0.4
#: W/m^2: within the map's range on the paper-calibrated law (14,000-20,000 of its 12,000-20,000
#: mW/cm^2), where every cell swings through its shadow early
LOW, HIGH = 1.4e5, 2.0e5


def sweep_toml(cases: int, end_time: float) -> str:
    """The benchmark's sweep file: the Fig. 5 scene at ``cases`` intensities on the quick mesh."""
    step = (HIGH - LOW) / max(cases - 1, 1)
    intensities = ", ".join(f"{LOW + k * step:.6g}" for k in range(cases))
    lines = [f'base = "{SCENE.as_posix()}"', 'name = "throughput"', "[grid]",
             f'"light.peak_intensity" = [{intensities}]', "[set]", f'"analysis.end_time" = {end_time}',
             '"output.png" = false']
    lines += [f'"mesh.{key}" = {value}' for key, value in MESH.items()]
    return "\n".join(lines) + "\n"


def warm_compile_cache(folder: Path) -> None:
    """Run one case for a few steps here, so that the forms' compiled code is on disk."""
    from ngslce.sweep import prepare, run_case

    path = folder / "warm.toml"
    path.write_text(sweep_toml(1, 0.005))
    _, _, jobs = prepare(path, folder / "warm")
    run_case(*jobs[0])


def measure(workers: int, folder: Path, cases: int, end_time: float) -> dict:
    """Run the sweep on ``workers`` workers into a fresh ``folder``; its wall and the cases' own."""
    from ngslce.sweep import run_sweep

    folder.mkdir(parents=True)
    path = folder / "sweep.toml"
    path.write_text(sweep_toml(cases, end_time))
    t0 = time.perf_counter()
    summary = run_sweep(path, folder / "runs", workers=workers, progress=False)
    wall = time.perf_counter() - t0
    with open(summary, newline="") as f:
        rows = list(csv.DictReader(f))
    failed = [row["results"] for row in rows if row["status"] != "completed"]
    if failed:
        raise SystemExit(f"sweep_throughput: cases did not complete with {workers} worker(s): {failed}")
    case_wall = sum(float(row["wall_s"]) for row in rows)
    return {"workers": workers, "cases": len(rows), "wall_s": wall, "cases_per_hour": 3600 * len(rows) / wall,
            "case_wall_s": case_wall, "busy": case_wall / (workers * wall)}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=CASES, help=f"cases per sweep (default {CASES})")
    parser.add_argument("--end-time", type=float, default=END_TIME, help=f"s per case (default {END_TIME})")
    parser.add_argument("--json", action="store_true", help=f"write {JSON_PATH.relative_to(JSON_PATH.parents[2])}")
    args = parser.parse_args(argv)
    if args.cases < 2 or not args.end_time > 0:
        parser.error("--cases must be >= 2 and --end-time > 0")
    results, load_before = [], os.getloadavg()[0]
    with tempfile.TemporaryDirectory(prefix="ngslce-throughput-") as tmp:
        warm_compile_cache(Path(tmp))
        for workers in (1, 2):
            result = measure(workers, Path(tmp) / f"workers{workers}", args.cases, args.end_time)
            results.append(result)
            print(f"{workers} worker(s): wall {result['wall_s']:.1f} s, {result['cases_per_hour']:.1f} cases per "
                  f"hour, the cases' own wall {result['case_wall_s']:.1f} s ({100 * result['busy']:.0f} % of "
                  f"the workers' wall)", flush=True)
    one, two = results
    ratio = two["cases_per_hour"] / one["cases_per_hour"]
    if args.json:
        import ngsolve

        from ngslce.io import git_commit

        record = {"scene": "studies/scenes/fig5.toml", "mesh": MESH, "cases": args.cases,
                  "end_time_s": args.end_time, "intensities_w_m2": [LOW, HIGH], "runs": results,
                  "ratio_two_over_one": ratio, "ngsolve": ngsolve.__version__, "machine": platform.node(),
                  "date": time.strftime("%Y-%m-%d"), "commit": git_commit(),
                  "load_average_start_end": [load_before, os.getloadavg()[0]]}
        JSON_PATH.write_text(json.dumps(record, indent=1) + "\n")
    print(f"sweep throughput 2 workers / 1 worker: {ratio:.2f}x ({two['cases_per_hour']:.1f} against "
          f"{one['cases_per_hour']:.1f} cases per hour)")


if __name__ == "__main__":
    main()
