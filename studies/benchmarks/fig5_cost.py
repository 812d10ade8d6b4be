"""What accuracy costs: the self-oscillating Fig. 5 scene at increasing resolution (doc/design.md §5).

The design target: the Fig. 5 scene (L = 6 mm, 2 s of physical time) at reference accuracy — its
oscillation frequency within 1 % of a finer run — in under 10 minutes on 2 cores, peak memory under 4 GB.
With our default lambda_par(T) law the paper's 18,000 mW/cm^2 leaves the beam static
(doc/results_paper.md), so the frequency is measured on the paper's scene at 42,000 mW/cm^2, where it
self-oscillates in the first mode (the lowest intensity found to sustain it). Each level runs the same
scene on a finer mesh and/or a tighter time tolerance and prints: dofs, steps, wall time, time per
step, Newton iterations and factorisations per step, peak memory (this process's maximum RSS, so the
levels run in order of size), the frequency, amplitude and mode from `ngslce analyze`, and the change
of the frequency against the next finer level.

Levels (mesh: beam elements along, fluid h_max, fluid order; time tolerance):

* ``quick``   12 along, h_max 4 mm, fluid P2, tol 1e-3 (the demo's mesh)
* ``default`` the shipped defaults: 24 along, h_max 8 mm, h_beam 0.25 mm, fluid P2, tol 1e-3
* ``fine``    36 along, h_beam 0.15 mm, fluid P3, tol 3e-4

Run::

    python studies/benchmarks/fig5_cost.py [--end 2.0] [--levels quick,default,fine] [--threads 2]
        [--out DIR]

Results files go to DIR (default: a temporary directory); a level whose file exists is not run again.
"""

from __future__ import annotations

import argparse
import dataclasses
import resource
import tempfile
import time
from pathlib import Path

SCENE = Path(__file__).resolve().parents[1] / "scenes" / "fig5.toml"
INTENSITY = 4.2e5  # W/m^2 (42,000 mW/cm^2): sustained first-mode self-oscillation (doc/results_paper.md)
LEVELS = {
    "quick": {"mesh": {"beam_elements_along": 12, "fluid_h_max": 4e-3}, "tolerance": 1e-3},
    "default": {"mesh": {}, "tolerance": 1e-3},
    "fine": {"mesh": {"beam_elements_along": 36, "fluid_h_beam": 0.15e-3, "fluid_order": 3}, "tolerance": 3e-4},
}


def level_scene(name: str, end_time: float, threads: int):
    """The Fig. 5 scene at 42,000 mW/cm^2 at resolution level ``name``."""
    from ngslce.scene import load_scene

    base = load_scene(SCENE).with_stretch_law(kind="korpas-fit")  # the law this benchmark was measured with
    level = LEVELS[name]
    return base.replace(
        mesh=dataclasses.replace(base.mesh, **level["mesh"]),
        light=dataclasses.replace(base.light, peak_intensity=INTENSITY),
        time=dataclasses.replace(base.time, tolerance=level["tolerance"]),
        analysis=dataclasses.replace(base.analysis, end_time=end_time),
        solver=dataclasses.replace(base.solver, threads=threads),
        output=dataclasses.replace(base.output, png=False))


def run_level(name: str, end_time: float, threads: int, out_dir: Path) -> dict:
    """Run (unless its results file exists) and summarise one level."""
    from ngslce.io import read_results
    from ngslce.run import run_scene
    from ngslce.summary import summarize

    path = out_dir / f"fig5_cost_{name}_{end_time:g}s.h5"
    if not path.exists():
        t0 = time.perf_counter()
        run_scene(level_scene(name, end_time, threads), path, progress=False)
        wall = time.perf_counter() - t0
    else:
        wall = float("nan")
    res = read_results(path)
    attrs = res["timeseries"]["attrs"]
    steps = int(attrs["steps"])
    summary = summarize(path)
    return {"level": name, "dofs": int(res["model"]["attrs"]["dofs"]), "steps": steps,
            "wall": float(res["model"]["attrs"].get("wall_time_s", wall)),
            "its": float(attrs["newton_iterations"]) / steps, "fac": float(attrs["factorizations"]) / steps,
            "rss_gb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6,
            "kind": summary.kind, "frequency": summary.frequency, "amplitude": summary.amplitude * 1e3,
            "mode": summary.mode}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--end", type=float, default=2.0, help="physical time (s)")
    parser.add_argument("--levels", default="quick,default,fine")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args(argv)
    out = args.out or Path(tempfile.mkdtemp(prefix="fig5_cost_"))
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for name in args.levels.split(","):
        rows.append(run_level(name.strip(), args.end, args.threads, out))
        r = rows[-1]
        print(f"{r['level']:>8}: {r['dofs']:6d} dofs, {r['steps']:5d} steps, {r['wall']:7.1f} s "
              f"({r['wall'] / r['steps']:.3f} s/step, {r['its']:.2f} its, {r['fac']:.2f} fact. per step), "
              f"peak RSS {r['rss_gb']:.2f} GB; {r['kind']}, {r['frequency']:.3f} Hz, {r['amplitude']:.2f} mm, "
              f"mode {r['mode']}", flush=True)
    print(f"\nresults in {out}")
    for coarse, fine in zip(rows, rows[1:]):
        change = (coarse["frequency"] - fine["frequency"]) / fine["frequency"]
        print(f"frequency {coarse['level']} vs {fine['level']}: {change:+.2%} "
              f"(target: within 1 %); cost ratio {fine['wall'] / coarse['wall']:.1f}x")


if __name__ == "__main__":
    main()
