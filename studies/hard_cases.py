# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Hard cases: scenes far from the paper's, and what the simulator does with them
#
# **What it shows.** For each case of issue 13 (light 5x past the paper's, beams of 15 and 20 mm curling
# past 180 deg, the tip at the tank wall, huge steps and a loose tolerance, an unresolved absorption layer,
# thin and thick beams, water 100x thinner and 1000x thicker, Navier–Stokes at 10x the paper's tip speeds,
# gravity on a 15 mm beam, light at ±60 deg, the chatter regime for 2 s) whether the simulator **runs**
# (status "completed", every recorded series finite, the tip within `SPEED_LIMIT` and `REACH` of the
# clamp, the water's mesh valid, remeshes recorded) or **stops cleanly** (status "failed" with a one-line
# message saying why, and a checkpoint that `ngslce.io.read_checkpoint` reads), and nothing else: any
# other outcome (a traceback, NaN, an unreadable file) is a **FAILS**.
#
# **How.** Every case is a name, what it stresses, and overrides on the demo scene (the coarse Fig. 5
# scene, ngslce/data/demo.toml, with the Korpas law at 35,000 mW/cm^2: `KORPAS_DEMO`), with a CI variant (coarse mesh, a few hundredths of a second: seconds
# of wall each) and a full one (the demo's or the default mesh, tenths of a second to 2 s). `run_case()`
# runs one through `ngslce.run.run_scene`, catching the documented stops; `judge()` reads only the
# results file and gives the verdict; `write()` merges the records into doc/data/hard_cases.json and
# writes the table of doc/hard_cases.md between its markers. tests/test_hard_cases.py runs the CI
# variants (and the full ones, marked slow) and asserts the verdicts and messages.
#
# **Result.** See doc/hard_cases.md (written by this script).
#
# **Cost (measured, 1 thread on the shared 2-core machine).** CI variants: 3-25 s each, ~3 min for all.
# Full variants: 45 s to 8 min each (gravity on the 15 mm beam the longest), ~50 min for all.
#
# Run: `python studies/hard_cases.py [--ci | --full] [--case NAME ...] [-o DIR] [--table-only]`

# %%
from __future__ import annotations

import argparse
import json
import math
import subprocess
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
BASE = ROOT / "ngslce" / "data" / "demo.toml"
JSON_PATH = ROOT / "doc" / "data" / "hard_cases.json"
DOC_PATH = ROOT / "doc" / "hard_cases.md"
MARKERS = ("<!-- hard-cases:begin -->", "<!-- hard-cases:end -->")

#: the CI variants' mesh: the coarse levels of the accuracy-cost study's CI mode, 8 beam elements along
CI_MESH = {"beam_elements_along": 8, "fluid_h_max": 6e-3, "fluid_h_beam": 0.5e-3}
#: what every run shares: one thread (the machine is shared), no plots, no field records
COMMON = {"solver": {"threads": 1}, "output": {"png": False, "fields_every": 0}}
#: the demo as the cases were designed and measured on: the measured Korpas law at 35,000 mW/cm^2, where
#: it self-oscillates (the shipped demo runs the paper-calibrated law at the paper's 18,000)
KORPAS_DEMO = {"solid": {"stretch_law": {"kind": "korpas-fit"}}, "light": {"peak_intensity": 3.5e5}}
#: a tip faster than a tenth of the beam's shear-wave speed sqrt(E / (3 rho_s)) (34.5 m/s for Table 1)
#: is beyond anything the model's inertia and drive can produce: the paper's tips move at ~0.2 m/s
SPEED_LIMIT = 0.1
#: the tip's distance from the clamp's centre over the beam length: the LCE contracts when heated and
#: is incompressible, so only elastic stretch (< 5 % at the stresses here) takes the tip beyond L
REACH = 1.05
#: the paper's tip speed scale (m/s): Fig. 5, 9.5 Hz with the tip swinging ~3 mm (past the horizontal)
PAPER_TIP_SPEED = 2 * math.pi * 9.5 * 3e-3


def _merge(base: dict, more: dict) -> dict:
    """``base`` with the nested tables of ``more`` merged in (more's values win)."""
    out = dict(base)
    for key, value in more.items():
        out[key] = _merge(out.get(key, {}), value) if isinstance(value, dict) else value
    return out


