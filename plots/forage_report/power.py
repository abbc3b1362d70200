"""Power of the plan's tests, as pure functions: the seeds a cell needs so that a one-sided
Welch t test, or two one-sided tests (TOST), of a linear contrast of cell means reaches a
target power at a given level.

The spread of a per-seed score is split into a seed-to-seed part and an evaluation part:
a seed's score is the mean over E evaluation episodes, so its variance is
    sigma_seed^2 + sigma_episode^2 / E,
and more evaluation episodes shrink only the second term. seed_variance() estimates the
first term from a pilot as the between-seed variance minus the mean within-seed variance
over E_pilot episodes (floored at 0).
"""

import math

import numpy as np
from scipy import stats as sps


def seed_variance(per_seed_scores, within_variances, pilot_episodes):
    """Between-seed variance of the seed's score with the evaluation noise taken out."""
    total = float(np.var(np.asarray(per_seed_scores, dtype=float), ddof=1))
    return max(0.0, total - float(np.mean(within_variances)) / pilot_episodes)


def pooled_upper(variances, dofs, confidence=0.8):
    """Pooled variance and its one-sided upper confidence bound (chi-square), so that the
    plan is sized for a spread larger than the pilot's point estimate."""
    v, d = np.asarray(variances, dtype=float), np.asarray(dofs, dtype=float)
    pooled = float(np.sum(v * d) / np.sum(d))
    return pooled, pooled * float(np.sum(d)) / float(sps.chi2.ppf(1 - confidence, np.sum(d)))


def score_variance(seed_var, episode_var, episodes):
    """Variance of one seed's score at `episodes` evaluation episodes."""
    return seed_var + episode_var / episodes


def _se_df(var, weights, n):
    """SE and Welch-Satterthwaite df of a contrast with n seeds in every cell; var is one
    variance for every cell or one per cell."""
    w = np.asarray(weights, dtype=float)
    terms = w * w * np.broadcast_to(np.asarray(var, dtype=float), w.shape) / n
    se2 = float(terms.sum())
    return math.sqrt(se2), se2 * se2 / float(np.sum(terms * terms)) * (n - 1)


def power_greater(effect, var, weights, n, alpha):
    """Power of the one-sided test of H1: contrast > 0 when the contrast is `effect`."""
    se, df = _se_df(var, weights, n)
    return float(sps.nct.sf(sps.t.isf(alpha, df), df, effect / se))


def power_tost(effect, delta, var, weights, n, alpha):
    """Power of TOST (H1: |contrast| < delta) at the true contrast `effect` (|effect| <
    delta), by the lower bound 1 - P(fail low) - P(fail high)."""
    se, df = _se_df(var, weights, n)
    crit = sps.t.isf(alpha, df)
    fail_low = sps.nct.cdf(crit, df, (effect + delta) / se)
    fail_high = sps.nct.cdf(crit, df, (delta - effect) / se)
    return max(0.0, float(1 - fail_low - fail_high))


def seeds_for(power_fn, target, n_min=3, n_max=500):
    """The fewest seeds per cell n >= n_min at which power_fn(n) >= target (None above
    n_max)."""
    for n in range(n_min, n_max + 1):
        if power_fn(n) >= target:
            return n
    return None
