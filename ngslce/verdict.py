r"""Verdicts on a run's motion that know when they cannot tell: static, oscillating, complex,
intermittent or undecided.

numpy/scipy only, on plain arrays in SI: t in s, lengths in m, absorbed power in W/m.

Every regime map and threshold rests on one word per run. A fixed decay threshold over one window
cannot give it near a threshold, where most runs still approach their fate slowly (a beam shadowed in
every cycle whose amplitude shrinks by ~2 %/cycle, more slowly each cycle, may settle on a limit cycle
or come to rest). So the word comes from the physics of the motion and from what the record can and
cannot show, and "undecided" is a verdict, with the simulated time it would take to decide.

Method
    1. Cycles and regimes (:mod:`ngslce.cycles`): the tip signal's turning points (dead band: twice
       the rest amplitude A_rest = ``REST_FRACTION`` L; wiggles within a cycle removed) give cycles
       from maximum to maximum, with their period and amplitude (half peak-to-peak); with an absorbed
       power, each cycle is flagged shadowed if the power fell below half its unshadowed value. The
       cycles are split into regimes where their period jumps or their shadowing changes for good, and
       a stretch without turning points for ``REST_PERIODS`` periods is a regime of rest. The verdict
       is the last regime's; the split is reported.
    2. A last regime of rest is "static". A record without one cycle is "static" if it did not move
       by more than 2 A_rest over its second half, else "undecided" (nothing to measure time by: the
       record's length again is asked for).
    3. A cycling regime whose mean position over its last ``LEAVING_PERIODS`` periods has moved from
       its mean before them by more than its amplitude is ending: "undecided" (the record stops while
       the beam leaves the state, before a turning point shows it), with MIN_CYCLES periods of the
       record's slowest regime as the time needed.
       A cycling regime with a second spectral peak of at least 10 % of the first that is no harmonic
       of it (:func:`ngslce.analysis.dominant_frequencies`, :func:`ngslce.analysis.secondary_frequency`)
       over at least ``MIN_CYCLES`` cycles is "complex". A weaker second line (above the spectrum's
       5 % detection floor) is reported with its share in each half of the regime as well: a share
       that straddles the 10 % in one run makes the word a matter of the window, not of the motion
       (the near-threshold chatter's 31.6 Hz line holds 7-17 % of its 88 Hz line, window to window).
    4. Otherwise its per-cycle amplitudes decide (:mod:`ngslce.envelope`): three families of envelopes
       (geometric convergence near a limit cycle or rest point, the Stuart-Landau amplitude equation
       near the onset of oscillation, a slow exponential decay under a faster transient) are fitted
       under "rest" (decaying by at least 0.5 %/cycle to below A_rest) and under "sustained" (all
       else), and a likelihood-ratio test at ~3 sigma rejects one of them -- "static" or "oscillating"
       -- or neither: "undecided". A motion that stopped less than REST_PERIODS periods ago is
       undecided too (a pause, or the end?).
    5. A record that keeps coming back to motions it left is "intermittent" when steps 1-4 leave its
       last regime undecided, or decided "oscillating" or "complex" on a spell no longer than
       ``SETTLED`` times that motion's longest earlier spell (else the beam has settled there); a last
       regime of rest, shown to decay to rest or stopped is never replaced. Its regimes are grouped
       into bands of one motion (:func:`ngslce.cycles.motion_families`: cycles no further than
       BAND_GAP from their neighbour in frequency and PERIOD_JUMP from the band's slowest) and into spells (:func:`ngslce.cycles.spells`: consecutive
       regimes of one band, rest left out); it comes back to a band it left at least ``MIN_RETURNS``
       times and its last spell is such a return (the fine level's Fig. 5 cell: spells of 3-12
       cycles at 29.7, 40-45 and 79-92 Hz for 1.5 s, which steps 1-4 judge on the last spell only:
       "undecided, n cycles, 6 needed" however long it runs). Its frequencies are the two bands it
       spends most time in, the first with the amplitude of its latest spell's last regime.

Time needed
    When undecided, the best-fitting envelope is continued cycle by cycle (its scatter kept at the
    record's) and the decision rerun on the record and the forecast: the shortest forecast that decides,
    or that falls to rest and stays there REST_PERIODS periods, gives the further simulated time. It is
    the time until the fitted transient has shrunk below the uncertainty that separates an envelope
    ending at rest from one that does not (or until enough cycles exist), on the present best guess.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .analysis import MIN_SAMPLES, _check_series, dominant_frequencies, secondary_frequency
from .cycles import (PERIOD_JUMP, REST_PERIODS, Cycles, Regime, find_cycles, motion_families, returns,
                     spells, split_regimes)
from .envelope import MIN_CYCLES, Judgement, describe, fit_window, judge, needed_cycles

#: every verdict word, and those that say the beam self-oscillates (a threshold's upper side)
WORDS = ("static", "oscillating", "complex", "undecided", "intermittent")  # order: the NetCDF codes
SELF_OSCILLATING = ("oscillating", "complex", "intermittent")
REST_FRACTION = 5e-3  # of the beam length: 5x the integrator's 1e-3 relative error on mm-scale
# displacements, 10x below the smallest real motion seen (the 0.33 mm edge chatter of a 6 mm beam)


@dataclass(frozen=True)
class Verdict:
    """What a run's motion is, with its evidence (SI units)."""

    word: str  # one of WORDS
    reason: str  # one line: why
    cycles: int  # cycles counted in the last regime
    frequency: float  # Hz, dominant frequency of the last regime (intermittent: of the band the record
    # spends most time in); nan if it does not cycle
    secondary_frequency: float | None  # Hz, a "complex" regime's second, non-harmonic frequency; an
    # "intermittent" record's second motion
    amplitude: float  # m, half peak-to-peak, mean of the last regime's last 3 cycles (intermittent: of
    # that band's latest spell); 0 at rest
    a_inf: float  # m, fitted limit of the envelope; nan if it does not converge (rest, growth, no fit)
    a_inf_sigma: float  # m, its 1-sigma uncertainty (inf: the data allow no convergence at all)
    decay_per_cycle: float  # present relative decay of the envelope per cycle (< 0: growing); nan
    envelope: str  # best envelope model: "limit cycle from above/below", "decaying to rest", "growing"
    needed_time: float  # s of further simulated time to decide; 0 when decided; inf: not foreseeable
    regimes: tuple[Regime, ...]  # the record split into regimes, in time order; the verdict is the last's
    amplitudes: np.ndarray  # m, per-cycle amplitudes of the last regime
    periods: np.ndarray  # s, per-cycle periods of the last regime
    end_time: float  # s, end of the record
    leaning: str = ""  # when undecided: the side of the best fit, "static" or "oscillating"
    second_line: float | None = None  # Hz, strongest non-harmonic line above the 5 % floor (complex or not)
    second_line_shares: tuple[float, ...] = ()  # its amplitude / the first's: whole regime, 1st, 2nd half
    record_cycles: Cycles | None = None  # every cycle of the record; a regime's are [first, first + cycles)
    # (0.0: below the floor in that window; a half too short for MIN_CYCLES of the line is left out)
    principal: int = -1  # index in ``regimes`` of the regime frequency and amplitude describe: the last,
    # or an intermittent record's latest of its first band

    @property
    def decided(self) -> bool:
        return self.word != "undecided"

    def longest_cycling_regime(self) -> Regime | None:
        """The longest regime of cycles (in time), e.g. a run's large swings before the short spell
        its verdict is on; None if the record never cycles."""
        cycling = [r for r in self.regimes if r.kind == "cycles"]
        return max(cycling, key=lambda r: r.t_end - r.t_start) if cycling else None

    def as_text(self) -> str:
        lines = [f"verdict: {self.word} -- {self.reason}"]
        if self.word == "intermittent":
            lines.append(f"motions: {self.frequency:.3f} Hz (its latest spell {1e3 * self.amplitude:.3f} mm) and "
                         f"{self.secondary_frequency:.3f} Hz; last regime: {self.cycles} cycles")
        elif self.cycles:
            line = f"last regime: {self.cycles} cycles at {self.frequency:.3f} Hz"
            if self.secondary_frequency is not None:
                line += f" and {self.secondary_frequency:.3f} Hz"
            lines.append(line + f", tip amplitude {1e3 * self.amplitude:.3f} mm")
        if self.second_line is not None:
            shares = ", ".join(f"{100 * x:.0f} %" for x in self.second_line_shares)
            lines.append(f"second line: {self.second_line:.3f} Hz, share of the first (regime, halves): {shares}")
        if self.envelope:
            line = f"envelope: {self.envelope}, {100 * self.decay_per_cycle:+.2f} %/cycle decay now"
            if np.isfinite(self.a_inf):
                line += (f", {'if it converges, ' if not self.envelope.startswith('limit') else ''}"
                         f"A_inf = {1e3 * self.a_inf:.3f} +- {1e3 * self.a_inf_sigma:.3f} mm")
            lines.append(line)
        if not self.decided:
            more = "not foreseeable" if math.isinf(self.needed_time) else f"~{self.needed_time:.2f} s more"
            lines.append(f"run longer: {more} to decide (leaning {self.leaning or '-'})")
        if len(self.regimes) > 1:
            lines.append("regimes: " + ", then ".join(r.describe() for r in self.regimes))
        return "\n".join(lines)

    def as_row(self) -> dict:
        """The verdict's fields as plain numbers and strings (mm, Hz, s), e.g. one CSV row."""
        return {"verdict": self.word, "frequency_hz": float(self.frequency),
                "secondary_frequency_hz": (math.nan if self.secondary_frequency is None
                                           else float(self.secondary_frequency)),
                "amplitude_mm": 1e3 * self.amplitude, "cycles": int(self.cycles),
                "a_inf_mm": 1e3 * self.a_inf, "a_inf_sigma_mm": 1e3 * self.a_inf_sigma,
                "decay_per_cycle": float(self.decay_per_cycle), "envelope": self.envelope,
                "needed_time_s": float(self.needed_time), "leaning": self.leaning,
                "regimes": len(self.regimes), "regime_split": "; ".join(r.describe() for r in self.regimes),
                "end_time_s": float(self.end_time), "reason": self.reason,
                "second_line_hz": math.nan if self.second_line is None else float(self.second_line),
                "second_line_share": self.second_line_shares[0] if self.second_line_shares else math.nan,
                "second_line_share_min": min(self.second_line_shares, default=math.nan),
                "second_line_share_max": max(self.second_line_shares, default=math.nan)}


