"""Meshing the water anew around the current beam, and carrying the state over (issue 5, item 3).

When the ALE map degrades (min det of I + grad d over the fluid below ``mesh_motion.remesh_min_det``),
the simulation takes the beam's grid nodes to their current positions, meshes the tank minus the current
beam polygon with Netgen (:func:`ngslce.geometry.tank.fluid_netgen_mesh_around`) and merges the two as
at the start. The new computational reference is the current configuration: d restarts from zero in the
water, and the beam's material configuration is carried by a :class:`~ngslce.frame.MaterialFrame`.

State transfer, field by field:

* **beam** (d, v, p, T, every dof of the beam's elements, interface dofs included) — *exact*: the beam
  keeps its connectivity and node numbering, every beam element is straight-sided in both meshes and
  its fields are the same polynomials of the element's local coordinates, so the dofs are copied
  element by element. The displacement is then re-based on the new reference, d_new = d_old + x_old -
  x_new, whose bilinear part is the vertex values: the vertex dofs of d become 0 and the high-order dofs
  keep the curvature of the current beam.
* **water** (v, its rate, the mesh velocity, pf) — sampled in the old mesh's curved, deformed
  geometry (each new point located by Newton's method on X + d(X) = x, from its place in a copy of the
  old mesh straightened at its current vertices) and projected in L2 onto the new water, the beam's and
  the interface's dofs fixed (:mod:`ngslce.water_transfer`). The water's d is the new mesh's relaxed
  one (:func:`relax_mesh`), solved before the water is sampled so that the sample points are the new
  water's current positions.

Every remesh is recorded by the caller (time, quality before and after, sizes) in the results.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass

import numpy as np
import ngsolve as ng
from netgen.meshing import FaceDescriptor
from netgen.meshing import Mesh as NetgenMesh

from . import units
from .fields import build_space
from .frame import MaterialFrame
from .water_transfer import CurvedSampler, WaterProjection, evaluate_at, field_dim, in_beam
from .geometry.regions import BEAM, FLUID
from .geometry.tank import fluid_netgen_mesh_around, merge_beam_and_fluid

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Remeshed:
    """What :class:`~ngslce.simulation.Model` needs to build itself on a new mesh."""

    mesh: ng.Mesh
    grid: object
    frame: MaterialFrame
    count: int
    arrays: dict


def vertex_displacements(model) -> np.ndarray:
    """d at every mesh vertex (mm), shape (nv, 2): the H1 vertex dofs are the nodal values."""
    d = model.displacement()
    out = np.empty((model.mesh.nv, 2))
    for c in range(2):
        comp = d.components[c]
        dofs = [comp.space.GetDofNrs(ng.NodeId(ng.VERTEX, i))[0] for i in range(model.mesh.nv)]
        out[:, c] = comp.vec.FV().NumPy()[dofs]
    return out


def vertex_positions(mesh) -> np.ndarray:
    """Reference coordinates (mm) of the mesh's vertices, shape (nv, 2)."""
    return np.array([mesh[ng.NodeId(ng.VERTEX, i)].point for i in range(mesh.nv)])


def mesh_arrays(ngmesh: NetgenMesh) -> dict:
    """Points, volume elements (by material) and boundary segments (by name) of a 2D Netgen mesh."""
    points = np.array([[p[0], p[1]] for p in ngmesh.Points()])
    volumes: dict[str, list] = {}
    for el in ngmesh.Elements2D():
        material = ngmesh.GetMaterial(el.index)
        if volumes and material in volumes and material != list(volumes)[-1]:
            raise ValueError("mesh_arrays: the elements of each material must be contiguous (beam first)")
        volumes.setdefault(material, []).append([v.nr - 1 for v in el.vertices])
    segments: dict[str, list] = {}
    for seg in ngmesh.Elements1D():
        segments.setdefault(ngmesh.GetBCName(seg.index - 1), []).append([v.nr - 1 for v in seg.vertices])
    return {"points": points, "volumes": {k: np.array(v) for k, v in volumes.items()},
            "segments": {k: np.array(v) for k, v in segments.items()}}


def mesh_from_arrays(arrays: dict, points=None) -> NetgenMesh:
    """The 2D Netgen mesh of :func:`mesh_arrays` (optionally with its points moved): same numbering."""
    pts = arrays["points"] if points is None else np.asarray(points, float)
    ngmesh = NetgenMesh(dim=2)
    ngmesh.AddPoints(np.column_stack([pts, np.zeros(len(pts))]))
    for index, (material, elements) in enumerate(arrays["volumes"].items(), start=1):
        ngmesh.Add(FaceDescriptor(surfnr=index, domin=index, bc=index))
        ngmesh.SetMaterial(index, material)
        ngmesh.AddElements(dim=2, index=index, data=np.asarray(elements, dtype=np.int32), base=0)
    for index, (name, segs) in enumerate(arrays["segments"].items(), start=1):
        ngmesh.SetBCName(index - 1, name)
        ngmesh.AddElements(dim=1, index=index, data=np.asarray(segs, dtype=np.int32), base=0)
    return ngmesh


