"""Scenes: what is simulated, as frozen dataclasses read from a TOML file (SI units).

A scene has one table per concern. The physics tables ``[heat]``, ``[light]``, ``[fluid]``,
``[mesh_motion]``, ``[gravity]`` and ``[actuation]`` are optional: a table that is absent or has
``enabled = false`` switches that physics off, the corresponding attribute of :class:`Scene` is ``None``
and the simulation creates none of its unknowns. The defaults of every table reproduce Table 1 and §3 of
the paper (Norouzikudiani et al.), with the clamp placement of doc/design.md §1 (bottom edge at 8.0 mm,
centred). All checks run in :func:`load_scene` / :func:`scene_from_dict`, before any meshing.

Coordinates: the tank spans x in [0, tank_width], y in [0, tank_height]; the beam stands vertically with
its clamped bottom edge centred at (clamp_x, clamp_y). Its front face looks towards -x (the light comes
from the left wall), its back face towards +x, its tip is the top edge.
"""

from __future__ import annotations

import dataclasses
import tomllib
from dataclasses import dataclass
from pathlib import Path

from .resolution import RESOLUTION_LEVELS, expand_level
from .scene_checks import check_across_tables
from .scene_light import LightSource, sources_reference, with_sources
from .scene_run import Analysis, Diagnostics, Output, Solver, TimeStepping
from .schema import SceneError, build_section, parameter, section_reference

SOLID_MODELS = ("lce-neo-hooke", "st-venant-kirchhoff")
STRETCH_LAWS = ("korpas-fit", "paper-calibrated", "table", "linear")


@dataclass(frozen=True)
class Geometry:
    """Tank and beam dimensions (m)."""

    tank_width: float = parameter(25e-3, "m", "tank width D", gt=0)
    tank_height: float = parameter(25e-3, "m", "tank height D", gt=0)
    beam_length: float = parameter(6e-3, "m", "beam length L", gt=0)
    beam_thickness: float = parameter(60e-6, "m", "beam thickness H", gt=0)
    beam_width: float = parameter(1e-3, "m", "out-of-plane beam width W (reported powers are per W)", gt=0)
    clamp_x: float = parameter(12.5e-3, "m", "x of the centre of the clamped edge")
    clamp_y: float = parameter(8.0e-3, "m", "height of the clamped (bottom) edge")

    def check(self, path, given):
        half = self.beam_thickness / 2
        if not 0 < self.clamp_x - half or not self.clamp_x + half < self.tank_width:
            raise SceneError(f"{path}.clamp_x", f"{self.clamp_x!r} puts the beam outside the tank; must be in "
                             f"({half:g}, {self.tank_width - half:g}) (m)")
        if not 0 < self.clamp_y < self.tank_height:
            raise SceneError(f"{path}.clamp_y", f"{self.clamp_y!r} is outside the tank; must be in "
                             f"(0, {self.tank_height:g}) (m)")
        room = self.tank_height - self.clamp_y
        if not self.beam_length < room:
            raise SceneError(f"{path}.beam_length", f"{self.beam_length!r} is longer than the tank above the "
                             f"clamp; must be < tank_height - clamp_y = {room:g} (m)")
        if not self.beam_thickness < self.beam_length:
            raise SceneError(f"{path}.beam_thickness", f"{self.beam_thickness!r} must be < beam_length "
                             f"= {self.beam_length:g} (m)")


@dataclass(frozen=True)
class MeshOptions:
    """Discretisation: polynomial orders and element counts/sizes."""

    solid_order: int = parameter(3, "-", "polynomial order of the solid displacement (pressure: one less)",
                                 ge=2, le=8)
    beam_elements_across: int = parameter(3, "-", "quadrilaterals across the beam thickness", ge=1, le=64)
    beam_elements_along: int = parameter(24, "-", "quadrilaterals along the beam length", ge=1, le=4000)
    along_grading: float = parameter(4.0, "-", "ratio of the longest to the shortest (clamp-side) element "
                                     "along the beam; 1 is uniform", ge=1, le=1000)
    across_grading: float = parameter(3.0, "-", "ratio of the central to the face elements across the "
                                      "thickness (the light is absorbed within d_r of a face); 1 is "
                                      "uniform", ge=1, le=100)
    heat_order: int | None = parameter(None, "-", "order of the temperature (default: solid_order)", ge=1,
                                       le=8)
    fluid_order: int = parameter(2, "-", "Taylor-Hood velocity order of the fluid (pressure: one less)",
                                 ge=2, le=6)
    fluid_h_beam: float = parameter(0.25e-3, "m", "fluid element size next to the beam", gt=0)
    fluid_h_max: float = parameter(2.5e-3, "m", "largest fluid element size (at the walls)", gt=0)
    fluid_grading: float = parameter(0.3, "-", "Netgen mesh grading of the fluid (small = slow growth)",
                                     gt=0, le=1)
    level: str | None = parameter(None, "-", "a named resolution (ngslce.resolution: its values first, the "
                                  "fields given beside it on top; unset: the defaults, the 'default' level)",
                                  choices=tuple(RESOLUTION_LEVELS))


