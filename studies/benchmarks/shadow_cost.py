"""Cost of the self-shadowing evaluation (numpy part): 2D beam outline and 3D torus.

Times :func:`ngslce.optics.lit_polyline` on the outline of a beam (L = 6 mm, H = 0.06 mm) curled into
a 200 deg arc, so that its tip shadows its clamp region, at a default resolution (400 segments) and at
10x, and :func:`ngslce.optics.lit_triangles` on a torus (R = 1, r = 0.35) lit 12 deg off its equatorial
plane at two resolutions (4x the triangles). Prints the times and the scaling ratios: a ratio near the
size ratio means linear cost (the sort terms are hidden by the constant factors at these sizes).

The lead engineer will compare these with an FE residual assembly; import :func:`shadow_times`.

Run::

    python studies/benchmarks/shadow_cost.py [--repeat N]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from ngslce.optics import arc_beam_outline, lit_polyline, lit_triangles, torus_mesh


def _best_time(fn, repeat: int) -> float:
    """Smallest wall time of ``repeat`` calls (s): the least disturbed by other jobs on shared cores."""
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


# ---------------------------------------------------------------------------------------------------
# shadow_times(): the importable entry point for the comparison with the FE assembly.
# ---------------------------------------------------------------------------------------------------
def shadow_times(n_segments: int = 400, factor: int = 10, torus_sizes=((96, 48), (192, 96)),
                 repeat: int = 5) -> dict:
    """Wall times (s) of the shadow evaluation at two resolutions in 2D and in 3D.

    Parameters
    ----------
    n_segments : int
        Default number of outline segments of the 2D beam (the second run uses ``factor`` times more).
    factor : int
        Refinement factor of the second 2D run.
    torus_sizes : sequence of two (n_major, n_minor)
        Torus resolutions (2 n_major n_minor triangles each).
    repeat : int
        Calls per timing; the best is kept.

    Returns
    -------
    dict
        ``"2d"``: {number of segments: seconds}, ``"2d_ratio"``: time ratio of the two 2D runs,
        ``"3d"``: {number of triangles: seconds}, ``"3d_ratio"``, and the size ratios
        ``"2d_size_ratio"``, ``"3d_size_ratio"``.
    """
    out: dict = {"2d": {}, "3d": {}}
    for n in (n_segments, factor * n_segments):
        # 2 n_along + 2 n_across segments; n_across = 2 across the clamp and the tip.
        vertices, _ = arc_beam_outline(6.0, 0.06, np.deg2rad(200), n_along=(n - 4) // 2)
        out["2d"][len(vertices)] = _best_time(lambda v=vertices: lit_polyline(v, (1.0, 0.0)), repeat)
    light = np.array([np.cos(np.deg2rad(12)), 0.0, -np.sin(np.deg2rad(12))])
    for n_major, n_minor in torus_sizes:
        vertices, triangles = torus_mesh(1.0, 0.35, n_major, n_minor)
        run = lambda v=vertices, t=triangles: lit_triangles(v, t, light)  # noqa: E731
        out["3d"][len(triangles)] = _best_time(run, repeat)
    for key in ("2d", "3d"):
        (n0, t0), (n1, t1) = sorted(out[key].items())
        out[f"{key}_ratio"] = t1 / t0
        out[f"{key}_size_ratio"] = n1 / n0
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description="time the self-shadowing evaluation")
    parser.add_argument("--repeat", type=int, default=5, help="calls per timing (best kept)")
    args = parser.parse_args()
    times = shadow_times(repeat=args.repeat)
    for n, t in times["2d"].items():
        print(f"2D beam outline, {n:6d} segments : {1e3 * t:8.2f} ms")
    print(f"  ratio {times['2d_ratio']:.1f} for {times['2d_size_ratio']:.0f}x the segments")
    for n, t in times["3d"].items():
        print(f"3D torus,       {n:6d} triangles: {1e3 * t:8.2f} ms")
    print(f"  ratio {times['3d_ratio']:.1f} for {times['3d_size_ratio']:.0f}x the triangles")


if __name__ == "__main__":
    main()
