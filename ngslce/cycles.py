r"""Cycles of a run's motion and the regimes they form: what :mod:`ngslce.verdict` judges.

numpy only, on plain arrays in SI: t in s, lengths in m, absorbed power in W/m.

Cycles (:func:`find_cycles`)
    Turning points of the tip signal are found with a dead band: a maximum is confirmed once the signal
    has fallen ``threshold`` below it, a minimum once it has risen as much (a zigzag filter, so a
    drifting mean needs no detrending and no mean line is guessed). The threshold is twice the rest
    amplitude: a swing smaller than that is rest-level noise, not motion. A self-oscillating beam
    wiggles within its cycle (a second-mode ripple of ~0.2 mm on a 5 mm swing while it unbends): one
    extra max-min pair, i.e. two small swings between the cycle's large ones. A swing less than
    ``HYSTERESIS`` times the larger of the two swings on its left, and also of the two on its right,
    is such a wiggle and its two turning points are removed, the smallest first, so the extremes kept
    are the cycle's own. A monotone envelope is never thinned (the swings on its falling side are
    smaller), and a small fast chatter after large cycles survives but for its first swing, as its
    swings are as large as their chatter neighbours. Each turning point is refined by the parabola
    through its sample and the two beside it. A cycle runs
    from one maximum to the next: its period is their distance, its amplitude half the peak-to-peak,
    (mean of the two maxima - the minimum between) / 2, to which a linear drift contributes nothing.

Shadow episodes (:func:`shadow_flags`)
    The straight beam intercepts the whole light sheet, and bending alone does not change what the lit
    face intercepts while it spans the sheet (J cos(theta) over the arclength is J over the projected
    height), so the unshadowed power is the record's largest; a cycle is "shadowed" if the absorbed
    power falls below ``SHADOW_LEVEL`` of it during the cycle -- once per cycle while the beam shades
    itself; never in an unshadowed sway, seldom in the chatter at the shadow's edge (the power
    flickers between 2/3 and all of its unshadowed value there).

Regimes (:func:`split_regimes`)
    A run may cycle, then rest; or rest, then chatter. Consecutive cycles belong to one regime while
    their period stays within a factor ``PERIOD_JUMP`` of the regime's recent median and their shadow
    flag stays the same; a change that persists for two cycles (or affects the last cycle, which
    nothing can confirm yet) starts a new regime, a single odd cycle does not. A stretch without
    turning points longer than ``REST_PERIODS`` periods of the neighbouring cycles is a regime of rest.
    A long cycle is such a pause only if the beam is still in it: the signal stays within
    ``HYSTERESIS`` of the cycle's amplitude for ``REST_PERIODS - 1`` neighbouring periods. Without that
    test a large slow shadowing swing among small fast ones (the thinning leaves it one long cycle,
    its wiggles removed) was taken for rest, and a beam swinging 3 mm in its own shadow was "static".
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

HYSTERESIS = 0.5  # a swing under half the cycle's swings beside it is a wiggle (as analysis's dead band)
SHADOW_LEVEL = 0.5  # of the unshadowed power: below it the clamp region is in the beam's own shadow
PERIOD_JUMP = 1.5  # a limit cycle's period varies by a few %; shadow cycles -> edge chatter by ~5x
REST_PERIODS = 3.0  # no turning point for this many periods: at rest (a cycle's pause is shorter)


@dataclass(frozen=True)
class Cycles:
    """Cycles found by :func:`find_cycles` (SI units), one entry per cycle, in time order."""

    start: np.ndarray  # s, time of the maximum that opens the cycle
    end: np.ndarray  # s, time of the maximum that closes it
    middle: np.ndarray  # s, time of the minimum between them: the cycle's time
    amplitude: np.ndarray  # m, half peak-to-peak
    shadowed: np.ndarray  # bool, the absorbed power fell below SHADOW_LEVEL of unshadowed (False: no power)
    turning_times: np.ndarray  # s, all confirmed turning points after thinning, maxima and minima
    turning_values: np.ndarray  # m, their values
    still: np.ndarray  # s, longest stretch of the cycle in which y stays within HYSTERESIS x its amplitude

    @property
    def period(self) -> np.ndarray:
        """Periods (s)."""
        return self.end - self.start

    def __len__(self) -> int:
        return int(self.start.size)

    def select(self, keep) -> Cycles:
        """The cycles ``keep`` (index array or slice); the turning points are kept whole."""
        return Cycles(self.start[keep], self.end[keep], self.middle[keep], self.amplitude[keep],
                      self.shadowed[keep], self.turning_times, self.turning_values, self.still[keep])


@dataclass(frozen=True)
class Regime:
    """A stretch of a run with one kind of motion: "rest" (no swing above rest) or "cycles"."""

    kind: str  # "rest" or "cycles"
    t_start: float  # s
    t_end: float  # s
    cycles: int  # cycles in it (0 for rest)
    frequency: float  # Hz, 1 / median period; nan for rest
    amplitude: float  # m, half peak-to-peak, mean of its last (up to 3) cycles; 0 for rest
    shadowed: int  # of its cycles, those with a shadow episode
    first: int = 0  # index of its first cycle in the record's Cycles

    def cycles_in(self, record: Cycles) -> Cycles:
        """Its cycles, out of the record's ``record`` it was split from."""
        return record.select(slice(self.first, self.first + self.cycles))

    def describe(self) -> str:
        span = f"{self.t_start:.3f}-{self.t_end:.3f} s"
        if self.kind == "rest":
            return f"rest {span}"
        shadow = f", {self.shadowed} shadowed" if self.shadowed else ""
        return (f"{self.cycles} cycles {span} ({self.frequency:.3g} Hz, {1e3 * self.amplitude:.3g} mm"
                f"{shadow})")


