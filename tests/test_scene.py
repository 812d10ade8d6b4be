"""Scene loading: defaults from the paper, physics switches, and errors that name the field."""

import dataclasses
import math

import pytest

from ngslce.scene import Scene, SceneError, load_scene, loads_scene


def test_defaults_reproduce_table_1():
    """The paper's Table 1 and §3 values (not computed by ngslce: typed in from the paper)."""
    s = loads_scene("[heat]\n[light]\n[fluid]\n")
    g, solid, heat, light, fluid = s.geometry, s.solid, s.heat, s.light, s.fluid
    assert (g.tank_width, g.tank_height, g.beam_width, g.beam_thickness) == (25e-3, 25e-3, 1e-3, 60e-6)
    assert (solid.youngs_modulus, solid.density) == (5e6, 1400.0)
    assert (heat.specific_heat, heat.conductivity_parallel, heat.conductivity_perpendicular) == (1600, 0.8, 0.2)
    assert (heat.heat_transfer_coefficient, heat.environment_temperature, heat.initial_temperature) == (
        900, 293.15, 293.15)
    assert (light.penetration_depth, light.center_height, light.sigma, light.direction_deg) == (
        5e-6, 8.5e-3, 0.265e-3, 0.0)
    assert math.isclose(light.peak_intensity, 18000 * 10)  # 18,000 mW/cm^2 in W/m^2
    assert (fluid.density, fluid.viscosity, fluid.model) == (1000, 1e-3, "stokes")
    assert s.mesh_motion is not None and (s.mesh_motion.c1, s.mesh_motion.c2, s.mesh_motion.c3) == (1, 100, 0)


def test_absent_or_disabled_physics_is_none():
    s = loads_scene("[heat]\nenabled = false\n")
    assert s.heat is None and s.light is None and s.fluid is None and s.physics == ["solid"]
    s = loads_scene("[heat]\n[light]\n")
    assert s.physics == ["solid", "heat", "light"]


@pytest.mark.parametrize("text, field", [
    ("[geometry]\nbeam_length = -6e-3", "geometry.beam_length"),
    ("[geometry]\nbeam_thickness = 0.0", "geometry.beam_thickness"),
    ("[geometry]\ntank_width = 0", "geometry.tank_width"),
    ("[geometry]\nbeam_length = 0.02", "geometry.beam_length"),  # longer than the tank above the clamp
    ("[geometry]\nclamp_x = -1e-3", "geometry.clamp_x"),  # clamp outside the tank
    ("[geometry]\nclamp_y = 0.03", "geometry.clamp_y"),
    ("[geometry]\nbeam_lenght = 6e-3", "geometry.beam_lenght"),  # unknown key (typo)
    ("[geometry]\nbeam_length = 'six'", "geometry.beam_length"),  # wrong type
    ("[mesh]\nsolid_order = 2.5", "mesh.solid_order"),
    ("[mesh]\nbeam_elements_across = 0", "mesh.beam_elements_across"),
    ("[solid]\nmodel = 'hookean'", "solid.model"),
    ("[solid]\nmodel = 'st-venant-kirchhoff'", "solid.poisson_ratio"),
    ("[solid.stretch_law]\nkind = 'table'\ntemperatures = [300, 290]\nstretches = [1, 0.9]",
     "solid.stretch_law.temperatures"),
    ("[solid.stretch_law]\nkind = 'linear'\ntransition_width = 3.0", "solid.stretch_law.transition_width"),
    ("[heat]\n[light]\npeak_intensity = -1.0", "light.peak_intensity"),
    ("[heat]\n[light]\nsigma = 0.0", "light.sigma"),
    ("[heat]\n[light]\npenetration_depth = 0.0", "light.penetration_depth"),
    ("[heat]\n[light]\npenetration_depth = -5e-6", "light.penetration_depth"),
    ("[time]\nrho_inf = 1.5", "time.rho_inf"),
    ("[time]\nrho_inf = -0.1", "time.rho_inf"),
    ("[time]\ndt_initial = 1.0", "time.dt_initial"),
    ("[light]\n", "light"),  # light without heat
    ("[heat]\nenabled = 'yes'", "heat.enabled"),
    ("[fluid]\nviscosity = 0.0", "fluid.viscosity"),
    ("[fluid]\nmodel = 'euler'", "fluid.model"),
    ("[mesh_motion]\n", "mesh_motion"),  # a moving mesh without a fluid
    ("[unknown_table]\n", "unknown_table"),
    ("[actuation]\n[heat]\n", "actuation"),
    ("[solid]\nclamp = 'exact-arc'", "solid.clamp"),
    ("[solid]\nstretch_law = 'table'", "solid.stretch_law"),  # a value where a table belongs (fuzzing)
    ("[output]\npath = ''", "output.path"),
    ("[solver]\non_new_dt = 'gmres'", "solver.factorizations"),  # the default 12 kept need 'refactorise'
    ("[solver]\nfactorizations = 0", "solver.factorizations"),
    ("[time]\ndt_ladder = -1", "time.dt_ladder"),
])
def test_bad_input_names_the_field(text, field):
    with pytest.raises(SceneError) as err:
        loads_scene(text)
    assert str(err.value).startswith(field + ":"), str(err.value)
    assert err.value.field == field


