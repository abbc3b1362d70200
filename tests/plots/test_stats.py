"""plots/forage_report/stats.py on small examples computed by hand (the t quantile and
Clopper-Pearson's bounds from scipy)."""

import math
import os
import sys
import unittest

import numpy as np
from scipy import stats as sps

REPO = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
sys.path.insert(0, os.path.join(REPO, "plots"))
from forage_report import stats as S  # noqa: E402

Z = sps.norm.ppf(0.975)


def t975(df):
    return sps.t.ppf(0.975, df)


class AggregatesTest(unittest.TestCase):
    def test_iqm(self):
        self.assertAlmostEqual(S.iqm([4, 1, 3, 2]), 2.5)                    # middle 2, 3
        self.assertAlmostEqual(S.iqm([10, 1, 7, 3, 5, 100, 2, 8]), 5.75)    # 3, 5, 7, 8
        self.assertAlmostEqual(S.iqm([1, 2, 9]), 4.0)                       # 3 seeds: none cut
        self.assertAlmostEqual(S.iqm([1, 2, 3, 4, 1000]), 3.0)              # 2, 3, 4
        np.testing.assert_allclose(S.iqm([[4, 1, 3, 2], [0, 0, 8, 8]]), [2.5, 4.0])

    def test_probability_of_improvement(self):
        # x = 1 beats 0; x = 2 ties 2 twice and beats 0; x = 3 beats all: (5 + 2/2) / 9.
        self.assertAlmostEqual(S.probability_of_improvement([1, 2, 3], [2, 2, 0]), 6 / 9)
        self.assertAlmostEqual(S.probability_of_improvement([2, 2, 0], [1, 2, 3]), 3 / 9)
        self.assertEqual(S.probability_of_improvement([1, 1], [1, 1, 1]), 0.5)
        self.assertEqual(S.probability_of_improvement([5, 6], [1, 2]), 1.0)
        self.assertAlmostEqual(S.probability_of_improvement([1, math.nan, 3], [2]), 0.5)

    def test_performance_profile(self):
        scores = [0.1, 0.5, 0.5, 0.9]
        np.testing.assert_allclose(S.performance_profile(scores, [0, 0.5, 0.9, -1]),
                                   [1.0, 0.25, 0.0, 1.0])  # strictly above tau

    def test_profile_band_is_clopper_pearson(self):
        scores = [0.2, 0.4, 0.4, 0.6, 0.8, 0.9, 0.95, 1.0, 0.1, 0.3]
        taus, ks = [-1, 0.15, 0.4, 0.85, 1.0], [10, 9, 5, 3, 0]
        lo, hi = S.profile_band(scores, taus)
        np.testing.assert_allclose(S.performance_profile(scores, taus), np.array(ks) / 10)
        for j, k in enumerate(ks):
            ci = sps.binomtest(k, 10).proportion_ci(confidence_level=0.95, method="exact")
            self.assertAlmostEqual(lo[j], ci.low, places=12)
            self.assertAlmostEqual(hi[j], ci.high, places=12)
        self.assertEqual((lo[-1], hi[0]), (0.0, 1.0))

    def test_iqm_ci(self):
        x = [40, 42, 45, 47, 50, 44, 39, 48]
        ci = S.iqm_ci(x)
        self.assertAlmostEqual(ci.est, (42 + 44 + 45 + 47) / 4)
        self.assertEqual((ci.n, ci.df), (8, 3))                 # keeps 4 seeds: 3 df
        self.assertAlmostEqual(ci.hi - ci.est, ci.est - ci.lo)
        self.assertAlmostEqual(ci.hi - ci.est, t975(3) * ci.se)
        self.assertGreater(ci.se, 0)
        again = S.iqm_ci(list(reversed(x)))                     # deterministic, order-free
        self.assertEqual((ci.lo, ci.hi), (again.lo, again.hi))
        self.assertEqual(S.iqm_ci([1, 2, 3, 4, 5]).df, 2)       # 5 seeds keep 3
        c = S.iqm_ci([7, 7, 7, 7, 7])
        self.assertEqual((c.est, c.lo, c.hi), (7, 7, 7))

    def test_poi_ci_wilson(self):
        # p = 1 from 3 seeds: Wilson's interval for 3 of 3, [1 / (1 + z^2 / 3), 1].
        ci = S.poi_ci([3, 4, 5], [1, 2, 2])
        self.assertEqual(ci.est, 1.0)
        self.assertAlmostEqual(ci.lo, 1 / (1 + Z * Z / 3))
        self.assertAlmostEqual(ci.hi, 1.0)
        # 3 seeds against 4: (6 wins + 2 ties / 2) / 12 = 7/12, Wilson with n = 3.
        p, n = 7 / 12, 3
        ci = S.poi_ci([1, 2, 3], [2, 2, 0, 2.5])
        self.assertAlmostEqual(ci.est, p)
        mid = (p + Z * Z / (2 * n)) / (1 + Z * Z / n)
        half = Z * math.sqrt(p * (1 - p) / n + Z * Z / (4 * n * n)) / (1 + Z * Z / n)
        self.assertAlmostEqual(ci.lo, mid - half)
        self.assertAlmostEqual(ci.hi, mid + half)
        self.assertTrue(ci.lo < p < ci.hi)


