"""Remeshing the water around the current beam (issue 5, item 3; ngslce.remesh).

The beam's fields are carried over exactly (same connectivity, same polynomials of each element's local
coordinates) and its material configuration by the frame of ngslce.frame, so a remesh of an equilibrium
must leave the beam in equilibrium and in place: that is checked to round-off. The water's fields are
sampled in the old mesh's curved geometry and projected (checked on a velocity known in the current
configuration, and in the transient tests against the time error).
The stress-free arc actuation (doc/design.md §4) gives bent shapes with a known answer.
"""

import dataclasses
import math

import ngsolve as ng
import numpy as np
import pytest

from ngslce.diagnostics import outline_reference_points
from ngslce.fields import FieldView
from ngslce.geometry.regions import FLUID
from ngslce.newton import NewtonSolver
from ngslce.remesh import remesh_model
from ngslce.scene import loads_scene
from ngslce.simulation import Model
from ngslce.statics import solve_static


def arc_scene(length_mm: float, degrees: float, steps: int = 4, remesh_min_det: float = 0.15,
              extra: str = ""):
    curvature = math.radians(degrees) / (length_mm * 1e-3)
    return loads_scene(f"""
[geometry]
beam_length = {length_mm * 1e-3}
[fluid]
[mesh_motion]
remesh_min_det = {remesh_min_det}
[actuation]
kind = "arc"
curvature = {curvature}
[analysis]
kind = "static"
load_steps = {steps}
{extra}
""")


def newton(model):
    return NewtonSolver(model.residual_form(FieldView(model.product)), model.product, model.solver_name,
                        1e-10, 30, reuse_jacobian=False)


@pytest.fixture(scope="module")
def bent_90():
    """The 6 mm beam bent to 90 deg in the tank (no remesh needed: min det 0.62)."""
    model = Model(arc_scene(6.0, 90.0, remesh_min_det=0.0))
    with ng.TaskManager():
        solve_static(model)
    return model


def test_remesh_of_an_equilibrium_keeps_the_beam_exactly(bent_90):
    old = bent_90
    ref = outline_reference_points(old.grid)
    with ng.TaskManager():
        new, _, _ = remesh_model(old)
        residual_old = newton(old).field_residuals(old.state.vec)
        residual_new = newton(new).field_residuals(new.state.vec)
    # the outline is the same polynomial on the same elements: equal to round-off (positions ~10 mm;
    # measured 7e-15 to 6e-11, the larger where a sample on an element edge is located in the neighbour)
    assert np.abs(new.current_positions(ref) - old.current_positions(ref)).max() < 1e-9
    assert new.remesh_count == 1 and new.mesh.ne != old.mesh.ne
    # the beam's momentum (rows of v) and incompressibility (p) stay in equilibrium to round-off, and
    # the mesh equation has been solved on the fresh fluid mesh (remesh.relax_mesh)
    assert residual_old["v"] < 1e-11 and residual_new["v"] < 1e-11
    assert residual_new["p"] < 1e-12 and residual_new["d"] < 1e-9
    # the frame's material coordinates are exact: X at the located material points is the point itself
    points = np.array([[12.5, 8.5], [12.49, 10.0], [12.52, 13.9]])
    X = np.asarray(new.frame.X(new.frame.locate(points))).reshape(-1, 2)
    # (to NGSolve's point location, which inverts the element map iteratively: measured 4e-11 mm)
    assert np.abs(X - points).max() < 1e-9


def test_solving_again_after_a_remesh_finds_the_same_equilibrium(bent_90):
    old = bent_90
    ref = outline_reference_points(old.grid)
    with ng.TaskManager():
        new, _, _ = remesh_model(old)
        newton(new).solve(new.state)
    # Newton to 1e-10 of the residual: the beam does not move (mm)
    assert np.abs(new.current_positions(ref) - old.current_positions(ref)).max() < 1e-9
    # the fresh mesh is better than the one it replaced (0.62 at 90 deg, measured)
    assert new.mesh_min_det() > old.mesh_min_det() + 0.2


