"""The memory estimate of ngslce.preflight bounds a measured run's peak, and not by much.

The peak is the resident-set high-water mark (VmHWM) of a fresh process that builds the model and takes
transient steps, as the estimate's constants were measured (ngslce/preflight.py): one step with one
factorisation kept (two steps), or several steps each at a new size with as many kept.
"""

import json
import os
import subprocess
import sys

import pytest

from ngslce.linalg import available_solvers

MEASURE = """
import sys, json
import ngsolve as ng
from ngslce.scene import loads_scene
from ngslce.simulation import Model
from ngslce.transient import TransientSolver
ng.SetNumThreads(1)
with ng.TaskManager():
    model = Model(loads_scene(sys.stdin.read()))
    solver = TransientSolver(model)
    solver.initialize()
    for i in range(max(STEPS, 2)):
        solver.dt *= 0.7 if 0 < i < STEPS else 1.0  # a step at a new size: one more kept factorisation
        solver.step()
peak = next(int(l.split()[1]) * 1024 for l in open("/proc/self/status") if l.startswith("VmHWM:"))
print(json.dumps({"dofs": model.product.space.ndof, "peak": peak}))
"""

DRY = "[mesh]\nbeam_elements_along = {along}\nbeam_elements_across = {across}\n[heat]\n[light]\nself_shadowing = false\n"
WET = ("[mesh]\nbeam_elements_along = 48\nfluid_h_max = 0.5e-3\nfluid_h_beam = 0.05e-3\n[heat]\n[light]\n"
       "[fluid]\n")


def measured(scene_text, kept):
    env = dict(os.environ, OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
    script = MEASURE.replace("STEPS", str(kept))
    proc = subprocess.run([sys.executable, "-c", script],
                          input=scene_text + f"[solver]\nthreads = 1\nfactorizations = {kept}\n",
                          capture_output=True, text=True, env=env, timeout=1800, check=True)
    return json.loads(proc.stdout.splitlines()[-1])


def check(scene_text, kept=1):
    """``kept`` steps, each at a new step size, keep that many factorisations (solver.factorizations)."""
    from ngslce.preflight import estimate_bytes

    run = measured(scene_text, kept)
    estimate = estimate_bytes(run["dofs"], kept)
    # an upper bound, within 50 %: it must refuse what cannot fit, not what would
    assert run["peak"] <= estimate <= 1.5 * run["peak"], (run, estimate)


pytestmark = [pytest.mark.skipif(not os.path.exists("/proc/self/status"), reason="needs Linux /proc"),
              pytest.mark.skipif("pardiso" not in available_solvers(), reason="measured with pardiso")]


def test_estimate_bounds_a_small_dry_run():
    check(DRY.format(along=96, across=3))  # 10k dofs


def test_estimate_counts_each_kept_factorisation():
    # measured (10k dofs, dry): 291 MB with one, 381 MB with two, 539 MB with four kept
    check(DRY.format(along=96, across=3), kept=4)


@pytest.mark.slow
@pytest.mark.parametrize("scene_text", [DRY.format(along=384, across=6), WET], ids=["dry-76k", "wet-75k"])
def test_estimate_bounds_runs_of_75k_dofs(scene_text):
    check(scene_text)