class IntervalsTest(unittest.TestCase):
    def test_diff_ci_is_welch(self):
        a, b = [1, 2, 3, 4], [2, 4, 6]
        # var(a) = 5/3, var(b) = 4: se^2 = 5/12 + 4/3 = 7/4; df = (7/4)^2 / ((5/12)^2 / 3 +
        # (4/3)^2 / 2) = (49/16) / (409/432).
        se, df = math.sqrt(7 / 4), (49 / 16) / (409 / 432)
        ci = S.diff_ci(a, b)
        self.assertAlmostEqual(ci.est, -1.5)
        self.assertAlmostEqual(ci.se, se)
        self.assertAlmostEqual(ci.df, df)
        self.assertAlmostEqual(ci.lo, -1.5 - t975(df) * se)
        self.assertAlmostEqual(ci.hi, -1.5 + t975(df) * se)
        ref = sps.ttest_ind(a, b, equal_var=False)
        self.assertAlmostEqual(ci.est / ci.se, ref.statistic)

    def test_contrast_ci(self):
        g = [[1, 3], [2, 4, 6], [10, 11, 12, 13]]
        w = [0.5, 0.5, -1]
        # means 2, 4, 11.5; var 2, 4, 5/3: terms 0.25 * 2/2, 0.25 * 4/3, 5/12.
        terms = [0.25, 1 / 3, 5 / 12]
        se2 = sum(terms)
        est, se, d = S.contrast(g, w)
        self.assertAlmostEqual(est, 3 - 11.5)
        self.assertAlmostEqual(se, math.sqrt(se2))
        self.assertEqual(d, 1)          # 2 vs 4 seeds: Hsu's df, min(n) - 1
        self.assertAlmostEqual(S.contrast(g[1:], w[1:])[2],     # 3 vs 4: Welch
                               sum(terms[1:]) ** 2 / (terms[1] ** 2 / 2 + terms[2] ** 2 / 3))
        ci = S.contrast_ci(g, w)
        self.assertTrue(ci.why.startswith("too few seeds (2, need 3)"))  # one cell has 2
        g[0].append(2)                  # now mean 2, var 1: term 0.25 / 3
        terms[0] = 0.25 / 3
        se2 = sum(terms)
        df = se2 ** 2 / (terms[0] ** 2 / 2 + terms[1] ** 2 / 2 + terms[2] ** 2 / 3)
        ci = S.contrast_ci(g, w)
        self.assertAlmostEqual(ci.lo, -8.5 - t975(df) * math.sqrt(se2))
        self.assertAlmostEqual(ci.hi, -8.5 + t975(df) * math.sqrt(se2))

    def test_mean_ci_constant(self):
        ci = S.mean_ci([3, 3, 3])
        self.assertEqual((ci.lo, ci.hi, ci.se, ci.df), (3, 3, 0, math.inf))

    def test_slope_weights(self):
        np.testing.assert_allclose(S.slope_weights([0, 1, 2]), [-0.5, 0, 0.5])
        # xs 1, 2, 4: deviations -4/3, -1/3, 5/3, sum of squares 14/3.
        w = S.slope_weights([1, 2, 4])
        np.testing.assert_allclose(w, [-2 / 7, -1 / 14, 5 / 14])
        self.assertAlmostEqual(w.sum(), 0)
        self.assertAlmostEqual(np.dot(w, [1, 2, 4]), 1)
        groups = [[0.9, 1.1, 1.0], [1.4, 1.6, 1.5], [2.4, 2.6, 2.5]]
        slope = np.polyfit([1, 2, 4], [1.0, 1.5, 2.5], 1)[0]
        self.assertAlmostEqual(S.slope_ci([1, 2, 4], groups).est, slope)

    def test_ratio_ci_fieller(self):
        a, b = [9, 10, 11], [4, 5, 6]
        # means 10 and 5, va = vb = 1/3; df at r = 2: (1/3 + 4/3)^2 / ((1/3)^2/2 + (4/3)^2/2).
        df = (5 / 3) ** 2 / ((1 / 9) / 2 + (16 / 9) / 2)
        q2 = t975(df) ** 2
        A, B, C = 25 - q2 / 3, 50, 100 - q2 / 3
        r = math.sqrt(B * B - A * C)
        ci = S.ratio_ci(a, b)
        self.assertAlmostEqual(ci.est, 2.0)
        self.assertAlmostEqual(ci.df, df)
        self.assertAlmostEqual(ci.lo, (B - r) / A)
        self.assertAlmostEqual(ci.hi, (B + r) / A)
        # The same from the definition: at each end the t statistic of a - r b is q.
        for end in (ci.lo, ci.hi):
            self.assertAlmostEqual((10 - end * 5) ** 2, q2 * (1 / 3 + end * end / 3))
        # A denominator not clearly away from 0: unbounded.
        u = S.ratio_ci(a, [-1, 0, 1.5])
        self.assertEqual((u.lo, u.hi, u.why), (-math.inf, math.inf, "unbounded"))
        c = S.ratio_ci([2, 2, 2], [1, 1, 1])
        self.assertEqual((c.est, c.lo, c.hi), (2, 2, 2))

    def test_log_ratio_ci(self):
        e = math.e
        # logs 1, 2, 3 against 0, 1, 2: difference 1, se^2 = 2/3, df 4.
        ci = S.log_ratio_ci([e, e ** 2, e ** 3], [1, e, e ** 2])
        self.assertAlmostEqual(ci.est, e)
        self.assertAlmostEqual(ci.df, 4)
        self.assertAlmostEqual(ci.lo, math.exp(1 - t975(4) * math.sqrt(2 / 3)))
        self.assertAlmostEqual(ci.hi, math.exp(1 + t975(4) * math.sqrt(2 / 3)))