@dataclass(frozen=True)
class StretchLaw:
    """Spontaneous stretch lambda_par(T) along the director (paper eq. 4); lambda_perp = 1/lambda_par."""

    kind: str = parameter("korpas-fit", "-", "law: fit of Korpas et al. 2021; that fit calibrated to the "
                          "paper's Fig. 5 (its rise scaled by s*, capped at its data's 120 C: "
                          "ngslce.materials); monotone table; or linear",
                          choices=STRETCH_LAWS)
    reference_temperature: float = parameter(293.15, "K", "stress-free temperature, lambda_par(T_ref) = 1 "
                                             "(default: the paper's T_0)", gt=0)
    linear_coefficient: float = parameter(1.24e-3, "1/K", "korpas-fit and linear: slope a of the linear "
                                          "part, lambda = 1 - a (T - T_ref)", ge=0)
    transition_drop: float = parameter(0.406, "-", "korpas-fit: contraction D of the nematic-isotropic step",
                                       ge=0, lt=1)
    transition_temperature: float = parameter(378.25, "K", "korpas-fit: centre T_c of the step", gt=0)
    transition_width: float = parameter(4.23, "K", "korpas-fit: width w of the step", gt=0)
    temperatures: tuple[float, ...] = parameter((), "K", "table: increasing temperatures", gt=0)
    stretches: tuple[float, ...] = parameter((), "-", "table: lambda_par at those temperatures", gt=0)
    minimum_stretch: float = parameter(0.3, "-", "linear: lambda_par is not allowed below this", gt=0, le=1)
    temperature_scale: float = parameter(1.0, "-", "any kind: the law is evaluated at T_ref + s (T - T_ref), "
                                         "a material s times as sensitive to heating (paper-calibrated: "
                                         "s times its s*)", gt=0, le=100)

    def check(self, path, given):
        kind_keys = {
            "korpas-fit": {"linear_coefficient", "transition_drop", "transition_temperature", "transition_width"},
            "paper-calibrated": set(),  # the Korpas fit's own parameters: s* was fitted with them
            "table": {"temperatures", "stretches"},
            "linear": {"linear_coefficient", "minimum_stretch"},
        }
        used = kind_keys[self.kind] | {"kind", "reference_temperature", "temperature_scale"}
        for key in sorted(given - used):
            raise SceneError(f"{path}.{key}", f"is not used by kind = {self.kind!r}; that kind takes: "
                             f"{', '.join(sorted(used))}")
        if self.kind == "table":
            t, s = self.temperatures, self.stretches
            if len(t) < 2 or len(t) != len(s):
                raise SceneError(f"{path}.temperatures", f"needs at least 2 values and as many as stretches "
                                 f"(got {len(t)} temperatures, {len(s)} stretches)")
            if any(b <= a for a, b in zip(t, t[1:])):
                raise SceneError(f"{path}.temperatures", "must be strictly increasing")


@dataclass(frozen=True)
class Solid:
    """The beam's material (paper eq. 1-7, 20)."""

    model: str = parameter("lce-neo-hooke", "-", "constitutive model", choices=SOLID_MODELS)
    youngs_modulus: float = parameter(5e6, "Pa", "Young's modulus E (LCE: shear modulus E/3)", gt=0)
    density: float = parameter(1400.0, "kg/m^3", "mass density rho_s", gt=0)
    poisson_ratio: float | None = parameter(None, "-", "st-venant-kirchhoff only: Poisson ratio", gt=-1,
                                            lt=0.5)
    clamp: str = parameter("fixed", "-", "clamped edge: u = 0, or the exact arc of [actuation] kind='arc'",
                           choices=("fixed", "exact-arc"))
    stretch_law: StretchLaw = dataclasses.field(default_factory=StretchLaw)

    def check(self, path, given):
        if self.model == "st-venant-kirchhoff" and self.poisson_ratio is None:
            raise SceneError(f"{path}.poisson_ratio", "is required by model = 'st-venant-kirchhoff'; "
                             "must be > -1 and < 0.5")
        if self.model == "lce-neo-hooke" and self.poisson_ratio is not None:
            raise SceneError(f"{path}.poisson_ratio", "the LCE model is incompressible (nu = 1/2); remove it")


