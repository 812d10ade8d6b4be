"""The study and benchmark scripts stay runnable: they are not imported by the rest of the suite.

A syntax error that only Python >= 3.12 accepts (a line break inside an f-string's braces) and a
stand-in solver missing members the stepper had come to need both broke studies/benchmarks/fsi_step.py
unnoticed; these checks cost well under a second.
"""

from __future__ import annotations

import importlib.util
import py_compile
import types
from pathlib import Path

import ngsolve as ng
import numpy as np
import pytest
from netgen.geom2d import unit_square

from ngslce.contracts import StepNonlinearSolver
from ngslce.newton import NewtonSolver

STUDIES = Path(__file__).resolve().parents[1] / "studies"


@pytest.mark.parametrize("script", sorted(STUDIES.rglob("*.py")), ids=lambda p: str(p.relative_to(STUDIES)))
def test_script_compiles(script, tmp_path):
    py_compile.compile(str(script), cfile=str(tmp_path / "out.pyc"), doraise=True)


def _small_form():
    mesh = ng.Mesh(unit_square.GenerateMesh(maxh=0.5))
    space = ng.H1(mesh, order=1, dirichlet=".*")
    u, v = space.TnT()
    form = ng.BilinearForm(space)
    form += (ng.grad(u) * ng.grad(v) + u ** 3 * v - v) * ng.dx
    return form, space


def test_fsi_step_plain_newton_meets_the_stepper_contract():
    spec = importlib.util.spec_from_file_location("fsi_step", STUDIES / "benchmarks" / "fsi_step.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    form, space = _small_form()
    plain = module.PlainNewton(form, types.SimpleNamespace(space=space), maxerr=1e-12)
    assert isinstance(plain, StepNonlinearSolver)
    gf = ng.GridFunction(space)
    stats = plain.solve(gf, label="test", reference_norm=0.0, update_tolerance=None)
    assert stats.converged and stats.iterations >= 1


def test_newton_solver_meets_the_stepper_contract():
    form, space = _small_form()
    product = types.SimpleNamespace(space=space, requests={})
    assert isinstance(NewtonSolver(form, product, "umfpack"), StepNonlinearSolver)


def test_oscillation_cost_splits_work_by_step_size_changes():
    spec = importlib.util.spec_from_file_location("oscillation_cost",
                                                  STUDIES / "benchmarks" / "oscillation_cost.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    # dt changes at steps 2 and 5; the step after the first change refactorises
    work = np.array([(1.0, 0, 0), (1.0, 0, 0), (2.0, 5, 0), (2.0, 1, 1), (2.0, 0, 0), (1.0, 3, 0)])
    assert module.dt_change_accounting(work) == {
        "steps": 6, "dt_changes": 2, "krylov_on_new_dt": 8, "krylov_other": 1,
        "factorizations_after_new_dt": 1, "factorizations_other": 0}


def test_speed_targets_table_says_which_target_is_met():
    spec = importlib.util.spec_from_file_location("speed_targets", STUDIES / "benchmarks" / "speed_targets.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    load = {"commit": "abcdef123456", "load_average_start_end": [0.1, 1.2]}
    oscillation = {"records": [
        # 100 s over 1000 steps of a 20 ms floor: 5x (goal <= 4x: not met); 50 rejected: 5 % (met)
        {"level": "quick", "config": "shipped", "wall": 100.0, "steps": 1000, "floor": 0.02, "rejected": 50,
         "frequency": 10.02, **load},
        {"level": "quick", "config": "before", "wall": 300.0, "steps": 1000, "floor": 0.02, "rejected": 50,
         "frequency": 10.0, **load}]}  # frequency change 0.2 % (met)
    fsi = {"ratio": 41.0, "step_over_floor": 3.0, "ratio_without_first_step": 60.0,
           "step_over_floor_without_first_step": 2.0, **load}
    rows = {row.split(" | ")[0].lstrip("| "): row for row in module.table_rows(module.measured_values(oscillation, fsi))}
    assert "| 5 x | no |" in rows["oscillating step / its in-run floor, quick mesh, whole 2 s run"]
    assert "| yes |" in rows["rejected steps, % of accepted (quick)"]
    assert "| 0.2 % | yes |" in rows["second-half frequency, shipped vs before (%)"]
    assert "| 41 x | yes |" in rows["fsi_step: plain / ngslce, 10 steps incl. the first"]
    assert "not measured" in rows["wall of the 2 s oscillating run, default mesh (s)"]
    assert "abcdef12, load 0.1-1.2" in rows["fsi_step: ngslce step / floor, incl. the first"]
    assert "| 2 x | yes |" in rows["fsi_step: ngslce step / floor, without the first step"]


def test_sweep_throughput_sweep_file_is_a_valid_sweep(tmp_path):
    from ngslce.sweepspec import load_sweep

    spec = importlib.util.spec_from_file_location("sweep_throughput", STUDIES / "benchmarks" / "sweep_throughput.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    path = tmp_path / "sweep.toml"
    path.write_text(module.sweep_toml(4, 0.4))
    _, cases = load_sweep(path)  # refuses an unknown field or a value out of range
    intensities = [case.scene.light.peak_intensity for case in cases]
    assert intensities == pytest.approx([1.4e5, 1.6e5, 1.8e5, 2.0e5])
    assert all(case.scene.analysis.end_time == 0.4 and case.scene.mesh.beam_elements_along == 12 for case in cases)
