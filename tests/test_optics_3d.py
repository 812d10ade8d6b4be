"""3D self-shadowing (ngslce.optics.rays3d) against analytic lit sets of a sphere and a torus."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from ngslce.optics import lit_points, lit_triangles, sphere_mesh, subdivision_barycentrics, torus_mesh
from ngslce.optics.rays3d import ScreenGrid, is_closed

R_MAJOR, R_MINOR = 1.0, 0.35


def torus_point_and_normal(centroids):
    """The exact torus point with the same (u, v) angles as each centroid, and its outward normal."""
    u = np.arctan2(centroids[:, 1], centroids[:, 0])
    v = np.arctan2(centroids[:, 2], np.hypot(centroids[:, 0], centroids[:, 1]) - R_MAJOR)
    n = np.column_stack([np.cos(v) * np.cos(u), np.cos(v) * np.sin(u), np.sin(v)])
    return R_MAJOR * np.column_stack([np.cos(u), np.sin(u), 0 * u]) + R_MINOR * n, n


def ray_hits_torus(origins, w, t_min=1e-6):
    """Whether the ray o + t w (t > t_min) meets the exact torus: real roots of its quartic.

    |p|^2 + R^2 - r^2 = 2 R |p_xy| squared gives t^4 + c3 t^3 + c2 t^2 + c1 t + c0 = 0; the roots are
    the eigenvalues of the companion matrix (batched).
    """
    b = origins @ w
    k = np.einsum("ij,ij->i", origins, origins) + R_MAJOR**2 - R_MINOR**2
    a2, a1 = w[0] ** 2 + w[1] ** 2, origins[:, 0] * w[0] + origins[:, 1] * w[1]
    a0 = origins[:, 0] ** 2 + origins[:, 1] ** 2
    coeffs = [4 * b, 4 * b * b + 2 * k - 4 * R_MAJOR**2 * a2, 4 * b * k - 8 * R_MAJOR**2 * a1,
              k * k - 4 * R_MAJOR**2 * a0]
    companion = np.zeros((len(origins), 4, 4))
    companion[:, 1, 0] = companion[:, 2, 1] = companion[:, 3, 2] = 1.0
    for col, c in enumerate(coeffs):
        companion[:, 0, col] = -c
    roots = np.linalg.eigvals(companion)
    return np.any((np.abs(roots.imag) < 1e-6) & (roots.real > t_min), axis=1)


@pytest.mark.parametrize("direction", [(1, 0, 0), (1, 0.3, 0.2), (-0.2, -1, 0.7)])
def test_sphere_lit_from_one_side(direction):
    # Lit area 2 pi r^2 of 4 pi r^2 and lit cross-section sum(A cos) = pi r^2, both to 1 %: the
    # cube-sphere with 16 x 16 quads per face has 0.23 % less area than the sphere and the terminator
    # cuts triangles of width ~0.1 r, whose 0/1 centroid classification errs by ~0.3 % in total.
    vertices, triangles = sphere_mesh(1.0, 16)
    res = lit_triangles(vertices, triangles, direction)
    assert res.lit_area() == pytest.approx(2 * np.pi, rel=0.01)
    assert np.sum(res.areas * res.intensity()) == pytest.approx(np.pi, rel=0.01)
    # Lit = facing, except on grazing triangles: the quads split along a non-Delaunay diagonal fold
    # inwards, so the mesh is not quite convex and a facet at the terminator can hide its neighbour.
    clear = (res.cosine == 0) | (res.cosine > 0.05)
    assert np.array_equal(res.lit_fraction[clear] > 0, res.cosine[clear] > 0)


def test_torus_edge_on_inner_ring_fully_shadowed():
    # Light along +x in the torus' equatorial plane (axis z perpendicular to it). On the line through
    # a surface point parallel to x, rho = sqrt(X^2 + y^2) grows with |X|, so the solid meets the line
    # in X-intervals symmetric about X = 0 (|X| with rho in [R - w, R + w], w = sqrt(r^2 - z^2)).
    # A facing point is an interval's entry; it is lit iff it is the first entry, i.e. iff X < 0.
    # Facing with X < 0 means rho > R (n_x ~ (rho - R) x < 0), so the analytic shadow boundary is the
    # terminator: all facing outer points (rho > R) are lit and every facing inner point (rho < R, on
    # the far side of the hole) is shadowed by the near tube.
    vertices, triangles = torus_mesh(R_MAJOR, R_MINOR, 96, 48)
    res = lit_triangles(vertices, triangles, (1, 0, 0))
    c = vertices[triangles].mean(axis=1)
    inner = (np.hypot(c[:, 0], c[:, 1]) < R_MAJOR) & (res.cosine > 0)
    outer = (np.hypot(c[:, 0], c[:, 1]) > R_MAJOR) & (res.cosine > 0)
    assert inner.sum() > 500 and outer.sum() > 500
    # Exact on this mesh; 0.5 % allows grazing triangles next to x = 0 to go either way.
    assert np.average(res.lit_fraction[inner], weights=res.areas[inner]) < 0.005
    assert np.average(res.lit_fraction[outer], weights=res.areas[outer]) > 0.995
    # The inner ring's facing area is pi r (pi R - 2 r) (v in [pi/2, 3 pi/2], u in half a turn); the
    # mesh's inscribed facets have ~0.5 % less area at 96 x 48 (hence rel 1 %).
    inner_area = np.pi * R_MINOR * (np.pi * R_MAJOR - 2 * R_MINOR)
    assert res.areas[inner].sum() == pytest.approx(inner_area, rel=0.01)


def test_torus_oblique_light_against_exact_ray_torus_intersection():
    # Light 12 deg below the equatorial plane: the near tube shadows the lower part of the far inner
    # ring (17 % of the facing area). Reference: each triangle's exact torus point is lit iff it faces
    # the light and the ray back towards the source has no root t > 0 of the torus quartic. Only
    # triangles cut by the shadow boundary may disagree: a band one triangle wide, 1.1 % of the facing
    # area at 96 x 48 and half that at 192 x 96 (O(h)), hence 2 %; the lit areas agree to 0.1 %
    # (boundary errors of both signs cancel), hence rel 2e-3.
    d = np.array([np.cos(np.deg2rad(12)), 0.0, -np.sin(np.deg2rad(12))])
    vertices, triangles = torus_mesh(R_MAJOR, R_MINOR, 96, 48)
    res = lit_triangles(vertices, triangles, d)
    points, normals = torus_point_and_normal(vertices[triangles].mean(axis=1))
    reference = (normals @ d < 0) & ~ray_hits_torus(points, -d)
    facing = res.cosine > 0
    shadowed = 1 - res.areas[reference].sum() / res.areas[facing].sum()
    assert 0.1 < shadowed < 0.25  # a real, partial shadow
    wrong = (res.lit_fraction > 0.5) != reference
    assert res.areas[wrong].sum() / res.areas[facing].sum() < 0.02
    assert res.lit_area() == pytest.approx(np.sum(res.areas * reference), rel=2e-3)


def test_closed_mesh_facing_occluders_are_exact():
    vertices, triangles = torus_mesh(R_MAJOR, R_MINOR, 48, 24)
    assert is_closed(triangles) and not is_closed(triangles[1:])
    d = (1.0, 0.3, -0.5)
    every = lit_triangles(vertices, triangles, d, occluders="all").lit_fraction
    assert np.array_equal(every, lit_triangles(vertices, triangles, d, occluders="facing").lit_fraction)


def two_squares(x_front, front_y, x_back=1.0):
    """A front square at x = x_front covering y in front_y, z in [-1, 2], and a unit square behind it."""
    y0, y1 = front_y
    verts = np.array([[x_front, y0, -1], [x_front, y1, -1], [x_front, y1, 2], [x_front, y0, 2],
                      [x_back, 0, 0], [x_back, 1, 0], [x_back, 1, 1], [x_back, 0, 1]], float)
    # Wound so that both normals point to -x (facing light travelling +x).
    tris = np.array([[0, 2, 1], [0, 3, 2], [4, 6, 5], [4, 7, 6]])
    return verts, tris


def test_partial_shadow_with_sample_points():
    # The front plate hides y < 0.5 of the back square. The lit fraction is then the share of the
    # 8 x 8 = 64 sample points per triangle with y > 0.5, which is 1/2 up to the O(1/samples)
    # quadrature error of a straight shadow edge.
    verts, tris = two_squares(0.0, (-1.0, 0.5))
    res = lit_triangles(verts, tris, (1, 0, 0), samples=8)
    bary = subdivision_barycentrics(8)
    corners = verts[tris[2:]]
    ys = corners[:, 0, 1, None] + bary[:, 0] * (corners[:, 1, 1, None] - corners[:, 0, 1, None]) \
        + bary[:, 1] * (corners[:, 2, 1, None] - corners[:, 0, 1, None])
    assert res.lit_fraction[2:] == pytest.approx((ys > 0.5).mean(axis=1), abs=1e-15)
    assert res.lit_area() - 4.5 == pytest.approx(0.5, abs=1 / 8)  # front plate: 1.5 x 3
    assert res.lit_fraction[:2].tolist() == [1.0, 1.0]


def test_back_faces_of_open_surfaces_cast_shadows():
    verts, tris = two_squares(0.0, (-1.0, 0.5))
    flipped = tris.copy()
    flipped[:2] = flipped[:2, ::-1]  # the front plate now faces away from the light
    res = lit_triangles(verts, flipped, (1, 0, 0), samples=8)
    assert res.lit_fraction[:2].tolist() == [0.0, 0.0]
    assert np.mean(res.lit_fraction[2:]) == pytest.approx(0.5, abs=1 / 8)
    # Explicit normals override the winding.
    normals = np.tile([-1.0, 0.0, 0.0], (4, 1))
    assert lit_triangles(verts, flipped, (1, 0, 0), normals=normals).lit_fraction[:2].tolist() == [1.0, 1.0]


def test_rays_through_shared_edges_and_vertices_are_blocked():
    # A finely triangulated occluding plate; query points behind it exactly on the projections of its
    # vertices and edge midpoints must all be shadowed (inclusive barycentric margin: no cracks).
    n = 12
    g = np.linspace(0, 1, n + 1)
    yy, zz = np.meshgrid(g, g, indexing="ij")
    plate = np.column_stack([0 * yy.ravel(), yy.ravel(), zz.ravel()])
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    p = (i * (n + 1) + j).ravel()
    tris = np.concatenate([np.column_stack([p, p + n + 2, p + n + 1]),
                           np.column_stack([p, p + 1, p + n + 2])])
    edge_mid = 0.5 * (plate[tris[:, 0]] + plate[tris[:, 1]])
    behind = np.concatenate([plate, edge_mid]) + [2.0, 0.0, 0.0]
    grid = ScreenGrid(plate, tris, (1.0, 0.0, 0.0))
    assert grid.occluded(behind).all()
    assert not grid.occluded(behind - [4.0, 0.0, 0.0]).any()  # in front of the plate: nothing hides them


def test_lit_points_agree_with_centroid_lit_fraction():
    vertices, triangles = torus_mesh(R_MAJOR, R_MINOR, 48, 24)
    d = (1.0, 0.0, -0.4)
    res = lit_triangles(vertices, triangles, d)
    idx = np.arange(len(triangles))
    flags = lit_points(vertices, triangles, d, vertices[triangles].mean(axis=1), idx)
    assert np.array_equal(flags, res.lit_fraction)


@pytest.mark.parametrize("call, match", [
    (lambda v, t: lit_triangles(v, t, (0, 0, 0)), "direction"),
    (lambda v, t: lit_triangles(v, t, (np.nan, 0, 1)), "direction"),
    (lambda v, t: lit_triangles(v, t, (1, 0)), "direction"),
    (lambda v, t: lit_triangles(v, t[:0], (1, 0, 0)), "triangles.*empty"),
    (lambda v, t: lit_triangles(np.where(np.arange(len(v))[:, None] == 3, np.nan, v), t, (1, 0, 0)),
     "vertices.*NaN"),
    (lambda v, t: lit_triangles(v[:, :2], t, (1, 0, 0)), "vertices.*shape"),
    (lambda v, t: lit_triangles(v, t + len(v), (1, 0, 0)), "triangles.*out of range"),
    (lambda v, t: lit_triangles(v, t.astype(float), (1, 0, 0)), "triangles.*integer"),
    (lambda v, t: lit_triangles(v, t, (1, 0, 0), samples=0), "samples"),
    (lambda v, t: lit_triangles(v, t, (1, 0, 0), occluders="some"), "occluders"),
    (lambda v, t: lit_points(v, t, (1, 0, 0), [[0, 0, np.nan]], [0]), "points"),
    (lambda v, t: lit_points(v, t, (1, 0, 0), [[0, 0, 0]], [len(t)]), "triangle_index"),
])
def test_bad_input_raises_value_error_naming_it(call, match):
    vertices, triangles = sphere_mesh(1.0, 2)
    with pytest.raises(ValueError, match=match):
        call(vertices, triangles)


def test_fig3_quick(tmp_path):
    pytest.importorskip("pyvista")
    path = Path(__file__).resolve().parents[1] / "studies" / "fig3_torus_shadow.py"
    spec = importlib.util.spec_from_file_location("fig3_torus_shadow", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    png = module.run(quick=True, output_dir=tmp_path)
    assert png.exists() and png.stat().st_size > 10_000
