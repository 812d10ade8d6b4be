r"""Incompressible Newtonian flow on the moving (ALE) fluid domain (paper eq. 15-17, 21).

In the current fluid domain :math:`\Omega_f(t)` the fluid obeys (eq. 15; eq. 21 without convection)

.. math::

    \rho_f\,(\partial_t\mathbf v|_{\mathbf X} + \nabla_x\mathbf v\,(\mathbf v-\mathbf w))
        = \nabla_x\cdot\boldsymbol\sigma, \qquad \nabla_x\cdot\mathbf v = 0, \qquad
    \boldsymbol\sigma = 2\eta\,\operatorname{sym}\nabla_x\mathbf v - p_f\,\mathbf I,

with the mesh velocity :math:`\mathbf w = \partial_t\mathbf d`. Stokes (``model = "stokes"``) drops the
convection but keeps the mesh's share of the ALE rate, :math:`\rho_f(\partial_t\mathbf v|_{\mathbf X} -
\nabla_x\mathbf v\,\mathbf w)`: that is :math:`\rho_f\,\partial_t\mathbf v` at fixed x. Without it
(ngslce before 2026-12-22) the inertia followed the mesh points, and the flow depended on how the
mesh moved: a remesh, which changes that motion, moved the large cycles of the Fig. 5 scene by +4 %
in frequency, and the manufactured solution on a moving mesh (tests/test_fluid_mms.py) did not
converge at all (rates -0.07 / -0.01 / 0.01). The paper writes the stress as
:math:`\eta\operatorname{sym}\nabla\mathbf v - p_f\mathbf I`; we read it as the standard Newtonian law
above (factor 2 on the symmetric gradient), which is what COMSOL's laminar-flow interface implements.
The interface traction on the beam, eq. (17), is :math:`-\boldsymbol\sigma\mathbf n_b` with this
:math:`\boldsymbol\sigma`. ``model = "stokes"`` drops the convective term (eq. 21, the paper's model);
``"navier-stokes"`` keeps it, relative to the mesh velocity.

Skew-symmetric convection (``convection = "skew-symmetric"``, the default for Navier-Stokes): Temam's
term :math:`\tfrac12\rho_f(\nabla_x\cdot\mathbf v)\,\mathbf v\cdot\boldsymbol\varphi` is added to the
momentum balance. It vanishes for the exact, divergence-free solution, but Taylor-Hood velocities are
divergence-free only weakly: without it the convective term, tested with v itself, leaves the energy
source :math:`-\tfrac12\int\rho_f(\nabla_x\cdot\mathbf v)|\mathbf v|^2` (the mesh velocity's part
cancels against the moving domain's, by Reynolds' transport theorem); with it the term does no work
inside the fluid and the kinetic energy can only grow through the boundaries (the outlet's backflow
term closes that). Measured: the 100 Hz stroke of a stiff beam to +-170 deg (doc/hard_cases.md) blows
up 17 ms in with ``"convective"`` (tip 22.9 m/s, steps below dt_min), and runs past 30 ms with
``"skew-symmetric"`` (tip below 1.1 m/s).

Everything is written on the reference (undeformed) fluid domain, pulled back by the ALE map
:math:`\mathbf x = \mathbf X + \mathbf d(\mathbf X)`: :math:`\mathbf F = \mathbf I + \nabla\mathbf d`,
:math:`J = \det\mathbf F`, :math:`\nabla_x\mathbf v = \nabla\mathbf v\,\mathbf F^{-1}`. For all test
functions :math:`(\boldsymbol\varphi, q)`

.. math::

    \int_{\Omega_0} J\,\rho_f(\dot{\mathbf v} + \nabla_x\mathbf v(\mathbf v-\mathbf w)
      + \tfrac12(\nabla_x\cdot\mathbf v)\,\mathbf v)\cdot\boldsymbol\varphi
      + J\,\boldsymbol\sigma:\nabla\boldsymbol\varphi\,\mathbf F^{-1}
      \;-\; \int_{\Omega_0} J\,\operatorname{tr}(\nabla\mathbf v\,\mathbf F^{-1})\,q
      \;-\; \int_{\Gamma_{out}} \tfrac12\rho_f\min((\mathbf v-\mathbf w)\cdot\mathbf n\,\tfrac{da}{dA}, 0)
            \,\mathbf v\cdot\boldsymbol\varphi \;=\; 0 .

The constraint carries a minus sign so that the Stokes Jacobian is a symmetric saddle point (as in
:mod:`ngslce.physics.elasticity`). Without an ALE map in the view (no field ``"d"``), F = I and w = 0.
Discretisation: Taylor-Hood, continuous P_k velocity and P_{k-1} pressure (k >= 2).

Boundary conditions:

* walls (``wall``): no-slip, as Dirichlet boundaries of ``"v"`` (eq. 15b); the beam interface is not a
  wall — velocity continuity there (eq. 16) is the coupling's business.
* outlet (``outlet``, the tank top): p_f = 0 imposed weakly by the do-nothing condition
  sigma n = 0 (nothing is added to the form: it is the natural boundary condition of the weak form above).
  "No backflow" (eq. 15 text) is realised, for Navier-Stokes, by the directional stabilisation of
  Bazilevs et al. / Braack-Mucha: the traction becomes sigma n = 1/2 rho_f min(v_rel.n, 0) v. Where
  the fluid leaves, nothing changes; where it would enter, the term removes the convective energy that
  inflow carries in, which otherwise makes the do-nothing outlet unstable (the energy of the discrete
  system could grow without bound). Unsteady Stokes has no convective energy flux, so no term is needed.

Hydrostatics: with gravity, ``pf`` is the dynamic pressure, the total pressure minus the hydrostatic
rho_f g (y_top - y). The hydrostatic part balances the fluid's weight exactly, so the fluid momentum
balance carries no body force; its traction on the immersed beam is the buoyancy that
:mod:`ngslce.physics.elasticity` already includes as the body force (rho_s - rho_f) g.

Fluid forces on an obstacle (drag, lift) come from :func:`reaction_force`: the residual evaluated with a
test function equal to a unit vector on the obstacle and zero at all other dofs (Babuska-Miller). This is
variationally consistent: for smooth flows its error is of the order of the squared energy error,
O(h^2k), against O(h^k) for the pointwise traction integral :func:`traction_force`.
"""