@dataclass(frozen=True)
class Actuation:
    """A prescribed spontaneous stretch across the thickness instead of a temperature (verification)."""

    kind: str = parameter("arc", "-", "'arc': lambda = sqrt(1 - 2 k X1), stress-free as an arc of "
                          "curvature k; 'linear': lambda = 1 - k X1", choices=("arc", "linear"))
    curvature: float = parameter(261.8, "1/m", "curvature k; X1 is across the thickness, +x side positive")
    tip_curvature: float = parameter(0.0, "1/m", "a second mode: curvature growing linearly along the beam "
                                     "from 0 at the clamp to this at the tip, added to k")
    period: float | None = parameter(None, "s", "transient: a stroke of this period, k times sin(2 pi t / "
                                     "period) and the tip mode times sin(2 pi t / period + phase), about "
                                     "mean_curvature, ramped in over the first period (ngslce.physics."
                                     "actuation); default: constant", gt=0)
    mean_curvature: float = parameter(0.0, "1/m", "a uniform curvature the stroke oscillates about (without "
                                      "a period: added to k)")
    phase_deg: float = parameter(0.0, "deg", "stroke: phase of the tip mode ahead of the uniform one (0 or "
                                 "180: a reciprocal stroke; 90: the modes trace a loop)", ge=-360, le=360)

    def check(self, path, given):
        if "phase_deg" in given and self.period is None:
            raise SceneError(f"{path}.phase_deg", "is used only with period (a stroke); set period or remove it")


@dataclass(frozen=True)
class Heat:
    """Heat conduction in the beam (paper eq. 11-14)."""

    specific_heat: float = parameter(1600.0, "J/(kg K)", "specific heat C_s", gt=0)
    conductivity_parallel: float = parameter(0.8, "W/(m K)", "conductivity along the director k_par", gt=0)
    conductivity_perpendicular: float = parameter(0.2, "W/(m K)", "conductivity across k_perp", gt=0)
    heat_transfer_coefficient: float = parameter(900.0, "W/(m^2 K)", "convective coefficient h on the whole "
                                                 "beam boundary", ge=0)
    environment_temperature: float = parameter(293.15, "K", "T_env", gt=0)
    initial_temperature: float = parameter(293.15, "K", "T_0", gt=0)


@dataclass(frozen=True)
class Light:
    """Gaussian light sheet with Beer-Lambert absorption (paper eq. 8-10, 14); with ``[[light.sources]]``
    several sheets, this table then holding their shared settings (:mod:`ngslce.scene_light`)."""

    peak_intensity: float = parameter(1.8e5, "W/m^2", "peak intensity J_o (18,000 mW/cm^2 = 1.8e5 W/m^2)",
                                      ge=0)
    center_height: float = parameter(8.5e-3, "m", "height x2o of the Gaussian's centre")
    sigma: float = parameter(0.265e-3, "m", "Gaussian width sigma", gt=0)
    direction_deg: float = parameter(0.0, "deg", "direction alpha of travel, from +x towards +y", gt=-90,
                                     lt=90)
    penetration_depth: float = parameter(5e-6, "m", "Beer-Lambert penetration depth d_r", gt=0)
    entry: str = parameter("reference-front", "-", "where light enters: the reference front face only "
                           "(the paper) or any lit face", choices=("reference-front", "lit-faces"))
    self_shadowing: bool = parameter(True, "-", "ray-traced self-shadowing")
    shadow_coupling: str = parameter("in-step", "-", "transient runs: the lit fractions a step uses are those "
                                     "of its own state, iterated to a fixed point within the step "
                                     "('in-step'), or those of the previous step's end ('lagged': one step "
                                     "behind, first order in dt)", choices=("in-step", "lagged"))
    # Newton leaves the positions uncertain by ~0.1 x time.tolerance x |d|, which moves a shadow edge
    # across a facet by a few 1e-3 of its length at the default tolerance: a much tighter shadow
    # tolerance would chase Newton's noise, so by default it follows time.tolerance (tightened with it).
    shadow_tolerance: float | None = parameter(None, "-", "in-step: the shadow iteration ends when no facet's "
                                               "lit fraction changes by more than this (default: 10 x "
                                               "time.tolerance)", gt=0, lt=1)
    shadow_iterations: int = parameter(6, "-", "in-step: shadow re-solves per step before the step is "
                                       "rejected and retried with half the step", ge=1, le=100)
    switch_on_time: float = parameter(0.0, "s", "time at which the light switches on", ge=0)
    #: several sheets (``[[light.sources]]``, ngslce.scene_light); empty: this table is the one sheet
    sources: tuple[LightSource, ...] = ()