class HsuTest(unittest.TestCase):
    """Seed counts HSU_RATIO or more apart take Hsu's df, min(n) - 1; others keep Welch's."""

    def test_rule(self):
        self.assertEqual(S.HSU_RATIO, 1.5)
        for counts, want in (([3, 10], True), ([3, 5], True), ([10, 5, 3], True), ([5, 10], True),
                             ([3, 4], False), ([18, 17], False), ([18] * 6, False), ([3], False)):
            self.assertEqual(S.hsu(counts), want, counts)

    def test_diff_and_contrast(self):
        a, b = [1, 2, 4], [2, 4, 6, 1, 3, 5, 7, 2, 2, 9]
        ci = S.diff_ci(a, b)
        se = math.sqrt(np.var(a, ddof=1) / 3 + np.var(b, ddof=1) / 10)
        self.assertEqual(ci.df, 2)
        self.assertAlmostEqual(ci.se, se)
        self.assertAlmostEqual(ci.hi - ci.est, t975(2) * se)
        # A cell with weight 0 does not count: 3 vs 4 seeds, Welch.
        c = [4, 5, 7, 9]
        d = S.contrast([a, c, b], [1, -1, 0])[2]
        ta, tc = np.var(a, ddof=1) / 3, np.var(c, ddof=1) / 4
        self.assertAlmostEqual(d, (ta + tc) ** 2 / (ta * ta / 2 + tc * tc / 3))
        self.assertEqual(S.log_ratio_ci(np.exp(a), np.exp(b)).df, 2)

    def test_ratio(self):
        a, b = [9, 10, 12], [4, 5, 6, 5, 4.5]
        ci = S.ratio_ci(a, b)
        self.assertEqual(ci.df, 2)
        q2 = t975(2) ** 2
        for end in (ci.lo, ci.hi):   # at each end the t statistic of a - r b is t(2)
            self.assertAlmostEqual((np.mean(a) - end * np.mean(b)) ** 2,
                                   q2 * (np.var(a, ddof=1) / 3 + end * end * np.var(b, ddof=1) / 5))


