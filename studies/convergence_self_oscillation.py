# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Does the self-oscillation verdict converge? Time tolerance and space refinement
#
# **What it shows.** Two cases of the Fig. 5 family (6 mm beam in water, light near the clamp, the
# default Korpas-fit lambda_par(T), clamp at 8 mm): a strongly driven one ("sustained", 50,000 mW/cm^2)
# and one nearer the onset ("near-threshold", 35,000 mW/cm^2, the demo's). Each runs 2 s -- on by 0.5 s
# at a time, up to 3 s, while its verdict is "undecided" or its last regime younger than 0.5 s -- at
# three time tolerances (2e-3, 1e-3 — the default — and 5e-4) on the default mesh, at three space
# levels at the finest tolerance, the finest at the middle tolerance, and an extra-fine check. Per run:
# dofs, steps, wall time, the verdict of its last regime (ngslce.verdict), its frequency, amplitude
# and mode, and the time at which a fast small motion
# ("chatter") takes over, if it does. A case is *converged* when, at the finest tolerance, the two
# finest space levels agree on verdict and mode with the frequency within 1 % and the amplitude within
# 5 %, and the finest space level agrees likewise across the two finest tolerances. "Agree on
# verdict": the same word, or "complex" against "oscillating" for one two-line motion -- the same
# second line (within 1 %) whose share of the first, over the regime and its halves, overlaps between
# the runs: the word is then a 10 % threshold on a share that scatters more within one run (the
# near-threshold chatter's 31.6 Hz line: 7-9 % on the default mesh, 8-25 % on the fine) than the motion
# differs between them.
#
# **Space levels** (what is refined; the physics, tank and light are fixed):
#
# | level | beam elements along x across | solid order | fluid order | fluid h at beam / max | dofs |
# |---|---|---|---|---|---|
# | quick | 12 x 3 | 3 | 2 | 0.25 / 4 mm | 7.2k |
# | default | 24 x 3 | 3 | 2 | 0.25 / 2.5 mm | 10.6k |
# | fine | 36 x 4 | 3 | 3 | 0.2 / 2.5 mm | 26.3k |
# | extra-fine | 48 x 5 | 3 | 3 | 0.1 / 2.5 mm | 37.3k |
#
# The extra-fine level is a check outside the criterion (one run per case, at 1e-3): the 88 Hz
# motion's viscous layer, sqrt(2 nu / omega) = 60 um, is thinner than the other levels' fluid elements
# at the beam, so its damping -- and the chatter's amplitude -- is what h would move first.
#
# **The chatter probes.** From the end state of a run, the motion is continued for 0.3 s with fixed
# steps (0.2, 0.1 and 0.05 ms) and with the in-step or the lagged shadow: if the fast motion's
# frequency and amplitude stay put as dt shrinks and do not depend on the coupling, it is a limit cycle
# of the model, not of the integrator.
#
# **How.** `run(mode)` runs what is missing (a results file per run in `output_dir`, skipped when it is
# complete or failed; a killed or interrupted run goes on from its checkpoint) on `jobs` processes, `table(output_dir)` reads only the results files, `write_json()` writes
# `doc/data/convergence.json`, `plot()` draws the tip motion of every run. Modes: "full" (the table
# above, 2 s), "ci" (the coarsest mesh, 0.04 s, two levels and two tolerances: exercises the script in
# the tests).
#
# **Result.** See doc/convergence.md (written from doc/data/convergence.json).
#
# **Cost (measured 2026-12-22, with the Stokes fix; one core per run, two or three runs sharing the
# 2-core machine).** "full", per run (wall from the results files): near the onset, 2 s each, default
# level 555 s at 5e-4, quick 1427 s (beside two others), fine 1470 s at 1e-3 and 2014 s at 5e-4;
# strongly driven, the fine level at 5e-4 run on to 3 s 7716 s (its intermittent late motion takes
# small steps), at 1e-3 3114 s to 2.09 s; the default level at 2e-3 1119 s and the quick level at 5e-4
# 1353 s to 3 s (two runs sharing the machine). Some 10 h of runs in all, made over several sessions
# (see write_json); the extra-fine check near the onset 2733 s (2 s at 1e-3), the strongly driven
# one not made. "ci": ~1 min.
# Run: `python studies/convergence_self_oscillation.py [--ci] [--jobs 2] [-o DIR]`.

