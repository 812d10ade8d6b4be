r"""Small-amplitude free vibration of the (dry) beam about its current state.

Linearising the solid's residual about the state gives the symmetric saddle-point pencil

.. math::  \begin{pmatrix} K & B^T \\ B & 0 \end{pmatrix}\begin{pmatrix}u\\p\end{pmatrix}
           = \omega^2 \begin{pmatrix} M & 0 \\ 0 & 0 \end{pmatrix}\begin{pmatrix}u\\p\end{pmatrix},

solved by scipy's ARPACK in shift-invert mode about sigma = 0 (the pressure block of the mass is zero,
so the constraint's infinite eigenvalues map to zero and do not pollute the lowest modes). The state may
be pre-stressed (e.g. a beam bent by light): K is then the tangent stiffness there, with the
temperature held fixed (isothermal vibration; the thermal response is not instantaneous).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import ngsolve as ng
import scipy.sparse as sp
from scipy.sparse.linalg import eigsh

from . import units
from .fields import FieldView

#: The fields that vibrate; every other field (the temperature) is held at its current values.
MECHANICAL_FIELDS = ("d", "p")


@dataclass
class ModalResult:
    """Eigenfrequencies (Hz, ascending) and mode shapes (full product-space vectors)."""

    frequencies: np.ndarray
    shapes: list  # numpy arrays over the product space dofs


def _to_scipy(matrix, free: np.ndarray) -> sp.csr_matrix:
    rows, cols, vals = matrix.COO()
    n = matrix.height
    full = sp.csr_matrix((np.asarray(vals), (np.asarray(rows), np.asarray(cols))), shape=(n, n))
    return full[free][:, free]


def modal_analysis(model, n_modes: int) -> ModalResult:
    """The ``n_modes`` lowest eigenfrequencies of the dry beam linearised about ``model.state``."""
    if model.scene.fluid is not None:
        raise ValueError("analysis.kind: modal analysis is for the dry beam; disable [fluid]")
    view = FieldView(model.product)
    stiffness = model.residual_form(view)
    stiffness.AssembleLinearization(model.state.vec)
    mass = ng.BilinearForm(model.product.space, symmetric=False)
    mass += model.solid.mass(view)
    mass.Assemble()
    free_mask = np.array(list(model.product.space.FreeDofs()), dtype=bool)
    for name in model.product.index:
        if name not in MECHANICAL_FIELDS:  # other fields (temperature) are frozen at the state
            rng = model.product.dof_range(name)
            free_mask[rng.start:rng.stop] = False
    free = np.flatnonzero(free_mask)
    K = _to_scipy(stiffness.mat, free)
    M = _to_scipy(mass.mat, free)
    K = 0.5 * (K + K.T)  # symmetric up to round-off; ARPACK's symmetric driver wants it exactly
    eigenvalues, vectors = eigsh(K, k=n_modes, M=M, sigma=0.0, which="LM")
    order = np.argsort(eigenvalues)
    eigenvalues, vectors = eigenvalues[order], vectors[:, order]
    if np.any(eigenvalues <= 0):
        raise ValueError(f"modal analysis found non-positive eigenvalues {eigenvalues[eigenvalues <= 0]}: "
                         "the state is unstable or not an equilibrium")
    omega = np.sqrt(eigenvalues)  # rad per internal time unit
    frequencies = units.to_si(omega / (2 * math.pi), "frequency")
    shapes = []
    for k in range(n_modes):
        full = np.zeros(model.product.space.ndof)
        full[free] = vectors[:, k]
        shapes.append(full)
    return ModalResult(frequencies=np.asarray(frequencies), shapes=shapes)


def euler_bernoulli_frequencies(scene, n_modes: int = 2) -> np.ndarray:
    """Cantilever frequencies (Hz) of Euler-Bernoulli theory with the plane-strain modulus E'.

    E' = E/(1 - nu^2), which is 4 mu = 4E/3 for the incompressible LCE.

    f_k = (beta_k L)^2 / (2 pi L^2) sqrt(E' I / (rho A)), I/A = H^2/12; beta_k L from
    cos(beta L) cosh(beta L) = -1 (1.8751, 4.6941, 7.8548, ...).
    """
    from scipy.optimize import brentq

    roots = [brentq(lambda b: math.cos(b) * math.cosh(b) + 1, (k + 0.5) * math.pi - 1.2,
                    (k + 0.5) * math.pi + 1.2) for k in range(n_modes)]
    g, s = scene.geometry, scene.solid
    nu = 0.5 if s.poisson_ratio is None else s.poisson_ratio
    plane_strain_modulus = s.youngs_modulus / (1 - nu**2)
    c = math.sqrt(plane_strain_modulus * g.beam_thickness**2 / (12 * s.density))
    return np.array([b**2 / (2 * math.pi * g.beam_length**2) * c for b in roots])
