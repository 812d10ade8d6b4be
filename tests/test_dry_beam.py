"""The dry lit beam: heat against a closed form, free vibration in time, ring-down, restart."""

import numpy as np
import ngsolve as ng
import pytest

from ngslce.analysis import dominant_frequencies
from ngslce.fields import StateView
from ngslce.io import read_results
from ngslce.modal import modal_analysis
from ngslce.run import run_scene
from ngslce.scene import loads_scene
from ngslce.simulation import Model
from ngslce.statics import solve_static
from ngslce.transient import TransientSolver

# Table 1 (SI): the closed form below uses these, not ngslce's internals
J0, DR, K_PERP, H_CONV, H, T_ENV = 1.8e5, 5e-6, 0.2, 900.0, 60e-6, 293.15


def steady_profile(x):
    """T(x) across the thickness (x from the lit face, m) for k T'' = -(J0/d_r) e^(-x/d_r) with
    convective faces, -k T'(0) = h (T_env - T(0)) and k T'(H) = h (T_env - T(H)):
    T = A + B x - (J0 d_r / k) e^(-x/d_r), A and B from the two flux conditions."""
    E = np.exp(-H / DR)
    lhs = np.array([[H_CONV, -K_PERP], [H_CONV, K_PERP + H_CONV * H]])
    rhs = np.array([H_CONV * T_ENV + J0 + H_CONV * J0 * DR / K_PERP,
                    H_CONV * T_ENV - J0 * E + H_CONV * J0 * DR / K_PERP * E])
    A, B = np.linalg.solve(lhs, rhs)
    return A + B * x - J0 * DR / K_PERP * np.exp(-x / DR)


def straight_lit_beam():
    """Uniform light (sigma = 1 m) on a beam that does not bend (lambda = 1): a 1D problem mid-beam."""
    model = Model(loads_scene("""
[solid.stretch_law]
kind = "linear"
linear_coefficient = 0.0
[heat]
[light]
sigma = 1.0
self_shadowing = false
[analysis]
kind = "static"
"""))
    solve_static(model)
    return model


def test_steady_temperature_across_the_thickness():
    model = straight_lit_beam()
    T = model.product.component(model.state, "T")
    x0, y0 = model.grid.origin
    xs = np.linspace(0, H, 61)
    mid = y0 + 3.0  # mm: 3 mm from both ends, far beyond the 0.16 mm axial conduction length
    numeric = np.array([T(model.mesh(x0 - 0.03 + 1e3 * x, mid)) for x in xs])
    exact = steady_profile(xs)
    # relative to the temperature rise; the default mesh (3 Q3 elements across, graded) gives 2.8e-4
    assert np.abs(numeric - exact).max() / (exact.max() - T_ENV) < 1e-3


def test_absorbed_power_resolves_the_penetration_depth():
    """int Q = J0 L (1 - e^(-H/d_r)) on the straight beam: the quadrature resolves d_r = 5 um."""
    model = straight_lit_beam()
    view = StateView(model.product, model.state)
    absorbed = ng.Integrate(model.light.source(view), model.mesh, order=2 * 3 + 8)  # W/mm internal
    gaussian_mean = np.mean(np.exp(-((np.linspace(8.0, 14.0, 2001) - 8.5) * 1e-3) ** 2 / 2))  # sigma 1 m
    expected = J0 * 1e-6 * 6.0 * (1 - np.exp(-H / DR)) * gaussian_mean  # W/mm^2 * mm
    assert absorbed == pytest.approx(expected, rel=1e-3)


def mode_shape(base):
    """First bending mode of the straight dry beam (vector on its product space) and its frequency."""
    model = Model(loads_scene(base + "[analysis]\nkind = 'modal'"))
    modal = modal_analysis(model, 1)
    shape = ng.GridFunction(model.product.space)
    shape.vec.FV().NumPy()[:] = modal.shapes[0]
    return model, shape, modal.frequencies[0]