# %%
from __future__ import annotations

import argparse
import dataclasses
import json
import math
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from ngslce.resolution import RESOLUTION_LEVELS

SCENE = Path(__file__).resolve().parent / "scenes" / "fig5.toml"
DOC_DATA = Path(__file__).resolve().parents[1] / "doc" / "data"
CASES = {"sustained": 5.0e5, "near-threshold": 3.5e5}  # peak intensity, W/m^2
#: the space levels are the named resolutions a scene can ask for ([mesh] level); the extra-fine one is
#: a check beyond the criterion: the chatter's Stokes layer, sqrt(2 nu / omega) = 60 um at 88 Hz, is a
#: quarter of the fine level's fluid elements at the beam, and it puts P3 of 0.1 mm there. The runs set
#: the level's fields (not mesh.level), so their scenes are those of the runs made before the names
LEVELS = RESOLUTION_LEVELS
TOLERANCES = (2e-3, 1e-3, 5e-4)
#: (level, time tolerance) of every run of a case, cheapest first: the time ladder on the default mesh,
#: the space ladder at the finest tolerance, the finest space level at the middle tolerance, and the
#: extra-fine check (not part of the criterion) at the middle tolerance
RUNS = [("default", 2e-3), ("default", 1e-3), ("default", 5e-4), ("quick", 5e-4), ("fine", 1e-3),
        ("fine", 5e-4), ("extra-fine", 1e-3)]
CI = {"levels": {"coarse": {"beam_elements_along": 8, "fluid_h_max": 6e-3, "fluid_h_beam": 0.5e-3},
                 "quick": LEVELS["quick"]},
      "runs": [("coarse", 1e-3), ("coarse", 5e-4), ("quick", 5e-4)], "end_time": 0.04,
      "cases": {"near-threshold": CASES["near-threshold"]}}
#: the pairs of runs that must agree: the two finest space levels at the finest tolerance, and the
#: finest space level at the two finest tolerances
CRITERION = {"full": [(("default", 5e-4), ("fine", 5e-4)), (("fine", 1e-3), ("fine", 5e-4))],
             "ci": [(("coarse", 5e-4), ("quick", 5e-4)), (("coarse", 1e-3), ("coarse", 5e-4))]}
#: agreement asked of those pairs (issue 10): relative frequency, relative amplitude
FREQUENCY_TOLERANCE, AMPLITUDE_TOLERANCE = 0.01, 0.05
#: the commit from which runs are kept in doc/data/convergence.json: 8ef5c29 gave unsteady Stokes on the
#: moving mesh the mesh's share of the ALE rate (doc/status.md); a record of a commit that does not
#: descend from it (or names none) is of another model and is dropped
MODEL_SINCE = "8ef5c29"
#: a run still undecided at its end goes on by EXTENSION (s) at a time, up to LONGEST (s): "at least 2 s,
#: longer where the verdict needs it" (the fine near-threshold run at 5e-4 left its chatter at 1.96 s)
EXTENSION, LONGEST = 0.5, 3.0
#: s: a last regime younger than this is run on too: in the first ~0.3 s after the chatter's onset its
#: second line's share fell from 25 % to 8 % (a fine run), the word "complex" came from that transient
YOUNGEST = 0.5
SNAPSHOT_INTERVAL = 2e-3  # s: >= 8 snapshots per period up to ~60 Hz, for the mode of a fast motion
#: s: the late motion starts here -- after the first large shadowing cycles, which end by 0.43-0.59 s in
#: every run of both cases -- and its time is shared out by the frequency of the regimes that fill it:
#: an intermittent motion has no one frequency, but the shares of its kinds of episode can be compared
LATE_FROM = 0.6
#: Hz: the kinds of episode: large shadowing cycles (6-11 Hz), the second mode's 29-58 Hz episodes,
#: the third mode's 79-99 Hz motion (the regimes' frequencies in doc/data/convergence.json)
BANDS = {"< 20 Hz": (0.0, 20.0), "20-70 Hz": (20.0, 70.0), "> 70 Hz": (70.0, math.inf)}