def _turning_points(y, threshold) -> tuple[np.ndarray, np.ndarray]:
    """Indices and kinds (+1 max, -1 min) of turning points confirmed by a reversal > threshold."""
    index, kind = [], []
    direction, hi, lo = 0, 0, 0
    for i in range(1, y.size):
        v = y[i]
        if direction == 0:  # the start is no extremum: only find the first direction
            if v > y[hi]:
                hi = i
            if v < y[lo]:
                lo = i
            if v - y[lo] > threshold:
                direction, hi = 1, i
            elif y[hi] - v > threshold:
                direction, lo = -1, i
        elif direction == 1:
            if v >= y[hi]:
                hi = i
            elif y[hi] - v > threshold:
                index.append(hi)
                kind.append(1)
                direction, lo = -1, i
        else:
            if v <= y[lo]:
                lo = i
            elif v - y[lo] > threshold:
                index.append(lo)
                kind.append(-1)
                direction, hi = 1, i
    return np.array(index, dtype=int), np.array(kind, dtype=int)


def _thin(index, kind, y) -> tuple[np.ndarray, np.ndarray]:
    """Remove wiggles (see the module docstring), the smallest first."""
    index, kind = list(index), list(kind)
    while len(index) >= 3:
        swing = np.abs(np.diff(y[index]))
        # the larger of the two swings on each side, the smaller of the two sides: a wiggle is one
        # extra max-min pair, so its own two swings are small and the cycle's are one further out
        padded = np.r_[0.0, 0.0, swing, 0.0, 0.0]
        left = np.maximum(padded[:-4], padded[1:-3])
        right = np.maximum(padded[3:-1], padded[4:])
        side = np.where(left == 0, right, np.where(right == 0, left, np.minimum(left, right)))
        ratio = swing / side
        j = int(np.argmin(ratio))
        if ratio[j] >= HYSTERESIS:
            break
        # an inner swing takes both its turning points (the neighbours hold the larger extremes, as the
        # swing is smaller than both); the first or last swing takes its outer turning point only
        drop = [0] if j == 0 else [len(index) - 1] if j == swing.size - 1 else [j, j + 1]
        for k in reversed(drop):
            del index[k], kind[k]
    return np.array(index, dtype=int), np.array(kind, dtype=int)


def _refine(t, y, i) -> tuple[float, float]:
    """Vertex of the parabola through samples i-1, i, i+1 (non-uniform t), or the sample itself."""
    if i == 0 or i == t.size - 1:
        return float(t[i]), float(y[i])
    tc = t[i - 1:i + 2] - t[i]
    c2, c1, c0 = np.polyfit(tc, y[i - 1:i + 2], 2)
    if c2 == 0:
        return float(t[i]), float(y[i])
    tv = -c1 / (2 * c2)
    if not tc[0] <= tv <= tc[2]:
        return float(t[i]), float(y[i])
    return float(t[i] + tv), float(c0 - c1 * c1 / (4 * c2))


def shadow_flags(t, power, starts, ends, unshadowed: float | None = None) -> np.ndarray:
    """Whether the absorbed power (W/m) fell below SHADOW_LEVEL of ``unshadowed`` in each [start, end).

    ``unshadowed`` defaults to the record's largest power (see the module docstring).
    """
    power = np.asarray(power, dtype=float)
    reference = float(np.max(power)) if unshadowed is None else float(unshadowed)
    dark = np.flatnonzero(power < SHADOW_LEVEL * reference)
    if reference <= 0 or dark.size == 0:
        return np.zeros(len(starts), dtype=bool)
    td = np.asarray(t, dtype=float)[dark]
    first = np.searchsorted(td, starts)  # first dark sample at or after each start
    return (first < td.size) & (td[np.minimum(first, td.size - 1)] < ends)


