"""ngslce.threads: a run's thread count reaches the BLAS / OpenMP pools in the process (OpenBLAS: one).

MKL (pardiso) and the OpenBLAS builds of ngsolve, numpy and scipy keep their own pools, by default one
thread per core, whatever ngsolve.SetNumThreads says; their spinning threads made a 2-thread run slower
than a 1-thread one (ngslce/threads.py). Run in a child process so that this process's pools stay.
"""

import json
import subprocess
import sys

import pytest

CHILD = """
import json
import ngsolve
from ngslce.threads import hold_library_threads, library_threads
before = library_threads()
said = hold_library_threads(1)
after_one = library_threads()
hold_library_threads(2)
print(json.dumps({"before": before, "after": after_one, "two": library_threads(), "said": said}))
"""


def test_the_run_threads_reach_the_library_pools():
    out = json.loads(subprocess.run([sys.executable, "-c", CHILD], capture_output=True, text=True,
                                    check=True).stdout)
    if not out["before"] or max(out["before"].values()) == 1:
        pytest.skip("no library pool with more than one thread on this machine")
    assert out["after"].keys() >= out["before"].keys()  # (MKL may load its OpenMP runtime meanwhile)
    assert set(out["after"].values()) == {1}, out
    # at two threads MKL (pardiso) takes both, OpenBLAS (small dense algebra) stays at one
    two = out["two"]
    assert all(n == (1 if "openblas" in name else 2) for name, n in two.items()), two
    assert "threads held" in out["said"]
