"""The water's fields carried onto a new mesh: sampled in the old mesh's curved, deformed geometry and
projected in L2 (used by :class:`ngslce.remesh.StateTransfer`).

The old water's fields are functions of the old reference position X; the material point sits at
x = X + d(X), with d of order k on each element, so an old element is a curved triangle. A point x of
the new water is found in the old mesh by Newton's method on the map itself,

    X_{m+1} = X_m - (I + grad d(X_m))^{-1} (X_m + d(X_m) - x),        |X + d(X) - x| < 1e-9 mm,

started from the point's position in a copy of the old mesh straightened at its current vertices (an
O(h^2 |grad^2 d|) guess). Its fields are then those of the old mesh at X. The new water's fields are the
L2 projection of these values,

    find u_h in V_h(water):  int_water u_h . w dx = int_water u_old(X(x)) . w dx  for all free w,

with the beam's and the interface's dofs fixed at their exact copies (ngslce.remesh) and the walls'
at their boundary data, the integrals taken at the points of an integration rule of order 2k (exact for
the mass matrix). The sample points are the new water's *current* positions, x_q + d_new(x_q): the new
mesh is straight-sided against the polygon of the beam's nodes and its d after the mesh relaxation
carries the curved beam's bulge off the chords.

Why: sampling on the straightened copy alone (until 2026-12-22) lost 2.2 % of the water's kinetic
energy and 11 % of its x-momentum at a remesh with min det 0.29, where two straightened triangles were
inverted, and moved the following large cycles by +4 % in frequency (doc/accuracy_cost.md).
"""

from __future__ import annotations

import logging

import numpy as np
import ngsolve as ng
from ngsolve.comp import IntegrationRuleSpace

from .geometry.regions import BEAM, FLUID

log = logging.getLogger(__name__)

#: mm: the located point's residual |X + d(X) - x| (1 pm; the fluid elements are >= 0.1 mm)
LOCATE_TOLERANCE = 1e-9
#: Newton iterations allowed per point; from the straightened guess it takes 2-4
LOCATE_ITERATIONS = 12


def field_dim(request) -> int:
    """Components of a requested field: 2 for vector-h1, 1 for h1."""
    return 2 if request.kind == "vector-h1" else 1


def evaluate_at(cf, points, dim: int) -> np.ndarray:
    """``cf`` at an array of mesh points, shape (n, dim) (zeros for no points)."""
    if len(points) == 0:
        return np.zeros((0, dim))
    return np.asarray(cf(points)).reshape(len(points), dim)


class CurvedSampler:
    """Old fields at current positions, located in the old mesh's deformed geometry.

    Parameters
    ----------
    old : Model
        The model before the remesh (its mesh, product space and state: d in mm).
    guess : callable
        positions (n, 2) in mm -> reference positions (n, 2) in mm on the old mesh, a first guess
        (ngslce.remesh: the straightened copy's).
    """

    def __init__(self, old, guess):
        self.old = old
        self.guess = guess

    def locate(self, x: np.ndarray):
        """The old mesh's points at current positions ``x`` (n, 2, mm): (mesh points, located) where
        ``located[i]`` says Newton reached the tolerance inside the old mesh."""
        mesh = self.old.mesh
        d = self.old.product.component(self.old.state, "d")
        grad_d = ng.Grad(d)
        X = np.array(self.guess(x), dtype=float)
        located = np.zeros(len(x), dtype=bool)
        active = np.arange(len(x))
        for _ in range(LOCATE_ITERATIONS):
            points = mesh(X[active, 0], X[active, 1])
            inside = points["nr"] >= 0
            # a point that left the old mesh (a wall's round-off, an inverted corner) stays at its last X
            active, points = active[inside], points[inside]
            residual = X[active] + evaluate_at(d, points, 2) - x[active]
            done = np.linalg.norm(residual, axis=1) < LOCATE_TOLERANCE
            located[active[done]] = True
            active, points, residual = active[~done], points[~done], residual[~done]
            if len(active) == 0:
                break
            F = np.eye(2) + evaluate_at(grad_d, points, 4).reshape(-1, 2, 2)
            X[active] -= np.linalg.solve(F, residual[:, :, None])[:, :, 0]
        return mesh(X[:, 0], X[:, 1]), located


