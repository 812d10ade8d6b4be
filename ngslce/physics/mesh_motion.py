r"""Yeoh smoothing of the fluid mesh displacement (paper eq. 18-19), decoupled from the solid.

The fluid's ALE map :math:`\mathbf x = \mathbf X + \mathbf d(\mathbf X)` (eq. 18) follows the beam at the
interface and vanishes on the tank walls and top; inside the fluid it minimises the Yeoh energy (eq. 19)

.. math::

    W_m = \frac12\int_{\Omega_m} s(\mathbf X)\,\big[C_1 (\bar I_1 - 3) + C_2 (\bar I_1 - 3)^2
          + C_3 (\bar I_1 - 3)^3 + \kappa (J - 1)^2\big]\,dX,

with :math:`\mathbf F = \mathbf I + \nabla\mathbf d`, :math:`J = \det\mathbf F` and the isochoric first
invariant of the plane-strain deformation :math:`\bar I_1 = J^{-2/3}(\operatorname{tr}\mathbf F^T\mathbf F
+ 1)`. The isochoric invariant makes the reference configuration stress free element by element
(with the plain :math:`I_1` the piecewise-constant stiffening s below would move the mesh at rest). Its
first variation, for all test functions :math:`\boldsymbol\psi` that vanish on the fluid's boundary,

.. math::

    \int_{\Omega_m} s\,\mathbf P_m:\nabla\boldsymbol\psi\,dX = 0, \qquad
    \mathbf P_m = \tfrac12 (C_1 + 2 C_2 A + 3 C_3 A^2)\,J^{-2/3}\big(2\mathbf F
                  - \tfrac23 (\operatorname{tr}\mathbf C + 1)\mathbf F^{-T}\big) + \kappa (J - 1)\,
                  \operatorname{cof}\mathbf F, \quad A = \bar I_1 - 3,

is imposed at :math:`t_{n+1}` (the mesh has no dynamics of its own). Defaults C1 = 1, C2 = 100, C3 = 0
(§2.6). Stiffening (scene ``stiffening = "inverse-area"``): s = A_max / A_e per element, so the small
elements next to the beam resist distortion and the large ones far away take it up (doc/design.md §3:
unstiffened Yeoh inverts near 75 deg of beam bending, stiffened holds to ~155 deg for L = 6 mm, on a
mesh with h = 0.06 mm at the beam; measured here on the default tank mesh, the 6 mm beam bent statically
into the stress-free arc: min det 0.53 stiffened against 0.07 plain at 120 deg, 0.41 stiffened at 180).

Decoupling. The displacement d is one continuous field over beam and fluid (the solid's displacement in
the beam, the mesh's in the fluid). The mesh equation is tested only with the test functions of the
fluid's *interior* d dofs (:class:`DecoupledForm` drops its rows at the interface dofs): the interface
dofs are set by the beam alone (its kinematics d_t = v), and the mesh equation never pushes on the solid.
This is exact, unlike a tiny weight on a mesh equation tested with every d test function (doc/design.md §3:
a weight of 1e-6 mu_s changed the tip motion 4x; only <= 1e-12 was harmless, leaving the mesh rows at the
round-off level of the residual, so that Newton's stopping test no longer sees them). The weight of the
decoupled equation therefore changes nothing but the scaling of its rows (tested: the answer does not
depend on it).
"""

from __future__ import annotations

import numpy as np
import ngsolve as ng

from ..materials import cofactor
from ..fields import FieldRequest, FieldView
from ..geometry.regions import BEAM, FLUID, TOP, WALL

STIFFENING = ("none", "inverse-area")

#: Weight of the mesh equation relative to the solid's shear modulus. Decoupled, it only scales the mesh
#: rows; what it must avoid is that they dominate the residual norm that Newton's line search and
#: stopping test use. Measured on the tank (45 deg in one static step, s up to A_max/A_min ~ 1e2-1e4):
#: weight 0.6 mu_s: Newton fails already at 11 deg (the line search follows the mesh rows); 6e-3 to
#: 6e-10 mu_s: the same tip to 1e-12, 6-8 iterations; 6e-10 mu_s leaves the mesh under-converged (min det
#: off by 5e-8, the mesh rows having fallen below the stopping test). 1e-4 sits in the middle.
RELATIVE_WEIGHT = 1e-4


