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
Discretisation: Taylor-Hood on quadrilaterals, Q_k displacement and continuous Q_{k-1} pressure; the
fluid traction t_f enters through the fluid's own forms (velocity continuity makes it a natural
interface condition). The compressible St. Venant-Kirchhoff law (no pressure field) is available for
the Turek-Hron benchmark. Body force: f = -(rho_s - rho_f) g e_2 (buoyancy when a fluid is present).
"""

from __future__ import annotations

import ngsolve as ng

from .. import units
from ..fields import FieldRequest, FieldView
from ..materials import lce_first_piola, st_venant_kirchhoff_first_piola


class Elasticity:
    """The solid's fields and residual.

    Parameters
    ----------
    scene : ngslce.scene.Scene
        The scene (SI values; converted here through :mod:`ngslce.units`).
    stretch : callable
        ``stretch(view) -> CoefficientFunction``: the spontaneous stretch lambda_par at the evaluation
        level (from the temperature and the stretch law, or prescribed), or None for the SVK model.
    """

    displacement = "d"
    pressure = "p"

    def __init__(self, scene, stretch):
        solid = scene.solid
        self.model = solid.model
        self.order = scene.mesh.solid_order
        self.thickness = units.to_internal(scene.geometry.beam_thickness, "length")
        self.density = units.to_internal(solid.density, "density")
        youngs = units.to_internal(solid.youngs_modulus, "stress")
        if self.model == "lce-neo-hooke":
            self.shear_modulus = youngs / 3  # incompressible: nu = 1/2
            self.lame_lambda = None
        else:
            nu = solid.poisson_ratio
            self.shear_modulus = youngs / (2 * (1 + nu))
            self.lame_lambda = youngs * nu / ((1 + nu) * (1 - 2 * nu))
        self.stretch = stretch
        self.director = ng.CoefficientFunction((0, 1))
        g = 0.0 if scene.gravity is None else units.to_internal(scene.gravity.acceleration, "acceleration")
        rho_f = 0.0 if scene.fluid is None else units.to_internal(scene.fluid.density, "density")
        self.load = ng.Parameter(1.0)  # scales the body force during static load stepping
        self.body_force = self.load * ng.CoefficientFunction((0, -(self.density - rho_f) * g))

    @property
    def incompressible(self) -> bool:
        return self.model == "lce-neo-hooke"

    def requests(self) -> list[FieldRequest]:
        """Displacement (second order in time) and, for the LCE, its pressure (a multiplier)."""
        reqs = [FieldRequest(self.displacement, "vector-h1", self.order, ("beam",), ("clamp",), 2,
                             self.thickness)]
        if self.incompressible:
            reqs.append(FieldRequest(self.pressure, "h1", self.order - 1, ("beam",), (), 0,
                                     self.shear_modulus))
        return reqs

    def first_piola(self, view: FieldView):
        """S at the evaluation level (eq. 7)."""
        F = ng.Id(2) + view.gradient(self.displacement)
        if self.incompressible:
            return lce_first_piola(F, self.stretch(view), self.director, self.shear_modulus,
                                   view.value(self.pressure))
        return st_venant_kirchhoff_first_piola(F, self.shear_modulus, self.lame_lambda)

    def residual(self, view: FieldView):
        """The weak residual of the beam's momentum balance and incompressibility constraint."""
        w = view.test(self.displacement)
        dx = ng.dx("beam", bonus_intorder=1)
        form = (self.density * view.acceleration(self.displacement) * w
                + ng.InnerProduct(self.first_piola(view), ng.Grad(w))
                - self.body_force * w) * dx
        if self.incompressible:
            F_new = ng.Id(2) + view.new_gradient(self.displacement)
            form += -(ng.Det(F_new) - 1) * view.test(self.pressure) * dx
        return form

    def mass(self, view: FieldView):
        """The displacement mass form (for modal analysis): int rho u . w."""
        return self.density * view.trial(self.displacement) * view.test(self.displacement) * ng.dx("beam")
