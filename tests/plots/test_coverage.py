"""Monte Carlo coverage of every interval in plots/forage_report/stats.py at its nominal
95%: each must cover its true value in at least 93% (FLOOR) of the replications, over
normal data, wins out of 50 (per-seed p ~ Beta with mean 0.7, or 0.93 near the bound, and
SD 0.06; wins ~ Binomial(50, p)), 3, 5, 10 and 18 seeds (the confirmatory plan's count;
iqm_ci: IQM_MIN_SEEDS and up, none below), unequal counts (3 and 5 vs 10) and unequal SDs
(1 vs 3); and the communication plan's cells at its 32 seeds, wins of 500 episodes with a
collapsing cell among them (35% of its seeds near 0 wins, as the study's shared-dqn at
sensor_noise 0.1). A rarer collapse is the harder shape and is not held to FLOOR: with 3-10%
of 32 seeds collapsing, mean_ci covers 0.932-0.938 and a drop 0.930-0.931, at the floor. No
scenario is held to a lower floor, and the check is decisive: a coverage must clear FLOOR
by 3 binomial SEs (the SE at FLOOR); the closed-form intervals run REPS
replications, SE 0.0011 <= MAX_SE (the bootstrap runs fewer and clears FLOOR by more). The
mean of wins is taken with the scores' bounds (mean_ci(x, bounds=(0, 50))); a sample with
every seed at one bound gets no interval and counts as not covering. Intervals the project
no longer uses run through the same harness and must fail, decisively (below FLOOR by 3
SEs): the percentile bootstrap the reports used before (at 3 and 5 seeds), the t interval
without the bounds on wins near the bound, and Welch's df where the counts take Hsu's (3 vs
10, wins near the bound): the harness can tell.

The formulas run on arrays of replications x seeds at once (stats.py takes one sample at a
time); each vectorised form is checked against its function on the first CHECKED
replications of every scenario. Seeds are fixed, so every run gives the same numbers.
COVERAGE_TABLE=1 in the environment prints the table of coverages to stderr.
"""

import math
import os
import sys
import unittest
import zlib

import numpy as np
from scipy import special as sc
from scipy import stats as sps

REPO = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
sys.path.insert(0, os.path.join(REPO, "plots"))
from forage_report import plan as planmod  # noqa: E402
from forage_report import stats as S  # noqa: E402

REPS = 50000        # closed-form intervals: binomial SE of a coverage near 0.93, 0.0011
REPS_BOOT = 4000     # iqm_ci (covers 0.97-0.99 here: SE 0.004, 10 SEs above 0.93)
REPS_OLD = 1000      # the old percentile bootstrap (0.80-0.89 at 3 and 5 seeds: SE 0.01)
FLOOR = 0.93
MAX_SE = 0.002       # the largest binomial SE at FLOOR of the closed-form intervals' check
CHECKED = 3          # replications of each scenario also run through the function itself
CHUNK = 500          # replications per block in the bootstrap simulations (memory)
Q = 0.5 + S.LEVEL / 2
TABLE = {}           # (method, scenario) -> (coverage, replications), for the printed table


QUANTILES = (0.1, 0.25, 0.5, 0.75, 0.9)  # the taus of profile_band's test


def rng_for(label):
    return np.random.default_rng([20240607, zlib.crc32(label.encode())])


# ---- populations with known truths ----------------------------------------------------

class Normal:
    def __init__(self, mu, sd):
        self.mu, self.sd, self.name = mu, sd, "normal"
        self.mean = self.iqm = mu
        self.bounds = None
        self.key = (type(self).__name__, mu, sd)

    def sample(self, rng, shape):
        return rng.normal(self.mu, self.sd, shape)

    def sf(self, tau):
        return float(sps.norm.sf(tau, self.mu, self.sd))

    def taus(self):
        return [float(sps.norm.ppf(q, self.mu, self.sd)) for q in QUANTILES]


class LogNormal(Normal):
    """exp(N(mu, sd)): for the ratio of geometric means, E log X = mu."""

    def __init__(self, mu, sd):
        super().__init__(mu, sd)
        self.elog, self.name = mu, "lognormal"

    def sample(self, rng, shape):
        return np.exp(rng.normal(self.mu, self.sd, shape))


