"""The word "intermittent" on synthetic records that alternate between motions by construction.

A record is a chain of spells, each a whole number of sine cycles at its own frequency and amplitude
around -4 mm (so spells join without a jump), sampled at 2 kHz (50 per period at 40 Hz), on the
paper's 6 mm beam: its rest amplitude is 30 um, every spell here swings at least 10x that.
"""

import numpy as np
import pytest

from ngslce.cycles import motion_families, returns
from ngslce.verdict import MIN_RETURNS, SELF_OSCILLATING, WORDS, verdict

L = 6e-3  # m
SWING = (8.0, 3, 1.5e-3)  # Hz, cycles, m: a large slow swing through the shadow (the Fig. 5 family's)
CHATTER = (40.0, 8, 0.3e-3)  # a small fast motion at the shadow's edge, five times faster


def spells(*parts, rate=2000.0):
    """t, y of the spells ``(frequency, cycles, amplitude)`` one after the other."""
    ts, ys, t0 = [], [], 0.0
    for f, n, a in parts:
        t = np.arange(0.0, n / f, 1 / rate)
        ts.append(t0 + t)
        ys.append(-4e-3 + a * np.sin(2 * np.pi * f * t))
        t0 += n / f
    return np.concatenate(ts), np.concatenate(ys)


def test_returning_twice_to_each_motion_is_intermittent():
    v = verdict(*spells(SWING, CHATTER, SWING, CHATTER, SWING, CHATTER), length=L)
    assert v.word == "intermittent" and v.decided and v.needed_time == 0
    # the swings hold 1.125 s of the record, the chatter 0.6 s: the swing is the first frequency. A
    # regime's frequency is 1 / its median period, whose turning points are refined to ~1e-3 of a period
    assert v.frequency == pytest.approx(SWING[0], rel=0.01)
    assert v.secondary_frequency == pytest.approx(CHATTER[0], rel=0.01)
    # the latest swing spell's: a regime's amplitude is the mean of its last 3 cycles, (max + max) / 2 -
    # min over 2, and its last cycle closes on the chatter's first maximum: (1.5 + 1.5 + (0.9 + 1.5) / 2)
    # / 3 = 1.4 mm (turning points refined to well under 1 %)
    assert v.amplitude == pytest.approx(1.4e-3, rel=0.01)
    assert "intermittent" in WORDS and "intermittent" in SELF_OSCILLATING
    # its last spell, 8 chatter cycles of one amplitude, is a limit cycle on its own; no longer than the
    # chatter spells before it (SETTLED), it may end as they did: the record's word replaces its own
    assert "its last spell alone: oscillating" in v.reason and v.as_row()["verdict"] == "intermittent"


def test_a_last_spell_that_decays_to_rest_keeps_its_word():
    # A B A B, the last chatter losing 30 % per cycle: the envelope shows it ending at rest, and an
    # intermittent word (self-oscillating, a threshold's upper side) would claim more than the record
    t, y = spells(SWING, CHATTER, SWING)
    t2 = np.arange(0.0, 12 / 40.0, 1 / 2000.0)
    y2 = -4e-3 + 0.3e-3 * 0.7 ** (40.0 * t2) * np.sin(2 * np.pi * 40.0 * t2)
    v = verdict(np.concatenate([t, t[-1] + 1 / 2000.0 + t2]), np.concatenate([y, y2]), length=L)
    assert v.word == "static"


def test_one_return_is_not_yet_intermittent():
    # A B A: the motion came back once; the verdict stays on its last spell (3 cycles: undecided)
    v = verdict(*spells(SWING, CHATTER, SWING), length=L)
    assert MIN_RETURNS == 2 and v.word == "undecided"


def test_a_new_motion_at_the_end_is_judged_alone():
    # A B A B, then a third motion: what the beam does now is new, the history no evidence for it
    v = verdict(*spells(SWING, CHATTER, SWING, CHATTER, (20.0, 4, 0.8e-3)), length=L)
    assert v.word != "intermittent"


def test_a_last_spell_shown_to_be_a_limit_cycle_keeps_its_word():
    # after two returns the chatter settles: 60 cycles of one amplitude are a limit cycle on their own
    v = verdict(*spells(SWING, CHATTER, SWING, (40.0, 60, 0.3e-3)), length=L)
    assert v.word == "oscillating" and v.frequency == pytest.approx(40.0, rel=1e-3)


def test_motion_bands_merge_split_spells_and_count_returns():
    from ngslce.cycles import Regime

    def cycles(f):
        return Regime("cycles", 0.0, 1.0, 5, f, 1e-3, 0)

    rest = Regime("rest", 0.0, 1.0, 0, np.nan, 0.0, 0)
    # 40 and 45 Hz are one band (13 % apart), 29.7 another (a 35 % gap), 85 Hz a third
    labels = motion_families([cycles(40.0), cycles(85.0), cycles(45.0), rest, cycles(85.0), cycles(29.7)])
    assert labels == [2, 3, 2, 0, 3, 1]
    assert returns(labels) == 2  # back to band 1, then to band 2; rest is no motion to come back to
    assert returns([1, 1, 2, 2, 1]) == 1  # a shadow split within one band is no return
    assert returns([1, 0, 2, 0, 2]) == 0  # A, rest, B, rest, B: one change, and a pause in B
    # a band is at most PERIOD_JUMP wide from its slowest: a ladder of regimes does not chain into one
    assert motion_families([cycles(30.0), cycles(42.0), cycles(60.0), cycles(85.0)]) == [1, 2, 3, 4]
    # nor a dense one: 20 % steps from 10 Hz stay within PERIOD_JUMP of each band's slowest
    assert motion_families([cycles(10.0 * 1.2 ** k) for k in range(6)]) == [1, 1, 1, 2, 2, 2]
