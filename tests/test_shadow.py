"""Self-shadowing on the FE beam: the adapter between the deformed mesh and the exact 2D sweep."""

import math

import numpy as np
import pytest

from ngslce.optics.shadow import ShadowCaster
from ngslce.scene import loads_scene
from ngslce.simulation import Model
from ngslce.statics import solve_static

LENGTH_MM = 6.0


def bent_model(angle_deg):
    """The exact stress-free arc (verified to 1e-6 in test_arc) curling towards the light (-x)."""
    kappa = -math.radians(angle_deg) / (LENGTH_MM * 1e-3)
    model = Model(loads_scene(f"""
[mesh]
beam_elements_along = 24
along_grading = 1.0
[solid]
clamp = "exact-arc"
[actuation]
kind = "arc"
curvature = {kappa}
[analysis]
kind = "static"
load_steps = 4
"""))
    solve_static(model)
    return model


@pytest.mark.parametrize("angle", [60, 100, 150, 160, 170, 200, 250])
def test_curled_beam_shadows_its_clamp_region(angle):
    """Horizontal light: the front face at reference height X2 sits at angle k X2 on the arc; the ray
    towards the source re-enters the beam iff the arc reaches angle pi - k X2 (phi > pi - k X2). So the
    lit part of the front face within X2 in [0, 1 mm] has reference length clip((pi - phi)/k, 0, 1):
    all lit while the tip is above the light axis through the clamp region, dark once it is below."""
    model = bent_model(angle)
    caster = ShadowCaster(model, direction=(1.0, 0.0))
    caster.update()
    phi = math.radians(angle)
    k = phi / LENGTH_MM
    x2 = model.grid.x2
    facet_lengths = np.diff(x2)
    band = x2[1:] <= 1.0 + 1e-12  # facets within [0, 1 mm]
    lit = np.sum(caster.facets["front"][band] * facet_lengths[band])
    expected = np.clip((math.pi - phi) / k, 0.0, 1.0)
    # chords of 4 samples per cubic edge locate the shadow edge to ~1e-3 mm of reference length
    assert lit == pytest.approx(expected, abs=3e-3)
    # and the fields the light physics reads carry the same fractions, element row by row
    values = caster.fields["front"].vec.FV().NumPy()[caster.dofs[:, 0]]
    assert np.allclose(values, caster.facets["front"])


def test_straight_beam_is_lit_on_the_front_only():
    model = bent_model(0.0)
    caster = ShadowCaster(model, direction=(1.0, 0.0))
    caster.update()
    assert np.allclose(caster.facets["front"], 1.0)
    assert np.allclose(caster.facets["back"], 0.0)  # the back faces away (and is behind the beam)
    assert np.allclose(caster.facets["tip"], 0.0)  # parallel to the light: no screen length


def test_static_lit_beam_with_shadows_reaches_a_fixed_point():
    """A lit beam that curls far enough to shade itself: statics iterate shape and shadow together."""
    model = Model(loads_scene("[mesh]\nbeam_elements_along = 16\n[heat]\n[light]\n[analysis]\nkind = 'static'\n"
                              "load_steps = 4\n"))
    solve_static(model)
    tip = model.tip_displacement()
    assert tip[0] < -1.0  # mm: bent far towards the light
    assert model.update_shadow() <= 1e-6  # the converged shape casts the shadow it was solved with


def absorbed_energy(dt, end=40.0):
    """Light energy (J/m) absorbed in [0, end ms] by a dry beam under steep light (-80 deg, aimed at the
    clamp region): it bends, its own upper part shades the clamp region from t ~ 15 ms, it cools and
    swings back; the shadow, evaluated from the previous step, moves across the facets continuously."""
    from ngslce.diagnostics import Probes
    from ngslce.transient import TransientSolver

    angle = -80.0
    center = 9.0e-3 - math.tan(math.radians(angle)) * 12.47e-3  # the central ray crosses x_front at 9 mm
    model = Model(loads_scene(f"[mesh]\nbeam_elements_along = 12\n[heat]\n[light]\ndirection_deg = {angle}\n"
                              f"center_height = {center}\n[analysis]\nkind = 'transient'\n[time]\nadaptive = false\n"
                              # Newton to its residual tolerance: the test isolates the lag's error (the
                              # default update test leaves ~1e-4 of the step per step, as large as the
                              # differences measured here at dt = 0.125 ms)
                              "[solver]\nnewton_step_fraction = 0\n"))
    solver = TransientSolver(model)
    solver.dt = dt
    solver.initialize()
    probes = Probes(model)
    energy, power = 0.0, probes.record()["absorbed_power"]
    shaded = False
    while solver.time < end - 1e-9:
        solver.step()
        new = probes.record()["absorbed_power"]
        energy += 0.5 * (power + new) * dt * 1e-3
        power = new
        shaded = shaded or model.shadow.facets["front"].min() < 0.5
    assert shaded
    return energy


def test_lagged_shadow_coupling_converges_with_dt():
    """The shadow lags one step behind the shape: a first-order error, so halving dt should about halve
    the change of the absorbed energy (measured ratios 1.6, 2.0)."""
    energies = [absorbed_energy(dt) for dt in (1.0, 0.5, 0.25, 0.125)]
    changes = np.abs(np.diff(energies))
    assert np.all(changes[1:] < changes[:-1] / 1.4), energies
    assert changes[-1] < 2e-3 * energies[-1]  # the finest pair agrees to 0.2 %
