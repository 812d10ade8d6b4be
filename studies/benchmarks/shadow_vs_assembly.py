"""Self-shadowing against the FE work of a time step, measured side by side in one run.

What it shows: the cost of one shadow update on the FE beam (sample the deformed outline, exact 2D
sweep, fill the lit fields; :class:`ngslce.optics.shadow.ShadowCaster`) at the default resolution
(4 samples per boundary edge) and at 10x, against one residual evaluation and one Jacobian assembly of
the same model (the paper's 6 mm beam, lit, dry, default mesh), on a curled state where the tip
shadows the clamp region. Design target: the shadow under 10 % of a step's cost (a step is at least
one residual plus one back-substitution). Prints times and ratios.

Cost: about 20 s. Run::

    python studies/benchmarks/shadow_vs_assembly.py [--repeat N]
"""

from __future__ import annotations

import argparse
import math

import ngsolve as ng
import numpy as np

from ngslce.optics.shadow import ShadowCaster
from ngslce.scene import loads_scene
from ngslce.simulation import Model
from ngslce.statics import solve_static
from ngslce.transient import TransientSolver
from shadow_cost import _best_time as best_time  # the same best-of-N timer (this folder)


def measure(repeat: int = 5) -> dict:
    """Times (s) of a shadow update (default and 10x sampling) and of the FE residual and Jacobian."""
    scene = loads_scene("[heat]\n[light]\n[analysis]\nkind = 'transient'\n")
    model = Model(scene)
    # curl the beam past the light axis with the same mesh: the stress-free arc of 200 deg
    bent = Model(loads_scene("[solid]\nclamp = 'exact-arc'\n[actuation]\ncurvature = %r\n"
                             "[analysis]\nkind = 'static'\nload_steps = 4\n" % (-math.radians(200) / 6e-3)))
    solve_static(bent)
    model.product.component(model.state, "d").vec.data = bent.product.component(bent.state, "d").vec
    solver = TransientSolver(model)
    solver.initialize()
    form, vec = solver.newton.form, model.state.vec
    res = vec.CreateVector()
    out = {"dofs": model.product.space.ndof}
    with ng.TaskManager():
        out["residual"] = best_time(lambda: form.Apply(vec, res), repeat)
        out["jacobian"] = best_time(lambda: form.AssembleLinearization(vec), max(1, repeat // 2))
        for label, per_edge in (("shadow", 4), ("shadow_10x", 40)):
            caster = ShadowCaster(model, per_edge=per_edge)
            out[label] = best_time(caster.update, repeat)
            out[label + "_segments"] = len(caster.reference)
    out["front_lit_near_clamp"] = float(np.mean(model.shadow.facets["front"][:4]))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeat", type=int, default=5)
    r = measure(parser.parse_args().repeat)
    print(f"model: {r['dofs']} dofs; front facets near the clamp lit: {r['front_lit_near_clamp']:.2f}")
    print(f"residual evaluation        {r['residual'] * 1e3:8.2f} ms")
    print(f"Jacobian assembly          {r['jacobian'] * 1e3:8.2f} ms")
    for label in ("shadow", "shadow_10x"):
        print(f"{label:10s} ({r[label + '_segments']:5d} segments) {r[label] * 1e3:8.2f} ms   "
              f"= {r[label] / r['residual']:.2f} x residual, {r[label] / r['jacobian']:.3f} x Jacobian")


if __name__ == "__main__":
    main()
