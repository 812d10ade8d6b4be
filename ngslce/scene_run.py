"""Scene tables for how a scene is computed and recorded: analysis, time stepping, solvers, output and
diagnostics (SI units; read and checked with the rest of the scene by :mod:`ngslce.scene`)."""

from __future__ import annotations

from dataclasses import dataclass

from .schema import SceneError, parameter

LINEAR_SOLVERS = ("auto", "pardiso", "umfpack", "superlu", "sparsecholesky")


@dataclass(frozen=True)
class Analysis:
    """What is computed."""

    kind: str = parameter("transient", "-", "static equilibrium, modal analysis or time integration",
                          choices=("static", "modal", "transient"))
    end_time: float = parameter(2.0, "s", "transient: simulated physical time", gt=0)
    until_decided: bool = parameter(False, "-", "transient: after end_time, go on in chunks while the run's "
                                    "verdict (ngslce.verdict) is 'undecided', up to max_end_time")
    max_end_time: float | None = parameter(None, "s", "until_decided: the longest run (default 5 x end_time)",
                                           gt=0)
    modes: int = parameter(4, "-", "modal: number of eigenfrequencies", ge=1, le=50)
    load_steps: int = parameter(1, "-", "static: initial number of load increments", ge=1, le=10000)

    def check(self, path, given):
        for key in ("until_decided", "max_end_time"):
            if key in given and self.kind != "transient":
                raise SceneError(f"{path}.{key}", f"is used only by kind = 'transient' (this is {self.kind!r})")
        if "max_end_time" in given and not self.until_decided:
            raise SceneError(f"{path}.max_end_time", "is used only with until_decided = true")
        if self.max_end_time is not None and not self.max_end_time >= self.end_time:
            raise SceneError(f"{path}.max_end_time", f"{self.max_end_time!r} must be >= end_time = "
                             f"{self.end_time:g} (s)")

    @property
    def longest_time(self) -> float:
        """The end of the run at the latest (s): max_end_time when deciding, else end_time."""
        if not self.until_decided:
            return self.end_time
        return self.max_end_time if self.max_end_time is not None else 5.0 * self.end_time


@dataclass(frozen=True)
class TimeStepping:
    """Generalized-alpha time integration."""

    scheme: str = parameter("auto", "-", "generalized-alpha for first-order systems (Jansen-Whiting-"
                            "Hulbert: the solid in (d, d_t) form) or second-order (Chung-Hulbert: d alone); "
                            "'auto': second-order without fluid, first-order with it",
                            choices=("auto", "first-order", "second-order"))

    def resolved_scheme(self, has_fluid: bool) -> str:
        """The concrete scheme ('auto' resolved)."""
        if self.scheme != "auto":
            return self.scheme
        return "first-order" if has_fluid else "second-order"
    rho_inf: float = parameter(0.5, "-", "spectral radius at infinite step size", ge=0, le=1)
    dt_initial: float = parameter(1e-4, "s", "first time step", gt=0)
    dt_min: float = parameter(1e-7, "s", "smallest step before the run is declared failed", gt=0)
    dt_max: float = parameter(5e-3, "s", "largest step", gt=0)
    adaptive: bool = parameter(True, "-", "adapt the step from a local error estimate")
    tolerance: float = parameter(1e-3, "-", "relative local error per step", gt=0, lt=1)
    predictor: str = parameter("quadratic", "-", "Newton's first guess of a step: 'quadratic' "
                               "extrapolates the last two rates (the error estimate's own predictor), "
                               "'linear' takes U_n + dt dU/dt_n", choices=("quadratic", "linear"))
    min_growth: float = parameter(1.25, "-", "after an accepted step, a proposed growth of dt by less than "
                                  "this factor is not made (the factorised Jacobian, built at one dt, stays "
                                  "usable); 1: every proposal is taken", ge=1, le=2)
    # 4: a changed dt is then at most 19 % below the controller's proposal (8 % more steps than without
    # the ladder on the demo), and the demo's cycle moves among ~12 sizes; with 8 it used more sizes
    # and returned to a kept one half as often (12 kept: 53 % against 92 % of the changes)
    dt_ladder: int = parameter(4, "-", "a changed step size is rounded down to 1 ms x 2^(k/n), n = this "
                               "(so that dt returns to sizes whose factorisation is kept: "
                               "solver.factorizations); 0: any size", ge=0, le=64)

    def check(self, path, given):
        if not self.dt_min <= self.dt_initial <= self.dt_max:
            raise SceneError(f"{path}.dt_initial", f"{self.dt_initial!r} must lie in [dt_min, dt_max] = "
                             f"[{self.dt_min:g}, {self.dt_max:g}] (s)")


