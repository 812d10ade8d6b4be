"""A regime map's table in the short form of doc/data/regime_map.csv, and its figures (paper Figs. 6
and 8a), from the rows of a map study (``studies/fig6_fig8_regime_map.py``: one dict per case with the
beam length, peak intensity, law, status and the motion's summary) and its results files only.

``cell`` says what a case shows on the map: its verdict (or "failed", "not run") and the text of the
cell; ``plot_fig6`` draws per (L, J_o) the beam's snapshots and the tip's vertical displacement,
``plot_fig8`` the colour map of frequency per cantilever mode.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .verdict import SELF_OSCILLATING

#: m: the light-side room a beam needs beyond its length. The heating is concentrated at the clamp
#: (sigma = 0.265 mm), so the beam swings nearly as a rod hinged there and its tip comes ~L towards the
#: light at a quarter turn; centred in the paper's 25 mm tank (Table 1: D) a 15 mm beam reaches the wall
#: at ~60 deg (the first full map, 2026-12-23: every 15 mm run from 8,000 mW/cm^2 up "failed" there).
#: The paper gives the clamp's place in neither direction, so a beam longer than half the tank less
#: this room stands off-centre, away from the light, with L + LIGHT_SIDE_ROOM to the light's wall
LIGHT_SIDE_ROOM = 2.5e-3


def clamp_x(length: float, tank_width: float) -> float:
    """m: the clamp's centre for a beam of ``length`` (m) in a tank of ``tank_width`` (m), the light
    from x = 0: centred where the beam fits (LIGHT_SIDE_ROOM), else moved away from the light.
    ValueError, naming --lengths, if even that leaves less than LIGHT_SIDE_ROOM behind it."""
    x = round(max(0.5 * tank_width, length + LIGHT_SIDE_ROOM), 9)  # to the nm: no 0.0174999...
    if not x < tank_width - LIGHT_SIDE_ROOM:
        raise ValueError(f"--lengths: {length:g} m does not fit a {tank_width:g} m tank with "
                         f"{LIGHT_SIDE_ROOM:g} m of room on the light's side and behind it")
    return x


def clamped_by_length(spec: dict, base_scene) -> dict:
    """The sweep ``spec`` (a dict as written to a sweep file) with each length's clamp position: where
    any of its ``geometry.beam_length`` grid values stands off-centre (:func:`clamp_x`), lengths and
    clamps move from [grid] to [zip], varied together. SweepError for a length that does not fit."""
    from .scene import load_scene
    from .sweepspec import SweepError

    lengths = spec["grid"]["geometry.beam_length"]
    width = load_scene(base_scene).geometry.tank_width
    try:
        xs = [clamp_x(v, width) for v in lengths]
    except ValueError as err:
        raise SweepError(str(err)) from None
    if all(x == 0.5 * width for x in xs):
        return spec
    grid = {k: v for k, v in spec["grid"].items() if k != "geometry.beam_length"}
    return {**spec, "grid": grid, "zip": {"geometry.beam_length": list(lengths), "geometry.clamp_x": xs}}


#: the columns of doc/data/regime_map.csv (one row per case, any study of the maps): name -> the map
#: study's column (None: the gravity flag, given)
REGIME_MAP_COLUMNS = {"law": "law", "length_m": "beam_length_m", "intensity_w_m2": "peak_intensity_w_m2",
                      "gravity": None, "verdict": "verdict", "frequency_hz": "frequency_hz",
                      "amplitude_mm": "amplitude_mm", "mode": "mode"}


def regime_map_rows(rows: list[dict], gravity: bool = False) -> list[dict]:
    """The table in the columns of doc/data/regime_map.csv (a run that did not complete: its status as
    the verdict, no numbers); the gravity flag is a row's own ``gravity`` where it has one."""
    out = []
    for r in rows:
        done = r["status"] == "completed"
        out.append({k: (r.get("gravity", gravity) if src is None else
                        r.get(src, "") if done or k in ("law", "length_m", "intensity_w_m2") else "")
                    for k, src in REGIME_MAP_COLUMNS.items()})
        if not done:
            out[-1]["verdict"] = r["status"]
    return out