class Wins:
    """Wins of 50 evaluation episodes: per-seed p ~ Beta(mean, sd), wins ~ Bin(50, p)."""

    def __init__(self, mean, sd=0.06, episodes=50):
        self.parts = [(1.0,) + beta_ab(mean, sd)]
        self.name, self.key = "wins p=%.2f" % mean, ("wins", mean, sd, episodes)
        self.with_pmf(episodes)

    def with_pmf(self, episodes):
        self.episodes, self.bounds = episodes, (0, episodes)
        k = np.arange(episodes + 1)
        self.k = k
        self.pmf = sum(w * sps.betabinom.pmf(k, episodes, a, b) for w, a, b in self.parts)
        self.mean = float((k * self.pmf).sum())
        cdf = np.cumsum(self.pmf)
        # The population IQM: the mean of the quantile function over (0.25, 0.75).
        w = np.clip(np.minimum(cdf, 0.75) - np.maximum(cdf - self.pmf, 0.25), 0, None)
        self.iqm = float((k * w).sum() / 0.5)
        self.elog = float((np.log(k[1:]) * self.pmf[1:]).sum())  # P(0 wins) < 1e-20

    def sample(self, rng, shape):
        if len(self.parts) == 1:  # one part draws as Wins always has: the same samples
            _, a, b = self.parts[0]
            return rng.binomial(self.episodes, rng.beta(a, b, shape)).astype(float)
        which = rng.choice(len(self.parts), shape, p=[w for w, _, _ in self.parts])
        a = np.array([a for _, a, _ in self.parts])[which]
        b = np.array([b for _, _, b in self.parts])[which]
        return rng.binomial(self.episodes, rng.beta(a, b)).astype(float)

    def sf(self, tau):
        return float(self.pmf[self.k > tau].sum())

    def taus(self):
        cdf = np.cumsum(self.pmf)
        return [float(self.k[np.searchsorted(cdf, q)]) for q in QUANTILES]


class Collapse(Wins):
    """Wins of 500 episodes where a share of the seeds collapses: p ~ Beta(0.01, SD 0.01)
    with probability `share`, else Beta(0.80, SD 0.15). The shape of a cell whose seeds
    split between about 0 and 80-95% won (the communication study's shared-dqn at
    sensor_noise 0.1 split 11 of its 32 seeds near 0)."""

    def __init__(self, share=0.35, episodes=500):
        self.parts = [(share,) + beta_ab(0.01, 0.01), (1 - share,) + beta_ab(0.80, 0.15)]
        self.name = "collapse %.2f" % share
        self.key = ("collapse", share, episodes)
        self.with_pmf(episodes)
        self.elog = float("nan")  # P(0 wins) > 0: no log ratio of it


def beta_ab(mean, sd):
    s = mean * (1 - mean) / (sd * sd) - 1
    return mean * s, (1 - mean) * s


def poi_truth(x, y):
    """P(X > Y) + P(X = Y) / 2 of two populations."""
    if isinstance(x, Wins):
        cy = np.cumsum(y.pmf)
        return float((x.pmf * (cy - y.pmf + 0.5 * y.pmf)).sum())
    return float(sps.norm.cdf((x.mu - y.mu) / math.hypot(x.sd, y.sd)))


# ---- the interval formulas on arrays (REPS x seeds) ------------------------------------

def hsu(groups, weights):
    """Hsu's df, min(n) - 1, when the counts of the cells weighed differ by HSU_RATIO or more
    (decided by the design: the same for every replication), else None."""
    ns = [g.shape[1] for w, g in zip(weights, groups) if w != 0]
    return min(ns) - 1 if max(ns) >= S.HSU_RATIO * min(ns) else None


def welch_parts(groups, weights, rule=hsu):
    """Estimate, SE and df of a contrast for each replication: Welch's, or Hsu's by rule
    (df inf when SE 0)."""
    est = sum(w * g.mean(axis=1) for w, g in zip(weights, groups))
    terms = [w * w * g.var(axis=1, ddof=1) / g.shape[1] for w, g in zip(weights, groups)]
    se2 = sum(terms)
    with np.errstate(divide="ignore", invalid="ignore"):
        df = se2 * se2 / sum(t * t / (g.shape[1] - 1) for t, g in zip(terms, groups))
    fixed = rule(groups, weights)
    if fixed is not None:
        df = np.full_like(se2, float(fixed))
    return est, np.sqrt(se2), np.where(se2 > 0, df, np.inf)


def welch_only(groups, weights):
    return None