def preloaded_in_mode(model, shape, omega, amplitude):
    """Bring ``model.state`` to static equilibrium under the body force rho * omega^2 * amplitude * phi.

    Released at t = 0 this state is (to the accuracy of phi) the mode phi with amplitude ``amplitude``
    at rest, and its initial acceleration -omega^2 amplitude phi is consistent by construction: taking
    the eigenvector itself as initial state would put its eigen-solver residual into the stiff
    through-thickness modes, whose accelerations are (omega_max/omega_1)^2 ~ 1e9 times larger.
    """
    from ngslce.fields import FieldView
    from ngslce.newton import NewtonSolver

    view = FieldView(model.product)
    form = model.residual_form(view)
    load = ng.GridFunction(shape.components[0].space)
    load.vec.data = (omega**2 * amplitude) * shape.components[0].vec
    form += -model.solid.density * load * view.test("d") * ng.dx("beam", bonus_intorder=1)
    NewtonSolver(form, model.product, model.solver_name, 1e-12, 20, reuse_jacobian=False).solve(model.state)


@pytest.mark.parametrize("scheme", ["first-order", "second-order"])
def test_free_vibration_converges_at_second_order(scheme):
    """Mode 1 released from rest with a tip amplitude of 1e-5 L (linear regime): after one period the
    exact solution is the initial shape again; the error must fall like dt^2."""
    base = "[mesh]\nbeam_elements_along = 16\n"
    modal_model, shape, frequency = mode_shape(base)
    period = 1e3 / frequency  # ms
    tip_mode = np.abs(np.array(shape.components[0](modal_model.mesh(*modal_model.tip())))).max()
    amplitude = 1e-5 * 6.0 / tip_mode
    errors, steps = [], [16, 32, 64]
    for n in steps:
        model = Model(loads_scene(base + f"[analysis]\nkind = 'transient'\n[time]\nscheme = '{scheme}'\n"
                                         "adaptive = false\n"))
        shape_here = ng.GridFunction(model.product.space)
        for name in ("d", "p"):
            shape_here.components[model.product.index[name]].vec.data = \
                shape.components[modal_model.product.index[name]].vec
        preloaded_in_mode(model, shape_here, 2 * np.pi / period, amplitude)
        start = np.array(model.tip_displacement())
        solver = TransientSolver(model)
        solver.dt = period / n
        solver.initialize()
        for _ in range(n):
            solver.step()
        errors.append(np.linalg.norm(np.array(model.tip_displacement()) - start) / np.linalg.norm(start))
    rate = -np.polyfit(np.log(steps), np.log(errors), 1)[0]
    assert rate >= 1.9, (errors, rate)


def test_ring_down_frequency_is_the_bent_beams_modal_frequency():
    """A beam lit at 5e4 W/m^2 bends to a steady shape and swings about it; that swing's frequency is
    the isothermal eigenfrequency of the statically bent beam (measured gap 0.6 %: the heat's
    feedback through the rotating face; the issue's tolerance is 1 %)."""
    base = "[mesh]\nbeam_elements_along = 16\n[heat]\n[light]\npeak_intensity = 5e4\nself_shadowing = false\n"
    static = Model(loads_scene(base + "[analysis]\nkind = 'modal'"))
    solve_static(static)
    bent = modal_analysis(static, 1).frequencies[0]
    model = Model(loads_scene(base + "[analysis]\nkind = 'transient'\n[time]\ndt_max = 2e-3\n"))
    solver = TransientSolver(model)
    solver.initialize()
    times, tips = [0.0], [0.0]
    while solver.time < 500.0:  # ms
        solver.step()
        times.append(solver.time * 1e-3)
        tips.append(model.tip_displacement()[0])
    peaks = dominant_frequencies(np.array(times), np.array(tips), discard_fraction=0.3)
    assert peaks.frequencies[0] == pytest.approx(bent, rel=1e-2)
    assert static.tip_displacement()[0] < -0.1  # it bent towards the light (-x), by > 0.1 mm


DRY = """
name = "restart"
[mesh]
beam_elements_along = 10
[heat]
[light]
self_shadowing = false
[analysis]
kind = "transient"
end_time = {end}
[output]
checkpoint_steps = 5
"""


