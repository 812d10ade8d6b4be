"""Verdicts on synthetic tip records whose fate is known by construction (ngslce.verdict, numpy only).

Records are y(t) = -4 mm + A(t) sin(2 pi f t) at 400 samples/s (73 per period at 5.5 Hz), on the
paper's 6 mm beam: the rest amplitude is 0.5 % of it, 30 um. The envelopes A(t) are written per cycle
k = f t, so "r per cycle" below is the construction's own ratio.
"""

import math

import numpy as np
import pytest

from ngslce.verdict import REST_FRACTION, verdict

L = 6e-3  # m
F = 5.5  # Hz, the issue's 0.182 s period
P = 1 / F


def record(envelope, duration, f=F, rate=400.0):
    t = np.arange(0.0, duration, 1 / rate)
    return t, -4e-3 + envelope(t * f) * np.sin(2 * np.pi * f * t)


def first_decided(envelope, start, stop):
    """The shortest record of the same generator whose verdict is decided (bisection to 1/4 period).

    This is the ground truth an "undecided" verdict's needed time predicts: what running the same
    (synthetic) run longer shows.
    """
    lo, hi = start, stop
    assert verdict(*record(envelope, hi), length=L, estimate_time=False).decided
    while hi - lo > P / 4:
        mid = 0.5 * (lo + hi)
        if verdict(*record(envelope, mid), length=L, estimate_time=False).decided:
            hi = mid
        else:
            lo = mid
    return hi


def test_decay_to_rest_is_static_before_it_gets_there():
    # 30 % lost per cycle from 2 mm: at 1.5 s (8 cycles) the tip still swings 0.11 mm, four times the
    # rest amplitude, but a geometric decay to zero is all the envelope can be.
    v = verdict(*record(lambda k: 2e-3 * 0.7 ** k, 1.5), length=L)
    assert v.word == "static" and v.needed_time == 0
    assert v.amplitude > 3 * REST_FRACTION * L  # decided from the envelope, not from rest
    assert v.envelope == "decaying to rest"
    assert v.decay_per_cycle == pytest.approx(-math.log(0.7), rel=0.02)  # exact envelope: ~1e-4 seen
    # the same run, longer: the beam is at rest for >= 3 periods, a regime of its own
    later = verdict(*record(lambda k: 2e-3 * 0.7 ** k, 3.0), length=L)
    assert later.word == "static" and [r.kind for r in later.regimes] == ["cycles", "rest"]


@pytest.mark.parametrize("b", [1.0e-3, -1.2e-3])
def test_convergence_to_a_limit_cycle_from_above_and_below(b):
    # A_k = 1.5 mm + B 0.74^k: 16 cycles in 3 s, the transient down to B 0.74^16 = 8e-3 B by the end
    v = verdict(*record(lambda k: 1.5e-3 + b * 0.74 ** k, 3.0), length=L)
    assert v.word == "oscillating" and v.needed_time == 0
    assert v.frequency == pytest.approx(F, rel=1e-3)  # a steady sine: analysis's 0.1 % target
    assert v.envelope.startswith("limit cycle")
    # per-cycle amplitudes carry the mixing of neighbouring cycles' envelopes (~0.2 %) and the fit's
    # floor of 0.5 % per cycle: 1 % on the limit, and the reported 1-sigma within a few times 0.5 %
    assert v.a_inf == pytest.approx(1.5e-3, rel=1e-2)
    assert 0 < v.a_inf_sigma < 0.02 * v.a_inf


def test_growing_oscillation_is_oscillating():
    # 15 % more per cycle from 0.2 mm: rest is excluded (the envelope grows), its end is not in sight
    v = verdict(*record(lambda k: 2e-4 * 1.15 ** k, 2.0), length=L)
    assert v.word == "oscillating" and v.envelope == "growing"
    assert v.decay_per_cycle == pytest.approx(-math.log(1.15), rel=0.02)  # exact envelope: ~1e-4 seen
    assert math.isnan(v.a_inf)