#: the columns of doc/data/thresholds.csv
THRESHOLD_COLUMNS = ("law", "length_m", "gravity", "threshold_w_m2", "bracket_low", "bracket_high")


def grid_brackets(rows: list[dict]) -> list[dict]:
    """The onset per (law, length, gravity) as the map's grid brackets it, in the columns of
    doc/data/thresholds.csv plus ``method`` ("grid") and ``between`` (the verdicts inside the bracket).

    ``rows`` are in the short form (:func:`regime_map_rows`, or read back from its CSV as strings).
    bracket_high is the lowest intensity that self-oscillates (a word of
    :data:`ngslce.threshold.ABOVE`), bracket_low the highest static one below it; the threshold is their
    midpoint. Cells between them that are neither (undecided, failed) stay inside the bracket and are
    named in ``between``; static cells above it (the onset is not monotone there) in ``static_above``.
    Without a static cell below, or without a self-oscillating one, the missing
    end and the threshold are empty: the onset lies outside the grid.
    """
    from .threshold import ABOVE, BELOW

    groups: dict[tuple, list[tuple[float, str]]] = {}
    for r in rows:
        key = (r["law"], float(r["length_m"]), str(r["gravity"]) == "True")
        groups.setdefault(key, []).append((float(r["intensity_w_m2"]), str(r["verdict"])))
    out = []
    for (law, length, gravity), cells in sorted(groups.items()):
        cells.sort()
        above = [j for j, word in cells if word in ABOVE]
        high = above[0] if above else None
        below = [j for j, word in cells if word in BELOW and (high is None or j < high)]
        low = below[-1] if below else None
        inside = [f"{j:g}: {word}" for j, word in cells
                  if (low is None or j > low) and (high is None or j < high) and word not in BELOW]
        later = [f"{j:g}" for j, word in cells if high is not None and j > high and word in BELOW]
        both = low is not None and high is not None
        out.append({"law": law, "length_m": length, "gravity": gravity,
                    "threshold_w_m2": 0.5 * (low + high) if both else "",
                    "bracket_low": "" if low is None else low, "bracket_high": "" if high is None else high,
                    "method": "grid", "between": "; ".join(inside), "static_above": "; ".join(later)})
    return out


def merged_rows(path, rows: list[dict], key) -> list[dict]:
    """The rows of the CSV at ``path`` whose ``key(row)`` is not among those of ``rows``, then ``rows``:
    tables that several runs of a study (or several studies) write piece by piece, each replacing only
    its own rows. ``key`` must give equal keys for a row and the same row read back as strings."""
    import csv

    ours = {key(r) for r in rows}
    kept = []
    if Path(path).exists():
        with open(path, newline="") as f:
            kept = [r for r in csv.DictReader(f) if key(r) not in ours]
    return kept + rows


def merged_thresholds(path, rows: list[dict]) -> list[dict]:
    """:func:`merged_rows` of doc/data/thresholds.csv by (law, length, gravity, method): the grid
    brackets of the map (method "grid") and the bisections of the Fig. 9 search ("bisection") share it."""
    return merged_rows(path, rows, lambda r: (str(r["law"]), float(r["length_m"]), str(r["gravity"]) == "True",
                                              str(r.get("method", ""))))


#: the map study's full table's numeric columns (doc/data/fig8_regime_map.csv), as cell and plot_fig8 use them
MAP_NUMBER_COLUMNS = ("beam_length_m", "clamp_x_m", "peak_intensity_w_m2", "temperature_scale",
                      "plain_law_intensity_w_m2", "wall_s", "frequency_hz", "secondary_frequency_hz",
                      "amplitude_mm", "mode", "mode_share", "cycles", "needed_time_s", "end_time_s")


def typed_rows(rows: list[dict], numbers) -> list[dict]:
    """Table rows, some read back from a CSV (strings), with the columns ``numbers`` as numbers (an
    integer stays one, so that a row read back is written back as it was; "" and "nan" are nan) and
    ``gravity`` as a flag. A column a row lacks (e.g. clamp_x_m before 2026-12-24) stays absent."""
    def number(v):
        if isinstance(v, (int, float)):
            return v
        text = str(v)
        return math.nan if text in ("", "nan") else (int(text) if text.lstrip("-").isdigit() else float(text))

    return [{**r, **{k: number(r[k]) for k in numbers if k in r},
             "gravity": r["gravity"] if isinstance(r["gravity"], bool) else str(r["gravity"]) == "True"}
            for r in rows]


