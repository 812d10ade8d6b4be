"""Manufactured solutions for ngslce.physics.fluid: Taylor-Hood convergence rates, fixed and ALE meshes.

Steady Stokes and Navier-Stokes on the unit square, exact velocity v = (-sin(pi x) sin(pi y),
-cos(pi x) cos(pi y)) (divergence-free), pressure p = sin(pi x) cos(pi y) + x/2. Dirichlet data on the
left, bottom and right sides, the top is the do-nothing outlet carrying the exact traction sigma n (minus
the backflow term for Navier-Stokes: the exact v_y = cos(pi x) on the top is an inflow for x > 1/2, so
the backflow stabilisation is exercised). The body force is derived symbolically from the exact fields
with CoefficientFunction.Diff; its leaves are the coordinates of the *current* points, so the same code
serves (a) the fixed mesh, x = X, and (b) an ALE mesh, x = X + d(X), with a prescribed displacement d
that moves the left, right and top sides by up to 0.3 (min J = 0.73), and (c) the same map moving with
the mesh velocity w = 2 d while the flow is steady in space (the ALE rate of v is then grad_x v w;
for Stokes too, whose rate at fixed x is partial_t v|_X - grad_x v w: without that term, measured rates
-0.07 / -0.01 / 0.01).

Errors are measured in the physical domain (J dX); rates are least-squares fits of log error against
log h over Netgen meshes with h = 1/4 ... 1/32 (k = 2, 3; k = 4 from 1/8, marked slow). Tolerance: the
fitted rate must exceed the optimal one (k + 1 for the L2 and k for the H1 velocity error, k for the
L2 pressure error) minus 0.2. The meshes are unstructured and not exactly self-similar; the measured
fits lie between optimal - 0.0 and optimal + 0.4 (pre-asymptotic superconvergence of the ALE pressure),
so no upper bound of +0.2 is imposed, only a ceiling of +0.6 (a rate far above optimal would mean the
error is measured against the discrete solution itself). Mutations of the form each drop a rate below 0.1
or make Newton fail (measured: no F^-1 on the test gradient, no J, sign of w, sym grad without the
factor 2, sign of the backflow term).
"""

from __future__ import annotations

import math

import numpy as np
import ngsolve as ng
import pytest
from netgen.geom2d import unit_square

from ngslce.fields import FieldView, build_space
from ngslce.linalg import resolve_solver
from ngslce.newton import NewtonSolver
from ngslce.physics.fluid import Fluid, cofactor

RHO, ETA = 1.0, 0.1  # Reynolds number about 10 at velocity and length scale 1
WALL, OUTLET = ("left", "bottom", "right"), "top"
TOL, CEILING = 0.2, 0.6
MESH_VELOCITY = 2.0  # w = 2 d: a mesh speed of up to 0.6, comparable to the flow's
LEVELS = {2: (4, 8, 16, 32), 3: (4, 8, 16, 32), 4: (8, 16, 32)}


def exact(x1, x2):
    """Exact velocity and pressure as CoefficientFunctions of the current coordinates x1, x2."""
    pi = math.pi
    v = ng.CoefficientFunction((-ng.sin(pi * x1) * ng.sin(pi * x2), -ng.cos(pi * x1) * ng.cos(pi * x2)))
    p = ng.sin(pi * x1) * ng.cos(pi * x2) + 0.5 * x1
    return v, p


def derived(x1, x2, navier_stokes: bool):
    """Exact v, p, grad_x v, sigma and the body force f = rho (grad v) v - div sigma."""
    v, p = exact(x1, x2)
    coords = (x1, x2)
    grad = ng.CoefficientFunction(tuple(v[i].Diff(coords[j]) for i in range(2) for j in range(2)),
                                  dims=(2, 2))
    sigma = ETA * (grad + grad.trans) - p * ng.Id(2)
    div_sigma = ng.CoefficientFunction(tuple(sum(sigma[i, j].Diff(coords[j]) for j in range(2))
                                             for i in range(2)))
    force = -div_sigma + RHO * grad * v if navier_stokes else -div_sigma
    return v, p, grad, sigma, force


