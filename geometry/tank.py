"""The water tank around the beam: Netgen triangles in the fluid, the structured beam inside.

The fluid is meshed by Netgen (netgen.occ) as the tank rectangle minus the beam's outline. The outline
edges carry an exact partition at the beam's grid nodes, so the fluid's interface nodes coincide with the
beam's; the fluid triangles and the beam quadrilaterals are then merged into one conforming mesh. Mesh
grading: ``h_beam`` next to the beam, growing with Netgen's ``grading`` to ``h_max`` at the walls.

Region contract: volumes ``fluid`` and ``beam``; boundaries ``wall`` (bottom, left, right: no-slip),
``top`` (pressure outlet), and the beam's ``clamp``, ``back``, ``tip``, ``front`` (interfaces). The tank
is oriented counter-clockwise, so NGSolve's normal on ``wall`` and ``top`` points out of the tank.
"""

from __future__ import annotations

import numpy as np
import netgen.occ as occ
from netgen.meshing import FaceDescriptor
from netgen.meshing import Mesh as NetgenMesh
from scipy.spatial import cKDTree

from .beam import BEAM_BOUNDARIES, BeamGrid, add_beam_to_netgen, add_segments


class MeshingError(RuntimeError):
    """Netgen could not produce the requested mesh."""


def _edge_ends(edge):
    a, b = edge.parameter_interval
    p, q = edge.Value(a), edge.Value(b)
    return np.array([p.x, p.y]), np.array([q.x, q.y])


def _classify_outline_edge(start, end, grid: BeamGrid, tol: float) -> str | None:
    """Name of the beam side an edge of the fluid face lies on, or None if it is a tank wall."""
    x0, y0 = grid.origin
    xf, xb = x0 + grid.x1[0], x0 + grid.x1[-1]
    yc, yt = y0, y0 + grid.length
    on = lambda v, c: abs(v - c) < tol  # noqa: E731
    inside_x = lambda v: xf - tol <= v <= xb + tol  # noqa: E731
    inside_y = lambda v: yc - tol <= v <= yt + tol  # noqa: E731
    if on(start[1], yc) and on(end[1], yc) and inside_x(start[0]) and inside_x(end[0]):
        return "clamp"
    if on(start[1], yt) and on(end[1], yt) and inside_x(start[0]) and inside_x(end[0]):
        return "tip"
    if on(start[0], xf) and on(end[0], xf) and inside_y(start[1]) and inside_y(end[1]):
        return "front"
    if on(start[0], xb) and on(end[0], xb) and inside_y(start[1]) and inside_y(end[1]):
        return "back"
    return None


def fluid_netgen_mesh(width: float, height: float, grid: BeamGrid, h_beam: float, h_max: float,
                      grading: float) -> NetgenMesh:
    """Netgen triangles of the tank minus the beam, with the beam outline split at the grid nodes."""
    tol = 1e-6 * grid.thickness
    tank = occ.Rectangle(width, height).Face()
    x0, y0 = grid.origin
    beam = occ.MoveTo(x0 + grid.x1[0], y0).Rectangle(grid.thickness, grid.length).Face()
    fluid = tank - beam
    fluid.faces.name = "fluid"
    fluid.faces.maxh = h_max
    sides = {"clamp": grid.x1 + x0, "tip": grid.x1 + x0, "front": grid.x2 + y0, "back": grid.x2 + y0}
    found = set()
    for edge in fluid.edges:
        start, end = _edge_ends(edge)
        name = _classify_outline_edge(start, end, grid, tol)
        if name is None:
            edge.name = "top" if abs(start[1] - height) < tol and abs(end[1] - height) < tol else "wall"
            continue
        found.add(name)
        axis = 0 if name in ("clamp", "tip") else 1
        nodes = sides[name][1:-1]
        edge.partition = np.sort((nodes - start[axis]) / (end[axis] - start[axis]))
        edge.name = name
        edge.maxh = h_beam
    if found != set(BEAM_BOUNDARIES):
        raise MeshingError(f"could not find the beam sides {sorted(set(BEAM_BOUNDARIES) - found)} "
                           "in the fluid outline")
    try:
        return occ.OCCGeometry(fluid, dim=2).GenerateMesh(maxh=h_max, grading=grading)
    except Exception as err:  # netgen raises plain exceptions
        raise MeshingError(f"Netgen failed to mesh the fluid: {err}") from err