def test_restart_continues_the_run_exactly(tmp_path, monkeypatch):
    """A run interrupted after 23 steps and restarted from its checkpoint equals the uninterrupted run."""
    # Newton to its residual test (round-off): with the update test (solver.newton_step_fraction) a
    # step's result depends, within that tolerance, on the reused Jacobian, which no checkpoint holds
    scene = loads_scene(DRY.format(end=0.02) + "[solver]\nnewton_step_fraction = 0.0\n")
    full = read_results(run_scene(scene, tmp_path / "full.h5", progress=False))["timeseries"]

    original, calls = TransientSolver.step, []

    def interrupted(self):
        if len(calls) == 23:
            raise KeyboardInterrupt
        calls.append(1)
        return original(self)

    monkeypatch.setattr(TransientSolver, "step", interrupted)
    with pytest.raises(KeyboardInterrupt):
        run_scene(scene, tmp_path / "part.h5", progress=False)
    monkeypatch.setattr(TransientSolver, "step", original)
    assert read_results(tmp_path / "part.h5")["attrs"]["status"] == "interrupted"
    run_scene(scene, tmp_path / "part.h5", progress=False, restart_from=tmp_path / "part.h5")
    part = read_results(tmp_path / "part.h5")["timeseries"]
    assert len(part["time"]) == len(full["time"])
    # two identical runs already differ at 1e-12 (threaded assembly and factorisation are not bitwise
    # reproducible); the restart adds Newton's tolerance (a freshly factorised Jacobian), which the
    # adaptive step sizes inherit through their error estimates (measured: 4e-9)
    np.testing.assert_allclose(part["time"], full["time"], rtol=1e-6)
    np.testing.assert_allclose(part["tip_displacement"], full["tip_displacement"], rtol=1e-6, atol=1e-12)
    # the totals are the run's, not the last segment's: steps and rejections as the rows count them, and
    # at least the accepted steps' Newton iterations (the total adds rejected attempts'; a restart
    # refactorises, so it need not equal the uninterrupted run's); the last segment alone would lack
    # the first 20 steps'
    counted, fresh = part["attrs"], full["attrs"]
    assert counted["steps"] == fresh["steps"] == len(full["time"]) - 1
    assert counted["rejected"] == int(np.sum(part["rejected_steps"]))
    assert counted["newton_iterations"] >= int(np.sum(part["newton_iterations"]))
    assert fresh["newton_iterations"] >= int(np.sum(full["newton_iterations"]))


def test_restart_refuses_a_different_scene(tmp_path):
    half = run_scene(loads_scene(DRY.format(end=0.005)), tmp_path / "part.h5", progress=False)
    other = loads_scene(DRY.format(end=0.01).replace("beam_elements_along = 10", "beam_elements_along = 12"))
    with pytest.raises(ValueError, match=r"different scene \(it differs in mesh\.beam_elements_along\)"):
        run_scene(other, tmp_path / "x.h5", progress=False, restart_from=half)


def test_a_run_from_before_a_new_field_restarts(tmp_path):
    """A field added to ngslce after a run (its stored scene lacks it) at its default keeps the run's
    behaviour: the restart goes on; the same field set to another value is refused, naming it."""
    import json

    import h5py

    path = run_scene(loads_scene(DRY.format(end=0.005)), tmp_path / "part.h5", progress=False)
    with h5py.File(path, "r+") as f:  # the file as an older ngslce wrote it, without temperature_scale
        stored = json.loads(f["scene_resolved"][()])
        del stored["solid"]["stretch_law"]["temperature_scale"]
        del f["scene_resolved"]
        f["scene_resolved"] = json.dumps(stored)
    longer = loads_scene(DRY.format(end=0.01))
    run_scene(longer, path, progress=False, restart_from=path)
    assert read_results(path)["timeseries"]["time"][-1] == pytest.approx(0.01)
    sensitive = loads_scene(DRY.format(end=0.02) + "[solid.stretch_law]\ntemperature_scale = 2.0\n")
    with pytest.raises(ValueError, match="differs in solid.stretch_law.temperature_scale"):
        run_scene(sensitive, tmp_path / "y.h5", progress=False, restart_from=path)
