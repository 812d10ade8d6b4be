"""The ``ngslce`` command: run scenes, the demo, plots, and report the installation.

Usage::

    ngslce run SCENE.toml [-o results.h5] [--restart old.h5] [--check] [--force]
                                            run a scene, write its results file and a PNG; --restart
                                            continues old.h5's checkpoint into old.h5 (or -o); --check
                                            builds the mesh and prints dofs and a memory estimate
    ngslce demo [-o DIR]                    the small default scene (a few minutes)
    ngslce plot RESULTS.h5 [-o out.png]     summary plot of a results file; --fields [--time T]: the
                                            field plots (T, |v| and streamlines, p, mesh quality) at
                                            the field record nearest to T s (default: the last)
    ngslce animate RESULTS.h5 [-o out.gif]  an animation of the field records (.gif, or .mp4 with ffmpeg)
    ngslce analyze RESULTS.h5               verdict on a transient run's motion (static, oscillating,
                                            complex, intermittent or undecided) with its evidence and mode
    ngslce sweep SWEEP.toml -o DIR [--workers N | --scheduler ADDRESS] [--retry-failed]
                                            every case of a sweep file on a dask cluster, resumable;
                                            DIR/summary.csv and summary.nc (doc/sweeps.md)
    ngslce threshold SWEEP.toml -o DIR      bisect the sweep's [threshold] field between a static and an
                                            oscillating run for each of its grid rows; DIR/thresholds.csv
    ngslce info [--scene]                   versions and solvers; --scene: every scene field

Exit status: 0 done, 2 a user error (a scene, a file or a folder; one line on stderr, no traceback),
3 the run failed or its results could not be written, 128 + n stopped by signal n (SIGINT 130, SIGTERM
143) with a final checkpoint.
"""

from __future__ import annotations

import argparse
import logging
import os
import sys
import tempfile
from importlib import resources
from pathlib import Path

log = logging.getLogger("ngslce")

DEMO_SCENE = "demo.toml"
EXIT_USER_ERROR = 2
EXIT_RUN_FAILED = 3


class UsageError(Exception):
    """A user error of the command (a missing file, a folder that cannot be written): one line."""


def _load_scene(path: Path):
    from .scene import load_scene

    try:
        return load_scene(path)
    except FileNotFoundError:
        raise UsageError(f"scene file {path}: no such file") from None
    except IsADirectoryError:
        raise UsageError(f"scene file {path}: is a directory, not a TOML scene file") from None
    except PermissionError:
        raise UsageError(f"scene file {path}: cannot be read (permission denied)") from None
    except UnicodeDecodeError:
        raise UsageError(f"scene file {path}: not UTF-8 text (a scene is a TOML file)") from None
    except OSError as err:
        raise UsageError(f"scene file {path}: cannot be read ({err.strerror or err})") from None


def _check_writable(output: Path) -> None:
    """Refuse an output path whose folder is missing or not writable, before anything runs."""
    if output.is_dir():
        raise UsageError(f"results file {output}: is a directory; name a file, e.g. {output / 'results.h5'}")
    folder = output.parent
    if not folder.is_dir():
        what = "is not a folder" if folder.exists() else "does not exist"
        raise UsageError(f"output folder {folder} (of {output}) {what}")
    try:  # os.access does not see read-only file systems, and says yes to root
        fd, probe = tempfile.mkstemp(dir=folder, prefix=f".{output.name}.", suffix=".probe")
    except OSError as err:
        raise UsageError(f"output folder {folder} (of {output}) is not writable ({err.strerror or err})") from None
    os.close(fd)
    os.unlink(probe)


def _check_readable(path: Path, what: str) -> None:
    if not path.exists():
        raise UsageError(f"{what} {path}: no such file")
    if path.is_dir():
        raise UsageError(f"{what} {path}: is a directory, not a results file")
    try:
        with open(path, "rb"):
            pass
    except OSError as err:
        raise UsageError(f"{what} {path}: cannot be read ({err.strerror or err})") from None


