r"""The envelope of a regime's per-cycle amplitudes: heading to rest, or sustained? (for ngslce.verdict)

numpy/scipy only. Amplitudes are normalised (A_k / a scale, dimensionless) and cycle times are in
periods, s_k = (t_k - t_last) / mean period, so every rate here is per cycle.

Families
    Three three- or four-parameter families describe how an envelope approaches its fate; each is
    linear in its other parameters once its rate rho is fixed, so rho is profiled on a grid and refined
    on a finer grid around the best.
      * "floquet": A = a + b (1 - exp(-rho s)) / rho (a the present value, b its slope; rho -> 0 a
        straight line). Near a hyperbolic limit cycle or rest point the envelope converges
        geometrically, A_k = A_inf + B r^k, from above or below; A_inf = 0 is exponential decay to
        rest, rho < 0 growth.
      * "landau": the same in 1 / A^2, which obeys a linear equation under the Stuart-Landau amplitude
        equation dA/dt = mu A - c A^3, valid near the onset of self-oscillation (a Hopf bifurcation),
        where the maps need decisions. At the onset (mu = 0) A ~ t^(-1/2) goes to rest ever more
        slowly: "decaying ~2 %/cycle, more slowly each cycle" can be that.
      * "two-rate": ln A = alpha - delta s + beta exp(-rho (s - s_0)), rho >= 1 / span: a slow
        exponential decay (delta) under a faster transient, e.g. the first swings' larger losses. Its
        decay also slows down each cycle, yet it goes to rest.
    Each ln A_k has the standard error ``AMPLITUDE_NOISE``, scaled by sqrt(chi^2 / dof) of the best
    fit when the scatter is larger (a real run's cycle-to-cycle variability).

Hypotheses
    "Rest": the envelope decays by at least ``MIN_DECAY`` per cycle, measured over the last half
    (``DECAY_SPAN``) of the fitted cycles, at least 3 (the data, not a kink at their end, must show
    it), and ends at or below the rest amplitude (floquet, landau; the two-rate family has its
    asymptotic decay delta >= MIN_DECAY). "Sustained" is all else: a limit cycle above rest, growth, or a decay too slow
    to matter. In every family both are linear constraints at fixed rho (the two-rate family keeps
    beta >= 0 throughout: its transient is an early excess), so the best chi^2 under each is a small
    quadratic program, solved by trying each set of active constraints. A hypothesis is rejected when, in
    every family, its best chi^2 exceeds the best fit's by more than ``DECISION_SIGMAS``^2 (scaled): a
    likelihood-ratio test at ~3 sigma that no family can explain the data under it.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

# Two runs of the same scene (J_o = 3.5e5, quick mesh) at time.tolerance 1e-3 and 2.5e-4 differ by
# 0.1-1 % (rms ~0.5 %) in the amplitudes of the same cycles: a cycle's amplitude is not known better
# than that, however smooth a record looks.
AMPLITUDE_NOISE = 5e-3
MIN_DECAY = 5e-3  # per cycle: slower decay halves the amplitude in > 140 cycles (25 s at 5.5 Hz,
# ten times the maps' 2-s runs): not "going to rest" on any time scale the maps or experiments see
DECAY_SPAN = 0.5  # of the fitted cycles, the last part over which "decaying" is measured (>= 3 cycles):
# the data must show the decay -- a drop confined to the last cycle or two costs a noisy record little
# however many cycles it has, one spread over half of them costs more with every cycle
DECISION_SIGMAS = 3.0  # likelihood-ratio test at ~3 sigma (chi^2 excess 9): wrong ~1 time in 400
MIN_CYCLES = 6  # up to 4 envelope parameters + 2 degrees of freedom for the scatter
MAX_RATE = 3.0  # per cycle: a faster transient is gone within a cycle
MAX_FIT_CYCLES = 60  # the most recent cycles fitted: ~10 s at 5.5 Hz, 4 e-folds of a 0.93-per-cycle
# transient; older cycles of a long regime cost time and tell little more about its fate
MAX_FORECAST_CYCLES = 2000  # beyond this the time needed is reported as inf: the envelope sits on the edge
REST_CYCLES = 3  # a forecast that falls below rest is decided after this many periods (cycles.REST_PERIODS)
MAX_GROWTH = 0.5  # per cycle, for rho < 0: a departure growing faster than e^0.5 = 1.6x per cycle puts
# all its change into the last cycle or two -- a change of regime, which the split into regimes sees
# once it shows, not an envelope; allowing it would let any record end in an unseen collapse
_SIGNED_RATES = np.r_[-np.geomspace(MAX_GROWTH, 1e-4, 40), 0.0, np.geomspace(1e-4, MAX_RATE, 60)]
_REFINE = 17  # rates between the best grid rate's neighbours, to refine its minimum
_FORECAST_POINTS = 60  # a long forecast is represented by this many weighted cycles (a smooth curve)
_FAMILIES = ("floquet", "landau", "two-rate")
_KEYS = ("chi2", "rest", "sustained")


def _least(h, hinv, x, q, constraints) -> tuple[np.ndarray, np.ndarray]:
    """Least chi^2 = q + (p - x)^T H (p - x) over {p : n . p <= c for every (n, c)}, per rate (rows).

    A convex quadratic's minimum over a polyhedron is the equality-constrained minimum on one of its
    faces: each subset of the constraints is made active in turn (Lagrange), and the least cost among
    the points that satisfy all the others wins. A void constraint (n = 0, 0 <= c) is never active.
    Returns the costs (R,) and the points (R, k).
    """
    best, point = np.full(q.shape, np.inf), np.full(x.shape, np.nan)
    for size in range(len(constraints) + 1):
        for active in itertools.combinations(constraints, size):
            if active:
                a = np.stack([n for n, _ in active], axis=1)  # (R, m, k)
                r = np.einsum("rmk,rk->rm", a, x) - np.stack([c for _, c in active], axis=1)
                m = np.einsum("rmk,rkl,rnl->rmn", a, hinv, a)
                ok = np.abs(np.linalg.det(m)) > 1e-200
                lam = np.linalg.solve(np.where(ok[:, None, None], m, np.eye(size)), r[..., None])[..., 0]
                p = x - np.einsum("rkl,rml,rm->rk", hinv, a, lam)
                # the cost of the point itself, not q + r . lam: with a nearly singular m the solve can
                # return a lam whose r . lam is hugely negative (measured: -1.6e20 for a limit cycle of
                # 60 cycles, which then looked like rest), while (p - x)^T H (p - x) >= 0 always
                d = p - x
                cost = np.where(ok, q + np.einsum("rk,rkl,rl->r", d, h, d), np.inf)
            else:
                p, cost = x, q
            for n, c in constraints:
                cost = np.where(np.einsum("rk,rk->r", n, p) - c <= 1e-9 * (1 + np.abs(c)), cost, np.inf)
            better = cost < best
            best, point = np.where(better, cost, best), np.where(better[:, None], p, point)
    return best, point


def _reverse(constraint):
    n, c = constraint
    return -n, -c


def _g(rates, s, log_big=None) -> tuple[np.ndarray, np.ndarray]:
    """g(s) = (1 - exp(-rho s)) / rho per rate (rows; s where rho = 0), divided by ``exp(log_big)``.

    g has the sign of s. It is evaluated through log|g| so that a fast transient over a long record
    (rho |s| beyond 700) does not overflow; ``log_big`` defaults to log max |g| over s, so that the
    column is O(1). Returns (g / big, log_big).
    """
    r, s = rates[:, None], np.asarray(s, dtype=float)[None, :]
    x = -r * s
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        log_e = np.where(x > 30, x + np.log1p(-np.exp(-np.where(x > 30, x, 30.0))),
                         np.log(np.abs(np.expm1(np.minimum(x, 30.0)))))
        log_g = np.where(r == 0, np.log(np.abs(s)), log_e - np.log(np.abs(np.where(r == 0, 1.0, r))))
    if log_big is None:
        log_big = np.max(np.where(np.isfinite(log_g), log_g, -np.inf), axis=1)
    return np.sign(s) * np.exp(log_g - log_big[:, None]), log_big


def _fit(family, rates, s, amplitude, weight, rest) -> dict:
    """Per rate: the family's fit as a quadratic in its linear parameters, its domain and "rest"."""
    r = rates[:, None]
    size = rates.size
    if family == "two-rate":  # ln A = alpha + gamma s + beta exp(-rho (s - s0)), gamma = -delta
        v, w = np.log(amplitude), weight / AMPLITUDE_NOISE ** 2
        cols = [np.ones((size, s.size)), np.broadcast_to(s, (size, s.size)), np.exp(-r * (s - s[0]))]
        # beta >= 0: the transient adds to the early amplitude (a faster initial drop); the hypothesis
        # "rest" is gamma <= -MIN_DECAY
        domain = [(np.broadcast_to([0.0, 0.0, -1.0], (size, 3)), np.zeros(size))]
        rest_if = [(np.broadcast_to([0.0, 1.0, 0.0], (size, 3)), np.full(size, -MIN_DECAY))]
    else:  # v = a + b g(s), g = (1 - exp(-rho s)) / rho, s <= 0 in the record (> 0 in a forecast)
        p = 1 if family == "floquet" else -2
        v = amplitude ** p
        w = weight / (abs(p) * AMPLITUDE_NOISE * v) ** 2  # relative error of A: |p| times that of v
        g, log_big = _g(rates, s)  # the column g / big, so that b = b' / big keeps it O(1)
        span = max(3.0, DECAY_SPAN * (s[-1] - s[0]))  # W, in cycles
        g_span = _g(rates, [-span], log_big)[0][:, 0]  # g(-W) / big
        with np.errstate(divide="ignore"):
            inv_rate = np.where(rates > 0, 1 / np.where(rates > 0, rates, 1.0), 0.0)
        big = np.exp(np.minimum(log_big, 700.0))  # only 1 / big is used, and it may vanish
        cols = [np.ones_like(g), g]
        sign = 1.0 if p > 0 else -1.0  # rest is A decreasing, 1/A^2 increasing
        # rest decays: A(-W) >= (1 + W m) A(0), i.e. sign (k v(0) - v(-W)) <= 0 with k = (1 + W m)^p,
        # v(0) = a, v(-W) = a + b g(-W); and ends below rest (rho > 0): sign (a + b / rho - rest^p) <= 0
        k = (1 + span * MIN_DECAY) ** p
        positive = rates > 0
        domain = []
        rest_if = [(sign * np.stack([np.full(size, k - 1), -g_span], 1), np.zeros(size)),
                   (sign * np.stack([positive * 1.0, positive * inv_rate / big], 1),
                    np.where(positive, sign * rest ** p, 1.0))]
    x = np.stack(cols, axis=1)  # (R, k, n)
    h = np.einsum("rin,n,rjn->rij", x, w, x)
    rhs = np.einsum("rin,n->ri", x, w * v)
    hinv = np.linalg.inv(h)
    free = np.einsum("rij,rj->ri", hinv, rhs)
    q = np.maximum(w @ (v * v) - np.einsum("ri,ri->r", free, rhs), 0.0)
    return {"h": h, "hinv": hinv, "free": free, "q": q, "domain": domain, "rest_if": rest_if}