class PrescribedMapView(FieldView):
    """The static view plus a prescribed ALE displacement "d", its velocity w and the rate of "v".

    For a flow that is steady in space while the mesh moves with velocity w, the time derivative at a
    fixed reference point is d/dt v(X + d(X, t)) = grad_x v w: given as the exact rate of "v".
    """

    def __init__(self, product, d, w=None, rate_v=None):
        super().__init__(product)
        self.d, self.w, self.rate_v = d, w, rate_v

    def __contains__(self, name):
        return name == "d" or super().__contains__(name)

    def value(self, name):
        return self.d if name == "d" else super().value(name)

    def new(self, name):
        return self.d if name == "d" else super().new(name)

    def gradient(self, name):
        return ng.Grad(self.d) if name == "d" else super().gradient(name)

    def new_gradient(self, name):
        return ng.Grad(self.d) if name == "d" else super().new_gradient(name)

    def velocity(self, name):
        if name == "d":
            return ng.CoefficientFunction((0, 0)) if self.w is None else self.w
        if name == "v" and self.rate_v is not None:
            return self.rate_v
        return super().velocity(name)


def unit_square_mesh(n: int) -> ng.Mesh:
    ngmesh = unit_square.GenerateMesh(maxh=1.0 / n)
    ngmesh.SetMaterial(1, "fluid")
    return ng.Mesh(ngmesh)


def map_displacement(mesh, order):
    """A smooth ALE displacement moving the left, right and top sides; the bottom stays."""
    d = ng.GridFunction(ng.VectorH1(mesh, order=order))
    X, Y = ng.x, ng.y
    d.Set(ng.CoefficientFunction((0.15 * ng.sin(math.pi * Y) * (1 + X),
                                  0.15 * ng.sin(math.pi * X) * Y**2 + 0.1 * X * Y)))
    return d


def solve_mms(n: int, order: int, model: str, ale: bool, moving: bool = False):
    """Solve on the level-n mesh; return (h, L2 error v, H1 error v, L2 error p, min J).

    ``moving``: the mesh moves with velocity w = MESH_VELOCITY d (see PrescribedMapView).
    """
    mesh = unit_square_mesh(n)
    fluid = Fluid(RHO, ETA, model=model, order=order, wall=WALL, outlet=OUTLET)
    fluid.check_mesh(mesh)
    product = build_space(mesh, fluid.requests())
    # Current coordinates x = X + d(X) as GridFunctions: the leaves the exact solution is built on
    coord_space = ng.H1(mesh, order=order)
    x1, x2 = ng.GridFunction(coord_space), ng.GridFunction(coord_space)
    if ale:
        d = map_displacement(mesh, order)
        F = ng.Id(2) + ng.Grad(d)
        J, Finv = ng.Det(F), ng.Inv(F)
        x1.Set(ng.x + d[0])
        x2.Set(ng.y + d[1])
        area_normal = cofactor(ng.Id(2) + ng.Grad(d)) * ng.specialcf.normal(2)  # n da/dA
    else:
        view = FieldView(product)
        J, Finv = ng.CoefficientFunction(1.0), ng.Id(2)
        x1.Set(ng.x)
        x2.Set(ng.y)
        area_normal = ng.specialcf.normal(2)
    ns = model == "navier-stokes"
    v_ex, p_ex, grad_ex, sigma_ex, force = derived(x1, x2, ns)
    w = MESH_VELOCITY * d if moving else ng.CoefficientFunction((0, 0))
    if ale:
        view = PrescribedMapView(product, d, w, grad_ex * w if moving else None)
    traction = sigma_ex * area_normal  # sigma n da/dA on the outlet
    if ns:
        flux = (v_ex - w) * area_normal
        traction = traction - 0.5 * RHO * ng.IfPos(flux, 0, flux) * v_ex
    phi = view.test("v")
    form = ng.BilinearForm(product.space, symmetric=False)
    form += fluid.residual(view)
    form += -J * force * phi * ng.dx(bonus_intorder=3)
    form += -traction * phi * ng.ds(OUTLET, bonus_intorder=3)
    state = ng.GridFunction(product.space)
    product.component(state, "v").Set(v_ex, definedon=mesh.Boundaries("|".join(WALL)))
    NewtonSolver(form, product, resolve_solver("auto"), tolerance=1e-11, max_iterations=12,
                 reuse_jacobian=False).solve(state, label=f"mms n={n}")
    v_h, p_h = product.component(state, "v"), product.component(state, "pf")
    dx = ng.dx(bonus_intorder=4)
    err = lambda e: math.sqrt(abs(ng.Integrate(J * ng.InnerProduct(e, e) * dx, mesh)))  # noqa: E731
    h = math.sqrt(2.0 / mesh.ne)  # the leg of a right isosceles triangle of the mean element area
    j_min = min(J(mesh(a, b)) for a in np.linspace(0, 1, 21) for b in np.linspace(0, 1, 21))
    return h, err(v_h - v_ex), err(ng.Grad(v_h) * Finv - grad_ex), err(p_h - p_ex), j_min