def _tilted(degrees: float) -> dict:
    """Light at ``degrees`` whose central ray still meets the beam 0.5 mm above the clamp (x2o there)."""
    return {"light": {"direction_deg": degrees,
                      "center_height": 8.5e-3 - math.tan(math.radians(degrees)) * 12.5e-3}}


#: a big tank for the long curling beams: the clamp mid-height, 25 mm of water all round
BIG_TANK = {"tank_width": 50e-3, "tank_height": 50e-3, "clamp_x": 25e-3, "clamp_y": 20e-3}


@dataclass(frozen=True)
class Case:
    """A hard case: overrides (nested tables, SI) on the demo scene, and per variant more overrides."""

    name: str
    stresses: str
    overrides: dict
    ci: dict = field(default_factory=dict)
    full: dict = field(default_factory=dict)
    #: what the case is expected to do ("runs" or "stops cleanly"), asserted by the tests
    expect: str = "runs"
    #: the same for the full variant, if it differs
    expect_full: str = ""
    #: whether the CI variant is run (False: a full-only case whose start another case's CI covers)
    ci_runs: bool = True


def _curl(length: float, degrees: float) -> dict:
    """The beam bent by a prescribed uniform spontaneous curvature to ``degrees`` at its tip (no heat)."""
    return {"geometry": dict(BIG_TANK, beam_length=length), "heat": {"enabled": False},
            "light": {"enabled": False},
            "actuation": {"kind": "arc", "curvature": math.radians(degrees) / length}}


#: the curling cases: statically load-stepped in CI (each converged step can remesh), in time in full
CURL_CI = {"analysis": {"kind": "static", "load_steps": 8}}
CURL_FULL = {"analysis": {"end_time": 1.0}, "output": {"snapshot_interval": 0.02}}

#: a stiff beam stroked at 100 Hz by a prescribed curvature (no heat), in Navier-Stokes water
NS_STROKE = {"heat": {"enabled": False}, "light": {"enabled": False}, "fluid": {"model": "navier-stokes"},
             "solid": {"youngs_modulus": 2e9}, "actuation": {"kind": "arc", "curvature": 175.0, "period": 0.01},
             # a snapshot per ms: the tip edge turns < 110 deg between two, so its unwrapped rotation is
             # right (every 5 ms, a +-170 deg stroke aliased to a "433 deg" curl)
             "output": {"snapshot_interval": 1e-3}}
#: the stroke near the beam's first resonance in water: E = 8 GPa puts it close to 67 Hz, so a 15 ms
#: stroke to +-170 deg (curvature 500 /m over 6 mm) builds up a tip speed of ~3.4 m/s by 33 ms, 17x the
#: paper's (measured on the demo mesh; a 100 Hz stroke of a 2 GPa beam, above resonance, follows only
#: part of its prescribed bending: ~0.5 m/s at +-60 deg, ~1.1 m/s at +-170 deg)
NS_RESONANT = _merge(NS_STROKE, {"solid": {"youngs_modulus": 8e9},
                                 "actuation": {"curvature": 500.0, "period": 0.015}})

