r"""Balance of linear momentum of the beam, mixed displacement-pressure form (paper eq. 1-7, 20).

.. math::

    \rho_s \ddot{\mathbf u}_s = \nabla\cdot\mathbf S \ \text{in } \Omega_b, \qquad
    \mathbf S = \mu\,\mathbf F\,\mathbf C_s^{-1} - p\,\operatorname{cof}\mathbf F, \qquad
    \det\mathbf F = 1, \qquad \mathbf u_s = 0 \ \text{on the clamp},

with :math:`\mathbf F = \mathbf I + \nabla\mathbf u_s`, :math:`\mathbf C_s = \mathbf F_s^T\mathbf F_s`,
:math:`\mathbf F_s = \lambda_\parallel\,\mathbf n\otimes\mathbf n + \lambda_\parallel^{-1}
(\mathbf I - \mathbf n\otimes\mathbf n)` and the director :math:`\mathbf n = \mathbf e_2` along the beam.
Weak form, on the reference beam, for all test functions (w, q):

.. math::

    \int \rho_s\,\ddot{\mathbf u}\cdot\mathbf w + \mathbf S:\nabla\mathbf w - \mathbf f\cdot\mathbf w
    \;-\; \int (\det\mathbf F - 1)\,q \;=\; \int_{\partial_f\Omega_b} \mathbf t_f\cdot\mathbf w .

The constraint is written with a minus sign so that the Jacobian is symmetric (a saddle point).
Discretisation: Taylor-Hood on quadrilaterals (or triangles), Q_k displacement and continuous Q_{k-1}
pressure. The compressible St. Venant-Kirchhoff law (no pressure field) serves the Turek-Hron benchmark.

Two ways of writing the inertia:

* dry (``velocity=None``): :math:`\ddot{\mathbf u}` is the view's acceleration of d, the momentum is
  tested with w = test(d); the time integrator supplies a companion velocity if it needs one.
* monolithic FSI (``velocity="v"``): the beam's velocity is the fluid's velocity field v, continuous over
  beam and fluid. The momentum :math:`\rho_s\dot{\mathbf v}\cdot\boldsymbol\varphi + \mathbf S:\nabla
  \boldsymbol\varphi` is tested with :math:`\boldsymbol\varphi` = test(v), the *same* test function as the
  fluid's momentum, so the traction balance t_f = S n at the interface is exact in the weak form (the two
  interface integrals cancel) and velocity continuity (eq. 16) holds by construction; the kinematic
  equation :math:`\dot{\mathbf u} = \mathbf v` closes the beam, tested with test(d) on the beam.

Body force: f = -(rho_s - rho_f) g e_2. With a fluid carrying the hydrostatic pressure
p_h = rho_f g (y_top - y) implicitly (the fluid's ``pf`` is the dynamic pressure), this is exact for the
incompressible solid: the hydrostatic stress inside the beam is absorbed by its pressure p, which is
then the pressure in excess of p_h, and the interface integrals of p_h cancel against the buoyancy
rho_f g of the displaced volume (det F = 1). A compressible solid has no such multiplier, so gravity with a
fluid is refused for it.
"""

from __future__ import annotations

import ngsolve as ng

from .. import units
from ..fields import FieldRequest, FieldView
from ..geometry.regions import BEAM, CLAMP
from ..materials import lce_first_piola, st_venant_kirchhoff_first_piola

MODELS = ("lce-neo-hooke", "st-venant-kirchhoff")