from __future__ import annotations

from dataclasses import dataclass

import ngsolve as ng

from .. import units
from ..materials import cofactor  # cof A = det(A) A^-T (Nanson: n da = cof(F) N dA)
from ..fields import FieldRequest, FieldView
from ..geometry.regions import FLUID, TOP, WALL

MODELS = ("stokes", "navier-stokes")
CONVECTION_FORMS = ("skew-symmetric", "convective")


class Fluid:
    """The fluid's fields and residual (internal units: mm, ms, g; stress MPa).

    Parameters
    ----------
    density : float
        rho_f in g/mm^3 (1000 kg/m^3 is 1e-3).
    viscosity : float
        Dynamic viscosity eta in g/(mm ms) = MPa ms (1e-3 Pa s is 1e-6).
    model : {"stokes", "navier-stokes"}
        Unsteady Stokes (paper eq. 21) or Navier-Stokes relative to the mesh velocity (eq. 15).
    convection : {"skew-symmetric", "convective"}
        Navier-Stokes only: with or without Temam's term (module docstring).
    order : int
        Velocity order k >= 2; the pressure has order k - 1.
    wall : str or sequence of str
        No-slip (Dirichlet) boundaries of the velocity; prescribed values other than 0 (an inflow) are set
        by the caller on the state's ``"v"`` component.
    outlet : str
        The do-nothing (p = 0, no backflow) boundary.
    gravity : float
        g in mm/ms^2 (>= 0). Only recorded: ``pf`` is then the dynamic pressure (module docstring).
    velocity_scale, pressure_scale : float
        Characteristic magnitudes of ``v`` (mm/ms) and ``pf`` (MPa) for the step-size control
        (:class:`ngslce.fields.FieldRequest` ``scale``).
    """

    velocity = "v"
    pressure = "pf"
    displacement = "d"
    region = FLUID
    #: Extra quadrature order: J, F^-1 and the convective term are not polynomials of degree 2k.
    bonus_intorder = 2

    def __init__(self, density: float, viscosity: float, model: str = "stokes", order: int = 2,
                 wall=WALL, outlet: str = TOP, gravity: float = 0.0, *, velocity_scale: float = 1.0,
                 pressure_scale: float = 1.0, convection: str = "skew-symmetric"):
        if model not in MODELS:
            raise ValueError(f"fluid model: unknown model {model!r}; choose one of {', '.join(MODELS)}")
        if convection not in CONVECTION_FORMS:
            raise ValueError(f"fluid convection: unknown form {convection!r}; choose one of "
                             f"{', '.join(CONVECTION_FORMS)}")
        self.convection = convection
        if not density > 0:
            raise ValueError(f"fluid density must be > 0 (g/mm^3), got {density!r}")
        if not viscosity > 0:
            raise ValueError(f"fluid viscosity must be > 0 (MPa ms), got {viscosity!r}")
        if int(order) != order or order < 2:
            raise ValueError(f"fluid order must be an integer >= 2 (Taylor-Hood P_k/P_k-1), got {order!r}")
        if not (velocity_scale > 0 and pressure_scale > 0):
            raise ValueError(f"fluid velocity_scale and pressure_scale must be > 0, got "
                             f"{velocity_scale!r}, {pressure_scale!r}")
        if not gravity >= 0:
            raise ValueError(f"fluid gravity must be >= 0 (mm/ms^2), got {gravity!r}")
        walls = (wall,) if isinstance(wall, str) else tuple(wall)
        if not walls or not all(isinstance(w, str) and w for w in walls):
            raise ValueError(f"fluid wall must name at least one boundary, got {wall!r}")
        if not isinstance(outlet, str) or not outlet:
            raise ValueError(f"fluid outlet must name a boundary, got {outlet!r}")
        if outlet in walls:
            raise ValueError(f"fluid outlet {outlet!r} is also listed as a no-slip wall")
        self.density, self.viscosity, self.model = float(density), float(viscosity), model
        self.order, self.walls, self.outlet, self.gravity = int(order), walls, outlet, float(gravity)
        self.scales = (float(velocity_scale), float(pressure_scale))

    @classmethod
    def from_scene(cls, scene) -> "Fluid":
        """The fluid of a scene: SI values of ``scene.fluid`` converted by :mod:`ngslce.units`."""
        f = scene.fluid
        if f is None:
            raise ValueError("the scene has no [fluid] table (or it is disabled)")
        g = 0.0 if scene.gravity is None else units.to_internal(scene.gravity.acceleration, "acceleration")
        return cls(units.to_internal(f.density, "density"), units.to_internal(f.viscosity, "viscosity"),
                   model=f.model, order=scene.mesh.fluid_order, wall=WALL, outlet=TOP, gravity=g,
                   convection=f.convection)

    @property
    def convective(self) -> bool:
        return self.model == "navier-stokes"

    def check_mesh(self, mesh: ng.Mesh) -> None:
        """Raise ValueError if the mesh lacks the fluid region, a wall or the outlet boundary."""
        boundaries = set(mesh.GetBoundaries())
        if self.region not in mesh.GetMaterials():
            raise ValueError(f"fluid: the mesh has no volume region {self.region!r} "
                             f"(regions: {', '.join(sorted(set(mesh.GetMaterials())))})")
        if self.outlet not in boundaries:
            raise ValueError(f"fluid outlet: the mesh has no boundary {self.outlet!r} "
                             f"(boundaries: {', '.join(sorted(boundaries))})")
        missing = [w for w in self.walls if w not in boundaries]
        if missing:
            raise ValueError(f"fluid wall: the mesh has no boundary {', '.join(map(repr, missing))} "
                             f"(boundaries: {', '.join(sorted(boundaries))})")

    def requests(self) -> list[FieldRequest]:
        """Velocity (first order in time, no-slip walls) and pressure (a multiplier)."""
        return [FieldRequest(self.velocity, "vector-h1", self.order, (self.region,), self.walls, 1,
                             self.scales[0]),
                FieldRequest(self.pressure, "h1", self.order - 1, (self.region,), (), 0, self.scales[1])]

    @staticmethod
    def _map(grad_d):
        """(F, J, F^-1) of the ALE map x = X + d, from grad d."""
        F = ng.Id(2) + grad_d
        return F, ng.Det(F), ng.Inv(F)

    def convection_term(self, v, grad_v, relative):
        """grad_x v (v - w), plus 1/2 (div_x v) v when skew-symmetric (per unit density; module docstring).

        ``grad_v`` is the gradient in current coordinates, ``relative`` the velocity relative to the mesh.
        """
        term = grad_v * relative
        if self.convection == "skew-symmetric":
            term = term + 0.5 * ng.Trace(grad_v) * v
        return term

    def stress(self, grad_v, p):
        """Cauchy stress sigma = 2 eta sym(grad_x v) - p I = eta (grad + grad^T) - p I (MPa)."""
        return self.viscosity * (grad_v + grad_v.trans) - p * ng.Id(2)

    def residual(self, view: FieldView):
        """The weak residual of momentum, incompressibility and the outlet backflow term.

        Momentum is evaluated at the view's evaluation level (``view.value``, ``view.gradient``,
        including the pressure: the time integrator decides at which level a multiplier enters), the
        constraint at t_{n+1} (``view.new_gradient``). With ``"d"`` in the view, the forms are pulled
        back by x = X + d and the mesh velocity is ``view.velocity("d")``; otherwise the mesh is fixed.

        Returns
        -------
        ngsolve.SumOfIntegrals
        """
        ale = self.displacement in view
        v, p = view.value(self.velocity), view.value(self.pressure)
        phi, q = view.test(self.velocity), view.test(self.pressure)
        dx = ng.dx(self.region, bonus_intorder=self.bonus_intorder)
        if ale:
            F, J, Finv = self._map(view.gradient(self.displacement))
            grad_v, grad_phi = view.gradient(self.velocity) * Finv, ng.Grad(phi) * Finv
        else:
            J, grad_v, grad_phi = 1.0, view.gradient(self.velocity), ng.Grad(phi)
        inertia = view.velocity(self.velocity)
        if self.convective:
            inertia = inertia + self.convection_term(v, grad_v, v - view.velocity(self.displacement) if ale else v)
        elif ale:
            # Stokes' partial_t v at fixed x, written at the mesh's points: partial_t v|_X - grad_x v w.
            # Without it the inertia follows the mesh, and the flow depends on how the mesh moves
            inertia = inertia - grad_v * view.velocity(self.displacement)
        form = J * (self.density * inertia * phi + ng.InnerProduct(self.stress(grad_v, p), grad_phi)) * dx
        # incompressibility at t_{n+1}
        grad_v_new = view.new_gradient(self.velocity)
        if ale:
            _, J_new, Finv_new = self._map(view.new_gradient(self.displacement))
            div_new = J_new * ng.Trace(grad_v_new * Finv_new)
        else:
            div_new = ng.Trace(grad_v_new)
        form += -div_new * q * dx
        if self.convective:
            form += self._backflow(view, v, phi)
        return form

    def _outlet_facets(self, mesh: ng.Mesh):
        """The fluid elements touching the outlet (a BitArray) and a facet indicator of the outlet."""
        if getattr(self, "_outlet_cache", (None,))[0] is not mesh:
            elements = ng.BitArray(mesh.ne)
            elements.Clear()
            for bnd in mesh.Elements(ng.BND):
                if bnd.mat == self.outlet:
                    for edge in bnd.edges:
                        for el in mesh[edge].elements:
                            if mesh[el].mat == self.region:
                                elements.Set(el.nr)
            indicator = ng.GridFunction(ng.FacetFESpace(mesh, order=0))
            indicator.Set(1, definedon=mesh.Boundaries(self.outlet))
            self._outlet_cache = (mesh, elements, indicator)
        return self._outlet_cache[1:]

    def _backflow(self, view: FieldView, v, phi):
        """-1/2 rho min(v_rel . n da/dA, 0) v . phi on the outlet (module docstring).

        Integrated over the element boundaries of the fluid elements at the outlet, picked out by a
        facet indicator: there the volume gradient of d (for Nanson's n da = cof(F) N dA) and the
        element's outward normal (out of the fluid, whatever the orientation of the boundary segments)
        are available for any expression the view returns.
        """
        elements, indicator = self._outlet_facets(phi.space.mesh)  # the test function knows its mesh
        normal = ng.specialcf.normal(2)
        if self.displacement in view:
            area_normal = cofactor(ng.Id(2) + view.gradient(self.displacement)) * normal
            flux = (v - view.velocity(self.displacement)) * area_normal
        else:
            flux = v * normal
        inflow = ng.IfPos(flux, 0, flux)
        dx = ng.dx(element_boundary=True, definedonelements=elements, bonus_intorder=self.bonus_intorder)
        return -0.5 * self.density * indicator * inflow * v * phi * dx

    def hydrostatic_pressure(self, top: float, d=None):
        """rho_f g (top - y) at the current position y = Y + d_y (MPa): total pressure = pf + this.

        Parameters
        ----------
        top : float
            Height of the outlet (mm), where the total pressure vanishes.
        d : CoefficientFunction, optional
            The ALE displacement (mm); None for the reference configuration.
        """
        y = ng.y if d is None else ng.y + d[1]
        return self.density * self.gravity * (top - y)