def test_cycles_that_stop_then_rest_are_split_and_static():
    # 2 mm cycles until 1.2 s, then gone within ~0.1 s; 1.3 s of rest follow
    v = verdict(*record(lambda k: np.where(k < 1.2 * F, 2e-3, 2e-3 * np.exp(-(k / F - 1.2) * 40)), 2.5),
                length=L)
    assert v.word == "static"
    assert [r.kind for r in v.regimes] == ["cycles", "rest"]
    cycling = v.regimes[0]
    # whole max-to-max cycles from the first maximum (t = P/4) to before 1.2 s: 6
    assert cycling.cycles == 6 and cycling.frequency == pytest.approx(F, rel=1e-3)
    assert cycling.amplitude == pytest.approx(2e-3, rel=1e-3)


def test_rest_then_chatter_is_judged_on_the_chatter():
    # the beam bends to 5 mm without swinging, then chatters at 60 Hz, 0.3 mm (the edge chatter)
    t = np.arange(0.0, 2.5, 1e-3)
    y = -5e-3 * (1 - np.exp(-t / 0.1)) + np.where(t < 0.8, 0.0, 0.3e-3 * np.sin(2 * np.pi * 60 * (t - 0.8)))
    v = verdict(t, y, length=L)
    assert v.word == "oscillating"
    assert [r.kind for r in v.regimes] == ["rest", "cycles"]
    assert v.frequency == pytest.approx(60.0, rel=1e-3)
    assert v.amplitude == pytest.approx(0.3e-3, rel=1e-2)


def test_a_slow_large_swing_among_fast_small_ones_is_motion_not_rest():
    # fast 0.3 mm cycles at 28 Hz, then one slow 1.5 mm swing at 10 Hz with 30 Hz wiggles of 0.15 mm
    # riding on it (the demo's record on the fixed Stokes model): the thinning leaves the slow swing
    # one long cycle, over 3 fast periods, but the beam moves through all of it
    t = np.arange(0.0, 0.6, 2.5e-4)
    fast = 0.3e-3 * np.sin(2 * np.pi * 28 * t)
    slow = -1.5e-3 * np.sin(np.pi * 10 * (t - 0.45)) ** 2 + 0.15e-3 * np.sin(2 * np.pi * 30 * t)
    y = -5e-3 + np.where(t < 0.45, fast, slow)
    v = verdict(t, y, length=L)
    assert "rest" not in [r.kind for r in v.regimes]
    assert v.word != "static"


def test_a_still_pause_between_cycles_is_rest():
    # 2 mm cycles at 5.5 Hz, a 0.8 s pause at rest (envelope down to nothing and back), then cycles
    # again: the pause is a regime of rest between two of cycles
    def envelope(k):
        s = k / F
        return 2e-3 * np.where((s > 1.0) & (s < 1.8), 0.0, 1.0)

    v = verdict(*record(envelope, 3.0), length=L)
    assert [r.kind for r in v.regimes] == ["cycles", "rest", "cycles"]
    rest = v.regimes[1]
    assert rest.t_start < 1.0 + P and rest.t_end > 1.8 - P


def test_shadowed_cycles_then_unshadowed_ones_are_two_regimes():
    # the same 5.5 Hz swing, shadowed (power to 0 near each minimum) until 1.1 s, then no longer
    t, y = record(lambda k: 2e-3 + 0 * k, 2.5)
    phase = np.sin(2 * np.pi * F * t)
    power = np.where((phase < -0.9) & (t < 1.1), 0.0, 225.0)
    v = verdict(t, y, length=L, power=power)
    assert [r.kind for r in v.regimes] == ["cycles", "cycles"]
    assert v.regimes[0].shadowed == v.regimes[0].cycles and v.regimes[1].shadowed == 0
    assert v.word == "oscillating"


def test_two_coexisting_frequencies_are_complex():
    # 5.5 Hz and a 0.3 amplitude tone at 3.37 x 5.5 = 18.5 Hz: no harmonic, both steady
    t = np.arange(0.0, 2.5, 1e-3)
    y = -4e-3 + 1e-3 * np.sin(2 * np.pi * F * t) + 0.3e-3 * np.sin(2 * np.pi * 3.37 * F * t + 1)
    v = verdict(t, y, length=L)
    assert v.word == "complex"
    assert v.frequency == pytest.approx(F, rel=1e-3)  # both tones resolved: analysis's 0.1 % target
    assert v.secondary_frequency == pytest.approx(3.37 * F, rel=1e-3)