def find_cycles(t, y, threshold: float, power=None, unshadowed: float | None = None) -> Cycles:
    """Cycles of ``y(t)`` (e.g. the tip displacement, m) between consecutive maxima.

    Parameters
    ----------
    t, y : ndarray
        Sample times (s, strictly increasing) and values (m).
    threshold : float
        Dead band of the turning-point detector (m): twice the rest amplitude.
    power : ndarray, optional
        Absorbed power (W/m) at ``t``, to flag shadowed cycles.
    unshadowed : float, optional
        Unshadowed absorbed power (W/m); default the record's largest.

    Returns
    -------
    Cycles
    """
    index, kind = _thin(*_turning_points(y, threshold), y)
    refined = np.array([_refine(t, y, i) for i in index]).reshape(-1, 2)
    tt, yy = refined[:, 0], refined[:, 1]
    maxima = np.flatnonzero(kind == 1)
    opening = maxima[maxima + 2 < kind.size]  # turning points alternate: each maximum but the last opens one
    start, end, middle = tt[opening], tt[opening + 2], tt[opening + 1]
    amplitude = 0.5 * (0.5 * (yy[opening] + yy[opening + 2]) - yy[opening + 1])
    shadowed = (shadow_flags(t, power, start, end, unshadowed) if power is not None
                else np.zeros(start.size, dtype=bool))
    still = np.array([_longest_still(t, y, a, b, HYSTERESIS * amp)
                      for a, b, amp in zip(start, end, amplitude)], dtype=float)
    return Cycles(start, end, middle, amplitude, shadowed, tt, yy, still)


def _longest_still(t, y, t_start: float, t_end: float, band: float) -> float:
    """Longest time span (s) within [t_start, t_end] over which max(y) - min(y) <= band (two pointers
    with monotone queues of the running maximum and minimum: linear in the samples)."""
    from collections import deque

    i0, i1 = np.searchsorted(t, t_start), np.searchsorted(t, t_end, side="right")
    highs, lows, left, best = deque(), deque(), i0, 0.0
    for right in range(i0, i1):
        while highs and y[highs[-1]] <= y[right]:
            highs.pop()
        highs.append(right)
        while lows and y[lows[-1]] >= y[right]:
            lows.pop()
        lows.append(right)
        while y[highs[0]] - y[lows[0]] > band:
            left += 1
            if highs[0] < left:
                highs.popleft()
            if lows[0] < left:
                lows.popleft()
        best = max(best, float(t[right] - t[left]))
    return best


def _regime(cycles: Cycles, first: int, last: int) -> Regime:
    part = slice(first, last + 1)
    period = cycles.period[part]
    return Regime("cycles", float(cycles.start[first]), float(cycles.end[last]), last - first + 1,
                  float(1 / np.median(period)), float(np.mean(cycles.amplitude[part][-3:])),
                  int(np.count_nonzero(cycles.shadowed[part])), first)


def split_regimes(cycles: Cycles, t_begin: float, t_end: float) -> list[Regime]:
    """Regimes of a record from ``t_begin`` to ``t_end`` (s) with these cycles, in time order."""
    n = len(cycles)
    if n == 0:
        return [Regime("rest", t_begin, t_end, 0, np.nan, 0.0, 0)]
    period, shadowed = cycles.period, cycles.shadowed
    # a "cycle" lasting several of its neighbours' periods holds a pause if the beam was still in it
    # for all but about one of them: it rested in between (else it is a slow swing among fast ones)
    pause = np.zeros(n, dtype=bool)
    for k in range(n):
        near = np.r_[period[max(0, k - 3):k], period[k + 1:k + 4]]
        if near.size:
            p = np.median(near)
            pause[k] = period[k] > REST_PERIODS * p and cycles.still[k] > (REST_PERIODS - 1) * p

    def odd(k, ref):  # cycle k does not continue the cycles ``ref`` (period or shadow changed)
        p = np.median(period[ref])
        return max(period[k] / p, p / period[k]) > PERIOD_JUMP or shadowed[k] != shadowed[ref[-1]]

    segments, first = [], None
    for k in range(n):
        if pause[k]:
            if first is not None:
                segments.append(("cycles", first, k - 1))
            segments.append(("rest", k, k))
            first = None
        elif first is None:
            first = k
        elif odd(k, np.arange(max(first, k - 3), k)):
            # a change that the next cycle confirms, or that the last cycle shows (nothing can confirm
            # it yet), starts a regime; one odd cycle among regular ones does not
            confirmed = k + 1 < n and not pause[k + 1] and not odd(k + 1, np.array([k]))
            if confirmed or k == n - 1:
                segments.append(("cycles", first, k - 1))
                first = k
    if first is not None:
        segments.append(("cycles", first, n - 1))
    regimes = []
    if cycles.turning_times[0] - t_begin > REST_PERIODS * period[0]:
        regimes.append(Regime("rest", t_begin, float(cycles.turning_times[0]), 0, np.nan, 0.0, 0))
    for kind, a, b in segments:
        if kind == "rest":
            regimes.append(Regime("rest", float(cycles.start[a]), float(cycles.end[a]), 0, np.nan, 0.0, 0))
        else:
            regimes.append(_regime(cycles, a, b))
    last_turn = float(cycles.turning_times[-1])
    if t_end - last_turn > REST_PERIODS * period[-1]:
        regimes.append(Regime("rest", last_turn, t_end, 0, np.nan, 0.0, 0))
    return regimes


