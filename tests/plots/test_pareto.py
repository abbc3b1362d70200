"""Tests of forage_report.pareto: success per unit of compute (wins against training CPU seconds
and bytes communicated, the Pareto frontier, pareto.csv / pareto.md and the section it adds
to the claims report).

    cd /work/main && /usr/bin/python3 -m unittest discover -s tests/plots -v

The synthetic root (synth.py) has known wins and costs per cell, so the frontier and every
number of pareto.csv are known by hand:

    cell            wins  CPU s (seeds)    bytes     CPU frontier  bytes frontier
    sharing 2x200    20   80, 80, 80       200,000   yes           no
    sharing 10x40    30   99, 100, 101   1,000,000   yes           yes
    sharing 20x20    25   150 x 3        2,000,000   no            no   (10x40 dominates)
    MARL             28   500 x 3                0   no            yes
    centralised      10   90 x 3        50,000,000   no            no
    shared-dqn       26   120 x 3                0   no            no   (MARL dominates)
"""

import contextlib
import csv
import io
import math
import os
import subprocess
import sys
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(REPO, "plots"))
sys.path.insert(0, HERE)

import forage_results as R  # noqa: E402
from forage_report import report  # noqa: E402
import synth  # noqa: E402
from forage_report import pareto  # noqa: E402

PLAN = os.path.join(REPO, "suites", "confirmatory", "plan.toml")
# The subcommand as a user runs it, plots/ on PYTHONPATH.
PARETO = [sys.executable, "-m", "forage_report", "pareto"]
ENV = dict(os.environ, PYTHONPATH=os.path.join(REPO, "plots"))

# (approach, (L, E) or None, wins, CPU seconds per seed, bytes_shared, central_obs_bytes)
CELLS = [
    ("sharing", (2, 200), 20, (80, 80, 80), 200000, 0),
    ("sharing", (10, 40), 30, (99, 100, 101), 1000000, 0),
    ("sharing", (20, 20), 25, (150, 150, 150), 2000000, 0),
    ("marl", None, 28, (500, 500, 500), 0, 0),
    ("centralised", None, 10, (90, 90, 90), 0, 50000000),
    ("shared-dqn", None, 26, (120, 120, 120), 0, 0),
]


def write_root(root, cells=CELLS, lr=0.001, suite="suite"):
    for approach, split, w, cpus, shared, central in cells:
        L, E = split or (10, 40)
        cell = "%s-%dx%d" % (approach, L, E) if split else approach
        for seed, cpu in enumerate(cpus):
            team, adv = synth.episodes(w)
            synth.write_run(root, suite, cell, approach, seed, lifetimes=L, epl=E, lr=lr,
                            team_eval=team, adv_eval=adv, train_episodes=5,
                            cost={"train_cpu_s": cpu, "bytes_shared": shared,
                                  "central_obs_bytes": central})


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def by_label(rows):
    return {(r["approach"], r["split"]): r for r in rows}


class FrontierTest(unittest.TestCase):
    def test_dominated_points_are_off_the_frontier(self):
        #        cheap+few  mid+most  dear+fewer  dear+most
        costs = [1.0, 2.0, 3.0, 4.0]
        wins = [5.0, 9.0, 7.0, 9.0]
        self.assertEqual(pareto.frontier(costs, wins), {0, 1})

    def test_ties_and_nan(self):
        # Equal cost: only the one with more wins; exact ties: the first; NaN never.
        self.assertEqual(pareto.frontier([1.0, 1.0, 2.0], [3.0, 4.0, 5.0]), {1, 2})
        self.assertEqual(pareto.frontier([0.0, 0.0], [2.0, 2.0]), {0})
        self.assertEqual(pareto.frontier([math.nan, 1.0], [9.0, 1.0]), {1})