def new_mesh_around_current_beam(model) -> Remeshed:
    """The beam's grid at its current node positions, merged with a new fluid mesh (internal units)."""
    scene, grid = model.scene, model.grid
    current = model.frame.node_positions + vertex_displacements(model)[: len(grid.points())]
    mm = lambda v: units.to_internal(v, "length")  # noqa: E731
    g, m = scene.geometry, scene.mesh
    fluid = fluid_netgen_mesh_around(mm(g.tank_width), mm(g.tank_height), current[grid.outline()],
                                     mm(m.fluid_h_beam), mm(m.fluid_h_max), m.fluid_grading)
    merged = merge_beam_and_fluid(grid, fluid, beam_points=current)
    mesh = ng.Mesh(merged)
    return Remeshed(mesh, grid, MaterialFrame(mesh, grid, current), model.remesh_count + 1, mesh_arrays(merged))


class StateTransfer:
    """Carries vectors of an old model's product space over to a remeshed model's (see module doc)."""

    def __init__(self, old, new):
        if old.scene.solid.clamp == "exact-arc":
            raise ValueError("remeshing: solid.clamp = 'exact-arc' prescribes the arc on the material "
                             "clamp and is not supported across a remesh; use the physical clamp")
        self.old, self.new = old, new
        n_beam = (len(old.grid.x1) - 1) * (len(old.grid.x2) - 1)
        self.old_idx, self.new_idx = [], []
        for name, req in new.product.requests.items():
            if BEAM not in req.regions:
                continue
            o_space = old.product.space.components[old.product.index[name]]
            n_space = new.product.space.components[new.product.index[name]]
            o_off, n_off = old.product.dof_range(name).start, new.product.dof_range(name).start
            for k in range(n_beam):
                o = o_space.GetDofNrs(ng.ElementId(ng.VOL, k))
                n = n_space.GetDofNrs(ng.ElementId(ng.VOL, k))
                if len(o) != len(n):
                    raise RuntimeError(f"remeshing: beam element {k} has {len(o)} dofs of {name} before and "
                                       f"{len(n)} after")
                self.old_idx.extend(o_off + i for i in o)
                self.new_idx.extend(n_off + i for i in n)
        self.old_idx, self.new_idx = np.array(self.old_idx), np.array(self.new_idx)
        self.fixed_water = np.setdiff1d(new.product.fixed_dofs(), self.new_idx)
        # the displacement's vertex dofs on the beam's nodes (re-based to 0 on the new reference)
        d = new.product.space.components[new.product.index["d"]]
        start = new.product.dof_range("d").start
        self.beam_vertex_d = np.array([start + i for v in range(len(old.grid.points()))
                                       for i in d.GetDofNrs(ng.NodeId(ng.VERTEX, v))])
        # the old mesh with its vertices at their current positions, and the old space on it: where the
        # Newton location of a sample point starts (and its fallback, which is logged)
        moved = vertex_positions(old.mesh) + vertex_displacements(old)
        arrays = old.mesh_arrays if old.mesh_arrays is not None else mesh_arrays(old.mesh.ngmesh)
        inverted = _inverted_triangles(arrays, moved)
        if inverted:
            log.info("remeshing: %d triangles of the old mesh are inverted when straightened at the current "
                     "positions (the sample points are located on the curved mesh)", inverted)
        self.moved_mesh = ng.Mesh(mesh_from_arrays(arrays, moved))
        self.moved_product = build_space(self.moved_mesh, list(old.product.requests.values()))
        same = self.moved_product.space.ndof == old.product.space.ndof and all(
            self.moved_product.space.GetDofNrs(el) == old.product.space.GetDofNrs(ng.ElementId(ng.VOL, el.nr))
            for el in self.moved_mesh.Elements(ng.VOL))
        if not same:
            raise RuntimeError("remeshing: the moved copy of the old mesh numbers its dofs differently")
        self.reference = []  # the old reference coordinates as P1 functions on the straightened copy
        for c in range(2):
            g = ng.GridFunction(ng.H1(self.moved_mesh, order=1))
            g.vec.FV().NumPy()[:] = vertex_positions(old.mesh)[:, c]
            self.reference.append(g)
        self.water = {name: req for name, req in new.product.requests.items() if FLUID in req.regions}
        fixed = np.union1d(self.new_idx, new.product.fixed_dofs())
        self.projection = WaterProjection(new, self.water, fixed) if self.water else None
        self.sampler = CurvedSampler(old, self._straightened_guess)
        self.placed = None

    def _straightened_guess(self, x: np.ndarray) -> np.ndarray:
        """Old reference positions (mm) of current positions ``x``, on the straightened copy (x itself
        outside it)."""
        points = self.moved_mesh(x[:, 0], x[:, 1])
        inside = points["nr"] >= 0
        out = np.array(x, dtype=float)
        for c in range(2):
            out[inside, c] = evaluate_at(self.reference[c], points[inside], 1)[:, 0]
        return out

    def place_water(self) -> None:
        """Locate the new water's sample points (at its current positions, x + d_new with the new model's
        d as it is now, i.e. relaxed) in the old mesh; :meth:`__call__` needs this first."""
        if self.projection is None:
            return
        d_new = self.new.product.component(self.new.state, "d")
        x = self.projection.points(d_new)
        points, located = self.sampler.locate(x)
        straight = self.moved_mesh(x[:, 0], x[:, 1])
        beam = in_beam(points, self.old.mesh)
        lost = int(np.sum(~located))
        if lost:
            log.warning("remeshing: %d of %d sample points of the water were not located on the old curved mesh; "
                        "they take the straightened copy's values", lost, len(x))
        self.placed = (points, straight, located, beam)
        self.relaxed = self.new.state.vec.FV().NumPy().copy()
        r = self.new.product.dof_range("d")
        self.water_d = np.setdiff1d(np.arange(r.start, r.stop), np.union1d(self.new_idx, self.fixed_water))

    def beam_copy(self, old_vec, kind: str) -> np.ndarray:
        """A new-space vector holding the beam's (and the interface's) dofs exactly, zeros elsewhere."""
        data = np.zeros(self.new.product.space.ndof)
        data[self.new_idx] = old_vec.FV().NumPy()[self.old_idx]
        if kind == "state":
            data[self.beam_vertex_d] = 0.0  # d_new = d_old + x_old - x_new vanishes at the nodes
        return data

    def __call__(self, old_vec, kind: str):
        """A new-space vector (numpy) from an old one (BaseVector); kind "state" (d re-based; the water's
        d the relaxed one of :meth:`place_water`) or "rate"."""
        # the water's Dirichlet dofs (tank walls and top) hold no projected value: their boundary data
        # are homogeneous, or written by the model's set_time (an inflow) -- a projected rate there
        # would drift the walls (see TransientSolver._predict)
        data = self.beam_copy(old_vec, kind)
        if self.projection is None:
            return data
        if self.placed is None:
            raise RuntimeError("StateTransfer: place_water() locates the water's sample points first")
        points, straight, located, beam = self.placed
        old_gf = ng.GridFunction(self.old.product.space)
        old_gf.vec.data = old_vec
        moved_gf = ng.GridFunction(self.moved_product.space)
        moved_gf.vec.data = old_vec
        values = {}
        for name, req in self.water.items():
            dim = field_dim(req)
            # a field of the water alone (pf) is not defined where a point fell into the old beam (the
            # curved beam's bulge off the new polygon): the straightened copy's water is sampled there
            fallback = ~located | (beam & (BEAM not in req.regions))
            array = np.zeros((len(located), dim))
            array[~fallback] = evaluate_at(self.old.product.component(old_gf, name), points[~fallback], dim)
            spare = fallback & (straight["nr"] >= 0)
            array[spare] = evaluate_at(self.moved_product.component(moved_gf, name), straight[spare], dim)
            values[name] = array
        data = self.projection.project(values, data)
        if kind == "state":
            data[self.water_d] = self.relaxed[self.water_d]
        return data


