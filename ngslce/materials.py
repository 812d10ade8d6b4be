"""Material laws: the LCE's spontaneous stretch lambda_par(T) and the strain-energy densities.

Spontaneous stretch (paper eq. 3, 4, 20). Three laws, chosen by ``[solid.stretch_law] kind``:

* ``korpas-fit`` (default): a fit of the public raw contraction data of Korpas et al., ACS Appl. Mater.
  Interfaces 13 (2021) 31163 (repository notchia/heat-controlled-multistability, file
  data/raw/LCE_properties/LCE_contraction/ImageJ_measurements_31.5014mm2px.csv; fit: doc/design.md §1):
  g(T) = 1 - a (T - 295.15 K) - D / (1 + exp(-(T - T_c)/w)), a = 1.24e-3 1/K, D = 0.406,
  T_c = 378.25 K (105.1 C), w = 4.23 K, and lambda_par(T) = g(T) / g(T_ref). The paper's own law comes
  from experiments it does not publish.
* ``paper-calibrated``: the Korpas fit with its temperature rise scaled by s* =
  :data:`PAPER_CALIBRATED_SCALE`, fitted (studies/calibrate_paper_law.py, doc/calibration.md) to the
  paper's Fig. 5 (L = 6 mm, 18,000 mW/cm^2: a first-mode oscillation at 9.5 Hz), as close to 9.5 Hz as
  a sustained first mode of this one-parameter family reaches: a material with the Korpas contraction
  curve reached at s* times less heating (the nematic-isotropic step at T_ref + (T_c - T_ref)/s*). Its effective temperature is held, smoothly
  (a softplus of width :data:`CAP_WIDTH`), below the Korpas data's last temperature
  :data:`KORPAS_DATA_MAXIMUM` (120 C, 52 % contraction), so the contraction stays within what the
  measured LCE showed instead of following the linear part beyond its data.
* ``table``: monotone piecewise-cubic (PCHIP) interpolation of (T, lambda) pairs, constant outside.
* ``linear``: lambda_par = max(1 - a (T - T_ref), lambda_min).

Any law can be scaled in its temperature rise, ``temperature_scale`` s: lambda_s(T) = lambda(T_ref +
s (T - T_ref)), a material that reaches a given contraction at s times less heating. The heat problem
(eq. 11-14) is linear in T - T_env with a source proportional to the intensity J_o, so when T_0 = T_env
= T_ref the scene with lambda_s at J_o has the same motion as the scene with lambda at s J_o, its
temperature rise divided by s (tests/test_materials.py checks this on a lit beam): a map in J_o of one
law is the map of every s, with J_o scaled.

T_ref is the temperature of the stress-free reference configuration; by default the initial temperature
T_0 = 293.15 K, so that the beam starts at rest and undeformed.

Each law evaluates on numpy arrays (for plots and diagnostics) and on NGSolve CoefficientFunctions (for
the forms); both are the same formula.

First Piola-Kirchhoff stresses (plane strain, internal units MPa):

* LCE neo-Hooke (eq. 6, 7 with eq. 20): W = mu/2 (tr(F_e^T F_e) - 2) - p (det F_e - 1), F_e = F F_s^-1,
  F_s = lambda n (x) n + (1/lambda)(I - n (x) n); the out-of-plane stretch is 1, so det F_s = 1, the
  constraint det F_e = 1 is det F = 1 and S = dW/dF = mu F C_s^-1 - p cof F.
* St. Venant-Kirchhoff (Turek-Hron benchmark): W = mu E:E + lambda_L/2 (tr E)^2, E = (F^T F - I)/2,
  S = F (lambda_L tr E I + 2 mu E).
"""

from __future__ import annotations

import numpy as np
import ngsolve as ng
from scipy.interpolate import PchipInterpolator

