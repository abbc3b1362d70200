"""Statistics over seeds as short pure functions on arrays (in the manner of rliable's
metrics.py). Seeds are the unit of replication; cells are independent samples.

Intervals hold their stated level (at least 93% for 95%) at 3 to 18 seeds, checked by Monte
Carlo in tests/plots/test_coverage.py (normal data; wins of 50 episodes, per-seed rate ~ Beta
with mean 0.7 or 0.93 and SD 0.06; 3/5/10/18 seeds; 3 and 5 vs 10; SD 1 vs 3):
    mean_ci, contrast_ci, diff_ci   t intervals, Welch-Satterthwaite df; Hsu's, min(n) - 1, when
                                    the counts weighed are HSU_RATIO apart (Welch: 92% at 3 vs 10)
    mean_ci(x, bounds=(lo, hi))     a bounded score (win rate): Wilson with the seeds' design effect
                                    and t(n - 1) (Korn & Graubard 1998; t: 89%); see _bounded_ci
    ratio_ci                        Fieller's interval, Welch df at the estimate (Hsu's as above)
    iqm_ci                          IQM -/+ t(h - 1) bootstrap SEs, h the seeds it keeps, n >=
                                    IQM_MIN_SEEDS (BCa, Yuen's winsorized SE: 70-92% with ties)
    poi_ci                          Wilson interval on var <= p(1 - p) / min(m, n), any X, Y
                                    (Birnbaum & Klose 1957)
    profile_band                    Clopper-Pearson band of a performance profile
Tests: one-sided and two one-sided (TOST) t tests on any linear contrast of cell means with the
df of the intervals above (a test at level a rejects exactly when the 1 - 2a interval excludes
the threshold; with bounds, the score test the bounded interval inverts), and Holm's step-down
adjustment (statsmodels).
"""

import math

import numpy as np
from scipy import stats as sps
from statsmodels.stats.multitest import multipletests

LEVEL = 0.95
# Fewer seeds than this get no interval: "too few seeds".
MIN_SEEDS = 3
# The IQM's interval needs more: at 4 seeds it keeps 2 (1 df), at 3 it is the plain mean.
IQM_MIN_SEEDS = 5
# Seed counts this many times apart or more (the largest over the smallest in a contrast) take
# Hsu's df, min(n) - 1, for Welch's: 3 vs 5 and 3 vs 10 do, 3 vs 4 and any equal counts do not.
HSU_RATIO = 1.5
N_BOOT = 10000
BOOT_SEED = 20240501


class CI:
    """A point estimate with its interval; lo, hi are NaN when undefined (why says why)."""

    __slots__ = ("est", "lo", "hi", "n", "se", "df", "why")

    def __init__(self, est, lo, hi, n, se=math.nan, df=math.nan, why=""):
        self.est, self.lo, self.hi = float(est), float(lo), float(hi)
        self.n, self.se, self.df, self.why = n, float(se), float(df), why

    def defined(self):
        return not (math.isnan(self.lo) or math.isnan(self.hi))

    def err(self):
        """Asymmetric error-bar half widths for matplotlib, 0 when undefined."""
        if not self.defined():
            return (0.0, 0.0)
        return (max(self.est - self.lo, 0.0), max(self.hi - self.est, 0.0))

    def fmt(self, digits=1, scale=1.0, unit=""):
        f = "%%.%df" % digits
        s = f % (self.est * scale) + unit
        if self.defined():
            return s + " [" + f % (self.lo * scale) + ", " + f % (self.hi * scale) + "]"
        return s + " [" + (self.why or "CI n/a") + "]"

    def __repr__(self):
        return "CI(%g, [%g, %g], n=%s)" % (self.est, self.lo, self.hi, self.n)


def _clean(x):
    x = np.asarray(x, dtype=float).ravel()
    return x[~np.isnan(x)]


def _too_few(est, n, need=MIN_SEEDS):
    return CI(est, math.nan, math.nan, n, why="too few seeds (%d, need %d)" % (n, need))