def fitted_rate(h, e) -> float:
    return float(np.polyfit(np.log(h), np.log(e), 1)[0])


CASES = [(model, k, ale, False) for model in ("stokes", "navier-stokes") for k in (2, 3, 4)
         for ale in (False, True)] + [("navier-stokes", 2, True, True), ("stokes", 2, True, True)]


def _case(model, k, ale, moving):
    marks = [pytest.mark.slow] if k == 4 else []  # k = 4: 60 s for the four cases
    return pytest.param(model, k, ale, moving, marks=marks,
                        id=f"{model}-k{k}-{('moving' if moving else 'ale') if ale else 'fixed'}")


@pytest.mark.parametrize("model,order,ale,moving", [_case(*c) for c in CASES])
def test_taylor_hood_rates(model, order, ale, moving):
    rows = [solve_mms(n, order, model, ale, moving) for n in LEVELS[order]]
    h, ev, egv, ep, jmin = (np.array(c) for c in zip(*rows))
    rates = fitted_rate(h, ev), fitted_rate(h, egv), fitted_rate(h, ep)
    print(f"\n{model} k={order} {'ale' if ale else 'fixed'}{' moving' if moving else ''} "
          f"min J {jmin.min():.3f}")
    for row in rows:
        print("  h %.4f  |v|L2 %.3e  |v|H1 %.3e  |p|L2 %.3e" % row[:4])
    print("  rates L2 v %.2f  H1 v %.2f  L2 p %.2f" % rates)
    if ale:
        assert 0.5 < jmin.min() < 0.95  # the map really deforms the square, and stays invertible
    optimal = (order + 1, order, order)
    for name, rate, best in zip(("L2 velocity", "H1 velocity", "L2 pressure"), rates, optimal):
        assert best - TOL < rate < best + CEILING, f"{name} rate {rate:.2f}, optimal {best}"
    # accuracy on the finest mesh (measured: k = 2 1.8e-5 / 5.0e-4, k = 3 3.5e-7 / 1.4e-5): guards
    # against a solution that converges at the right rate to something else
    assert ev[-1] < 5 * 10.0 ** -(2 * order + 1) and ep[-1] < 2 * 10.0 ** -(order + 1)


def test_rejects_bad_parameters():
    with pytest.raises(ValueError, match="model"):
        Fluid(1.0, 1.0, model="euler")
    with pytest.raises(ValueError, match="viscosity"):
        Fluid(1.0, 0.0)
    with pytest.raises(ValueError, match="density"):
        Fluid(-1.0, 1.0)
    with pytest.raises(ValueError, match="order"):
        Fluid(1.0, 1.0, order=1)
    with pytest.raises(ValueError, match="outlet"):
        Fluid(1.0, 1.0, wall=("wall", "top"), outlet="top")