def test_a_second_line_is_reported_with_its_share_per_half():
    # 88 Hz and a non-harmonic 31.6 Hz line (the ratio of the chatter's lines) whose amplitude is 12 %
    # of the first over the first second and 6 % over the next: the shares per half are the
    # construction's, the whole regime's lies between (a Hann-windowed peak's amplitude is exact to
    # ~1 % for a tone well inside a window of 30+ periods: 3 % relative tolerance, plus leakage
    # from the step between the halves, hence 0.01 absolute)
    f1, f2 = 88.0, 31.6
    t = np.arange(0.0, 2.0, 1 / 4000)
    share = np.where(t < 1.0, 0.12, 0.06)
    y = -4e-3 + 0.25e-3 * (np.sin(2 * np.pi * f1 * t) + share * np.sin(2 * np.pi * f2 * t + 0.4))
    v = verdict(t, y, length=L)
    assert v.second_line == pytest.approx(f2, rel=5e-3)
    whole, first, second = v.second_line_shares
    assert first == pytest.approx(0.12, abs=0.01) and second == pytest.approx(0.06, abs=0.01)
    assert second < whole < first
    assert v.word == "oscillating" if whole < 0.1 else v.word == "complex"
    row = v.as_row()
    assert row["second_line_share_min"] == min(v.second_line_shares)
    # one steady line: no second line at all
    plain = verdict(t, -4e-3 + 0.25e-3 * np.sin(2 * np.pi * f1 * t), length=L)
    assert plain.second_line is None and plain.second_line_shares == () and math.isnan(plain.as_row()["second_line_hz"])


def test_a_regime_the_record_is_leaving_is_undecided():
    # a steady 88 Hz chatter of 0.25 mm whose mean starts to run away 40 ms before the record ends
    # (by 0.8 mm, as the fine near-threshold run's at 1.96-2.0 s): its mean over the last 3 periods
    # lies 0.46 mm from the regime's, more than the swing
    t = np.arange(0.0, 1.0, 1 / 4000)
    drift = np.where(t > 0.96, 20e-3 * (t - 0.96), 0.0)  # m/s: 0.8 mm over the last 40 ms
    chatter = 0.25e-3 * np.sin(2 * np.pi * 88.0 * t)
    v = verdict(t, -4e-3 + chatter + drift, length=L)
    assert v.word == "undecided" and v.reason.startswith("leaving its regime")
    assert v.needed_time == pytest.approx(6 / 88.0, rel=0.05)  # MIN_CYCLES of the only regime's period
    # the same record without the runaway is a decided limit cycle; so is one whose mean moves by
    # less than the swing
    assert verdict(t, -4e-3 + chatter, length=L).word == "oscillating"
    assert verdict(t, -4e-3 + chatter + 0.2 * drift, length=L).word == "oscillating"


def test_too_short_record_is_undecided_with_the_time_for_enough_cycles():
    v = verdict(*record(lambda k: 1e-3 + 0 * k, 0.3), length=L)
    assert v.word == "undecided" and v.cycles == 1
    # By construction: cycles run between maxima, the first at P/4; a verdict needs 6 cycles, i.e. the
    # 7th maximum at P/4 + 6 P = 1.136 s (plus the few ms until its dead band confirms it).
    expected = P / 4 + 6 * P - 0.3
    assert expected / 2 <= v.needed_time <= 2 * expected
    truth = first_decided(lambda k: 1e-3 + 0 * k, 0.3, 3.0) - 0.3
    assert truth / 2 <= v.needed_time <= 2 * truth