def _water_error(model, velocity, f):
    """|v - f(x + d)| over the water in the current configuration (L2)."""
    d = model.product.component(model.state, "d")
    e = velocity - f(ng.x + d[0], ng.y + d[1])
    return ng.Integrate(ng.Det(ng.Id(2) + ng.Grad(d)) * ng.InnerProduct(e, e) * ng.dx(FLUID), model.mesh) ** 0.5


def test_the_water_is_sampled_in_its_curved_deformed_geometry(bent_90):
    """A velocity known in the current configuration, f(x) (smooth, zero on the tank's walls), survives a
    remesh to the error of representing it on the two meshes, and better than sampling the old mesh
    straightened at its vertices (how the water was carried until 2026-12-22).

    Measured (90 deg, min det 0.62; f of wavelength ~120 mm times a wall bubble): representation on the
    old mesh 1.04e-2, on the new 5.9e-3; the curved transfer 9.8e-3, the straightened 6.2e-2 (|f| 14).
    """
    old = bent_90
    saved = old.state.vec.CreateVector()
    saved.data = old.state.vec
    points = np.array([old.mesh[ng.NodeId(ng.VERTEX, i)].point for i in range(old.mesh.nv)])
    (x0, y0), (x1, y1) = points.min(0), points.max(0)

    def f(x, y):
        bubble = 16 * (x - x0) * (x1 - x) * (y - y0) * (y1 - y) / ((x1 - x0) * (y1 - y0)) ** 2
        return bubble * ng.CF((ng.sin(0.05 * y) + 0.3 * ng.cos(0.05 * x), ng.cos(0.035 * x) * ng.sin(0.065 * y)))

    try:
        with ng.TaskManager():
            d = old.product.component(old.state, "d")
            v_old = old.product.component(old.state, "v")
            v_old.Set(f(ng.x + d[0], ng.y + d[1]))
            represented_old = _water_error(old, v_old, f)
            new, transfer, _ = remesh_model(old)
            v_new = new.product.component(new.state, "v")
            carried = _water_error(new, v_new, f)
            best = ng.GridFunction(new.product.space)
            d_new = new.product.component(new.state, "d")
            new.product.component(best, "v").Set(f(ng.x + d_new[0], ng.y + d_new[1]))
            represented_new = _water_error(new, new.product.component(best, "v"), f)
            # the former transfer: the old fields on the straightened copy, set onto the new water
            straight = ng.GridFunction(new.product.space)
            moved = ng.GridFunction(transfer.moved_product.space)
            moved.vec.data = old.state.vec
            new.product.component(straight, "v").Set(transfer.moved_product.component(moved, "v"),
                                                     definedon=new.mesh.Materials(FLUID))
            straightened = _water_error(new, new.product.component(straight, "v"), f)
    finally:
        old.state.vec.data = saved
    print(f"\nrepresentation {represented_old:.3e} old / {represented_new:.3e} new mesh; carried "
          f"{carried:.3e}, straightened {straightened:.3e}")
    assert transfer.placed[2].all()  # every sample point located on the curved mesh
    # the transfer adds no error of its own beyond representing f on either mesh (a sum of the two
    # bounds an interpolant carried through an L2 projection, up to the projection's constant ~1)
    assert carried < represented_old + represented_new
    # and the straightened copy's geometric error is what it removes (measured 6x)
    assert straightened > 3 * carried


def test_remesh_of_the_undeformed_state_is_the_identity():
    model = Model(arc_scene(6.0, 0.0, remesh_min_det=0.0))
    with ng.TaskManager():
        new, _, _ = remesh_model(model)
    ref = outline_reference_points(model.grid)
    assert np.abs(new.current_positions(ref) - ref).max() < 1e-14
    assert new.frame.node_positions == pytest.approx(model.grid.points(), abs=1e-14)
    assert new.mesh_min_det() == pytest.approx(1.0, abs=1e-12)
    p = new.product.component(new.state, "p")
    assert np.allclose(p.vec.FV().NumPy()[: 10], model.solid.shear_modulus)


