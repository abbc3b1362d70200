"""Tests of the verdicts that decide (issue 14): the bootstrap through scipy.stats, the
equivalence verdicts against their margins, and the seeds to decide an undecided claim.

    cd /work/wt-verdicts && /usr/bin/python3 -m unittest discover -s tests/plots
"""

import csv
import math
import os
import sys
import unittest
from unittest import mock

import numpy as np
import scipy.stats

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(REPO, "plots"))
sys.path.insert(0, HERE)

import claims  # noqa: E402
import forage_results as R  # noqa: E402
import synth  # noqa: E402

# Zero-mean per-seed offsets: scaling them changes the spread, not the means.
Z1 = np.array([-2.0, -1.0, 0.0, 1.0, 2.0])
Z2 = np.array([1.0, -1.0, 2.0, -2.0, 0.0])


class ScipyBootstrapTest(unittest.TestCase):
    def test_same_ci_for_the_same_input_twice(self):
        a, b = 31 + 3 * Z1, 30 + 3 * Z2
        x, y = R.diff_ci(a, b), R.diff_ci(a.copy(), b.copy())
        self.assertEqual((x.est, x.lo, x.hi, x.se, x.n), (y.est, y.lo, y.hi, y.se, y.n))
        self.assertTrue(x.defined())
        self.assertLess(x.lo, x.est)
        self.assertLess(x.est, x.hi)

    def test_goes_through_scipy_percentile_independent_groups(self):
        a, b = 31 + 3 * Z1, 30 + 3 * Z2
        with mock.patch.object(scipy.stats, "bootstrap", wraps=scipy.stats.bootstrap) as boot:
            d = R.diff_ci(a, b)
        self.assertEqual(boot.call_count, 1)
        kw = boot.call_args.kwargs
        self.assertEqual(kw["method"], "percentile")
        self.assertFalse(kw["paired"])
        self.assertTrue(kw["vectorized"])
        self.assertEqual(kw["n_resamples"], R.N_BOOT)
        self.assertEqual(kw["confidence_level"], R.LEVEL)
        # The same interval as scipy's own, called here with the documented arguments.
        ref = scipy.stats.bootstrap((a, b), lambda x, y, axis: x.mean(axis) - y.mean(axis),
                                    n_resamples=R.N_BOOT, method="percentile", paired=False,
                                    vectorized=True, confidence_level=0.95,
                                    random_state=np.random.default_rng(R.BOOT_SEED))
        self.assertAlmostEqual(d.lo, ref.confidence_interval.low, places=12)
        self.assertAlmostEqual(d.hi, ref.confidence_interval.high, places=12)
        self.assertAlmostEqual(d.se, ref.standard_error, places=12)

    def test_nan_interval_with_one_seed(self):
        m = R.mean_ci([3.0])
        self.assertEqual(m.est, 3.0)
        self.assertTrue(math.isnan(m.lo) and math.isnan(m.hi))
        self.assertFalse(m.defined())
        d = R.diff_ci([1.0, 2.0, 3.0], [4.0])
        self.assertEqual(d.est, -2.0)
        self.assertFalse(d.defined())
        self.assertEqual(d.n, 1)

    def test_degenerate_distribution_keeps_the_estimate(self):
        for ci in (R.mean_ci([0.1] * 5), R.diff_ci([0.3] * 4, [0.1] * 4),
                   R.ratio_ci([0.7] * 3, [0.1] * 3)):
            self.assertTrue(ci.defined())
            self.assertLessEqual(ci.lo, ci.est)
            self.assertGreaterEqual(ci.hi, ci.est)

    def test_se_is_the_spread_of_the_bootstrap(self):
        # The same resamples (fixed seed): twice the spread, exactly twice the SE.
        s1, s2 = R.mean_ci(10 + Z1).se, R.mean_ci(10 + 2 * Z1).se
        self.assertGreater(s1, 0.0)
        self.assertAlmostEqual(s2, 2 * s1, places=9)
        self.assertTrue(math.isnan(R.mean_ci([1.0]).se))