@pytest.mark.parametrize("envelope, lean", [
    (lambda k: 0.5e-3 + 1.5e-3 * 0.95 ** k, "oscillating"),  # slow approach to a 0.5 mm limit cycle
    (lambda k: 2e-3 * 0.97 ** k, "static"),  # slow exponential decay to rest, 3 %/cycle
])
def test_borderline_records_are_undecided_with_the_time_needed(envelope, lean):
    # Over 2 s (10 cycles) both lose ~3 %/cycle: a limit cycle and rest both fit. The time to decide
    # is the construction's: the same generator run until its verdict is decided (first_decided).
    # Factor 2 is the brief's tolerance; the estimate continues the best fit, which here is the true
    # envelope, so it is observed within ~10 %.
    v = verdict(*record(envelope, 2.0), length=L)
    assert v.word == "undecided" and v.leaning == lean
    assert v.cycles == 10 and v.frequency == pytest.approx(F, rel=1e-3)
    truth = first_decided(envelope, 2.0, 2.0 + 3 * v.needed_time) - 2.0
    assert truth / 2 <= v.needed_time <= 2 * truth
    assert verdict(*record(envelope, 2.0 + truth + P), length=L, estimate_time=False).word == lean


def test_issue_17_example_is_not_static():
    """The issue's run: shadowed every cycle, 0.182 s period, peak-to-peak 6.25 ... 3.59 mm."""
    ptp = np.array([6.25, 5.01, 4.33, 4.13, 3.99, 3.89, 3.81, 3.73, 3.66, 3.59]) * 1e-3
    period, start = 0.182, 0.1
    t = np.arange(0.0, 2.0, 1e-3)
    phase = 2 * np.pi * (t - start) / period
    minima = start + period * (np.arange(ptp.size) + 0.75)  # where sin(phase) = -1
    amplitude = np.interp(t, minima, ptp / 2)  # constant beyond the first and last cycle
    y = -4e-3 + np.where(t > start, amplitude * np.sin(phase), 0.0)
    power = np.where((np.sin(phase) < -0.8) & (t > start), 0.0, 225.0)  # shadowed near each minimum
    v = verdict(t, y, length=L, power=power)
    assert v.word != "static"
    # what the issue calls the honest verdict: oscillating at 5.5 Hz, decaying ~2 %/cycle, undecided
    assert v.word == "undecided" and 0 < v.needed_time < math.inf
    assert v.frequency == pytest.approx(1 / period, rel=1e-2)
    assert v.decay_per_cycle == pytest.approx(0.02, abs=0.005)  # 3.66 -> 3.59: 1.9 %
    assert v.cycles == 10 and v.regimes[-1].shadowed == 10


#: the regime map's 10 mm beam at 18,000 mW/cm^2 (default level, paper-calibrated law, 2 s): its six
#: cycles, shadowed in each, as the verdict found them (m; middles and periods in s). The first is the
#: release from the initial bend, 16 % above the second and 35 % longer.
RELEASE_AMPLITUDES = np.array([4.0302, 3.3798, 3.2938, 3.2229, 3.1675, 3.1426]) * 1e-3
RELEASE_MIDDLES = np.array([0.4112, 0.7087, 0.9996, 1.2883, 1.5751, 1.8618])
RELEASE_PERIODS = np.array([0.3865, 0.2854, 0.2910, 0.2875, 0.2863, 0.2864])


