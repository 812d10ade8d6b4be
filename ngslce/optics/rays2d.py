"""Exact 2D self-shadowing of a polygonal surface lit by parallel light (paper §2.2).

A far source sends parallel light in the unit direction ``d``. A boundary point is lit if its outward
normal faces the light (``n . d < 0``) and no other part of the surface lies between it and the source
along ``-d``; the incident intensity is then ``J0 = Jbar * cos(theta)`` with ``cos(theta) = -n . d``.

Method (a 1D "painter's" sweep on the light's screen line). Every point ``x`` is given a screen
coordinate ``s = x . perp(d)``, ``perp(d) = (-d_y, d_x)``, and a depth ``t = x . d`` (larger is further
from the source). The endpoints of all segments, sorted along ``s`` and merged within a tolerance
``rtol * size`` (``size`` = the diagonal of the surface's bounding box), cut the screen line into
elementary intervals; inside one interval no segment starts or ends, so every segment either spans it
completely or not at all. Within each interval the front-most spanning segment (smallest depth at the
interval's midpoint) receives the light: it is lit there if it faces the light, and everything behind it
is shadowed. Back-facing segments are never lit but do cast shadows, so open surfaces work too.
Segments with zero screen length (parallel to the light, within the tolerance) are never lit and do not
occlude. Segments that cross inside an interval (only possible for self-intersecting input) are
handled by inserting their crossing as an extra breakpoint and repeating the sweep, so the result stays
exact. The lit set of each segment is returned as sub-intervals of its parameter ``u`` in [0, 1]
(``x(u) = p + u (q - p)``); since ``s`` is affine along a segment these are exact, not sampled.

Complexity: sorting the 2n endpoints costs O(n log n); the (interval, segment) incidence list has
P = sum over intervals of the number of segments spanning it = O(n k) entries, k the depth complexity
(how many surface layers a line parallel to the light crosses; 2-6 for a curled beam), and everything on
it is vectorised numpy (``ufunc.at`` reductions; only O(n) items are ever sorted), so the total is
O(n log n + n k) time and O(n k) memory; there is no loop over segment pairs. Measured (2 shared
cores, curled beam outline, ``studies/benchmarks/shadow_cost.py``): 1-2 ms for 400 segments, 5-7 ms
for 4000 and 56 ms for 40 000 (fixed numpy overheads dominate below a few thousand segments).

Conventions: segments are ``(start, end)`` point pairs; unless ``normals`` are given explicitly the
outward normal of a segment ``p -> q`` is ``(t_y, -t_x) / |t|`` with ``t = q - p``, i.e. the outward
normal of a counter-clockwise polygon. Units are whatever the coordinates are in (mm in the simulator);
all returned fractions, cosines and parameters are dimensionless.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

_MAX_CROSSING_PASSES = 32


@dataclass(frozen=True)
class SegmentVisibility:
    """Visibility of a set of segments under parallel light.

    Attributes
    ----------
    direction : ndarray, shape (2,)
        Unit direction the light travels in.
    segments : ndarray, shape (n, 2, 2)
        The segments, ``segments[i] = (start, end)``.
    normals : ndarray, shape (n, 2)
        Unit outward normals (zero for zero-length segments).
    cosine : ndarray, shape (n,)
        Incidence cosine ``max(-n . d, 0)``; 0 for back-facing and screen-degenerate segments.
    lit_fraction : ndarray, shape (n,)
        Fraction of each segment's length that is lit, in [0, 1].
    interval_offsets : ndarray of int, shape (n + 1,)
        Segment ``i``'s lit sub-intervals are rows ``interval_offsets[i]`` to ``interval_offsets[i+1]``
        of ``interval_bounds``.
    interval_bounds : ndarray, shape (m, 2)
        Lit sub-intervals ``[u_start, u_end]`` in segment parameter (0 at the start point), sorted and
        disjoint within each segment.
    """

    direction: np.ndarray
    segments: np.ndarray
    normals: np.ndarray
    cosine: np.ndarray
    lit_fraction: np.ndarray
    interval_offsets: np.ndarray
    interval_bounds: np.ndarray

    @property
    def lengths(self) -> np.ndarray:
        """Segment lengths, shape (n,), in coordinate units."""
        return np.linalg.norm(self.segments[:, 1] - self.segments[:, 0], axis=1)

    @property
    def lit_length(self) -> np.ndarray:
        """Lit length of each segment, shape (n,), in coordinate units."""
        return self.lit_fraction * self.lengths

    def intervals(self, i: int) -> np.ndarray:
        """Lit sub-intervals of segment ``i`` in its parameter, shape (m_i, 2)."""
        return self.interval_bounds[self.interval_offsets[i]:self.interval_offsets[i + 1]]

    def intensity(self, jbar: float = 1.0) -> np.ndarray:
        """Segment-averaged incident intensity ``Jbar * cos(theta) * lit_fraction``, shape (n,)."""
        return jbar * self.cosine * self.lit_fraction


def _unit_direction(direction, dim: int) -> np.ndarray:
    d = np.asarray(direction, dtype=float)
    if d.shape != (dim,):
        raise ValueError(f"direction: expected shape ({dim},), got {d.shape}")
    if not np.all(np.isfinite(d)):
        raise ValueError(f"direction: must be finite, got {d}")
    norm = np.linalg.norm(d)
    if norm == 0.0:
        raise ValueError("direction: the light direction is the zero vector")
    return d / norm


def _coordinates(value, name: str, dim: int, rows: str = "m") -> np.ndarray:
    """``value`` as a finite float array of shape (rows, dim), or a ValueError naming ``name``."""
    array = np.asarray(value, dtype=float)
    if array.ndim != 2 or array.shape[1] != dim:
        raise ValueError(f"{name}: expected shape ({rows}, {dim}), got {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name}: coordinates contain NaN or inf")
    return array


def _check_segments(segments, normals) -> tuple[np.ndarray, np.ndarray]:
    seg = np.asarray(segments, dtype=float)
    if seg.ndim != 3 or seg.shape[1:] != (2, 2):
        raise ValueError(f"segments: expected shape (n, 2, 2), got {seg.shape}")
    if len(seg) == 0:
        raise ValueError("segments: the surface is empty (no segments)")
    if not np.all(np.isfinite(seg)):
        raise ValueError("segments: coordinates contain NaN or inf")
    tangent = seg[:, 1] - seg[:, 0]
    length = np.linalg.norm(tangent, axis=1)
    if normals is None:
        raw = np.column_stack([tangent[:, 1], -tangent[:, 0]])
    else:
        raw = np.asarray(normals, dtype=float)
        if raw.shape != (len(seg), 2):
            raise ValueError(f"normals: expected shape ({len(seg)}, 2), got {raw.shape}")
        if not np.all(np.isfinite(raw)):
            raise ValueError("normals: contain NaN or inf")
        length = np.linalg.norm(raw, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        unit = np.where(length[:, None] > 0, raw / length[:, None], 0.0)
    return seg, unit


def _group(values: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """Merge ``values`` closer than ``tol`` (chained); return (sorted breakpoints, group of each value)."""
    order = np.argsort(values, kind="stable")
    sorted_vals = values[order]
    new_group = np.concatenate([[True], np.diff(sorted_vals) > tol])
    group_sorted = np.cumsum(new_group) - 1
    group = np.empty_like(group_sorted)
    group[order] = group_sorted
    return sorted_vals[new_group], group


def _depth_at(s, s0, s1, t0, t1):
    """Depth of a segment at screen coordinate ``s`` (parameter clipped to the segment)."""
    u = np.clip((s - s0) / (s1 - s0), 0.0, 1.0)
    return t0 + u * (t1 - t0)


def _sweep(s0, s1, t0, t1, facing, tol, extra):
    """One painter's sweep.

    Returns (segment, interval, is-front) of every incidence pair, the breakpoints, the endpoint groups
    and the screen positions of crossings with the front segment found inside intervals.
    """
    n = len(s0)
    breaks, group = _group(np.concatenate([s0, s1, extra]), tol)
    g0, g1 = group[:n], group[n:2 * n]
    lo, hi = np.minimum(g0, g1), np.maximum(g0, g1)
    spans = np.flatnonzero(hi > lo)  # zero screen length: never lit, never occludes
    counts = hi[spans] - lo[spans]
    seg = np.repeat(spans, counts)
    first = np.repeat(np.cumsum(counts) - counts, counts)
    k = np.repeat(lo[spans], counts) + (np.arange(len(seg)) - first)
    s_a, s_b = breaks[k], breaks[k + 1]
    s_m = 0.5 * (s_a + s_b)
    depth = _depth_at(s_m, s0[seg], s1[seg], t0[seg], t1[seg])
    n_int = max(len(breaks) - 1, 1)
    min_depth = np.full(n_int, np.inf)
    np.minimum.at(min_depth, k, depth)
    # Ties (coincident segments) go to a facing segment first, then to the lowest index.
    candidate = depth <= min_depth[k] + tol
    code = np.where(facing[seg], 0, n) + seg
    best = np.full(n_int, 2 * n)
    np.minimum.at(best, k[candidate], code[candidate])
    front_seg = best % n
    is_front = seg == front_seg[k]
    # Crossings with the front segment inside an interval (self-intersecting input only).
    f = front_seg[k]
    d_mid = depth - min_depth[k]
    d_a = _depth_at(s_a, s0[seg], s1[seg], t0[seg], t1[seg]) - _depth_at(s_a, s0[f], s1[f], t0[f], t1[f])
    d_b = _depth_at(s_b, s0[seg], s1[seg], t0[seg], t1[seg]) - _depth_at(s_b, s0[f], s1[f], t0[f], t1[f])
    # d_mid >= 0 (the front is minimal at the midpoint), so a negative end value means a sign change.
    left = ~is_front & (d_a < -tol)
    right = ~is_front & (d_b < -tol)
    crossings = np.concatenate([
        s_a[left] + (s_m[left] - s_a[left]) * d_a[left] / (d_a[left] - d_mid[left]),
        s_m[right] + (s_b[right] - s_m[right]) * d_mid[right] / (d_mid[right] - d_b[right]),
    ])
    return seg, k, is_front, breaks, (g0, g1), crossings


def lit_segments(segments, direction, normals=None, *, rtol: float = 1e-10) -> SegmentVisibility:
    """Exact lit fraction, incidence cosine and lit sub-intervals of segments under parallel light.

    Parameters
    ----------
    segments : array_like, shape (n, 2, 2)
        Segment start and end points (any length unit).
    direction : array_like, shape (2,)
        Direction the light travels in (need not be normalised; e.g. ``(1, 0)`` for light from the
        left wall).
    normals : array_like, shape (n, 2), optional
        Outward normals (need not be normalised). Default: the counter-clockwise convention
        ``(t_y, -t_x)`` with ``t = end - start``.
    rtol : float
        Screen coordinates and depths closer than ``rtol * size`` are treated as equal (``size`` =
        bounding-box diagonal), so shared endpoints and round-off never create spurious slivers.

    Returns
    -------
    SegmentVisibility
        Per-segment ``lit_fraction``, ``cosine`` and lit sub-intervals.

    Raises
    ------
    ValueError
        For a zero, NaN or wrongly shaped ``direction``, an empty ``segments`` array, NaN/inf
        coordinates or wrong shapes (the message names the argument).
    """
    d = _unit_direction(direction, 2)
    seg, unit = _check_segments(segments, normals)
    n = len(seg)
    perp = np.array([-d[1], d[0]])
    s0, s1 = seg[:, 0] @ perp, seg[:, 1] @ perp
    t0, t1 = seg[:, 0] @ d, seg[:, 1] @ d
    size = float(np.linalg.norm(np.ptp(seg.reshape(-1, 2), axis=0)))
    tol = rtol * max(size, np.finfo(float).tiny)
    ndotd = unit @ d
    facing = ndotd < 0

    extra = np.empty(0)
    for _ in range(_MAX_CROSSING_PASSES):
        seg_i, k, is_front, breaks, (g0, g1), crossings = _sweep(s0, s1, t0, t1, facing, tol, extra)
        if len(crossings) == 0:
            break
        before = len(breaks)
        extra = np.concatenate([extra, crossings])
        if len(_group(np.concatenate([s0, s1, extra]), tol)[0]) == before:
            break  # the crossings merged into existing breakpoints: nothing left to refine

    screen_ok = np.zeros(n, dtype=bool)
    screen_ok[np.unique(seg_i)] = True
    lit = is_front & facing[seg_i]
    ls, lk = seg_i[lit], k[lit]
    # Parameters of the interval ends; a segment's own endpoints get exactly 0 and 1 (no round-off).
    denom = s1[ls] - s0[ls]
    ua = (breaks[lk] - s0[ls]) / denom
    ub = (breaks[lk + 1] - s0[ls]) / denom
    for uu, kk in ((ua, lk), (ub, lk + 1)):
        uu[kk == g0[ls]] = 0.0
        uu[kk == g1[ls]] = 1.0
    lo_u = np.clip(np.minimum(ua, ub), 0.0, 1.0)
    hi_u = np.clip(np.maximum(ua, ub), 0.0, 1.0)
    # Merge adjacent elementary intervals of the same segment.
    order = np.lexsort((lo_u, ls))
    ls, lo_u, hi_u = ls[order], lo_u[order], hi_u[order]
    starts = np.ones(len(ls), dtype=bool)
    if len(ls) > 1:
        starts[1:] = (ls[1:] != ls[:-1]) | (lo_u[1:] > hi_u[:-1] + 1e-12)
    run = np.cumsum(starts) - 1
    m = int(run[-1]) + 1 if len(run) else 0
    bounds = np.zeros((m, 2))
    bounds[:, 0] = lo_u[starts]
    hi_run = np.zeros(m)
    np.maximum.at(hi_run, run, hi_u)
    bounds[:, 1] = hi_run
    run_seg = ls[starts]
    offsets = np.concatenate([[0], np.cumsum(np.bincount(run_seg, minlength=n))])
    fraction = np.zeros(n)
    np.add.at(fraction, run_seg, bounds[:, 1] - bounds[:, 0])
    cosine = np.where(facing & screen_ok, -ndotd, 0.0)
    return SegmentVisibility(direction=d, segments=seg, normals=unit, cosine=cosine,
                             lit_fraction=np.clip(fraction, 0.0, 1.0), interval_offsets=offsets,
                             interval_bounds=bounds)


def lit_at(source, direction, points, segment_index, *, normals=None, rtol: float = 1e-10) -> np.ndarray:
    """Whether query points on given segments are lit (1.0) or not (0.0).

    Parameters
    ----------
    source : SegmentVisibility or array_like, shape (n, 2, 2)
        A result of :func:`lit_segments` (then ``direction`` may be None) or the segments themselves.
    direction : array_like, shape (2,) or None
        Light direction; must be given with raw segments. With a result it is only checked against the
        result's direction.
    points : array_like, shape (m, 2)
        Query points; each is projected orthogonally onto its segment (no distance check, so points of
        a slightly curved high-order boundary can be queried on their chord).
    segment_index : array_like of int, shape (m,)
        Segment each point lies on.

    Returns
    -------
    ndarray, shape (m,)
        1.0 where the point is lit, 0.0 where it is shadowed or its segment is back-facing. Points
        exactly on a shadow edge count as lit.
    """
    if isinstance(source, SegmentVisibility):
        vis = source
        if direction is not None and not np.allclose(_unit_direction(direction, 2), vis.direction):
            raise ValueError("direction: differs from the direction of the given SegmentVisibility")
    else:
        if direction is None:
            raise ValueError("direction: required when source is an array of segments")
        vis = lit_segments(source, direction, normals, rtol=rtol)
    pts = _coordinates(points, "points", 2)
    idx = np.asarray(segment_index)
    if idx.shape != (len(pts),) or not np.issubdtype(idx.dtype, np.integer):
        raise ValueError(f"segment_index: expected integers of shape ({len(pts)},), "
                         f"got {idx.dtype} {idx.shape}")
    n = len(vis.segments)
    if len(idx) and (idx.min() < 0 or idx.max() >= n):
        raise ValueError(f"segment_index: out of range [0, {n})")
    a, b = vis.segments[idx, 0], vis.segments[idx, 1]
    t = b - a
    tt = np.einsum("ij,ij->i", t, t)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = np.where(tt > 0, np.einsum("ij,ij->i", pts - a, t) / tt, 0.0)
    u = np.clip(u, 0.0, 1.0)
    # Sorted keys 2*segment + u_start keep every segment's intervals in their own window of width 2.
    run_seg = np.repeat(np.arange(n), np.diff(vis.interval_offsets))
    keys = 2.0 * run_seg + vis.interval_bounds[:, 0]
    if len(keys) == 0:
        return np.zeros(len(pts))
    j = np.searchsorted(keys, 2.0 * idx + u + 1e-12, side="right") - 1
    ok = j >= 0
    jj = np.where(ok, j, 0)
    hit = ok & (run_seg[jj] == idx) & (u <= vis.interval_bounds[jj, 1] + 1e-12)
    return hit.astype(float)


def polyline_segments(vertices, closed: bool = True) -> np.ndarray:
    """Segments ``(v[i], v[i+1])`` of a polyline, shape (n, 2, 2); closed adds ``(v[-1], v[0])``."""
    v = _coordinates(vertices, "vertices", 2, rows="n")
    need = 3 if closed else 2
    if len(v) < need:
        raise ValueError(f"vertices: too few points ({len(v)}); a {'closed' if closed else 'open'} "
                         f"polyline needs at least {need}")
    nxt = np.roll(v, -1, axis=0) if closed else v[1:]
    start = v if closed else v[:-1]
    return np.stack([start, nxt], axis=1)


def lit_polyline(vertices, direction, closed: bool = True, *, rtol: float = 1e-10) -> SegmentVisibility:
    """:func:`lit_segments` for a polyline; segment ``i`` runs from vertex ``i`` to vertex ``i + 1``.

    Parameters
    ----------
    vertices : array_like, shape (n, 2)
        Polyline vertices; a closed polyline must be counter-clockwise (its outward normals are then
        the convention's) and must not repeat its first vertex at the end.
    direction : array_like, shape (2,)
        Light direction.
    closed : bool
        Whether the last vertex connects back to the first.

    Raises
    ------
    ValueError
        Besides the checks of :func:`lit_segments`: a closed polyline that is clockwise (negative
        signed area), since its normals would point inwards.
    """
    seg = polyline_segments(vertices, closed)
    if closed:
        area = 0.5 * np.sum(seg[:, 0, 0] * seg[:, 1, 1] - seg[:, 1, 0] * seg[:, 0, 1])
        if area < 0:
            raise ValueError("vertices: the closed polyline is clockwise; pass it counter-clockwise")
    return lit_segments(seg, direction, rtol=rtol)


def arc_beam_outline(length: float, thickness: float, angle: float, n_along: int = 100,
                     n_across: int = 2) -> tuple[np.ndarray, dict[str, slice]]:
    """Closed counter-clockwise outline of a beam bent into a circular arc about a clamp at the origin.

    The analytic reference geometry of the tests and benchmarks: the centre line is
    ``x = -(1 - cos(k X2)) / k``, ``y = sin(k X2) / k`` with ``k = angle / length`` (the beam starts
    vertical and curls to the left, towards light coming from -x, then down), and a point at
    across-coordinate X1 is ``centre + X1 (cos k X2, sin k X2)``; the front face is X1 = -H/2.

    Parameters
    ----------
    length, thickness : float
        L and H (any length unit).
    angle : float
        Bending angle phi in radians (0 gives the straight beam).
    n_along, n_across : int
        Segments along each long face and across the clamp and tip.

    Returns
    -------
    vertices : ndarray, shape (2 n_across + 2 n_along, 2)
        Outline ordered clamp, back, tip, front (the convention of ``geometry.beam``).
    faces : dict of str to slice
        Segment indices of ``"clamp"``, ``"back"``, ``"tip"`` and ``"front"`` in :func:`polyline_segments`.
        The long faces are split uniformly in X2; back segment ``j`` covers X2 in ``[j, j+1] * dx`` and
        front segment ``j`` (running from the tip towards the clamp) ``[n_along - j - 1, n_along - j] * dx``,
        ``dx = length / n_along``.
    """
    k = angle / length

    def point(x1, x2):
        th = k * x2
        if abs(k) < 1e-300:
            return np.column_stack([x1 + 0 * x2, x2 + 0 * x1])
        cx, cy = -(1 - np.cos(th)) / k, np.sin(th) / k
        return np.column_stack([cx + x1 * np.cos(th), cy + x1 * np.sin(th)])

    h = thickness / 2
    across = np.linspace(-h, h, n_across + 1)[:-1]
    along = np.linspace(0.0, length, n_along + 1)[:-1]
    parts = [point(across, 0.0 * across), point(h + 0 * along, along),
             point(-across, length + 0 * across), point(-h + 0 * along, length - along)]
    faces = {"clamp": slice(0, n_across), "back": slice(n_across, n_across + n_along),
             "tip": slice(n_across + n_along, 2 * n_across + n_along),
             "front": slice(2 * n_across + n_along, 2 * n_across + 2 * n_along)}
    return np.concatenate(parts), faces