def hsu(counts):
    """Whether seed counts (of the cells a contrast weighs) take Hsu's df: they differ by
    HSU_RATIO or more. Decided from the design alone."""
    return len(counts) > 1 and max(counts) >= HSU_RATIO * min(counts)


def _df(se2, terms, nu, counts):
    """Welch-Satterthwaite df of se2 = sum(terms), terms[i] with nu[i] df, or Hsu's min(n) - 1
    over the counts of the cells weighed (hsu())."""
    if hsu(counts):
        return float(min(counts) - 1)
    return se2 * se2 / float(np.sum(terms * terms / nu))


def contrast(groups, weights):
    """Estimate, standard error and df of sum_i w_i mean(groups[i]), the groups independent:
    Welch-Satterthwaite df, or Hsu's when the counts of the cells with w_i != 0 differ by
    HSU_RATIO or more (hsu()). df is inf when every group is constant (se 0)."""
    groups = [_clean(g) for g in groups]
    w = np.asarray(weights, dtype=float)
    est = float(sum(wi * g.mean() for wi, g in zip(w, groups)))
    terms = np.array([wi * wi * g.var(ddof=1) / len(g) for wi, g in zip(w, groups)])
    se2 = float(terms.sum())
    nu = np.array([len(g) - 1 for g in groups], dtype=float)
    if se2 <= 0:
        return est, 0.0, math.inf
    counts = [len(g) for wi, g in zip(w, groups) if wi != 0]
    return est, math.sqrt(se2), _df(se2, terms, nu, counts)


def _min_n(groups):
    return min((len(_clean(g)) for g in groups), default=0)


def contrast_ci(groups, weights, level=LEVEL):
    """t interval of a linear contrast of independent cell means (Welch; Hsu's df when the
    counts differ, contrast())."""
    n = _min_n(groups)
    if n == 0:
        return CI(math.nan, math.nan, math.nan, 0, why="no data")
    if n < MIN_SEEDS:
        return _too_few(sum(w * _clean(g).mean() for w, g in zip(weights, groups)), n)
    est, se, df = contrast(groups, weights)
    q = sps.t.ppf(0.5 + level / 2, df) if math.isfinite(df) else sps.norm.ppf(0.5 + level / 2)
    return CI(est, est - q * se, est + q * se, n, se, df)


def _unit(x, bounds):
    """x on the unit scale of bounds = (lo, hi), and the width hi - lo."""
    lo, hi = bounds
    if not hi > lo:
        raise ValueError("bounds %r: need lo < hi" % (bounds,))
    u = (x - lo) / (hi - lo)
    if np.any((u < 0) | (u > 1)):
        raise ValueError("values outside bounds %r" % (bounds,))
    return u, hi - lo


def _bounded_parts(x, bounds):
    """Mean u, its variance v = var(u) / n and the width, on the unit scale of bounds."""
    u, width = _unit(_clean(x), bounds)
    return float(u.mean()), float(u.var(ddof=1)) / len(u), width


def _bounded_ci(x, bounds, level):
    """The Wilson interval with the seeds' design effect: the means m with
    (u - m)^2 <= q^2 v m (1 - m) / (u (1 - u)), q = t(n - 1); none when u (1 - u) = 0 (every
    seed at one bound: no spread to estimate). It holds while the seeds' rates are not piled
    at the bound (Beta shape b >= 1, e.g. mean 0.93 with SD <= 0.06); not for seeds that
    mostly win every episode and sometimes collapse, where no interval from 3-18 seeds does."""
    x = _clean(x)
    n = len(x)
    if n < MIN_SEEDS:
        return _too_few(x.mean(), n) if n else CI(math.nan, math.nan, math.nan, 0, why="no data")
    u, v, width = _bounded_parts(x, bounds)
    if u * (1 - u) == 0:
        return CI(x.mean(), math.nan, math.nan, n, df=n - 1, why="all seeds at a bound")
    q = sps.t.ppf(0.5 + level / 2, n - 1)
    k = q * q * v / (u * (1 - u))
    mid, half = (u + k / 2) / (1 + k), math.sqrt(q * q * v + k * k / 4) / (1 + k)
    lo = bounds[0]
    return CI(x.mean(), lo + width * (mid - half), lo + width * (mid + half), n,
              width * math.sqrt(v), n - 1)