def _setup(mode):
    if mode == "ci":
        return CI["levels"], CI["runs"], CI["end_time"], CI["cases"]
    return LEVELS, RUNS, 2.0, CASES


def run_name(case: str, level: str, tolerance: float) -> str:
    return f"{case}_{level}_tol{tolerance:g}"


def scene(case: str, level: str, tolerance: float, mode="full", end_time: float | None = None):
    """The Fig. 5 scene at the case's intensity, the level's mesh and the tolerance (one thread), to
    ``end_time`` (s; default the mode's)."""
    from ngslce.scene import load_scene

    levels, _, end, cases = _setup(mode)
    end = end if end_time is None else end_time
    s = load_scene(SCENE)
    # the Korpas fit itself (the intensities above are on its axis), whatever law the Fig. 5 scene ships
    s = s.with_stretch_law(kind="korpas-fit", temperature_scale=1.0)
    return s.replace(name=run_name(case, level, tolerance),
                     mesh=dataclasses.replace(s.mesh, **levels[level]),
                     light=dataclasses.replace(s.light, peak_intensity=cases[case]),
                     time=dataclasses.replace(s.time, tolerance=tolerance),
                     analysis=dataclasses.replace(s.analysis, end_time=end),
                     solver=dataclasses.replace(s.solver, threads=1),
                     output=dataclasses.replace(s.output, snapshot_interval=SNAPSHOT_INTERVAL, png=False))


def _status(path: Path) -> str | None:
    """The results file's status ("completed", "failed", "running", "interrupted"), None if absent."""
    from ngslce.sweep import results_status

    return results_status(path)


def _completed(path: Path) -> bool:
    return _status(path) == "completed"


def _finished(path: Path) -> bool:
    """A run that ended: completed, or stopped by the solver (a failure is a result, not rerun)."""
    return _status(path) in ("completed", "failed")


def _run_one(args) -> str:
    """One run: new, or on from its checkpoint when killed or interrupted, or kept when it ended (a run
    the solver stopped is kept in the table as "failed" with its message)."""
    case, level, tolerance, mode, output_dir = args
    from ngslce.sweep import run_or_resume

    from ngslce.summary import summarize

    path = Path(output_dir) / f"{run_name(case, level, tolerance)}.h5"
    end = _setup(mode)[2]
    while True:
        run_or_resume(scene(case, level, tolerance, mode, end), path, anew_if_other=True)
        if mode == "ci" or not _completed(path) or end >= LONGEST - 1e-9:
            return str(path)
        reached = summarize(path)
        last = reached.verdict.regimes[-1]
        if reached.kind != "undecided" and reached.end_time - last.t_start >= YOUNGEST:
            return str(path)
        # undecided, or judged on a regime younger than YOUNGEST, at its end: on from its checkpoint
        # (a restart may change the end time)
        end = min(max(end, reached.end_time) + EXTENSION, LONGEST)