class EquivalenceRuleTest(unittest.TestCase):
    def test_rule(self):
        ci = lambda e, lo, hi: R.CI(e, lo, hi, 5)  # noqa: E731
        eq = claims.verdict_equivalent
        self.assertEqual(eq(ci(0, -4.9, 4.9), 5), claims.EQUIV)
        self.assertEqual(eq(ci(0, -5.0, 4.0), 5), claims.UNDECIDED)   # touches -delta
        self.assertEqual(eq(ci(3, 1, 6), 5), claims.UNDECIDED)
        self.assertEqual(eq(ci(7, 5, 9), 5), claims.NOT_EQUIV)
        self.assertEqual(eq(ci(-7, -9, -5), 5), claims.NOT_EQUIV)
        self.assertEqual(eq(R.CI(1, math.nan, math.nan, 1), 5), claims.UNDECIDED)
        self.assertEqual(eq(None, 5), claims.NODATA)

    def test_conjunction(self):
        E, N, U = claims.EQUIV, claims.NOT_EQUIV, claims.UNDECIDED
        self.assertEqual(claims.equivalence_all([E, U]), E)
        self.assertEqual(claims.equivalence_all([N, E]), E)
        self.assertEqual(claims.equivalence_all([N, N]), N)
        self.assertEqual(claims.equivalence_all([N, U]), U)
        self.assertEqual(claims.equivalence_all([U, claims.NODATA]), claims.NODATA)


def flat_root(root, marl_wins=30, centralised_wins=30, shared_wins=30, scale=1.0,
              centralised_scale=None):
    """Every sharing split and every approach winning `30 + scale * offset` (seed offsets
    synth.NOISE), except the approaches given other wins."""
    cs = scale if centralised_scale is None else centralised_scale
    for L, E in synth.SPLITS:
        for s in range(5):
            t, a = synth.episodes(int(30 + scale * synth.NOISE[s]), win_value=30, loss_value=20)
            synth.write_run(root, "sharing", "L%d-E%d" % (L, E), "sharing", s, lifetimes=L,
                            epl=E, team_eval=t, adv_eval=a, rewards=[(10, 10, 10)] * 5)
    for name, w, k in (("marl", marl_wins, scale), ("centralised", centralised_wins, cs),
                       ("shared-dqn", shared_wins, scale)):
        for s in range(5):
            t, a = synth.episodes(int(w + k * synth.NOISE[(s + 1) % 5]), win_value=30,
                                  loss_value=20)
            synth.write_run(root, "approaches", name, name, s, team_eval=t, adv_eval=a,
                            rewards=[(10, 10, 10)] * 5)


MARGIN_CLAIMS = ("b1", "b2", "b3", "d1", "d2", "d3", "x1")


class EquivalenceClaimsTest(synth.TempDirTest):
    def run_claims(self, root):
        out = os.path.join(self.tmp, "report", "claims")
        with synth.quiet():
            rows_by_lr, _ = claims.run(root, out, (10, 40))
        return {r["id"]: r for r in rows_by_lr[0.001]}, out

    def test_identical_cells_with_small_spread_are_equivalent(self):
        root = os.path.join(self.tmp, "flat")
        flat_root(root)
        rows, out = self.run_claims(root)
        for cid in MARGIN_CLAIMS:
            self.assertEqual(rows[cid]["equivalence"], claims.EQUIV, (cid, rows[cid]))
            # Decided (equivalent): no seeds to decide.
            self.assertIsNone(rows[cid]["seeds_to_decide"], cid)
        # The margins, by their rules: E/10 wins; b1 over log2(2)..log2(10); d2 a tenth of
        # an equal share (0.1 x 100^2 / 10 agents / 10).
        self.assertEqual(rows["d1"]["delta"], 5.0)
        self.assertAlmostEqual(rows["b1"]["delta"], 5.0 / math.log2(5.0))
        self.assertAlmostEqual(rows["d2"]["delta"], 10.0)
        for cid in ("a", "c", "e1", "e2"):
            self.assertEqual(rows[cid]["equivalence"], "")
            self.assertIsNone(rows[cid]["delta"])
        with open(out + ".csv") as f:
            table = {r["id"]: r for r in csv.DictReader(f) if r["lr"] == "0.001"}
        self.assertEqual(table["d3"]["equivalence"], claims.EQUIV)
        self.assertEqual(table["d3"]["delta"], "5")
        self.assertEqual(table["d3"]["seeds_to_decide"], "")
        with open(out + ".md") as f:
            md = f.read()
        self.assertIn("## Equivalence and seeds to decide", md)
        self.assertIn("None: every claim with a margin is decided", md)
        # The rule comes before any claim's number.
        self.assertLess(md.index("Equivalence (the rule"), md.index("## Claims"))

    def test_large_difference_is_not_equivalent(self):
        root = os.path.join(self.tmp, "apart")
        flat_root(root, marl_wins=45, centralised_wins=12)
        rows, _ = self.run_claims(root)
        self.assertEqual(rows["d1"]["equivalence"], claims.NOT_EQUIV)
        self.assertEqual(rows["d1"]["verdict"], claims.HOLDS)
        self.assertEqual(rows["d3"]["equivalence"], claims.NOT_EQUIV)
        self.assertEqual(rows["d3"]["verdict"], claims.FAILS)
        self.assertIsNone(rows["d3"]["seeds_to_decide"])
        # A large difference with a large spread: not equivalent or undecided, never
        # equivalent; d3 with a CI that includes 0 is then undecided, with a count.
        root = os.path.join(self.tmp, "apart-wide")
        flat_root(root, centralised_wins=26, centralised_scale=9.0)
        rows, _ = self.run_claims(root)
        self.assertIn(rows["d3"]["equivalence"], (claims.NOT_EQUIV, claims.UNDECIDED))
        self.assertEqual(rows["d3"]["equivalence"], claims.UNDECIDED, rows["d3"])
        self.assertEqual(rows["d3"]["verdict"], claims.HOLDS)   # the CI includes 0 ...
        self.assertGreater(rows["d3"]["seeds_to_decide"], 5)    # ... but decides nothing