def test_15mm_beam_bent_to_150_degrees_completes_with_remeshing():
    """Without a remesh the stiffened Yeoh mesh fails near 105-110 deg for L = 15 mm (doc/design.md §3)."""
    model = Model(arc_scene(15.0, 150.0, steps=8))
    with ng.TaskManager():
        result = solve_static(model)
    final = result.model
    print(f"\n15 mm to 150 deg: {len(result.remeshes)} remesh(es) {result.remeshes}, "
          f"final min det {final.mesh_min_det():.3f}")
    assert len(result.remeshes) >= 1
    assert all(r.min_det_after > r.min_det_before for r in result.remeshes)
    assert final.mesh_min_det() > 0.15
    tip = np.array(final.tip_displacement())
    # the arc's centre-line tip, (1 - cos kL)/k and sin(kL)/k - L (kappa in 1/mm, L = 15 mm)
    k, length = math.radians(150.0) / 15.0, 15.0
    exact = np.array([(1 - math.cos(k * length)) / k, math.sin(k * length) / k - length])
    # the physical clamp (u = 0 on the clamped edge, not the arc's own clamp) moves the tip ~1e-3 of
    # its displacement off the exact arc (6 mm, 90 deg: 1.0e-3, tests/test_arc.py); allow 3e-3
    assert np.linalg.norm(tip - exact) < 3e-3 * np.linalg.norm(exact)


def test_remeshing_refuses_the_exact_arc_clamp():
    from ngslce.scene import SceneError

    with pytest.raises(SceneError, match="mesh_motion.remesh_min_det"):
        arc_scene(6.0, 30.0, extra="[solid]\nclamp = 'exact-arc'")
    model = Model(arc_scene(6.0, 30.0, remesh_min_det=0.0, extra="[solid]\nclamp = 'exact-arc'"))
    with pytest.raises(ValueError, match="exact-arc"):
        remesh_model(model)


# ---------------------------------------------------------------------------------------------- transient
def lit_scene(dt: float, steps: int, along: int = 24, fluid_h_max: float = 8e-3, remesh_min_det: float = 0.0):
    """The paper's lit 6 mm beam in water, fixed steps (the comparison needs equal time grids)."""
    return loads_scene(f"""
[mesh]
beam_elements_along = {along}
fluid_h_max = {fluid_h_max}
[heat]
[light]
peak_intensity = 1.8e5
[fluid]
[mesh_motion]
remesh_min_det = {remesh_min_det}
[time]
adaptive = false
dt_initial = {dt}
dt_min = {dt / 4}
[analysis]
kind = "transient"
end_time = {dt * steps}
""")


def tip_after(scene, remesh_at=None):
    from ngslce.driver import advance, remesh_solver
    from ngslce.transient import TransientSolver

    solver = TransientSolver(Model(scene))
    end = scene.analysis.end_time * 1e3  # ms, internal
    with ng.TaskManager():
        solver.initialize()
        if remesh_at is not None:
            solver = advance(solver, remesh_at * 1e3)
            solver = remesh_solver(solver)
        solver = advance(solver, end)
    return np.array(solver.model.tip_displacement()), solver


def test_a_remesh_in_mid_run_changes_the_tip_less_than_the_time_step_does():
    """One remesh at 2.5 ms of the lit beam's first 5 ms (dt = 0.5 ms) against halving dt.

    Measured (default mesh, 9.3k dofs): the remesh moves the tip by ~1e-3 of its displacement, halving
    dt by ~1e-2 (at 10 ms: 1.2e-3 and 1.1e-2). On a coarse tank (12 elements along, h_max 4 mm) a remesh
    changes the tip by 2 %: any new mesh changes the discrete added mass by the spatial error there.
    """
    dt, steps = 5e-4, 10
    plain, _ = tip_after(lit_scene(dt, steps))
    remeshed, solver = tip_after(lit_scene(dt, steps), remesh_at=dt * steps / 2)
    halved, _ = tip_after(lit_scene(dt / 2, 2 * steps))
    remesh_change = np.linalg.norm(remeshed - plain)
    time_error = np.linalg.norm(halved - plain)
    print(f"\ntip {plain} mm; remesh changes it by {remesh_change:.2e}, halving dt by {time_error:.2e}")
    assert len(solver.stats.remeshes) == 1 and solver.model.remesh_count == 1
    assert remesh_change < 0.5 * time_error


