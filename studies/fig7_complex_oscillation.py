# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Fig. 7: the 10 mm beam under 19,000 mW/cm^2 (the paper's complex oscillation)
#
# **What it shows.** The paper's Fig. 7: the submerged 10 mm LCE beam lit near its clamp. (a) Snapshots
# of the beam over one period with the light band and the phase markers A-G; (b) the tip's vertical
# displacement over the whole run; (c) the mean front/back face temperatures near the clamp and the
# mean spontaneous curvature k_s (eq. 22); (d) the tip's and (e) the point P's (1 mm above the clamp,
# `diagnostics.point_p`) vertical displacement over that period with k_s on the right axis, A-G marked.
# The paper finds a complex oscillation (two distinct frequencies).
#
# **Phase markers.** The paper does not define A-G by a rule; we take them from the run: A and G at two
# successive maxima of k_s one dominant period apart (the last such pair), B-F at the most prominent
# extrema of k_s and of the tip's vertical displacement between them (time order), filled with the
# midpoints of the largest gaps when there are fewer than five. A static run has no period: then the
# markers are equally spaced over the last tenth of the run and the figure says so.
#
# **How.** `run(quick=...)` simulates `studies/scenes/fig7.toml` and writes `fig7.h5`; `plot()` and
# `summary()` read only that file. Modes: `quick=False` is the scene as shipped (2 s, default mesh);
# `quick=True` a coarser mesh (16 beam elements along, fluid h_max 4 mm, one thread) over the 2 s;
# `quick="ci"` the coarsest mesh and 0.04 s, only to exercise the script in the tests (tests/test_studies.py).
#
# **Result.** The scene ships the law calibrated to the paper's Fig. 5 (`kind = "paper-calibrated"`,
# doc/calibration.md), so this case is a prediction; it has not been run with that law yet. With the
# measured Korpas fit (`kind = "korpas-fit"`) it is not complex: the beam bends slowly, is never
# shadowed and sways without settling by 2 s (doc/results_paper.md).
#
# **Cost (measured, 2 shared cores; Korpas fit).** quick="ci": ~25 s; quick: 603 steps in 2 min (min det of the
# fluid mesh 0.18 at the largest bend); full: ~3x that. A run that fails part-way keeps its results
# file (status "failed") and the plot shows what was reached.
# Run: `python studies/fig7_complex_oscillation.py [--full | --ci]`.

# %%
from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import numpy as np

SCENE = Path(__file__).resolve().parent / "scenes" / "fig7.toml"
# mesh and duration of the reduced modes (the physics is the scene's)
MODES = {True: {"beam_elements_along": 16, "fluid_h_max": 4e-3, "end_time": 2.0},
         "ci": {"beam_elements_along": 8, "fluid_h_max": 6e-3, "fluid_h_beam": 0.5e-3, "end_time": 0.04}}


# %%
def scene(quick=True):
    """The Fig. 7 scene; ``quick`` True or "ci": a coarser mesh, one thread and a shorter run."""
    from ngslce.scene import load_scene

    s = load_scene(SCENE)
    if quick is False:
        return s
    m = dict(MODES[quick])
    end = m.pop("end_time")
    return s.replace(mesh=dataclasses.replace(s.mesh, **m),
                     analysis=dataclasses.replace(s.analysis, end_time=end),
                     solver=dataclasses.replace(s.solver, threads=1))


def run(quick=True, output_dir=".") -> Path:
    """Simulate and write ``fig7.h5``; returns its path (also when the run failed part-way)."""
    from ngslce.run import RunFailed, run_scene

    path = Path(output_dir) / "fig7.h5"
    try:
        run_scene(scene(quick), path, progress=True)
    except RunFailed as err:
        print(err)
    return path


# %%
def _extrema(t, y, lo, hi, min_prominence):
    """(times, prominences) of the interior local maxima and minima of y in (lo, hi)."""
    from scipy.signal import find_peaks

    inside = (t > lo) & (t < hi)
    times, proms = [], []
    for sign in (1, -1):
        peaks, props = find_peaks(sign * y, prominence=min_prominence)
        keep = inside[peaks]
        times += list(t[peaks][keep])
        proms += list(props["prominences"][keep] / max(np.ptp(y[inside]), 1e-300))
    return times, proms