def _profiles(family, keys, rates, s, amplitude, weight, rest) -> dict:
    """Least chi^2 and its point per rate: of the family ("chi2"), under "rest", under "sustained"."""
    f = _fit(family, rates, s, amplitude, weight, rest)
    args = f["h"], f["hinv"], f["free"], f["q"]
    out = {}
    for key in keys:
        if key == "chi2":
            out[key] = _least(*args, f["domain"])
        elif key == "rest":
            out[key] = _least(*args, f["domain"] + f["rest_if"])
        else:  # sustained: any one condition of rest reversed
            outs = [_least(*args, f["domain"] + [_reverse(c)]) for c in f["rest_if"]]
            pick = np.argmin(np.stack([o[0] for o in outs]), axis=0)
            out[key] = (np.choose(pick, [o[0] for o in outs]), np.choose(pick[:, None], [o[1] for o in outs]))
    return out


def _rates(family, s) -> np.ndarray:
    if family == "two-rate":
        return np.geomspace(1 / max(s[-1] - s[0], 1.0), MAX_RATE, 40)
    return _SIGNED_RATES


def _minima(family, keys, s, amplitude, weight, rest) -> dict:
    """Per key, (chi^2, rate) minimising its profile over the family's rates: the grid's best, then a
    grid of _REFINE points between its neighbours (one vectorised pass for all keys)."""
    rates = _rates(family, s)
    coarse = _profiles(family, keys, rates, s, amplitude, weight, rest)
    local = []
    for key in keys:
        i = int(np.argmin(coarse[key][0]))
        local.append(np.linspace(rates[max(i - 1, 0)], rates[min(i + 1, rates.size - 1)], _REFINE))
    fine_rates = np.concatenate(local)
    fine = _profiles(family, keys, fine_rates, s, amplitude, weight, rest)
    out = {}
    for key in keys:
        values, candidates = np.r_[coarse[key][0], fine[key][0]], np.r_[rates, fine_rates]
        i = int(np.argmin(values))
        finite = np.isfinite(values[i])
        out[key] = (float(values[i]), float(candidates[i])) if finite else (math.inf, math.nan)
    return out