@dataclass(frozen=True)
class Fluid:
    """Incompressible Newtonian fluid on the ALE domain (paper eq. 15-17, 21)."""

    model: str = parameter("stokes", "-", "unsteady Stokes (the paper) or Navier-Stokes",
                           choices=("stokes", "navier-stokes"))
    density: float = parameter(1000.0, "kg/m^3", "fluid density rho_f", gt=0)
    viscosity: float = parameter(1e-3, "Pa s", "dynamic viscosity eta", gt=0)
    convection: str = parameter("skew-symmetric", "-", "navier-stokes: the convective term with Temam's "
                                "1/2 (div v) v (energy-stable; ngslce.physics.fluid) or as written",
                                choices=("skew-symmetric", "convective"))

    def check(self, path, given):
        if "convection" in given and self.model != "navier-stokes":
            raise SceneError(f"{path}.convection", "is used only with model = \"navier-stokes\" (Stokes has "
                             "no convective term); remove it or set the model")


@dataclass(frozen=True)
class MeshMotion:
    """Yeoh mesh smoothing (paper eq. 18-19), stiffened by element size."""

    c1: float = parameter(1.0, "-", "Yeoh C1", ge=0)
    c2: float = parameter(100.0, "-", "Yeoh C2", ge=0)
    c3: float = parameter(0.0, "-", "Yeoh C3", ge=0)
    bulk: float = parameter(1.0, "-", "artificial bulk modulus kappa", ge=0)
    stiffening: str = parameter("inverse-area", "-", "scaling of the stiffness by element size",
                                choices=("none", "inverse-area"))
    # 0.3: the water's fields are sampled on the old mesh straightened at the current positions; below
    # ~0.15 some of its triangles invert there (15 mm beam at 105 deg, min det 0.11: 6 of 939)
    remesh_min_det: float = parameter(0.3, "-", "remesh when min det of the ALE map falls below this "
                                      "(0: never)", ge=0, lt=1)


@dataclass(frozen=True)
class Gravity:
    """Gravity (and buoyancy when a fluid is present), pointing along -y."""

    acceleration: float = parameter(9.81, "m/s^2", "gravitational acceleration g", ge=0)


PHYSICS_SECTIONS = {"heat": Heat, "light": Light, "fluid": Fluid, "mesh_motion": MeshMotion,
                    "gravity": Gravity, "actuation": Actuation}
ALWAYS_SECTIONS = {"geometry": Geometry, "mesh": MeshOptions, "solid": Solid, "analysis": Analysis,
                   "time": TimeStepping, "solver": Solver, "output": Output, "diagnostics": Diagnostics}