def mean_ci(x, level=LEVEL, bounds=None):
    """Mean over seeds with its t interval; with bounds = (lo, hi) that every score lies in
    (a win rate: (0, 100)), the design-effect Wilson interval (_bounded_ci)."""
    if bounds is not None:
        return _bounded_ci(x, bounds, level)
    return contrast_ci([x], [1.0], level)


def diff_ci(a, b, level=LEVEL):
    """mean(a) - mean(b) with its Welch t interval (Hsu's df when the counts differ)."""
    return contrast_ci([a, b], [1.0, -1.0], level)


def slope_weights(xs):
    """Weights w with sum_i w_i m_i the least-squares slope of the means m_i against xs."""
    x = np.asarray(xs, dtype=float)
    d = x - x.mean()
    return d / float(np.sum(d * d))


def slope_ci(xs, groups, level=LEVEL):
    """Least-squares slope of the cell means against xs: a linear contrast, Welch t."""
    return contrast_ci(groups, slope_weights(xs), level)


def ratio_ci(a, b, level=LEVEL):
    """mean(a) / mean(b) with Fieller's interval (Welch df of a - r b at r = the estimate;
    Hsu's, min(m, n) - 1, when the counts differ, hsu()), for positive denominators.
    Unbounded when the denominator's mean is not significantly away from 0."""
    a, b = _clean(a), _clean(b)
    n = min(len(a), len(b))
    if n == 0:
        return CI(math.nan, math.nan, math.nan, 0, why="no data")
    est = a.mean() / b.mean() if b.mean() != 0 else math.nan
    if n < MIN_SEEDS:
        return _too_few(est, n)
    va, vb = a.var(ddof=1) / len(a), b.var(ddof=1) / len(b)
    # Welch df of a - rho b at the estimate.
    t2a, t2b = va, est * est * vb
    df = (t2a + t2b) ** 2 / (t2a ** 2 / (len(a) - 1) + t2b ** 2 / (len(b) - 1)) \
        if t2a + t2b > 0 else math.inf
    if math.isfinite(df) and hsu([len(a), len(b)]):
        df = float(n - 1)
    q = sps.t.ppf(0.5 + level / 2, df) if math.isfinite(df) else sps.norm.ppf(0.5 + level / 2)
    ma, mb = a.mean(), b.mean()
    # (ma - r mb)^2 <= q^2 (va + r^2 vb): A r^2 - 2 B r + C <= 0.
    A, B, C = mb * mb - q * q * vb, ma * mb, ma * ma - q * q * va
    disc = B * B - A * C
    if A <= 0 or disc < 0:
        return CI(est, -math.inf, math.inf, n, df=df, why="unbounded")
    r = math.sqrt(disc)
    lo, hi = (B - r) / A, (B + r) / A
    se = (hi - lo) / (2 * q) if q > 0 else math.nan
    return CI(est, lo, hi, n, se, df)


def log_ratio_ci(a, b, level=LEVEL):
    """Ratio of geometric means exp(mean(log a) - mean(log b)), Welch t on the logs."""
    c = diff_ci(np.log(_clean(a)), np.log(_clean(b)), level)
    f = lambda v: math.exp(v) if math.isfinite(v) else v  # noqa: E731
    return CI(f(c.est), f(c.lo), f(c.hi), c.n, c.se, c.df, c.why)


# ---- tests --------------------------------------------------------------------------