CASES = [
    Case("intense light", "100,000 mW/cm^2 (5.6x the paper): far past the transition within ms",
         {"light": {"peak_intensity": 1e6}},
         ci={"analysis": {"end_time": 0.008}, "mesh": {"beam_elements_along": 16}},
         full={"analysis": {"end_time": 0.1}, "mesh": {"beam_elements_along": 24}}),
    Case("L = 15 mm curled to 330 deg", "remeshing: a prescribed curvature curls the beam past 180 deg "
         "(light alone saturates near 90 deg: the lit face turns parallel to the rays)", _curl(15e-3, 330.0),
         ci=CURL_CI, full=CURL_FULL),
    Case("L = 20 mm curled to 330 deg", "remeshing, longer beam", _curl(20e-3, 330.0), ci=CURL_CI,
         full=CURL_FULL),
    Case("tip at the tank wall", "contact: the beam 0.45 mm from the left wall bends towards the light",
         {"geometry": {"clamp_x": 0.45e-3}, "light": {"peak_intensity": 5e5}},
         ci={"analysis": {"end_time": 0.06}}, full={"geometry": {"clamp_x": 2e-3}, "analysis": {"end_time": 0.3}},
         expect="stops cleanly"),
    Case("dt_max 50 ms, tolerance 0.1", "huge steps: the error control and the shadow iteration alone hold it",
         {"time": {"dt_max": 0.05, "tolerance": 0.1}},
         ci={"analysis": {"end_time": 0.05}}, full={"analysis": {"end_time": 0.6}}),
    Case("d_r = 1 um", "absorption layer unresolved by the face elements: a warning naming the resolution",
         {"light": {"penetration_depth": 1e-6}},
         ci={"analysis": {"end_time": 0.006}}, full={"analysis": {"end_time": 0.3}}),
    Case("H = 20 um", "a 3x thinner beam (27x softer in bending, 3x faster heating)",
         {"geometry": {"beam_thickness": 20e-6}},
         ci={"analysis": {"end_time": 0.006}}, full={"analysis": {"end_time": 0.3}}),
    Case("H = 200 um", "a 3.3x thicker beam (37x stiffer, heat takes 11x longer across)",
         {"geometry": {"beam_thickness": 200e-6}},
         ci={"analysis": {"end_time": 0.02}}, full={"analysis": {"end_time": 0.3}}),
    Case("viscosity 1e-5 Pa s", "water 100x thinner: little damping, Re 100x",
         {"fluid": {"viscosity": 1e-5}},
         ci={"analysis": {"end_time": 0.008}}, full={"analysis": {"end_time": 0.3}}),
    Case("viscosity 1 Pa s", "1000x more viscous: the beam creeps, viscous stresses dominate",
         {"fluid": {"viscosity": 1.0}},
         ci={"analysis": {"end_time": 0.02}}, full={"analysis": {"end_time": 0.3}}),
    Case("Navier-Stokes at 10x the paper's speed", "convection at Re ~ 2e4 (3.3 m/s over 6 mm): a 67 Hz stroke to +-170 deg "
         "of a stiff (E = 8 GPa) beam near its first resonance in water, past 10x the paper's ~0.18 m/s "
         "at the tip (CI: its first 10 ms)", NS_RESONANT,
         ci={"analysis": {"end_time": 0.01}}, full={"analysis": {"end_time": 0.045}}),
    Case("Navier-Stokes, +-170 deg stroke", "a 100 Hz stroke of an E = 2 GPa beam to +-170 deg, above "
         "resonance: the large rotation at high frequency (full only: the CI variant above covers a "
         "stroke's start)", _merge(NS_STROKE, {"actuation": {"curvature": 500.0}}),
         full={"analysis": {"end_time": 0.03}}, ci_runs=False),
    Case("gravity, L = 15 mm", "self-weight near the buckling length (Greenhill with the plane-strain "
         "E' = 4E/3: 15.9 mm for Table 1 in water, 84 % of the buckling load at 15 mm) and the light; "
         "static in CI", {"geometry": {"beam_length": 15e-3}, "gravity": {}},
         ci={"analysis": {"kind": "static"}, "mesh": {"beam_elements_along": 6, "fluid_h_max": 8e-3}},
         full={"analysis": {"end_time": 0.5}}, expect="stops cleanly"),
    Case("light +60 deg", "light rising at 60 deg: oblique entry, the lit band stretched 2x along the beam",
         _tilted(60.0), ci={"analysis": {"end_time": 0.015}}, full={"analysis": {"end_time": 0.3}}),
    Case("light -60 deg", "light falling at 60 deg",
         _tilted(-60.0), ci={"analysis": {"end_time": 0.015}}, full={"analysis": {"end_time": 0.3}}),
    Case("chatter regime, 2 s", "the demo past its first cycles, into the ~30 Hz second-mode chatter "
         "(doc/convergence.md); CI: its first 0.015 s on 6 elements along", {},
         ci={"analysis": {"end_time": 0.015}, "mesh": {"beam_elements_along": 6}},
         full={"analysis": {"end_time": 2.0}}),
]


# %%
def scene_for(case: Case, variant: str):
    """The case's scene (variant "ci" or "full")."""
    from ngslce.scene import scene_from_dict

    data = _merge(_merge(_merge(tomllib.loads(BASE.read_text()), KORPAS_DEMO), COMMON), case.overrides)
    if variant == "ci":
        data = _merge(data, {"mesh": CI_MESH})
    data = _merge(data, case.ci if variant == "ci" else case.full)
    data["name"] = f"hard case: {case.name} ({variant})"
    return scene_from_dict(data)