#: Temperature (K) at which the Korpas et al. contraction data were normalised (22 C).
KORPAS_DATA_REFERENCE = 295.15
#: The Korpas et al. data's highest temperature (K, 120 C): the paper-calibrated law goes no further.
KORPAS_DATA_MAXIMUM = 393.15
#: Width (K) of the paper-calibrated law's smooth cap: at 12 K below the cap it moves the effective
#: temperature by 2 e^-6 K = 5e-3 K (the Fig. 5 scene's hottest effective temperature, 381 K).
CAP_WIDTH = 2.0
#: The paper-calibrated law's temperature scale s*, fitted by studies/calibrate_paper_law.py on the fine
#: level: the scale whose Fig. 5 scene's large shadowing cycles come closest to the paper's 9.5 Hz
#: (11.1 Hz at 2.7; none at 2.4 and 2.6; doc/calibration.md); tests/test_materials.py holds it to
#: doc/data/calibration.json.
PAPER_CALIBRATED_SCALE = 2.7


def _is_cf(value) -> bool:
    return isinstance(value, ng.CoefficientFunction)


class KorpasFit:
    """Sigmoid-plus-linear fit of lambda_par(T) (temperatures in K)."""

    def __init__(self, reference_temperature, linear_coefficient, transition_drop, transition_temperature,
                 transition_width):
        self.t_ref = reference_temperature
        self.a, self.drop = linear_coefficient, transition_drop
        self.t_c, self.w = transition_temperature, transition_width
        self.g_ref = self._g(np.float64(reference_temperature))

    def _g(self, t):
        exp = ng.exp if _is_cf(t) else np.exp
        return 1 - self.a * (t - KORPAS_DATA_REFERENCE) - self.drop / (1 + exp(-(t - self.t_c) / self.w))

    def __call__(self, temperature):
        """lambda_par at ``temperature`` (K): ndarray or CoefficientFunction."""
        return self._g(temperature) / self.g_ref


class TableLaw:
    """Monotone (PCHIP) interpolation of tabulated lambda_par(T), held constant outside the table."""

    def __init__(self, temperatures, stretches, reference_temperature):
        self.t = np.asarray(temperatures, dtype=float)
        self.s = np.asarray(stretches, dtype=float)
        self.interp = PchipInterpolator(self.t, self.s, extrapolate=False)
        t_ref = float(np.clip(reference_temperature, self.t[0], self.t[-1]))
        self.s_ref = float(self.interp(t_ref))

    def __call__(self, temperature):
        if not _is_cf(temperature):
            t = np.clip(np.asarray(temperature, dtype=float), self.t[0], self.t[-1])
            return self.interp(t) / self.s_ref
        # Piecewise cubic as nested IfPos, from the last interval down; the coefficients are PCHIP's own.
        c = self.interp.c  # shape (4, n_intervals): c[k, i] (t - t_i)^(3-k)
        result = ng.CoefficientFunction(self.s[-1])
        for i in reversed(range(len(self.t) - 1)):
            dt = temperature - self.t[i]
            cubic = ((c[0, i] * dt + c[1, i]) * dt + c[2, i]) * dt + c[3, i]
            result = ng.IfPos(temperature - self.t[i + 1], result, cubic)
        result = ng.IfPos(temperature - self.t[0], result, ng.CoefficientFunction(self.s[0]))
        return result / self.s_ref


class LinearLaw:
    """lambda_par = max(1 - a (T - T_ref), lambda_min)."""

    def __init__(self, reference_temperature, linear_coefficient, minimum_stretch):
        self.t_ref, self.a, self.s_min = reference_temperature, linear_coefficient, minimum_stretch

    def __call__(self, temperature):
        value = 1 - self.a * (temperature - self.t_ref)
        if _is_cf(temperature):
            return ng.IfPos(value - self.s_min, value, self.s_min)
        return np.maximum(value, self.s_min)


class ScaledLaw:
    """``law`` evaluated at T_ref + s (T - T_ref) (temperatures in K)."""

    def __init__(self, law, reference_temperature, scale):
        self.law, self.t_ref, self.scale = law, reference_temperature, scale

    def __call__(self, temperature):
        """lambda_par at ``temperature`` (K): ndarray or CoefficientFunction."""
        return self.law(self.t_ref + self.scale * (temperature - self.t_ref))


