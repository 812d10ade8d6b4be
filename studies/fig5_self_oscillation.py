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
# **How.** `run()` simulates `studies/scenes/fig5.toml` (quick: a coarser mesh and 0.3 s), writing a
# results file; `plot()` reads only that file; `summary()` gives frequency, amplitude and mode.
#
# **Cost.** Quick (0.3 s): about 35 min on 2 cores (measured: 18 ms of physical time in 2 min at 0.45 s
# per step); full (2 s): several hours until the FSI stepping cost is brought down (doc/status.md).
# Run: `python studies/fig5_self_oscillation.py [--full]`.

# %%
from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

SCENE = Path(__file__).resolve().parent / "scenes" / "fig5.toml"


# %%
def scene(quick: bool = True):
    """The Fig. 5 scene; quick: coarser mesh and 0.3 s of physical time."""
    from ngslce.scene import load_scene

    s = load_scene(SCENE)
    if quick:
        s = s.replace(mesh=dataclasses.replace(s.mesh, beam_elements_along=12, fluid_h_max=4e-3),
                      analysis=dataclasses.replace(s.analysis, end_time=0.3))
    return s


def run(quick: bool = True, output_dir=".") -> Path:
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
    parser.add_argument("--full", action="store_true", help="the scene as shipped (2 s)")
    parser.add_argument("-o", "--output-dir", default=".")
    args = parser.parse_args()
    path = run(quick=not args.full, output_dir=args.output_dir)
    print(plot(path, args.output_dir))
    print(summary(path))
