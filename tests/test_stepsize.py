"""The step-size controller (ngslce.stepsize) against its formulas, worked out by hand here.

e ~ C dt^3, so the elementary controller's factor is 0.9 e^(-1/3); Gustafsson's PI controller's is
0.9 e_n^(-0.7/3) e_(n-1)^(0.4/3) (Hairer & Wanner II, §IV.2). The expected factors below are those
formulas evaluated for errors chosen to give round factors.
"""

import pytest

from ngslce.stepsize import StepController


def test_after_a_rejection_the_elementary_controller_with_its_margin_and_floor():
    c = StepController()
    assert c.after_rejection(1.0, 8.0) == pytest.approx(0.7 * 8.0 ** (-1 / 3))  # 0.35
    assert c.after_rejection(1.0, 1e6) == pytest.approx(0.2)  # never below a fifth


def test_first_acceptance_grows_by_the_elementary_factor_and_at_most_twice():
    c = StepController()
    error = (0.9 / 1.6) ** 3  # factor 1.6
    assert c.after_acceptance(2.0, error, None, rejected=False) == pytest.approx(3.2)
    assert c.after_acceptance(2.0, 0.0, None, rejected=False) == pytest.approx(4.0)
    assert c.after_acceptance(2.0, 1e-9, None, rejected=False) == pytest.approx(4.0)


def test_pi_controller_weighs_the_previous_error():
    c = StepController()
    e, previous = 0.1, 0.5
    factor = 0.9 * e ** (-0.7 / 3) * previous ** (0.4 / 3)  # 1.359
    assert c.after_acceptance(1.0, e, previous, rejected=False) == pytest.approx(factor)


def test_dead_band_keeps_dt_and_min_growth_widens_it():
    error = (0.9 / 1.4) ** 3  # factor 1.4
    assert StepController().after_acceptance(1.0, error, None, rejected=False) == pytest.approx(1.4)
    assert StepController(min_growth=1.5).after_acceptance(1.0, error, None, rejected=False) == 1.0
    assert StepController(min_growth=1.0).after_acceptance(1.0, (0.9 / 1.05) ** 3, None, rejected=False) \
        == pytest.approx(1.05)
    # a shrink by less than 0.8 is made, one by 0.85 is not, whatever min_growth is
    assert StepController(min_growth=1.5).after_acceptance(1.0, (0.9 / 0.85) ** 3, None, rejected=False) == 1.0
    assert StepController().after_acceptance(1.0, (0.9 / 0.7) ** 3, None, rejected=False) == pytest.approx(0.7)


def test_no_growth_right_after_a_rejection():
    assert StepController().after_acceptance(1.0, 1e-3, None, rejected=True) == 1.0


@pytest.mark.parametrize("bad", [0.99, 2.5])
def test_min_growth_out_of_range_is_refused(bad):
    with pytest.raises(ValueError, match="min_growth"):
        StepController(min_growth=bad)


def test_ladder_rounds_changed_sizes_down_to_its_rungs():
    # n = 4 per doubling, rung 0 at 1: the rungs are 2^(k/4); 1.4 lies between 2^(2/4) = 1.414 and
    # 2^(1/4) = 1.189, 0.7 between 2^(-2/4) = 0.707 and 2^(-3/4) = 0.595
    c = StepController(ladder=4)
    assert c.on_ladder(1.4) == pytest.approx(2 ** 0.25)
    assert c.on_ladder(0.7) == pytest.approx(2 ** -0.75)
    assert c.on_ladder(2 ** 1.5) == 2 ** 1.5  # a rung stays itself
    assert c.on_ladder(c.on_ladder(0.3)) == c.on_ladder(0.3)
    # a growth by 1.4 from rung 0 ends one rung up; a dead-band factor leaves dt alone, off the ladder too
    assert c.after_acceptance(1.0, (0.9 / 1.4) ** 3, None, rejected=False) == pytest.approx(2 ** 0.25)
    assert c.after_acceptance(0.3, (0.9 / 1.1) ** 3, None, rejected=False) == 0.3
    # a retry after a rejection: the elementary size (0.35), rounded down to 2^(-7/4) = 0.297
    assert c.after_rejection(1.0, 8.0) == pytest.approx(2 ** -1.75)
    # the rung 0 sits at ``unit``: halving a rung is a rung
    assert StepController(ladder=4, unit=0.01).on_ladder(0.005) == pytest.approx(0.005)
    assert StepController().on_ladder(0.7) == 0.7  # no ladder


def test_negative_ladder_is_refused():
    with pytest.raises(ValueError, match="ladder"):
        StepController(ladder=-1)
