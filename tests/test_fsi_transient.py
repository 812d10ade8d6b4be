"""End to end: the submerged beam lit by the paper's light (scene studies/scenes/fsi_paper.toml, shortened),
against the same beam dry.

Over the first 10 ms the light's sudden heating of the front skin bends the lit band towards the light;
the dry beam answers with a whip of its free part (tip +0.07 mm at 4 ms) and then swings towards the light
(-0.4 mm at 10 ms); in water the added mass (~ rho_f L / (rho_s H) = 70 times the beam's) slows all of
it: measured max |tip x| 0.05 mm against 0.40 mm dry. The mesh quality is recorded every step (measured
min det 0.97). Cost (default mesh, 9.5k dofs): see the results' timeseries attributes (printed).
"""

from pathlib import Path

import numpy as np
import pytest

from ngslce.io import read_results
from ngslce.run import run_scene
from ngslce.scene import load_scene

SCENE = Path(__file__).parents[1] / "studies" / "scenes" / "fsi_paper.toml"


def run(tmp_path, end_time, fluid=True):
    scene = load_scene(SCENE)
    changes = {"analysis": scene.analysis.__class__(kind="transient", end_time=end_time)}
    if not fluid:
        changes |= {"fluid": None, "mesh_motion": None}
    name = "wet" if fluid else "dry"
    return read_results(run_scene(scene.replace(**changes), tmp_path / f"{name}.h5", progress=False))


def summary(results):
    attrs = results["timeseries"]["attrs"]
    steps = attrs["steps"]
    return (f"{results['model']['attrs']['dofs']} dofs, {steps} steps, Newton {attrs['newton_iterations'] / steps:.1f}"
            f"/step, factorisations {attrs['factorizations'] / steps:.2f}/step, per step: residuals "
            f"{attrs['time_residual_s'] / steps:.3f} s, assembly {attrs['time_assembly_s'] / steps:.3f} s, "
            f"factorisation {attrs['time_factorization_s'] / steps:.3f} s, solves {attrs['time_solve_s'] / steps:.3f} s")


def test_water_damps_the_lit_beam(tmp_path):
    wet, dry = run(tmp_path, 0.01), run(tmp_path, 0.01, fluid=False)
    print("\nwet:", summary(wet), "\ndry:", summary(dry))
    series = wet["timeseries"]
    assert wet["attrs"]["status"] == "completed"
    assert np.all(series["mesh_min_det"] > 0.9) and np.all(series["mesh_min_det"] <= 1.0)
    assert series["mesh_min_det"][-1] < 1.0 - 1e-4  # the mesh follows the beam
    assert "mesh_min_det" not in dry["timeseries"]
    wet_x = np.abs(series["tip_displacement"][:, 0]).max()
    dry_x = np.abs(dry["timeseries"]["tip_displacement"][:, 0]).max()
    print(f"max |tip x|: wet {wet_x:.3e} m, dry {dry_x:.3e} m")
    assert wet_x < 0.3 * dry_x
    # the lit front face heats alike (the fluid does not change the heat model): within 10 %
    wet_t, dry_t = series["front_temperature"][-1], dry["timeseries"]["front_temperature"][-1]
    assert abs(wet_t - dry_t) < 0.1 * (dry_t - 293.15)


@pytest.mark.slow
def test_lit_beam_in_water_for_a_tenth_of_a_second(tmp_path):
    wet = run(tmp_path, 0.1)
    print("\n", summary(wet))
    series = wet["timeseries"]
    print("tip (m) every 10 ms:", series["tip_displacement"][:: max(1, len(series["time"]) // 10)].tolist())
    print("min det:", series["mesh_min_det"].min())
    assert wet["attrs"]["status"] == "completed" and series["mesh_min_det"].min() > 0.5