def test_check_mesh_names_missing_outlet():
    mesh = unit_square_mesh(2)
    with pytest.raises(ValueError, match="outlet.*'lid'"):
        Fluid(1.0, 1.0, wall=WALL, outlet="lid").check_mesh(mesh)
    with pytest.raises(ValueError, match="wall.*'wall'"):
        Fluid(1.0, 1.0, wall="wall", outlet="top").check_mesh(mesh)
    Fluid(1.0, 1.0, wall=WALL, outlet="top").check_mesh(mesh)


def test_requests_and_scene_conversion():
    from types import SimpleNamespace
    scene = SimpleNamespace(fluid=SimpleNamespace(density=1000.0, viscosity=1e-3, model="navier-stokes",
                                                  convection="convective"),
                            mesh=SimpleNamespace(fluid_order=3), gravity=SimpleNamespace(acceleration=9.81))
    fluid = Fluid.from_scene(scene)
    assert fluid.density == pytest.approx(1e-3) and fluid.viscosity == pytest.approx(1e-6)
    assert fluid.gravity == pytest.approx(9.81e-3) and fluid.order == 3 and fluid.convective
    assert fluid.convection == "convective"
    v, p = fluid.requests()
    assert (v.name, v.kind, v.order, v.regions, v.dirichlet, v.time_order) == \
        ("v", "vector-h1", 3, ("fluid",), ("wall",), 1)
    assert (p.name, p.kind, p.order, p.regions, p.dirichlet, p.time_order) == ("pf", "h1", 2, ("fluid",), (), 0)


@pytest.mark.parametrize("ale", [False, True])
def test_skew_symmetric_convection_does_no_work(ale):
    """Temam's form: for any velocity vanishing on the boundary, on a fixed or a mapped domain (mesh at
    rest), int (grad_x v v + 1/2 div_x v v) . v dx = 1/2 int v.grad|v|^2 + div v |v|^2 dx = 0 by parts.
    The discrete v is not divergence-free, so the convective form alone does work (the energy source
    the skew form removes). J grad_x v = grad v cof(F)^T is polynomial on the P2 map, so the quadrature
    is exact up to round-off: the skew form's work is asked below 1e-12 of the convective form's."""
    mesh = unit_square_mesh(4)
    space = ng.VectorH1(mesh, order=3, dirichlet=".*")
    v = ng.GridFunction(space)
    rng = np.random.default_rng(7)
    v.vec.FV().NumPy()[:] = rng.standard_normal(space.ndof) * np.array(space.FreeDofs(), dtype=float)
    if ale:
        d = map_displacement(mesh, 2)
        F = ng.Id(2) + ng.Grad(d)
        J, grad_v = ng.Det(F), ng.Grad(v) * ng.Inv(F)
    else:
        J, grad_v = 1.0, ng.Grad(v)
    work = {}
    for form in ("skew-symmetric", "convective"):
        term = Fluid(RHO, ETA, model="navier-stokes", convection=form).convection_term(v, grad_v, v)
        work[form] = ng.Integrate(J * term * v * ng.dx(bonus_intorder=8), mesh)
    # the size of the integrand, for scale: int |grad_x v v . v| dx
    size = ng.Integrate(J * ng.sqrt((grad_v * v * v) ** 2) * ng.dx(bonus_intorder=8), mesh)
    print(f"\nwork: convective {work['convective']:.3e}, skew {work['skew-symmetric']:.3e}, size {size:.3e}")
    assert abs(work["convective"]) > 0.01 * size  # the discrete v does work through its divergence
    assert abs(work["skew-symmetric"]) < 1e-12 * size
