"""Spontaneous-stretch laws: the default fit against the measured data, and CF == numpy evaluation."""

import json
from pathlib import Path

import numpy as np
import ngsolve as ng
import pytest

from ngslce.materials import (CAP_WIDTH, KORPAS_DATA_MAXIMUM, PAPER_CALIBRATED_SCALE, CappedLaw, KorpasFit,
                              LinearLaw, TableLaw, make_stretch_law)
from ngslce.scene import loads_scene

# Measured means of Korpas et al. 2021 (doc/design.md §1), temperatures in C, normalised at 22 C.
MEASURED = {22: 1.000, 40: 0.9875, 50: 0.9802, 60: 0.9667, 70: 0.9437, 80: 0.9287, 90: 0.8778,
            100: 0.8183, 110: 0.5774, 120: 0.4867}


def test_korpas_fit_matches_the_measurements():
    law = make_stretch_law(loads_scene("[solid.stretch_law]\nreference_temperature = 295.15").solid.stretch_law)
    t = np.array(list(MEASURED)) + 273.15
    residual = law(t) - np.array(list(MEASURED.values()))
    # the fit's rms over 22-120 C is 0.012 (doc/design.md §1); allow the rms and a 3x larger worst point
    assert np.sqrt(np.mean(residual**2)) < 0.015
    assert np.abs(residual).max() < 0.04


def test_default_reference_is_the_initial_temperature():
    scene = loads_scene("")
    law = make_stretch_law(scene.solid.stretch_law)
    assert law(np.array(293.15)) == pytest.approx(1.0, abs=1e-14)


@pytest.mark.parametrize("law", [
    KorpasFit(293.15, 1.24e-3, 0.406, 378.25, 4.23),
    TableLaw([290, 320, 360, 390, 420], [1.0, 0.97, 0.9, 0.55, 0.5], 293.15),
    LinearLaw(293.15, 2e-3, 0.6),
    CappedLaw(KorpasFit(293.15, 1.24e-3, 0.406, 378.25, 4.23), 293.15, 3.0, KORPAS_DATA_MAXIMUM, CAP_WIDTH),
])
def test_coefficient_function_equals_numpy(law):
    mesh = ng.Mesh(ng.unit_square.GenerateMesh(maxh=0.5))
    temps = np.linspace(280, 430, 31)
    for t in temps:
        assert law(ng.Parameter(t))(mesh(0.2, 0.2)) == pytest.approx(float(law(np.array(t))), rel=1e-12, abs=1e-12)


def test_table_law_is_monotone_and_interpolates():
    t, s = [290, 320, 360, 390, 420], [1.0, 0.97, 0.9, 0.55, 0.5]
    law = TableLaw(t, s, 290)
    assert law(np.array(t)) == pytest.approx(s)
    fine = law(np.linspace(280, 430, 1000))
    assert np.all(np.diff(fine) <= 1e-15)  # PCHIP keeps monotone data monotone
    assert fine[0] == pytest.approx(1.0) and fine[-1] == pytest.approx(0.5)  # constant outside


def test_a_scaled_law_evaluates_the_law_at_the_scaled_rise():
    scene = loads_scene("[solid.stretch_law]\ntemperature_scale = 2.5\n")
    scaled, plain = make_stretch_law(scene.solid.stretch_law), make_stretch_law(loads_scene("").solid.stretch_law)
    t = np.linspace(293.15, 340.0, 9)
    assert scaled(t) == pytest.approx(plain(293.15 + 2.5 * (t - 293.15)), rel=1e-14)
    mesh = ng.Mesh(ng.unit_square.GenerateMesh(maxh=0.5))
    assert scaled(ng.Parameter(320.0))(mesh(0.2, 0.2)) == pytest.approx(float(scaled(np.array(320.0))), rel=1e-12)


LIT_DRY_BEAM = """
[mesh]
beam_elements_along = 12
[heat]
[light]
peak_intensity = {intensity}
[solid.stretch_law]
temperature_scale = {scale}
[analysis]
kind = "transient"
[time]
adaptive = false
dt_initial = 1e-3
dt_max = 1e-3
[solver]
newton_step_fraction = 0.0
newton_tolerance = 1e-12
compile = "plain"
"""