class CappedLaw:
    """``law`` at T_ref + s (T - T_ref), that effective temperature held smoothly below ``t_max``:
    T_eff = t_max - softplus(t_max - T_ref - s (T - T_ref)), softplus(z) = w log(1 + e^{z/w})."""

    def __init__(self, law, reference_temperature, scale, t_max, width):
        self.law, self.t_ref, self.scale, self.t_max, self.width = law, reference_temperature, scale, t_max, width

    def effective_temperature(self, temperature):
        """T_eff (K) of ``temperature`` (K): ndarray or CoefficientFunction."""
        z = (self.t_max - self.t_ref - self.scale * (temperature - self.t_ref)) / self.width
        if _is_cf(z):  # softplus written so that neither branch overflows: max(z, 0) + log(1 + e^-|z|)
            softplus = ng.IfPos(z, z, 0) + ng.log(1 + ng.exp(-ng.IfPos(z, z, -z)))
        else:
            softplus = np.logaddexp(0.0, z)
        return self.t_max - self.width * softplus

    def __call__(self, temperature):
        """lambda_par at ``temperature`` (K): ndarray or CoefficientFunction."""
        return self.law(self.effective_temperature(temperature))


def make_stretch_law(law):
    """Build the law described by a :class:`ngslce.scene.StretchLaw` (temperatures in K)."""
    if law.kind in ("korpas-fit", "paper-calibrated"):
        built = KorpasFit(law.reference_temperature, law.linear_coefficient, law.transition_drop,
                          law.transition_temperature, law.transition_width)
        if law.kind == "paper-calibrated":
            return CappedLaw(built, law.reference_temperature, PAPER_CALIBRATED_SCALE * law.temperature_scale,
                             KORPAS_DATA_MAXIMUM, CAP_WIDTH)
    elif law.kind == "table":
        built = TableLaw(law.temperatures, law.stretches, law.reference_temperature)
    elif law.kind == "linear":
        built = LinearLaw(law.reference_temperature, law.linear_coefficient, law.minimum_stretch)
    else:
        raise ValueError(f"solid.stretch_law.kind: unknown law {law.kind!r}")
    if law.temperature_scale == 1.0:
        return built
    return ScaledLaw(built, law.reference_temperature, law.temperature_scale)


def spontaneous_stretch_inverse(stretch, director):
    """F_s^-1 = (1/lambda) n (x) n + lambda (I - n (x) n) for a unit director n (2D, eq. 3 and 20)."""
    nn = ng.OuterProduct(director, director)
    return (1 / stretch) * nn + stretch * (ng.Id(2) - nn)


def lce_first_piola(F, stretch, director, shear_modulus, pressure):
    """S = mu F C_s^-1 - p cof F (paper eq. 7; J_s = det F_s = 1 in 2D), C_s = F_s^T F_s."""
    fs_inv = spontaneous_stretch_inverse(stretch, director)
    return shear_modulus * F * fs_inv * fs_inv.trans - pressure * cofactor(F)


def st_venant_kirchhoff_first_piola(F, shear_modulus, lame_lambda):
    """S = F (lambda tr E I + 2 mu E), E = (F^T F - I)/2 (plane strain)."""
    strain = 0.5 * (F.trans * F - ng.Id(2))
    return F * (lame_lambda * ng.Trace(strain) * ng.Id(2) + 2 * shear_modulus * strain)


def cofactor(F):
    """cof F = det(F) F^-T of a 2x2 matrix CoefficientFunction, written out (valid for singular F too).

    Also Nanson's map of a reference normal to the current area normal: n da = cof(F) N dA.
    """
    return ng.CoefficientFunction((F[1, 1], -F[1, 0], -F[0, 1], F[0, 0]), dims=(2, 2))
