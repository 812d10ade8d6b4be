# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Fig. 5: self-oscillation of the submerged 6 mm beam
#
# **What it shows.** The paper's Fig. 5: the 6 mm LCE beam in water under the 18,000 mW/cm^2 light sheet
# near its clamp bends towards the light, overshoots below the light axis, shades its clamp region,
# cools there and swings back — a sustained self-oscillation (the paper: first mode, 9.5 Hz). Panels:
# snapshots of the beam with the light band, the tip displacement against time, and the mean front
# and back face temperatures near the clamp with the mean spontaneous curvature k_s (eq. 22, Fig. 5d).
#
# **How.** `run(quick=...)` simulates `studies/scenes/fig5.toml`, writing a results file; `plot()` reads
# only that file; `summary()` gives frequency, amplitude and mode. Modes: `quick=False` is the scene as
# shipped (default mesh, 10.6k dofs, 2 s); `quick=True` the quick mesh (12 beam elements along, fluid
# h_max 4 mm: 7.2k dofs, one thread) over the same 2 s; `quick="ci"` the coarsest mesh and 0.04 s, only
# to exercise the script in the tests (tests/test_studies.py).
#
# **Result.** The scene ships the law calibrated to this very case (`kind = "paper-calibrated"`,
# doc/calibration.md), so Fig. 5 is the fitted observation here, not a prediction: its calibration run
# (this scene on the default mesh to 1 s, doc/data/calibration.json) makes six first-mode cycles at
# 8.29 Hz (the paper: 9.5 Hz) before a ~90 Hz flutter at the light axis takes over (doc/convergence.md);
# on the quick mesh (the demo's) seven first-mode cycles at 8.49 Hz in the first second. With the
# measured Korpas fit (T_c = 105.1 C; `kind = "korpas-fit"`) the case is *static*: the beam bends to
# ~45 deg, sways at ~3 Hz with decaying amplitude and is never shadowed (doc/results_paper.md;
# studies/fig5_sensitivity.py finds what it takes that law to self-oscillate).
#
# **Cost (measured, 2 shared cores).** quick="ci": ~15 s. With the Korpas fit (static): quick 1-3 min
# (530 steps: dt reaches dt_max = 5 ms once the motion is slow), full 499 steps in 6.6 min. With the
# calibrated law the beam cycles: quick ~5 min per simulated second on a loaded machine; full ~30 min
# per second (the calibration runs).
# Run: `python studies/fig5_self_oscillation.py [--full | --ci]`.

# %%
from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

SCENE = Path(__file__).resolve().parent / "scenes" / "fig5.toml"


# %%
# mesh and duration of the reduced modes (the physics is the scene's)
MODES = {True: {"beam_elements_along": 12, "fluid_h_max": 4e-3},
         "ci": {"beam_elements_along": 8, "fluid_h_max": 6e-3, "fluid_h_beam": 0.5e-3, "end_time": 0.04}}


def scene(quick=True):
    """The Fig. 5 scene; ``quick`` True or "ci": a coarser mesh and one thread ("ci": 0.04 s too)."""
    from ngslce.scene import load_scene

    s = load_scene(SCENE)
    if quick is False:
        return s
    m = dict(MODES[quick])
    end = m.pop("end_time", s.analysis.end_time)
    return s.replace(mesh=dataclasses.replace(s.mesh, **m),
                     analysis=dataclasses.replace(s.analysis, end_time=end),
                     solver=dataclasses.replace(s.solver, threads=1))


def run(quick=True, output_dir=".") -> Path:
    """Simulate and write ``fig5.h5``; returns its path."""
    from ngslce.run import run_scene

    return run_scene(scene(quick), Path(output_dir) / "fig5.h5", progress=True)


# %%
def plot(results, output_dir=".") -> Path:
    """Fig. 5 (b-d) from a results file; returns the PNG path."""
    from ngslce.plotting import plot_results

    return plot_results(results, Path(output_dir) / "fig5.png")


def summary(results) -> str:
    """Motion kind, frequency, amplitude and mode against the paper's (first mode, 9.5 Hz)."""
    from ngslce.summary import summarize

    return summarize(results).as_text() + "\npaper: oscillating, first mode, 9.5 Hz"


# %%
if __name__ == "__main__":
    parser = argparse.ArgumentParser(description="paper Fig. 5: self-oscillation of the 6 mm beam")
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--full", action="store_true", help="the scene as shipped (2 s, default mesh)")
    group.add_argument("--ci", action="store_true", help="the tests' smallest run (0.04 s)")
    parser.add_argument("-o", "--output-dir", default=".")
    args = parser.parse_args()
    path = run(quick=False if args.full else ("ci" if args.ci else True), output_dir=args.output_dir)
    print(plot(path, args.output_dir))
    print(summary(path))