def _rest_verdict(word, reason, regimes, cycles, t, needed=0.0) -> Verdict:
    return Verdict(word, reason, 0, math.nan, None, 0.0, math.nan, math.nan, math.nan, "", needed,
                   tuple(regimes), np.empty(0), np.empty(0), float(t[-1]),
                   "static" if word == "undecided" else "", record_cycles=cycles)


def _second_line(t, y, t_start: float, peaks) -> tuple[float | None, tuple[float, ...]]:
    """The strongest non-harmonic line of a regime's spectrum ``peaks`` above the detection floor, and
    its share of the first line over the regime and over each of its halves (see :class:`Verdict`)."""
    line = secondary_frequency(peaks, min_secondary=0.0)  # every returned peak is above the 5 % floor
    if line is None:
        return None, ()
    share = float(peaks.amplitudes[list(peaks.frequencies).index(line)] / peaks.amplitudes[0])
    shares = [share]
    middle = 0.5 * (t_start + t[-1])
    for lo, hi in ((t_start, middle), (middle, t[-1])):
        keep = (t >= lo) & (t <= hi)
        if np.count_nonzero(keep) < MIN_SAMPLES or line * (hi - lo) < MIN_CYCLES:
            continue
        half = dominant_frequencies(t[keep], y[keep], t_start=lo)
        tol = max(0.02 * line, half.resolution)  # the same line, within the window's resolution
        near = [a for f, a in zip(half.frequencies, half.amplitudes) if abs(f - line) <= tol]
        first = [a for f, a in zip(half.frequencies, half.amplitudes) if abs(f - peaks.frequencies[0]) <= tol]
        shares.append(float(near[0] / first[0]) if near and first else 0.0)
    return line, tuple(shares)