class MeshMotion:
    """The mesh equation of the fluid's ALE displacement.

    Parameters
    ----------
    c1, c2, c3 : float
        Yeoh constants (dimensionless; relative to ``weight``), >= 0 with c1 + c2 + c3 > 0.
    bulk : float
        Artificial bulk modulus kappa (relative to ``weight``), >= 0.
    stiffening : {"none", "inverse-area"}
        Element-size scaling s of the energy.
    order : int
        Polynomial order of d in the fluid (the fluid velocity's order).
    region : str
        The fluid's volume region.
    fixed : sequence of str
        Boundaries where the mesh does not move (tank walls and top).
    weight : float
        Scale of the mesh equation (MPa). It only scales the mesh rows (decoupled), so it does not
        change the answer.
    scale : float
        Characteristic displacement (mm) for step-size control.
    """

    displacement = "d"
    #: Extra quadrature order of the Yeoh energy (not a polynomial: J^-2/3, 1/area). Only the mesh's
    #: quality depends on it, not the answer: audited by studies/benchmarks/integration_orders.py
    bonus_intorder = 2

    def __init__(self, c1: float = 1.0, c2: float = 100.0, c3: float = 0.0, bulk: float = 1.0,
                 stiffening: str = "inverse-area", order: int = 2, region: str = FLUID,
                 fixed=(WALL, TOP), weight: float = 1.0, scale: float = 1.0):
        if stiffening not in STIFFENING:
            raise ValueError(f"mesh_motion stiffening: unknown {stiffening!r}; choose one of "
                             f"{', '.join(STIFFENING)}")
        if min(c1, c2, c3, bulk) < 0 or c1 + c2 + c3 <= 0:
            raise ValueError(f"mesh_motion: need C1, C2, C3, kappa >= 0 and C1 + C2 + C3 > 0, got "
                             f"{c1!r}, {c2!r}, {c3!r}, {bulk!r}")
        if not weight > 0:
            raise ValueError(f"mesh_motion weight must be > 0, got {weight!r}")
        fixed = (fixed,) if isinstance(fixed, str) else tuple(fixed)
        self.c, self.bulk, self.stiffening = (float(c1), float(c2), float(c3)), float(bulk), stiffening
        self.order, self.region, self.fixed = int(order), region, fixed
        self.weight, self.scale = ng.Parameter(float(weight)), float(scale)
        self._stiffness = None

    @classmethod
    def from_scene(cls, scene, reference_stress: float, scale: float = 1.0) -> "MeshMotion":
        """The scene's [mesh_motion]; ``reference_stress`` (MPa, the solid's shear modulus) sets the
        weight to :data:`RELATIVE_WEIGHT` times it."""
        m = scene.mesh_motion
        return cls(m.c1, m.c2, m.c3, m.bulk, m.stiffening, order=scene.mesh.fluid_order,
                   weight=RELATIVE_WEIGHT * reference_stress, scale=scale)

    def requests(self) -> list[FieldRequest]:
        """d on the fluid, fixed on the tank's walls (second order in time: it is the solid's d)."""
        return [FieldRequest(self.displacement, "vector-h1", self.order, (self.region,), self.fixed, 2,
                             self.scale)]

    def stiffness(self, mesh: ng.Mesh):
        """s per fluid element: A_max / A_e ("inverse-area") or 1 (piecewise constant)."""
        if self.stiffening == "none":
            return ng.CoefficientFunction(1.0)
        if self._stiffness is None or self._stiffness.space.mesh is not mesh:
            space = ng.L2(mesh, order=0, definedon=mesh.Materials(self.region))
            gf = ng.GridFunction(space)
            areas = np.asarray(ng.Integrate(ng.CoefficientFunction(1.0), mesh, element_wise=True))
            fluid = [el for el in mesh.Elements(ng.VOL) if el.mat == self.region]
            largest = max(areas[el.nr] for el in fluid)
            values = gf.vec.FV().NumPy()
            for el in fluid:
                values[space.GetDofNrs(el)[0]] = largest / areas[el.nr]
            self._stiffness = gf
        return self._stiffness

    def first_piola(self, grad_d):
        """P_m = dW/dF of the Yeoh energy density (without s and the weight)."""
        F = ng.Id(2) + grad_d
        J = ng.Det(F)
        cof = cofactor(F)
        trace = ng.InnerProduct(F, F) + 1  # tr C of the plane-strain deformation (out of plane: 1)
        iso = J ** (-2.0 / 3.0)  # NaN for J <= 0: an inverted element fails the residual evaluation
        A = iso * trace - 3
        c1, c2, c3 = self.c
        dW = 0.5 * (c1 + 2 * c2 * A + 3 * c3 * A * A)
        return dW * iso * (2 * F - (2.0 / 3.0) * trace / J * cof) + self.bulk * (J - 1) * cof

    def residual(self, view: FieldView):
        """The mesh equation at t_{n+1}, tested with test(d) on the fluid; to be used through
        :class:`DecoupledForm`, which keeps only its rows at the fluid's interior d dofs."""
        psi = view.test(self.displacement)
        s = self.stiffness(psi.space.mesh)
        P = self.first_piola(view.new_gradient(self.displacement))
        return self.weight * s * ng.InnerProduct(P, ng.Grad(psi)) * ng.dx(self.region, bonus_intorder=self.bonus_intorder)

    def mesh_dofs(self, product, solid_region: str = BEAM) -> ng.BitArray:
        """The free d dofs of the fluid's interior (not shared with a solid element, not on the tank's
        walls or top): the mesh equation's rows. The walls' d is Dirichlet data: with their dofs among
        these rows, the lift and relaxation after a remesh (ngslce.remesh), which solve on these rows
        alone, moved the walls."""
        space, comp = product.space, product.index[self.displacement]
        free = space.FreeDofs()
        offset = product.dof_range(self.displacement).start
        sub = space.components[comp]
        mask = ng.BitArray(space.ndof)
        mask.Clear()
        mesh = space.mesh
        solid = set()
        for el in mesh.Elements(ng.VOL):
            if el.mat == solid_region:
                solid.update(sub.GetDofNrs(el))
        for el in mesh.Elements(ng.VOL):
            if el.mat == self.region:
                for dof in sub.GetDofNrs(el):
                    if dof >= 0 and dof not in solid and free[offset + dof]:
                        mask.Set(offset + dof)
        return mask


