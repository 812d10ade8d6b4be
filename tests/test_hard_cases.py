"""The hard-case suite (issue 13.1): scenes far from the paper's either run or stop cleanly.

Each case of studies/hard_cases.py runs in its CI variant (coarse mesh, a few hundredths of a second;
~2.5 min for all on one core) and its verdict and message are asserted; the full variants are marked
slow. The contact stop, the unresolved-absorption warning and the inverted-mesh stop they rely on are
tested on their own first (cheap).
"""

import importlib.util
import math
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from ngslce.contact import ContactStop, _point_segment_distances, contact_gap
from ngslce.driver import MeshInverted, _guard
from ngslce.scene import loads_scene
from ngslce.scene_checks import resolution_warnings

STUDY = Path(__file__).resolve().parents[1] / "studies" / "hard_cases.py"


def load_study():
    spec = importlib.util.spec_from_file_location("hard_cases", STUDY)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


hc = load_study()
CASES = {case.name: case for case in hc.CASES}


# ---------------------------------------------------------------- the pieces the cases rely on
def test_point_segment_distances():
    points = np.array([[0.0, 1.0], [3.0, 0.0], [-2.0, 0.0]])
    a, b = np.array([[-1.0, 0.0]]), np.array([[1.0, 0.0]])
    assert _point_segment_distances(points, a, b)[:, 0] == pytest.approx([1.0, 2.0, 1.0])


def test_contact_gap_is_half_the_fluid_element_or_the_thickness_dry(scene_from):
    assert contact_gap(scene_from("[fluid]\n[mesh]\nfluid_h_beam = 4e-4\n")) == pytest.approx(0.2)  # mm
    assert contact_gap(scene_from("")) == pytest.approx(0.06)  # H = 60 um, dry


def arc(degrees, length=6e-3):
    return loads_scene(f"""
[geometry]
beam_length = {length}
[mesh]
beam_elements_along = 16
[actuation]
kind = "arc"
curvature = {math.radians(degrees) / length}
[solid]
clamp = "exact-arc"
[analysis]
kind = "static"
""")


def test_a_beam_curled_onto_its_clamp_stops_saying_so():
    """Dry, the exact arc of 6 mm at 358 deg brings the tip's inner corner 0.033 mm from the clamp's
    (2 deg at radius 0.93 mm), below the dry contact gap H = 0.06 mm."""
    from ngslce.contact import ClearanceCheck
    from ngslce.simulation import Model
    from ngslce.statics import solve_static

    with pytest.raises(ContactStop, match=r"came within 0\.0\d+ mm of its own clamp; contact is not "
                                          r"modelled.*contact gap 0\.06 mm \(the beam thickness\)"):
        solve_static(Model(arc(358.0)))
    # at 300 deg (R = 1.15 mm) the tip is 1.1 mm from the clamp: clear; the nearest pair is then two
    # points of the inner face s_min apart along the beam, 2 R_in sin(s_min / 2R) apart
    model = Model(arc(300.0))
    solve_static(model)
    check = ClearanceCheck(model)
    radius = 6 / math.radians(300)
    inner = 2 * (radius - 0.03) * math.sin(check.s_min / (2 * radius))
    assert check.clearances()["self"][0] == pytest.approx(inner, rel=0.02)
    # the k-d tree's search for gaps below a bound finds the same pair; below a much smaller bound
    # (shorter than the outline's segments, which it must allow for) it finds nothing
    assert check.clearances(within=1.5 * inner)["self"] == check.clearances()["self"]
    assert check.clearances(within=0.1)["self"][0] == math.inf
    assert check.violation("load 1") is None
    straight = ClearanceCheck(Model(arc(0.0)))
    assert straight.clearances()["self"][0] >= straight.s_min * (1 - 1e-9)  # pairs closer along are skipped


def test_an_inverted_water_mesh_stops_the_run_naming_the_cause():
    model = SimpleNamespace(mesh_min_det=lambda: -0.04, mesh_motion=object(),  # a water mesh folded
                            scene=SimpleNamespace(mesh_motion=SimpleNamespace(remesh_min_det=0.3)))
    solver = SimpleNamespace(model=model, time=9.625, stats=SimpleNamespace(
        remeshing_stopped="remeshing failed at t = 0.009273 s: the polygon crosses itself"))
    with pytest.raises(MeshInverted, match=r"t = 0\.009625 s: the water's mesh inverted \(min det -0\.04 <= 0\); "
                                           r"remeshing failed at t = 0\.009273 s"):
        _guard(solver, None)
    solver.stats.remeshing_stopped = ""
    with pytest.raises(MeshInverted, match=r"above mesh_motion\.remesh_min_det = 0\.3 to inverted: lower "
                                           r"time\.dt_max"):
        _guard(solver, None)