def merge_beam_and_fluid(grid: BeamGrid, fluid: NetgenMesh, beam_points=None) -> NetgenMesh:
    """One conforming 2D mesh: beam quads (domain 1) and fluid triangles (domain 2).

    ``beam_points``: positions of the grid's nodes (default: the grid's own, i.e. the undeformed beam;
    a remesh passes their current positions).
    """
    beam_pts = grid.points() if beam_points is None else np.asarray(beam_points, float)
    fluid_pts = np.array([[p[0], p[1]] for p in fluid.Points()])
    tree = cKDTree(beam_pts)
    dist, nearest = tree.query(fluid_pts)
    shared = dist < 1e-6 * grid.thickness
    outline = set(grid.outline().tolist())
    if set(nearest[shared].tolist()) != outline:
        raise MeshingError("the fluid's interface nodes do not match the beam's boundary nodes")
    # beam nodes first (so beam dofs keep their numbering), then the fluid's own nodes
    new_index = np.empty(len(fluid_pts), dtype=np.int64)
    new_index[shared] = nearest[shared]
    own = ~shared
    new_index[own] = len(beam_pts) + np.arange(own.sum())
    merged = NetgenMesh(dim=2)
    pts = np.vstack([beam_pts, fluid_pts[own]])
    merged.AddPoints(np.column_stack([pts, np.zeros(len(pts))]))
    add_beam_to_netgen(merged, grid, domain=1, point_offset=0)
    merged.Add(FaceDescriptor(surfnr=2, domin=2, bc=2))
    merged.SetMaterial(2, "fluid")
    trigs = np.array([[v.nr - 1 for v in el.vertices] for el in fluid.Elements2D()], dtype=np.int64)
    merged.AddElements(dim=2, index=2, data=new_index[trigs].astype(np.int32), base=0)
    # boundaries: the beam's from the grid (its orientation), the tank's from Netgen
    tank_segments: dict[str, list] = {"wall": [], "top": []}
    for seg in fluid.Elements1D():
        name = fluid.GetBCName(seg.index - 1)
        if name in tank_segments:
            tank_segments[name].append([new_index[v.nr - 1] for v in seg.vertices])
    if not tank_segments["top"]:
        raise MeshingError("the tank has no 'top' boundary")
    segments = dict(grid.boundary_segments())
    segments.update({k: np.array(v) for k, v in tank_segments.items()})
    add_segments(merged, segments, first_index=1)
    return merged


def tank_netgen_mesh(width: float, height: float, grid: BeamGrid, h_beam: float, h_max: float,
                     grading: float) -> NetgenMesh:
    """The whole scene's mesh (internal units): fluid triangles around the structured beam."""
    fluid = fluid_netgen_mesh(width, height, grid, h_beam, h_max, grading)
    return merge_beam_and_fluid(grid, fluid)


def _polygon_area(points: np.ndarray) -> float:
    x, y = points[:, 0], points[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def fluid_netgen_mesh_around(width: float, height: float, outline: np.ndarray, h_beam: float, h_max: float,
                             grading: float) -> NetgenMesh:
    """Netgen triangles of the tank minus a polygonal beam outline, with no nodes added on the outline.

    Used by a remesh: ``outline`` holds the current positions (mm) of the beam's boundary nodes,
    counter-clockwise (:meth:`BeamGrid.outline` order). Each polygon side stays one mesh edge, so the
    fluid's interface nodes are exactly the beam's; ``h_beam`` sets the element size next to it.
    """
    outline = np.asarray(outline, float)
    if _polygon_area(outline) <= 0:
        raise MeshingError("the beam's current outline is not a counter-clockwise polygon (it crosses itself?)")
    if outline[:, 0].min() <= 0 or outline[:, 0].max() >= width or outline[:, 1].min() <= 0 \
            or outline[:, 1].max() >= height:
        raise MeshingError("the beam's current outline leaves the tank")
    wp = occ.WorkPlane()
    wp.MoveTo(*outline[0])
    for point in outline[1:]:
        wp.LineTo(*point)
    wp.Close()
    fluid = occ.Rectangle(width, height).Face() - wp.Face()
    fluid.faces.name = "fluid"
    fluid.faces.maxh = h_max
    tree = cKDTree(outline)
    tol = 1e-9 * max(width, height)
    for edge in fluid.edges:
        start, end = _edge_ends(edge)
        if tree.query(start)[0] < tol and tree.query(end)[0] < tol:
            edge.partition = np.array([])  # no nodes inside: the beam's nodes are the polygon's corners
            edge.maxh = h_beam
            edge.name = "interface"
        else:
            edge.name = "top" if abs(start[1] - height) < tol and abs(end[1] - height) < tol else "wall"
    try:
        mesh = occ.OCCGeometry(fluid, dim=2).GenerateMesh(maxh=h_max, grading=grading)
    except Exception as err:  # netgen raises plain exceptions
        raise MeshingError(f"Netgen failed to mesh the fluid around the current beam: {err}") from err
    # Netgen reports a failed face on stdout and returns a partial mesh: check the meshed area
    pts = np.array([[p[0], p[1]] for p in mesh.Points()])
    trigs = np.array([[v.nr - 1 for v in el.vertices] for el in mesh.Elements2D()])
    a, b, c = pts[trigs[:, 0]], pts[trigs[:, 1]], pts[trigs[:, 2]]
    area = 0.5 * np.abs((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])).sum()
    expected = width * height - _polygon_area(outline)
    if abs(area - expected) > 1e-8 * width * height:
        raise MeshingError(f"Netgen meshed {area:.6g} of the fluid's {expected:.6g} mm^2 around the current beam")
    return mesh