def _unit_test_function(product, field: str, boundaries: str, direction):
    phi = ng.GridFunction(product.space)
    mesh = product.space.mesh
    product.component(phi, field).Set(ng.CoefficientFunction(direction),
                                       definedon=mesh.Boundaries(boundaries))
    return phi


def reaction_force(form: ng.BilinearForm, state: ng.GridFunction, product, boundaries: str,
                   field: str = "v") -> tuple[float, float]:
    """Force per unit depth exerted by the fluid on the boundaries ``boundaries`` (Babuska-Miller).

    With phi_i the velocity test function equal to e_i at the dofs on ``boundaries`` and 0 at every other
    dof, the force is F_i = -R(state; phi_i): for the exact solution R(u; phi) = int sigma n_f . phi over
    the fluid's boundary (n_f out of the fluid), and the obstacle's normal is -n_f.

    Parameters
    ----------
    form : ngsolve.BilinearForm
        The (nonlinear) residual form of the flow, including every volume term (inertia with the view
        the state was computed with, body forces), and nothing else: in a monolithic FSI form the solid's
        terms on interface dofs would be counted too, so pass a form holding the fluid residual only.
    state : ngsolve.GridFunction
        The solution on ``product.space``.
    product : ngslce.fields.ProductSpace
    boundaries : str
        Boundary names joined by ``|`` (e.g. ``"cylinder|front|back|tip"``).
    field : str
        The velocity field's name.

    Returns
    -------
    (float, float)
        (F_x, F_y) in internal units of force per length, g/ms^2 (1 = 1000 N/m).
    """
    res = state.vec.CreateVector()
    form.Apply(state.vec, res)
    forces = []
    for direction in ((1, 0), (0, 1)):
        phi = _unit_test_function(product, field, boundaries, direction)
        forces.append(-ng.InnerProduct(res, phi.vec))
    return forces[0], forces[1]


