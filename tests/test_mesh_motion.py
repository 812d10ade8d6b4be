"""Yeoh mesh motion (paper eq. 19): stress-free reference, decoupling from the solid, robustness at 120 deg.

The bending tests prescribe the stress-free arc actuation (doc/design.md §4) on the 6 mm beam in the tank
with the fluid mesh following, a static solve (the fluid stays at rest). Measured on the default tank
mesh (fluid_h_beam = 0.25 mm, fluid P2, beam Q3; 9.5k dofs, 4 load steps of 5-7 Newton iterations):
min det of the ALE map at 120 deg 0.527 stiffened ("inverse-area") and 0.072 unstiffened; at 180 deg
0.414 stiffened. The solid must not feel the mesh: its tip equals the dry beam's to round-off.
"""

import math
import ngsolve as ng
import numpy as np
import pytest
from netgen.geom2d import unit_square

from ngslce.fields import FieldView
from ngslce.physics.mesh_motion import MeshMotion
from ngslce.scene import loads_scene
from ngslce.simulation import Model
from ngslce.statics import solve_static

ARC_120 = 349.0659  # 1/m: (2 pi / 3) / 6 mm


def bent_scene(fluid: bool, stiffening: str = "inverse-area", curvature: float = ARC_120, steps: int = 4):
    fluid_tables = f"[fluid]\n[mesh_motion]\nstiffening = '{stiffening}'\n" if fluid else ""
    return loads_scene(f"""
{fluid_tables}
[actuation]
kind = "arc"
curvature = {curvature}
[analysis]
kind = "static"
load_steps = {steps}
""")


def solved(scene):
    model = Model(scene)
    with ng.TaskManager():
        result = solve_static(model)
    return model, result


@pytest.mark.parametrize("angle", [0.0, 0.5, 2.0])
def test_yeoh_stress_vanishes_for_rigid_rotations(angle):
    """P_m(F = R) = 0 for every rotation R (C = I: I1_bar = 3, J = 1), including F = I: the reference is
    stress free element by element; a stretch is resisted."""
    motion = MeshMotion(c1=1.0, c2=100.0, c3=0.5, bulk=2.0)
    c, s = np.cos(angle), np.sin(angle)
    mesh = ng.Mesh(unit_square.GenerateMesh(maxh=1))
    rotation = ng.CoefficientFunction((c - 1, -s, s, c - 1), dims=(2, 2))
    P = np.array(motion.first_piola(rotation)(mesh(0.3, 0.3)))
    assert np.abs(P).max() < 1e-13
    stretch = ng.CoefficientFunction((0.1, 0, 0, 0), dims=(2, 2))
    assert np.abs(np.array(motion.first_piola(stretch)(mesh(0.3, 0.3)))).max() > 0.05


def test_rejects_bad_parameters():
    with pytest.raises(ValueError, match="stiffening"):
        MeshMotion(stiffening="volume")
    with pytest.raises(ValueError, match="C1"):
        MeshMotion(c1=-1.0)
    with pytest.raises(ValueError, match="weight"):
        MeshMotion(weight=0.0)


def test_mesh_rows_exclude_every_beam_dof_and_the_walls():
    model = Model(bent_scene(fluid=True))
    rows, product = model.static_rows, model.product
    d = product.space.components[product.index["d"]]
    start = product.dof_range("d").start
    beam = {start + k for el in model.mesh.Elements(ng.VOL) if el.mat == "beam" for k in d.GetDofNrs(el)}
    fluid = {start + k for el in model.mesh.Elements(ng.VOL) if el.mat == "fluid" for k in d.GetDofNrs(el)}
    kept = {i for i in range(product.space.ndof) if rows[i]}
    free = product.space.FreeDofs()
    walls = {i for i in fluid - beam if not free[i]}
    # the walls' and top's d is Dirichlet data: solved on as mesh rows (the lift and relaxation after
    # a remesh solve on these rows alone), the walls moved
    assert len(walls) > 0
    assert kept == fluid - beam - walls
    assert len(beam & fluid) > 0  # the interface dofs exist and are left to the beam


def test_residual_vanishes_at_rest():
    """The undeformed tank at rest is an exact solution of every equation (stress-free mesh)."""
    model = Model(bent_scene(fluid=True))
    model.set_load(0.0)
    form = model.residual_form(FieldView(model.product))
    res = model.state.vec.CreateVector()
    form.Apply(model.state.vec, res)
    assert np.abs(res.FV().NumPy()).max() < 1e-12


def test_beam_bent_to_120_degrees_keeps_the_mesh_valid_and_does_not_feel_it():
    model, result = solved(bent_scene(fluid=True))
    dry, _ = solved(bent_scene(fluid=False))
    min_det = model.mesh_min_det()
    print(f"\n120 deg: min det {min_det:.4f}, Newton {result.iterations}, {model.product.space.ndof} dofs")
    assert min_det > 0.1  # the brief's bound; measured 0.527
    assert min_det < 0.9  # the mesh really follows the beam
    # the mesh equation is decoupled: the solid's answer is the dry beam's (measured 1e-12 mm)
    assert np.allclose(model.tip_displacement(), dry.tip_displacement(), rtol=0, atol=1e-8)
    # and the tip is near the arc's (the fixed clamp rotates the root; doc/design.md §3: ~1e-3 L)
    # the arc's centre-line tip, (1 - cos kL)/k and sin(kL)/k - L (kappa in 1/mm, L = 6 mm)
    k, length = ARC_120 * 1e-3, 6.0
    exact = np.array([(1 - math.cos(k * length)) / k, math.sin(k * length) / k - length])
    assert np.hypot(*(np.array(model.tip_displacement()) - exact)) < 0.01


@pytest.mark.slow
def test_stiffening_by_element_size_improves_the_mesh():
    """At 120 deg the inverse-area stiffening keeps min det 0.53, the plain Yeoh 0.07 (measured); at
    180 deg the stiffened mesh still holds (measured 0.41)."""
    stiff, _ = solved(bent_scene(fluid=True))
    plain, _ = solved(bent_scene(fluid=True, stiffening="none"))
    print(f"\nmin det 120 deg: stiffened {stiff.mesh_min_det():.4f}, plain {plain.mesh_min_det():.4f}")
    assert stiff.mesh_min_det() > plain.mesh_min_det() + 0.3
    half_turn, _ = solved(bent_scene(fluid=True, curvature=523.5988, steps=6))
    print(f"min det 180 deg stiffened {half_turn.mesh_min_det():.4f}")
    assert half_turn.mesh_min_det() > 0.3
