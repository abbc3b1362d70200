"""forage_report.budget: wins per approach and training budget, the differences from model
sharing, the ranking at each budget and whether it changes, the CSV and the figure."""

import csv
import os
import sys
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "plots"))
from forage_report import budget  # noqa: E402
from synth import TempDirTest, quiet, write_run  # noqa: E402


def ep(wins):
    """Team totals of 50 episodes with `wins` wins over adversaries at 25."""
    return dict(team_eval=[30] * wins + [20] * (50 - wins), adv_eval=[25] * 50)


class BudgetTest(TempDirTest):
    def root(self, centralised_800=10):
        # sharing 30 / 32, centralised 5 then centralised_800: the order flips when > 32.
        for seed in range(3):
            for lifetimes, sharing, central in ((10, 30, 5), (20, 32, centralised_800)):
                write_run(self.tmp, "budget", "sharing,%d" % (40 * lifetimes), "sharing", seed,
                          lifetimes=lifetimes, **ep(sharing + seed))
                write_run(self.tmp, "budget", "centralised,%d" % (40 * lifetimes),
                          "centralised", seed, lifetimes=lifetimes, **ep(central + seed),
                          cost={"train_cpu_s": 100.0 * lifetimes})
        # A run of another suite is not read.
        write_run(self.tmp, "approaches", "sharing", "sharing", 0, **ep(50))
        return self.tmp

    def test_cells_differences_and_ranking(self):
        with quiet():
            rs = budget.rows(self.root())
        got = {(r["approach"], r["training_episodes"]): r for r in rs}
        self.assertEqual(set(got), {("sharing", 400), ("sharing", 800),
                                    ("centralised", 400), ("centralised", 800)})
        self.assertAlmostEqual(got["sharing", 400]["wins_mean"], 31.0)
        self.assertEqual(got["sharing", 400]["seeds"], 3)
        self.assertAlmostEqual(got["centralised", 400]["diff_vs_sharing"], -25.0)
        self.assertTrue(got["centralised", 400]["diff"].hi < 0)
        self.assertAlmostEqual(got["centralised", 800]["train_cpu_s_mean"], 2000.0)
        self.assertEqual(got["sharing", 800]["rank"], 1)
        self.assertEqual(budget.ranking_changes(rs), [])

    def test_a_ranking_that_changes_is_said(self):
        with quiet():
            rs = budget.rows(self.root(centralised_800=40))
        self.assertEqual(budget.ranking_changes(rs), [(400, 800, [("sharing", "centralised")])])
        md = budget.report(rs)
        self.assertIn("sharing and centralised swap from 400 to 800 episodes", md)
        # centralised 40-42 against sharing 32-34 at 800: the reversal is resolved too.
        self.assertIn("sharing > centralised at 400 and centralised > sharing at 800", md)

    def test_tied_means_are_no_order(self):
        # centralised at 800 has sharing's wins exactly: a tie, shown as such, not a swap.
        with quiet():
            rs = budget.rows(self.root(centralised_800=32))
        self.assertEqual(budget.rankings(rs), [(400, [["sharing"], ["centralised"]]),
                                               (800, [["centralised", "sharing"]])])
        self.assertEqual(budget.ranking_changes(rs), [])
        md = budget.report(rs)
        self.assertIn("- 800 episodes: centralised = sharing", md)
        self.assertIn("no pair swaps", md)

    def test_resolved_differences_and_their_changes(self):
        with quiet():
            rs = budget.rows(self.root())
        got = budget.resolved(rs)
        self.assertEqual([(b, [(x, y) for x, y, _ in pairs]) for b, pairs in got],
                         [(400, [("sharing", "centralised")]),
                          (800, [("sharing", "centralised")])])
        self.assertTrue(got[0][1][0][2].lo > 0)
        self.assertEqual(budget.resolved_changes(rs), [])
        self.assertIn("no resolved difference appears, disappears or reverses",
                      budget.report(rs))
        # centralised 31-33 against sharing 32-34 at 800: the difference is not resolved.
        with quiet():
            rs = budget.rows(self.root(centralised_800=31))
        self.assertEqual(budget.resolved(rs)[1], (800, []))
        self.assertEqual(budget.resolved_changes(rs),
                         [(400, 800, [("sharing", "centralised")], [], [])])
        self.assertIn("sharing > centralised is resolved at 400 and not at 800",
                      budget.report(rs))

    def test_report_csv_and_figure(self):
        out = os.path.join(self.tmp, "out", "budget")
        os.makedirs(os.path.dirname(out))
        with quiet():
            self.assertEqual(budget.main(["--root", self.root(), "--out", out,
                                          "--figure", os.path.dirname(out)]), 0)
        with open(out + ".md") as f:
            md = f.read()
        self.assertIn("| sharing | 31.0 [", md)
        self.assertIn("no pair swaps", md)
        with open(out + ".csv") as f:
            got = {(r["approach"], r["training_episodes"]): r for r in csv.DictReader(f)}
        self.assertEqual(got["centralised", "800"]["rank"], "2")
        self.assertTrue(os.path.getsize(os.path.join(os.path.dirname(out), "budget.png")) > 0)

    def test_a_cell_short_of_seeds_is_marked_incomplete(self):
        root = self.root()
        import shutil
        shutil.rmtree(os.path.join(root, "budget", "centralised,800", "seed-2"))
        with quiet():
            rs = budget.rows(root)
        self.assertEqual(budget.incomplete(rs), [("centralised", 800, 2)])
        md = budget.report(rs)
        self.assertIn("(2 seeds, incomplete)", md)
        self.assertIn("**Incomplete:** centralised at 800 (2 of 3)", md)
        with quiet():
            self.assertNotIn("Incomplete", budget.report(budget.rows(self.root())))

    def test_cpu_models_are_said_when_they_differ(self):
        import json
        root = self.root()
        with quiet():
            self.assertNotIn("more than one CPU", budget.report(budget.rows(root)))
        for seed in range(3):
            p = os.path.join(root, "budget", "sharing,800", "seed-%d" % seed, "manifest.json")
            with open(p) as f:
                m = json.load(f)
            m["cpu_model"] = "Intel Xeon"
            with open(p, "w") as f:
                json.dump(m, f)
        with quiet():
            md = budget.report(budget.rows(root))
        self.assertIn("more than one CPU", md)
        self.assertIn("800: Intel Xeon, None", md)

    def test_no_runs_is_an_error(self):
        with quiet():
            self.assertEqual(budget.main(["--root", self.tmp, "--out",
                                          os.path.join(self.tmp, "b")]), 1)
        self.assertFalse(os.path.exists(os.path.join(self.tmp, "b.md")))


if __name__ == "__main__":
    unittest.main()