def run(mode="full", output_dir=".", jobs: int = 1, only: list[str] | None = None) -> list[Path]:
    """Run every (case, level, tolerance) whose results file is missing or incomplete, the cheap runs
    of both cases first; ``only``: just the runs of these names (:func:`run_name`, e.g.
    ``"near-threshold_fine_tol0.001"``), in the order given."""
    _, runs, _, cases = _setup(mode)
    Path(output_dir).mkdir(parents=True, exist_ok=True)
    work = [(case, level, tol, mode, str(output_dir)) for level, tol in runs for case in cases]
    if only:
        names = {run_name(*w[:3]): w for w in work}
        unknown = [n for n in only if n not in names]
        if unknown:
            raise SystemExit(f"--only: unknown run(s) {', '.join(unknown)}; the runs are {', '.join(names)}")
        work = [names[n] for n in only]
    if jobs <= 1:
        return [Path(_run_one(w)) for w in work]
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        return [Path(p) for p in pool.map(_run_one, work)]


# %%
def record(path: Path, case: str, level: str, tolerance: float) -> dict:
    """One run's line of the table, from its results file alone."""
    from ngslce.io import read_results
    from ngslce.summary import band_shares, summarize

    res = read_results(path)
    if _status(path) == "failed":  # the solver stopped it: the table says where and why
        ts = res["timeseries"]
        return {"case": case, "level": level, "tolerance": tolerance, "status": "failed",
                "commit": str(res["attrs"].get("git_commit", ""))[:7] or "-",
                "dofs": int(res["model"]["attrs"]["dofs"]), "steps": len(ts["time"]),
                "rejected": None, "wall_s": float(ts["wall_time"][-1]) if len(ts["time"]) else 0.0,
                "verdict": "failed", "frequency_hz": None, "amplitude_mm": None, "mode": None,
                "chatter_onset_s": None, "regimes": str(res["attrs"].get("message", "")),
                "end_time_s": float(ts["time"][-1]) if len(ts["time"]) else 0.0}
    summary = summarize(path)
    v = summary.verdict
    regimes = list(v.regimes) if v is not None else []
    cycling = [r for r in regimes if r.kind == "cycles"]
    # chatter: the run ends in cycles at more than twice the first cycling regime's frequency; it starts
    # with the first regime after the first one that is that fast (a short faster episode may lead in)
    onset = None
    if len(cycling) >= 2 and cycling[-1] is regimes[-1] and cycling[-1].frequency > 2 * cycling[0].frequency:
        onset = next(r.t_start for r in cycling[1:] if r.frequency > 2 * cycling[0].frequency)
    import numpy as np

    ts = res["timeseries"]
    status = _status(path)
    # steps and rejections from the rows (one per step after the initial one): exact for every run; the
    # file's totals only where they cover the whole run -- a run continued before ngslce.run_totals
    # existed holds its last segment's, and its wall time is then the steps' own sum (a lower bound:
    # meshing, compiling and output are not in it)
    steps, rejected = len(ts["time"]) - 1, int(np.sum(ts["rejected_steps"]))
    whole = ts["attrs"].get("steps") == steps and "wall_time_s" in res["model"]["attrs"]
    wall = res["model"]["attrs"]["wall_time_s"] if whole else float(np.sum(ts["wall_time"]))
    row = v.as_row() if v is not None else {}
    # the amplitude's error bar: the scatter of the per-cycle amplitudes over the last regime's second
    # half (a second line beats with the first, so single cycles differ by up to its share)
    late = v.amplitudes[len(v.amplitudes) // 2:] if v is not None else np.empty(0)
    return {"case": case, "level": level, "tolerance": tolerance, "status": status,
            "commit": str(res["attrs"].get("git_commit", ""))[:7] or "-",
            "dofs": int(res["model"]["attrs"]["dofs"]), "steps": steps, "rejected": rejected,
            "wall_s": float(wall), "verdict": summary.kind, "frequency_hz": float(summary.frequency),
            "amplitude_mm": 1e3 * float(summary.amplitude),
            "amplitude_sd_mm": 1e3 * float(np.std(late)) if len(late) >= 3 else None, "mode": summary.mode,
            "second_line_hz": row.get("second_line_hz"), "second_line_share_min": row.get("second_line_share_min"),
            "second_line_share_max": row.get("second_line_share_max"),
            "chatter_onset_s": onset, "regimes": row.get("regime_split", ""),
            "late_shares": band_shares(regimes, LATE_FROM, float(summary.end_time), BANDS),
            "end_time_s": float(summary.end_time)}


def table(output_dir=".", mode="full", unfinished: bool = False) -> list[dict]:
    """Records of every finished run (missing runs are left out); with ``unfinished``, also of the
    interrupted ones, analysed up to their last checkpoint (``status`` says which)."""
    _, runs, _, cases = _setup(mode)
    out = []
    for case in cases:
        for level, tol in runs:
            path = Path(output_dir) / f"{run_name(case, level, tol)}.h5"
            if _finished(path) or (unfinished and _status(path) == "interrupted"):
                out.append(record(path, case, level, tol))
    return out


def _agree(a: dict, b: dict) -> bool:
    """Whether two records agree within FREQUENCY_TOLERANCE and AMPLITUDE_TOLERANCE (the criterion's)."""
    from ngslce.summary import runs_agree

    return runs_agree(a, b, frequency_tolerance=FREQUENCY_TOLERANCE, amplitude_tolerance=AMPLITUDE_TOLERANCE)


def converged(records: list[dict], case: str, mode="full") -> bool | None:
    """Issue 10's criterion for ``case`` (the pairs of :data:`CRITERION`): False as soon as one pair whose
    runs both exist disagrees (a missing run cannot mend it), None while a run is missing and every
    present pair agrees, True when all pairs exist and agree."""
    by = {(r["level"], r["tolerance"]): r for r in records if r["case"] == case and r.get("status") != "interrupted"}
    pairs = CRITERION[mode]
    present = [(a, b) for a, b in pairs if a in by and b in by]
    if not all(_agree(by[a], by[b]) for a, b in present):
        return False
    return True if len(present) == len(pairs) else None


def _of_current_model(commit: str) -> bool:
    """Whether a record's commit descends from :data:`MODEL_SINCE` (asked of this checkout's git)."""
    from ngslce.io import descends_from

    try:
        return descends_from(commit, MODEL_SINCE, Path(__file__).resolve().parents[1])
    except RuntimeError as err:
        raise SystemExit(f"convergence.json: {err}") from None


def write_json(output_dir=".", mode="full", path=None) -> Path:
    """doc/data/convergence.json: the records (interrupted runs too, up to their checkpoints), each with
    its case's ``converged`` (from completed runs only).

    The runs cost hours and are made over several sessions, not all in one folder: a record already in
    the file whose run has no results file in ``output_dir`` is kept as it is (it names its commit) if
    it was made with the current model (:data:`MODEL_SINCE`); a run present here replaces its record.
    """
    path = Path(path) if path is not None else DOC_DATA / "convergence.json"
    _, runs, _, cases = _setup(mode)

    def key(r):
        return r["case"], r["level"], r["tolerance"]

    records = table(output_dir, mode, unfinished=True)
    if path.exists():
        fresh = {key(r) for r in records}
        kept = [r for r in json.loads(path.read_text())
                if key(r) not in fresh and _of_current_model(r.get("commit", "-"))]
        order = {k: i for i, k in enumerate((c, lv, t) for c in cases for lv, t in runs)}
        records = sorted(records + kept, key=lambda r: order.get(key(r), len(order)))
    verdicts = {case: converged(records, case, mode) for case in cases}
    for r in records:
        r["converged"] = verdicts[r["case"]]
    path.parent.mkdir(parents=True, exist_ok=True)
    clean = [{k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in r.items()}
             for r in records]
    path.write_text(json.dumps(clean, indent=1) + "\n")
    path.with_name(path.stem + "_table.md").write_text(markdown_table(clean, verdicts))
    return path


def markdown_table(records: list[dict], verdicts: dict) -> str:
    """The records as a markdown table (doc/convergence.md includes it), and each case's criterion."""
    lines = ["| case | level | tolerance | run | commit | dofs | steps | wall (s) | verdict | frequency (Hz) "
             "| amplitude (mm) | mode | second line (Hz, share) | chatter from (s) | time after 0.6 s at "
             + " / ".join(BANDS) + " | regimes |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in records:
        f = "" if r["frequency_hz"] is None else f"{r['frequency_hz']:.3f}"
        a = "" if r["amplitude_mm"] is None else f"{r['amplitude_mm']:.3f}"
        if r.get("amplitude_sd_mm") is not None:
            a += f" +- {r['amplitude_sd_mm']:.3f}"
        line = ""
        if r.get("second_line_hz") is not None:
            line = (f"{r['second_line_hz']:.1f} ({100 * r['second_line_share_min']:.0f}-"
                    f"{100 * r['second_line_share_max']:.0f} %)")
        onset = "" if r["chatter_onset_s"] is None else f"{r['chatter_onset_s']:.2f}"
        run = r["status"] if r["status"] != "interrupted" else f"interrupted at {r['end_time_s']:.2f} s"
        lines.append(f"| {r['case']} | {r['level']} | {r['tolerance']:g} | {run} | {r['commit']} | {r['dofs']} | "
                     f"{r['steps']} | {r['wall_s']:.0f} | {r['verdict']} | {f} | {a} | {r['mode'] or ''} | "
                     f"{line} | {onset} | {_shares(r.get('late_shares'))} | {r['regimes']} |")
    lines.append("")
    for case, ok in verdicts.items():
        state = {True: "converged", False: "not converged", None: "not decided yet (runs missing)"}[ok]
        lines.append(f"- **{case}**: {state} by the criterion above.")
    return "\n".join(lines) + "\n"


def _shares(shares: dict | None) -> str:
    return "" if not shares else " / ".join(f"{100 * x:.0f} %" for x in shares.values())


# %%
def plot(output_dir=".", mode="full") -> Path:
    """The tip's vertical displacement of every run, one panel per case; returns the PNG path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ngslce.io import read_results

    _, runs, _, cases = _setup(mode)
    fig, axes = plt.subplots(len(cases), 1, figsize=(10, 3.2 * len(cases)), squeeze=False)
    for ax, case in zip(axes[:, 0], cases):
        for level, tol in runs:
            path = Path(output_dir) / f"{run_name(case, level, tol)}.h5"
            if not _completed(path):
                continue
            ts = read_results(path)["timeseries"]
            ax.plot(ts["time"], 1e3 * ts["tip_displacement"][:, 1], lw=0.7, label=f"{level}, tol {tol:g}")
        ax.set_title(f"{case}: {cases[case] / 10:.0f} mW/cm^2")
        ax.set_xlabel("t (s)")
        ax.set_ylabel("tip vertical displacement (mm)")
        ax.legend(fontsize=7, ncol=3)
    fig.tight_layout()
    out = Path(output_dir) / "convergence_self_oscillation.png"
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


# %%
if __name__ == "__main__":
    parser = argparse.ArgumentParser(description="convergence of the self-oscillation verdict in dt and h")
    parser.add_argument("--ci", action="store_true", help="the tests' smallest runs (0.04 s)")
    parser.add_argument("--jobs", type=int, default=1, help="runs at once (one core each)")
    parser.add_argument("--only", action="append", metavar="RUN",
                        help="only this run (e.g. near-threshold_fine_tol0.001; repeatable)")
    parser.add_argument("-o", "--output-dir", default="convergence_runs")
    args = parser.parse_args()
    mode = "ci" if args.ci else "full"
    run(mode, args.output_dir, args.jobs, args.only)
    for r in table(args.output_dir, mode):
        print(r)
    if mode == "full":
        print(write_json(args.output_dir, mode))
    print(plot(args.output_dir, mode))