#: periods at the end of a cycling regime whose mean position is compared with the rest of the regime
LEAVING_PERIODS = 3


def _mean_shift(t, y, t_start: float, period: float) -> float:
    """m: the mean of ``y`` over the last LEAVING_PERIODS periods minus its mean from ``t_start`` to
    them (time-weighted: the samples are not uniform); 0 when the regime is too short to compare."""
    split = t[-1] - LEAVING_PERIODS * period
    if split - t_start < LEAVING_PERIODS * period:
        return 0.0

    def mean(lo, hi):
        keep = (t >= lo) & (t <= hi)
        return float(np.trapezoid(y[keep], t[keep]) / (t[keep][-1] - t[keep][0])) if keep.sum() > 1 else math.nan

    shift = mean(split, t[-1]) - mean(t_start, split)
    return shift if math.isfinite(shift) else 0.0


def verdict(t, y, *, length: float, power=None, unshadowed_power: float | None = None,
            estimate_time: bool = True) -> Verdict:
    """Static, oscillating, complex, intermittent or undecided: the verdict on the motion ``y(t)`` of a
    beam's tip.

    Parameters
    ----------
    t, y : array_like
        Sample times (s, strictly increasing, possibly non-uniform) and the tip's displacement (m)
        along the principal direction of its motion.
    length : float
        Beam length (m): the rest amplitude is ``REST_FRACTION`` of it.
    power : array_like, optional
        Absorbed power (W/m) at ``t``: flags shadowed cycles, and a change between shadowed and
        unshadowed cycles splits regimes.
    unshadowed_power : float, optional
        Unshadowed absorbed power (W/m); default the record's largest.
    estimate_time : bool
        Estimate the further simulated time an undecided verdict needs (costs a few more fits).

    Returns
    -------
    Verdict
    """
    last = _last_regime_verdict(t, y, length=length, power=power, unshadowed_power=unshadowed_power,
                                estimate_time=estimate_time)
    return _intermittent(last) or last