def phase_markers(t, k_s, tip_y, frequency, n: int = 7):
    """Times of the phase markers A-G (s) and how they were chosen (see the header).

    Parameters
    ----------
    t, k_s, tip_y : ndarray
        Time (s), spontaneous curvature (1/m), tip vertical displacement (m).
    frequency : float
        Dominant frequency (Hz) of an oscillating run; nan or <= 0 for a static one.
    """
    from scipy.signal import find_peaks

    t, k_s, tip_y = map(np.asarray, (t, k_s, tip_y))
    if not (np.isfinite(frequency) and frequency > 0 and t[-1] - t[0] >= 2 / frequency):
        lo = t[-1] - 0.1 * (t[-1] - t[0])
        return np.linspace(lo, t[-1], n), "equally spaced over the last tenth of the run (no period: static)"
    period = 1 / frequency
    peaks, _ = find_peaks(k_s, prominence=0.05 * np.ptp(k_s[t >= t[-1] - 3 * period]))
    t_a = t_g = None
    for i, j in zip(peaks[::-1][1:], peaks[::-1]):  # the last pair one period apart
        if 0.6 * period <= t[j] - t[i] <= 1.4 * period:
            t_a, t_g = t[i], t[j]
            break
    how = "A, G: successive k_s maxima; B-F: most prominent k_s / tip extrema between them"
    if t_a is None:
        t_a, t_g = t[-1] - period, t[-1]
        how = "A-G over the last period (no pair of k_s maxima one period apart); B-F: k_s / tip extrema"
    times, proms = [], []
    for y in (k_s, tip_y):
        ti, pi = _extrema(t, y, t_a, t_g, 0.02 * np.ptp(y[(t >= t_a) & (t <= t_g)]))
        times, proms = times + ti, proms + pi
    inner = sorted(np.array(times)[np.argsort(proms)[::-1][:n - 2]]) if times else []
    marks = [t_a] + list(inner) + [t_g]
    while len(marks) < n:  # fill the largest gap with its midpoint
        k = int(np.argmax(np.diff(marks)))
        marks.insert(k + 1, 0.5 * (marks[k] + marks[k + 1]))
    return np.array(marks), how


def series(res: dict) -> dict:
    """Tip and point-P vertical displacements (m) and the other curves of the figure from a results dict."""
    ts, sc = res["timeseries"], res["scene_resolved"]
    p_ref_y = sc["geometry"]["clamp_y"] + sc["diagnostics"]["point_p"]
    return {"t": ts["time"], "tip_y": ts["tip_displacement"][:, 1],
            "p_y": ts["point_p_position"][:, 1] - p_ref_y, "k_s": ts["spontaneous_curvature"],
            "front": ts["front_temperature"], "back": ts["back_temperature"],
            "power": ts["absorbed_power"]}