def _test_parts(groups, weights, threshold, bounds):
    """Estimate, the SE the test at threshold uses, and df: contrast()'s; with bounds (one
    cell, weight 1), the SE of the score test that _bounded_ci inverts, NaN when every seed
    is at one bound."""
    if bounds is None:
        return contrast(groups, weights)
    if len(groups) != 1 or list(weights) != [1.0]:
        raise ValueError("bounds: one cell with weight 1")
    x = _clean(groups[0])
    u, v, width = _bounded_parts(x, bounds)
    if u * (1 - u) == 0:
        return float(x.mean()), math.nan, len(x) - 1
    m = (threshold - bounds[0]) / width
    return float(x.mean()), width * math.sqrt(v * max(m * (1 - m), 0.0) / (u * (1 - u))), \
        len(x) - 1


def p_greater(groups, weights, threshold=0.0, bounds=None):
    """One-sided t p-value of H1: contrast > threshold (df as contrast(); bounds as
    mean_ci, for one cell)."""
    est, se, df = _test_parts(groups, weights, threshold, bounds)
    if math.isnan(se):
        return math.nan
    if se == 0:
        return 0.0 if est > threshold else 1.0
    return float(sps.t.sf((est - threshold) / se, df))


def p_less(groups, weights, threshold=0.0, bounds=None):
    """One-sided t p-value of H1: contrast < threshold (df as contrast(); bounds as
    mean_ci, for one cell)."""
    est, se, df = _test_parts(groups, weights, threshold, bounds)
    if math.isnan(se):
        return math.nan
    if se == 0:
        return 0.0 if est < threshold else 1.0
    return float(sps.t.cdf((est - threshold) / se, df))


def p_tost(groups, weights, delta, bounds=None):
    """Two one-sided tests of H1: -delta < contrast < delta (equivalence); the p-value is
    the larger of the two one-sided ones."""
    return max(p_greater(groups, weights, -delta, bounds), p_less(groups, weights, delta, bounds))


def p_outside(groups, weights, delta, bounds=None):
    """H1: |contrast| > delta, as the better of two one-sided tests at half the level each
    (Bonferroni over the two directions)."""
    p = 2 * min(p_greater(groups, weights, delta, bounds), p_less(groups, weights, -delta, bounds))
    return p if bounds is not None and math.isnan(p) else min(1.0, p)


def holm(pvalues, alpha=1 - LEVEL):
    """Holm's step-down adjustment: (reject, adjusted p) arrays, through statsmodels."""
    p = np.asarray(pvalues, dtype=float)
    if p.size == 0:
        return np.zeros(0, dtype=bool), np.zeros(0)
    reject, adj, _, _ = multipletests(p, alpha=alpha, method="holm")
    return reject, adj


# ---- rliable-style aggregate metrics ---------------------------------------------------

def iqm(x, axis=-1):
    """Interquartile mean: the mean of the middle 50% of the scores (scipy trim_mean 0.25)."""
    return sps.trim_mean(np.asarray(x, dtype=float), 0.25, axis=axis)


def probability_of_improvement(x, y):
    """P(X > Y) + P(X = Y) / 2 for a seed of X against a seed of Y: the Mann-Whitney U
    statistic over all pairs, divided by their count."""
    x, y = _clean(x), _clean(y)
    gt = (x[:, None] > y[None, :]).sum()
    eq = (x[:, None] == y[None, :]).sum()
    return float((gt + 0.5 * eq) / (len(x) * len(y)))


def iqm_ci(x, level=LEVEL, seed=BOOT_SEED, n_boot=N_BOOT):
    """IQM over seeds, est -/+ t(h - 1) * SE, SE the standard deviation of the IQM of
    n_boot resamples, h the seeds the IQM keeps; no interval below IQM_MIN_SEEDS seeds."""
    x = np.sort(_clean(x))
    n = len(x)
    est = float(iqm(x)) if n else math.nan
    if n < IQM_MIN_SEEDS:
        return _too_few(est, n, IQM_MIN_SEEDS)
    idx = np.random.default_rng(seed).integers(0, n, (n_boot, n))
    se = float(np.std(iqm(x[idx]), ddof=1))
    df = n - 2 * int(0.25 * n) - 1
    q = sps.t.ppf(0.5 + level / 2, df)
    return CI(est, est - q * se, est + q * se, n, se, df)


