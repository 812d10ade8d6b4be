"""Paper Fig. 3: self-shadowing of a torus lit by horizontal parallel light, undeformed and deformed.

What it shows: a torus (major radius 1, tube radius 0.35, axis tilted 30 deg from the vertical towards
the source) lit by horizontal light from far away travelling in +x, left undeformed, right stretched by
40 % along the light direction and bent about the horizontal axis across the light. Each triangle is
coloured by its incident intensity J0 / Jbar = cos(theta) * lit fraction (warm colours): shadowed parts
that face the light are blue, parts facing away are grey. The light is drawn as arrows. The lit set
comes from :func:`ngslce.optics.lit_triangles` (screen-grid ray casting, paper §2.2); rendering uses
no scene lighting, so the brightness is exactly the computed J0.

What it costs: quick mode (128 x 64 torus, 16k triangles, one sample per triangle) 0.2 s of shadowing,
about 3 s in all with VTK's start-up and off-screen rendering; full mode (384 x 192, 147k triangles,
9 samples per triangle, 2000 x 960 pixels) about 5 s of shadowing, 8 s in all.

How to run::

    MESA_SHADER_CACHE_DISABLE=true python studies/fig3_torus_shadow.py [--full] [--output-dir DIR]

writes ``fig3_torus_shadow.png`` to the output directory (default: the current one).
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

import numpy as np

from ngslce.optics import lit_triangles, torus_mesh

LIGHT = np.array([1.0, 0.0, 0.0])  # horizontal, from the far left
CAMERA = [(0.6, -7.0, 4.2), (0.0, 0.0, 0.1), (0.0, 0.0, 1.0)]  # from the side, above: shows the hole
MAJOR, MINOR, TILT_DEG = 1.0, 0.35, 15.0


def tilted(vertices: np.ndarray, degrees: float) -> np.ndarray:
    """Rotate about the y axis so that the torus axis (z) tips towards the source (-x)."""
    a = np.deg2rad(degrees)
    rot = np.array([[np.cos(a), 0, -np.sin(a)], [0, 1, 0], [np.sin(a), 0, np.cos(a)]])
    return vertices @ rot.T


def deformed(vertices: np.ndarray, stretch: float = 1.4, curvature: float = 0.35) -> np.ndarray:
    """Stretch along the light (x) and bend about the y axis: ``x -> stretch x``, ``z -> z + c x^2 / 2``."""
    out = vertices.copy()
    out[:, 0] *= stretch
    out[:, 2] += 0.5 * curvature * out[:, 0] ** 2
    return out


def cell_colours(vis) -> np.ndarray:
    """RGB (0-255) per triangle: warm ramp by J0/Jbar where lit, blue where shadowed, grey facing away."""
    j0 = vis.intensity(1.0)
    warm = np.array([255, 170, 40]) * (0.25 + 0.75 * j0[:, None])
    shade = np.array([40, 70, 160]) * (0.6 + 0.4 * vis.cosine[:, None])
    grey = np.full((len(j0), 3), 90.0)
    facing = vis.cosine > 0
    lit = vis.lit_fraction[:, None]
    rgb = np.where(facing[:, None], lit * warm + (1 - lit) * shade, grey)
    return np.clip(rgb, 0, 255).astype(np.uint8)


def run(quick: bool = True, output_dir=".") -> Path:
    """Compute the two lit sets, render them side by side off-screen and return the PNG's path.

    Parameters
    ----------
    quick : bool
        Coarse torus and one sample per triangle (seconds) instead of the publication resolution.
    output_dir : str or path
        Where ``fig3_torus_shadow.png`` is written (created if missing).
    """
    os.environ.setdefault("MESA_SHADER_CACHE_DISABLE", "true")
    import pyvista as pv  # imported here so that the shadow computation is usable without VTK

    pv.OFF_SCREEN = True
    n_major, n_minor, samples = (128, 64, 1) if quick else (384, 192, 3)
    vertices, triangles = torus_mesh(MAJOR, MINOR, n_major, n_minor)
    base = tilted(vertices, TILT_DEG)
    shapes = {"undeformed": base, "stretched and bent": deformed(base)}

    size = (1000, 480) if quick else (2000, 960)
    plotter = pv.Plotter(off_screen=True, shape=(1, 2), window_size=size, border=False)
    faces = np.column_stack([np.full(len(triangles), 3), triangles]).ravel()
    for col, (title, verts) in enumerate(shapes.items()):
        vis = lit_triangles(verts, triangles, LIGHT, samples=samples)
        mesh = pv.PolyData(verts, faces)
        mesh.cell_data["rgb"] = cell_colours(vis)
        plotter.subplot(0, col)
        plotter.add_mesh(mesh, scalars="rgb", rgb=True, lighting=False, show_scalar_bar=False)
        lo = verts.min(axis=0)
        starts = np.array([[lo[0] - 0.75, 0.0, z] for z in np.linspace(-0.5, 0.5, 3)])
        arrows = pv.PolyData(starts)
        arrows["vectors"] = np.tile(LIGHT * 0.8, (len(starts), 1))
        glyphs = arrows.glyph(orient="vectors", scale=False, factor=0.6)
        plotter.add_mesh(glyphs, color="gold", lighting=False)
        lit_share = vis.lit_area() / vis.areas.sum()
        plotter.add_text(f"{title}: lit {100 * lit_share:.0f} % of the area", font_size=10 if quick else 18)
        plotter.camera_position = CAMERA
    out = Path(output_dir)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "fig3_torus_shadow.png"
    plotter.screenshot(str(path))
    plotter.close()
    return path


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--full", action="store_true", help="publication resolution (slower)")
    parser.add_argument("--output-dir", default=".", help="directory for the PNG")
    args = parser.parse_args()
    print(run(quick=not args.full, output_dir=args.output_dir))
