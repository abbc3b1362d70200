"""forage_report compare: a variant against a record, cell by cell.

    /usr/bin/python3 -m unittest tests/plots/test_compare.py   (from the repository root)
"""

import csv
import os
import subprocess
import sys
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(REPO, "plots"))
sys.path.insert(0, HERE)

from forage_report import compare  # noqa: E402
from synth import TempDirTest, episodes, quiet, write_run  # noqa: E402


class CompareTest(TempDirTest):
    def make(self, root, allies, wins_by_seed, extra=None):
        for s, w in enumerate(wins_by_seed):
            # A win is more per agent than the adversaries: 30 wins and 12 loses in a team
            # of 5 or of 3 against 25 for 5 adversaries.
            t, a = episodes(w, n=50, win_value=30, loss_value=12)
            write_run(root, "quick", "marl", "marl", s, team_eval=t, adv_eval=a,
                      rewards=[(10, 10, 10 + s)] * 5,
                      extra_config={"env": {"allies": allies}, **(extra or {})})

    def test_the_keys_that_differ_and_the_difference_with_its_interval(self):
        ref, new = os.path.join(self.tmp, "ref"), os.path.join(self.tmp, "new")
        self.make(ref, 4, [20, 22, 21, 23, 19])
        self.make(new, 2, [30, 31, 29, 32, 28], extra={"run": {"trace_eval": 3}})
        out = os.path.join(self.tmp, "out", "compare")
        with quiet():
            written = compare.write(ref, new, out)
        self.assertIn(out + ".png", written)
        md = open(out + ".md").read()
        self.assertIn("**Exploratory**", md)
        # env.allies differs; run.trace_eval (output only) and the seeds do not count.
        self.assertIn("env.allies: 4 -> 2", md)
        self.assertNotIn("trace_eval", md)
        rows = {r["measure"]: r for r in csv.DictReader(open(out + ".csv"))}
        wins = rows["win_rate"]
        # 30 of 50 against 21 of 50 on average: +18 points, the interval above zero.
        self.assertAlmostEqual(float(wins["difference"]), 18.0)
        self.assertGreater(float(wins["ci_lo"]), 0.0)
        self.assertEqual((wins["n_ref"], wins["n_new"]), ("5", "5"))
        self.assertIn("ra_share", rows)

    def test_no_cell_in_common_is_an_error_and_exit_2(self):
        ref, new = os.path.join(self.tmp, "ref"), os.path.join(self.tmp, "new")
        self.make(ref, 4, [20, 22, 21])
        t, a = episodes(10, n=50)
        write_run(new, "other", "sharing", "sharing", 0, team_eval=t, adv_eval=a)
        env = dict(os.environ, PYTHONPATH=os.path.join(REPO, "plots"))
        p = subprocess.run([sys.executable, "-m", "forage_report", "compare", ref, new],
                           env=env, capture_output=True, text=True)
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertIn("no cell in common", p.stderr)

    def test_against_pairs_cells_of_other_names(self):
        ref, new = os.path.join(self.tmp, "ref"), os.path.join(self.tmp, "new")
        self.make(ref, 4, [20, 22, 21, 23])
        for s, w in enumerate([30, 31, 29, 32]):
            t, a = episodes(w, n=50, win_value=30, loss_value=12)
            write_run(new, "quick", "iql-py", "iql-py", s, team_eval=t, adv_eval=a,
                      extra_config={"env": {"allies": 4}})
        out = os.path.join(self.tmp, "out", "against")
        with quiet():
            self.assertRaises(Exception, compare.write, ref, new, out)  # no cell in common
            compare.write(ref, new, out, against={"iql-py": "marl"})
        md = open(out + ".md").read()
        self.assertIn("cell: marl -> iql-py", md)
        rows = {r["measure"]: r for r in csv.DictReader(open(out + ".csv"))}
        # 30.5 of 50 against 21.5 of 50: +18 points.
        self.assertAlmostEqual(float(rows["win_rate"]["difference"]), 18.0, places=6)
        with quiet():
            with self.assertRaises(Exception) as e:
                compare.write(ref, new, out, against={"iql-py": "centralised"})
        self.assertIn("centralised", str(e.exception))
        self.assertEqual(compare.parse_against(["a=b,lr=0.1"]), {"a": "b,lr=0.1"})
        self.assertRaises(ValueError, compare.parse_against, ["a"])


if __name__ == "__main__":
    unittest.main()
