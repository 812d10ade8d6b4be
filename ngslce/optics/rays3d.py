"""Self-shadowing of a triangulated 3D surface lit by parallel light (paper §2.2, in 3D).

A far source sends parallel light in the unit direction ``d``. A surface point is lit if its triangle's
outward normal faces the light (``n . d < 0``) and the ray from the point back towards the source
(along ``-d``) meets no other triangle; the incidence cosine is ``max(-n . d, 0)``.

Method (ray casting on the screen plane). Because all rays are parallel, casting a ray along ``-d`` is
the same as projecting everything onto the screen plane orthogonal to ``d`` (orthonormal basis
``e1, e2``) and asking which projected triangles contain the query point's projection and lie in front
of it (smaller depth ``x . d``). The projected triangles are binned into a uniform screen grid (each
into the cells its projected bounding box covers; cells 1.5x the rms projected triangle size), so a
query only tests the triangles of its own cell: a 2D barycentric point-in-triangle test plus the
triangle plane's depth at that point -- the projected form of the Möller–Trumbore test. Self-hits are
avoided by skipping the query's own triangle and requiring the occluder to be in front by more than
``rtol * size`` (``size`` = bounding-box diagonal); barycentric tests are inclusive by a margin of
1e-9, so rays through shared edges and vertices cannot slip between triangles. Triangles seen edge-on
(zero projected area) do not occlude; their neighbours do. Back-facing triangles occlude (open
surfaces work) but their points are never lit and are not cast.

Per triangle, the lit fraction is the mean over ``samples**2`` equal-area sample points (the centroids
of the regular ``samples``-fold subdivision of the triangle; ``samples = 1`` is the centroid).

Complexity: building the grid is O(nt + C log C), C the number of (triangle, cell) incidences (about
five per triangle). Within a cell the occluders are sorted by their nearest depth, so a query tests
only those starting in front of it; answering Q queries is O(Q m), m the mean number of such
candidates (proportional to the depth complexity k, near 0 for lit points). Everything is vectorised
numpy in chunks of bounded memory, so ``lit_triangles`` costs O(nt log nt + nt samples**2 k). On a
closed mesh only facing triangles occlude (exact there, see :class:`ScreenGrid`), halving the work.
Measured (2 shared, loaded cores; ``studies/benchmarks/shadow_cost.py``; torus lit 12 deg off its
plane): 9k triangles 15-30 ms, 37k 80-130 ms, 147k 0.6 s; with 9 samples per triangle 0.8 s for 37k.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .rays2d import _coordinates, _unit_direction

_CHUNK_PAIRS = 500_000  # (query, candidate) pairs per vectorised batch: ~60 MB of temporaries
_CELL_FACTOR = 1.5  # screen cell size over the rms projected triangle size (tuned, see ScreenGrid._bin)


@dataclass(frozen=True)
class TriangleVisibility:
    """Visibility of the triangles of a surface under parallel light.

    Attributes
    ----------
    direction : ndarray, shape (3,)
        Unit direction the light travels in.
    normals : ndarray, shape (nt, 3)
        Unit outward normals (zero for zero-area triangles).
    areas : ndarray, shape (nt,)
        Triangle areas (coordinate units squared).
    cosine : ndarray, shape (nt,)
        Incidence cosine ``max(-n . d, 0)`` (0 for back-facing triangles).
    lit_fraction : ndarray, shape (nt,)
        Fraction of the triangle's sample points that are lit, in [0, 1].
    """

    direction: np.ndarray
    normals: np.ndarray
    areas: np.ndarray
    cosine: np.ndarray
    lit_fraction: np.ndarray

    def lit_area(self) -> float:
        """Total lit area (coordinate units squared)."""
        return float(self.areas @ self.lit_fraction)

    def intensity(self, jbar: float = 1.0) -> np.ndarray:
        """Triangle-averaged incident intensity ``Jbar * cos(theta) * lit_fraction``, shape (nt,)."""
        return jbar * self.cosine * self.lit_fraction


def _check_mesh(vertices, triangles) -> tuple[np.ndarray, np.ndarray]:
    v = _coordinates(vertices, "vertices", 3, rows="nv")
    t = np.asarray(triangles)
    if t.ndim != 2 or t.shape[1] != 3:
        raise ValueError(f"triangles: expected shape (nt, 3), got {t.shape}")
    if len(t) == 0 or len(v) == 0:
        raise ValueError("triangles: the surface is empty (no triangles)")
    if not np.issubdtype(t.dtype, np.integer):
        raise ValueError(f"triangles: expected integer vertex indices, got {t.dtype}")
    if t.min() < 0 or t.max() >= len(v):
        raise ValueError(f"triangles: vertex index out of range [0, {len(v)})")
    return v, t.astype(np.intp)


class ScreenGrid:
    """The occluders of a surface for one light direction, binned on a uniform screen grid.

    Parameters
    ----------
    vertices : array_like, shape (nv, 3)
        Vertex coordinates.
    triangles : array_like of int, shape (nt, 3)
        Vertex indices of each triangle.
    direction : array_like, shape (3,)
        Direction the light travels in.
    rtol : float
        Relative tolerance (times the bounding-box diagonal) for the self-hit offset.
    occluders : {"auto", "all", "facing"}
        Which triangles can cast shadows. On a closed surface the first surface met by a ray coming
        from the source is always a facing triangle, so "facing" is exact there and halves the work;
        "auto" uses it when every edge is shared (by vertex index) by exactly two consistently
        oriented triangles, else "all" (open surfaces, or meshes whose seams are not index-shared).
    """

    def __init__(self, vertices, triangles, direction, rtol: float = 1e-7, occluders: str = "auto"):
        v, tri = _check_mesh(vertices, triangles)
        d = _unit_direction(direction, 3)
        if occluders not in ("auto", "all", "facing"):
            raise ValueError(f"occluders: expected 'auto', 'all' or 'facing', got {occluders!r}")
        helper = np.eye(3)[np.argmin(np.abs(d))]
        e1 = np.cross(d, helper)
        e1 /= np.linalg.norm(e1)
        self.basis = np.stack([e1, np.cross(d, e1)])  # rows e1, e2
        self.direction = d
        self.size = float(np.linalg.norm(np.ptp(v, axis=0)))
        self.eps = rtol * max(self.size, np.finfo(float).tiny)
        p, z = v @ self.basis.T, v @ d
        a, b, c = p[tri[:, 0]], p[tri[:, 1]], p[tri[:, 2]]
        ab, ac = b - a, c - a
        # (e1, e2, d) is right-handed, so det = (winding normal) . d: negative exactly for facing triangles.
        det = ab[:, 0] * ac[:, 1] - ab[:, 1] * ac[:, 0]
        # Edge-on triangles (projected area ~ 0) cannot hide a set of positive area: drop them.
        keep = np.abs(det) > 1e-14 * self.size ** 2
        if occluders == "facing" or (occluders == "auto" and is_closed(tri)):
            keep &= det < 0
        ids = np.flatnonzero(keep)
        zt = z[tri[ids]]
        # One row per occluder: a (2), ab (2), ac (2), det, z_a, z_b - z_a, z_c - z_a, min depth, id.
        self._rows = np.column_stack([a[ids], ab[ids], ac[ids], det[ids], zt[:, 0], zt[:, 1] - zt[:, 0],
                                      zt[:, 2] - zt[:, 0], zt.min(axis=1), ids.astype(float)])
        self._bin(np.stack([a, b, c], axis=1)[ids], np.abs(det[ids]))

    def _bin(self, corners: np.ndarray, det: np.ndarray) -> None:
        if len(corners) == 0:
            self.origin, self.h, self.shape = np.zeros(2), 1.0, (1, 1)
            self.cell_start, self._cells = np.zeros(2, dtype=np.intp), self._rows
            self._keys = np.zeros(0)
            return
        lo, hi = corners.min(axis=1), corners.max(axis=1)
        self.origin = lo.min(axis=0)
        extent = np.maximum(hi.max(axis=0) - self.origin, 1e-300)
        # Cells about the size of a typical projected triangle (measured best: fewer, larger cells
        # test more candidates per query; smaller ones copy each triangle into many cells), and
        # never more than about 4 cells per triangle.
        h = max(_CELL_FACTOR * float(np.sqrt(0.5 * det.mean())),
                float(np.sqrt(np.prod(extent) / (4 * len(corners)))))
        self.h = h
        self.shape = tuple(int(m) for m in np.floor(extent / h).astype(int) + 1)
        i0 = np.floor((lo - self.origin) / h).astype(np.intp)
        i1 = np.minimum(np.floor((hi - self.origin) / h).astype(np.intp), np.array(self.shape) - 1)
        w = i1 - i0 + 1
        counts = w[:, 0] * w[:, 1]
        owner = np.repeat(np.arange(len(corners)), counts)
        local = np.arange(len(owner)) - np.repeat(np.cumsum(counts) - counts, counts)
        cell = (i0[owner, 1] + local // w[owner, 0]) * self.shape[0] + i0[owner, 0] + local % w[owner, 0]
        # Within a cell, occluders sorted by their nearest depth: a query only needs the prefix that
        # starts in front of it, found by one searchsorted on keys cell + scaled depth in [0, 1).
        zmin = self._rows[owner, 10]
        self._z0, self._zscale = float(zmin.min()), 0.5 / max(float(np.ptp(zmin)), 1e-300)
        keys = cell + (zmin - self._z0) * self._zscale
        order = np.argsort(keys, kind="stable")
        self._keys = keys[order]
        self._cells = self._rows[owner[order]]  # contiguous per cell: sequential reads per query
        n_cells = self.shape[0] * self.shape[1]
        self.cell_start = np.concatenate([[0], np.cumsum(np.bincount(cell, minlength=n_cells))])

    def occluded(self, points, exclude=None) -> np.ndarray:
        """Whether a triangle lies between each point and the source.

        Parameters
        ----------
        points : array_like, shape (m, 3)
            Query points.
        exclude : array_like of int, shape (m,), optional
            Triangle (original index) each point lies on; it is not tested against that triangle.

        Returns
        -------
        ndarray of bool, shape (m,)
        """
        q = np.asarray(points, dtype=float)
        ex = np.full(len(q), -1.0) if exclude is None else np.asarray(exclude, dtype=float)
        out = np.zeros(len(q), dtype=bool)
        if len(q) == 0 or len(self._keys) == 0:
            return out
        qp, qz = q @ self.basis.T, q @ self.direction
        ij = np.floor((qp - self.origin) / self.h).astype(np.intp)
        inside = np.all((ij >= 0) & (ij < np.array(self.shape)), axis=1)
        cell = np.where(inside, ij[:, 1] * self.shape[0] + ij[:, 0], 0)
        first = self.cell_start[cell]
        # Candidates: occluders of the cell whose nearest depth is in front of the query point
        # (the key threshold is rounded up, so the pruning never drops a real occluder).
        zkey = np.clip((qz - self._z0) * self._zscale, 0.0, 0.75)
        stop = np.searchsorted(self._keys, cell + zkey, side="right")
        count = np.where(inside, np.clip(stop - first, 0, None), 0)
        cum = np.cumsum(count)
        cuts = np.searchsorted(cum, np.arange(1, int(cum[-1] // _CHUNK_PAIRS) + 1) * _CHUNK_PAIRS)
        edges = np.unique(np.concatenate([[0], cuts, [len(q)]]))
        for lo, hi in zip(edges[:-1], edges[1:]):
            c = count[lo:hi]
            qi = np.repeat(np.arange(lo, hi), c)
            row = self._cells[np.repeat(first[lo:hi] - (np.cumsum(c) - c), c) + np.arange(len(qi))]
            rx, ry = qp[qi, 0] - row[:, 0], qp[qi, 1] - row[:, 1]
            l1 = (rx * row[:, 5] - ry * row[:, 4]) / row[:, 6]
            l2 = (row[:, 2] * ry - row[:, 3] * rx) / row[:, 6]
            # Inclusive barycentric margin: a ray through a shared edge hits at least one neighbour.
            tol = 1e-9
            hit = (l1 >= -tol) & (l2 >= -tol) & (l1 + l2 <= 1 + tol) & (row[:, 11] != ex[qi])
            hit &= row[:, 7] + l1 * row[:, 8] + l2 * row[:, 9] < qz[qi] - self.eps
            out[qi[hit]] = True
        return out


def is_closed(triangles: np.ndarray) -> bool:
    """Whether every edge is used by exactly two triangles, once in each direction (by vertex index)."""
    e = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    fwd = np.unique(e[:, 0] * (triangles.max() + 1) + e[:, 1], return_counts=True)
    if len(fwd[0]) != len(e) or np.any(fwd[1] != 1):
        return False
    rev = np.sort(e[:, 1] * (triangles.max() + 1) + e[:, 0])
    return bool(np.array_equal(fwd[0], rev))


def triangle_normals(vertices: np.ndarray, triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit normals (right-handed winding, zero for degenerate triangles), shape (nt, 3), and areas (nt,)."""
    v = vertices[triangles]
    cross = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
    norm = np.linalg.norm(cross, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        unit = np.where(norm[:, None] > 0, cross / norm[:, None], 0.0)
    return unit, 0.5 * norm


def subdivision_barycentrics(samples: int) -> np.ndarray:
    """Barycentrics (l1, l2) of the centroids of a regular ``samples``-fold subdivision, shape (samples**2, 2)."""
    if samples < 1:
        raise ValueError(f"samples: must be >= 1, got {samples}")
    i, j = np.meshgrid(np.arange(samples), np.arange(samples), indexing="ij")
    up = (i + j) < samples
    down = (i + j) < samples - 1
    b = np.concatenate([np.column_stack([i[up] + 1 / 3, j[up] + 1 / 3]),
                        np.column_stack([i[down] + 2 / 3, j[down] + 2 / 3])])
    return b / samples


def lit_triangles(vertices, triangles, direction, *, samples: int = 1, normals=None,
                  rtol: float = 1e-7, occluders: str = "auto") -> TriangleVisibility:
    """Lit fraction and incidence cosine of every triangle of a surface under parallel light.

    Parameters
    ----------
    vertices : array_like, shape (nv, 3)
        Vertex coordinates (any length unit).
    triangles : array_like of int, shape (nt, 3)
        Vertex indices; unless ``normals`` are given, the winding must be counter-clockwise seen from
        outside (right-handed normal = outward).
    direction : array_like, shape (3,)
        Direction the light travels in.
    samples : int
        Sample points per triangle edge; ``samples**2`` points per triangle (1: the centroid, a lit
        fraction of 0 or 1).
    normals : array_like, shape (nt, 3), optional
        Outward triangle normals (need not be normalised).
    rtol, occluders
        As for :class:`ScreenGrid`.

    Returns
    -------
    TriangleVisibility

    Raises
    ------
    ValueError
        For a zero/NaN direction, an empty surface, NaN/inf coordinates or wrong shapes.
    """
    v, tri = _check_mesh(vertices, triangles)
    grid = ScreenGrid(v, tri, direction, rtol, occluders)
    unit, areas = triangle_normals(v, tri)
    if normals is not None:
        nn = np.asarray(normals, dtype=float)
        if nn.shape != tri.shape or not np.all(np.isfinite(nn)):
            raise ValueError(f"normals: expected finite values of shape {tri.shape}, got {nn.shape}")
        length = np.linalg.norm(nn, axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            unit = np.where(length[:, None] > 0, nn / length[:, None], 0.0)
    cosine = np.maximum(-(unit @ grid.direction), 0.0)
    facing = np.flatnonzero(cosine > 0)
    bary = subdivision_barycentrics(samples)
    corners = v[tri[facing]]
    pts = (corners[:, None, 0] + bary[None, :, 0, None] * (corners[:, None, 1] - corners[:, None, 0])
           + bary[None, :, 1, None] * (corners[:, None, 2] - corners[:, None, 0]))
    hidden = grid.occluded(pts.reshape(-1, 3), np.repeat(facing, len(bary)))
    fraction = np.zeros(len(tri))
    fraction[facing] = 1.0 - hidden.reshape(len(facing), len(bary)).mean(axis=1)
    return TriangleVisibility(direction=grid.direction, normals=unit, areas=areas, cosine=cosine,
                              lit_fraction=fraction)


def lit_points(vertices, triangles, direction, points, triangle_index, *, rtol: float = 1e-7,
               occluders: str = "auto") -> np.ndarray:
    """Whether query points on given triangles are lit (1.0) or not (0.0).

    Parameters
    ----------
    vertices, triangles, direction, rtol, occluders
        As for :func:`lit_triangles` (normals from the winding).
    points : array_like, shape (m, 3)
        Query points, each on (or very near) its triangle.
    triangle_index : array_like of int, shape (m,)
        Triangle each point lies on.

    Returns
    -------
    ndarray, shape (m,)
        1.0 where the point's triangle faces the light and nothing lies between it and the source.
    """
    v, tri = _check_mesh(vertices, triangles)
    q = _coordinates(points, "points", 3)
    idx = np.asarray(triangle_index)
    if idx.shape != (len(q),) or not np.issubdtype(idx.dtype, np.integer):
        raise ValueError(f"triangle_index: expected integers of shape ({len(q)},)")
    if len(idx) and (idx.min() < 0 or idx.max() >= len(tri)):
        raise ValueError(f"triangle_index: out of range [0, {len(tri)})")
    grid = ScreenGrid(v, tri, direction, rtol, occluders)
    unit, _ = triangle_normals(v, tri)
    facing = (unit[idx] @ grid.direction) < 0
    return (facing & ~grid.occluded(q, idx)).astype(float)


def torus_mesh(major: float, minor: float, n_major: int = 64, n_minor: int = 32):
    """Watertight outward-wound torus about the z axis.

    Returns vertices, shape (n_major n_minor, 3), and triangles, shape (2 n_major n_minor, 3).

    Vertex ``(i, j)`` is ``((R + r cos v) cos u, (R + r cos v) sin u, r sin v)`` with
    ``u = 2 pi i / n_major``, ``v = 2 pi j / n_minor``; its index is ``i * n_minor + j``.
    """
    u = 2 * np.pi * np.arange(n_major) / n_major
    w = 2 * np.pi * np.arange(n_minor) / n_minor
    uu, ww = np.meshgrid(u, w, indexing="ij")
    rho = major + minor * np.cos(ww)
    verts = np.column_stack([(rho * np.cos(uu)).ravel(), (rho * np.sin(uu)).ravel(),
                             (minor * np.sin(ww)).ravel()])
    i, j = np.meshgrid(np.arange(n_major), np.arange(n_minor), indexing="ij")
    i, j = i.ravel(), j.ravel()
    i1, j1 = (i + 1) % n_major, (j + 1) % n_minor
    p00, p10, p11, p01 = i * n_minor + j, i1 * n_minor + j, i1 * n_minor + j1, i * n_minor + j1
    # du x dv is outward, so (u, v)-counter-clockwise quads are outward-wound.
    tris = np.concatenate([np.column_stack([p00, p10, p11]), np.column_stack([p00, p11, p01])])
    return verts, tris


def sphere_mesh(radius: float = 1.0, n: int = 16):
    """Outward-wound sphere from a cube with ``n x n`` quads per face projected radially (no poles).

    Returns vertices (6 (n+1)^2, 3) and triangles (12 n^2, 3); edges between cube faces are shared
    geometrically (identical coordinates) though not by index.
    """
    g = np.linspace(-1.0, 1.0, n + 1)
    a, b = np.meshgrid(g, g, indexing="ij")
    a, b = a.ravel(), b.ravel()
    one = np.ones_like(a)
    faces = []
    for axis in range(3):
        for sign in (1.0, -1.0):
            cols = [None, None, None]
            cols[axis] = sign * one
            # (e_axis+1, e_axis+2) is right-handed about +e_axis; swap for the -e_axis face.
            first, second = (a, b) if sign > 0 else (b, a)
            cols[(axis + 1) % 3], cols[(axis + 2) % 3] = first, second
            faces.append(np.column_stack(cols))
    pts = np.concatenate(faces)
    verts = radius * pts / np.linalg.norm(pts, axis=1, keepdims=True)
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    i, j = i.ravel(), j.ravel()
    p00 = i * (n + 1) + j
    q = np.column_stack([p00, p00 + n + 1, p00 + n + 2, p00 + 1])
    per_face = [np.concatenate([q[:, [0, 1, 2]], q[:, [0, 2, 3]]]) + f * (n + 1) ** 2 for f in range(6)]
    return verts, np.concatenate(per_face)