def _minimum(family, key, s, amplitude, weight, rest) -> tuple[float, float]:
    return _minima(family, (key,), s, amplitude, weight, rest)[key]


@dataclass(frozen=True)
class Judgement:
    """Outcome of :func:`judge` on normalised amplitudes."""

    word: str  # "static" (rest), "oscillating" (sustained) or "undecided"
    against_rest: float  # least chi^2 excess, over the families, of "rest" over the best fit, scaled
    against_sustained: float  # same for "sustained"
    scale2: float  # chi^2 scale factor (>= 1)
    family: str  # of the best fit
    rate: float  # per cycle, of the best fit
    chi2: float  # of the best fit


def judge(s, amplitude, rest, weight=None, scale2: float | None = None) -> Judgement:
    """Rest or sustained, from normalised ``amplitude`` at cycle times ``s`` (periods).

    ``rest`` is the normalised rest amplitude; ``weight`` counts how many cycles each entry stands for
    (a thinned forecast); ``scale2`` fixes the chi^2 scale factor (a forecast carries the record's
    scatter, not its own).
    """
    s, amplitude = np.asarray(s, dtype=float), np.asarray(amplitude, dtype=float)
    weight = np.ones_like(s) if weight is None else np.asarray(weight, dtype=float)
    if s.size < 5:  # four parameters and a degree of freedom at least
        return Judgement("undecided", 0.0, 0.0, 1.0 if scale2 is None else scale2, "floquet", 0.0, 0.0)
    best = {f: _minima(f, _KEYS, s, amplitude, weight, rest) for f in _FAMILIES}
    family = min(_FAMILIES, key=lambda f: best[f]["chi2"][0])
    chi2, rate = best[family]["chi2"]
    dof = weight.sum() - 4
    if scale2 is None:
        scale2 = max(1.0, chi2 / dof) if dof > 0 else 1.0
    against = {k: (min(best[f][k][0] for f in _FAMILIES) - chi2) / scale2 for k in ("rest", "sustained")}
    word = "undecided"
    if weight.sum() >= MIN_CYCLES and against["rest"] > DECISION_SIGMAS ** 2:
        word = "oscillating"
    elif weight.sum() >= MIN_CYCLES and against["sustained"] > DECISION_SIGMAS ** 2:
        word = "static"
    return Judgement(word, against["rest"], against["sustained"], scale2, family, rate, chi2)


