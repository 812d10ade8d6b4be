"""Self-shadowing of the beam's surface under parallel light (paper §2.2), in numpy only.

:mod:`ngslce.optics.rays2d` gives the exact lit set of a 2D polygonal boundary (the simulator's
deformed beam outline); :mod:`ngslce.optics.rays3d` ray-casts triangulated 3D surfaces.
"""

from .rays2d import (SegmentVisibility, arc_beam_outline, lit_at, lit_polyline, lit_segments,
                     polyline_segments)
from .rays3d import (ScreenGrid, TriangleVisibility, lit_points, lit_triangles, sphere_mesh,
                     subdivision_barycentrics, torus_mesh, triangle_normals)

__all__ = [
    "ScreenGrid", "SegmentVisibility", "TriangleVisibility", "arc_beam_outline", "lit_at", "lit_points",
    "lit_polyline", "lit_segments", "lit_triangles", "polyline_segments", "sphere_mesh",
    "subdivision_barycentrics", "torus_mesh", "triangle_normals",
]
