"""Meshes: the region/boundary contract, conformity, orientation and grading."""

import numpy as np
import ngsolve as ng
import pytest

from ngslce.geometry import build_mesh, graded_positions, symmetric_positions

CONTRACT_BEAM = {"clamp", "back", "tip", "front"}


def _integrate_bnd(mesh, cf, name):
    return ng.Integrate(cf, mesh, ng.BND, definedon=mesh.Boundaries(name))


def test_dry_scene_meshes_the_beam_alone(scene_from):
    mesh, grid = build_mesh(scene_from("[mesh]\nbeam_elements_across = 3\nbeam_elements_along = 12"))
    assert mesh.GetMaterials() == ("beam",)
    assert set(mesh.GetBoundaries()) == CONTRACT_BEAM
    assert mesh.ne == 36
    assert ng.Integrate(1, mesh) == pytest.approx(6.0 * 0.06, rel=1e-12)  # mm^2


def test_tank_contract_areas_and_outward_normals(scene_from):
    mesh, grid = build_mesh(scene_from("[fluid]\n"))
    assert set(mesh.GetMaterials()) == {"beam", "fluid"}
    assert set(mesh.GetBoundaries()) == CONTRACT_BEAM | {"wall", "top"}
    beam = ng.Integrate(1, mesh, definedon=mesh.Materials("beam"))
    fluid = ng.Integrate(1, mesh, definedon=mesh.Materials("fluid"))
    assert beam == pytest.approx(0.36, rel=1e-12)
    assert fluid == pytest.approx(25.0**2 - 0.36, rel=1e-12)
    n = ng.specialcf.normal(2)
    # integral of the normal over a straight side = length x outward direction
    expected = {"clamp": (0, -0.06), "back": (6, 0), "tip": (0, 0.06), "front": (-6, 0), "top": (0, 25)}
    for name, (ex, ey) in expected.items():
        got = [_integrate_bnd(mesh, n[i], name) for i in range(2)]
        assert got == pytest.approx([ex, ey], abs=1e-9), name


def test_tank_mesh_is_conforming(scene_from):
    """Every beam-boundary edge is shared by a beam element and a fluid element (no duplicated nodes)."""
    mesh, grid = build_mesh(scene_from("[fluid]\n"))
    counted = 0
    for el in mesh.Elements(ng.BND):
        if el.mat in CONTRACT_BEAM:
            neighbours = {mesh[e].mat for e in mesh[el.edges[0]].elements}
            assert neighbours == {"beam", "fluid"}, (el.mat, neighbours)
            counted += 1
    assert counted == 2 * (len(grid.x1) - 1) + 2 * (len(grid.x2) - 1)


def test_grading():
    x = graded_positions(6.0, 10, 4.0)
    h = np.diff(x)
    assert x[0] == 0 and x[-1] == pytest.approx(6.0)
    assert h.max() / h.min() == pytest.approx(4.0) and np.all(np.diff(h) > 0)
    y = symmetric_positions(0.06, 4, 3.0)
    hy = np.diff(y)
    assert y[0] == pytest.approx(-0.03) and y[-1] == pytest.approx(0.03)
    assert hy[1] / hy[0] == pytest.approx(3.0) and hy == pytest.approx(hy[::-1])
