"""What a transient run's steps did: one record per accepted step, and the run's totals so far."""

from __future__ import annotations

from dataclasses import dataclass, field

from .newton import NewtonStats


@dataclass
class StepRecord:
    """What one accepted step did."""

    time: float  # internal units (ms)
    dt: float
    iterations: int
    factorizations: int
    error: float
    rejected: int
    wall_time: float
    #: in-step shadow coupling: re-solves after the lit fractions changed (0: the first solve's shadow held)
    shadow_iterations: int = 0
    #: in-step: the largest change of a facet's lit fraction in the step's last shadow evaluation
    shadow_change: float = 0.0


@dataclass
class TransientStats:
    """What a run has done so far: carried over to the solver of a remeshed model (not history: the
    integration does not depend on it)."""

    steps: list[StepRecord] = field(default_factory=list)
    rejected: int = 0
    #: of those, steps rejected because the in-step shadow iteration did not settle
    shadow_rejected: int = 0
    time_shadow: float = 0.0  # s of wall clock in the ray tracer
    newton: NewtonStats = field(default_factory=NewtonStats)
    #: one :class:`ngslce.driver.RemeshRecord` per remesh of the water
    remeshes: list = field(default_factory=list)
    #: why remeshing stopped ("" while it goes on): a fresh mesh degraded within a step, or Netgen failed
    remeshing_stopped: str = ""
