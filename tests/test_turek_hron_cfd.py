"""Turek-Hron CFD1 (Re = 20): steady Navier-Stokes drag and lift on cylinder and rigid bar.

Reference (Turek & Hron 2006): drag 14.29 N/m, lift 1.119 N/m per unit depth. The published values have
four digits, i.e. a rounding uncertainty of 3.5e-4 (drag) and 4.5e-4 (lift) relative, so a tolerance
below ~1e-3 cannot be asked of any mesh. Measured (studies/turek_hron_cfd.py, residual-based forces):

=====  ================================  ======  ==========  ==========
k      h obstacle / corner / max (mm)    dofs    drag err    lift err
=====  ================================  ======  ==========  ==========
2      10 / 10 / 50                      7090    +3.6e-4     -4.2e-2
2      5 / 1 / 40                        14172   +4.3e-4     -6.1e-4
3      10 / 10 / 50                      16873   +3.6e-4     -9.3e-3
3      5 / 1 / 40                        33870   +2.3e-4     -6.1e-4
3      2.5 / 0.5 / 30                    62605   +2.0e-4     +1.0e-5
4      2.5 / 0.5 / 30                    115467  +2.0e-4     +4.5e-5
=====  ================================  ======  ==========  ==========

The lift is the sensitive quantity: it is set by the singular flow at the bar's corners, so the corner
refinement (h_corner) matters more than the order. The default test uses the 14k-dof P2 mesh (about 2-4 s)
with the required 1 % tolerance, leaving a margin of 15x over the measured errors; the slow test asks
0.1 % of the 63k-dof P3 mesh (the rounding uncertainty of the reference, plus a margin of 2x).
"""

from __future__ import annotations

import math

import ngsolve as ng
import pytest

from ngslce import units
from ngslce.geometry.turek_hron import (CHANNEL_HEIGHT, CHANNEL_LENGTH, CYLINDER_RADIUS, FLUID_DENSITY,
                                        FLUID_VISCOSITY, OBSTACLE, REFERENCE, inflow_velocity,
                                        turek_hron_mesh)
from ngslce.physics.fluid import Fluid, reaction_force, steady_flow, traction_force

CFD1 = REFERENCE["CFD1"]
MM = 1e3  # mm per m, for the geometric checks


def solve_cfd1(order, h_obstacle, h_max, h_corner, with_beam=False):
    """Drag and lift (N/m, residual-based and traction integral) and the flow."""
    mesh = turek_hron_mesh(h_max=h_max, h_obstacle=h_obstacle, h_corner=h_corner, order=order,
                           with_beam=with_beam)
    fluid = Fluid(units.to_internal(FLUID_DENSITY, "density"), units.to_internal(FLUID_VISCOSITY, "viscosity"),
                  model="navier-stokes", order=order, wall=("inlet", "wall") + OBSTACLE, outlet="outlet")
    with ng.TaskManager():
        flow = steady_flow(fluid, mesh, {"inlet": inflow_velocity(CFD1["mean_velocity"])})
        boundaries = "|".join(OBSTACLE)
        reaction = reaction_force(flow.form, flow.state, flow.product, boundaries)
        traction = traction_force(mesh, flow.product.component(flow.state, "v"),
                                  flow.product.component(flow.state, "pf"), fluid.viscosity, boundaries)
    to_si = lambda f: tuple(units.to_si(c, "force_per_length") for c in f)  # noqa: E731
    return to_si(reaction), to_si(traction), flow


@pytest.fixture(scope="module")
def cfd1_p2():
    return solve_cfd1(order=2, h_obstacle=0.005, h_max=0.04, h_corner=0.001)


def relative(value, reference):
    return abs(value / reference - 1)