def test_walls_and_clamp_stay_put_across_a_remesh():
    """After a remesh the Dirichlet dofs (walls, top, clamp) keep their homogeneous values and carry no
    rate: before, the remesh projected the water's rates onto the new walls and the predictor moved
    them every step (on the fine convergence level the tank's bottom drifted by 0.1 mm per 0.15 ms
    step, 8 mm below the beam, until the mesh inverted)."""
    dt, steps = 5e-4, 10
    _, solver = tip_after(lit_scene(dt, steps), remesh_at=dt * 3)
    fixed = solver._fixed
    assert len(fixed) > 0 and solver.model.remesh_count == 1
    state = solver.model.state.vec.FV().NumPy()
    # 7 steps after the remesh: exact zeros (no solve touches these dofs, so no round-off either)
    assert np.abs(state[fixed]).max() == 0.0
    assert np.abs(solver.history.rate.vec.FV().NumPy()[fixed]).max() == 0.0


def test_a_run_that_needs_several_remeshes_completes(tmp_path):
    """A demanding threshold (0.985) forces a remesh every few steps; the run completes, records each
    remesh, and its results file can be restarted on the last mesh."""
    from ngslce.io import read_results
    from ngslce.run import run_scene

    scene = lit_scene(5e-4, 20, along=12, fluid_h_max=4e-3, remesh_min_det=0.985)
    scene = scene.replace(output=dataclasses.replace(scene.output, checkpoint_steps=4, png=False))
    out = run_scene(scene, tmp_path / "remesh.h5", progress=False)
    res = read_results(out)
    remeshes = res["remeshes"]
    print(f"\n{len(remeshes['time'])} remeshes at t = {remeshes['time']} s")
    assert len(remeshes["time"]) >= 2
    # a fresh mesh is nearly undistorted: its straight triangles next to the curved beam faces only
    # (the first step smooths their d into the water)
    assert np.all(remeshes["min_det_after"] > 0.95)
    assert res["timeseries"]["attrs"]["remeshes"] == len(remeshes["time"])
    # the mesh quality recorded every step never fell below the threshold by more than one step's change
    assert res["timeseries"]["mesh_min_det"].min() > 0.95
    # the tip moved continuously towards the light (no jump at a remesh): increments stay small
    tip = res["timeseries"]["tip_displacement"][:, 0]
    assert np.all(np.abs(np.diff(tip)) < 0.02)
    # a restart from the checkpoint continues on the remeshed mesh
    longer = scene.replace(analysis=dataclasses.replace(scene.analysis, end_time=11e-3))
    again = read_results(run_scene(longer, tmp_path / "remesh.h5", progress=False, restart_from=out))
    assert again["timeseries"]["time"][-1] == pytest.approx(11e-3)


def test_adaptive_steps_go_on_across_a_remesh():
    """The error control measures the beam, not the water's mesh rows, and the carried state solves the
    mesh equation: after a remesh the step size stays what it was (with neither, dt collapsed to
    dt_min within a step: the water's d jumped by a dt-independent amount)."""
    from ngslce.driver import remesh_solver
    from ngslce.transient import TransientSolver

    scene = lit_scene(1e-4, 40, along=12, fluid_h_max=4e-3)
    scene = scene.replace(time=dataclasses.replace(scene.time, adaptive=True, dt_min=1e-7))
    solver = TransientSolver(Model(scene))
    with ng.TaskManager():
        solver.initialize()
        while solver.time < 3.0:  # ms
            solver.step()
        before = [solver.step().dt for _ in range(4)]
        solver = remesh_solver(solver)
        after = [solver.step().dt for _ in range(4)]
    print(f"\ndt before the remesh {before}, after {after} ms")
    assert min(after) > 0.5 * min(before)