def t_covers(d, se, df):
    """|d| <= t(df) quantile * se, through the t cdf (ten times faster than its quantile
    function on arrays of df)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(se > 0, sc.stdtr(df, np.abs(d) / se) <= Q, d == 0)


def welch(groups, weights):
    """contrast_ci on arrays: lo, hi."""
    est, se, df = welch_parts(groups, weights)
    half = sps.t.ppf(Q, df) * se  # df inf gives the normal quantile, as in stats.py
    return est - half, est + half


def welch_covers(groups, weights, truth, rule=hsu):
    est, se, df = welch_parts(groups, weights, rule)
    return t_covers(est - truth, se, df)


def bounded_mean(x, bounds):
    """mean_ci(x, bounds=bounds) on arrays: the design-effect Wilson interval, NaN where every
    seed is at one bound."""
    lo, width = bounds[0], bounds[1] - bounds[0]
    u = (x - lo) / width
    n, m = u.shape[1], u.mean(axis=1)
    v, q = u.var(axis=1, ddof=1) / n, sps.t.ppf(Q, u.shape[1] - 1)
    with np.errstate(divide="ignore", invalid="ignore"):
        k = np.where(m * (1 - m) > 0, q * q * v / (m * (1 - m)), np.nan)
    mid, half = (m + k / 2) / (1 + k), np.sqrt(q * q * v + k * k / 4) / (1 + k)
    return lo + width * (mid - half), lo + width * (mid + half)


def fieller_parts(a, b):
    ma, mb = a.mean(axis=1), b.mean(axis=1)
    va, vb = a.var(axis=1, ddof=1) / a.shape[1], b.var(axis=1, ddof=1) / b.shape[1]
    t2a, t2b = va, (ma / mb) ** 2 * vb
    with np.errstate(divide="ignore", invalid="ignore"):
        df = (t2a + t2b) ** 2 / (t2a ** 2 / (a.shape[1] - 1) + t2b ** 2 / (b.shape[1] - 1))
    fixed = hsu([a, b], [1, 1])
    if fixed is not None:
        df = np.full_like(df, float(fixed))
    return ma, mb, va, vb, np.where(t2a + t2b > 0, df, np.inf)


def fieller(a, b):
    """ratio_ci on arrays: lo, hi (-inf, inf when unbounded)."""
    ma, mb, va, vb, df = fieller_parts(a, b)
    q = sps.t.ppf(Q, df)
    A, B, C = mb * mb - q * q * vb, ma * mb, ma * ma - q * q * va
    disc = B * B - A * C
    ok = (A > 0) & (disc >= 0)
    r = np.sqrt(np.where(ok, disc, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        lo, hi = (B - r) / A, (B + r) / A
    return np.where(ok, lo, -np.inf), np.where(ok, hi, np.inf)


def fieller_covers(a, b, r):
    """Fieller's set is {r: |ma - r mb| <= q sqrt(va + r^2 vb)}; ratio_ci gives it as an
    interval when A = mb^2 - q^2 vb > 0 (the discriminant is then >= 0), else (-inf, inf)."""
    ma, mb, va, vb, df = fieller_parts(a, b)
    with np.errstate(divide="ignore"):
        bounded = sc.stdtr(df, np.abs(mb) / np.sqrt(vb)) > Q
    return ~bounded | t_covers(ma - r * mb, np.sqrt(va + r * r * vb), df)


def poi(x, y):
    """poi_ci on arrays: the Wilson interval with min(m, n) trials."""
    gt, eq = x[:, :, None] > y[:, None, :], x[:, :, None] == y[:, None, :]
    p = (gt + 0.5 * eq).mean(axis=(1, 2))
    n = min(x.shape[1], y.shape[1])
    z2 = sps.norm.ppf(Q) ** 2
    mid, half = p + z2 / (2 * n), np.sqrt(z2 * p * (1 - p) / n + z2 * z2 / (4 * n * n))
    return (mid - half) / (1 + z2 / n), (mid + half) / (1 + z2 / n)


def counts(idx, n):
    """n x B matrix: how often each of n positions appears in each row of idx (B x k)."""
    B = idx.shape[0]
    flat = (idx + n * np.arange(B)[:, None]).ravel()
    return np.bincount(flat, minlength=n * B).reshape(B, n).T.astype(float)


def iqm_boot(x, seed=S.BOOT_SEED, n_boot=S.N_BOOT):
    """iqm_ci on arrays, with the function's own resamples: iqm_ci draws the same indices
    into the sorted sample on every call, and the IQM of a resample of sorted values is the
    mean of the values at the middle positions of its sorted indices: a matrix product."""
    n = x.shape[1]
    g = int(0.25 * n)
    h = n - 2 * g
    idx = np.sort(np.random.default_rng(seed).integers(0, n, (n_boot, n)), axis=1)
    mid = counts(idx[:, g:n - g], n) / h
    xs = np.sort(x, axis=1)
    est = xs[:, g:n - g].mean(axis=1)
    se = np.concatenate([(xs[i:i + CHUNK] @ mid).std(axis=1, ddof=1)
                         for i in range(0, len(xs), CHUNK)])
    half = sps.t.ppf(Q, h - 1) * se
    return est - half, est + half


def percentile_boot(a, b, seed=S.BOOT_SEED, n_boot=S.N_BOOT):
    """percentile_bootstrap_diff on arrays, with the function's own resamples."""
    rng = np.random.default_rng(seed)
    ca = counts(rng.integers(0, a.shape[1], (n_boot, a.shape[1])), a.shape[1]) / a.shape[1]
    cb = counts(rng.integers(0, b.shape[1], (n_boot, b.shape[1])), b.shape[1]) / b.shape[1]
    lo, hi = [], []
    for i in range(0, len(a), CHUNK):
        d = a[i:i + CHUNK] @ ca - b[i:i + CHUNK] @ cb
        p = np.percentile(d, [50 * (1 - S.LEVEL), 50 * (1 + S.LEVEL)], axis=1)
        lo.append(p[0])
        hi.append(p[1])
    return np.concatenate(lo), np.concatenate(hi)