def test_a_scaled_law_moves_as_the_plain_law_at_the_scaled_intensity():
    """The heat problem is linear in T - T_ref with a source proportional to J_o (T_0 = T_env = T_ref):
    s times the temperature sensitivity at J_o is the plain law at s J_o. 15 fixed 1 ms steps of the dry
    lit beam at 7.2e5 W/m^2 heat its front by 85 K, to the Korpas transition (T_c = 378 K: the
    equivalence is asked where the law is most nonlinear); both solved by full Newton to a 1e-12 residual reduction, so they agree to
    round-off amplified by the solves: asked to 1e-7 relative in the tip, 1e-7 K in the rise."""
    from ngslce.simulation import Model
    from ngslce.transient import TransientSolver

    runs = {}
    for scale, intensity in ((4.0, 1.8e5), (1.0, 7.2e5)):
        model = Model(loads_scene(LIT_DRY_BEAM.format(intensity=intensity, scale=scale)))
        solver = TransientSolver(model)
        solver.initialize()
        for _ in range(15):
            solver.step()
        temperature = model.product.component(model.state, "T")
        reference = ng.GridFunction(temperature.space)
        reference.Set(293.15)  # T - T_ref as coefficients (the higher-order ones carry no offset)
        rise = temperature.vec.FV().NumPy() - reference.vec.FV().NumPy()
        runs[scale] = (np.array(model.tip_displacement()), rise)
    (tip_s, t_s), (tip_1, t_1) = runs[4.0], runs[1.0]
    print(f"\nmax rise {t_1.max():.1f} K, tip {tip_1} mm")
    assert t_1.max() > 70.0  # K: the front reaches the transition's steep part (measured rise 85.3 K)
    assert np.abs(tip_1).max() > 0.05  # mm: the beam bends
    assert tip_s == pytest.approx(tip_1, rel=1e-7, abs=1e-9)
    assert 4.0 * t_s == pytest.approx(t_1, rel=1e-7, abs=1e-7)


CALIBRATION = Path(__file__).resolve().parents[1] / "doc" / "data" / "calibration.json"


def test_the_shipped_scale_is_the_fitted_one():
    """PAPER_CALIBRATED_SCALE is typed in ngslce/materials.py; the study fitted it (doc/data/calibration.json,
    rounded to three digits there): the two must not drift apart."""
    fitted = json.loads(CALIBRATION.read_text())
    assert fitted["scale"] == PAPER_CALIBRATED_SCALE


def test_the_paper_calibrated_law_keeps_the_shape_of_measured_lce():
    """Monotone (no re-expansion on heating), smooth, 1 at T_ref, and its contraction bounded by the
    Korpas data's at their last temperature (120 C, ~52 %) however hot the beam gets; below the cap it
    is the Korpas fit at the scaled rise (the cap moves T_eff by < 1e-2 K 12 K below it)."""
    law = make_stretch_law(loads_scene('[solid.stretch_law]\nkind = "paper-calibrated"').solid.stretch_law)
    korpas = KorpasFit(293.15, 1.24e-3, 0.406, 378.25, 4.23)
    t = np.linspace(293.15, 293.15 + 400.0, 40001)
    lam = law(t)
    assert lam[0] == pytest.approx(1.0, abs=1e-12)
    assert np.all(np.diff(lam) <= 1e-15)  # monotone
    floor = float(korpas(np.array(KORPAS_DATA_MAXIMUM)))
    assert floor == pytest.approx(0.4867, abs=0.012)  # the data at 120 C, within the fit's rms misfit
    assert lam.min() >= floor - 1e-12 and lam[-1] == pytest.approx(floor, abs=1e-9)
    # smooth: the slope changes by less than its own scale over one step of the fine grid (no kink)
    slope = np.diff(lam) / np.diff(t)
    assert np.abs(np.diff(slope)).max() < 1e-2 * np.abs(slope).max()
    below = t < 293.15 + (KORPAS_DATA_MAXIMUM - 12.0 - 293.15) / PAPER_CALIBRATED_SCALE
    scaled = korpas(293.15 + PAPER_CALIBRATED_SCALE * (t[below] - 293.15))
    assert lam[below] == pytest.approx(scaled, abs=2e-4)  # the slope there, < 0.02 /K, times 5e-3 K


def test_the_paper_calibrated_law_takes_no_korpas_parameters():
    from ngslce.scene import SceneError

    with pytest.raises(SceneError, match="transition_temperature"):
        loads_scene('[solid.stretch_law]\nkind = "paper-calibrated"\ntransition_temperature = 360.0')
