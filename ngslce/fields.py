"""Unknown fields, the product space built from them, and what a physics module sees of them.

A physics module never creates an FESpace itself: it asks for fields with :class:`FieldRequest`, the
simulation merges the requests of the scene's physics into one product space (:func:`build_space`), and
hands each physics a :class:`FieldView` to write its residual with. The view says what a field *is at
the time level where the equations are evaluated* — for a static solve simply the unknown, for
generalized-alpha a combination of the unknown and the previous step — so physics modules stay free of
time stepping (the stepping lives in :mod:`ngslce.timestepping`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import ngsolve as ng

SPACES = {"vector-h1": ng.VectorH1, "h1": ng.H1}


@dataclass(frozen=True)
class FieldRequest:
    """A field a physics module needs.

    Attributes
    ----------
    name : str
        Field name shared between modules (``"d"`` displacement, ``"p"`` solid pressure, ``"T"``...).
    kind : str
        ``"vector-h1"`` or ``"h1"``.
    order : int
        Polynomial order.
    regions : tuple of str
        Volume regions the field lives on.
    dirichlet : tuple of str
        Boundaries where the field is prescribed.
    time_order : int
        0: algebraic (a Lagrange multiplier), 1: first-order in time, 2: second-order in time.
    scale : float
        Characteristic magnitude (internal units) below which changes count as absolute, not
        relative, in step-size control.
    """

    name: str
    kind: str
    order: int
    regions: tuple[str, ...]
    dirichlet: tuple[str, ...] = ()
    time_order: int = 0
    scale: float = 1.0
    #: Per-region orders when requests of different orders were merged (region, order); empty: ``order``
    #: everywhere. The field then has variable order: each element gets its region's order, an edge the
    #: highest order of its elements, so that the field stays continuous (build_space).
    region_orders: tuple[tuple[str, int], ...] = ()

    def order_of(self, region: str) -> int:
        """The polynomial order on volume region ``region``."""
        return dict(self.region_orders).get(region, self.order)


@dataclass
class ProductSpace:
    """The scene's product space and where each field sits in it."""

    space: ng.FESpace
    requests: dict[str, FieldRequest]
    index: dict[str, int] = field(default_factory=dict)

    def component(self, gf: ng.GridFunction, name: str):
        """The component GridFunction of field ``name``."""
        return gf.components[self.index[name]]

    def dof_range(self, name: str):
        """The global dof range of field ``name`` (an ngsolve IntRange)."""
        return self.space.Range(self.index[name])

    def fixed_dofs(self) -> np.ndarray:
        """Indices of the dofs that are not free: Dirichlet dofs and dofs of no element. Newton never
        updates them; their values are boundary data."""
        return np.flatnonzero(~np.array(list(self.space.FreeDofs()), dtype=bool))


def merge_requests(requests: list[FieldRequest]) -> dict[str, FieldRequest]:
    """Merge requests of the same field from several physics (union of regions and Dirichlet sets)."""
    merged: dict[str, FieldRequest] = {}
    for req in requests:
        old = merged.get(req.name)
        if old is None:
            merged[req.name] = req
            continue
        if old.kind != req.kind:
            raise ValueError(f"field {req.name!r} requested as {old.kind} and as {req.kind}")
        orders = {r: old.order_of(r) for r in old.regions}
        for region in req.regions:
            if orders.setdefault(region, req.order_of(region)) != req.order_of(region):
                raise ValueError(f"field {req.name!r} requested with order {orders[region]} and order "
                                 f"{req.order_of(region)} on region {region!r}")
        top = max(orders.values())
        merged[req.name] = FieldRequest(
            req.name, req.kind, top,
            tuple(dict.fromkeys(old.regions + req.regions)),
            tuple(dict.fromkeys(old.dirichlet + req.dirichlet)),
            max(old.time_order, req.time_order), max(old.scale, req.scale),
            tuple((r, o) for r, o in orders.items() if o != top))
    return merged