class DecoupledForm:
    """R(u) = R_main(u) + M R_mesh(u): the mesh equation's residual restricted to its own rows.

    M keeps the rows in ``rows`` (the fluid's interior d dofs) and zeroes the others, so the interface
    d dofs carry the solid's equations only. Behaves like an ngsolve BilinearForm for Newton solvers
    (``Apply``, ``AssembleLinearization``, ``mat``, ``space``): the Jacobian is assembled into the main
    form's matrix, with the mesh form's entries added on the kept rows (the main form couples all dofs
    of the fluid elements, so its sparsity graph contains the mesh form's there; checked once).

    Parameters
    ----------
    space : ngsolve.FESpace
    main, mesh : ngsolve.comp.SumOfIntegrals
        The residuals of all other physics (they must include a fluid-region term), and the mesh
        equation.
    rows : ngsolve.BitArray
        The mesh equation's rows.
    """

    def __init__(self, space, main, mesh, rows):
        self.space = space
        self.main = ng.BilinearForm(space, symmetric=False)
        self.main += main
        self.mesh = ng.BilinearForm(space, symmetric=False)
        self.mesh += mesh
        self.rows = np.array([rows[i] for i in range(space.ndof)], dtype=bool)
        self._tmp = None
        self._map = None
        self.condense = False

    def __iadd__(self, integrals):
        self.main += integrals
        return self

    @property
    def mat(self):
        return self.main.mat

    def Apply(self, vec, out) -> None:  # noqa: N802 - the ngsolve BilinearForm interface
        self.main.Apply(vec, out)
        if self._tmp is None:
            self._tmp = vec.CreateVector()
        self.mesh.Apply(vec, self._tmp)
        out.FV().NumPy()[self.rows] += self._tmp.FV().NumPy()[self.rows]

    def AssembleLinearization(self, vec) -> None:  # noqa: N802
        self.main.AssembleLinearization(vec)
        self.mesh.AssembleLinearization(vec)
        if self._map is None:
            self._map = self._value_map()
        source, target = self._map
        self.main.mat.AsVector().FV().NumPy()[target] += self.mesh.mat.AsVector().FV().NumPy()[source]

    def _value_map(self):
        """Positions of the mesh form's kept entries in its own and in the main form's CSR values."""
        def keys(mat):
            _, cols, ptr = mat.CSR()
            ptr = np.asarray(ptr, dtype=np.int64)
            rows = np.repeat(np.arange(len(ptr) - 1), np.diff(ptr))
            return rows, rows * np.int64(mat.width) + np.asarray(cols, dtype=np.int64)

        rows_b, keys_b = keys(self.mesh.mat)
        _, keys_a = keys(self.main.mat)  # sorted: rows ascending, columns sorted within a row
        source = np.nonzero(self.rows[rows_b])[0]
        target = np.searchsorted(keys_a, keys_b[source])
        if np.any(target >= len(keys_a)) or not np.array_equal(keys_a[np.minimum(target, len(keys_a) - 1)],
                                                               keys_b[source]):
            raise RuntimeError("DecoupledForm: the main form's sparsity graph does not contain the mesh "
                               "equation's (the main form needs a term on the fluid region)")
        return source, target


class MeshQuality:
    """min det(I + grad d) over the integration points of the fluid elements (1: undeformed; <= 0:
    inverted).

    Parameters
    ----------
    mesh : ngsolve.Mesh
    displacement : ngsolve.GridFunction
        The ALE displacement (mm).
    order : int
        Integration order (default 2k + 2 for fluid order k = 2: the fluid forms' rule).
    region : str
        The fluid's volume region.
    """

    def __init__(self, mesh: ng.Mesh, displacement, order: int = 6, region: str = FLUID):
        types = {el.type for el in mesh.Elements(ng.VOL)}
        rules = {et: ng.IntegrationRule(et, order) for et in types}
        self.points = mesh.MapToAllElements(rules, ng.VOL)
        J = ng.Det(ng.Id(2) + ng.Grad(displacement))
        self.cf = mesh.MaterialCF({region: J}, default=np.inf)

    def __call__(self) -> float:
        return float(np.min(self.cf(self.points)))
