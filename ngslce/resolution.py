"""Named resolution levels a scene can ask for: ``[mesh] level = "fine"``.

A level is a set of ``[mesh]`` values; fields given beside ``level`` override it, and a scene without
``level`` uses the ``[mesh]`` defaults, which are the "default" level. The levels are those of the
convergence study (studies/convergence_self_oscillation.py), so what each one buys is measured there
(doc/convergence.md, doc/data/convergence.json; the Fig. 5 family, 6 mm beam in water, at time
tolerance 5e-4):

- ``quick`` (12 x 3 beam elements, fluid P2, 4 mm at the walls; 7.2k dofs): the first shadowing cycles
  of the default level, but near the onset it ends in a second-mode state (~30 Hz) where the finer
  levels end in a third-mode one (~88 Hz): for demos and first looks, not for long-time verdicts.
- ``default`` (24 x 3, fluid P2, 0.25 mm at the beam, 2.5 mm at the walls; 10.6k dofs): its long-time
  state agrees with the fine level's within 0.07 % in frequency and 1.6 % in amplitude near the onset,
  but within 2.2 % and 2.5 % only when strongly driven, at about a third of its cost per simulated
  second; how long the large first cycles last before that state differs between the two levels.
- ``fine`` (36 x 4, fluid P3, 0.2 mm at the beam; 26.3k dofs): the reference of that comparison. In
  these scenes it remeshed the water once, early, and until 2026-12-22 a remesh moved the large
  first-mode cycles' frequency by ~4 % (doc/accuracy_cost.md: Stokes' inertia followed the mesh,
  fixed since), so part of the default/fine difference was the remesh's.
- ``extra-fine`` (48 x 5, fluid P3, 0.1 mm at the beam; 37.3k dofs): resolves the 60 um viscous layer
  of the ~88 Hz motion; a check beyond the criterion.

The numbers above are quoted from doc/data/convergence.json as written on 2026-12-21, before the
Stokes inertia was fixed (doc/status.md); the file is the record, and the levels' errors are to be
measured again.
"""

from __future__ import annotations

#: level -> [mesh] values that differ from the MeshOptions defaults (which are the "default" level)
RESOLUTION_LEVELS: dict[str, dict] = {
    "quick": {"beam_elements_along": 12, "fluid_h_max": 4e-3},
    "default": {},
    "fine": {"beam_elements_along": 36, "beam_elements_across": 4, "fluid_order": 3, "fluid_h_beam": 0.2e-3},
    "extra-fine": {"beam_elements_along": 48, "beam_elements_across": 5, "fluid_order": 3,
                   "fluid_h_beam": 0.1e-3},
}


def expand_level(table: dict | None) -> dict | None:
    """A ``[mesh]`` table with its ``level`` (if any) expanded: the level's values, then the table's own.

    ``level`` itself is kept, so that a scene written back and read again is the same scene. An unknown
    level, or one that is not a string at all, is left to the field's own check (which names the
    allowed ones).
    """
    if not isinstance(table, dict) or not isinstance(table.get("level"), str) \
            or table["level"] not in RESOLUTION_LEVELS:
        return table
    return {**RESOLUTION_LEVELS[table["level"]], **table}