class SeedsToDecideTest(unittest.TestCase):
    def undecided(self, k, delta=5.0):
        d = R.diff_ci(31 + k * Z1, 30 + k * Z2)
        return claims.decide({"verdict": claims.verdict_greater(d, 0.0)}, [("D", d)], delta), d

    def test_shrinks_with_the_spread(self):
        counts = []
        for k in (8.0, 6.0, 4.0, 3.0):
            r, d = self.undecided(k)
            self.assertAlmostEqual(d.est, 1.0)
            self.assertEqual(r["equivalence"], claims.UNDECIDED, k)
            self.assertEqual(r["verdict"], claims.NS, k)
            counts.append(r["seeds_to_decide"])
        self.assertTrue(all(c > 5 for c in counts), counts)
        self.assertEqual(counts, sorted(counts, reverse=True))
        self.assertEqual(len(set(counts)), len(counts), counts)

    def test_the_projection(self):
        # m is the smallest count above n with z SE sqrt(n/m) below delta - |est| (here the
        # nearer bound: |est| = 1, delta - |est| = 4).
        r, d = self.undecided(6.0)
        m = r["seeds_to_decide"]
        z = scipy.stats.norm.ppf(0.975)
        self.assertLess(z * d.se * math.sqrt(5.0 / m), 4.0)
        self.assertGreaterEqual(z * d.se * math.sqrt(5.0 / (m - 1)), 4.0)

    def test_empty_for_decided_claims(self):
        r, _ = self.undecided(1.0)                 # equivalent
        self.assertEqual(r["equivalence"], claims.EQUIV)
        self.assertIsNone(r.get("seeds_to_decide"))
        d = R.diff_ci(40 + Z1, 30 + Z2)            # holds
        r = claims.decide({"verdict": claims.verdict_greater(d, 0.0)}, [("D", d)], 5.0)
        self.assertEqual(r["verdict"], claims.HOLDS)
        self.assertIsNone(r.get("seeds_to_decide"))
        # One seed: undecided, but no spread to project from.
        d = R.diff_ci([31.0], [30.0])
        r = claims.decide({"verdict": claims.verdict_greater(d, 0.0)}, [("D", d)], 5.0)
        self.assertEqual(r["equivalence"], claims.UNDECIDED)
        self.assertIsNone(r["seeds_to_decide"])

    def test_conjunction_decided_by_one_part(self):
        # Part 1 undecided with a negative estimate (its direction alone fails the claim);
        # part 2 undecided and positive. The claim's count is at most part 1's.
        p1 = R.diff_ci(28 + 4 * Z1, 30 + 4 * Z2)
        p2 = R.diff_ci(31 + 8 * Z1, 30 + 8 * Z2)
        v = claims.verdict_all([claims.verdict_greater(p1, 0), claims.verdict_greater(p2, 0)])
        self.assertEqual(v, claims.NS)
        r = claims.decide({"verdict": v}, [("p1", p1), ("p2", p2)], 5.0)
        self.assertEqual(r["equivalence"], claims.UNDECIDED)
        self.assertEqual(r["seeds_to_decide"], claims.seeds_for(p1, 5.0))
        self.assertLess(r["seeds_to_decide"], claims.seeds_for(p2, 5.0))


if __name__ == "__main__":
    unittest.main()