@dataclass(frozen=True)
class Solver:
    """Nonlinear and linear solvers."""

    linear: str = parameter("auto", "-", "sparse direct solver ('auto': pardiso if MKL is present, else "
                            "umfpack; the one used is recorded)", choices=LINEAR_SOLVERS)
    newton_tolerance: float = parameter(1e-10, "-", "relative residual reduction that ends Newton", gt=0,
                                        lt=1)
    # 0.1: the Newton error of a step then costs at most a tenth of the step's error budget. Good codes
    # use 0.03-0.1 (RADAU5: min(0.03, sqrt(rtol)) with a fresh Jacobian nearly every step; CVODE: 0.1).
    # Our estimate is conservative: measured true errors were at most 0.66 of it (tests/test_newton.py;
    # the submerged paper scene), so the Newton error stays below 7 % of the step's tolerance. On that
    # scene 0.1 takes 3.0 iterations per step (0.05: 3.5; 0.2: 2.8) and leaves the tip 4e-6 (relative)
    # off the tightly converged one after 30 steps (studies/benchmarks/fsi_step.py).
    newton_step_fraction: float = parameter(0.1, "-", "transient steps: Newton also ends when its estimated "
                                            "remaining error is below this fraction of time.tolerance (per "
                                            "field, as the step-size control weighs it); 0: residual test "
                                            "only", ge=0, lt=1)
    max_iterations: int = parameter(25, "-", "Newton iterations per solve", ge=1, le=1000)
    reuse_jacobian: bool = parameter(True, "-", "keep a factorisation across iterations and steps")
    krylov_iterations: int = parameter(6, "-", "transient steps: with a kept factorisation, solve each Newton "
                                       "step by up to this many GMRES iterations on the current Jacobian "
                                       "(matrix-free), refactorising only when that fails; 0: take the "
                                       "kept factorisation's step as it is", ge=0, le=50)
    # 'refactorise' measured on the self-oscillating demo (studies/benchmarks/oscillation_cost.py, 2 s,
    # 2 threads, two batches): wall 133 vs 167 s and 168 vs 192 s against 'gmres', GMRES iterations
    # -42 %, factorisations +18 %, frequency within 0.25 %: the bridge's GMRES iterations cost about
    # what the factorisation they put off did
    on_new_dt: str = parameter("refactorise", "-", "transient steps, when dt changed: 'gmres' solves the "
                               "first step at the new dt on the kept factorisation (GMRES, if "
                               "krylov_iterations > 0) and refactorises if the next step keeps that dt; "
                               "'refactorise' refactorises at once", choices=("gmres", "refactorise"))
    # 12: on the self-oscillating demo (quick mesh, 2 s, dt_ladder 4) the step returned to a kept size
    # at 92 % of its 883 changes of dt with 12 kept, 56 % with 8; factorisations fell from 852 (one
    # kept, no ladder) to 186. Each costs a matrix copy and its factors (~30 MB at 10.6k dofs).
    factorizations: int = parameter(12, "-", "transient steps: factorised Jacobians kept, one per step size "
                                    "(a step that returns to a kept size reuses its factorisation); 1: "
                                    "only the current one", ge=1, le=64)
    threads: int = parameter(2, "-", "NGSolve task-manager threads", ge=1, le=256)
    compile: str = parameter("auto", "-", "compile the FSI integrands to C++ (cached on disk, "
                             "ngslce.compiled): 'auto' where a compiler is found, 'real' always (an error "
                             "without one), 'plain' never", choices=("auto", "real", "plain"))

    def check(self, path, given):
        if self.factorizations > 1 and self.on_new_dt == "gmres":
            # a new dt either finds its own kept factorisation or gets one: there is no stale one to
            # bridge with GMRES
            raise SceneError(f"{path}.factorizations", f"{self.factorizations} (> 1) needs on_new_dt = "
                             "'refactorise'; with on_new_dt = 'gmres' set factorizations = 1")


