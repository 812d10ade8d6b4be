"""Kept factorisations (ngslce.factorizations): one per key, least recently used recycled.

A small Poisson problem whose matrix is scaled by a known factor per key: the solution of A_k x = b
is x_1 / k exactly, so a factorisation that serves the wrong key, or values that leak between keys,
show as a factor-of-k error; the tolerance 1e-10 is round-off of a direct solve on 100 dofs.
"""

import ngsolve as ng
import pytest
from netgen.geom2d import unit_square

from ngslce.factorizations import FactorizationCache
from ngslce.linalg import resolve_solver


@pytest.fixture(scope="module")
def problem():
    mesh = ng.Mesh(unit_square.GenerateMesh(maxh=0.2))
    fes = ng.H1(mesh, order=2, dirichlet="left")
    u, v = fes.TnT()
    form = ng.BilinearForm(ng.grad(u) * ng.grad(v) * ng.dx + u * v * ng.dx).Assemble()
    rhs = form.mat.CreateColVector()
    rhs.FV().NumPy()[:] = 1.0
    free = fes.FreeDofs()
    unscaled = form.mat.AsVector().FV().NumPy().copy()
    return form, rhs, free, unscaled


def _assemble(problem, scale):
    form, _, _, unscaled = problem
    form.mat.AsVector().FV().NumPy()[:] = scale * unscaled  # what a new assembly at another dt does
    return form.mat


def _solution_scale(problem, entry):
    """k such that the entry's factor inverts k A_1 (from A_1 x = b / k, summed over the free dofs)."""
    form, rhs, free, unscaled = problem
    x = rhs.CreateVector()
    x.data = entry.factor * rhs
    _assemble(problem, 1.0)
    y = rhs.CreateVector()
    y.data = form.mat * x  # A_1 x = b / k on the free dofs
    values, b = y.FV().NumPy(), rhs.FV().NumPy()
    index = [i for i in range(len(b)) if free[i]]
    return float(b[index].sum() / values[index].sum())


def test_each_key_keeps_its_own_values_and_the_oldest_is_recycled(problem):
    cache = FactorizationCache(resolve_solver("auto"), problem[2], capacity=2)
    assert not cache.select(1.0)
    cache.refresh(_assemble(problem, 1.0))
    assert not cache.select(2.0)
    cache.refresh(_assemble(problem, 2.0))
    assert cache.select(1.0) and _solution_scale(problem, cache.current) == pytest.approx(1.0, rel=1e-10)
    assert cache.select(2.0) and _solution_scale(problem, cache.current) == pytest.approx(2.0, rel=1e-10)
    # a third key takes over the least recently used one (1.0): its analysis, new values
    assert not cache.select(3.0)
    cache.refresh(_assemble(problem, 3.0))
    assert _solution_scale(problem, cache.current) == pytest.approx(3.0, rel=1e-10)
    assert not cache.select(1.0)  # gone
    assert cache.select(3.0)  # kept: 2.0 was the oldest this time
    assert (cache.hits, cache.misses) == (3, 4)
    assert len(cache) == 1  # 1.0 is selected but not factorised yet


def test_refresh_of_a_kept_key_takes_the_new_values(problem):
    cache = FactorizationCache(resolve_solver("auto"), problem[2], capacity=3)
    cache.select("a")
    cache.refresh(_assemble(problem, 1.0))
    cache.select("b")
    cache.refresh(_assemble(problem, 5.0))
    cache.select("a")
    cache.refresh(_assemble(problem, 4.0))  # e.g. stale at a new state: refactorised in place
    assert _solution_scale(problem, cache.current) == pytest.approx(4.0, rel=1e-10)
    cache.select("b")
    assert _solution_scale(problem, cache.current) == pytest.approx(5.0, rel=1e-10)


def test_capacity_one_refactorises_the_assembled_matrix_in_place(problem):
    cache = FactorizationCache(resolve_solver("auto"), problem[2], capacity=1)
    entry = cache.refresh(_assemble(problem, 1.0))
    factor = entry.factor
    cache.select(7.0)  # a new key recycles the only entry, analysis included
    entry = cache.refresh(_assemble(problem, 7.0))
    assert entry.matrix is problem[0].mat and entry.factor is factor
    assert _solution_scale(problem, entry) == pytest.approx(7.0, rel=1e-10)


def test_dropped_entry_is_factorised_anew(problem):
    cache = FactorizationCache(resolve_solver("auto"), problem[2], capacity=2)
    cache.select(1.0)
    cache.refresh(_assemble(problem, 1.0))
    cache.drop_current()
    assert not cache.select(1.0) and cache.current.factor is None
    cache.refresh(_assemble(problem, 2.0))
    assert _solution_scale(problem, cache.current) == pytest.approx(2.0, rel=1e-10)


def test_capacity_below_one_is_refused():
    with pytest.raises(ValueError, match="capacity"):
        FactorizationCache("umfpack", None, capacity=0)