def results_path(case: Case, variant: str, output_dir=".") -> Path:
    named = case.name.replace("+", "plus ").replace("-", "minus ")  # +60 and -60 deg: two files
    slug = "".join(c if c.isalnum() else "_" for c in named).strip("_")
    return Path(output_dir) / f"{slug}_{variant}.h5"


def run_case(case: Case, variant: str, output_dir=".") -> dict:
    """Run one case into its results file; returns how it ended: ``outcome`` "returned", "RunFailed",
    "interrupted" (SIGINT/SIGTERM) or "exception" (anything else: a FAILS), the exception's one-line
    message and the wall time."""
    from ngslce.interrupts import Interrupted
    from ngslce.run import RunFailed, run_scene

    path = results_path(case, variant, output_dir)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.unlink(missing_ok=True)
    t0 = time.perf_counter()
    try:
        run_scene(scene_for(case, variant), path, progress=False)
        outcome, message = "returned", ""
    except RunFailed as err:
        outcome, message = "RunFailed", str(err)
    except Interrupted as err:  # SIGTERM (a time budget): a stop with its checkpoint, but no verdict
        outcome, message = "interrupted", str(err)
    except Exception as err:  # noqa: BLE001 -- every other exception is a finding: "FAILS"
        outcome, message = "exception", f"{type(err).__name__}: {err}"
    ran = {"outcome": outcome, "exception": message, "wall_s": time.perf_counter() - t0}
    path.with_suffix(".run.json").write_text(json.dumps(ran) + "\n")  # for judge() later (--table-only)
    return ran


# %%
def _tip_speed(ts) -> float:
    """The tip's largest speed (m/s) between recorded steps."""
    t, x = np.asarray(ts["time"]), np.asarray(ts["tip_position"])
    dt = np.diff(t)
    ok = dt > 0
    if not ok.any():
        return 0.0
    return float((np.linalg.norm(np.diff(x, axis=0), axis=1)[ok] / dt[ok]).max())


def _tip_rotation(res, static: bool) -> np.ndarray | None:
    """The rotation (deg, counter-clockwise, unwrapped: a curl past 180 deg shows as such) of the tip
    edge at every snapshot (transient) or load step (static), from the recorded outlines."""
    ref = np.asarray(res.get("mesh", {}).get("outline_reference", np.zeros((0, 2))))
    outlines = res.get("static" if static else "snapshots", {}).get("outline")
    if outlines is None or not len(ref) or not len(outlines):
        return None
    on_tip = np.flatnonzero(np.isclose(ref[:, 1], ref[:, 1].max()))
    back, front = on_tip[np.argmax(ref[on_tip, 0])], on_tip[np.argmin(ref[on_tip, 0])]
    edge = np.asarray(outlines)[:, front] - np.asarray(outlines)[:, back]
    start = ref[front] - ref[back]
    turned = np.arctan2(edge[:, 1], edge[:, 0]) - math.atan2(start[1], start[0])
    return np.degrees(np.unwrap(np.concatenate([[0.0], turned])))[1:]


