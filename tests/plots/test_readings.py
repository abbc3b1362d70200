"""forage_report.readings: readings grouped by suite and cell (or optimiser), each claim
decided by the plan's rules (forage_report.claims), the report, the CSV and the figure."""

import csv
import os
import sys
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "plots"))
from forage_report import plan as planmod, readings  # noqa: E402
from synth import TempDirTest, quiet, write_run  # noqa: E402


def ep(wins):
    """Team totals of 50 episodes with `wins` wins over adversaries at 25."""
    return dict(team_eval=[30] * wins + [20] * (50 - wins), adv_eval=[25] * 50)

PLAN = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "suites",
                    "confirmatory", "plan.toml")


def explorer(seed):  # ally1 mostly Ra, a little spread between seeds
    return [(10, 2, 2), (10, 1, 30 + seed), (10, 2, 3), (10, 2, 3), (10, 2, 3)]


def no_explorer(seed):  # every agent alike, ally1 a hair ahead
    return [(10, 2, 2)] + [(10, 2, 2 + 0.01 * (seed + 1))] + [(10, 2, 2)] * 3


def run_args(root, out, figure=None):
    class A:
        pass
    a = A()
    a.root, a.out, a.figure, a.plan = root, out, figure, PLAN
    return a


class ReadingsTest(TempDirTest):
    def root(self):
        for seed in range(3):
            # SPEC: wins 10 of 50 and no explorer; the persistent lineage: wins 40, explorer.
            write_run(self.tmp, "readings", "spec", "sharing", seed, rewards=no_explorer(seed),
                      **ep(10 + seed))
            write_run(self.tmp, "readings", "lineage-persistent", "sharing", seed,
                      rewards=explorer(seed), **ep(40 + seed),
                      extra_config={"mutation": {"lineage": "persistent"}})
            # The combined cell: lineage-persistent's config again (a copy), its own row.
            write_run(self.tmp, "readings", "combined", "sharing", seed,
                      rewards=explorer(seed), **ep(40 + seed),
                      extra_config={"mutation": {"lineage": "persistent"}},
                      same_as="readings/lineage-persistent/seed-%d" % seed)
            # Wins above SPEC's by mean (11.7 against 11) but not beyond the seeds' noise.
            write_run(self.tmp, "readings", "moves-shuffled", "sharing", seed,
                      rewards=no_explorer(seed), **ep((7, 14, 14)[seed]),
                      extra_config={"env": {"move_order": "shuffled"}})
            for approach, wins in (("sharing", 5), ("marl", 30), ("centralised", 5)):
                write_run(self.tmp, "readings-optimizer", "sgd-" + approach, approach, seed,
                          lr=0.01, **ep(wins + seed),
                          rewards=no_explorer(seed), extra_config={"dqn": {"optimizer": "sgd"}})
        return self.tmp

    def test_each_reading_its_claims(self):
        with quiet():
            rows = {r["reading"]: r for r in readings.audit(self.root(), planmod.load(PLAN))}
        self.assertEqual(set(rows), {"spec", "lineage-persistent", "moves-shuffled",
                                     "combined", "lr 0.01, sgd"})
        self.assertEqual(rows["combined"]["changes"], "mutation.lineage = persistent")
        self.assertEqual(rows["combined"]["n"], 3)
        spec, lineage, sgd = rows["spec"], rows["lineage-persistent"], rows["lr 0.01, sgd"]
        self.assertEqual(spec["changes"], "SPEC's defaults")
        self.assertEqual(lineage["changes"], "mutation.lineage = persistent")
        self.assertIn("dqn.optimizer = sgd", sgd["changes"])
        self.assertEqual(spec["claims"]["a"].verdict, "does not hold")
        self.assertEqual(lineage["claims"]["a"].verdict, "holds")
        self.assertEqual(spec["claims"]["c"].verdict, "does not hold")
        self.assertEqual(lineage["claims"]["c"].verdict, "holds")
        # d and e only where every approach ran under the reading.
        self.assertEqual(spec["claims"]["d1"].verdict, "no data")
        self.assertEqual(sgd["claims"]["d1"].verdict, "holds")  # MARL wins most
        self.assertAlmostEqual(lineage["wins"].est, 82.0)  # 41 of 50
        self.assertGreater(rows["moves-shuffled"]["wins"].est, spec["wins"].est)
        # moves-shuffled is above SPEC only by noise: not a move toward the paper.
        self.assertEqual(readings.toward_paper(list(rows.values())),
                         [("lineage-persistent", ["a", "c", "wins"])])

    def test_report_csv_and_figure(self):
        out = os.path.join(self.tmp, "out", "readings")
        os.makedirs(os.path.dirname(out))
        with quiet():
            self.assertEqual(readings.run(run_args(self.root(), out, os.path.dirname(out))), 0)
        md = open(out + ".md").read()
        self.assertIn("| lineage-persistent | mutation.lineage = persistent | 3 |", md)
        self.assertIn("lineage-persistent (a, c, wins)", md)
        with open(out + ".csv") as f:
            got = {(r["reading"], r["claim"]): r["verdict"] for r in csv.DictReader(f)}
        self.assertEqual(got["lineage-persistent", "c"], "holds")
        self.assertEqual(got["lr 0.01, sgd", "d1"], "holds")
        self.assertNotIn(("spec", "d1"), got)
        self.assertTrue(os.path.getsize(os.path.join(os.path.dirname(out), "readings.png")) > 0)

    def test_no_runs_is_an_error(self):
        with quiet():
            self.assertEqual(readings.run(run_args(self.tmp, os.path.join(self.tmp, "r"))), 1)
        self.assertFalse(os.path.exists(os.path.join(self.tmp, "r.md")))


if __name__ == "__main__":
    unittest.main()
