"""Thread counts of the libraries under NGSolve: MKL (pardiso) and OpenBLAS (umfpack's BLAS).

NGSolve's task manager takes ``solver.threads`` (``ngsolve.SetNumThreads``), but MKL and OpenBLAS keep
their own pools, by default as large as the machine. A run that asked for one thread then still
factorised on every core: two sweep workers with ``threads = 1`` on 2 cores ran four busy threads, and
OpenBLAS's idle threads spin (measured, 2 cores under load 6.5: the plain umfpack path 3.5x slower).
:func:`hold_library_threads` sets both pools to the scene's count.
"""

from __future__ import annotations

import ctypes
import importlib.util
import sys
from pathlib import Path


def _mkl_library():
    """MKL's runtime library as loaded by ngsolve's wheel (its ``lib/`` beside the interpreter)."""
    for folder in (Path(sys.prefix) / "lib", Path(sys.base_prefix) / "lib"):
        for candidate in sorted(folder.glob("libmkl_rt.so*")):
            try:
                return ctypes.CDLL(str(candidate))
            except OSError:
                continue
    return None


def _openblas_library():
    spec = importlib.util.find_spec("ngsolve_openblas")
    if spec is None or spec.origin is None:
        return None
    for candidate in sorted(Path(spec.origin).parent.glob("libopenblas*.so*")):
        try:
            return ctypes.CDLL(str(candidate))
        except OSError:
            continue
    return None


def hold_library_threads(threads: int) -> str:
    """Set MKL's and OpenBLAS's thread pools to ``threads``; returns what was done (for logs)."""
    done = []
    mkl = _mkl_library()
    if mkl is not None:
        mkl.MKL_Set_Num_Threads(ctypes.c_int(threads))
        done.append(f"MKL {threads}")
    blas = _openblas_library()
    if blas is not None:
        blas.openblas_set_num_threads(ctypes.c_int(threads))
        done.append(f"OpenBLAS {threads}")
    return "threads held: " + (", ".join(done) if done else "no MKL or OpenBLAS library found")


def mkl_threads() -> int | None:
    """MKL's current maximum thread count, None without MKL."""
    mkl = _mkl_library()
    return None if mkl is None else int(mkl.MKL_Get_Max_Threads())


__all__ = ["hold_library_threads", "mkl_threads"]