class BoundedMeanTest(unittest.TestCase):
    def test_wilson_with_design_effect(self):
        # Wins of 50: u = 0.8, 0.9, 1.0; mean 0.9, var 0.01, v = 0.01 / 3, q = t(2).
        q, v = t975(2), 0.01 / 3
        k = q * q * v / 0.09
        mid, half = (0.9 + k / 2) / (1 + k), math.sqrt(q * q * v + k * k / 4) / (1 + k)
        ci = S.mean_ci([40, 45, 50], bounds=(0, 50))
        self.assertAlmostEqual(ci.est, 45)
        self.assertAlmostEqual(ci.lo, 50 * (mid - half))
        self.assertAlmostEqual(ci.hi, 50 * (mid + half))
        self.assertEqual(ci.df, 2)
        self.assertLess(ci.hi, 50)                   # inside the bounds, unlike the t
        self.assertGreater(S.mean_ci([40, 45, 50]).hi, 50)
        self.assertLess(ci.lo, S.mean_ci([40, 45, 50]).lo)   # longer towards the middle
        # The same on another scale (percent) and with the bounds shifted.
        pc = S.mean_ci([80, 90, 100], bounds=(0, 100))
        self.assertAlmostEqual(pc.lo, 2 * ci.lo)
        sh = S.mean_ci([-10, -5, 0], bounds=(-50, 0))
        self.assertAlmostEqual(sh.lo, ci.lo - 50)

    def test_no_interval(self):
        for x in ([50, 50, 50], [0, 0, 0, 0]):
            ci = S.mean_ci(x, bounds=(0, 50))
            self.assertFalse(ci.defined())
            self.assertEqual(ci.why, "all seeds at a bound")
            self.assertTrue(math.isnan(S.p_greater([x], [1.0], 25, bounds=(0, 50))))
        c = S.mean_ci([30, 30, 30], bounds=(0, 50))      # no spread inside: as the t
        self.assertEqual((c.lo, c.hi), (30, 30))
        self.assertEqual(S.mean_ci([1, 2], bounds=(0, 50)).why, "too few seeds (2, need 3)")
        self.assertRaises(ValueError, S.mean_ci, [1, 2, 51], bounds=(0, 50))
        self.assertRaises(ValueError, S.p_greater, [[1, 2, 3], [1, 2, 3]], [1, -1], 0, (0, 50))


