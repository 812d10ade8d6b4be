"""Turek-Hron CSM3 and FSI3 through the transient solver of the paper's scenes (ngslce.benchmarks).

Default run: the start of CSM3 against free fall, the FSI3 inflow ramp as the steps' Dirichlet data, and
the benchmark's mean / amplitude / frequency evaluation on a signal with known values. Slow: CSM3 and FSI3
at a coarse level against the published values (Turek & Hron 2006), with tolerances from the measured
errors of that level and of a finer one (studies/turek_hron_transient.py, doc/validation.md).
"""

import importlib.util
import json
import math
from pathlib import Path

import ngsolve as ng
import numpy as np
import pytest

from ngslce import units
from ngslce.benchmarks.turek_hron_transient import (Resolution, TransientTurekHron, compare, oscillation,
                                                    run_transient)
from ngslce.geometry.turek_hron import CHANNEL_HEIGHT
from ngslce.transient import TransientSolver

G = 2.0  # m/s^2, CSM3's gravity


def test_csm3_starts_in_free_fall():
    """Released from rest under gravity, the bar falls freely, u_y(A) = -g t^2 / 2, until a wave from the
    clamp reaches A. The fastest, the P-wave (c_p = sqrt((lambda + 2 mu) / rho) = 54.8 m/s), needs 6.4 ms
    for the 0.351 m; the run stops at 5 ms. Chung-Hulbert integrates a constant acceleration exactly
    from the consistent initial one, so what remains is the implicit scheme's precursor of the clamp's
    signal: measured 7e-13 (relative) at 5 ms, 2e-11 at 6 ms. The tolerance 1e-9 leaves 1000x to that
    and still fails for any error in mass, load or initial acceleration (a start with zero acceleration
    is off by 1/(2 n) after n steps)."""
    with ng.TaskManager():
        run = run_transient("CSM3", 0.005, Resolution(order=2, h_obstacle=0.005, dt=5e-4))
    assert run.steps == 10 and run.time[-1] == pytest.approx(0.005, rel=1e-12)
    free_fall = -0.5 * G * run.time**2
    assert np.abs(run.uy / free_fall - 1).max() < 1e-9
    assert np.abs(run.ux).max() < 1e-9 * np.abs(free_fall).max()


def test_fsi3_inflow_follows_the_ramp():
    """FSI3's inflow is the step's Dirichlet value: after every step the inlet velocity at mid-height is
    1.5 U(t_{n+1}) with U(t) = U (1 - cos(pi t / 2)) / 2 (the parabola is exact in P2: to round-off).
    A value extrapolated by the predictor (U_n + dt dU/dt_n) would be off by O(dt^2 U'') per step."""
    model = TransientTurekHron("FSI3", Resolution(h_max=0.1, h_obstacle=0.02, h_corner=None, dt=0.01))
    solver = TransientSolver(model)
    inlet = model.mesh(0.0, units.to_internal(CHANNEL_HEIGHT / 2, "length"))
    with ng.TaskManager():
        solver.initialize()
        for _ in range(3):
            solver.step()
            t = units.to_si(solver.time, "time")
            expected = 1.5 * 2.0 * 0.5 * (1 - math.cos(math.pi * t / 2))  # m/s
            v = units.to_si(np.array(model.product.component(model.state, "v")(inlet)), "velocity")
            assert v[0] == pytest.approx(expected, rel=1e-9) and abs(v[1]) < 1e-12
    assert model.ramp(units.to_internal(1.0, "time")) == pytest.approx(0.5, rel=1e-14)
    assert model.ramp(units.to_internal(2.5, "time")) == 1.0
    # the bar has not moved yet: the fluid is at Re < 1 and rho_f U' is tiny
    assert abs(model.displacement_at_a()[1]) < 1e-6


def test_oscillation_of_a_known_signal():
    """mean = (max + min)/2, amplitude = (max - min)/2, frequency: on -1 + 2 cos(2 pi f t) + 0.5 cos(4 pi f t)
    (max 1.5 at cos = 1, min -2.5 at cos = -1) with f = 5.3 Hz sampled at 1 ms: mean -0.5, amplitude 2 to
    the sampling error of the extrema (~(2 pi f dt)^2 / 8 relative, 1.4e-4), frequency to 1e-3 (the
    spectral peak of a 4 s window, refined to far below a bin)."""
    f = 5.3
    t = np.arange(0, 4.0, 1e-3)
    y = -1 + 2 * np.cos(2 * np.pi * f * t) + 0.5 * np.cos(4 * np.pi * f * t)
    result = oscillation(t, y)
    assert result.frequency == pytest.approx(f, rel=1e-3)
    assert result.mean == pytest.approx(-0.5, abs=1e-3 * 2)
    assert result.amplitude == pytest.approx(2.0, rel=1e-3)


STUDY = Path(__file__).resolve().parents[1] / "studies" / "turek_hron_transient.py"


def load_study():
    spec = importlib.util.spec_from_file_location("turek_hron_transient_study", STUDY)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_study_ci_mode(tmp_path):
    """The study in its CI mode: CSM3 on a 10 mm P2 mesh with 10 ms steps for 3 s, 3 steps of FSI3; its
    records, JSON, doc table and figure. That CSM3 level is measured within 0.2 % (means, amplitudes) and
    0.7 % (frequency) of the published values: asked within 1.5 %."""
    study = load_study()
    paths = study.run(quick="ci", output_dir=tmp_path)
    csm3, fsi3 = (study.record(p) for p in paths)
    assert (csm3["benchmark"], fsi3["benchmark"]) == ("CSM3", "FSI3")
    assert fsi3["quantities"] is None and fsi3["steps"] == 3  # 30 ms: nothing to evaluate yet
    errors = [e for q in csm3["quantities"].values() for e in q["relative_error"]]
    assert len(errors) == 6 and max(abs(e) for e in errors) < 1.5e-2, errors
    doc = tmp_path / "validation.md"
    doc.write_text("before\n" + "\n".join(study.MARKERS) + "\nafter\n")
    study.write([csm3, fsi3], tmp_path / "data" / "out.json", doc)
    text = doc.read_text()
    assert text.startswith("before\n") and text.endswith("after\n") and "| CSM3 | ci |" in text
    assert json.loads((tmp_path / "data" / "out.json").read_text())["records"][0]["level"] == "ci"
    png = study.plot(paths, tmp_path)
    assert png.exists() and png.stat().st_size > 20_000