def fit_window(s, amplitude) -> int:
    """First of the cycles to fit: the last MIN_CYCLES and each earlier one consistent with them --
    or fewer, while a transient faster than any single-transient envelope is among them.

    The families hold asymptotically, and the first cycles of a regime often follow none of them: an
    earlier cycle is taken in while it raises the best chi^2 by no more than DECISION_SIGMAS^2 (scaled).
    Only the single-transient families (floquet, landau) choose: the two-rate one would take in a fast
    initial drop that only it can fit, and leave a limit cycle reached after such a drop no family.
    For the same reason the last MIN_CYCLES lose their oldest cycles (down to 5, which cannot decide)
    while only the two-rate family fits them: it cannot tell a limit cycle approached after the drop
    from a slow decay, as its decay after the transient is a constant rate -- six cycles of a 10 mm
    beam, the first (its release) 16 % above the second, then 2.5, 2.2, 1.7, 0.8 % less each cycle,
    were "static" by that family alone (single-transient fits 15-20 chi^2 worse).
    """
    s, amplitude = np.asarray(s, dtype=float), np.asarray(amplitude, dtype=float)
    n = s.size
    first = max(n - MIN_CYCLES, 0)
    if n - first < 5:
        return first

    def chi2(k, families=_FAMILIES[:2]):
        return min(_minimum(f, "chi2", s[k:], amplitude[k:], np.ones(n - k), 1.0)[0] for f in families)

    def worse_than_two_rate(k):
        two_rate = chi2(k, ("two-rate",))
        return chi2(k) - two_rate > DECISION_SIGMAS ** 2 * max(1.0, two_rate / (n - k - 4))

    dropped = False
    while n - first > 5 and worse_than_two_rate(first):
        first, dropped = first + 1, True
    if dropped:
        return first
    current = chi2(first)
    while first > max(n - MAX_FIT_CYCLES, 0):
        extended = chi2(first - 1)
        if extended - current > DECISION_SIGMAS ** 2 * max(1.0, current / (n - first - 4)):
            break
        first, current = first - 1, extended
    return first


def model(family, rate, s, amplitude, future) -> np.ndarray:
    """Normalised amplitudes at cycle times ``future`` of the best fit of ``family`` at ``rate``."""
    c = _profiles(family, ("chi2",), np.array([rate]), s, amplitude, np.ones_like(s), 1.0)["chi2"][1][0]
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        if family == "two-rate":
            return np.exp(np.minimum(c[0] + c[1] * future + c[2] * np.exp(-rate * (future - s[0])), 50.0))
        rates = np.array([rate])
        v = c[0] + c[1] * _g(rates, future, _g(rates, s)[1])[0][0]
        p = 1 if family == "floquet" else -2
        return np.where(v > 0, np.abs(v) ** (1 / p), np.inf if p < 0 else 0.0)