class ConsistencyTest(unittest.TestCase):
    """A one-sided test at level a rejects exactly when the 1 - 2a interval excludes the
    threshold: at the interval's ends the p-value is a, inside it more, outside less."""

    @staticmethod
    def samples():
        """(groups, weights): Welch (4 vs 5, one cell), Hsu (3 vs 10, 3 vs 5, six cells
        3/10/5)."""
        rng = np.random.default_rng(7)
        return [([rng.normal(5, 1, 4), rng.normal(3, 2, 5)], [1.0, -1.0]),
                ([rng.normal(5, 3, 3), rng.normal(3, 1, 10)], [1.0, -1.0]),
                ([rng.normal(5, 1, 3), rng.normal(3, 1, 5)], [1.0, -1.0]),
                ([rng.normal(i, 1, n) for i, n in enumerate([3, 10, 5] * 2)],
                 S.slope_weights(range(6))),
                ([rng.normal(2, 1, 18)], [1.0])]

    def check(self, p_greater, p_less, ci, a):
        for end, p in ((ci.lo, p_greater), (ci.hi, p_less)):
            self.assertAlmostEqual(p(end), a, delta=1e-9)
        eps = 1e-6 * (ci.hi - ci.lo)
        self.assertTrue(p_greater(ci.lo - eps) < a < p_greater(ci.lo + eps))
        self.assertTrue(p_less(ci.hi + eps) < a < p_less(ci.hi - eps))

    def test_contrasts(self):
        for g, w in self.samples():
            for a in (0.01, 0.025, 0.05, 0.1):
                ci = S.contrast_ci(g, w, level=1 - 2 * a)
                self.assertEqual(ci.df, S.contrast(g, w)[2])
                self.check(lambda t: S.p_greater(g, w, t), lambda t: S.p_less(g, w, t), ci, a)

    def test_bounded_mean(self):
        for x in ([40, 45, 50], [48, 50, 50, 49, 50], [30, 41, 35, 44]):
            b = (0, 50)
            for a in (0.01, 0.025, 0.05, 0.1):
                ci = S.mean_ci(x, level=1 - 2 * a, bounds=b)
                self.check(lambda t: S.p_greater([x], [1.0], t, b),
                           lambda t: S.p_less([x], [1.0], t, b), ci, a)
            self.assertEqual(S.p_greater([x], [1.0], 0, b), 0.0)       # at the bound
            self.assertEqual(S.p_less([x], [1.0], 50.5, b), 0.0)       # beyond it

    def test_ratio_with_hsu(self):
        """Fieller's set is {r: the t test of a - r b does not reject}: with Hsu's df (fixed),
        the ends are where p_less / p_greater of the contrast (1, -r) equal a."""
        rng = np.random.default_rng(8)
        a, b = rng.normal(12, 3, 3), rng.normal(10, 1, 10)
        for alpha in (0.025, 0.05):
            ci = S.ratio_ci(a, b, level=1 - 2 * alpha)
            self.assertEqual(ci.df, 2)
            self.assertAlmostEqual(S.p_greater([a, b], [1, -ci.lo]), alpha, delta=1e-9)
            self.assertAlmostEqual(S.p_less([a, b], [1, -ci.hi]), alpha, delta=1e-9)


class ConfirmatoryDesignTest(unittest.TestCase):
    """suites/confirmatory/plan.toml: one-sided Welch t tests of linear contrasts, 18 seeds a
    cell. At equal counts neither Hsu's df nor the bounded interval applies: contrast(), the
    p-values and the intervals are Welch's, checked against scipy and the formula."""

    def test_equal_18(self):
        rng = np.random.default_rng(18)
        for _ in range(20):
            sd = rng.uniform(0.5, 20, 6)
            g = [rng.normal(rng.uniform(0, 100), s, 18) for s in sd]
            for w in ([1.0], [1.0, -1.0], S.slope_weights([1, 2, 2.32, 3, 3.32]),
                      [1.0, -0.2], np.r_[np.ones(3), -np.ones(3)] / 3):
                gg = g[:len(w)]
                terms = np.array([wi * wi * np.var(x, ddof=1) / 18 for wi, x in zip(w, gg)])
                df = terms.sum() ** 2 / np.sum(terms ** 2 / 17)
                est, se, d = S.contrast(gg, w)
                self.assertAlmostEqual(d, df, delta=1e-9 * df)
                self.assertAlmostEqual(se, math.sqrt(terms.sum()), delta=1e-12 * se)
                ci = S.contrast_ci(gg, w)
                self.assertAlmostEqual(ci.hi - ci.est, t975(df) * se, delta=1e-9 * se)
                for thr in (est - se, est + 2 * se):
                    p = sps.t.sf((est - thr) / se, df)
                    self.assertAlmostEqual(S.p_greater(gg, w, thr), p, delta=1e-12)
                    self.assertAlmostEqual(S.p_less(gg, w, thr), 1 - p, delta=1e-12)
            ref = sps.ttest_ind(g[0], g[1], equal_var=False, alternative="greater")
            self.assertAlmostEqual(S.p_greater(g[:2], [1, -1]), ref.pvalue, delta=1e-12)
            # Fieller with Welch df of a - r b at the estimate.
            a, b = g[0], g[1] + 300
            r = a.mean() / b.mean()
            ta, tb = np.var(a, ddof=1) / 18, r * r * np.var(b, ddof=1) / 18
            self.assertAlmostEqual(S.ratio_ci(a, b).df, (ta + tb) ** 2 / (ta ** 2 + tb ** 2) * 17)


