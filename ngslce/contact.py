"""Contact is not modelled: a run stops cleanly when the beam comes too close to a wall or to itself.

The beam's outline is sampled at material points x_i (the outline samples of
:func:`ngslce.diagnostics.outline_reference_points`, closed polyline with segments [x_j, x_{j+1}]), each
with its material position X2_i along the beam (0 at the clamp, L at the tip). After every accepted
time step (and every converged load step) the clearances

    g_wall = min_i min(x_i, W - x_i, y_i, D - y_i)                         (with water: the tank's walls)
    g_self = min { dist(x_i, [x_j, x_{j+1}]) : |X2_i - X2_j|, |X2_i - X2_{j+1}| > s_min }

are compared with the contact gap g_c. Below it the run stops with :class:`ContactStop`, whose message
says which obstacle, how close (mm) and where; the run's results keep that last converged state (a valid
mesh: the stop comes before the water is squeezed out).

Why stop rather than go on: no contact force exists in the model. With water the gap is meshed with
elements of ``mesh.fluid_h_beam`` next to the beam; a gap narrower than g_c = fluid_h_beam / 2 holds less
than half such an element, the ALE elements in it are squeezed by more than 2 and the lubrication
pressure that resists the approach (growing as 1/g^3) is resolved by no element -- the run would end in
an inverted mesh, a remesh that cannot mesh the gap (the remesher's own wall margin is the same
h_beam / 2) or a Newton failure, with a message that does not say why. Dry, nothing resists the
approach at all and the beam would pass through itself; g_c is then the thickness H, the smallest length
the beam's discretisation resolves across.

s_min excludes the pairs that are close because they are the same part of the beam (the two faces at
one height are H apart): a U-turn whose legs' facing sides are g_c apart has a centre-line radius
(g_c + H) / 2 and half-turn arc pi (g_c + H) / 2; s_min = pi (g_c + H), twice that, so that only a fold
tighter than such a U-turn, or a distant part of the beam (the tip at its clamp), counts as contact.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from . import units
from .diagnostics import outline_reference_points


class ContactStop(RuntimeError):
    """The beam came within the contact gap of a wall or of itself (contact is not modelled)."""


def applies_to(model) -> bool:
    """Whether ``model`` is the application's beam in a tank (:class:`~ngslce.simulation.Model`); other
    stepped models (the Turek-Hron benchmarks, the tests' oscillators) have no beam outline to check."""
    from .simulation import Model

    return isinstance(model, Model)


def contact_gap(scene) -> float:
    """The contact gap g_c (mm): ``mesh.fluid_h_beam / 2`` with water, the thickness H dry (module doc)."""
    if scene.fluid is not None:
        return units.to_internal(0.5 * scene.mesh.fluid_h_beam, "length")
    return units.to_internal(scene.geometry.beam_thickness, "length")


def _point_segment_distances(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """|p_i - [a_j, b_j]| for every point i and segment j, shape (n_points, n_segments)."""
    ab = b - a
    length2 = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
    rel = points[:, None, :] - a[None, :, :]
    s = np.clip(np.einsum("ijk,jk->ij", rel, ab) / length2[None, :], 0.0, 1.0)
    nearest = a[None, :, :] + s[..., None] * ab[None, :, :]
    return np.linalg.norm(points[:, None, :] - nearest, axis=2)


#: within this many contact gaps of a wall or of itself, a failed solve says that contact is the
#: likely cause (the CI gravity case's static solve stalled 0.35 mm from the wall, short of its
#: 0.25 mm gap, after the squeezed water's mesh had stopped remeshing)
APPROACH_FACTOR = 2.0


class ClearanceCheck:
    """The clearances of a model's beam to the tank's walls and to itself (see the module doc).

    Parameters
    ----------
    model : ngslce.simulation.Model
        Its frame locates the outline's material points (a new check is needed after a remesh).
    """

    def __init__(self, model):
        self.model = model
        scene, grid = model.scene, model.grid
        reference = outline_reference_points(grid)
        self.sample = model.frame.sample(reference)
        self.gap = contact_gap(scene)
        thickness = units.to_internal(scene.geometry.beam_thickness, "length")
        self.s_min = np.pi * (self.gap + thickness)
        along = reference[:, 1] - grid.origin[1]  # X2 of each sample
        self.along = along
        nxt = np.roll(along, -1)
        # a point and a segment are a candidate pair when both segment ends are s_min away along the beam
        self.pairs = ((np.abs(along[:, None] - along[None, :]) > self.s_min)
                      & (np.abs(along[:, None] - nxt[None, :]) > self.s_min))
        # point pairs that can belong to a candidate pair: a segment's ends differ along by at most step
        step = np.abs(nxt - along).max()
        self.far_points = np.abs(along[:, None] - along[None, :]) > self.s_min - step
        g = scene.geometry
        self.walls = scene.fluid is not None
        self.tank = (units.to_internal(g.tank_width, "length"), units.to_internal(g.tank_height, "length"))

    def clearances(self, within: float | None = None) -> dict:
        """The smallest gaps (mm) and where: ``{"wall": (gap, wall name, X2), "self": (gap, X2_i, X2_j)}``
        (``wall`` only with water; a gap is inf when no pair qualifies). With ``within`` (mm) only
        self-gaps below it are sought: one below it is found exactly, a larger one may be reported as
        inf. A point closer than g to a segment is closer than g + half its length to one of its ends,
        so a k-d tree of the points picks the few rows worth measuring (all pairs of the demo's 120
        points cost 6 ms per step, the search 0.5 ms)."""
        x = self.model.current_positions(self.sample)
        rows = slice(None)
        if within is not None and self.pairs.any():
            segments = np.linalg.norm(np.roll(x, -1, axis=0) - x, axis=1)
            close = cKDTree(x).query_pairs(within + 0.5 * segments.max(), output_type="ndarray")
            # neighbours along the beam are close by construction: only pairs that can end a qualifying
            # point-segment pair (the segment's end k or k - 1 that far along) are measured
            close = close[self.far_points[close[:, 0], close[:, 1]]] if close.size else close
            rows = np.unique(close)
        out = {}
        if self.walls:
            width, height = self.tank
            gaps = np.column_stack([x[:, 0], width - x[:, 0], x[:, 1], height - x[:, 1]])
            i, k = np.unravel_index(np.argmin(gaps), gaps.shape)
            out["wall"] = (float(gaps[i, k]), ("left wall", "right wall", "floor", "top")[k], float(self.along[i]))
        index = np.arange(len(x))[rows]
        if self.pairs.any() and index.size:
            dist = np.where(self.pairs[index], _point_segment_distances(x[index], x, np.roll(x, -1, axis=0)),
                            np.inf)
            i, j = np.unravel_index(np.argmin(dist), dist.shape)
            out["self"] = (float(dist[i, j]), float(self.along[index[i]]), float(self.along[j]))
        else:
            out["self"] = (np.inf, np.nan, np.nan)
        return out

    def check(self, when: str) -> None:
        """Raise the :meth:`violation`, if there is one."""
        stop = self.violation(when)
        if stop is not None:
            raise stop

    def approach(self, factor: float = APPROACH_FACTOR) -> str:
        """A note for a failure message when the beam is within ``factor`` contact gaps of a wall or of
        itself (the water squeezed between them is then the likely cause), else ""."""
        found = self.clearances(within=factor * self.gap)
        close = [(found["self"][0], "itself")]
        if "wall" in found:
            close.append((found["wall"][0], f"the tank's {found['wall'][1]}"))
        gap, what = min(close)
        if not gap < factor * self.gap:
            return ""
        return (f"the beam is {gap:.4g} mm from {what}, within {factor:g}x the contact gap {self.gap:.4g} mm: "
                "the water squeezed between them is the likely cause; contact is not modelled")

    def violation(self, when: str) -> ContactStop | None:
        """A :class:`ContactStop` if a clearance is below the contact gap, else None; ``when`` (e.g.
        "t = 0.01 s") goes into its message."""
        found = self.clearances(within=self.gap)
        mm = lambda v: f"{v:.4g} mm"  # noqa: E731
        why = (f"contact is not modelled: the run stops below the contact gap {mm(self.gap)} "
               f"({'mesh.fluid_h_beam / 2' if self.walls else 'the beam thickness'})")
        if "wall" in found and found["wall"][0] < self.gap:
            gap, wall, at = found["wall"]
            return ContactStop(f"{when}: the beam came within {mm(gap)} of the tank's {wall} (at "
                              f"{mm(at)} along the beam); {why}")
        gap, at, other = found["self"]
        if gap < self.gap:
            near = "its own clamp" if min(at, other) < 1e-9 else f"itself ({mm(min(at, other))} along the beam)"
            return ContactStop(f"{when}: the beam, at {mm(max(at, other))} along its length, came within "
                              f"{mm(gap)} of {near}; {why}")
        return None