def describe(judgement: Judgement, s, amplitude, rest) -> tuple[str, float, float, float]:
    """Label, A_inf and its 1-sigma (normalised) and the present decay per cycle of the envelope.

    The label and the present decay, ln(A(-1) / A(0)) per cycle at the last cycle, are the best
    family's. The limit comes from the floquet family (asymptotically exact near a limit cycle), as
    what the envelope converges to if it converges: its best fit's a + b / rho for rho > 0, with the
    linear uncertainty combined with the spread of the limits over the rates (>= MIN_DECAY) within a
    scaled chi^2 of 1 (nan unless that fit converges above rest).
    """
    s, amplitude = np.asarray(s, dtype=float), np.asarray(amplitude, dtype=float)
    ahead = model(judgement.family, judgement.rate, s, amplitude, np.array([-1.0, 0.0]))
    decay = float(math.log(ahead[0] / ahead[1])) if np.all(np.isfinite(ahead) & (ahead > 0)) else math.nan
    chi2, rate = _minimum("floquet", "chi2", s, amplitude, np.ones_like(s), rest)
    # the spread is taken over transients that die within the horizon MIN_DECAY sets (slower ones
    # put their "limit" arbitrarily far: the envelope is then steady for any purpose here)
    rates = np.r_[rate, _SIGNED_RATES[_SIGNED_RATES >= MIN_DECAY]]
    f = _fit("floquet", rates, s, amplitude, np.ones_like(s), rest)
    with np.errstate(divide="ignore", invalid="ignore"):
        n = np.stack([np.ones(rates.size), np.exp(-_g(rates, s)[1]) / rates], 1)  # a + b / rho
        limits = np.einsum("ri,ri->r", n, f["free"])
        var = np.einsum("ri,rij,rj->r", n, f["hinv"], n) * judgement.scale2
    a_inf, sigma = math.nan, math.nan
    if rate > 0 and limits[0] > rest:
        near = f["q"][1:] <= chi2 + judgement.scale2
        spread = np.max(np.abs(limits[1:][near] - limits[0]), initial=0.0)
        a_inf, sigma = float(limits[0]), float(math.hypot(math.sqrt(var[0]), spread))
    if not np.isfinite(decay):
        return "", a_inf, sigma, decay
    converging = judgement.family != "two-rate" and judgement.rate > 0
    if converging and model(judgement.family, judgement.rate, s, amplitude, np.array([np.inf]))[0] > rest:
        label = "limit cycle " + ("reached" if abs(decay) < AMPLITUDE_NOISE else
                                  "from above" if decay > 0 else "from below")
    elif decay < -MIN_DECAY:
        label = "growing"
    elif decay < MIN_DECAY:
        label = "steady"
    else:
        label = "decaying to rest"
    return label, a_inf, sigma, decay


def needed_cycles(s, amplitude, rest, judgement: Judgement) -> float:
    """Fewest further cycles after which the record, continued by the best fit, is decided.

    With fewer than 5 cycles (too few to fit) the amplitude is continued as constant.
    """
    s, amplitude = np.asarray(s, dtype=float), np.asarray(amplitude, dtype=float)

    def future(n):
        ahead = s[-1] + np.arange(1.0, n + 1)
        if s.size < 5:
            return np.full(n, float(np.mean(amplitude)))
        return model(judgement.family, judgement.rate, s, amplitude, ahead)

    def decided(n):
        extra = future(n)
        below = np.flatnonzero(~(extra > rest))  # at rest from there on: the motion stops
        if below.size:
            return n >= below[0] + REST_CYCLES
        step = max(1, n // _FORECAST_POINTS)  # a smooth forecast needs no more points than this
        pick = np.arange(n - 1, -1, -step)[::-1]
        weight = np.r_[np.ones(s.size), np.diff(np.r_[-1, pick]).astype(float)]
        times = np.r_[s, s[-1] + pick + 1.0]
        extended = np.r_[amplitude, np.minimum(extra[pick], 1e6)]
        # the decision is taken at the end of the longer record, as it would be on a longer run
        return judge(times - times[-1], extended, rest, weight, judgement.scale2).word != "undecided"

    lo, hi = 0, 1
    while not decided(hi):
        lo, hi = hi, 2 * hi
        if hi > MAX_FORECAST_CYCLES:
            return math.inf
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (lo, mid) if decided(mid) else (mid, hi)
    return float(hi)