def test_range_is_stated_in_the_message():
    with pytest.raises(SceneError, match=r"must be >= 0 and <= 1"):
        loads_scene("[time]\nrho_inf = 2.0")
    with pytest.raises(SceneError, match=r"must be > 0 \(m\)"):
        loads_scene("[geometry]\nbeam_length = -1.0")


def test_errors_come_before_meshing(monkeypatch):
    """A bad scene never reaches the mesher."""
    import ngslce.geometry

    def fail(*args, **kwargs):
        raise AssertionError("meshing was attempted")

    monkeypatch.setattr(ngslce.geometry, "build_mesh", fail)
    with pytest.raises(SceneError):
        loads_scene("[geometry]\nbeam_length = 1.0")


def test_load_scene_keeps_the_source(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text("name = 'x'\n[geometry]\nbeam_length = 8e-3\n")
    s = load_scene(path)
    assert s.name == "x" and s.geometry.beam_length == 8e-3 and "beam_length" in s.source
    path.write_text("[geometry\n")
    with pytest.raises(SceneError, match="not valid TOML"):
        load_scene(path)


def test_shipped_scenes_load():
    """Every scene file the project ships is valid (a typo there would only surface at run time)."""
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    files = sorted((root / "studies" / "scenes").glob("*.toml")) + sorted((root / "ngslce" / "data").glob("*.toml"))
    assert len(files) >= 5
    for path in files:
        scene = load_scene(path)
        assert scene.name == path.stem, path


def test_mesh_level_sets_its_values_and_given_fields_win():
    from ngslce.resolution import RESOLUTION_LEVELS
    from ngslce.tomlwrite import scene_toml

    fine = loads_scene('[mesh]\nlevel = "fine"\n').mesh
    for key, value in RESOLUTION_LEVELS["fine"].items():
        assert getattr(fine, key) == value
    assert loads_scene("").mesh.level is None and loads_scene('[mesh]\nlevel = "default"\n').mesh.beam_elements_along == 24
    mixed = loads_scene('[mesh]\nlevel = "fine"\nfluid_order = 2\nsolid_order = 4\n')
    assert (mixed.mesh.fluid_order, mixed.mesh.solid_order, mixed.mesh.beam_elements_along) == (2, 4, 36)
    # written back and read again it is the same scene, the override of a level's value by the
    # field's default (fluid_order = 2) included
    again = loads_scene(scene_toml(dataclasses.replace(mixed, source="")))
    assert dataclasses.replace(again, source="") == dataclasses.replace(mixed, source="")
    assert Scene().at_resolution("quick", solid_order=2).mesh == loads_scene(
        '[mesh]\nlevel = "quick"\nsolid_order = 2\n').mesh
    with pytest.raises(SceneError, match=r"mesh\.level.*'quick', 'default', 'fine', 'extra-fine'"):
        loads_scene('[mesh]\nlevel = "superfine"\n')