@dataclass(frozen=True)
class Scene:
    """A whole scene. Physics attributes are ``None`` when switched off."""

    name: str = "scene"
    description: str = ""
    geometry: Geometry = dataclasses.field(default_factory=Geometry)
    mesh: MeshOptions = dataclasses.field(default_factory=MeshOptions)
    solid: Solid = dataclasses.field(default_factory=Solid)
    analysis: Analysis = dataclasses.field(default_factory=Analysis)
    time: TimeStepping = dataclasses.field(default_factory=TimeStepping)
    solver: Solver = dataclasses.field(default_factory=Solver)
    output: Output = dataclasses.field(default_factory=Output)
    diagnostics: Diagnostics = dataclasses.field(default_factory=Diagnostics)
    heat: Heat | None = None
    light: Light | None = None
    fluid: Fluid | None = None
    mesh_motion: MeshMotion | None = None
    gravity: Gravity | None = None
    actuation: Actuation | None = None
    source: str = ""  # the TOML text the scene was read from ("" if built in code)

    @property
    def physics(self) -> list[str]:
        """Names of the physics this scene switches on (the solid is always present)."""
        return ["solid"] + [name for name in PHYSICS_SECTIONS if getattr(self, name) is not None]

    def replace(self, **changes) -> "Scene":
        """A copy with some attributes replaced (e.g. ``scene.replace(fluid=None)``), checked again."""
        new = dataclasses.replace(self, **changes)
        check_across_tables(new)
        return new

    def at_resolution(self, level: str, **overrides) -> "Scene":
        """A copy whose ``[mesh]`` is the named level with ``overrides`` on top (the other mesh fields at
        their defaults), as the TOML table ``level = ...`` with those keys gives; checked again."""
        return self.replace(mesh=build_section(MeshOptions, expand_level({"level": level, **overrides}), "mesh"))

    def with_stretch_law(self, **fields) -> "Scene":
        """A copy with fields of ``solid.stretch_law`` replaced (e.g. ``kind="korpas-fit"``), checked again."""
        law = dataclasses.replace(self.solid.stretch_law, **fields)
        return self.replace(solid=dataclasses.replace(self.solid, stretch_law=law))


def _optional_section(cls, table, path):
    if table is None:
        return None
    if not isinstance(table, dict):
        raise SceneError(path, f"must be a table, got {table!r}")
    table = dict(table)
    enabled = table.pop("enabled", True)
    if not isinstance(enabled, bool):
        raise SceneError(f"{path}.enabled", f"expected true or false, got {enabled!r}")
    if not enabled:
        return None
    if cls is Light:  # its array of tables is built on its own (ngslce.scene_light)
        sources = table.pop("sources", None)
        return with_sources(build_section(cls, table, path), sources, set(table), path)
    return build_section(cls, table, path)


def scene_from_dict(data: dict, source: str = "") -> Scene:
    """Build and check a :class:`Scene` from a parsed TOML document."""
    data = dict(data)
    known = {"name", "description"} | set(PHYSICS_SECTIONS) | set(ALWAYS_SECTIONS)
    for key in data:
        if key not in known:
            raise SceneError(key, f"unknown table or key; a scene has: {', '.join(sorted(known))}")
    kwargs = {}
    for key in ("name", "description"):
        if key in data:
            if not isinstance(data[key], str):
                raise SceneError(key, f"expected a string, got {data[key]!r}")
            kwargs[key] = data[key]
    for path, cls in ALWAYS_SECTIONS.items():
        table = data.get(path)
        if table is not None and not isinstance(table, dict):
            raise SceneError(path, f"must be a table, got {table!r}")
        if path == "solid":
            table = dict(table or {})
            law = build_section(StretchLaw, table.pop("stretch_law", None), "solid.stretch_law")
            solid = build_section(Solid, table, "solid")
            kwargs[path] = dataclasses.replace(solid, stretch_law=law)
        else:
            kwargs[path] = build_section(cls, expand_level(table) if path == "mesh" else table, path)
    for path, cls in PHYSICS_SECTIONS.items():
        kwargs[path] = _optional_section(cls, data.get(path), path)
    if kwargs["fluid"] is not None and kwargs["mesh_motion"] is None and "mesh_motion" not in data:
        kwargs["mesh_motion"] = MeshMotion()  # a fluid always needs its moving mesh
    scene = Scene(source=source, **kwargs)
    check_across_tables(scene)
    return scene


def load_scene(path: str | Path) -> Scene:
    """Read a scene from a TOML file; every error names the offending field."""
    path = Path(path)
    text = path.read_text(encoding="utf-8")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise SceneError(str(path), f"not valid TOML: {err}") from None
    return scene_from_dict(data, source=text)


def loads_scene(text: str) -> Scene:
    """Read a scene from TOML text."""
    return scene_from_dict(tomllib.loads(text), source=text)


def reference() -> str:
    """Every table and field with its default, unit and allowed range (used by ``ngslce info --scene``)."""
    lines = []
    for path, cls in ALWAYS_SECTIONS.items():
        lines += section_reference(cls, path)
        if path == "solid":
            lines += section_reference(StretchLaw, "solid.stretch_law")
    for path, cls in PHYSICS_SECTIONS.items():
        lines += section_reference(cls, path) + [f"  # [{path}] is off unless present; enabled = false too"]
        if path == "light":
            lines += sources_reference()
    return "\n".join(lines)