def _check(scene) -> int:
    """``run --check``: build the mesh and product space and print what the run would need."""
    from .preflight import requirements
    from .scene_checks import resolution_warnings
    from .simulation import Model

    for warning in resolution_warnings(scene):
        log.warning("%s", warning)
    req = requirements(Model(scene))
    print(f"scene {scene.name!r}: valid ({scene.analysis.kind}, physics {', '.join(scene.physics)})")
    print(req.as_text())
    if not req.fits:
        log.error("the estimate exceeds the available memory: `ngslce run` refuses this scene (--force "
                  "runs it anyway)")
        return EXIT_USER_ERROR
    return 0


def _run(scene_path: Path, output: Path | None, progress: bool, restart: Path | None = None,
         check: bool = False, force: bool = False) -> int:
    from .interrupts import Interrupted
    from .plotting import plot_results
    from .run import RunFailed, run_scene

    scene = _load_scene(scene_path)
    if check:
        return _check(scene)
    # a restart continues its own file unless told otherwise
    output = output or restart or Path(scene.output.path)
    _check_writable(output)
    if restart is not None:
        _check_readable(restart, "restart file")
    try:
        run_scene(scene, output, progress=progress, restart_from=restart, memory_check=not force)
    except RunFailed as err:
        log.error("%s", err)
        if scene.output.png:
            plot_results(output)
        return EXIT_RUN_FAILED
    except Interrupted as err:
        log.error("%s; %s holds the checkpoint: continue with `ngslce run %s --restart %s`", err, output,
                  scene_path, output)
        return err.exit_status
    print(f"results: {output}")
    if scene.output.png:
        print(f"plot:    {plot_results(output)}")
    if scene.analysis.kind == "transient":
        from .summary import summarize

        try:
            print(summarize(output).as_text())
        except ValueError as err:  # e.g. a record too short to analyse: the run itself succeeded
            print(f"motion: not analysed ({err})")
    return 0


def _info(show_scene: bool) -> int:
    from .io import versions
    from .linalg import available_solvers, resolve_solver

    for name, version in versions().items():
        print(f"{name:8s} {version}")
    print(f"direct solvers: {', '.join(available_solvers())} (solver.linear = 'auto' -> "
          f"{resolve_solver('auto')})")
    if show_scene:
        from .scene import reference

        print(reference())
    return 0


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="ngslce", description=__doc__.split("\n")[0])
    parser.add_argument("-v", "--verbose", action="count", default=0, help="more log output (-vv: debug)")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress bars")
    sub = parser.add_subparsers(dest="command", required=True)
    p_run = sub.add_parser("run", help="run a scene file")
    p_run.add_argument("scene", type=Path)
    p_run.add_argument("-o", "--output", type=Path,
                       help="results file (default: the --restart file, else the scene's output.path)")
    p_run.add_argument("--restart", type=Path, help="continue from the checkpoint in this results file")
    p_run.add_argument("--check", action="store_true",
                       help="validate, build the mesh, print dofs and a memory estimate; do not run")
    p_run.add_argument("--force", action="store_true", help="run even if the memory estimate exceeds the "
                       "available memory")
    p_demo = sub.add_parser("demo", help="run the small default scene")
    p_demo.add_argument("-o", "--output-dir", type=Path, default=Path("."), help="where to write demo.h5/.png")
    p_plot = sub.add_parser("plot", help="plot a results file")
    p_plot.add_argument("results", type=Path)
    p_plot.add_argument("-o", "--output", type=Path)
    p_plot.add_argument("--fields", action="store_true", help="field plots from the field records "
                        "(doc/results.md) instead of the summary")
    p_plot.add_argument("--time", type=float, help="with --fields: the time (s) whose nearest record is "
                        "drawn (default: the last)")
    p_anim = sub.add_parser("animate", help="animation of a run's field records (GIF; MP4 with ffmpeg)")
    p_anim.add_argument("results", type=Path)
    p_anim.add_argument("-o", "--output", type=Path, help="a .gif or .mp4 (default: RESULTS stem .gif)")
    p_anim.add_argument("--fps", type=float, default=10.0, help="frames per second (default 10)")
    p_anim.add_argument("--stride", type=int, default=1, help="every n-th field record is a frame")
    p_analyze = sub.add_parser("analyze", help="verdict on a transient run's motion, with its evidence")
    p_analyze.add_argument("results", type=Path)
    for name, text in (("sweep", "run every case of a sweep file (doc/sweeps.md)"),
                       ("threshold", "bisect a sweep file's [threshold] field for each of its grid rows")):
        p = sub.add_parser(name, help=text)
        p.add_argument("sweep", type=Path)
        p.add_argument("-o", "--output-dir", type=Path, required=True, help="results files and summary go here")
        where = p.add_mutually_exclusive_group()
        where.add_argument("--workers", type=int, help="local worker processes (default: one per core)")
        where.add_argument("--scheduler", help="address of a running dask scheduler (e.g. tcp://host:8786)")
        if name == "sweep":
            p.add_argument("--retry-failed", action="store_true", help="run failed cases again")
    p_info = sub.add_parser("info", help="versions and available solvers")
    p_info.add_argument("--scene", action="store_true", help="list every scene field with units and ranges")
    return parser


