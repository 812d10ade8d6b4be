"""A transient run's counters summed over its segments.

A run continued from its checkpoint (killed, interrupted, or extended to a later end time) starts a
new solver whose counters are zero; without this the results file's totals -- steps, rejected steps,
Newton iterations, factorizations, the time split, the wall time -- would be those of the last
segment alone (a near-threshold convergence run resumed at 1.4 s reported 1932 of its 8532 steps and
1303 of its ~4900 s). Each checkpoint therefore stores the totals up to it (attributes ``total_*`` of
/checkpoint), and a continued run adds its own to those of the checkpoint it starts from.
"""

from __future__ import annotations

import time

PREFIX = "total_"

#: the counters of /timeseries's attributes that add up over segments (remeshes are counted by the
#: model itself, which a restart rebuilds with its count)
SUMMED = ("steps", "rejected", "shadow_rejected", "newton_iterations", "factorizations", "time_residual_s",
          "time_assembly_s", "time_factorization_s", "time_solve_s", "time_shadow_s", "time_remesh_s")


def segment(solver) -> dict:
    """This segment's counters, from a :class:`ngslce.transient.TransientSolver`'s statistics."""
    stats, newton = solver.stats, solver.stats.newton
    return {"steps": len(stats.steps), "rejected": stats.rejected, "shadow_rejected": stats.shadow_rejected,
            "newton_iterations": newton.iterations, "factorizations": newton.factorizations,
            "time_residual_s": newton.time_residual, "time_assembly_s": newton.time_assembly,
            "time_factorization_s": newton.time_factorization, "time_solve_s": newton.time_solve,
            "time_shadow_s": stats.time_shadow, "time_remesh_s": sum(r.seconds for r in stats.remeshes)}


class RunTotals:
    """The totals of the segments before this one (from the checkpoint continued from) plus this one's.

    Parameters
    ----------
    checkpoint_attrs : dict or None
        Attributes of the checkpoint the run continues from; None for a new run.
    """

    def __init__(self, checkpoint_attrs: dict | None = None):
        attrs = checkpoint_attrs or {}
        self.before = {key: attrs.get(PREFIX + key, 0) for key in SUMMED}
        self.wall_before = float(attrs.get(PREFIX + "wall_time_s", 0.0))
        self.started = time.perf_counter()

    def wall_time(self) -> float:
        """s, the run's wall time so far: earlier segments' and this one's."""
        return self.wall_before + time.perf_counter() - self.started

    def counters(self, solver) -> dict:
        """The run's counters so far (:data:`SUMMED`), this segment's from ``solver``."""
        now = segment(solver)
        return {key: type(now[key])(self.before[key] + now[key]) for key in SUMMED}

    def checkpoint_attrs(self, solver) -> dict:
        """``total_*`` attributes for the checkpoint written now."""
        out = {PREFIX + key: value for key, value in self.counters(solver).items()}
        out[PREFIX + "wall_time_s"] = self.wall_time()
        return out


__all__ = ["PREFIX", "RunTotals", "SUMMED", "segment"]