def _inverted_triangles(arrays: dict, points: np.ndarray) -> int:
    """How many triangles of a mesh's arrays have non-positive area at ``points``."""
    count = 0
    for elements in arrays["volumes"].values():
        el = np.asarray(elements)
        if el.shape[1] != 3:
            continue
        a, b, c = points[el[:, 0]], points[el[:, 1]], points[el[:, 2]]
        area = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
        count += int(np.sum(area <= 0))
    return count


def lift_mesh(model) -> None:
    """Start the water's interior d from the harmonic extension of the interface's, in place.

    The new water is meshed against the straight-sided polygon of the beam's nodes, while the interface's
    d carries the bulge of the curved beam edges off their chords (up to l^2 / 8R for an edge of length
    l at curvature radius R). With d = 0 inside, that bulge falls on the first layer of triangles alone
    and can invert one (a sliver beside a long edge: the 15 mm beam at 170 deg on 8 elements along,
    min det -1.3), where the Yeoh energy (J^(-2/3)) is NaN and the relaxation cannot start. The
    stiffened vector Laplacian, int_fluid s grad d : grad w = 0 for the interior dofs with the interface
    values given (s the mesh motion's stiffening), spreads it over the layers instead.
    """
    from .fields import FieldView

    view = FieldView(model.product)
    u, w = view.trial("d"), view.test("d")
    s = model.mesh_motion.stiffness(model.mesh)
    form = ng.BilinearForm(model.product.space, symmetric=True)
    form += s * ng.InnerProduct(ng.Grad(u), ng.Grad(w)) * ng.dx(FLUID)
    form.Assemble()
    rhs = model.state.vec.CreateVector()
    rhs.data = -1.0 * (form.mat * model.state.vec)
    model.state.vec.data += form.mat.Inverse(model.static_rows, inverse=model.solver_name) * rhs