def test_a_release_then_slowing_decay_is_not_static():
    """After its release the envelope loses 2.5, 2.2, 1.7, 0.8 % per cycle: a limit cycle near 3.1 mm
    or a slow decay, five cycles cannot tell. Only the two-rate family fits all six (the single-transient
    ones are 15-20 chi^2 worse), and its decay after the transient is one constant rate, so it
    rejected a limit cycle: the map called this "static". envelope.fit_window leaves the release out."""
    from ngslce.envelope import fit_window

    # the record rebuilt from its turning points, half-cosines between them: every maximum at the
    # same height, each minimum twice its cycle's amplitude below, at the cycle's middle (cycles run
    # from maximum to maximum, the first -- the release -- the longest)
    top = -1e-3
    maxima = np.r_[0.1736, 0.5601 + np.cumsum(np.r_[0.0, RELEASE_PERIODS[1:]])]
    times = np.r_[0.0, np.ravel(np.column_stack([maxima[:-1], RELEASE_MIDDLES])), maxima[-1], 2.1]
    levels = np.r_[top - 2e-3, np.ravel(np.column_stack([np.full(6, top), top - 2 * RELEASE_AMPLITUDES])),
                   top, top - 2e-3]
    t = np.arange(0.0, 2.1, 1e-3)
    k = np.clip(np.searchsorted(times, t, side="right") - 1, 0, times.size - 2)
    u = (t - times[k]) / (times[k + 1] - times[k])
    y = levels[k] + (levels[k + 1] - levels[k]) * 0.5 * (1 - np.cos(np.pi * u))
    v = verdict(t, y, length=10e-3)
    # exact by construction but for the parabolas through sampled turning points (1 ms samples)
    assert v.cycles == 6 and v.amplitudes == pytest.approx(RELEASE_AMPLITUDES, rel=1e-3)
    # which way it leans is a tie here (chi^2 excesses 0.1 and 0 on the map run): not asserted
    assert v.word == "undecided" and "6 needed after it" in v.reason and 0 < v.needed_time < math.inf
    period = float(np.mean(RELEASE_PERIODS))
    s = (RELEASE_MIDDLES - RELEASE_MIDDLES[-1]) / period
    assert fit_window(s, RELEASE_AMPLITUDES / np.median(RELEASE_AMPLITUDES)) == 1


def test_at_rest_and_moving_without_cycles():
    t = np.linspace(0.0, 1.0, 500)
    still = verdict(t, np.full_like(t, -2e-3), length=L)
    assert still.word == "static" and still.cycles == 0
    # bending steadily, not one cycle: nothing to measure time by, the record's length again is asked
    bending = verdict(t, -5e-3 * t, length=L)
    assert bending.word == "undecided" and bending.needed_time == pytest.approx(1.0)


def test_row_is_flat_plain_values():
    row = verdict(*record(lambda k: 1.5e-3 + 1e-3 * 0.74 ** k, 3.0), length=L).as_row()
    for key in ("verdict", "frequency_hz", "amplitude_mm", "cycles", "a_inf_mm", "decay_per_cycle",
                "needed_time_s"):
        assert key in row
    assert all(isinstance(value, (str, int, float)) for value in row.values())
    assert row["verdict"] == "oscillating" and row["a_inf_mm"] == pytest.approx(1.5, rel=1e-2)


def test_bad_input():
    t, y = record(lambda k: 1e-3 + 0 * k, 1.0)
    with pytest.raises(ValueError, match="^length"):
        verdict(t, y, length=0.0)
    with pytest.raises(ValueError, match="^power"):
        verdict(t, y, length=L, power=np.ones(3))


#: a limit cycle that looked like rest (the near-threshold convergence run on the default mesh at
#: tolerance 5e-4, its last 60 cycles of 0.245 mm at 88 Hz): normalised amplitudes, cycle times
#: (periods) and the normalised rest amplitude, as the verdict fits them
LIMIT_CYCLE_AMPLITUDES = np.array([
    1.0589068834969355, 1.0344340237940188, 1.0102903328506878, 1.03989413482952, 1.0049255653484164,
    1.0004544422487884, 1.0243117042658314, 0.9849629578737534, 0.9982056282073127, 1.0103109091130347,
    0.9733314622087548, 1.0, 0.9978883612500534, 0.969385442977297, 1.0048021687384592, 0.9876981521289484,
    0.9734155553621368, 1.0095861761837144, 0.9794918205584131, 0.9829367763873438, 1.0116331091861948,
    0.9738631227793744, 0.9947154273878112, 1.0085544914804674, 0.9716809409882906, 1.006353704263456,
    1.0013961529553426, 0.9728724801948863, 1.014656686113625, 0.9905708924565645, 0.9779043558330278,
    1.0181724460590935, 0.9788600076462463, 0.9869352756519909, 1.016278738774966, 0.9684351176841043,
    0.9984250525334022, 1.0082328858786438, 0.9636704501183991, 1.009743429167646, 0.9959639615420035,
    0.9652825162361107, 1.0183480386906605, 0.9802872823310915, 0.9721951586288629, 1.0203702726530737,
    0.9636930983462343, 0.9844842390600581, 1.0151662511830633, 0.9522059847929704, 1.0000851050705997,
    1.0030629565965217, 0.9481890812688849, 1.014810774374559, 0.9840623260370557, 0.9527448377066055,
    1.02458018957539, 0.961239116006985, 0.9657123510038002, 1.0250067663000315])