def outside(errors: dict, tolerances: dict) -> list:
    """(quantity, measure, error, tolerance) of every relative error beyond its tolerance (None: not asked)."""
    names = ("mean", "amplitude", "frequency")
    return [(q, names[i], e, tol[i]) for q, tol in tolerances.items() for i, e in enumerate(errors[q]["error"])
            if tol[i] is not None and not abs(e) <= tol[i]]


def run_level(benchmark: str, level: str):
    """A level of the study, run as the study runs it; returns its comparison with the published values."""
    study = load_study()
    end = study.END_TIME[benchmark]
    threads = ng.GetNumThreads()
    ng.SetNumThreads(1)
    try:
        with ng.TaskManager():
            run = run_transient(benchmark, end, study.LEVELS[benchmark][level])
    finally:
        ng.SetNumThreads(threads)
    errors = compare(run, t_start=study.window_start(benchmark, end))
    print(f"\n{benchmark} {level}: {run.dofs} dofs, {run.steps} steps, {run.wall_time:.0f} s, errors "
          + ", ".join(f"{q} " + "/".join(f"{e:+.2e}" for e in c["error"]) for q, c in errors.items()))
    return errors


#: CSM3, (mean, amplitude, frequency) per quantity. Measured (doc/validation.md): this level (P2, h 5 mm,
#: dt 5 ms, 2716 unknowns) is within 0.5 % in means and amplitudes, -0.45 % in frequency. The fine level
#: (P3, h 2.5 mm, dt 2.5 ms) has -1.4 and -1.6 % in the means, -0.9 % in uy's amplitude, -0.45 % in
#: frequency, and P2 at h 5 mm with dt 2.5 ms lies within 0.2 % of it: the space discretisation is
#: converged, and the 1.7 % between dt = 5 and 2.5 ms is the time step's, through the slow drift of the
#: undamped swing's extremes from period to period (the benchmark takes them from the last one). The
#: published values move as much with their time step (ux's mean by 2.4 % from dt = 0.01 to 0.005 s).
#: Means and amplitudes: 2.5 %, this level's error and its time-step uncertainty. The frequency is
#: converged in h and dt to 0.02 %; its -0.45 % is an offset from the reference (whose own dt sequence
#: 1.0956, 1.0978, 1.0995 Hz still moves): 1 %.
CSM3_TOLERANCES = {"ux": (0.025, 0.025, 0.01), "uy": (0.025, 0.025, 0.01)}


@pytest.mark.slow
def test_csm3_coarse_level():
    """CSM3 at the study's coarse level for 6 s (~2 min)."""
    errors = run_level("CSM3", "coarse")
    assert not outside(errors, CSM3_TOLERANCES)


#: FSI3, (mean, amplitude, frequency) per quantity; the means of uy and lift are near zero (1.5 mm against
#: 34 mm, 2 N/m against 150 N/m) and not asked. Measured with the default skew-symmetric convection
#: (doc/validation.md), 8 s, analysed over the last second. This level (P2, h 60 / 10 / 2 mm, 12.6k
#: unknowns, dt 1 ms): ux -26 % in mean and +27 % in amplitude, uy amplitude +9.3 %, drag mean -1.5 %
#: and amplitude +57 %, lift amplitude +24 %; frequencies -0.01 % (ux, drag against 10.9 Hz) and +2.8 %
#: (uy, lift against 5.3 Hz; the later Featflow 5.46 Hz: -0.2 %). The medium level (P2, h 40 / 5 / 1 mm,
#: 29k unknowns) is within 2.1 % of every published value but drag's amplitude (+18 %) and lift's
#: (+9.8 %): refining h takes each error towards the reference (ux amplitude 27 -> 2 %, uy 9 -> -2 %,
#: drag 57 -> 18 %, lift 24 -> 10 %), so this level's error is spatial, chiefly the bar (two P2
#: triangles across it). Halving dt changed its values (convective form) by <= 0.3 % (displacements, lift) and
#: 1.1 % (drag amplitude); Newton's update test leaves noise of ~1 N/m on the forces, <= 0.8 % of their
#: amplitudes. The tolerances are the measured errors with a margin of a fifth of the error, at least
#: 1 point (those effects, and the ~1 s by which the onset of the swing, grown from round-off, may move).
FSI3_TOLERANCES = {"ux": (0.32, 0.33, 0.02), "uy": (None, 0.12, 0.04), "drag": (0.03, 0.69, 0.02),
                   "lift": (None, 0.29, 0.04)}


@pytest.mark.slow
def test_fsi3_coarse_level():
    """FSI3 at the study's coarse level from rest to the study's end (8 s), analysed over the last second
    (~30 min on the shared machine: 0.08 s per step of the nearly steady flow, 0.25 s of the swinging bar).
    Run in full, not from a stored developed state: it checks the ramp, the onset of the swing (from
    t ~ 4 s on this mesh) and its saturation (periodic from ~8 s), and a stored state would break with
    any change of mesh or space layout."""
    errors = run_level("FSI3", "coarse")
    assert not outside(errors, FSI3_TOLERANCES)