@dataclass(frozen=True)
class Output:
    """Where and how often results are written."""

    path: str = parameter("results.h5", "-", "HDF5 results file (relative to the working directory)")
    snapshot_interval: float = parameter(0.01, "s", "physical time between snapshots of the beam", gt=0)
    checkpoint_steps: int = parameter(50, "-", "time steps between checkpoints written to disk", ge=1)
    png: bool = parameter(True, "-", "write a summary plot next to the results file")
    vtk: bool = parameter(False, "-", "write the deformed mesh and fields (SI) for ParaView as "
                          "<results stem>_vtk/<stem>.pvd, one .vtu per snapshot (static, modal: one)")
    vtk_subdivision: int = parameter(1, "-", "VTK: bisections of every element in each direction (the "
                                     "fields are drawn piecewise linear between the points)", ge=0, le=4)
    fields_every: int = parameter(2, "-", "record the deformed mesh's fields in the results file at every "
                                  "n-th snapshot, for field plots and animations (0: never; sizes: "
                                  "doc/results.md)", ge=0)
    fields_subdivision: int = parameter(1, "-", "field records: bisections of every element in each "
                                        "direction", ge=0, le=3)

    def check(self, path, given):
        if not self.path.strip() or "\0" in self.path:  # "" would name the working directory itself
            raise SceneError(f"{path}.path", f"{self.path!r} is not a file name; give e.g. 'results.h5'")
        if "vtk_subdivision" in given and not self.vtk:
            raise SceneError(f"{path}.vtk_subdivision", "is used only with vtk = true; set vtk = true or "
                             "remove it")


@dataclass(frozen=True)
class Diagnostics:
    """Where the recorded quantities are taken (reference heights above the clamp, m)."""

    band_from: float | None = parameter(None, "m", "lower end of the 'near the clamp' band, above the "
                                        "clamp (default: the lit band x2o - 3 sigma)", ge=0)
    band_to: float | None = parameter(None, "m", "upper end of that band (default: x2o + 3 sigma)", gt=0)
    point_p: float = parameter(1.0e-3, "m", "height above the clamp of the point P on the centre line "
                               "(paper Fig. 7)", ge=0)
    control_lines: tuple[tuple[float, ...], ...] | None = parameter(
        None, "m", "with a fluid: segments [x0, y0, x1, y1] in the water (tank coordinates) whose volume "
        "flux is recorded, positive to the right of x0 -> x1 (default: one beside the beam, one above it, "
        "ngslce.pumping.default_control_lines; [] none)")

    def check(self, path, given):
        if self.band_from is not None and self.band_to is not None and not self.band_from < self.band_to:
            raise SceneError(f"{path}.band_to", f"{self.band_to!r} must be > band_from = {self.band_from:g} (m)")
        for i, line in enumerate(self.control_lines or ()):
            if len(line) != 4:
                raise SceneError(f"{path}.control_lines[{i}]", f"{list(line)!r} must be [x0, y0, x1, y1] (m)")
            if line[0] == line[2] and line[1] == line[3]:
                raise SceneError(f"{path}.control_lines[{i}]", f"{list(line)!r} has no length")