def poi_ci(x, y, level=LEVEL):
    """Probability of improvement of X over Y with the Wilson score interval for a
    proportion from min(m, n) trials: var <= p (1 - p) / min(m, n) for any X and Y."""
    x, y = _clean(x), _clean(y)
    n = min(len(x), len(y))
    if n < MIN_SEEDS:
        return _too_few(probability_of_improvement(x, y) if n else math.nan, n)
    p = probability_of_improvement(x, y)
    z2 = sps.norm.ppf(0.5 + level / 2) ** 2
    mid, half = p + z2 / (2 * n), math.sqrt(z2 * p * (1 - p) / n + z2 * z2 / (4 * n * n))
    return CI(p, (mid - half) / (1 + z2 / n), (mid + half) / (1 + z2 / n), n,
              math.sqrt(p * (1 - p) / n))


def performance_profile(scores, taus):
    """Fraction of runs whose score exceeds each tau (the empirical survival function)."""
    s = _clean(scores)
    return np.array([(s > t).mean() for t in np.asarray(taus, dtype=float)])


def profile_band(scores, taus, level=LEVEL):
    """Pointwise Clopper-Pearson interval of each point of the performance profile."""
    s = _clean(scores)
    k = np.array([(s > t).sum() for t in np.asarray(taus, dtype=float)])
    a = 1 - level
    lo = np.where(k == 0, 0.0, sps.beta.ppf(a / 2, k, len(s) - k + 1))
    hi = np.where(k == len(s), 1.0, sps.beta.ppf(1 - a / 2, k + 1, len(s) - k))
    return lo, hi


def percentile_bootstrap_diff(a, b, level=LEVEL, seed=BOOT_SEED, n_boot=N_BOOT):
    """The percentile bootstrap of mean(a) - mean(b): no report uses it;
    tests/plots/test_coverage.py shows that it does not hold its level at 3 and 5 seeds."""
    a, b = _clean(a), _clean(b)
    rng = np.random.default_rng(seed)
    ma = a[rng.integers(0, len(a), (n_boot, len(a)))].mean(axis=1)
    mb = b[rng.integers(0, len(b), (n_boot, len(b)))].mean(axis=1)
    lo, hi = np.percentile(ma - mb, [50 * (1 - level), 50 * (1 + level)])
    return CI(a.mean() - b.mean(), lo, hi, min(len(a), len(b)))


def within_seed_variance(per_seed_values, ddof=1):
    """Per seed, the sample variance over that seed's evaluation episodes (NaN when too
    few episodes)."""
    out = []
    for v in per_seed_values:
        v = np.asarray(v, dtype=float)
        out.append(float(np.var(v, ddof=ddof)) if len(v) > ddof else math.nan)
    return np.array(out)


def moving_average(x, window):
    """Mean of the last `window` values (fewer at the start), same length as x."""
    x = np.asarray(x, dtype=float)
    if window <= 1 or len(x) == 0:
        return x.copy()
    c = np.cumsum(np.insert(x, 0, 0.0))
    i = np.arange(len(x))
    j = np.maximum(0, i + 1 - window)
    return (c[i + 1] - c[j]) / (i + 1 - j)


def mean_curve_band(curves, level=LEVEL):
    """Mean over seeds of equal-length curves (seeds x T) and its pointwise t band; no band
    with fewer than MIN_SEEDS seeds."""
    c = np.asarray(curves, dtype=float)
    mean = c.mean(axis=0)
    n = c.shape[0]
    if n < MIN_SEEDS:
        return mean, None, None
    half = sps.t.ppf(0.5 + level / 2, n - 1) * c.std(axis=0, ddof=1) / math.sqrt(n)
    return mean, mean - half, mean + half
