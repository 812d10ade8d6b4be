r"""Step-size control: the next step from the local error estimates of the last two steps.

The error indicator e (<= 1: acceptable, :mod:`ngslce.transient`) behaves like C dt^k with k = 3 (the
difference between a second-order step and a second-order predictor). After an accepted step the
next size follows Gustafsson's PI controller (Hairer & Wanner, *Solving ODEs II*, §IV.2),

.. math::  dt_{n+1} = dt_n \, s \, e_n^{-\beta_1} e_{n-1}^{\beta_2},
           \qquad \beta_1 = 0.7/k, \quad \beta_2 = 0.4/k,

which reacts to the trend of the error and not only to its last value, so it grows less eagerly into a
rejection; after a rejection the plain controller :math:`dt\,s_r\,e^{-1/k}` with a larger margin. The
factor is held within [``SHRINK_MIN``, ``GROWTH_MAX``] and, after an accepted step, a change smaller
than the dead band is not made: the factorised Jacobian, built at one dt, stays usable.

A step size that does change is rounded down to a ladder of sizes, dt = 1 ms x 2^(k/n) for integer k
(``time.dt_ladder`` = n per doubling; 0: no ladder). Rounding down keeps the error within what the
controller asked for, and the step then moves among a few sizes: in a self-oscillating run it returns
to each every cycle, where a factorisation kept for that size (:mod:`ngslce.factorizations`) serves
again instead of a new one at a size never seen before.

Measured on the demo scene's first 0.2 s (35,000 mW/cm^2, quick mesh; 365 attempts): with the plain
controller (safety 0.9, growth up to 2x) 59 rejections, 30 of them in the smooth phase with errors of
1.02-1.8 right after a growth of dt, the rest where the shadow sweeps the clamp region.
"""

from __future__ import annotations

import math

#: order of the error indicator's leading term, e ~ C dt^k
ORDER = 3
#: safety factors after an accepted and after a rejected step (the error of oscillating fields is noisy)
SAFETY, REJECT_SAFETY = 0.9, 0.7
#: PI exponents (Gustafsson), in units of 1/ORDER
BETA_1, BETA_2 = 0.7 / ORDER, 0.4 / ORDER
#: limits of one change
GROWTH_MAX, SHRINK_MIN = 2.0, 0.2
#: after an accepted step, factors in (DEAD_BAND) leave dt as it is (the upper end: time.min_growth)
DEAD_BAND = (0.8, 1.25)
#: a size this fraction of a rung (in log2 dt, times n) below one counts as that rung: dt * factor
#: carries round-off, and a rung must round to itself
RUNG_SLACK = 1e-9


class StepController:
    """Proposes step sizes from error estimates (internal time units; dt in ms). It keeps no state
    between steps: the error of the previous accepted step is part of the integrator's history
    (:class:`ngslce.history.StepHistory`), so that checkpoints and remeshes carry it.

    Parameters
    ----------
    min_growth : float
        After an accepted step, a growth by less than this factor is not made (the upper end of the
        dead band; ``time.min_growth``).
    ladder : int
        Sizes per doubling of the ladder a changed dt is rounded down to (``time.dt_ladder``); 0: none.
    unit : float
        The ladder's rung k = 0, in internal time units (1 ms).
    """

    def __init__(self, min_growth: float = DEAD_BAND[1], ladder: int = 0, unit: float = 1.0):
        if not 1.0 <= min_growth <= GROWTH_MAX:
            raise ValueError(f"min_growth = {min_growth!r} must lie in [1, {GROWTH_MAX}]")
        if ladder < 0:
            raise ValueError(f"ladder = {ladder!r} must be >= 0")
        self.dead_band = (DEAD_BAND[0], min_growth)
        self.ladder, self.unit = ladder, unit

    def on_ladder(self, dt: float) -> float:
        """``dt`` rounded down to the ladder (unchanged without one)."""
        if self.ladder == 0:
            return dt
        rung = math.floor(self.ladder * math.log2(dt / self.unit) + RUNG_SLACK)
        return self.unit * 2.0 ** (rung / self.ladder)

    def after_rejection(self, dt: float, error: float) -> float:
        """The size to retry with after a step of ``dt`` had error ``error`` > 1."""
        return self.on_ladder(dt * max(SHRINK_MIN, REJECT_SAFETY * error ** (-1.0 / ORDER)))

    def after_acceptance(self, dt: float, error: float, previous_error: float | None, rejected: bool) -> float:
        """The next step after an accepted step of ``dt`` with error ``error`` (<= 1), the previous
        accepted step's error being ``previous_error``; no growth when this step needed a rejection."""
        if error <= 0.0:
            factor = GROWTH_MAX
        elif previous_error is None or previous_error <= 0.0:
            factor = SAFETY * error ** (-1.0 / ORDER)
        else:
            factor = SAFETY * error ** (-BETA_1) * previous_error ** BETA_2
        factor = min(GROWTH_MAX, max(SHRINK_MIN, factor))
        if rejected:
            factor = min(factor, 1.0)
        if self.dead_band[0] <= factor < self.dead_band[1]:
            return dt
        return self.on_ladder(dt * factor)