def _lower_orders(space: ng.FESpace, mesh: ng.Mesh, req: FieldRequest) -> None:
    """Variable order: elements of lower-order regions get their order, and so do their edges unless an
    edge also belongs to an element of higher order (continuity across the region interface)."""
    low = dict(req.region_orders)
    edge_order: dict[int, int] = {}
    for el in mesh.Elements(ng.VOL):
        if el.mat not in req.regions:
            continue
        order = low.get(el.mat, req.order)
        if el.mat in low:
            space.SetOrder(ng.NodeId(ng.ELEMENT, el.nr), order)
        for edge in el.edges:
            edge_order[edge.nr] = max(edge_order.get(edge.nr, 0), order)
    for nr, order in edge_order.items():
        if order < req.order:
            space.SetOrder(ng.NodeId(ng.EDGE, nr), order)
    space.Update()


def build_space(mesh: ng.Mesh, requests: list[FieldRequest]) -> ProductSpace:
    """One product FESpace holding every requested field, in the order first requested."""
    merged = merge_requests(requests)
    spaces, index = [], {}
    for i, (name, req) in enumerate(merged.items()):
        regions = "|".join(req.regions)
        kwargs = {"order": req.order, "definedon": mesh.Materials(regions)}
        if req.dirichlet:
            kwargs["dirichlet"] = "|".join(req.dirichlet)
        component = SPACES[req.kind](mesh, **kwargs)
        if req.region_orders:
            _lower_orders(component, mesh, req)
        spaces.append(component)
        index[name] = i
    space = ng.FESpace(spaces) if len(spaces) > 1 else ng.FESpace([spaces[0]])
    return ProductSpace(space=space, requests=merged, index=index)


class FieldView:
    """The fields as a physics module writes its residual with them.

    This base class is the static view: values are the unknowns themselves and all rates vanish.
    Time integrators derive from it and override :meth:`value`, :meth:`gradient`,
    :meth:`boundary_gradient`, :meth:`velocity` and :meth:`acceleration`. Physics modules take
    derivatives only through :meth:`gradient` (a value at an alpha level is a combination of unknown
    and previous state, which NGSolve cannot differentiate as a whole).
    """

    def __init__(self, product: ProductSpace):
        self.product = product
        trials, tests = product.space.TnT()
        self._trial = {name: trials[i] for name, i in product.index.items()}
        self._test = {name: tests[i] for name, i in product.index.items()}

    def __contains__(self, name: str) -> bool:
        return name in self._trial

    def trial(self, name: str):
        """The unknown at the new time level t_{n+1} (or the static unknown)."""
        return self._trial[name]

    def test(self, name: str):
        """The test function of field ``name``."""
        return self._test[name]

    def value(self, name: str):
        """The field at the time level where the balance laws are evaluated."""
        return self._trial[name]

    def new(self, name: str):
        """The field at t_{n+1} (constraints are imposed there)."""
        return self._trial[name]

    def gradient(self, name: str):
        """Gradient of the field at the evaluation level (a Jacobian matrix for vector fields)."""
        return ng.Grad(self._trial[name])

    def new_gradient(self, name: str):
        """Gradient of the field at t_{n+1}."""
        return ng.Grad(self._trial[name])

    def boundary_gradient(self, name: str):
        """Gradient of the field at the evaluation level, for use in boundary integrals (d/ds along the
        boundary is ``boundary_gradient(name) * tangent``)."""
        return ng.Grad(self._trial[name].Trace())

    def velocity(self, name: str):
        """Time derivative of the field at the evaluation level (zero when static)."""
        return self._zero(name)

    def acceleration(self, name: str):
        """Second time derivative at the evaluation level (zero when static)."""
        return self._zero(name)

    def _zero(self, name: str):
        dim = self.product.space.components[self.product.index[name]].dim
        return ng.CoefficientFunction((0,) * dim) if dim > 1 else ng.CoefficientFunction(0)


class StateView(FieldView):
    """The fields of a GridFunction on the product space, for evaluating diagnostics (no test functions)."""

    def __init__(self, product: ProductSpace, state: ng.GridFunction):
        super().__init__(product)
        self.state = state

    def trial(self, name: str):
        return self.product.component(self.state, name)

    value = new = trial

    def gradient(self, name: str):
        return ng.Grad(self.trial(name))

    new_gradient = gradient

    def boundary_gradient(self, name: str):
        return ng.BoundaryFromVolumeCF(ng.Grad(self.trial(name)))

    def test(self, name: str):
        raise TypeError("a StateView evaluates fields; it has no test functions")
