"""Named resolution levels a scene can ask for: ``[mesh] level = "fine"``.

A level is a set of ``[mesh]`` values; fields given beside ``level`` override it, and a scene without
``level`` uses the ``[mesh]`` defaults, which are the "default" level. The levels are those of the
convergence study (studies/convergence_self_oscillation.py), so what each one buys is measured there
(doc/convergence.md, doc/data/convergence.json; the Fig. 5 family, 6 mm beam in water, at time
tolerance 5e-4):

- ``quick`` (12 x 3 beam elements, fluid P2, 4 mm at the walls; 7.2k dofs): for demos and first looks.
- ``default`` (24 x 3, fluid P2, 0.25 mm at the beam, 2.5 mm at the walls; 10.6k dofs): near the onset
  its long-time state (a second-mode limit cycle at ~30.5 Hz) agrees with the fine level's within
  0.09 % in frequency and 4.5 % in amplitude, at about a quarter of the fine level's wall time (555
  against 2014 s for those 2 s runs at 5e-4); the few large swings before that state differ between
  the levels. The large shadowing cycles of the strongly driven case run 2.5 % slower than the
  extra-fine level's (3.2 % smaller), mostly for its 3 beam elements across and its P2 fluid
  (doc/accuracy_cost.md).
- ``fine`` (36 x 4, fluid P3, 0.2 mm at the beam; 26.3k dofs): the reference of the near-onset
  comparison, whose limit cycle the extra-fine level confirms to 0.003 % in frequency and 0.3 % in
  amplitude (at tolerance 1e-3); its large cycles are within 0.12 % of the extra-fine level's in
  frequency and 0.4 % in amplitude, at 3.7x the default level's wall time. (The default level with 4
  elements across and P3 water alone, 22.3k dofs, is as close, 0.08 %, at 2.9x.)
- ``extra-fine`` (48 x 5, fluid P3, 0.1 mm at the beam; 37.3k dofs): resolves the 60 um viscous layer
  of an ~88 Hz motion; the reference of the large cycles' comparison.

The numbers above are quoted from doc/data/convergence.json and doc/data/accuracy_cost.json (runs of
2026-12-22, with Stokes' inertia on the moving mesh fixed); the files are the record.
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