def judge(case: Case, variant: str, output_dir=".", ran: dict | None = None) -> dict:
    """The verdict on a case's results file: "runs", "stops cleanly" or "FAILS", with the evidence
    ("unfinished" for a sound run stopped from outside, e.g. by a time budget: no verdict)."""
    from ngslce.io import read_checkpoint, read_results

    path = results_path(case, variant, output_dir)
    scene = scene_for(case, variant)
    if ran is None:
        sidecar = path.with_suffix(".run.json")
        ran = json.loads(sidecar.read_text()) if sidecar.exists() else {}
    rec = {"case": case.name, "variant": variant, "stresses": case.stresses, "expect": case.expect,
           "wall_s": ran.get("wall_s", math.nan), "problems": []}
    problems = rec["problems"]
    if ran.get("outcome") == "exception":
        problems.append(f"raised {ran['exception']}")
    try:
        res = read_results(path)
    except Exception as err:  # noqa: BLE001 -- an unreadable file is a finding
        problems.append(f"results file unreadable: {err}")
        return rec | {"verdict": "FAILS", "message": "; ".join(problems)}
    attrs = res["attrs"]
    static = scene.analysis.kind == "static"
    ts = res.get("static" if static else "timeseries", {})
    g = scene.geometry
    length = g.beam_length
    rows = len(ts.get("load" if static else "time", ()))
    rec.update(status=str(attrs["status"]), message=str(attrs["message"]), warnings=str(attrs.get("warnings", "")),
               dofs=int(res["model"]["attrs"]["dofs"]), steps=rows, analysis=scene.analysis.kind,
               end_time_s=float(ts["time"][-1]) if rows and not static else 0.0,
               load=float(ts["load"][-1]) if rows and static else None,
               remeshes=int(ts.get("attrs", {}).get("remeshes", -1)))
    # every recorded series finite; a control line's flux is NaN by design when the beam crosses it
    bad = [k for k, v in ts.items() if k not in ("attrs", "control_flux") and isinstance(v, np.ndarray)
           and v.dtype.kind == "f" and not np.isfinite(v).all()]
    if bad:
        problems.append(f"non-finite series: {', '.join(bad)}")
    if rows:
        clamp = np.array([g.clamp_x, g.clamp_y])
        tip = (np.asarray(ts["tip_displacement"]) + [g.clamp_x, g.clamp_y + length]) if static else \
            np.asarray(ts["tip_position"])
        reach = float(np.linalg.norm(tip - clamp, axis=1).max())
        rec["max_reach"] = reach / length
        rotation = _tip_rotation(res, static)
        if rotation is not None:
            rec.update(tip_rotation_deg=float(rotation[-1]), max_tip_rotation_deg=float(np.abs(rotation).max()))
        if "front_temperature" in ts:
            rec["max_front_temperature"] = float(np.max(ts["front_temperature"]))
        if not reach <= REACH * length:
            problems.append(f"tip {reach / length:.3g} L from the clamp (> {REACH:g} L)")
        if not static:
            speed = _tip_speed(ts)
            limit = SPEED_LIMIT * math.sqrt(scene.solid.youngs_modulus / (3 * scene.solid.density))
            rec.update(max_tip_speed=speed, speed_limit=limit)
            if not speed <= limit:
                problems.append(f"tip speed {speed:.3g} m/s (> {limit:.3g} m/s)")
        if "mesh_min_det" in ts:
            rec["min_mesh_det"] = float(np.min(ts["mesh_min_det"]))
            if not rec["min_mesh_det"] > 0:
                problems.append(f"water mesh inverted (min det {rec['min_mesh_det']:.3g})")
    if rec["status"] == "completed" and rec["remeshes"] < 0:
        problems.append("remesh count not recorded")
    if rec["status"] == "interrupted" and ran.get("outcome") == "interrupted" and not problems:
        return rec | {"verdict": "unfinished"}  # stopped from outside (the study's time budget)
    if rec["status"] == "completed" and ran.get("outcome", "returned") == "returned" and not problems:
        return rec | {"verdict": "runs"}
    if rec["status"] == "failed" and ran.get("outcome", "RunFailed") == "RunFailed":
        if "\n" in rec["message"] or not rec["message"]:
            problems.append("the message is not one line")
        if not static:  # a static solve keeps its load steps, and has no checkpoint to continue
            try:
                checkpoint = read_checkpoint(path, scene)
                rec["checkpoint_time_s"] = 1e-3 * float(checkpoint["checkpoint"]["time"])  # stored in ms
            except Exception as err:  # noqa: BLE001 -- an unreadable checkpoint is a finding
                problems.append(f"checkpoint unreadable: {err}")
        # the stop is judged by its message and checkpoint; the series up to it must still be sound
        sound = [p for p in problems if not p.startswith("water mesh inverted")]
        if not sound:
            return rec | {"verdict": "stops cleanly"}
    return rec | {"verdict": "FAILS"}


