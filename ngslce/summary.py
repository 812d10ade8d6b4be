"""What a run did, from its results file alone: the verdict on its motion, its frequency, amplitude, mode.

Reads the tip's displacement (along the principal direction of its late motion), the absorbed power
and the snapshots of a transient results file. The verdict -- static, oscillating, complex,
intermittent or undecided, with its evidence and, when undecided, the further simulated time it needs -- is
:func:`ngslce.verdict.verdict`'s on the tip's motion (the power tells it which cycles were shadowed).
The dominant cantilever mode (:func:`ngslce.modeshape.classify_mode`) is taken from the tangent angle of
the centre line along the reference arclength (the mean of the back and front outline samples at the
same height), over the snapshots of the verdict's regime.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .modeshape import classify_mode
from .geometry.regions import OutlineLayout
from .io import ResultsFileError, read_results
from .verdict import Verdict, verdict


@dataclass(frozen=True)
class RunSummary:
    """Motion of a transient run (SI units)."""

    kind: str  # the verdict: a word of ngslce.verdict.WORDS
    frequency: float  # Hz, of the last regime (intermittent: of its first band); nan if it does not cycle
    amplitude: float  # m, half peak-to-peak of the tip's motion along its principal direction, late
    secondary_frequency: float | None  # Hz, the second frequency of a "complex" or "intermittent" motion
    mode: int | None  # dominant cantilever mode of the motion ``frequency`` is of (Verdict.principal)
    mode_share: float | None  # its fraction of the dynamic deflection
    end_time: float  # s
    verdict: Verdict | None = None  # the verdict with its evidence

    def as_text(self) -> str:
        lines = [f"motion: {self.kind} (analysed to t = {self.end_time:.3f} s)"]
        if self.verdict is not None:
            lines.append(self.verdict.as_text())
        if self.mode is not None:
            lines.append(f"dominant bending mode: {self.mode} ({100 * self.mode_share:.0f} % of the motion)")
        return "\n".join(lines)

    def as_row(self) -> dict:
        """The verdict and its evidence as plain numbers and strings (mm, Hz, s): a regime map's CSV row.

        Keys: verdict, frequency_hz, secondary_frequency_hz, amplitude_mm, mode, mode_share, cycles,
        a_inf_mm, a_inf_sigma_mm, decay_per_cycle, envelope, needed_time_s, leaning, regimes,
        regime_split, end_time_s, reason (nan or "" where a field does not apply).
        """
        row = self.verdict.as_row() if self.verdict is not None else {
            "verdict": self.kind, "frequency_hz": float(self.frequency), "amplitude_mm": 1e3 * self.amplitude}
        row.update(mode=math.nan if self.mode is None else int(self.mode),
                   mode_share=math.nan if self.mode_share is None else float(self.mode_share),
                   end_time_s=float(self.end_time))
        order = ("verdict", "frequency_hz", "secondary_frequency_hz", "amplitude_mm", "mode", "mode_share")
        return {**{k: row[k] for k in order if k in row}, **row}


def centre_line_angles(res: dict) -> tuple[np.ndarray, np.ndarray]:
    """Reference arclength s (m) and tangent angle theta(s, t) (rad) of the centre line per snapshot."""
    x1, x2 = res["mesh"]["beam_x1"], res["mesh"]["beam_x2"]
    outlines = res["snapshots"]["outline"]
    layout = OutlineLayout.of_samples(outlines.shape[1], len(x1) - 1, len(x2) - 1)
    back, front = layout.long_faces_upwards(outlines)
    centre = 0.5 * (back + front)
    reference = layout.long_faces_upwards(res["mesh"]["outline_reference"])[0][:, 1]
    s = reference - reference[0]
    tangent = np.gradient(centre, s, axis=1)
    theta = np.unwrap(np.arctan2(-tangent[..., 0], tangent[..., 1]), axis=1)  # 0 = vertical
    return s, theta


def principal_motion(t, tip, discard_fraction: float) -> np.ndarray:
    """The tip displacement projected on the main direction of its motion after the transient.

    A beam swinging about a bent shape moves mostly vertically (the paper's tip vertical displacement);
    one swinging symmetrically about the vertical moves horizontally, and its vertical displacement
    would show twice the frequency. The principal direction of the late motion covers both.
    """
    late = tip[t >= t[0] + discard_fraction * (t[-1] - t[0])]
    if len(late) < 3:
        return tip[:, 1]
    _, _, axes = np.linalg.svd(late - late.mean(axis=0), full_matrices=False)
    direction = axes[0] * np.sign(axes[0][1] if abs(axes[0][1]) > 1e-12 else axes[0][0])
    return tip @ direction


def judge_series(t, tip, power, length: float, discard_fraction: float = 0.25):
    """The :func:`ngslce.verdict.verdict` on a run's tip displacement (n, 2) (m), along the principal
    direction of its motion, with the absorbed power (W/m) when there is one for every row."""
    t = np.asarray(t, dtype=float)
    motion = principal_motion(t, np.asarray(tip, dtype=float), discard_fraction)
    power = None if power is None or len(power) != len(t) else np.asarray(power, dtype=float)
    return verdict(t, motion, length=length, power=power)


#: snapshots a period needs for a regime's mode shape (a quarter period apart: the extremes of the
#: swing are then sampled within 45 deg of phase)
SNAPSHOTS_PER_PERIOD = 4


def regime_mode(res: dict, regime, last: bool = False) -> tuple[int | None, float | None]:
    """The dominant cantilever mode of a regime's motion and its share of the dynamic deflection.

    From the snapshots taken within the regime (from its start on, with ``last``: the regime that ends
    the record); (None, None) when the regime does not cycle, fewer than 4 snapshots fall in it, or
    they are too far apart to resolve its cycles (fewer than :data:`SNAPSHOTS_PER_PERIOD` per period:
    shapes sampled at 10 ms showed a 47 Hz motion about a bent beam as "mode 1", the bend itself).
    """
    snaps = res.get("snapshots", {})
    if regime.kind != "cycles" or "outline" not in snaps or len(snaps["time"]) < 8:
        return None, None
    keep = snaps["time"] >= regime.t_start
    if not last:
        keep &= snaps["time"] <= regime.t_end
    if keep.sum() < 4:
        return None, None
    spacing = float(np.median(np.diff(snaps["time"][keep])))
    if regime.frequency > 0 and spacing * regime.frequency > 1.0 / SNAPSHOTS_PER_PERIOD:
        return None, None
    s, theta = centre_line_angles(res)
    try:
        result = classify_mode(s, theta[keep], quantity="angle")
    except ValueError:  # the snapshots do not resolve the motion (all shapes equal)
        return None, None
    return result.mode, float(result.shares[result.mode - 1])


def summarize(path, discard_fraction: float = 0.25) -> RunSummary:
    """Analyse a transient results file.

    ``discard_fraction`` of the record's duration, at its start, is left out of the principal
    direction of the tip's motion (the initial bend is no part of the swing); the verdict itself finds
    its regimes in the whole record.
    """
    res = read_results(path)
    if "timeseries" not in res:
        raise ResultsFileError(f"{path}: not a transient run (no time series)")
    ts = res["timeseries"]
    t = ts["time"]
    judged = judge_series(t, ts["tip_displacement"], ts.get("absorbed_power"), float(res["mesh"]["beam_x2"][-1]),
                          discard_fraction)
    # the mode of the motion the frequency is of: the last regime's, or an intermittent record's band's
    principal = judged.principal % len(judged.regimes)
    mode, share = regime_mode(res, judged.regimes[principal], last=principal == len(judged.regimes) - 1)
    return RunSummary(judged.word, float(judged.frequency), float(judged.amplitude),
                      judged.secondary_frequency, mode, share, float(t[-1]), judged)


def release_cycles(res: dict, count: int):
    """The verdict on a run read by :func:`ngslce.io.read_results`, judged along the direction of the
    whole record's motion (the first cycles are what is measured), its first cycling regime, and the
    ``count`` large cycles in a row after that regime's first cycle (the release from the initial
    bend; :func:`ngslce.cycles.large_cycles_after`). The regime and the cycles are None where missing."""
    from .cycles import large_cycles_after

    ts = res["timeseries"]
    judged = judge_series(ts["time"], ts["tip_displacement"], ts.get("absorbed_power"),
                          float(res["mesh"]["beam_x2"][-1]), discard_fraction=0.0)
    first = next((r for r in judged.regimes if r.kind == "cycles"), None)
    large = None if first is None else large_cycles_after(judged.record_cycles, first.first, count)
    return judged, first, large


__all__ = ["RunSummary", "centre_line_angles", "judge_series", "regime_mode", "release_cycles", "summarize"]


def _same_state(a: dict, b: dict, frequency_tolerance: float) -> bool:
    """The same verdict word, or "complex" against "oscillating" for one two-line motion: both runs
    hold the same second line (frequency within ``frequency_tolerance``) and its shares of the first
    line (over the regime and its halves) overlap, so that which side of the 10 % that makes "complex"
    a run falls on depends on the window, not on the motion."""
    if a["verdict"] == b["verdict"]:
        return True
    if {a["verdict"], b["verdict"]} != {"oscillating", "complex"}:
        return False
    lines = [r.get("second_line_hz") for r in (a, b)]
    if any(f is None or not math.isfinite(f) for f in lines) or abs(lines[0] / lines[1] - 1) > frequency_tolerance:
        return False
    return max(a["second_line_share_min"], b["second_line_share_min"]) <= min(
        a["second_line_share_max"], b["second_line_share_max"])


def runs_agree(a: dict, b: dict, *, frequency_tolerance: float, amplitude_tolerance: float) -> bool:
    """Whether two runs give the same answer: the same state (the verdict word, or one two-line motion
    that the words "complex" and "oscillating" split by where its second line's share falls) and mode,
    and, unless static, frequency and amplitude within the relative tolerances.

    ``a`` and ``b`` are records with the keys ``verdict``, ``mode``, ``frequency_hz`` (Hz),
    ``amplitude_mm`` (mm) and, for a two-line motion, ``second_line_hz`` and
    ``second_line_share_min`` / ``_max`` (:meth:`ngslce.verdict.Verdict.as_row`). A failed run agrees
    with nothing.
    """
    if not _same_state(a, b, frequency_tolerance) or a["mode"] != b["mode"] or a["verdict"] == "failed":
        return False
    if a["verdict"] == "static":
        return True
    return (abs(a["frequency_hz"] / b["frequency_hz"] - 1) <= frequency_tolerance
            and abs(a["amplitude_mm"] / b["amplitude_mm"] - 1) <= amplitude_tolerance)


def band_shares(regimes, start: float, end: float, bands: dict[str, tuple[float, float]]) -> dict[str, float] | None:
    """Fractions of the time from ``start`` to ``end`` (s) spent in cycles of each band of ``bands``
    (name -> [low, high) in Hz), rounded to 0.001; the rest is pauses and the gaps between regimes.

    An intermittent motion has no one frequency, but the shares of its kinds of episode can be compared
    between runs. None for a record that ends before ``start``.
    """
    if end <= start:
        return None
    shares = dict.fromkeys(bands, 0.0)
    for r in regimes:
        overlap = min(r.t_end, end) - max(r.t_start, start)
        if r.kind != "cycles" or overlap <= 0:
            continue
        band = next(b for b, (lo, hi) in bands.items() if lo <= r.frequency < hi)
        shares[band] += overlap / (end - start)
    return {b: round(x, 3) for b, x in shares.items()}