LIMIT_CYCLE_TIMES = np.array([
    -58.91597835594476, -57.92256154132672, -56.9206689125822, -55.923786836659765, -54.9295031613558,
    -53.92630314560419, -52.930811221113395, -51.934224449347134, -50.9310370382104, -49.93672001828483,
    -48.93751893040266, -47.93523667090045, -46.9422361971819, -45.94159720486737, -44.941677591185474,
    -43.94769744828974, -42.94539148345189, -41.94856338766659, -40.95354072593369, -39.9504218512153,
    -38.955521843064645, -37.958062527687225, -36.95522718767764, -35.961884783228044, -34.961822969401084,
    -33.959617905444745, -32.96697005693476, -31.96405044608135, -30.964286137473184, -29.97061418868594,
    -28.966588874010093, -27.97024787127678, -26.974472119946068, -25.968664473443198, -24.974756060792945,
    -23.975952038319374, -22.972358164196777, -21.97995761586744, -20.978674349105333, -19.976570549695015,
    -18.984267814467977, -17.98022201596791, -16.98081236381944, -15.987844036682114, -14.98150857959785,
    -13.986143384562784, -12.990585269069896, -11.984218346487788, -10.991996348599383, -9.993023624797292,
    -8.98710238379788, -7.996924023985086, -6.992722175248092, -5.990481377115231, -5.000641192550824,
    -3.9929191411777265, -2.9950939811041173, -2.0028545090853545, -0.993106627050878, 0.0])
LIMIT_CYCLE_REST = 0.12070970538170499


def test_a_constrained_fit_is_never_better_than_the_free_one():
    """A least chi^2 under constraints cannot lie below the unconstrained one, so the excess of "rest"
    and "sustained" over the best fit is >= 0. On this record the Lagrange step of a nearly singular
    face once returned a cost of -1.6e20, and 60 steady cycles at 8x the rest amplitude (within 6 % of
    their median) were judged "cannot tell from rest"."""
    from ngslce.envelope import judge

    j = judge(LIMIT_CYCLE_TIMES, LIMIT_CYCLE_AMPLITUDES, LIMIT_CYCLE_REST)
    assert j.against_rest >= 0 and j.against_sustained >= 0
    assert j.word == "oscillating"


def test_large_cycles_after_the_release():
    """The large cycles after a release (the first cycle), in a row and of one motion; a small cycle
    among them, a fast one (34 ms among ~90 ms) or too few leave none."""
    import dataclasses

    from ngslce.cycles import Cycles, large_cycles_after

    def cycles(amplitudes):
        n = len(amplitudes)
        start = 0.1 * np.arange(n)
        return Cycles(start, start + 0.1, start + 0.05, np.array(amplitudes, float), np.ones(n, bool),
                      np.empty(0), np.empty(0), np.zeros(n))

    measured = large_cycles_after(cycles([2.8, 1.4, 1.3, 1.2, 1.1, 0.3]), 0, 3)
    assert list(measured.amplitude) == [1.4, 1.3, 1.2]  # not the release's 2.8
    assert large_cycles_after(cycles([2.8, 1.4, 0.3, 1.2, 1.1]), 0, 3) is None  # not in a row
    assert large_cycles_after(cycles([2.8, 1.4, 1.3]), 0, 3) is None  # two after the release
    fast = cycles([2.8, 1.4, 1.3, 0.8])
    fast = dataclasses.replace(fast, end=fast.start + np.array([0.1, 0.09, 0.09, 0.034]))
    assert large_cycles_after(fast, 0, 3) is None
    assert list(large_cycles_after(cycles([0.1, 2.8, 1.4, 1.3, 1.2]), 1, 3).amplitude) == [1.4, 1.3, 1.2]