def test_geometry_regions_and_sizes():
    mesh = turek_hron_mesh(h_max=0.08, h_obstacle=0.01, order=2, with_beam=True)
    assert set(mesh.GetMaterials()) == {"fluid", "beam"}
    assert set(mesh.GetBoundaries()) == {"inlet", "outlet", "wall", "cylinder", "clamp", "front", "back", "tip"}
    length = lambda name: ng.Integrate(ng.CoefficientFunction(1) * ng.ds(name), mesh)  # noqa: E731
    area = lambda name: ng.Integrate(ng.CoefficientFunction(1) * ng.dx(name), mesh)  # noqa: E731
    bar_start = 0.2 + math.sqrt(0.05**2 - 0.01**2)  # where the bar leaves the cylinder
    clamp_angle = 2 * math.asin(0.01 / 0.05)
    assert length("inlet") == pytest.approx(CHANNEL_HEIGHT * MM, rel=1e-12)
    assert length("wall") == pytest.approx(2 * CHANNEL_LENGTH * MM, rel=1e-12)
    assert length("tip") == pytest.approx(20.0, rel=1e-12)
    assert length("front") == pytest.approx((0.6 - bar_start) * MM, rel=1e-12)
    assert length("back") == pytest.approx((0.6 - bar_start) * MM, rel=1e-12)
    # curved P2 geometry: arcs and areas to the interpolation error of the boundary, ~1e-6 here
    assert length("clamp") == pytest.approx(CYLINDER_RADIUS * MM * clamp_angle, rel=1e-5)
    assert length("cylinder") == pytest.approx(CYLINDER_RADIUS * MM * (2 * math.pi - clamp_angle), rel=1e-5)
    # the cylinder's segment beyond x = bar_start bulges into the rectangle [bar_start, 0.6] x [0.19, 0.21]
    segment = 0.5 * 0.05**2 * (clamp_angle - math.sin(clamp_angle))
    bar_area = 0.02 * (0.6 - bar_start) - segment
    fluid_area = CHANNEL_LENGTH * CHANNEL_HEIGHT - math.pi * 0.05**2 - bar_area
    assert area("beam") == pytest.approx(bar_area * MM**2, rel=1e-5)
    assert area("fluid") == pytest.approx(fluid_area * MM**2, rel=1e-6)


def test_check_mesh_names_missing_outlet():
    mesh = turek_hron_mesh(h_max=0.1, h_obstacle=0.02, order=2)
    with pytest.raises(ValueError, match="outlet.*'top'"):
        Fluid(1e-3, 1e-3, wall="wall", outlet="top").check_mesh(mesh)


def test_cfd1_drag_lift_p2(cfd1_p2):
    (drag, lift), _, flow = cfd1_p2
    print(f"\nCFD1 P2: dofs {flow.product.space.ndof}, drag {drag:.4f}, lift {lift:.4f}, "
          f"Newton {flow.stats.iterations}")
    assert flow.stats.iterations <= 6  # Re = 20 from rest: Newton converges quadratically
    assert relative(drag, CFD1["drag"]) < 0.01
    assert relative(lift, CFD1["lift"]) < 0.01


def test_traction_integral_agrees(cfd1_p2):
    """The pointwise traction integral converges more slowly (measured 1.7e-3 / 1.3e-3 off here)."""
    (drag, lift), (t_drag, t_lift), _ = cfd1_p2
    assert relative(t_drag, drag) < 0.005 and relative(t_lift, lift) < 0.005


def test_cfd1_on_fsi_mesh():
    """The same benchmark on the FSI mesh (bar meshed, held rigid): the beam region is no fluid."""
    (drag, lift), _, flow = solve_cfd1(order=2, h_obstacle=0.005, h_max=0.04, h_corner=0.001,
                                       with_beam=True)
    assert "beam" in flow.product.space.mesh.GetMaterials()
    assert relative(drag, CFD1["drag"]) < 0.01
    assert relative(lift, CFD1["lift"]) < 0.01


@pytest.mark.slow
def test_cfd1_drag_lift_p3_fine():
    (drag, lift), _, flow = solve_cfd1(order=3, h_obstacle=0.0025, h_max=0.03, h_corner=0.0005)
    print(f"\nCFD1 P3: dofs {flow.product.space.ndof}, drag {drag:.5f}, lift {lift:.5f}")
    assert relative(drag, CFD1["drag"]) < 1e-3
    assert relative(lift, CFD1["lift"]) < 1e-3