# %%
def run(variant: str = "ci", output_dir=".", names=None) -> list[dict]:
    """Run (and judge) the cases named in ``names`` (all by default)."""
    records = []
    for case in CASES:
        if (names and case.name not in names) or (variant == "ci" and not case.ci_runs):
            continue
        ran = run_case(case, variant, output_dir)
        rec = judge(case, variant, output_dir, ran)
        print(f"{case.name} ({variant}): {rec['verdict']} in {rec['wall_s']:.1f} s: {rec.get('message', '')}"
              f"{' | ' + '; '.join(rec['problems']) if rec['problems'] else ''}", flush=True)
        records.append(rec)
    return records


def table(records) -> str:
    """The markdown table of doc/hard_cases.md."""
    lines = ["| case | stresses | variant | dofs | reached | wall | remeshes | max tip speed | verdict | "
             "what happened |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in records:
        said = r.get("message") or ("completed" if r["verdict"] == "runs" else "")
        if r.get("load") is not None and r["verdict"] == "runs":
            said += " (static, at full load)"
        if "tip_rotation_deg" in r:
            said += (f"; tip turned {r['tip_rotation_deg']:.0f} deg at the end, {r['max_tip_rotation_deg']:.0f} deg "
                     "at most")
        if "max_front_temperature" in r:
            said += f"; front face up to {r['max_front_temperature']:.0f} K"
        if r.get("warnings"):
            said += ("; " if said else "") + "warned: " + r["warnings"].replace("\n", "; ")
        if r["problems"]:
            said += ("; " if said else "") + "problems: " + "; ".join(r["problems"])
        speed = f"{r['max_tip_speed']:.3g} m/s" if "max_tip_speed" in r else "-"
        reached = (f"static, load {r['load']:.3g}" if r.get("load") is not None else
                   f"{r.get('end_time_s', 0):.3g} s")
        remeshes = r.get("remeshes", -1)
        lines.append(f"| {r['case']} | {r['stresses']} | {r['variant']} | {r.get('dofs', '-')} | "
                     f"{reached} | {r['wall_s']:.0f} s | {remeshes if remeshes >= 0 else '-'} | {speed} | "
                     f"**{r['verdict']}** | {said.replace('|', '/')} |")
    return "\n".join(lines)


def write(records, json_path=JSON_PATH, doc_path=DOC_PATH) -> None:
    """Merge ``records`` into ``json_path`` (one per case and variant) and write the table into
    ``doc_path`` between :data:`MARKERS`."""
    commit = subprocess.run(["git", "describe", "--always", "--dirty"], cwd=ROOT, capture_output=True,
                            text=True).stdout.strip()
    old = json.loads(json_path.read_text())["records"] if json_path.exists() else []
    keys = {(r["case"], r["variant"]) for r in records}
    order = [c.name for c in CASES]
    merged = [r for r in old if (r["case"], r["variant"]) not in keys and r["case"] in order] + records
    merged.sort(key=lambda r: (order.index(r["case"]), r["variant"] != "full"))
    json_path.parent.mkdir(parents=True, exist_ok=True)
    json_path.write_text(json.dumps({"source": "studies/hard_cases.py", "commit": commit, "records": merged},
                                    indent=1, default=float) + "\n")
    text = doc_path.read_text()
    begin, end = (text.index(m) for m in MARKERS)
    block = f"{MARKERS[0]}\n<!-- written by studies/hard_cases.py ({commit}) -->\n{table(merged)}\n"
    doc_path.write_text(text[:begin] + block + text[end:])


# %%
if __name__ == "__main__":
    parser = argparse.ArgumentParser(description="the hard-case suite (issue 13.1)")
    parser.add_argument("--full", action="store_true", help="the full variants (default: the CI ones)")
    parser.add_argument("--ci", action="store_true", help="the CI variants (the default)")
    parser.add_argument("--case", action="append", help="only these cases (names in CASES)")
    parser.add_argument("--table-only", action="store_true", help="no runs: judge the existing files")
    parser.add_argument("--write", action="store_true", help="write doc/data/hard_cases.json and the table")
    parser.add_argument("-o", "--output-dir", default=".")
    args = parser.parse_args()
    variant = "full" if args.full else "ci"
    if args.table_only:
        records = [judge(c, variant, args.output_dir) for c in CASES if not args.case or c.name in args.case
                   if results_path(c, variant, args.output_dir).exists()]
    else:
        records = run(variant, args.output_dir, args.case)
    print(table(records))
    if args.write:
        write(records)