def traction_force(mesh: ng.Mesh, v, p, viscosity: float, boundaries: str,
                   region: str = FLUID) -> tuple[float, float]:
    """Force per unit depth int_Gamma sigma n_b ds from the traction (fixed mesh).

    Less accurate than :func:`reaction_force` (it converges like the stress, O(h^k)); kept to compare.
    Integrated over the facets of the ``region`` elements that lie on ``boundaries``, with the elements'
    outward normal n_f = -n_b: independent of how the boundary segments are oriented.

    Parameters
    ----------
    mesh : ngsolve.Mesh
    v, p : ngsolve.GridFunction
        Velocity (mm/ms) and pressure (MPa).
    viscosity : float
        eta (MPa ms).
    boundaries : str
        Boundary names joined by ``|``.
    region : str
        The fluid's volume region.

    Returns
    -------
    (float, float)
        (F_x, F_y) in g/ms^2 (1 = 1000 N/m).
    """
    on_boundary = ng.GridFunction(ng.FacetFESpace(mesh, order=0))
    on_boundary.Set(1, definedon=mesh.Boundaries(boundaries))
    grad_v = ng.Grad(v)
    sigma = viscosity * (grad_v + grad_v.trans) - p * ng.Id(2)
    traction = -on_boundary * sigma * ng.specialcf.normal(2)
    dx = ng.dx(region, element_boundary=True, bonus_intorder=2)
    return (ng.Integrate(traction[0] * dx, mesh), ng.Integrate(traction[1] * dx, mesh))