def _intermittent(last: Verdict) -> Verdict | None:
    """The record's verdict when it keeps coming back to motions it left (module doc, Method 5), else None.

    A last spell shown to come to rest (static, or stopped for longer than a period) keeps its word,
    and so does one decided "oscillating" or "complex" on its own once it has lasted longer than
    SETTLED times its band's longest earlier spell (the beam has settled there). An undecided last
    spell, or a decided one no longer than those before it (it may end as they did), is replaced."""
    regimes = list(last.regimes)
    if regimes[-1].kind != "cycles" or last.word == "static" or last.reason.startswith(STOPPED):
        return None
    labels = motion_families(regimes)
    # spells: (band, last regime, duration in s)
    segments = [(band, idx[-1], sum(regimes[i].t_end - regimes[i].t_start for i in idx))
                for band, idx in spells(labels)]
    back = returns(labels)
    final = segments[-1]
    before = [seg for seg in segments[:-1] if seg[0] == final[0]]
    if back < MIN_RETURNS or not before:  # a new motion at the end: judged alone
        return None
    if last.word in ("oscillating", "complex") and final[2] > SETTLED * max(seg[2] for seg in before):
        return None
    time: dict[int, float] = {}  # s spent in each band
    for seg in segments:
        time[seg[0]] = time.get(seg[0], 0.0) + seg[2]
    first, second = sorted(time, key=time.get, reverse=True)[:2]  # >= 2 bands: a return needs two

    def frequency(label):  # cycle-weighted over the band's regimes
        mine = [r for r, k in zip(regimes, labels) if k == label]
        return sum(r.cycles * r.frequency for r in mine) / sum(r.cycles for r in mine)

    f1, f2 = frequency(first), frequency(second)
    principal = [seg for seg in segments if seg[0] == first][-1][1]  # the first band's latest spell's end
    return replace(last, word="intermittent", frequency=f1, secondary_frequency=f2,
                   amplitude=regimes[principal].amplitude, needed_time=0.0, leaning="", principal=principal,
                   reason=f"{len(segments)} spells, back {back} times to motions it left ({f1:.3g} Hz for "
                          f"{time[first]:.2f} s, {f2:.3g} Hz for {time[second]:.2f} s); its last spell "
                          f"alone: {last.word}, {last.reason}")