# ---- the scenarios -----------------------------------------------------------------------

SAMPLES = {}


def sample(pop, reps, n, tag, keep=True):
    """reps x n draws from pop, the same for every method that asks with the same tag
    (kept until the end of the class when keep)."""
    key = (pop.key, reps, n, tag)
    if key in SAMPLES:
        return SAMPLES[key]
    x = pop.sample(rng_for(repr(key)), (reps, n))
    if keep:
        SAMPLES[key] = x
    return x


NS = (3, 5, 10, 18)
# Two samples: (m, n, SD factor of X, of Y); the SD factors apply to the normal data.
PAIRS_NORMAL = [(n, n, 1, 1) for n in NS] + [(3, 10, 1, 1), (5, 10, 1, 1)] + \
    [(n, n, 1, 3) for n in NS] + [(3, 10, 3, 1), (5, 10, 3, 1), (3, 10, 1, 3)]
PAIRS_WINS = [(n, n, 1, 1) for n in NS] + [(3, 10, 1, 1), (5, 10, 1, 1)]
WINS_PAIRS = [(Wins(0.75), Wins(0.70)), (Wins(0.93), Wins(0.88))]
# The normal populations of X and Y for each method, given the SD factors.
NORMAL_PAIR = {
    "diff_ci": lambda s1, s2: (Normal(1, s1), Normal(0, s2)),
    "ratio_ci": lambda s1, s2: (Normal(12, s1), Normal(10, s2)),
    "log_ratio_ci": lambda s1, s2: (LogNormal(0.2, 0.25 * s1), LogNormal(0, 0.25 * s2)),
    "poi_ci": lambda s1, s2: (Normal(1, s1), Normal(0, s2)),
}
ONE = [Normal(0, 1), Wins(0.70), Wins(0.93)]
XS = np.arange(6.0)  # six cells, e.g. six budgets
# The communication study's seeds a cell (suites/communication/plan/plan.toml) and its
# 500-episode wins: a cell's mean, a drop (two cells) and a graceful contrast (four, weights
# +1, -1, -1, +1), each with a collapsing cell among them.
N_COMMUNICATION = 32
COMMUNICATION_PLAN = os.path.join(REPO, "suites", "communication", "plan", "plan.toml")
STUDY_ONE = [Wins(0.72, episodes=500), Collapse()]
STUDY_CONTRASTS = [
    ("drop, wins p=0.72 - collapse", [Wins(0.72, episodes=500), Collapse()], [1, -1]),
    ("graceful, collapse as the other's limit",
     [Wins(0.72, episodes=500), Collapse(), Wins(0.69, episodes=500),
      Wins(0.55, sd=0.1, episodes=500)], [1, -1, -1, 1]),
    ("graceful, collapse as sharing's limit",
     [Wins(0.71, episodes=500), Wins(0.30, sd=0.15, episodes=500),
      Wins(0.69, episodes=500), Collapse(0.2)], [1, -1, -1, 1]),
]