@dataclass
class SteadyFlow:
    """A steady flow solution: its space, residual form, state and Newton statistics."""

    product: object
    form: ng.BilinearForm
    state: ng.GridFunction
    stats: object


def steady_flow(fluid: Fluid, mesh: ng.Mesh, boundary_values: dict, solver: str = "auto",
                tolerance: float = 1e-10, max_iterations: int = 20) -> SteadyFlow:
    """Solve the steady flow on a fixed mesh by Newton (for benchmarks and tests).

    Parameters
    ----------
    fluid : Fluid
    mesh : ngsolve.Mesh
        Internal units; checked with :meth:`Fluid.check_mesh`.
    boundary_values : dict
        Boundary name -> velocity CoefficientFunction (mm/ms) on Dirichlet boundaries (e.g. the inflow);
        the other walls stay at rest.
    solver : str
        Linear solver name for :func:`ngslce.linalg.resolve_solver`.
    tolerance, max_iterations
        Passed to :class:`ngslce.newton.NewtonSolver`.
    """
    from ..fields import build_space
    from ..linalg import resolve_solver
    from ..newton import NewtonSolver

    fluid.check_mesh(mesh)
    product = build_space(mesh, fluid.requests())
    form = ng.BilinearForm(product.space, symmetric=False)
    form += fluid.residual(FieldView(product))
    state = ng.GridFunction(product.space)
    velocity = product.component(state, fluid.velocity)
    for name, value in boundary_values.items():
        velocity.Set(value, definedon=mesh.Boundaries(name))
    newton = NewtonSolver(form, product, resolve_solver(solver), tolerance, max_iterations,
                          reuse_jacobian=False)
    stats = newton.solve(state, label="steady flow")
    return SteadyFlow(product, form, state, stats)
