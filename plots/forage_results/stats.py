"""Statistics over seeds: a seeded percentile bootstrap (seeds are the unit of replication;
episodes within a run are not independent replicates of the training), CIs of differences
and ratios between cells, and the mean over seeds of the within-seed variance over the
evaluation episodes.

bootstrap() (and mean_ci, diff_ci, ratio_ci on it) is scipy.stats.bootstrap: method
'percentile', each group resampled independently (paired=False), a vectorised statistic of
the groups' means, a fixed numpy Generator (BOOT_SEED). Its standard error (the SD of the
bootstrap distribution) is kept in CI.se. bootstrap_curves (a pointwise band over a whole
curve, the same seeds resampled for every point) and moving_average stay numpy: scipy has
no pointwise band of a mean curve nor a trailing moving average.
"""

import math
import warnings

import numpy as np
from scipy import stats as _sps

# The bootstrap's defaults: fixed so every report and figure is reproducible byte for byte.
N_BOOT = 10000
BOOT_SEED = 20240501
LEVEL = 0.95


class CI:
    """A point estimate with its bootstrap interval (lo, hi NaN when undefined) and the
    bootstrap standard error se (NaN when undefined or not given)."""

    __slots__ = ("est", "lo", "hi", "n", "se")

    def __init__(self, est, lo, hi, n, se=math.nan):
        self.est, self.lo, self.hi, self.n = float(est), float(lo), float(hi), n
        self.se = float(se)

    def defined(self):
        return not (math.isnan(self.lo) or math.isnan(self.hi))

    def err(self):
        """Asymmetric error-bar half widths (for matplotlib), 0 when undefined."""
        if not self.defined():
            return (0.0, 0.0)
        return (max(self.est - self.lo, 0.0), max(self.hi - self.est, 0.0))

    def fmt(self, digits=1, scale=1.0, unit=""):
        f = "%%.%df" % digits
        s = f % (self.est * scale) + unit
        if self.defined():
            s += " [" + f % (self.lo * scale) + ", " + f % (self.hi * scale) + "]"
        else:
            s += " [CI n/a]"
        return s

    def __repr__(self):
        return "CI(%g, [%g, %g], n=%s)" % (self.est, self.lo, self.hi, self.n)


def bootstrap(groups, stat=None, n_boot=N_BOOT, level=LEVEL, seed=BOOT_SEED):
    """Percentile bootstrap of stat(mean of group 1, mean of group 2, ...), through
    scipy.stats.bootstrap.

    groups: sequence of 1-D arrays, each the per-seed values of one group; each group is
    resampled with replacement independently (seeds of different cells are independent
    runs). stat works elementwise on arrays (default: the single group's mean). The
    estimate is stat of the observed means; the interval is NaN when any group has fewer
    than 2 values (no spread to resample) or a group is empty. Resamples where stat is NaN
    (0/0 in a ratio) are left out of the percentiles, and an interval that floating-point
    noise puts just beside the estimate (a degenerate distribution) is widened to it."""
    groups = [np.asarray(g, dtype=float).ravel() for g in groups]
    groups = [g[~np.isnan(g)] for g in groups]
    if stat is None:
        if len(groups) != 1:
            raise ValueError("stat is required with several groups")
        stat = lambda m: m  # noqa: E731
    n = min((len(g) for g in groups), default=0)
    if n == 0:
        return CI(math.nan, math.nan, math.nan, 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        est = stat(*[g.mean() for g in groups])
    if n < 2:
        return CI(est, math.nan, math.nan, n)

    def statistic(*samples, axis=-1):
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.asarray(stat(*[s.mean(axis=axis) for s in samples]), dtype=float)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        res = _sps.bootstrap(groups, statistic, n_resamples=n_boot, vectorized=True,
                             paired=False, confidence_level=level, method="percentile",
                             random_state=np.random.default_rng(seed))
    boot = np.asarray(res.bootstrap_distribution, dtype=float)
    lo, hi = float(res.confidence_interval.low), float(res.confidence_interval.high)
    with np.errstate(invalid="ignore"):
        if np.isnan(boot).any():
            boot = boot[~np.isnan(boot)]
            if boot.size == 0:
                return CI(est, math.nan, math.nan, n)
            a = (1.0 - level) / 2.0
            lo, hi = np.percentile(boot, [100 * a, 100 * (1 - a)])
        se = float(np.std(boot, ddof=1)) if boot.size > 1 else math.nan
    # Floating-point noise around a degenerate distribution must not exclude the estimate.
    if np.isclose(lo, est):
        lo = min(lo, est)
    if np.isclose(hi, est):
        hi = max(hi, est)
    return CI(est, lo, hi, n, se)


def mean_ci(values, **kw):
    """Mean over seeds with its bootstrap 95% CI."""
    return bootstrap([values], **kw)


def diff_ci(a, b, **kw):
    """mean(a) - mean(b), a and b independent per-seed samples."""
    return bootstrap([a, b], stat=lambda x, y: x - y, **kw)


def ratio_ci(a, b, **kw):
    """mean(a) / mean(b), a and b independent per-seed samples."""
    return bootstrap([a, b], stat=lambda x, y: x / y, **kw)


def within_seed_variance(per_seed_values, ddof=1):
    """Per seed, the variance over that seed's evaluation episodes (sample variance,
    ddof=1); returns the per-seed array (NaN for a seed with too few episodes)."""
    out = []
    for v in per_seed_values:
        v = np.asarray(v, dtype=float)
        out.append(float(np.var(v, ddof=ddof)) if len(v) > ddof else math.nan)
    return np.array(out)


def mean_within_seed_variance(per_seed_values, **kw):
    """Mean over seeds of the within-seed variance, with its bootstrap CI over seeds."""
    return mean_ci(within_seed_variance(per_seed_values), **kw)


def bootstrap_curves(curves, n_boot=2000, level=LEVEL, seed=BOOT_SEED):
    """Mean over seeds of equal-length curves (seeds x T) and its pointwise bootstrap band;
    the band is None with fewer than 2 seeds."""
    c = np.asarray(curves, dtype=float)
    mean = c.mean(axis=0)
    if c.shape[0] < 2:
        return mean, None, None
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, c.shape[0], size=(n_boot, c.shape[0]))
    boots = c[idx].mean(axis=1)
    a = (1.0 - level) / 2.0
    lo, hi = np.percentile(boots, [100 * a, 100 * (1 - a)], axis=0)
    return mean, lo, hi


def moving_average(x, window):
    """Trailing-edge-safe moving average: the mean of the last `window` values (fewer at
    the start), same length as x."""
    x = np.asarray(x, dtype=float)
    if window <= 1 or len(x) == 0:
        return x.copy()
    c = np.cumsum(np.insert(x, 0, 0.0))
    out = np.empty_like(x)
    for i in range(len(x)):
        j = max(0, i + 1 - window)
        out[i] = (c[i + 1] - c[j]) / (i + 1 - j)
    return out