def two_sample_scenarios(method):
    for (m, n, s1, s2) in PAIRS_NORMAL:
        x, y = NORMAL_PAIR[method](s1, s2)
        yield "%s %d vs %d, SD %d vs %d" % (x.name, m, n, s1, s2), x, y, m, n
    for x, y in WINS_PAIRS:
        for (m, n, _, _) in PAIRS_WINS:
            yield "%s vs %s, %d vs %d" % (x.name, y.name[len("wins p="):], m, n), x, y, m, n


def cell_scenarios():
    """Six cells: (label, populations, seeds per cell)."""
    curve = 0.5 * XS + 0.2 * (XS - 2.5) ** 2
    for n in NS:
        yield "normal, %d seeds" % n, [Normal(c, 1) for c in curve], [n] * 6
    yield "normal, seeds 3/10/5", [Normal(c, 1) for c in curve], [3, 10, 5] * 2
    for n in (3, 5):
        yield "normal, SD 1/3, %d seeds" % n, [Normal(c, 1 + 2 * (i % 2)) for i, c in
                                               enumerate(curve)], [n] * 6
    yield "normal, SD 3/1, seeds 3/10", [Normal(c, 3 - 2 * (i % 2)) for i, c in
                                         enumerate(curve)], [3, 10] * 3
    for base in (0.70, 0.905):
        cells = [Wins(round(base + 0.01 * i, 3)) for i in range(6)]
        name = "wins p=%.3g..%.3g" % (base, base + 0.05)
        for n in NS:
            yield "%s, %d seeds" % (name, n), cells, [n] * 6
        yield "%s, seeds 3/10/5" % name, cells, [3, 10, 5] * 2


def in_interval(lo, hi, truth):
    return (lo <= truth) & (truth <= hi)