class Elasticity:
    """The solid's fields and residual (internal units: mm, ms, g; stress MPa).

    Parameters
    ----------
    model : {"lce-neo-hooke", "st-venant-kirchhoff"}
        Incompressible LCE neo-Hooke (eq. 7, mixed u-p) or compressible St. Venant-Kirchhoff.
    shear_modulus : float
        mu (MPa).
    density : float
        rho_s (g/mm^3).
    order : int
        Displacement order k >= 2 (the LCE pressure has k - 1).
    lame_lambda : float, optional
        First Lame parameter (MPa), St. Venant-Kirchhoff only.
    stretch : callable, optional
        ``stretch(view) -> CoefficientFunction``: lambda_par at the evaluation level (LCE only; default 1).
    gravity : float
        g (mm/ms^2) along -y.
    fluid_density : float
        rho_f (g/mm^3) of a surrounding fluid (buoyancy), 0 without.
    region, clamp : str
        Volume region of the solid and its clamped boundary (d = 0, and v = 0 with ``velocity``).
    velocity : str, optional
        Name of the velocity field shared with a fluid (monolithic FSI); None for the dry form.
    scale : float
        Characteristic displacement (mm) for step-size control.
    frame : ngslce.frame.MaterialFrame, optional
        Where the material points sit on the computational mesh after a remesh (None: the mesh is
        the material configuration); F, the test gradients and dX are pulled over with it.
    """

    displacement = "d"
    pressure = "p"
    #: Extra quadrature order of the momentum balance: the Yeoh-type stress and lambda(T) are not
    #: polynomials (audited by studies/benchmarks/integration_orders.py)
    bonus_intorder = 1

    def __init__(self, model: str, shear_modulus: float, density: float, order: int, *,
                 lame_lambda: float | None = None, stretch=None, gravity: float = 0.0,
                 fluid_density: float = 0.0, region: str = BEAM, clamp: str = CLAMP,
                 velocity: str | None = None, scale: float = 1.0, frame=None):
        if model not in MODELS:
            raise ValueError(f"solid model: unknown model {model!r}; choose one of {', '.join(MODELS)}")
        if not (shear_modulus > 0 and density > 0):
            raise ValueError(f"solid: shear modulus and density must be > 0, got {shear_modulus!r}, {density!r}")
        if int(order) != order or order < 2:
            raise ValueError(f"solid order must be an integer >= 2, got {order!r}")
        if model == "st-venant-kirchhoff":
            if lame_lambda is None:
                raise ValueError("solid: the St. Venant-Kirchhoff model needs lame_lambda")
            if gravity > 0 and fluid_density > 0:
                raise ValueError("solid: gravity with a fluid needs the incompressible model (the "
                                 "hydrostatic pressure is absorbed by its pressure field)")
        self.model, self.shear_modulus, self.density = model, float(shear_modulus), float(density)
        self.lame_lambda = None if lame_lambda is None else float(lame_lambda)
        self.order, self.region, self.clamp = int(order), region, clamp
        self.velocity, self.scale = velocity, float(scale)
        self.frame = frame
        self.stretch = stretch if stretch is not None else (lambda view: ng.CoefficientFunction(1.0))
        self.director = ng.CoefficientFunction((0, 1))
        self.load = ng.Parameter(1.0)  # scales the body force during static load stepping
        self.body_force = self.load * ng.CoefficientFunction((0, -(self.density - fluid_density) * gravity))

    @classmethod
    def from_scene(cls, scene, stretch, frame=None) -> "Elasticity":
        """The scene's beam (SI values converted by :mod:`ngslce.units`); FSI form when it has a fluid."""
        solid = scene.solid
        youngs = units.to_internal(solid.youngs_modulus, "stress")
        if solid.model == "lce-neo-hooke":
            mu, lam = youngs / 3, None  # incompressible: nu = 1/2
        else:
            nu = solid.poisson_ratio
            mu, lam = youngs / (2 * (1 + nu)), youngs * nu / ((1 + nu) * (1 - 2 * nu))
        g = 0.0 if scene.gravity is None else units.to_internal(scene.gravity.acceleration, "acceleration")
        rho_f = 0.0 if scene.fluid is None else units.to_internal(scene.fluid.density, "density")
        return cls(solid.model, mu, units.to_internal(solid.density, "density"), scene.mesh.solid_order,
                   lame_lambda=lam, stretch=stretch, gravity=g, fluid_density=rho_f,
                   velocity=None if scene.fluid is None else "v",
                   scale=units.to_internal(scene.geometry.beam_thickness, "length"), frame=frame)

    @property
    def incompressible(self) -> bool:
        return self.model == "lce-neo-hooke"

    def requests(self) -> list[FieldRequest]:
        """Displacement (second order in time), the shared velocity (FSI) and, for the LCE, its pressure."""
        reqs = [FieldRequest(self.displacement, "vector-h1", self.order, (self.region,), (self.clamp,), 2,
                             self.scale)]
        if self.velocity is not None:
            # the clamped edge does not move: v = d_t = 0 there (a no-slip wall for the fluid below it)
            reqs.append(FieldRequest(self.velocity, "vector-h1", self.order, (self.region,), (self.clamp,), 1,
                                     self.scale))
        if self.incompressible:
            reqs.append(FieldRequest(self.pressure, "h1", self.order - 1, (self.region,), (), 0,
                                     self.shear_modulus))
        return reqs

    def _material_gradient(self, grad):
        """grad_X of a field (a test function) from its computational gradient."""
        return grad if self.frame is None else self.frame.gradient(grad)

    def _deformation_gradient(self, grad_d):
        """F with respect to the material configuration, from the computational grad d."""
        return ng.Id(2) + grad_d if self.frame is None else self.frame.deformation_gradient(grad_d)

    def _material_measure(self, **kwargs):
        """The material volume element dX on the beam, and its density dX/dx_r."""
        return ng.dx(self.region, **kwargs), (1.0 if self.frame is None else self.frame.volume)

    def first_piola(self, view: FieldView):
        """S at the evaluation level (eq. 7), with respect to the material configuration."""
        F = self._deformation_gradient(view.gradient(self.displacement))
        if self.incompressible:
            return lce_first_piola(F, self.stretch(view), self.director, self.shear_modulus,
                                   view.value(self.pressure))
        return st_venant_kirchhoff_first_piola(F, self.shear_modulus, self.lame_lambda)

    def residual(self, view: FieldView):
        """The weak residual of the beam's momentum balance, kinematics (FSI) and constraint."""
        dx, volume = self._material_measure(bonus_intorder=self.bonus_intorder)
        if self.velocity is None:
            w, inertia = view.test(self.displacement), view.acceleration(self.displacement)
        else:
            w, inertia = view.test(self.velocity), view.velocity(self.velocity)
        grad_w = self._material_gradient(ng.Grad(w))
        form = volume * (self.density * inertia * w + ng.InnerProduct(self.first_piola(view), grad_w)
                         - self.body_force * w) * dx
        if self.velocity is not None:
            # kinematics d_t = v at the evaluation level (the static view has d_t = 0, hence v = 0)
            form += volume * (view.velocity(self.displacement) - view.value(self.velocity)) \
                * view.test(self.displacement) * dx
        if self.incompressible:
            F_new = self._deformation_gradient(view.new_gradient(self.displacement))
            form += -volume * (ng.Det(F_new) - 1) * view.test(self.pressure) * dx
        return form

    def mass(self, view: FieldView):
        """The displacement mass form (for modal analysis): int rho u . w."""
        dx, volume = self._material_measure()
        return volume * self.density * view.trial(self.displacement) * view.test(self.displacement) * dx