# %%
def plot(results, output_dir=".") -> Path:
    """Fig. 7 (a-e) from a results file; returns the PNG path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ngslce.io import read_results
    from ngslce.summary import summarize

    res = read_results(results)
    s = series(res)
    motion = summarize(results)
    # a static run's frequency is that of its decaying sway: no period to mark
    frequency = motion.frequency if motion.kind != "static" else float("nan")
    marks, how = phase_markers(s["t"], s["k_s"], s["tip_y"], frequency)
    letters = "ABCDEFG"[:len(marks)]
    fig, axes = plt.subplots(2, 3, figsize=(16, 9))
    (ax_a, ax_b, ax_c), (ax_d, ax_e, ax_f) = axes
    # (a) snapshots over the marked period, the marked ones labelled
    snaps, ref = res.get("snapshots", {}), res["mesh"]["outline_reference"]
    ax_a.fill(*(np.vstack([ref, ref[:1]]) * 1e3).T, color="0.85")
    if "outline" in snaps:
        st = snaps["time"]
        inside = np.flatnonzero((st >= marks[0]) & (st <= marks[-1]))
        for k in inside:
            ax_a.plot(*(snaps["outline"][k] * 1e3).T, color="0.6", lw=0.4)
        cmap = plt.get_cmap("viridis")
        for i, (letter, tm) in enumerate(zip(letters, marks)):
            k = int(np.argmin(np.abs(st - tm)))
            out = snaps["outline"][k] * 1e3
            ax_a.plot(*out.T, color=cmap(i / 6), lw=1.2, label=f"{letter}: t = {st[k]:.3f} s")
    light = res["scene_resolved"]["light"]
    c, sg = light["center_height"] * 1e3, light["sigma"] * 1e3
    ax_a.axhspan(c - sg, c + sg, color="gold", alpha=0.35, lw=0)
    ax_a.set_aspect("equal")
    ax_a.set(xlabel="x (mm)", ylabel="y (mm)", title="(a) snapshots A-G (band: x2o +- sigma)")
    ax_a.legend(fontsize=7, loc="best")
    # (b) tip over the whole run, the period shaded
    ax_b.plot(s["t"], s["tip_y"] * 1e3, lw=0.9)
    ax_b.axvspan(marks[0], marks[-1], color="0.9")
    ax_b.set(xlabel="t (s)", ylabel="tip vertical displacement (mm)",
             title=f"(b) {motion.kind}" + (f", {motion.frequency:.2f} Hz" if motion.kind != "static" else ""))
    # (c) temperatures and k_s
    ax_c.plot(s["t"], s["front"] - 273.15, label="front face")
    ax_c.plot(s["t"], s["back"] - 273.15, label="back face")
    ax_c.set(xlabel="t (s)", ylabel="mean temperature near the clamp (C)", title="(c)")
    ax_c.legend(fontsize=7, loc="upper left")
    twin = ax_c.twinx()
    twin.plot(s["t"], s["k_s"] * 1e-3, "k", lw=0.8)
    twin.set_ylabel("k_s (1/mm)")
    # (d), (e): one period with k_s on the right axis, A-G marked; (f) absorbed power over the period
    window = (s["t"] >= marks[0] - 1e-12) & (s["t"] <= marks[-1] + 1e-12)
    for ax, key, what in ((ax_d, "tip_y", "(d) tip"), (ax_e, "p_y", "(e) point P")):
        tw, yw = s["t"][window], s[key][window] * 1e3
        ax.plot(tw, yw, "C0")
        ym = np.interp(marks, s["t"], s[key] * 1e3)
        ax.plot(marks, ym, "o", color="red")
        for letter, x, y in zip(letters, marks, ym):
            ax.annotate(letter, (x, y), textcoords="offset points", xytext=(3, 4), fontsize=8, color="red")
        ax.set(xlabel="t (s)", ylabel="vertical displacement (mm)", title=what)
        twin = ax.twinx()
        twin.plot(tw, s["k_s"][window] * 1e-3, "g", lw=0.8)
        twin.plot(marks, np.interp(marks, s["t"], s["k_s"]) * 1e-3, "s", color="green", ms=4)
        twin.set_ylabel("k_s (1/mm)", color="green")
    ax_f.plot(s["t"][window], s["power"][window], "0.3")
    ax_f.set_ylim(0, 1.05 * max(s["power"].max(), 1e-30))  # from zero: a full shadow absorbs nothing
    ax_f.set(xlabel="t (s)", ylabel="absorbed power (W/m)", title="(f) absorbed light power")
    fig.suptitle(f"{Path(results).name} ({res['attrs']['status']}); markers: {how}", fontsize=9)
    fig.tight_layout()
    out = Path(output_dir) / "fig7.png"
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def summary(results) -> str:
    """Motion kind, frequencies, amplitude and mode against the paper's (complex: two frequencies)."""
    from ngslce.summary import summarize

    return summarize(results).as_text() + "\npaper: complex oscillation (two distinct frequencies)"


# %%
if __name__ == "__main__":
    parser = argparse.ArgumentParser(description="paper Fig. 7: the 10 mm beam under 19,000 mW/cm^2")
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--full", action="store_true", help="the scene as shipped (2 s, default mesh)")
    group.add_argument("--ci", action="store_true", help="the tests' smallest run (0.04 s)")
    parser.add_argument("-o", "--output-dir", default=".")
    args = parser.parse_args()
    path = run(quick=False if args.full else ("ci" if args.ci else True), output_dir=args.output_dir)
    print(plot(path, args.output_dir))
    print(summary(path))