class CoverageTest(unittest.TestCase):
    def record(self, method, label, covered, below=False):
        """Coverage >= FLOOR (below: < FLOOR), by 3 binomial SEs at FLOOR."""
        cov, reps = float(np.mean(covered)), np.size(covered)
        TABLE[(method, label)] = (cov, reps)
        se = math.sqrt(FLOOR * (1 - FLOOR) / reps)
        margin = 3 * se
        msg = "%s covers %.4f (SE %.4f, %d replications): %s" % (method, cov, se, reps, label)
        with self.subTest(method=method, scenario=label):
            if below:
                self.assertLess(cov + margin, FLOOR, msg)
            else:
                self.assertGreaterEqual(cov - margin, FLOOR, msg)

    def same(self, ci, lo, hi):
        for want, got in ((ci.lo, lo), (ci.hi, hi)):
            if math.isnan(want):
                self.assertTrue(math.isnan(got))
            elif math.isinf(want):
                self.assertEqual(want, got)
            else:
                self.assertAlmostEqual(want, got, delta=1e-9 * max(1.0, abs(want)))

    def test_replications_are_decisive(self):
        self.assertLessEqual(math.sqrt(FLOOR * (1 - FLOOR) / REPS), MAX_SE)

    # -- one sample --

    def test_mean_ci(self):
        """The t interval on normal data; on wins, with their bounds (0, 50)."""
        for pop in ONE:
            for n in NS:
                label = "%s, %d seeds" % (pop.name, n)
                x = sample(pop, REPS, n, "one")
                if pop.bounds is None:
                    lo, hi = welch([x], [1.0])
                else:
                    lo, hi = bounded_mean(x, pop.bounds)
                    at = np.flatnonzero(np.isnan(lo))   # every seed at one bound
                    for i in at[:CHECKED]:
                        ci = S.mean_ci(x[i], bounds=pop.bounds)
                        self.assertEqual((ci.defined(), ci.why), (False, "all seeds at a bound"))
                for i in range(CHECKED):
                    self.same(S.mean_ci(x[i], bounds=pop.bounds), lo[i], hi[i])
                self.record("mean_ci", label, in_interval(lo, hi, pop.mean))

    def test_iqm_ci(self):
        for pop in ONE:
            for n in (S.IQM_MIN_SEEDS, 6, 10):
                label = "%s, %d seeds" % (pop.name, n)
                x = sample(pop, REPS_BOOT, n, "iqm")
                lo, hi = iqm_boot(x)
                for i in range(CHECKED):
                    self.same(S.iqm_ci(x[i]), lo[i], hi[i])
                self.record("iqm_ci", label, in_interval(lo, hi, pop.iqm))
            for n in range(1, S.IQM_MIN_SEEDS):
                ci = S.iqm_ci(sample(pop, 1, n, "iqm few", keep=False)[0])
                self.assertFalse(ci.defined())
                self.assertEqual(ci.why, "too few seeds (%d, need %d)" % (n, S.IQM_MIN_SEEDS))

    def test_profile_band(self):
        """Pointwise: each tau's band covers P(X > tau). The Clopper-Pearson bounds depend
        only on the count k above tau: the function's bounds for k = 0..n are looked up."""
        for pop in ONE:
            for n in NS:
                x = sample(pop, REPS, n, "one")
                taus = pop.taus()
                bands = [S.profile_band(np.r_[np.ones(k), np.zeros(n - k)], [0.5])
                         for k in range(n + 1)]
                lo_k, hi_k = map(np.concatenate, zip(*bands))
                k = (x[:, :, None] > np.array(taus)[None, None, :]).sum(axis=1)
                for i in range(CHECKED):
                    lo, hi = S.profile_band(x[i], taus)
                    np.testing.assert_allclose(lo, lo_k[k[i]])
                    np.testing.assert_allclose(hi, hi_k[k[i]])
                for j, tau in enumerate(taus):
                    p = pop.sf(tau)
                    self.record("profile_band", "%s, %d seeds, P(X > %.3g) = %.2f" % (
                        pop.name, n, tau, p), in_interval(lo_k[k[:, j]], hi_k[k[:, j]], p))

    # -- two samples --

    def two_sample(self, method, vec, covers, truth):
        for label, px, py, m, n in two_sample_scenarios(method):
            x, y = sample(px, REPS, m, "x " + label), sample(py, REPS, n, "y " + label)
            lo, hi = vec(x[:CHECKED], y[:CHECKED])
            for i in range(CHECKED):
                self.same(getattr(S, method)(x[i], y[i]), lo[i], hi[i])
            self.record(method, label, covers(x, y, truth(px, py)))

    def test_diff_ci(self):
        self.two_sample("diff_ci", lambda x, y: welch([x, y], [1.0, -1.0]),
                        lambda x, y, t: welch_covers([x, y], [1.0, -1.0], t),
                        lambda a, b: a.mean - b.mean)

    def test_ratio_ci(self):
        self.two_sample("ratio_ci", fieller, fieller_covers, lambda a, b: a.mean / b.mean)

    def test_log_ratio_ci(self):
        logs = lambda x, y: [np.log(x), np.log(y)]  # noqa: E731
        self.two_sample("log_ratio_ci", lambda x, y: np.exp(welch(logs(x, y), [1, -1])),
                        lambda x, y, t: welch_covers(logs(x, y), [1, -1], math.log(t)),
                        lambda a, b: math.exp(a.elog - b.elog))

    def test_poi_ci(self):
        self.two_sample("poi_ci", poi, lambda x, y, t: in_interval(*poi(x, y), t),
                        poi_truth)

    # -- six cells --

    def test_contrast_and_slope_ci(self):
        contrasts = {"slope_ci": S.slope_weights(XS),
                     "contrast_ci": np.r_[np.ones(3), -np.ones(3)] / 3}
        for label, pops, ns in cell_scenarios():
            groups = [sample(p, REPS, n, "cell %d %s" % (i, label), keep=False)
                      for i, (p, n) in enumerate(zip(pops, ns))]
            for method, w in contrasts.items():
                lo, hi = welch([g[:CHECKED] for g in groups], w)
                for i in range(CHECKED):
                    rows = [g[i] for g in groups]
                    ci = S.slope_ci(XS, rows) if method == "slope_ci" \
                        else S.contrast_ci(rows, w)
                    self.same(ci, lo[i], hi[i])
                truth = float(np.dot(w, [p.mean for p in pops]))
                self.record(method, label, welch_covers(groups, w, truth))

    # -- the communication study's cells, at its seeds --

    def test_communication_plan_seeds(self):
        self.assertEqual(len(planmod.load(COMMUNICATION_PLAN).seeds), N_COMMUNICATION)

    def test_communication_cells(self):
        """mean_ci with the bounds (0, 500), and the Welch contrasts its claims test."""
        n = N_COMMUNICATION
        for pop in STUDY_ONE:
            x = sample(pop, REPS, n, "one")
            lo, hi = bounded_mean(x, pop.bounds)
            for i in range(CHECKED):
                self.same(S.mean_ci(x[i], bounds=pop.bounds), lo[i], hi[i])
            self.record("mean_ci", "%s of %d, %d seeds" % (pop.name, pop.episodes, n),
                        in_interval(lo, hi, pop.mean))
        for label, pops, w in STUDY_CONTRASTS:
            groups = [sample(p, REPS, n, "study %d %s" % (i, label), keep=False)
                      for i, p in enumerate(pops)]
            lo, hi = welch([g[:CHECKED] for g in groups], w)
            for i in range(CHECKED):
                self.same(S.contrast_ci([g[i] for g in groups], w), lo[i], hi[i])
            truth = float(np.dot(w, [p.mean for p in pops]))
            self.record("contrast_ci", "%s, %d seeds" % (label, n),
                        welch_covers(groups, w, truth))

    # -- no interval below the minimum --

    def test_too_few_seeds(self):
        a, b = np.array([1.0, 2.0]), np.array([3.0, 4.5, 5.0])
        for ci in (S.mean_ci(a), S.diff_ci(a, b), S.diff_ci(b, a), S.ratio_ci(a, b),
                   S.log_ratio_ci(a, b), S.poi_ci(a, b), S.poi_ci(b, a), S.iqm_ci(a),
                   S.slope_ci(XS, [a, b, b, b, b, b]), S.contrast_ci([b, a], [1, -1]),
                   S.mean_ci(a, bounds=(0, 50))):
            self.assertFalse(ci.defined())
            self.assertTrue(ci.why.startswith("too few seeds (2, need"), ci.why)

    # -- the harness can fail: intervals no longer used do not hold their level --

    def test_percentile_bootstrap_fails(self):
        for px, py in [(Normal(1, 1), Normal(0, 1))] + WINS_PAIRS:
            for n in NS:
                label = "%s vs %s, %d vs %d" % (px.name, py.name[len("wins p="):], n, n) \
                    if isinstance(px, Wins) else "normal, %d vs %d" % (n, n)
                x = sample(px, REPS_OLD, n, "old x " + label)
                y = sample(py, REPS_OLD, n, "old y " + label)
                lo, hi = percentile_boot(x, y)
                for i in range(CHECKED):
                    self.same(S.percentile_bootstrap_diff(x[i], y[i]), lo[i], hi[i])
                covered = in_interval(lo, hi, px.mean - py.mean)
                if n < 10:
                    self.record("percentile_bootstrap_diff", label, covered, below=True)
                else:
                    TABLE[("percentile_bootstrap_diff", label)] = (float(np.mean(covered)),
                                                                   REPS_OLD)

    def test_t_fails_near_the_bound(self):
        """Without the bounds, the t interval on wins near the bound falls short."""
        pop = ONE[-1]
        for n in (3, 5, 10):
            x = sample(pop, REPS, n, "one")
            self.record("t without bounds", "%s, %d seeds" % (pop.name, n),
                        welch_covers([x], [1.0], pop.mean), below=True)

    def test_welch_df_fails_where_hsu_applies(self):
        """Welch's df at 3 vs 10 seeds, wins near the bound: short of FLOOR."""
        label, px, py, m, n = [s for s in two_sample_scenarios("diff_ci")
                               if s[0] == "wins p=0.93 vs 0.88, 3 vs 10"][0]
        self.assertIsNotNone(hsu([np.zeros((1, m)), np.zeros((1, n))], [1, -1]))
        x, y = sample(px, REPS, m, "x " + label), sample(py, REPS, n, "y " + label)
        self.record("Welch df, no Hsu", label, welch_covers([x, y], [1.0, -1.0],
                                                            px.mean - py.mean, welch_only),
                    below=True)

    @classmethod
    def tearDownClass(cls):
        SAMPLES.clear()
        if os.environ.get("COVERAGE_TABLE"):
            width = max(len(s) for _, s in TABLE)
            for (method, label), (cov, reps) in TABLE.items():
                se = math.sqrt(cov * (1 - cov) / reps)
                sys.stderr.write("%-26s %-*s %.4f  SE %.4f  %6d\n" % (method, width, label, cov,
                                                                     se, reps))


if __name__ == "__main__":
    unittest.main()