class WaterProjection:
    """L2 projection of sampled values onto a new model's water dofs (see module doc).

    Parameters
    ----------
    new : Model
        The remeshed model.
    fields : dict
        name -> FieldRequest of the water's fields.
    fixed : ndarray of int
        Dofs of the product space not projected (the beam's copies, Dirichlet dofs).
    """

    def __init__(self, new, fields: dict, fixed: np.ndarray):
        self.new, self.fields = new, fields
        product, mesh = new.product, new.mesh
        order = max(req.order for req in fields.values())
        self.points_space = IntegrationRuleSpace(mesh, order=2 * order, dim=2)
        # one scalar space per value component: a dim=2 rule space's function, used as a
        # CoefficientFunction in a form, did not give its values back (NGSolve 6.2.2608; measured: an L2
        # projection 0.38 off where the scalar ones give 9e-6)
        self.value_space = IntegrationRuleSpace(mesh, order=2 * order)
        rules = self.points_space.GetIntegrationRules()
        self.dx = ng.dx(FLUID, intrules=rules)
        # the integration points of the water's elements: their numbers in the rule spaces (one dof
        # per point, dim values each)
        fluid = [el for el in mesh.Elements(ng.VOL) if el.mat == FLUID]
        self.point_dofs = np.array([i for el in fluid for i in self.points_space.GetDofNrs(el)])
        trial, test = product.space.TnT()
        mass = ng.BilinearForm(product.space, symmetric=True)
        for name in fields:
            i = product.index[name]
            mass += ng.InnerProduct(trial[i], test[i]) * self.dx
        mass.Assemble()
        self.mass = mass
        free = np.zeros(product.space.ndof, dtype=bool)
        for name in fields:
            r = product.dof_range(name)
            free[r.start:r.stop] = True
        free[np.asarray(fixed, dtype=int)] = False
        self.free = np.flatnonzero(free)
        self.inverse = mass.mat.Inverse(ng.BitArray(free.tolist()), inverse="sparsecholesky")

    def points(self, displacement) -> np.ndarray:
        """The current positions (n, 2, mm) of the water's integration points: x_q + d_new(x_q)."""
        g = ng.GridFunction(self.points_space)
        g.Interpolate(ng.CF((ng.x, ng.y)) + displacement)
        return g.vec.FV().NumPy().reshape(-1, 2)[self.point_dofs].copy()

    def project(self, values: dict, fixed_values: np.ndarray) -> np.ndarray:
        """The new vector: ``fixed_values`` (numpy, full length) at the fixed dofs, the L2 projection of
        ``values`` (name -> (n, dim) at :meth:`points`) at the free ones."""
        product = self.new.product
        rhs = ng.LinearForm(product.space)
        test = product.space.TestFunction()
        for name, array in values.items():
            parts = []
            for c in range(field_dim(self.fields[name])):
                g = ng.GridFunction(self.value_space)
                g.vec.FV().NumPy()[self.point_dofs] = array[:, c]
                parts.append(g)
            value = ng.CF(tuple(parts)) if len(parts) > 1 else parts[0]
            rhs += ng.InnerProduct(value, test[product.index[name]]) * self.dx
        rhs.Assemble()
        u = ng.GridFunction(product.space)
        out = np.array(fixed_values, dtype=float)
        out[self.free] = 0.0
        u.vec.FV().NumPy()[:] = out
        r = rhs.vec.CreateVector()
        r.data = rhs.vec - self.mass.mat * u.vec
        u.vec.data += self.inverse * r
        return u.vec.FV().NumPy().copy()


def in_beam(points, mesh) -> np.ndarray:
    """Which of the located mesh points lie in a beam element."""
    beam = np.array([el.mat == BEAM for el in mesh.Elements(ng.VOL)])
    nr = points["nr"]
    return (nr >= 0) & beam[np.maximum(nr, 0)]
