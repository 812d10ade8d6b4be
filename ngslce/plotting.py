"""Plots made from results files only (never from live solver objects); matplotlib, no GUI.

``plot_results(path)`` picks the summary that fits what the file holds: beam shapes over the load
history of a static run, mode shapes of a modal run, and (for transient runs) snapshots and time series.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # off-screen; must precede pyplot
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .io import read_results  # noqa: E402

MM = 1e3  # results are in m; figures in mm


def _closed(points: np.ndarray) -> np.ndarray:
    return np.vstack([points, points[:1]])


def plot_static(ax, res: dict) -> None:
    """Beam outlines over the load history."""
    static = res["static"]
    outlines, loads = static["outline"], static["load"]
    ref = res["mesh"]["outline_reference"]
    ax.fill(*(_closed(ref) * MM).T, color="0.85", label="reference")
    cmap = plt.get_cmap("viridis")
    for load, outline in zip(loads, outlines):
        ax.plot(*(_closed(outline) * MM).T, color=cmap(load), lw=0.8)
    if "exact_arc_tip_displacement" in static:
        tip = np.array([0.5 * (ref[:, 0].min() + ref[:, 0].max()), ref[:, 1].max()])  # reference tip
        exact = tip + static["exact_arc_tip_displacement"]
        ax.plot(*(exact * MM), "r+", ms=10, label="exact arc tip")
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(f"static: {len(loads)} load steps")
    ax.legend(loc="best", fontsize=8)


def plot_modal(ax, res: dict) -> None:
    """Mode shapes drawn on the reference outline, with frequencies against Euler-Bernoulli."""
    modal = res["modal"]
    ref = res["mesh"]["outline_reference"]
    base = res["static"]["outline"][-1] if "static" in res else ref
    length = ref[:, 1].max() - ref[:, 1].min()
    for k, (shape, f) in enumerate(zip(modal["outline_shapes"], modal["frequencies"])):
        eb = modal["euler_bernoulli_frequencies"][k]
        pts = base + 0.15 * length * shape
        ax.plot(*(_closed(pts) * MM).T, lw=0.8, label=f"mode {k + 1}: {f:.3f} Hz (EB {eb:.3f})")
    ax.plot(*(_closed(base) * MM).T, "k", lw=0.5)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title("modal analysis")
    ax.legend(loc="best", fontsize=7)


def plot_results(path, output=None) -> Path:
    """Write a summary PNG of a results file; returns the PNG's path (default: beside the file)."""
    path = Path(path)
    res = read_results(path)
    panels = [name for name in ("static", "modal") if name in res]
    if not panels:
        raise ValueError(f"{path}: nothing to plot (groups: {sorted(res)})")
    fig, axes = plt.subplots(1, len(panels), figsize=(5 * len(panels), 5), squeeze=False)
    for ax, name in zip(axes[0], panels):
        {"static": plot_static, "modal": plot_modal}[name](ax, res)
    status = res["attrs"].get("status", "?")
    fig.suptitle(f"{path.name} ({status})", fontsize=9)
    fig.tight_layout()
    output = Path(output) if output else path.with_suffix(".png")
    fig.savefig(output, dpi=130)
    plt.close(fig)
    return output
