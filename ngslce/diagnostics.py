"""Quantities recorded during a run, evaluated from the model's state (internal units in, SI out).

The beam's outline is sampled at fixed reference points (the grid nodes plus ``per_edge - 1`` points
inside every boundary edge, enough to draw the high-order curved boundary); snapshots store those
points' current positions. The tip is the centre of the top edge.
"""

from __future__ import annotations

import numpy as np

from . import units


def outline_reference_points(grid, per_edge: int = 4) -> np.ndarray:
    """Closed counter-clockwise sample of the beam's reference outline (mm), shape (n, 2).

    Starts at the front-clamp corner and runs clamp, back, tip, front; the last point is not repeated.
    """
    nodes = grid.points()[grid.outline()]
    nxt = np.roll(nodes, -1, axis=0)
    s = np.arange(per_edge)[None, :, None] / per_edge
    return (nodes[:, None, :] * (1 - s) + nxt[:, None, :] * s).reshape(-1, 2)


def evaluate(gf, mesh, points: np.ndarray) -> np.ndarray:
    """Values of a GridFunction at reference points (mm), shape (n, dim)."""
    values = gf(mesh(points[:, 0], points[:, 1]))
    return np.asarray(values).reshape(len(points), -1)


def deformed_outline(model, reference_points: np.ndarray) -> np.ndarray:
    """Current positions (m) of the outline's reference points."""
    d = evaluate(model.displacement(), model.mesh, reference_points)
    return units.to_si(reference_points + d, "length")


def tip_displacement_si(model) -> np.ndarray:
    """Displacement (m) of the centre of the tip."""
    return units.to_si(np.array(model.tip_displacement()), "length")