def relax_mesh(model) -> int:
    """Solve the mesh equation for the water's interior d, everything else fixed, from
    :func:`lift_mesh`; returns its Newton iterations. After a transfer the water's d is 0 but the
    interface carries the beam's curvature: the carried state satisfies the mesh equation only after
    this (else the first step's d jumps by a dt-independent amount, which the step-size control would
    read as a local error)."""
    from .fields import FieldView
    from .newton import NewtonSolver

    lift_mesh(model)
    scene = model.scene
    newton = NewtonSolver(model.residual_form(FieldView(model.product)), model.product, model.solver_name,
                          scene.solver.newton_tolerance, scene.solver.max_iterations, reuse_jacobian=False,
                          freedofs=model.static_rows)
    return newton.solve(model.state, label="mesh relaxation after a remesh").iterations


def remesh_model(model):
    """A new :class:`~ngslce.simulation.Model` on a fresh mesh around the current beam, its state
    transferred; returns (new model, the transfer for further vectors, seconds taken)."""
    from .simulation import Model

    t0 = time.perf_counter()
    new = Model(model.scene, remeshed=new_mesh_around_current_beam(model))
    transfer = StateTransfer(model, new)
    # the mesh equation first (it involves d alone), so that the water is sampled at its current positions
    new.state.vec.FV().NumPy()[:] = transfer.beam_copy(model.state.vec, "state")
    relax_mesh(new)
    transfer.place_water()
    new.state.vec.FV().NumPy()[:] = transfer(model.state.vec, "state")
    new.update_shadow()
    seconds = time.perf_counter() - t0
    log.info("remesh %d: %d elements, %d dofs, min det %.3f (%.2f s)", new.remesh_count, new.mesh.ne,
             new.product.space.ndof, new.mesh_min_det(), seconds)
    return new, transfer, seconds


def checkpoint_data(model) -> dict:
    """What a checkpoint needs to rebuild a remeshed model's mesh and frame (empty before a remesh)."""
    if model.remesh_count == 0:
        return {}
    arrays = model.mesh_arrays
    data = {"remesh_count": model.remesh_count, "mesh_points": arrays["points"],
            "frame_node_positions": model.frame.node_positions}
    data.update({f"mesh_volume_{name}": el for name, el in arrays["volumes"].items()})
    data.update({f"mesh_segment_{name}": seg for name, seg in arrays["segments"].items()})
    return data


def remeshed_from_checkpoint(scene, data: dict) -> Remeshed | None:
    """The mesh and frame a checkpoint was written on (None if the run had not remeshed)."""
    if int(data.get("remesh_count", 0)) == 0:
        return None
    from .geometry import scene_beam_grid

    arrays = {"points": np.asarray(data["mesh_points"]),
              "volumes": {k[len("mesh_volume_"):]: np.asarray(v) for k, v in data.items()
                          if k.startswith("mesh_volume_")},
              "segments": {k[len("mesh_segment_"):]: np.asarray(v) for k, v in data.items()
                           if k.startswith("mesh_segment_")}}
    # the beam first (its elements and nodes lead the mesh, as merge_beam_and_fluid builds it)
    arrays["volumes"] = dict(sorted(arrays["volumes"].items(), key=lambda kv: kv[0] != BEAM))
    grid = scene_beam_grid(scene)
    mesh = ng.Mesh(mesh_from_arrays(arrays))
    frame = MaterialFrame(mesh, grid, np.asarray(data["frame_node_positions"]))
    return Remeshed(mesh, grid, frame, int(data["remesh_count"]), arrays)