def markdown_tables(rows: list[dict]) -> str:
    """The map in the short form (:func:`regime_map_rows`, or read back from its CSV) as Markdown: per
    law and gravity flag a table of lengths (rows) by intensities (columns), each cell the verdict and,
    for a self-oscillating run, its frequency, cantilever mode and tip amplitude. Rows with a
    ``longest_regime`` (text) add a second table of it: the verdict is on a run's last regime, which
    can be one cycle after a long one."""
    def number(v):
        try:
            return float(v)
        except (TypeError, ValueError):
            return math.nan

    def text(r):
        word = str(r["verdict"])
        f, mode, amp = (number(r[k]) for k in ("frequency_hz", "mode", "amplitude_mm"))
        if word in SELF_OSCILLATING and np.isfinite(f):
            m = f", mode {int(mode)}" if np.isfinite(mode) else ""
            return f"{word} {f:.3g} Hz{m}, {amp:.2g} mm"
        return word

    groups: dict[tuple, dict] = {}
    for r in rows:
        key = (r["law"], str(r["gravity"]) == "True")
        groups.setdefault(key, {})[(float(r["length_m"]), float(r["intensity_w_m2"]))] = r
    parts = []
    for (law, gravity), cells in sorted(groups.items()):
        lengths = sorted({k[0] for k in cells})
        intensities = sorted({k[1] for k in cells})
        head = "| L (mm) | " + " | ".join(f"{j / 10:,.0f} mW/cm^2" for j in intensities) + " |"
        title = f"**{law}, gravity {'on' if gravity else 'off'}**"
        tables = [(title, text)]
        if any(r.get("longest_regime") for r in cells.values()):
            tables.append((title[:-2] + ": the longest cycling regime of each run**",
                           lambda r: r.get("longest_regime") or "-"))
        for caption, what in tables:
            lines = [caption, "", head, "|---|" + "---|" * len(intensities)]
            for length in lengths:
                row = [what(cells[(length, j)]) if (length, j) in cells else "not run" for j in intensities]
                lines.append(f"| {length * 1e3:g} | " + " | ".join(row) + " |")
            parts.append("\n".join(lines))
    return "\n\n".join(parts) + "\n"


def cell(row: dict) -> tuple[str, str]:
    """What the regime map shows for a case: (kind, text); kind is the verdict or "failed", "not run"."""
    if row["status"] == "not run":
        return "not run", "not run"
    if row["status"] == "failed":  # e.g. the beam reached the tank's wall (the CSV's error says why)
        end = row.get("end_time_s", math.nan)
        return "failed", f"failed\nat t = {end:.3g} s" if np.isfinite(end) else "failed"
    if row["status"] != "completed":  # running or interrupted: its verdict is not the run's yet
        return "not run", row["status"]
    word = row.get("verdict") or "undecided"  # a completed run without a verdict cannot be told
    f, f2, mode = row.get("frequency_hz", math.nan), row.get("secondary_frequency_hz", math.nan), row.get("mode")
    mode_text = f"mode {int(mode)}" if mode is not None and np.isfinite(mode) else "mode ?"
    if word == "static":
        return word, "static"
    if word == "undecided":
        needed = row.get("needed_time_s", math.nan)
        more = f"+{needed:.2g} s" if np.isfinite(needed) else "not foreseeable"
        return word, f"undecided\n({more})"
    if word in ("complex", "intermittent"):
        return word, f"{word}\n{f:.3g} / {f2:.3g} Hz\n{mode_text}"
    return word, f"{f:.3g} Hz\n{mode_text}"


def _grid(rows):
    lengths = sorted({r["beam_length_m"] for r in rows})
    intensities = sorted({r["peak_intensity_w_m2"] for r in rows})
    return lengths, intensities, {(r["beam_length_m"], r["peak_intensity_w_m2"]): r for r in rows}


def _axis_label(rows) -> str:
    r = rows[0]
    text = f"peak intensity J_o (W/m^2); law: {r['law']}, s = {r['temperature_scale']:g}"
    return text + (" (= the plain law at s J_o)" if r["temperature_scale"] != 1 else "")