@pytest.mark.parametrize("depth, across, warned, needed", [
    (5e-6, 3, False, None),  # the paper's d_r on the default mesh: bound 0.011
    (3e-6, 3, False, None),  # bound 0.083 < 0.1
    (1e-6, 3, True, "beam_elements_across = 7"),  # bound 6.8
    (1e-6, 7, False, None),  # the resolution the warning names is enough
    (1e-7, 3, True, "more than 64 across"),
])
def test_an_unresolved_absorption_layer_is_warned_with_the_resolution_it_needs(depth, across, warned, needed):
    scene = loads_scene(f"[mesh]\nbeam_elements_across = {across}\n[heat]\n[light]\npenetration_depth = {depth}\n")
    warnings = resolution_warnings(scene)
    assert bool(warnings) == warned, warnings
    if warned:
        assert f"light.penetration_depth = {depth:g} m is not resolved" in warnings[0]
        assert needed in warnings[0]
    assert resolution_warnings(loads_scene("[heat]\n")) == []  # no light, nothing to resolve


# ---------------------------------------------------------------- the cases, CI variants
#: what each CI variant must show besides its verdict (its message, warnings, remeshes, speeds)
def _check_details(rec):
    name = rec["case"]
    if name == "intense light":
        # the band's mean front temperature (over +-3 sigma, where a Gaussian averages 0.42 of its peak)
        # rises by > 50 K in 8 ms: the band's centre is past T_c = 378 K (measured: 351 K)
        assert rec["max_front_temperature"] > 293.15 + 50
    elif name.startswith("L = "):
        assert rec["remeshes"] >= 2 and rec["load"] == 1.0  # curled to 330 deg, meshed anew twice
        # the tip edge turned (clockwise) by the prescribed 330 deg, less the few degrees the physical
        # clamp's root rotation and the 8 coarse elements take off the exact arc (measured: 329, 328)
        assert -335 < rec["tip_rotation_deg"] < -320
    elif name == "Navier-Stokes at 10x the paper's speed":  # 10 ms of the resonant build-up: already
        assert rec["max_tip_speed"] > hc.PAPER_TIP_SPEED  # faster than the paper's tips
    elif name == "tip at the tank wall":
        assert "the beam came within" in rec["message"] and "of the tank's left wall" in rec["message"]
        assert "contact is not modelled" in rec["message"]
        assert rec["checkpoint_time_s"] == pytest.approx(rec["end_time_s"], rel=1e-12)  # the stop's state
    elif name == "d_r = 1 um":
        assert "light.penetration_depth = 1e-06 m is not resolved" in rec["warnings"]
        assert "beam_elements_across = 7" in rec["warnings"]
    elif name == "H = 200 um":  # 3 elements across 200 um: 40 um at the faces, 5 um not resolved
        assert "light.penetration_depth = 5e-06 m is not resolved" in rec["warnings"]
    elif name == "gravity, L = 15 mm":  # a contact stop, or a stall 0.35 mm from the wall that says so
        assert "contact is not modelled" in rec["message"] and "left wall" in rec["message"]
    if name not in ("d_r = 1 um", "H = 200 um"):
        assert rec["warnings"] == ""


@pytest.mark.parametrize("name", [name for name, case in CASES.items() if case.ci_runs])
def test_hard_case_ci_variant(tmp_path, name):
    case = CASES[name]
    ran = hc.run_case(case, "ci", tmp_path)
    rec = hc.judge(case, "ci", tmp_path, ran)
    assert rec["verdict"] == case.expect, rec
    assert not rec["problems"], rec["problems"]
    _check_details(rec)


def test_a_broken_results_file_is_judged_fails(tmp_path):
    case = CASES["viscosity 1 Pa s"]
    hc.results_path(case, "ci", tmp_path).write_bytes(b"not hdf5")
    rec = hc.judge(case, "ci", tmp_path, {"outcome": "returned", "wall_s": 0.0})
    assert rec["verdict"] == "FAILS" and "unreadable" in rec["message"]


# ---------------------------------------------------------------- full variants
@pytest.mark.slow
@pytest.mark.parametrize("name", list(CASES))
def test_hard_case_full_variant(tmp_path, name):
    case = CASES[name]
    rec = hc.judge(case, "full", tmp_path, hc.run_case(case, "full", tmp_path))
    assert rec["verdict"] == (case.expect_full or case.expect), rec
    if name == "Navier-Stokes at 10x the paper's speed":  # what the case is for (measured: 3.4 m/s, 19x)
        assert rec["max_tip_speed"] > 10 * hc.PAPER_TIP_SPEED


def test_every_case_and_variant_has_its_own_results_file():
    names = {hc.results_path(case, variant).name for case in hc.CASES for variant in ("ci", "full")}
    assert len(names) == 2 * len(hc.CASES)  # "+60" and "-60" once shared one