def motion_families(regimes: list[Regime]) -> list[int]:
    """A label per regime: the same label for regimes of one kind of motion, rest (label 0) or cycles
    within one frequency band (1, 2, ... from the slowest). The cycling regimes' frequencies, sorted,
    start a new band at a gap of more than BAND_GAP between neighbours, or where the band would grow
    wider than PERIOD_JUMP (the factor that splits regimes) from its slowest: a band is what a record
    keeps returning to (79-92 Hz chatter spells, 7-9 Hz shadowed swings), however its spells were split,
    and neither a ladder of transitional regimes (30, 42, 60, 85 Hz) nor two motions a third apart
    (the convergence study's 29-58 and 79-99 Hz spells) join into one."""
    cycling = sorted({r.frequency for r in regimes if r.kind == "cycles"})
    band, labels, lowest = {}, 0, 0.0
    for i, f in enumerate(cycling):
        if not labels or f > BAND_GAP * cycling[i - 1] or f > PERIOD_JUMP * lowest:
            labels, lowest = labels + 1, f
        band[f] = labels
    return [band[r.frequency] if r.kind == "cycles" else 0 for r in regimes]


#: a gap between neighbouring regime frequencies (sorted) that separates two motions: the spells of one
#: motion seen so far spread by <= 16 % (the fine Fig. 5 cell's 79-92 Hz spells, sorted ~2-5 % apart),
#: distinct ones lie >= 34 % apart (its 29.7 and 39.9 Hz; the convergence study's 58 and 79 Hz)
BAND_GAP = 1.25


def spells(labels: list[int]) -> list[tuple[int, list[int]]]:
    """The record's spells of cycling: (band, indices of its regimes) for each run of one cycling label,
    rest (0) left out -- a regime split off by its shadowing, or a pause between two of the same
    motion, is no new spell."""
    out: list[tuple[int, list[int]]] = []
    for i, label in enumerate(labels):
        if not label:
            continue
        if out and out[-1][0] == label:
            out[-1][1].append(i)
        else:
            out.append((label, [i]))
    return out


def returns(labels: list[int]) -> int:
    """How many times a record comes back to a cycling motion it left: spells (:func:`spells`) whose
    band was seen before, another in between. Rest is no motion to come back to: cycles, a pause, the
    same cycles is one spell, and A, rest, B, rest, B one change."""
    seq = [band for band, _ in spells(labels)]
    return sum(1 for i in range(1, len(seq)) if seq[i] in seq[:i - 1])


__all__ = ["BAND_GAP", "Cycles", "Regime", "find_cycles", "motion_families", "returns", "shadow_flags", "spells", "split_regimes",
           "HYSTERESIS", "PERIOD_JUMP", "REST_PERIODS", "SHADOW_LEVEL"]


def large_cycles_after(cycles: Cycles, release: int, count: int) -> Cycles | None:
    """The ``count`` large cycles that follow the record's cycle ``release`` (e.g. a beam's first swing
    from its initial bend, slower and larger than the cycles after it), or None unless there are that
    many, one after the other, of one motion.

    Large: at least half the largest swing after ``release`` (the light-axis flutter's swings are a
    fifth of the shadowing cycles'). In a row, with periods within PERIOD_JUMP of each other: a small
    cycle between two large ones, or a fast one among them (two cycles of ~90 ms, then one of 34 ms at
    half their swing: a Fig. 5 scene on the default level), is another motion, not steady cycling.
    """
    after = np.arange(release + 1, len(cycles))
    if after.size < count:
        return None
    large = after[cycles.amplitude[after] >= 0.5 * cycles.amplitude[after].max()][:count]
    if large.size < count or np.any(np.diff(large) != 1):
        return None
    period = cycles.period[large]
    if period.max() > PERIOD_JUMP * period.min():
        return None
    return cycles.select(large)