def plot_fig6(rows, output_dir=".") -> list[Path]:
    """Fig. 6 (a) snapshots and (b) tip vertical displacement per (L, J_o), from the results files."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ngslce.io import read_results

    lengths, intensities, by = _grid(rows)
    out = []
    for part in ("a", "b"):
        fig, axes = plt.subplots(len(lengths), len(intensities), squeeze=False,
                                 figsize=(max(2.4 * len(intensities) + 1, 7), 2.3 * len(lengths) + 1.2))
        for (i, length), (j, intensity) in ((a, b) for a in enumerate(lengths) for b in enumerate(intensities)):
            ax, row = axes[i, j], by.get((length, intensity))
            path = Path(output_dir) / row["results"] if row else None
            ax.set_title(f"L = {1e3 * length:g} mm, J_o = {intensity:.3g}\n" + cell(row)[1].replace("\n", ", ")
                         if row else "", fontsize=6)
            ax.tick_params(labelsize=6)
            if path is None or not path.exists():
                ax.text(0.5, 0.5, "not run", ha="center", va="center", transform=ax.transAxes)
                continue
            res = read_results(path)
            if "timeseries" not in res:  # failed before its first step
                continue
            if part == "a":
                _snapshots(ax, res)
            else:
                ts = res["timeseries"]
                ax.plot(ts["time"], 1e3 * ts["tip_displacement"][:, 1], lw=0.7)
                ax.set_xlabel("t (s)", fontsize=6)
                ax.set_ylabel("tip y displacement (mm)", fontsize=6)
        what = "(a) snapshots over the last quarter of each run" if part == "a" else "(b) tip vertical displacement"
        fig.suptitle(f"Fig. 6 {what}\nrows: beam length; columns: {_axis_label(rows)}", fontsize=8)
        fig.tight_layout()
        out.append(Path(output_dir) / f"fig6{part}_{'snapshots' if part == 'a' else 'tip'}.png")
        fig.savefig(out[-1], dpi=110)
        plt.close(fig)
    return out


def _snapshots(ax, res: dict, n: int = 6) -> None:
    """``n`` outlines evenly over the last quarter of the run (dark: early), the reference, the light."""
    import matplotlib

    ref = 1e3 * res["mesh"]["outline_reference"]
    ax.fill(ref[:, 0], ref[:, 1], color="0.88", lw=0)
    snaps = res.get("snapshots", {})
    if "outline" in snaps and len(snaps["time"]):
        st = snaps["time"]
        picks = np.unique([int(np.argmin(np.abs(st - tm))) for tm in np.linspace(st[0] + 0.75 * (st[-1] - st[0]),
                                                                                   st[-1], n)])
        for k, idx in enumerate(picks):
            outline = 1e3 * snaps["outline"][idx]
            ax.plot(np.append(outline[:, 0], outline[0, 0]), np.append(outline[:, 1], outline[0, 1]), lw=0.7,
                    color=matplotlib.colormaps["viridis"](0.15 + 0.7 * k / max(len(picks) - 1, 1)))
    light = res["scene_resolved"]["light"]
    ax.axhline(1e3 * light["center_height"], color="goldenrod", lw=0.6, ls="--")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (mm)", fontsize=6)


#: one colour map of the frequency per cantilever mode (the paper's two colour bars); None: not resolved
MODE_CMAPS = {1: "Blues", 2: "Oranges", 3: "Purples", None: "YlGn"}


def plot_fig8(rows, output_dir=".") -> Path:
    """Fig. 8a: frequency and mode per (L, J_o); static, undecided, failed cells marked as such."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap, LogNorm
    from matplotlib.patches import Polygon, Rectangle

    lengths, intensities, by = _grid(rows)
    freqs = [r[k] for r in rows if cell(r)[0] in SELF_OSCILLATING
             for k in ("frequency_hz", "secondary_frequency_hz") if np.isfinite(r.get(k, math.nan)) and r[k] > 0]
    lo, hi = (min(freqs), max(freqs)) if freqs else (1.0, 10.0)
    norm = LogNorm(0.8 * lo, 1.25 * hi)  # log: a fast secondary motion (~90 Hz) beside ~6 Hz cycles

    def colour(f, mode):
        key = mode if mode in MODE_CMAPS else (3 if mode is not None and mode > 3 else None)
        return matplotlib.colormaps[MODE_CMAPS[key]](0.25 + 0.7 * norm(f)), key

    fig, ax = plt.subplots(figsize=(max(1.3 * len(intensities) + 3.5, 8), 1.0 * len(lengths) + 1.8))
    used = set()
    for i, length in enumerate(lengths):
        for j, intensity in enumerate(intensities):
            row = by.get((length, intensity))
            kind, text = cell(row) if row else ("not run", "not run")
            mode = row.get("mode") if row else None
            mode = int(mode) if mode is not None and np.isfinite(mode) else None
            box = dict(xy=(j - 0.5, i - 0.5), width=1, height=1, ec="white", lw=1.5)
            if kind == "oscillating":
                c, key = colour(row["frequency_hz"], mode)
                used.add(key)
                ax.add_patch(Rectangle(fc=c, **box))
            elif kind in ("complex", "intermittent"):  # lower-left: the main frequency; upper-right: the second
                for f, corners in ((row["frequency_hz"], [(-0.5, -0.5), (0.5, -0.5), (-0.5, 0.5)]),
                                   (row["secondary_frequency_hz"], [(0.5, 0.5), (0.5, -0.5), (-0.5, 0.5)])):
                    c, key = colour(f, mode) if np.isfinite(f) else ("0.7", None)
                    used.add(key)
                    ax.add_patch(Polygon([(j + x, i + y) for x, y in corners], fc=c, ec="white", lw=1.5))
            elif kind == "static":
                ax.add_patch(Rectangle(fc="0.75", **box))
            elif kind == "undecided":
                ax.add_patch(Rectangle(fc="white", hatch="///", **{**box, "ec": "0.5"}))
            elif kind == "failed":
                ax.add_patch(Rectangle(fc="white", **box))
                ax.plot([j - 0.45, j + 0.45], [i - 0.45, i + 0.45], "r-", [j - 0.45, j + 0.45],
                        [i + 0.45, i - 0.45], "r-", lw=0.8)
            ax.text(j, i, text, ha="center", va="center", fontsize=6,
                    bbox=dict(fc="white", ec="none", alpha=0.6, pad=0.5) if kind != "not run" else None)
    ax.set_xlim(-0.5, len(intensities) - 0.5)
    ax.set_ylim(-0.5, len(lengths) - 0.5)
    ax.set_xticks(range(len(intensities)), [f"{j:.3g}\n({0.1 * j:,.0f} mW/cm²)" for j in intensities], fontsize=7)
    ax.set_yticks(range(len(lengths)), [f"{1e3 * v:g}" for v in lengths])
    ax.set_xlabel(_axis_label(rows), fontsize=8)
    ax.set_ylabel("beam length L (mm)")
    ticks = [t for t in (1, 2, 3, 5, 7, 10, 15, 20, 30, 50, 70, 100, 150, 200) if norm.vmin <= t <= norm.vmax]
    for key in sorted(used, key=lambda k: -99 if k is None else -k):  # the first bar is drawn outermost
        shades = ListedColormap(matplotlib.colormaps[MODE_CMAPS[key]](np.linspace(0.25, 0.95, 256)))
        bar = fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap=shades), ax=ax, fraction=0.035, pad=0.03,
                           ticks=ticks, format="%g")
        bar.ax.minorticks_off()
        bar.ax.tick_params(labelsize=6)
        bar.set_label("Hz, " + {None: "mode not resolved", 3: "mode >= 3"}.get(key, f"mode {key}"), fontsize=7)
    ax.set_title("Fig. 8a: frequency and mode of each run's last regime\ngrey: static; hatched: undecided "
                 "(+ the simulated time it needs); split: complex or intermittent, both frequencies", fontsize=8)
    fig.tight_layout()
    path = Path(output_dir) / "fig8_regime_map.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


__all__ = ["REGIME_MAP_COLUMNS", "THRESHOLD_COLUMNS", "cell", "grid_brackets", "markdown_tables", "merged_rows",
           "merged_thresholds", "plot_fig6", "plot_fig8", "regime_map_rows"]