class TestsTest(unittest.TestCase):
    # One cell [1, 2, 3]: mean 2, se 1/sqrt(3), df 2, where the t cdf is
    # 1/2 + t / (2 sqrt(2 + t^2)).
    G, W = [[1, 2, 3]], [1.0]

    @staticmethod
    def cdf2(t):
        return 0.5 + t / (2 * math.sqrt(2 + t * t))

    def test_one_sided(self):
        t = 2 * math.sqrt(3)
        self.assertAlmostEqual(S.p_greater(self.G, self.W), 1 - self.cdf2(t))
        self.assertAlmostEqual(S.p_less(self.G, self.W), self.cdf2(t))
        self.assertAlmostEqual(S.p_greater(self.G, self.W, 1.0), 1 - self.cdf2(math.sqrt(3)))
        self.assertAlmostEqual(S.p_less(self.G, self.W, 2.5), self.cdf2(-0.5 * math.sqrt(3)))

    def test_tost_and_outside(self):
        s3 = math.sqrt(3)
        # Equivalence within 3: max(P(T > 5 sqrt 3), P(T < -sqrt 3)).
        self.assertAlmostEqual(S.p_tost(self.G, self.W, 3.0),
                               max(1 - self.cdf2(5 * s3), self.cdf2(-s3)))
        self.assertAlmostEqual(S.p_tost(self.G, self.W, 3.0), 0.5 - s3 / (2 * math.sqrt(5)))
        # Outside 1: twice the smaller of P(T > sqrt 3) and P(T < 3 sqrt 3).
        self.assertAlmostEqual(S.p_outside(self.G, self.W, 1.0), 2 * (1 - self.cdf2(s3)))
        self.assertEqual(S.p_outside(self.G, self.W, 100.0), 1.0)

    def test_constant_cells(self):
        g = [[2, 2, 2]]
        self.assertEqual((S.p_greater(g, [1]), S.p_less(g, [1])), (0.0, 1.0))
        self.assertEqual((S.p_greater(g, [1], 3), S.p_less(g, [1], 3)), (1.0, 0.0))

    def test_holm(self):
        # Sorted 0.005, 0.01, 0.03, 0.04 times 4, 3, 2, 1: 0.02, 0.03, 0.06, 0.04 -> 0.06
        # (running maximum), back in the input order.
        reject, adj = S.holm([0.01, 0.04, 0.03, 0.005])
        np.testing.assert_allclose(adj, [0.03, 0.06, 0.06, 0.02])
        self.assertEqual(list(reject), [True, False, False, True])
        np.testing.assert_allclose(S.holm([0.5, 0.8])[1], [1.0, 1.0])  # 2 x 0.5, then max
        reject, adj = S.holm([])
        self.assertEqual((reject.size, adj.size), (0, 0))


class TooFewSeedsTest(unittest.TestCase):
    def test_below_min_seeds(self):
        need = "too few seeds (2, need %d)" % S.MIN_SEEDS
        for ci in (S.mean_ci([1, 2]), S.mean_ci([1, math.nan, 2]), S.diff_ci([1, 2], [3, 4, 5]),
                   S.ratio_ci([1, 2, 3], [4, 5]), S.log_ratio_ci([1, 2], [1, 2, 3]),
                   S.slope_ci([0, 1], [[1, 2, 3], [2, 3]]), S.poi_ci([1, 2], [3, 4, 5])):
            self.assertFalse(ci.defined())
            self.assertEqual(ci.why, need)
            self.assertEqual(ci.err(), (0.0, 0.0))
            self.assertTrue(ci.fmt(1).endswith("[" + need + "]"), ci.fmt(1))
        self.assertAlmostEqual(S.mean_ci([1, 2]).est, 1.5)
        self.assertEqual(S.mean_ci([]).why, "no data")
        ci = S.iqm_ci([1, 2, 3, 4])
        self.assertEqual(ci.why, "too few seeds (4, need %d)" % S.IQM_MIN_SEEDS)
        self.assertAlmostEqual(ci.est, 2.5)
        self.assertEqual(S.poi_ci([1, 2], [0, 0, 0]).est, 1.0)
        mean, lo, hi = S.mean_curve_band([[1, 2], [3, 4]])
        self.assertEqual((lo, hi), (None, None))
        np.testing.assert_allclose(mean, [2, 3])


if __name__ == "__main__":
    unittest.main()