#: an intermittent record has come back this often to a motion it left: A B A B at least, so that the
#: return is seen twice (A B A is a motion that left a state and came back once)
MIN_RETURNS = 2
#: a last spell this many times longer than its motion's longest earlier spell has settled: judged alone
SETTLED = 2.0
#: how the reason of a last regime that stopped turning begins (a pause, or rest: never intermittent)
STOPPED = "no turning point"


def _last_regime_verdict(t, y, *, length: float, power=None, unshadowed_power: float | None = None,
                         estimate_time: bool = True) -> Verdict:
    """Steps 1-4 of the method: the verdict on the record's last regime."""
    t, y = _check_series(t, y)
    if not length > 0:
        raise ValueError(f"length: must be positive, got {length}")
    if power is not None:
        power = np.asarray(power, dtype=float)
        if power.shape != t.shape:
            raise ValueError(f"power: expected shape {t.shape}, got {power.shape}")
    a_rest = REST_FRACTION * length
    cycles = find_cycles(t, y, 2 * a_rest, power, unshadowed_power)
    regimes = split_regimes(cycles, float(t[0]), float(t[-1]))
    last = regimes[-1]
    if last.kind == "rest":
        if len(cycles):
            return _rest_verdict("static", f"at rest for {last.t_end - last.t_start:.3f} s since the "
                                 f"last swing above {1e3 * a_rest:.3g} mm", regimes, cycles, t)
        late = y[t >= 0.5 * (t[0] + t[-1])]
        if np.ptp(late) <= 2 * a_rest:
            return _rest_verdict("static", f"no swing above {1e3 * a_rest:.3g} mm, still over the "
                                 "record's second half", regimes, cycles, t)
        # moving without a single cycle: no time scale to judge by, so at least as long again
        return _rest_verdict("undecided", "moving, but not one cycle yet", regimes, cycles, t,
                             float(t[-1] - t[0]))
    part = last.cycles_in(cycles)
    period = float(np.mean(part.period))
    scale = float(np.median(part.amplitude))
    s = (part.middle - part.middle[-1]) / period
    amplitude = part.amplitude / scale
    rest_n = a_rest / scale
    frequency, secondary, line, shares = last.frequency, None, None, ()
    if np.count_nonzero(t >= last.t_start) >= MIN_SAMPLES:
        peaks = dominant_frequencies(t, y, t_start=last.t_start)
        # the spectrum's strongest line is the cycles' own unless a harmonic outweighs it
        strongest = peaks.frequencies[0] if peaks.frequencies.size else math.nan
        if abs(math.log(strongest / last.frequency)) < math.log(PERIOD_JUMP):  # False for nan
            frequency, secondary = float(peaks.frequencies[0]), secondary_frequency(peaks)
            line, shares = _second_line(t, y, last.t_start, peaks)
    first = fit_window(s, amplitude)
    if len(part) >= 5:  # four envelope parameters and one degree of freedom
        judgement = judge(s[first:], amplitude[first:], rest_n)
        label, a_inf, sigma, decay = describe(judgement, s[first:], amplitude[first:], rest_n)
        a_inf, sigma = a_inf * scale, sigma * scale
    else:
        judgement = Judgement("undecided", 0.0, 0.0, 1.0, "floquet", 0.0, 0.0)
        label, a_inf, sigma, decay = "", math.nan, math.nan, math.nan
    since = float(t[-1] - cycles.turning_times[-1])  # a cycling beam turns every half period
    common = dict(cycles=len(part), frequency=frequency, amplitude=last.amplitude, a_inf=a_inf,
                  a_inf_sigma=sigma, decay_per_cycle=decay, envelope=label, regimes=tuple(regimes),
                  amplitudes=part.amplitude, periods=part.period, end_time=float(t[-1]),
                  second_line=line, second_line_shares=shares, record_cycles=cycles)
    n = len(part)
    # a regime whose mean has moved by more than its swing in its last periods is ending (e.g. the beam
    # leaving a chatter at the light axis for another large cycle, which its turning points do not
    # show yet): no word on a state the record is leaving
    shift = _mean_shift(t, y, last.t_start, period)
    if abs(shift) > last.amplitude:
        slowest = max(1 / r.frequency for r in regimes if r.kind == "cycles" and r.frequency > 0)
        return Verdict("undecided", f"leaving its regime: the mean moved {1e3 * shift:+.3g} mm over the last "
                       f"{LEAVING_PERIODS} periods, more than the {1e3 * last.amplitude:.3g} mm swing",
                       secondary_frequency=secondary, needed_time=MIN_CYCLES * slowest if estimate_time else math.nan,
                       **common)
    if secondary is not None:
        # a second frequency counts once the regime holds MIN_CYCLES of its periods too: a settling
        # mean after a change of regime also leaves a slow peak, over its first few "cycles"
        seen = min(n, secondary * (t[-1] - last.t_start))
        if seen >= MIN_CYCLES:
            return Verdict("complex", f"two non-harmonic frequencies over {n} cycles",
                           secondary_frequency=secondary, needed_time=0.0, **common)
        needed = (MIN_CYCLES - seen) / min(secondary, frequency) if estimate_time else math.nan
        return Verdict("undecided", f"a second frequency, {secondary:.3g} Hz, over {seen:.1f} cycles: "
                       "coexisting, or a transient?", secondary_frequency=secondary, needed_time=needed,
                       leaning="complex", **common)
    word, leaning = judgement.word, ""
    fitted = len(s) - first
    if word == "static":
        reason = f"the envelope of {fitted} cycles decays to rest (below {1e3 * a_rest:.3g} mm)"
    elif since > period:  # the motion stopped (for good, or a pause: REST_PERIODS tell)
        word, leaning = "undecided", "static"
        reason = f"{STOPPED} for {since:.3f} s after {n} cycles: stopped, or a pause?"
    elif word == "oscillating":
        reason = f"the envelope of {fitted} cycles cannot go to rest: {label}"
    else:
        leaning = "oscillating" if judgement.against_rest >= judgement.against_sustained else "static"
        if n < MIN_CYCLES:
            reason = f"{n} cycles, {MIN_CYCLES} needed"
        elif fitted < MIN_CYCLES:  # envelope.fit_window left the oldest out: a faster transient
            reason = (f"{n} cycles at {frequency:.3g} Hz, a drop faster than any single-transient "
                      f"envelope before the last {fitted}: {MIN_CYCLES} needed after it")
        else:
            reason = (f"{n} cycles at {frequency:.3g} Hz, envelope {label} ({100 * decay:.2g} %/cycle "
                      "now): cannot tell a limit cycle from rest yet")
    needed = 0.0
    if word == "undecided" and estimate_time:
        if since > period:
            needed = max(REST_PERIODS * period - since, 0.0)
        else:
            more = needed_cycles(s[first:], amplitude[first:], rest_n, judgement)
            needed = max(float(part.end[-1]) + more * period - float(t[-1]), 0.0)
    elif word == "undecided":
        needed = math.nan
    return Verdict(word, reason, secondary_frequency=None, needed_time=needed, leaning=leaning, **common)


__all__ = ["LEAVING_PERIODS", "MIN_RETURNS", "SELF_OSCILLATING", "SETTLED", "Verdict", "verdict", "REST_FRACTION",
           "WORDS"]