class ParetoScriptTest(synth.TempDirTest):
    def setUp(self):
        super().setUp()
        self.root = os.path.join(self.tmp, "root")
        self.out = os.path.join(self.tmp, "out")
        write_root(self.root)

    def main(self, *args, root=None):
        """pareto.main in process: (exit code, stdout, stderr)."""
        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = pareto.main(["--root", root or self.root, "--out", self.out] + list(args))
        return rc, out.getvalue(), err.getvalue()

    def test_frontier_on_known_costs(self):
        rc, _, err = self.main()
        self.assertEqual(rc, 0, err)
        rows = by_label(read_rows(os.path.join(self.out, "pareto.csv")))
        on_cpu = {k for k, r in rows.items() if r["frontier_cpu"] == "1"}
        on_bytes = {k for k, r in rows.items() if r["frontier_bytes"] == "1"}
        self.assertEqual(on_cpu, {("sharing", "2x200"), ("sharing", "10x40")})
        self.assertEqual(on_bytes, {("marl", ""), ("sharing", "10x40")})
        # 20x20 costs more than 10x40 in both and wins fewer: on neither frontier.
        self.assertNotIn(("sharing", "20x20"), on_cpu | on_bytes)

    def test_the_frontier_check_can_fail(self):
        # The same root with 20x20 winning the most: it joins the CPU frontier, so the test
        # above would fail if pareto.py ignored wins.
        cells = [c if c[1] != (20, 20) else c[:2] + (45,) + c[3:] for c in CELLS]
        root = os.path.join(self.tmp, "root2")
        write_root(root, cells)
        rc, _, err = self.main(root=root)
        self.assertEqual(rc, 0, err)
        rows = by_label(read_rows(os.path.join(self.out, "pareto.csv")))
        self.assertEqual(rows["sharing", "20x20"]["frontier_cpu"], "1")

    def test_cpu_compares_only_the_seeds_every_point_has(self):
        # Seeds 3-4 added to sharing 10x40 on another day, at three times the CPU: its wins
        # pool all five seeds, its CPU seconds the three every point has.
        for seed in (3, 4):
            team, adv = synth.episodes(30)
            synth.write_run(self.root, "suite", "sharing-10x40", "sharing", seed,
                            team_eval=team, adv_eval=adv, train_episodes=5,
                            cost={"train_cpu_s": 300, "bytes_shared": 1000000,
                                  "central_obs_bytes": 0})
        rc, _, err = self.main()
        self.assertEqual(rc, 0, err)
        r = by_label(read_rows(os.path.join(self.out, "pareto.csv")))["sharing", "10x40"]
        self.assertEqual((int(r["seeds"]), int(r["cpu_seeds"])), (5, 3))
        self.assertAlmostEqual(float(r["train_cpu_s_mean"]), 100.0)
        with open(os.path.join(self.out, "pareto.md")) as f:
            self.assertIn("| 5 (CPU: 3) |", f.read())

    def test_csv_numbers_are_the_runs(self):
        rc, _, err = self.main()
        self.assertEqual(rc, 0, err)
        rows = read_rows(os.path.join(self.out, "pareto.csv"))
        self.assertEqual(tuple(rows[0].keys()), pareto.CSV_FIELDS)
        self.assertEqual(len(rows), len(CELLS))  # one row per point, 10x40 once
        rows = by_label(rows)
        r = rows["sharing", "10x40"]
        self.assertEqual(int(r["seeds"]), 3)
        self.assertAlmostEqual(float(r["wins_mean"]), 30.0)
        self.assertAlmostEqual(float(r["train_cpu_s_mean"]), 100.0)
        self.assertLess(float(r["train_cpu_s_lo"]), 100.0)
        self.assertGreater(float(r["train_cpu_s_hi"]), 100.0)
        self.assertAlmostEqual(float(r["bytes"]), 1e6)
        self.assertAlmostEqual(float(r["wins_per_cpu_hour"]), 30.0 / (100.0 / 3600.0))  # 1080
        self.assertAlmostEqual(float(r["wins_per_mb"]), 30.0)
        c = rows["centralised", ""]
        self.assertAlmostEqual(float(c["bytes"]), 5e7)
        self.assertAlmostEqual(float(c["wins_per_mb"]), 10.0 / 50.0)
        self.assertAlmostEqual(float(c["wins_per_cpu_hour"]), 400.0)
        # Nothing communicated: no wins per MB (empty in the CSV, "-" in the table).
        self.assertEqual(rows["marl", ""]["wins_per_mb"], "")
        self.assertEqual(rows["shared-dqn", ""]["wins_per_mb"], "")
        with open(os.path.join(self.out, "pareto.md")) as f:
            md = f.read()
        self.assertIn("| sharing | 10x40 | 0.001 | 3 | 30.0 [30.0, 30.0] | 100.0 [", md)
        self.assertIn("| 1,000,000 | 1,080 | 30 | CPU, bytes |", md)
        marl = next(line for line in md.splitlines() if line.startswith("| MARL |"))
        self.assertEqual(marl.split("|")[9].strip(), "-")
        for ext in ("png", "pdf"):
            self.assertGreater(os.path.getsize(os.path.join(self.out, "pareto." + ext)), 1000)

    def test_absent_approach_is_absent(self):
        root = os.path.join(self.tmp, "root3")
        write_root(root, [c for c in CELLS if c[0] in ("sharing", "marl")])
        rc, _, err = self.main(root=root)
        self.assertEqual(rc, 0, err)
        rows = read_rows(os.path.join(self.out, "pareto.csv"))
        self.assertEqual({r["approach"] for r in rows}, {"sharing", "marl"})
        with open(os.path.join(self.out, "pareto.md")) as f:
            md = f.read()
        self.assertNotIn("centralised |", md)
        self.assertNotIn("shared-dqn |", md)
        self.assertTrue(os.path.exists(os.path.join(self.out, "pareto.png")))

    def test_compare_split_and_other_learning_rates(self):
        # The comparison split is an option; a second learning rate gets its own figure.
        write_root(self.root, CELLS[:2], lr=0.01, suite="other-lr")
        rc, _, err = self.main("--compare-split", "2,200")
        self.assertEqual(rc, 0, err)
        self.assertTrue(os.path.exists(os.path.join(self.out, "pareto_lr0.01.png")))
        rows = read_rows(os.path.join(self.out, "pareto.csv"))
        self.assertEqual([r["split"] for r in rows if r["lr"] == "0.01"], ["2x200", "10x40"])
        self.assertEqual(rows[0]["split"], "2x200")  # the approaches first, at 2 x 200

    def test_empty_root_is_a_one_line_error(self):
        empty = os.path.join(self.tmp, "empty")
        os.makedirs(empty)
        for root in (empty, os.path.join(self.tmp, "missing")):
            with self.subTest(root=root):
                rc, _, err = self.main(root=root)
                self.assertEqual(rc, 1)
                errors = [line for line in err.splitlines() if line.startswith("error:")]
                self.assertEqual(len(errors), 1, err)
                self.assertIn(root, errors[0])
                self.assertNotIn("Traceback", err)
        with self.assertRaises(R.ResultsError):
            pareto.make(empty, self.out)
        # The script itself: exit status 1, one line on stderr.
        p = subprocess.run(PARETO + ["--root", empty, "--out", self.out],
                           capture_output=True, text=True, env=ENV)
        self.assertEqual(p.returncode, 1, p.stderr)
        self.assertEqual(len(p.stderr.strip().splitlines()), 1, p.stderr)
        self.assertIn("no complete runs", p.stderr)


