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
        df = se2 ** 2 / (terms[0] ** 2 / 1 + terms[1] ** 2 / 2 + terms[2] ** 2 / 3)
        est, se, d = S.contrast(g, w)
        self.assertAlmostEqual(est, 3 - 11.5)
        self.assertAlmostEqual(se, math.sqrt(se2))
        self.assertAlmostEqual(d, df)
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
