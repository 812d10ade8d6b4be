"""Exact 2D self-shadowing (ngslce.optics.rays2d) against hand-computed lit sets and brute-force rays."""

import numpy as np
import pytest

from ngslce.optics import arc_beam_outline, lit_at, lit_polyline, lit_segments, polyline_segments

# The sweep is exact up to round-off: results that are exact in real arithmetic are checked to 1e-12
# (a few hundred ulps of the O(1) coordinates used here).
EXACT = 1e-12


def unit(angle_deg):
    a = np.deg2rad(angle_deg)
    return np.array([np.cos(a), np.sin(a)])


def brute_force_lit(segments, direction, points, index):
    """Lit flags by casting a ray from each point towards the source against every other segment."""
    d = direction / np.linalg.norm(direction)
    tangent = segments[:, 1] - segments[:, 0]
    normal = np.column_stack([tangent[:, 1], -tangent[:, 0]])
    a, e = segments[None, :, 0], tangent[None, :, :]
    rhs = a - points[:, None, :]
    # Solve  p - tau d = a + mu e  for (tau, mu) by Cramer's rule on [-d, -e].
    det = -d[0] * -e[..., 1] + d[1] * -e[..., 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        tau = (rhs[..., 0] * -e[..., 1] - rhs[..., 1] * -e[..., 0]) / det
        mu = (-d[0] * rhs[..., 1] + d[1] * rhs[..., 0]) / det
    hit = (np.abs(det) > 1e-14) & (tau > 1e-9) & (mu >= 0) & (mu <= 1)
    hit[np.arange(len(points)), index] = False
    facing = normal[index] @ d < 0
    return (facing & ~hit.any(axis=1)).astype(float)


def test_parallel_plates_front_shadows_back_overlap():
    # Front plate x = 0, y in [0, 2]; back plate x = 1, y in [1, 3]; both face light travelling +x.
    plates = np.array([[[0, 2], [0, 0]], [[1, 3], [1, 1]]], float)
    res = lit_segments(plates, (1, 0))
    assert res.lit_fraction == pytest.approx([1.0, 0.5], abs=EXACT)
    assert res.cosine == pytest.approx([1.0, 1.0], abs=EXACT)
    assert res.intervals(1) == pytest.approx(np.array([[0.0, 0.5]]), abs=EXACT)  # y in [2, 3] lit
    # Oblique light at +30 deg: the front plate's shadow on x = 1 is y in [tan 30, 2 + tan 30].
    res = lit_segments(plates, unit(30))
    assert res.lit_length[1] == pytest.approx(1 - np.tan(np.deg2rad(30)), abs=EXACT)
    assert res.cosine[1] == pytest.approx(np.cos(np.deg2rad(30)), abs=EXACT)


def test_explicit_normals_override_orientation():
    plates = np.array([[[0, 2], [0, 0]], [[1, 3], [1, 1]]], float)
    reversed_plates = plates[:, ::-1]
    res = lit_segments(reversed_plates, (1, 0), normals=[[-1, 0], [-2, 0]])
    assert res.lit_fraction == pytest.approx([1.0, 0.5], abs=EXACT)
    assert res.intervals(1) == pytest.approx(np.array([[0.5, 1.0]]), abs=EXACT)  # parameter runs upwards now
    # Without the normals the reversed plates are back-facing: unlit, but the front one still shadows.
    res = lit_segments(reversed_plates, (1, 0))
    assert res.lit_fraction == pytest.approx([0.0, 0.0]) and res.cosine == pytest.approx([0.0, 0.0])


def test_plate_in_front_of_circle():
    # Unit circle (n divisible by 4, so its screen extent is exactly [-1, 1]) behind a plate at x = -2
    # spanning y in [0.3, 0.8]; light travels +x. Lit arc = facing half minus the plate's band:
    # length pi - (asin 0.8 - asin 0.3). Inscribed-polygon error: arc/chord - 1 ~ (pi/n)^2/6 = 4e-7 and
    # the band ends move by at most the sagitta (pi/n)^2/2 = 1.2e-6, hence rel 1e-5.
    n = 2000
    th = 2 * np.pi * np.arange(n) / n
    circle = polyline_segments(np.column_stack([np.cos(th), np.sin(th)]))
    plate = np.array([[[-2.0, 0.8], [-2.0, 0.3]]])
    res = lit_segments(np.concatenate([circle, plate]), (1, 0))
    expected = np.pi - (np.arcsin(0.8) - np.arcsin(0.3))
    assert res.lit_length[:n].sum() == pytest.approx(expected, rel=1e-5)
    assert res.lit_fraction[n] == 1.0
    # Every screen point is lit exactly once, so sum(cos * lit length) is the union's screen extent,
    # exactly: 2 (circle) - 0.5 (band) + 0.5 (plate).
    assert np.sum(res.cosine * res.lit_length) == pytest.approx(2.0, abs=1e-12)
    # Circle points in the band are dark, just outside it lit.
    k = np.array([int(n * 0.5 - n * 0.06), int(n * 0.5 - n * 0.03)])  # angles 158.4 and 169.2 deg
    mid = circle[k].mean(axis=1)
    assert lit_at(res, (1, 0), mid, k).tolist() == [0.0, 1.0]


HOOK = np.array([(0, 0), (1, 0), (1, 5), (-3, 5), (-3, 3), (-2, 3), (-2, 4), (0, 4)], float)
# Segments: 0 stem bottom, 1 stem back, 2 top, 3 hook-end front, 4 hook-end bottom, 5 hook-end inner,
# 6 arm underside, 7 stem front (x = 0, y from 4 down to 0).


@pytest.mark.parametrize("direction, lit_lengths", [
    # Horizontal light: the hook end (y in [3, 5]) shadows the stem front for y in [3, 4].
    ((1.0, 0.0), [0, 0, 0, 2, 0, 0, 0, 3]),
    # Light (2, -1): a point (0, y) traced back, (-2 tau, y + tau), meets the hook end (x in [-3, -2],
    # tau in [1, 1.5]) when y >= 1.5 and the arm (y + tau in [4, 5], tau <= 1.5) when y >= 2.5, so
    # only y in [0, 1.5] of the stem front is lit; the top and the hook end's front are fully lit.
    ((2.0, -1.0), [0, 0, 4, 2, 0, 0, 0, 1.5]),
    # Light (1, -1): the hook end hides y in [0, 3], the arm y in [1, 4]: the stem front is dark.
    ((1.0, -1.0), [0, 0, 4, 2, 0, 0, 0, 0]),
])
def test_hook_shadows_itself(direction, lit_lengths):
    res = lit_polyline(HOOK, direction)
    assert res.lit_length == pytest.approx(lit_lengths, abs=EXACT)


def test_crossing_segments_are_split_at_their_crossing():
    # An X of two facing segments crossing at (0.5, 0): A is in front above y = 0, B below.
    x = np.array([[[0, 1], [1, -1]], [[1, 1], [0, -1]]], float)
    res = lit_segments(x, (1, 0))
    assert res.intervals(0) == pytest.approx(np.array([[0.0, 0.5]]), abs=EXACT)
    assert res.intervals(1) == pytest.approx(np.array([[0.5, 1.0]]), abs=EXACT)


def test_degenerate_segments():
    # A square (shared endpoints) lit along x: the faces parallel to the light have zero screen length,
    # so lit fraction and cosine 0; the front face is lit exactly, not 1 - round-off.
    square = np.array([(0, 0), (1, 0), (1, 1), (0, 1)], float) * 1e-3 + 0.1
    res = lit_polyline(square, (1, 0))
    assert res.lit_fraction.tolist() == [0.0, 0.0, 0.0, 1.0]
    assert res.cosine.tolist() == [0.0, 0.0, 0.0, 1.0]
    # A zero-length segment is ignored.
    seg = np.array([[[0, 0], [0, 0]], [[0, 1], [0, 0]]], float)
    assert lit_segments(seg, (1, 0)).lit_fraction.tolist() == [0.0, 1.0]


@pytest.mark.parametrize("scale", [1e-6, 1.0, 1e6])
def test_tolerance_is_relative_to_geometry_size(scale):
    res = lit_polyline(HOOK * scale, (2.0, -1.0))
    assert res.lit_fraction == pytest.approx([0, 0, 1, 1, 0, 0, 0, 1.5 / 4], abs=EXACT)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_shapes_against_brute_force_rays(seed):
    rng = np.random.default_rng(seed)
    # A wiggly star-shaped polygon (concave, self-shadowing) plus a dozen loose segments that cross it
    # and each other (exercising the crossing refinement); about half of the facing points are dark.
    m = 120
    th = np.sort(rng.uniform(0, 2 * np.pi, m))
    r = 1 + 0.5 * np.sin(7 * th) + 0.2 * rng.uniform(size=m)
    poly = polyline_segments(np.column_stack([r * np.cos(th), r * np.sin(th)]))
    centres = rng.uniform(-1.5, 1.5, size=(12, 1, 2))
    soup = centres + rng.uniform(-0.3, 0.3, size=(12, 2, 2))
    segments = np.concatenate([poly, soup])
    d = rng.normal(size=2)
    res = lit_segments(segments, d)
    index = rng.integers(0, len(segments), 3000)
    u = rng.uniform(size=3000)[:, None]
    pts = segments[index, 0] + u * (segments[index, 1] - segments[index, 0])
    # Random points lie on a shadow edge with probability 0: the flags must agree everywhere.
    assert np.array_equal(lit_at(res, d, pts, index), brute_force_lit(segments, d, pts, index))
    # lit_at on raw segments gives the same answer.
    assert np.array_equal(lit_at(segments, d, pts[:50], index[:50]), lit_at(res, None, pts[:50], index[:50]))
    # The lit fraction is the measure of the lit intervals (sampled estimate within 4 sigma).
    flags = lit_at(res, d, pts, index)
    assert abs(flags.mean() - res.lit_fraction[index].mean()) < 4 * 0.5 / np.sqrt(len(pts))


# Clamp-region shadow of a beam bent into an arc (L = 6, H = 0.06) curling towards light from -x.
L_BEAM, H_BEAM, N_ALONG = 6.0, 0.06, 240  # 40 front segments per unit of X2


@pytest.mark.parametrize("phi_deg", [60, 100, 150, 160, 170, 200, 250])
def test_curled_beam_shadows_its_clamp_region(phi_deg):
    phi = np.deg2rad(phi_deg)
    vertices, faces = arc_beam_outline(L_BEAM, H_BEAM, phi, N_ALONG)
    segments = polyline_segments(vertices)
    res = lit_segments(segments, (1, 0))
    # Front segments covering X2 in [0, 1] are the last 40 of the front face.
    front = np.arange(faces["front"].stop - N_ALONG // 6, faces["front"].stop)
    # Criterion: a point at height y0 on the front face is shadowed iff some part of the beam lies at
    # height y0 to its left (the leftward horizontal ray through it meets another segment).
    u = (np.arange(25) + 0.5) / 25
    idx = np.repeat(front, len(u))
    pts = segments[idx, 0] + np.tile(u, len(front))[:, None] * (segments[idx, 1] - segments[idx, 0])
    expected = brute_force_lit(segments, np.array([1.0, 0.0]), pts, idx)
    assert np.array_equal(lit_at(res, (1, 0), pts, idx), expected)
    # Analytic: the beam is the annular sector of radii rho -+ H/2 about (-1/k, 0), angles [0, phi].
    # The leftward ray from the front (inner) face at angle th0 re-enters the annulus at angle
    # pi - th0, so it is shadowed iff phi > pi - th0: lit for th0 < pi - phi, an inner-face arc of
    # length rho_i * clip(pi - phi, 0, k) for X2 in [0, 1]. The polygon's shadow edge lies on a chord
    # within the sagitta rho (phi / N)^2 / 8 < 1e-4 of the circle, hence abs 1e-4.
    k = phi / L_BEAM
    rho_inner = 1 / k - H_BEAM / 2
    lit_expected = rho_inner * np.clip(np.pi - phi, 0.0, k * 1.0)
    assert res.lit_length[front].sum() == pytest.approx(lit_expected, abs=1e-4)


@pytest.mark.parametrize("call, match", [
    (lambda: lit_segments(np.zeros((1, 2, 2)) + [[0, 0], [0, 1]], (0, 0)), "direction"),
    (lambda: lit_segments(np.zeros((1, 2, 2)) + [[0, 0], [0, 1]], (np.nan, 1)), "direction"),
    (lambda: lit_segments(np.zeros((1, 2, 2)) + [[0, 0], [0, 1]], (1, 0, 0)), "direction"),
    (lambda: lit_segments(np.zeros((0, 2, 2)), (1, 0)), "segments.*empty"),
    (lambda: lit_segments([[[0, 0], [np.nan, 1]]], (1, 0)), "segments.*NaN"),
    (lambda: lit_segments([[[0, 0], [np.inf, 1]]], (1, 0)), "segments.*NaN or inf"),
    (lambda: lit_segments(np.zeros((3, 2)), (1, 0)), "segments.*shape"),
    (lambda: lit_segments([[[0, 0], [0, 1]]], (1, 0), normals=[[1, 0], [1, 0]]), "normals"),
    (lambda: lit_polyline(HOOK[::-1], (1, 0)), "vertices.*clockwise"),
    (lambda: lit_polyline(HOOK[:2], (1, 0)), "vertices.*too few"),
    (lambda: lit_at([[[0, 0], [0, 1]]], None, [[0, 0.5]], [0]), "direction"),
    (lambda: lit_at([[[0, 0], [0, 1]]], (1, 0), [[0, 0.5]], [3]), "segment_index"),
    (lambda: lit_at([[[0, 0], [0, 1]]], (1, 0), [[0, np.nan]], [0]), "points"),
])
def test_bad_input_raises_value_error_naming_it(call, match):
    with pytest.raises(ValueError, match=match):
        call()
