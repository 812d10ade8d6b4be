r"""Heat conduction in the beam with convective exchange on its whole boundary (paper eq. 11-14).

.. math::

    \rho_s C_s \dot T = \nabla\cdot(\mathbf K_s \nabla T) + Q \quad\text{in } \Omega_b, \qquad
    -\mathbf q\cdot\mathbf n = h\,(T_{env} - T) \quad\text{on } \partial\Omega_b, \qquad T(0) = T_0,

written on the reference beam (the paper's T(X, t) on Omega_b). The conductivity is anisotropic in the
material frame, k_par along the director (X2) and k_perp across (X1): a conductivity that is carried
with the material pulls back to the reference configuration as the same constant tensor
K = diag(k_perp, k_par), since J F^-1 (F K F^T / J) F^-T = K. The convective flux acts on the current
boundary, so its reference measure carries the surface stretch |cof(F) N|. The volume source Q (W per
reference volume, eq. 14) comes from :mod:`ngslce.physics.light`. Weak form, for all test functions
theta:

.. math::

    \int_{\Omega_b} \rho_s C_s \dot T\,\theta + \mathbf K\nabla T\cdot\nabla\theta - Q\,\theta\,dX
    + \int_{\partial\Omega_b} h\,(T - T_{env})\,|\operatorname{cof}\mathbf F\,\mathbf N|\,\theta\,dS = 0.
"""

from __future__ import annotations

import ngsolve as ng

from .. import units
from ..fields import FieldRequest, FieldView
from ..geometry.regions import BEAM, BEAM_BOUNDARIES

#: the whole beam boundary, where the convective flux acts (eq. 13)
BEAM_BOUNDARY = "|".join(BEAM_BOUNDARIES)


def surface_stretch(gradient):
    """|(I + grad d) t|: current length per reference length of a boundary (= |cof(F) N| in 2D)."""
    tangent = ng.specialcf.tangential(2)
    return ng.Norm(tangent + gradient * tangent)


class Heat:
    """Temperature field T (K) of the beam.

    Parameters
    ----------
    order : int
        Polynomial order of T.
    capacity : float
        rho_s C_s (internal units, J/(mm^3 K) scaled by :mod:`ngslce.units`).
    conductivity_parallel, conductivity_perpendicular : float
        k_par along the director (the beam's length), k_perp across (internal units).
    heat_transfer : float
        Convective coefficient h on the whole beam boundary (internal units); 0: insulated.
    environment_temperature, initial_temperature : float
        T_env and T_0 (K).
    source : callable or None
        ``source(view) -> CoefficientFunction``: the absorbed light power Q per reference volume
        (internal units W/mm^3), or None without light.
    frame : ngslce.frame.MaterialFrame, optional
        The material frame after a remesh (None: the mesh is the material configuration). The volume
        terms are pulled over with it; the convective term is written with the current length element
        and needs no change (see :mod:`ngslce.frame`).
    """

    temperature = "T"
    #: Extra quadrature order of the light source: Q decays over d_r = 5 um, a fraction of the face
    #: elements (audited by studies/benchmarks/integration_orders.py)
    source_bonus_intorder = 8

    def __init__(self, order: int, capacity: float, conductivity_parallel: float,
                 conductivity_perpendicular: float, heat_transfer: float, environment_temperature: float,
                 initial_temperature: float, source=None, frame=None):
        if int(order) != order or order < 1:
            raise ValueError(f"heat order must be an integer >= 1, got {order!r}")
        if not (capacity > 0 and conductivity_parallel > 0 and conductivity_perpendicular > 0 and heat_transfer >= 0):
            raise ValueError("heat: capacity and conductivities must be > 0 and the heat transfer coefficient "
                             f">= 0, got {capacity!r}, {conductivity_parallel!r}, {conductivity_perpendicular!r}, "
                             f"{heat_transfer!r}")
        self.order, self.capacity = int(order), float(capacity)
        k_par, k_perp = float(conductivity_parallel), float(conductivity_perpendicular)
        self.conductivity = ng.CoefficientFunction((k_perp, 0, 0, k_par), dims=(2, 2))
        self.h = float(heat_transfer)
        self.t_env, self.t_initial = float(environment_temperature), float(initial_temperature)
        self.source = source
        self.frame = frame

    @classmethod
    def from_scene(cls, scene, source=None, frame=None) -> "Heat":
        """The scene's [heat] table (SI values converted by :mod:`ngslce.units`)."""
        heat = scene.heat
        return cls(scene.mesh.heat_order or scene.mesh.solid_order,
                   units.to_internal(scene.solid.density * heat.specific_heat, "volumetric_heat_capacity"),
                   units.to_internal(heat.conductivity_parallel, "conductivity"),
                   units.to_internal(heat.conductivity_perpendicular, "conductivity"),
                   units.to_internal(heat.heat_transfer_coefficient, "heat_transfer_coefficient"),
                   heat.environment_temperature, heat.initial_temperature, source, frame)

    def requests(self) -> list[FieldRequest]:
        """T: first order in time, on the beam, no Dirichlet data (eq. 11: flux conditions only)."""
        return [FieldRequest(self.temperature, "h1", self.order, (BEAM,), (), 1, 1.0)]  # scale 1 K

    def residual(self, view: FieldView):
        """Weak residual of the heat balance at the evaluation level."""
        T, theta = view.value(self.temperature), view.test(self.temperature)
        dx = ng.dx(BEAM)
        grad_T, grad_theta, volume = view.gradient(self.temperature), ng.Grad(theta), 1.0
        if self.frame is not None and not self.frame.identity:
            grad_T, grad_theta = self.frame.gradient(grad_T), self.frame.gradient(grad_theta)
            volume = self.frame.volume
        form = volume * (self.capacity * view.velocity(self.temperature) * theta
                         + self.conductivity * grad_T * grad_theta) * dx
        if self.source is not None:
            form += -volume * self.source(view) * theta * ng.dx(BEAM, bonus_intorder=self.source_bonus_intorder)
        # the volume terms compiled (measured on the paper's tank: the source's residual 24 -> 7 ms);
        # the boundary term below is not compilable (its gradient is a BoundaryFromVolumeCF)
        form = form.Compile()
        if self.h > 0:
            stretch = 1.0
            if "d" in view:
                stretch = surface_stretch(view.boundary_gradient("d"))
            form += self.h * (T - self.t_env) * stretch * theta * ng.ds(BEAM_BOUNDARY)
        return form