def _command(args) -> int:
    if args.command == "run":
        return _run(args.scene, args.output, not args.quiet, args.restart, args.check, args.force)
    if args.command == "demo":
        try:
            args.output_dir.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise UsageError(f"output folder {args.output_dir}: cannot be made ({err.strerror or err})") from None
        with resources.as_file(resources.files("ngslce") / "data" / DEMO_SCENE) as scene_path:
            return _run(scene_path, args.output_dir / "demo.h5", not args.quiet)
    if args.command == "plot":
        if args.output is not None:
            _check_writable(args.output)
        if args.fields:
            from .fieldplots import plot_fields

            print(plot_fields(args.results, args.time, args.output))
            return 0
        if args.time is not None:
            raise UsageError("--time needs --fields (the summary plot shows the whole run)")
        from .plotting import plot_results

        print(plot_results(args.results, args.output))
        return 0
    if args.command == "animate":
        from .animation import AnimationError, animate

        if args.output is not None:
            _check_writable(args.output)
        if not args.fps > 0:
            raise UsageError(f"--fps {args.fps:g}: must be > 0")
        try:
            print(animate(args.results, args.output, fps=args.fps, stride=args.stride))
        except AnimationError as err:
            raise UsageError(str(err)) from None
        return 0
    if args.command == "analyze":
        from .summary import summarize

        print(summarize(args.results).as_text())
        return 0
    if args.command in ("sweep", "threshold"):
        return _sweep(args)
    return _info(args.scene)


def _sweep(args) -> int:
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers {args.workers}: must be >= 1")
    try:
        args.output_dir.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise UsageError(f"output folder {args.output_dir}: cannot be made ({err.strerror or err})") from None
    if args.command == "sweep":
        from .sweep import run_sweep

        path = run_sweep(args.sweep, args.output_dir, args.scheduler, args.workers, args.retry_failed,
                         progress=not args.quiet)
    else:
        from .threshold import run_threshold

        path = run_threshold(args.sweep, args.output_dir, args.scheduler, args.workers, progress=not args.quiet)
    print(f"summary: {path}")
    return 0


def main(argv=None) -> int:
    """Entry point of the ``ngslce`` console script; returns the exit status (module docstring)."""
    args = _parser().parse_args(argv)
    level = logging.WARNING - 10 * min(args.verbose + 1, 2) if args.verbose else logging.INFO
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    logging.getLogger("matplotlib").setLevel(logging.WARNING)
    from .geometry import MeshingError
    from .io import RestartError, ResultsFileError, ResultsWriteError
    from .preflight import InsufficientMemory
    from .schema import SceneError
    from .sweepspec import SweepError

    def one_line(text) -> str:
        return " ".join(str(text).split("\n"))

    try:
        return _command(args)
    except SceneError as err:
        log.error("scene error: %s", one_line(err))
        return EXIT_USER_ERROR
    except RestartError as err:
        log.error("cannot restart: %s", one_line(err))
        return EXIT_USER_ERROR
    except (UsageError, ResultsFileError, InsufficientMemory, SweepError) as err:
        log.error("%s", one_line(err))
        return EXIT_USER_ERROR
    except (ResultsWriteError, MeshingError) as err:
        log.error("%s", one_line(err))
        return EXIT_RUN_FAILED
    except KeyboardInterrupt:  # outside a run (e.g. while importing): nothing to keep
        log.error("interrupted")
        return 130
    except BrokenPipeError:  # the reader left (`ngslce analyze RUN.h5 | head`): what it read was printed
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # no second error at exit
        return 0


if __name__ == "__main__":
    sys.exit(main())
