"""A coarse, CI-sized version of the paper's Fig. 5 scene bends towards the light, is shadowed, swings back.

The scene is the demo's (ngslce/data/demo.toml: the submerged 6 mm beam on a coarse mesh, the light
raised to 35,000 mW/cm^2 so that the beam overshoots below the light axis; with our default
lambda_par(T) law the paper's 18,000 mW/cm^2 leaves it static, see doc/results_paper.md), cut to the
first shadowing cycle (about 1-1.5 min on 2 cores). The checks are geometric statements about the
light sheet (centre x2o, width sigma) and the recorded tip position, and the cooling time across the
thickness from Table 1; no number is taken from an earlier run.
"""

import dataclasses
from importlib import resources

import numpy as np
import pytest

# the first cycle: the beam bends, is shadowed from t ~ 0.11 s and is back up by t ~ 0.15 s (measured
# on this scene; the checks below do not use these times)
END_TIME = 0.2


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    from ngslce.io import read_results
    from ngslce.run import run_scene
    from ngslce.scene import load_scene

    with resources.as_file(resources.files("ngslce") / "data" / "demo.toml") as path:
        scene = load_scene(path)
    scene = scene.replace(analysis=dataclasses.replace(scene.analysis, end_time=END_TIME),
                          output=dataclasses.replace(scene.output, png=False))
    out = run_scene(scene, tmp_path_factory.mktemp("paper") / "fig5_ci.h5", progress=False)
    res = read_results(out)
    assert res["attrs"]["status"] == "completed"
    return res


def _light(res):
    light = res["scene_resolved"]["light"]
    return light["center_height"], light["sigma"]


def _crossing(res) -> int:
    """Index of the first sample with the tip below the light's central ray (height x2o)."""
    below = np.flatnonzero(res["timeseries"]["tip_position"][:, 1] < _light(res)[0])
    assert below.size, "the tip never passed below the light axis"
    return int(below[0])


def test_scene_is_submerged_fig5_beam(run):
    sc = run["scene_resolved"]
    assert sc["fluid"] is not None and sc["light"]["self_shadowing"]
    assert sc["geometry"]["beam_length"] == pytest.approx(6e-3)
    assert run["model"]["attrs"]["physics"] == "solid,heat,light,fluid,mesh_motion"


def test_bends_towards_the_light_and_below_its_axis(run):
    ts = run["timeseries"]
    x2o, _ = _light(run)
    length = run["scene_resolved"]["geometry"]["beam_length"]
    # the light comes from -x: the tip moves that way, by more than half the beam length (the tip can
    # only get below the axis, 0.5 mm above the clamp, by bending the beam past the horizontal)
    assert ts["tip_displacement"][:, 0].min() < -0.5 * length
    assert ts["tip_position"][:, 1].min() < x2o


def test_shadowed_only_once_the_tip_is_low(run):
    ts = run["timeseries"]
    x2o, sigma = _light(run)
    tip_y, power = ts["tip_position"][:, 1], ts["absorbed_power"]
    p0 = power[0]
    # Before the tip first comes within 4 sigma of the axis, the beam is monotone in height and its outer
    # part lies above the whole sheet (99.99 % of a Gaussian's power lies within +-4 sigma): nothing
    # shades the lit face. The intercepted power is then invariant (J cos(theta) over the lit arclength
    # is J over its projected height), to the quadrature error of the absorbed-power integral (< 1e-3,
    # tests/test_dry_beam.py): a 1 % band is far wider than both.
    high = np.flatnonzero(tip_y < x2o + 4 * sigma)
    assert high.size, "the tip never came near the light axis"
    first_near = high[0]
    assert first_near > 0
    assert np.all(power[:first_near] > 0.99 * p0)
    # Once the tip is below the axis, the outer part of the beam crosses the sheet's central ray on the
    # light side of the clamp and blocks at least the rays between the tip's height and the bend,
    # i.e. the upper half of the sheet (50 % of its power), more as the tip sinks. Require a drop by half.
    below = np.flatnonzero(tip_y < x2o)
    assert below.size, "the tip never passed below the light axis"
    assert power[below].min() < 0.5 * p0


def test_cools_in_the_shadow(run):
    ts, sc = run["timeseries"], run["scene_resolved"]
    t, power, k_s = ts["time"], ts["absorbed_power"], ts["spontaneous_curvature"]
    crossing = _crossing(run)
    dark = np.flatnonzero(power < 0.5 * power[0])
    dark = dark[dark >= crossing]
    assert dark.size, "the absorbed power never fell by half after the tip passed below the light axis"
    # k_s measures the temperature difference across the thickness. Its transient part decays on the
    # slowest through-thickness diffusion time tau = H^2 / (pi^2 k_perp / (rho C)) (4.1 ms for Table 1):
    # after 3 tau it is down to e^-3 = 5 %, and the quasi-steady part follows the absorbed power, here
    # below half the lit power (k_s grows faster than linearly with the difference near T_c, so it drops
    # by more than half). Less than 0.6 of the lit curvature (its maximum before the crossing) must remain.
    tau = sc["geometry"]["beam_thickness"] ** 2 / (
        np.pi ** 2 * sc["heat"]["conductivity_perpendicular"] / (sc["solid"]["density"] * sc["heat"]["specific_heat"]))
    late = dark[t[dark] >= t[dark[0]] + 3 * tau]
    assert late.size, f"shadowed for less than 3 tau = {3 * tau:.4f} s"
    assert k_s[late].min() < 0.6 * k_s[:crossing].max()


def test_swings_back_and_is_lit_again(run):
    ts = run["timeseries"]
    x2o, sigma = _light(run)
    length = run["scene_resolved"]["geometry"]["beam_length"]
    t, tip_y, power = ts["time"], ts["tip_position"][:, 1], ts["absorbed_power"]
    dx = ts["tip_displacement"][:, 0]
    crossing = _crossing(run)  # first passage below the light axis
    # with its clamp region cooled the beam unbends: after its farthest excursion towards the light, the
    # tip's x displacement increases again, by more than a quarter of the beam length ...
    k_min = crossing + int(np.argmin(dx[crossing:]))
    assert k_min < len(t) - 1, "the tip was still moving towards the light at the end"
    assert dx[k_min:].max() - dx[k_min] > 0.25 * length
    # ... and the tip rises out of the sheet (above x2o + 4 sigma), which lights the clamp region again
    k_up = k_min + int(np.argmax(tip_y[k_min:]))
    assert tip_y[k_up] > x2o + 4 * sigma
    assert power[k_up] > 0.99 * power[0]
