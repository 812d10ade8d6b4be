"""Integrands compiled to C++ (ngslce.compiled) give the interpreted forms' residual and Jacobian.

One compile of the paper scene's forms (~45 s on a cold cache, less when the cache holds them).
"""

import subprocess
import sys

import numpy as np
import ngsolve as ng
import pytest

from ngslce.compiled import compiler_setup
from ngslce.scene import loads_scene
from ngslce.simulation import Model
from ngslce.transient import TransientSolver

SCENE = """
[mesh]
beam_elements_along = 12
fluid_h_max = 4e-3
[heat]
[light]
peak_intensity = 3.5e5
[fluid]
[analysis]
kind = "transient"
[solver]
compile = "{mode}"
"""

needs_compiler = pytest.mark.skipif(compiler_setup() is not None, reason=f"cannot compile: {compiler_setup()}")


def solver_for(mode):
    with ng.TaskManager():
        solver = TransientSolver(Model(loads_scene(SCENE.format(mode=mode))))
        solver.initialize()
    return solver


def residual_and_jacobian(solver, history):
    """R and J at the predictor state of a 0.5 ms step from ``history``."""
    with ng.TaskManager():
        solver.restore(history)
        solver.view.dt.Set(0.5)
        solver._predict(0.5)
        form, u = solver.newton.form, solver.model.state.vec
        res = u.CreateVector()
        form.Apply(u, res)
        form.AssembleLinearization(u)
        return res.FV().NumPy().copy(), form.mat.AsVector().FV().NumPy().copy()


@needs_compiler
def test_compiled_forms_equal_the_interpreted_ones_to_round_off():
    """The same state (the plain model's after 3 steps: lit, bending, in water) in both."""
    plain, compiled = solver_for("plain"), solver_for("real")
    assert compiled.model.compiled and not plain.model.compiled
    with ng.TaskManager():
        for _ in range(3):
            plain.step()
    history = plain.checkpoint()
    r_p, j_p = residual_and_jacobian(plain, history)
    r_c, j_c = residual_and_jacobian(compiled, history)
    # the same operations in another order: round-off only (measured 1.5e-15 and 4e-16 of the largest
    # entry)
    assert np.abs(r_c - r_p).max() <= 1e-10 * np.abs(r_p).max()
    assert np.abs(j_c - j_p).max() <= 1e-10 * np.abs(j_p).max()


def test_an_impossible_compile_is_a_clear_error(monkeypatch):
    from ngslce import compiled

    monkeypatch.setattr(compiled, "compiler_setup", lambda: "no C++ compiler (c++ or g++) on the PATH")
    with pytest.raises(RuntimeError, match="solver.compile = 'real': no C\\+\\+ compiler"):
        compiled.resolve_compile("real")
    monkeypatch.delenv(compiled.MODE_ENV, raising=False)
    assert compiled.resolve_compile("auto") is False  # auto falls back, and says so in the log
    monkeypatch.setenv(compiled.MODE_ENV, "fast")
    with pytest.raises(ValueError, match="NGSLCE_COMPILE"):
        compiled.resolve_compile("auto")


@pytest.mark.slow
@needs_compiler
def test_a_second_process_takes_the_compiled_objects_from_the_cache(tmp_path):
    """The first process compiles and fills the cache; the second finds every translation unit there
    (no new object files) and builds the model in a fraction of the time."""
    code = ("import time, ngsolve as ng; from ngslce.scene import loads_scene; from ngslce.simulation import "
            "Model; from ngslce.transient import TransientSolver; t0 = time.time(); "
            f"TransientSolver(Model(loads_scene({SCENE.format(mode='real')!r}))); print(time.time() - t0)")
    env = {"NGSLCE_COMPILE_CACHE": str(tmp_path), "PATH": "/usr/bin:/bin"}
    times, objects = [], []
    for _ in range(2):
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
        times.append(float(out.stdout.split()[-1]))
        objects.append(len(list(tmp_path.glob("*.o"))))
    print(f"\nbuild times {times} s, cached objects {objects}")
    assert objects[0] > 0 and objects[1] == objects[0]
    assert times[1] < 0.5 * times[0]


@needs_compiler
def test_an_integrand_compiled_again_in_the_same_process_comes_from_the_cache(tmp_path):
    """NGSolve numbers a unit's pointers by a counter of the process: compiled a second time (as after a
    remesh), the same integrand is new code to a plain source hash. The cache keys the code with the
    numbers made relative and renames the symbols of its copy: no second object, the same values."""
    code = ("import ngsolve as ng; from netgen.geom2d import unit_square; from ngslce.compiled import "
            "compiler_setup, compile_integrand; compiler_setup(); "
            "mesh = ng.Mesh(unit_square.GenerateMesh(maxh=0.5)); p, q = ng.Parameter(2.0), ng.Parameter(3.0); "
            "values = []\n"
            "for _ in range(2):\n"
            "    cf = compile_integrand(p * ng.x + q * ng.sin(ng.y), True)\n"
            "    values.append(ng.Integrate(cf, mesh))\n"
            "print(values[0], values[1])")
    env = {"NGSLCE_COMPILE_CACHE": str(tmp_path), "PATH": "/usr/bin:/bin"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    first, second = map(float, out.stdout.split()[-2:])
    # int_0^1 int_0^1 2x + 3 sin y = 1 + 3 (1 - cos 1), to the quadrature's accuracy on order 5 rules
    assert first == second == pytest.approx(1 + 3 * (1 - np.cos(1.0)), rel=1e-6)
    assert len(list(tmp_path.glob("*.o"))) == 1
