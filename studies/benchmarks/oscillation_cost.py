"""Cost of a self-oscillating run: steps, rejections, factorisations and the step against its floor.

What it shows: the demo scene of the Fig. 5 family (6 mm beam in water, quick mesh) with the Korpas law
at 35,000 mW/cm^2, which shadows itself every cycle, integrated for ``--end`` seconds with each solver configuration named
in ``--configs`` (default: the shipped one, and the one before GMRES reuse, compiled integrands and
kept factorisations: ``krylov_iterations = 0``, ``compile = "plain"``, ``factorizations = 1``,
``dt_ladder = 0``; ``one-factorisation``: the shipped path with one factorisation and no ladder), one
after the other in this process. For each it prints
steps, rejected steps, factorisations, GMRES iterations, wall time, the split of the wall time
(residuals, assembly, factorisation, back-substitutions, shadow, other), how much of the GMRES and
factorisation work follows a change of the step size, peak memory, the tip at the end,
and the floor of a step: one residual evaluation plus one back-substitution, at their average cost
over the run (times over counts, GMRES iterations included: the "in-run floor", which the last line
uses), and also timed on the final state with the final factorisation (median of 20; on the quiet
machine three identical runs gave 4.9, 5.9 and 7.0 ms that way: a short sample of a noisy machine).
Targets (issue 11): a step <= 4x its floor over the whole run, rejected steps <= 10 % of accepted, the
quick-level 2 s run <= 120 s. The answers must not change: the last lines compare the frequency and
amplitude of the configurations' tip motion over the run's second half (frequency within 0.5 %).

Time it on a quiet machine: a second heavy process on 2 cores distorts NGSolve's task manager badly.

Cost: the shipped configuration ~2-4 min for 2 s, the old one ~7-12 min.

Run::

    python studies/benchmarks/oscillation_cost.py [--end 2.0] [--threads 1] [--configs shipped,before]
        [--level quick|default] [--json]

``--level default`` runs the same scene on the shipped mesh defaults (24 beam elements along, fluid
h_max 2.5 mm: 10.6k dofs) instead of the demo's quick mesh, for the issue's default-level wall target
(2 s in <= 300 s; ~5 min). ``--json`` writes the records to doc/data/oscillation_cost.json, replacing
those of the same level and configuration, each with the commit and the machine's load average at the
start and the end, so that a reader can tell a quiet measurement from a shared one.

Last line: ``oscillating step / floor: <X>x, rejected <R> %, wall <W> s`` for the first configuration.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import resource
import statistics
import time
from importlib import resources
from pathlib import Path

import numpy as np
import ngsolve as ng

from ngslce.analysis import dominant_frequencies
from ngslce.driver import advance
from ngslce.scene import MeshOptions, load_scene
from ngslce.simulation import Model
from ngslce.threads import hold_library_threads
from ngslce.transient import TransientSolver

JSON_PATH = Path(__file__).resolve().parents[2] / "doc" / "data" / "oscillation_cost.json"

#: peak intensity (W/m^2) of the benchmark's demo scene under the Korpas law
KORPAS_INTENSITY = 3.5e5
#: configuration -> scene table -> fields changed from the shipped scene
CONFIGS = {
    "shipped": {},
    "before": {"solver": {"krylov_iterations": 0, "compile": "plain", "factorizations": 1},
               "time": {"dt_ladder": 0}},
    "plain-krylov": {"solver": {"compile": "plain"}},
    "compiled-chord": {"solver": {"krylov_iterations": 0}},
    "linear-predictor": {"time": {"predictor": "linear"}},
    # the dt-change cost: bridge a new dt on GMRES (the default until 2026-12-22) instead of
    # refactorising at once; grow dt less often (measured: 1.7x the steps, 1.24x the wall)
    "gmres-new-dt": {"solver": {"on_new_dt": "gmres", "factorizations": 1}},
    # one factorisation only and dt free of the ladder: the shipped path before 2026-12-24's cache
    "one-factorisation": {"solver": {"factorizations": 1}, "time": {"dt_ladder": 0}},
    # fewer kept: does the floor (residual, back-substitution) get dearer the more factorisations the
    # process holds? (a pair of separate runs showed 13 % with 12 kept against one; in one process,
    # 2026-12-24: 8.1 ms with 12 kept, 7.8 ms with 4, and 1.20x the wall with 4)
    "four-factorisations": {"solver": {"factorizations": 4}},
    "min-growth-1.5": {"time": {"min_growth": 1.5}},
}


#: mesh levels: the demo's quick mesh (7.2k dofs), or the shipped defaults (10.6k dofs), on which the
#: issue's second wall target (2 s in <= 300 s) is set
LEVELS = ("quick", "default")
DEFAULT_MESH = {"beam_elements_along": MeshOptions.beam_elements_along, "fluid_h_max": MeshOptions.fluid_h_max}


def floor_of(solver, repeat: int = 20) -> tuple[float, float]:
    """Median wall time (s) of one residual evaluation and of one back-substitution at the final state."""
    newton = solver.newton
    u = solver.model.state.vec
    res, out = u.CreateVector(), u.CreateVector()
    if newton.inverse is None:
        newton.form.AssembleLinearization(u)
        newton._refresh(u, newton.total)  # a factorisation to time its back-substitution
    residual, solve = [], []
    for _ in range(repeat):
        t0 = time.perf_counter()
        newton.form.Apply(u, res)
        t1 = time.perf_counter()
        out.data = newton.inverse * res
        t2 = time.perf_counter()
        residual.append(t1 - t0)
        solve.append(t2 - t1)
    return statistics.median(residual), statistics.median(solve)


def run(config: str, end: float, threads: int, level: str = "quick") -> dict:
    # the demo as the targets were set on: the Korpas law at 35,000 mW/cm^2 (it self-oscillates)
    scene = load_scene(resources.files("ngslce") / "data" / "demo.toml").with_stretch_law(kind="korpas-fit")
    scene = scene.replace(light=dataclasses.replace(scene.light, peak_intensity=KORPAS_INTENSITY))
    if level == "default":  # the shipped mesh defaults instead of the demo's coarse mesh
        scene = scene.replace(mesh=dataclasses.replace(scene.mesh, **DEFAULT_MESH))
    elif level != "quick":
        raise ValueError(f"level {level!r}: one of {', '.join(LEVELS)}")
    scene = scene.replace(analysis=dataclasses.replace(scene.analysis, end_time=end),
                          solver=dataclasses.replace(scene.solver, threads=threads))
    scene = scene.replace(**{table: dataclasses.replace(getattr(scene, table), **fields)
                             for table, fields in CONFIGS[config].items()})
    t_build = time.perf_counter()
    solver = TransientSolver(Model(scene))
    solver.initialize()
    build = time.perf_counter() - t_build
    times, tips, work = [], [], []
    newton = solver.stats.newton
    seen = {"krylov": 0, "factorizations": 0}

    def observer(s, record):
        times.append(s.time * 1e-3)
        tips.append(s.model.tip_displacement()[1])
        # per accepted step (its rejected attempts included): dt, GMRES iterations, factorisations
        work.append((record.dt, newton.krylov_iterations - seen["krylov"],
                     newton.factorizations - seen["factorizations"]))
        seen.update(krylov=newton.krylov_iterations, factorizations=newton.factorizations)

    t0 = time.perf_counter()
    solver = advance(solver, end * 1e3, observer)
    wall = time.perf_counter() - t0
    stats, newton = solver.stats, solver.stats.newton
    causes = dt_change_accounting(np.array(work))
    residual, solve = floor_of(solver)
    # the same two operations at their average cost over the run (GMRES iterations included)
    in_run = (newton.time_residual / max(newton.residual_evaluations, 1)
              + newton.time_solve / max(newton.back_substitutions, 1))
    steps = len(stats.steps)
    split = {"residuals": newton.time_residual, "assembly": newton.time_assembly,
             "factorisation": newton.time_factorization, "back-substitution": newton.time_solve,
             "shadow": stats.time_shadow}
    split["other"] = wall - sum(split.values())
    t, tip = np.array(times), np.array(tips)
    late = t >= 0.5 * end
    peaks = dominant_frequencies(t[late], tip[late], discard_fraction=0.0)
    return {"config": config, "level": level, "steps": steps, "rejected": stats.rejected,
            "factorizations": newton.factorizations,
            "krylov_iterations": newton.krylov_iterations, "newton_iterations": newton.iterations,
            "wall": wall, "build": build, "split": split, "floor": residual + solve, "residual": residual,
            "floor_in_run": in_run, "residual_evaluations": newton.residual_evaluations,
            "back_substitutions": newton.back_substitutions,
            "solve": solve, "dofs": solver.model.product.space.ndof, "tip": solver.model.tip_displacement(),
            "frequency": float(peaks.frequencies[0]) if peaks.frequencies.size else float("nan"),
            "amplitude": float(peaks.amplitudes[0]) if peaks.amplitudes.size else float("nan"),
            "memory_gb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6, "causes": causes}


def dt_change_accounting(work: np.ndarray) -> dict:
    """How much of the GMRES and factorisation work follows a change of step size.

    ``work`` rows: (dt, GMRES iterations, factorisations) per accepted step. A step whose dt differs
    from the previous one's solves on a factorisation of another dt (GMRES, if enabled); the next
    step, if it keeps that dt, refactorises (ngslce.transient). So GMRES iterations are split by
    "on a step with a new dt" and factorisations by "on the step after one".
    """
    dt, krylov, factorizations = work.T
    changed = np.r_[False, dt[1:] != dt[:-1]]
    after = np.r_[False, changed[:-1]] & ~changed
    return {"steps": int(dt.size), "dt_changes": int(changed.sum()),
            "krylov_on_new_dt": int(krylov[changed].sum()), "krylov_other": int(krylov[~changed].sum()),
            "factorizations_after_new_dt": int(factorizations[after].sum()),
            "factorizations_other": int(factorizations[~after].sum())}


def merged_records(path: Path, records: list[dict]) -> list[dict]:
    """The records already in ``path`` (if any) whose (level, configuration) is not measured again,
    followed by ``records``; each record carries its own commit, threads and load average."""
    keep = []
    if path.exists():
        new = {(r["level"], r["config"]) for r in records}
        old = json.loads(path.read_text()).get("records", [])
        # records written before there were levels carry no commit of their own: dropped
        keep = [r for r in old if "commit" in r and (r.get("level"), r["config"]) not in new]
    return keep + records


def report(r: dict) -> None:
    per_step = r["wall"] / r["steps"]
    print(f"\n[{r['config']}, {r['level']} mesh] {r['dofs']} dofs; set-up {r['build']:.1f} s (meshing, forms, "
          "compiling)")
    print(f"  steps {r['steps']}, rejected {r['rejected']} ({100 * r['rejected'] / r['steps']:.1f} %), "
          f"Newton iterations {r['newton_iterations']} ({r['newton_iterations'] / r['steps']:.2f}/step), "
          f"factorisations {r['factorizations']} ({r['factorizations'] / r['steps']:.2f}/step), "
          f"GMRES iterations {r['krylov_iterations']}")
    print(f"  wall {r['wall']:.1f} s, {1e3 * per_step:.1f} ms/step; " +
          ", ".join(f"{k} {v:.1f} s ({100 * v / r['wall']:.0f} %)" for k, v in r["split"].items()))
    print(f"  floor {1e3 * r['floor']:.1f} ms (residual {1e3 * r['residual']:.1f} + back-substitution "
          f"{1e3 * r['solve']:.1f}); step / floor {per_step / r['floor']:.1f}x; peak RSS {r['memory_gb']:.2f} GB")
    print(f"  tip at the end ({r['tip'][0]:.4f}, {r['tip'][1]:.4f}) mm; second half: {r['frequency']:.3f} Hz, "
          f"{1e3 * r['amplitude']:.3f} um")
    c = r["causes"]
    print(f"  dt changed in {c['dt_changes']} of {c['steps']} steps; GMRES iterations on those steps "
          f"{c['krylov_on_new_dt']}, on others {c['krylov_other']}; factorisations on the step after a "
          f"change {c['factorizations_after_new_dt']}, others {c['factorizations_other']}")
    n = r["steps"]
    refresh = (r["split"]["assembly"] + r["split"]["factorisation"]) / n / r["floor_in_run"]
    print(f"  per step: {r['residual_evaluations'] / n:.2f} residual evaluations, "
          f"{r['back_substitutions'] / n:.2f} back-substitutions (counted), refreshes {refresh:.1f} floors; "
          f"in-run floor {1e3 * r['floor_in_run']:.1f} ms (the two at their average cost over the run), "
          f"step / in-run floor {per_step / r['floor_in_run']:.1f}x")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--end", type=float, default=2.0, help="simulated time (s)")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--configs", default="shipped,before", help=f"comma-separated, of {', '.join(CONFIGS)}")
    parser.add_argument("--level", default="quick", choices=LEVELS, help="mesh: the demo's or the defaults")
    parser.add_argument("--json", action="store_true", help=f"write the records to {JSON_PATH} (replacing "
                        "those of the same level and configuration)")
    args = parser.parse_args()
    load_before = os.getloadavg()
    ng.SetNumThreads(args.threads)
    print(hold_library_threads(args.threads))  # as ngslce.run does
    results = []
    with ng.TaskManager():
        for config in args.configs.split(","):
            results.append(run(config, args.end, args.threads, args.level))
            report(results[-1])
    first = results[0]
    for other in results[1:]:
        print(f"\n{first['config']} vs {other['config']}: wall ratio {other['wall'] / first['wall']:.2f}x, "
              f"frequency {100 * (first['frequency'] / other['frequency'] - 1):+.2f} %, amplitude "
              f"{100 * (first['amplitude'] / other['amplitude'] - 1):+.1f} %")
    per_step = first["wall"] / first["steps"]
    if args.json:
        from ngslce.io import git_commit

        measured = {"commit": git_commit(), "end_time_s": args.end, "threads": args.threads,
                    "load_average_start_end": [load_before[0], os.getloadavg()[0]]}
        records = [{**{k: (list(map(float, v)) if k == "tip" else v) for k, v in r.items()}, **measured}
                   for r in results]
        JSON_PATH.write_text(json.dumps({"source": "studies/benchmarks/oscillation_cost.py",
                                         "records": merged_records(JSON_PATH, records)}, indent=1) + "\n")
        print(f"wrote {JSON_PATH}")
    print(f"oscillating step / floor: {per_step / first['floor_in_run']:.1f}x, rejected "
          f"{100 * first['rejected'] / first['steps']:.0f} %, wall {first['wall']:.0f} s")


if __name__ == "__main__":
    main()