class ClaimsSectionTest(synth.TempDirTest):
    def test_claims_report_ends_with_the_section(self):
        root = os.path.join(self.tmp, "root")
        write_root(root)
        out = os.path.join(self.tmp, "out", "claims")
        with synth.quiet(), contextlib.redirect_stdout(io.StringIO()):
            report.write(root, out, PLAN, suites=None)
        with open(out + ".md") as f:
            md = f.read()
        heads = [line for line in md.splitlines() if line.startswith("## ")]
        self.assertEqual(heads[-1], "## Success per unit of compute (beyond the paper)")
        section = md.split(heads[-1])[1]
        self.assertIn("| 1,000,000 | 1,080 | 30 | CPU, bytes |", section)
        # claims.csv is unchanged: only the claims, no rows of the new section.
        with open(out + ".csv", newline="") as f:
            rows = list(csv.DictReader(f))
        self.assertEqual(list(rows[0].keys()), report.CSV_FIELDS)
        self.assertFalse([r for r in rows if "per unit" in r["claim"]])

    def test_claims_report_without_runs_says_no_data(self):
        out = os.path.join(self.tmp, "out", "claims")
        with synth.quiet(), contextlib.redirect_stdout(io.StringIO()):
            report.write(os.path.join(self.tmp, "empty"), out, PLAN)
        with open(out + ".md") as f:
            md = f.read()
        self.assertIn("## Success per unit of compute (beyond the paper)", md)
        self.assertIn("no data", md.split("## Success per unit of compute")[1])


if __name__ == "__main__":
    unittest.main()
