"""Thread pools of the libraries under NGSolve and numpy, held to the run's thread count.

NGSolve's task manager takes ``solver.threads`` (``ngsolve.SetNumThreads``), but every BLAS and OpenMP
library in the process keeps its own pool, by default as large as the machine: MKL (pardiso), the
OpenBLAS of the ngsolve wheels (umfpack), and the OpenBLAS builds numpy and scipy each bring. Their idle
threads spin, taking cores from the task manager. Measured on 2 cores, Fig. 5 scene at the fine level
(26k dofs, studies/benchmarks/threads.py): with 2 threads a step was 1.3x *slower* than with one, the
residual evaluations inside GMRES steps 4x slower (numpy's OpenBLAS, used by the Krylov solver's
small dense algebra, spinning beside the task manager), and a residual right after a pardiso call no
faster than on one thread (MKL's OpenMP threads spin for 200 ms after each parallel region); two sweep
workers with ``threads = 1`` ran six busy threads. :func:`hold_library_threads` sets MKL's and the
OpenMP pools to the run's count and the OpenBLAS pools to one thread, with threadpoolctl, and lets
OpenMP threads sleep at once after a parallel region.
"""

from __future__ import annotations

import ctypes
import sys
from pathlib import Path


def _openmp_runtime():
    """Intel's OpenMP runtime as loaded by MKL from the ngsolve/mkl wheels (its ``lib/`` beside the
    interpreter), or None."""
    for folder in (Path(sys.prefix) / "lib", Path(sys.base_prefix) / "lib"):
        for candidate in sorted(folder.glob("libiomp5.so*")):
            try:
                return ctypes.CDLL(str(candidate))
            except OSError:
                continue
    return None


def library_threads() -> dict[str, int]:
    """Thread count of every BLAS / OpenMP pool loaded in this process, by library file name."""
    import numpy  # noqa: F401 - load the libraries whose pools are asked about
    import scipy.linalg  # noqa: F401
    from threadpoolctl import threadpool_info

    return {Path(info["filepath"]).name: int(info["num_threads"]) for info in threadpool_info()}


def hold_library_threads(threads: int) -> str:
    """Hold MKL and OpenMP to ``threads`` and OpenBLAS to one thread; returns what was done (for logs).

    Call it after ngsolve, numpy and scipy are imported (threadpoolctl finds the loaded libraries).
    """
    import numpy  # noqa: F401
    import scipy.linalg  # noqa: F401
    from threadpoolctl import ThreadpoolController

    # MKL's pool does pardiso's factorisations (1.7x faster on 2 threads); the OpenBLAS pools serve
    # only small or memory-bound dense algebra (the Krylov solver's), where their threads gain nothing
    # and their spinning took the cores from the task manager (the GMRES steps 4x slower): one thread
    pools = ThreadpoolController()
    pools.select(internal_api=["mkl", "openmp"]).limit(limits=threads)  # kept: not used as a context
    pools.select(internal_api="openblas").limit(limits=1)
    said = ", ".join(f"{name} {n}" for name, n in library_threads().items()) or "no BLAS/OpenMP pools found"
    openmp = _openmp_runtime()
    if openmp is not None:
        openmp.kmp_set_blocktime(ctypes.c_int(0))  # MKL's threads sleep after a parallel region
        said += "; OpenMP blocktime 0"
    return "threads held: " + said


__all__ = ["hold_library_threads", "library_threads"]
