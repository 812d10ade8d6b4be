"""ngslce.threads: a run's thread count reaches the solver libraries' own pools.

MKL (pardiso) keeps its own pool, by default one thread per core, whatever ngsolve.SetNumThreads says:
a sweep of single-threaded workers then oversubscribed the machine. Run in a child process so that this
test process's pools stay as they were.
"""

import subprocess
import sys

import pytest

from ngslce.threads import mkl_threads

CHILD = """
import ngsolve
from ngslce.threads import hold_library_threads, mkl_threads
before = mkl_threads()
said = hold_library_threads(1)
print(before, mkl_threads(), said, sep="|")
"""


@pytest.mark.skipif(mkl_threads() is None, reason="no MKL in this installation")
def test_holding_one_thread_sets_mkls_pool():
    out = subprocess.run([sys.executable, "-c", CHILD], capture_output=True, text=True, check=True).stdout
    before, after, said = out.strip().split("|")
    # the test means something only where MKL would otherwise take more (2 cores here: it took 2)
    if int(before) == 1:
        pytest.skip("MKL is single-threaded on this machine anyway")
    assert int(after) == 1, out
    assert "MKL 1" in said
