"""What a scene needs before it runs: dofs per field, elements per region and a memory estimate.

``ngslce run --check SCENE`` prints :class:`Requirements` without running; ``ngslce run`` refuses a scene
whose estimate exceeds the memory available on the machine (:func:`refuse_if_too_large`), after the mesh
and the product space are built and before anything is assembled or factorised.

Memory estimate. A run's memory is dominated by the Jacobian and its pardiso factorisation, which grow
with the number of dofs: ``estimate = BASE_BYTES + BYTES_PER_DOF * dofs``. Both constants were measured
(peak resident set, /proc/self/status VmHWM, of a fresh process that builds the model and takes two
transient steps, minus its resident set after the imports; one thread, NGSolve 6.2.2608, MKL pardiso):

==================================  ========  ===========  ==============
scene (Q3 beam, Table 1 physics)      dofs     peak (MB)    bytes per dof
==================================  ========  ===========  ==============
dry, 24 x 3 elements                   2,533        55         21,600
dry, 96 x 3                           10,021       117         11,700
dry, 384 x 6                          75,718       696          9,190
dry, 1000 x 8                        259,092     2,385          9,200
wet (demo mesh)                        7,208       110         15,200
wet, h_max 1 mm, h_beam 0.1 mm        24,543       254         10,400
wet, h_max 0.5 mm, h_beam 0.05 mm     74,689       702          9,400
==================================  ========  ===========  ==============

Above ~50k dofs the bytes per dof settle at 9.2-9.4 kB, dry or wet (the Jacobian has 87 nonzeros per
row dry, 56 wet, and pardiso's fill makes up the difference); below, a fixed part of ~40-50 MB (the
model, compiled forms, solver workspace) dominates. The constants bound every measurement above. The
fill of a nested-dissection factorisation of a 2D mesh grows like log(dofs), so far beyond the measured
range the estimate may be low by some tens of percent: it is meant to refuse what cannot fit, not to
budget tightly. Static runs have no velocity companions (fewer dofs) and are estimated the same way.

A transient run keeps up to ``solver.factorizations`` factorisations (one per step size,
:mod:`ngslce.factorizations`), each with its matrix: the per-dof part is counted once per kept one.
Measured on the dry beam of 10,021 dofs (as above, one new step size per step): 291, 381 and 539 MB
with one, two and four kept, 8-9 kB per dof for each more (tests/test_memory_estimate.py); with 12
kept on the self-oscillating demo (studies/benchmarks/oscillation_cost.py, 2 s): 0.92 GB at 7,208
dofs and 1.34 GB at 10,590, against estimates of 1.07 and 1.46 GB.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

#: measured: 9.2-9.4 kB per dof above 50k dofs (module docstring), rounded up
BYTES_PER_DOF = 9.5e3
#: measured: 183 MB resident after importing ngslce and NGSolve, plus the model's fixed ~50 MB
BASE_BYTES = 250e6


class InsufficientMemory(RuntimeError):
    """The memory estimate of a scene exceeds what the machine has available."""


def estimate_bytes(dofs: int, factorizations: int = 1) -> float:
    """Estimated peak memory (bytes) of a run with ``dofs`` unknowns keeping ``factorizations``
    factorisations (see the module docstring)."""
    return BASE_BYTES + BYTES_PER_DOF * dofs * factorizations


def available_memory() -> int | None:
    """Bytes of memory available to a new allocation, or None if it cannot be told.

    Linux: ``MemAvailable`` of /proc/meminfo (free memory plus reclaimable caches). Elsewhere the free
    physical pages of ``os.sysconf``. None when neither exists (no memory check is made then).
    """
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024  # the file's unit is kB
    except (OSError, ValueError, IndexError):
        pass
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, ValueError, OSError):
        return None


def _resident_bytes() -> int:
    """This process's resident set (bytes; 0 if unknown): it is part of the estimate already in use."""
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return 0


def _size(nbytes: float) -> str:
    for unit, scale in (("GB", 1e9), ("MB", 1e6)):
        if nbytes >= scale or unit == "MB":
            return f"{nbytes / scale:.3g} {unit}"
    return ""  # not reached


@dataclass(frozen=True)
class Requirements:
    """Sizes of a built model and its memory estimate.

    Attributes
    ----------
    dofs : dict[str, int]
        Dofs of each field of the product space.
    total_dofs : int
        Dofs of the product space.
    elements : dict[str, int]
        Mesh elements per region (beam, fluid).
    estimate : float
        Estimated peak memory of the run (bytes), :func:`estimate_bytes`.
    available : int or None
        Memory available on the machine (bytes) plus what this process already holds, None if unknown.
    factorizations : int
        Factorisations the run keeps at most (``solver.factorizations`` for a transient run, else 1).
    """

    dofs: dict
    total_dofs: int
    elements: dict
    estimate: float
    available: int | None
    factorizations: int = 1

    @property
    def fits(self) -> bool:
        """Whether the estimate is within the available memory (True when that is unknown)."""
        return self.available is None or self.estimate <= self.available

    def memory_line(self) -> str:
        """One line: the estimate, how it was made, and what is available."""
        avail = "unknown" if self.available is None else _size(self.available)
        kept = f" x {self.factorizations} factorisations kept" if self.factorizations > 1 else ""
        return (f"memory: ~{_size(self.estimate)} estimated ({self.total_dofs} dofs x "
                f"{BYTES_PER_DOF / 1e3:g} kB{kept} + {_size(BASE_BYTES)}); available {avail}")

    def as_text(self) -> str:
        """The report of ``ngslce run --check``."""
        fields = ", ".join(f"{name} {n}" for name, n in self.dofs.items())
        regions = ", ".join(f"{name} {n}" for name, n in self.elements.items())
        return "\n".join([f"dofs: {self.total_dofs} ({fields})",
                          f"elements: {sum(self.elements.values())} ({regions})", self.memory_line()])


def requirements(model) -> Requirements:
    """The :class:`Requirements` of a built :class:`~ngslce.simulation.Model` (nothing is assembled)."""
    space = model.product.space
    dofs = {name: space.components[i].ndof for name, i in model.product.index.items()}
    # region index of each 2D element (1-based, in the order of the mesh's materials)
    index = np.asarray(model.mesh.ngmesh.Elements2D().NumPy()["index"], dtype=np.int64)
    counts = np.bincount(index, minlength=len(model.mesh.GetMaterials()) + 1)
    elements = {name: int(counts[i + 1]) for i, name in enumerate(model.mesh.GetMaterials())}
    available = available_memory()
    if available is not None:
        available += _resident_bytes()
    kept = model.scene.solver.factorizations if model.scene.analysis.kind == "transient" else 1
    return Requirements(dofs, space.ndof, elements, estimate_bytes(space.ndof, kept), available, kept)


def refuse_if_too_large(req: Requirements) -> None:
    """Raise :class:`InsufficientMemory` (with the estimate) if the run would not fit in memory."""
    if not req.fits:
        fewer = (f", fewer kept factorisations (solver.factorizations = {req.factorizations}, at least 1)"
                 if req.factorizations > 1 else "")
        raise InsufficientMemory(f"{req.memory_line()}: the run would not fit; use a coarser mesh{fewer}, "
                                 "or --force to try anyway")
