"""Tests of plots/: the loader, the curve helpers, forage_report.figures and the claims report.

    cd /work/main && /usr/bin/python3 -m unittest discover -s tests/plots -v

Fixtures: tests/plots/fixtures/root is a copy of a real quick-suite results root (small
world, 2 seeds, every cell); synthetic roots are written by synth.py into temp dirs with
numbers chosen so the expected verdicts are known.
"""

import contextlib
import csv
import io
import json
import os
import shutil
import sys
import unittest

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(REPO, "plots"))
sys.path.insert(0, HERE)

import forage_results as R  # noqa: E402
from forage_report import claims, compute_floor, figures, report  # noqa: E402
from forage_report import stats as S  # noqa: E402
import synth  # noqa: E402

FIXTURE = os.path.join(HERE, "fixtures", "root")
FIGS = ["fig1_sharing_resources", "fig2_sharing_successes", "fig3_reward_breakdown",
        "fig4_approach_resources", "fig5_approach_successes", "fig6_step_time", "learning_curves",
        "strip_wins", "profiles", "aggregates"]


# ---------------------------------------------------------------------------- statistics

class HelpersTest(unittest.TestCase):
    def test_within_seed_variance(self):
        v = S.within_seed_variance([[1.0, 3.0], [2.0, 2.0], [5.0]])
        np.testing.assert_allclose(v[:2], [2.0, 0.0])
        self.assertTrue(np.isnan(v[2]))

    def test_moving_average(self):
        np.testing.assert_allclose(S.moving_average([1, 2, 3, 4], 2), [1, 1.5, 2.5, 3.5])
        np.testing.assert_allclose(S.moving_average([1, 2, 3], 1), [1, 2, 3])

    def test_curve_band_contains_mean_and_needs_three_seeds(self):
        c = np.array([[1.0, 2.0], [2.0, 3.0], [3.0, 7.0]])
        mean, lo, hi = S.mean_curve_band(c)
        np.testing.assert_allclose(mean, [2.0, 4.0])
        self.assertTrue(np.all(lo < mean) and np.all(mean < hi))
        self.assertIsNone(S.mean_curve_band(c[:2])[1])

    def test_parse_split(self):
        self.assertEqual(R.parse_split("10,40"), (10, 40))
        self.assertEqual(R.parse_split("4x6"), (4, 6))


class LoaderTest(synth.TempDirTest):
    def test_common_seeds(self):
        class Run:
            def __init__(self, seed, cpu="AMD EPYC"):
                self.seed, self.manifest = seed, {"cpu_model": cpu}
        a, b = [Run(s) for s in range(10)], [Run(s) for s in range(5)]
        got = R.common_seeds([a, b])
        self.assertEqual([[r.seed for r in g] for g in got], [list(range(5))] * 2)
        # Seed 5 of both cells ran later on another CPU: the runs of one CPU only, the one
        # with the most seeds in common.
        a, b = a[:5] + [Run(5, "Intel Xeon")], b + [Run(5, "Intel Xeon")]
        got = R.common_seeds([a, b])
        self.assertEqual([[(r.seed, r.manifest["cpu_model"]) for r in g] for g in got],
                         [[(s, "AMD EPYC") for s in range(5)]] * 2)
        a = [Run(s) for s in range(10)]
        # Disjoint seeds: nothing made together to prefer, so every run.
        c = [Run(s) for s in (20, 21)]
        self.assertEqual([len(g) for g in R.common_seeds([a, c])], [10, 2])
        self.assertEqual(R.common_seeds([]), [])

    def test_fixture_root_groups_by_config(self):
        with synth.quiet():
            res = R.load_root(FIXTURE)
        self.assertEqual(len(res.runs), 20)
        self.assertEqual(res.lrs(), [0.001, 0.01])
        self.assertEqual([k.split() for k in res.sharing_splits(0.001)], ["2x12", "4x6", "8x3"])
        self.assertEqual(len(res.get("marl", 0.01)), 2)
        self.assertEqual([a for a, _ in res.approach_groups(0.001, (4, 6))],
                         ["sharing", "marl", "centralised"])
        self.assertEqual(res.get("sharing", 0.001, (10, 40)), [])

    def test_skips_hidden_incomplete_and_duplicates(self):
        root = os.path.join(self.tmp, "root")
        shutil.copytree(FIXTURE, root)
        src = os.path.join(root, "quick", "marl,lr=0.001", "seed-0")
        # A copy of an identical run in another suite (the runner's same_as): deduplicated.
        dup = os.path.join(root, "other", "anything-at-all", "seed-0")
        shutil.copytree(src, dup)
        with open(os.path.join(dup, "manifest.json")) as f:
            m = json.load(f)
        m["same_as"] = "quick/marl,lr=0.001/seed-0"
        with open(os.path.join(dup, "manifest.json"), "w") as f:
            json.dump(m, f)
        # A hidden temp dir (a run being written) and an unfinished run: ignored.
        hid = os.path.join(root, ".tmp-run", "x", "seed-5")
        shutil.copytree(src, hid)
        with open(os.path.join(hid, "manifest.json")) as f:
            m = json.load(f)
        m["seed"], m["config_sha256"] = 5, "e" * 64
        with open(os.path.join(hid, "manifest.json"), "w") as f:
            json.dump(m, f)
        inc = os.path.join(root, "quick", "marl,lr=0.001", "seed-7")
        shutil.copytree(src, inc)
        with open(os.path.join(inc, "manifest.json")) as f:
            m = json.load(f)
        m["status"], m["seed"], m["config_sha256"] = "running", 7, "f" * 64
        with open(os.path.join(inc, "manifest.json"), "w") as f:
            json.dump(m, f)
        # A broken manifest: ignored.
        os.makedirs(os.path.join(root, "quick", "broken", "seed-0"))
        with open(os.path.join(root, "quick", "broken", "seed-0", "manifest.json"), "w") as f:
            f.write("{not json")
        with synth.quiet():
            res = R.load_root(root)
        self.assertEqual(len(res.runs), 20)
        marl = res.get("marl", 0.001)
        self.assertEqual([r.seed for r in marl], [0, 1])
        self.assertTrue(all(r.same_as is None for r in marl))

    def test_other_settings_not_pooled(self):
        root = os.path.join(self.tmp, "root")
        t, a = synth.episodes(30)
        for s in range(3):
            synth.write_run(root, "main", "c", "marl", s, team_eval=t, adv_eval=a)
        synth.write_run(root, "sens", "c", "marl", 9, team_eval=t, adv_eval=a, size=50)
        with synth.quiet():
            res = R.load_root(root)
        self.assertEqual([r.seed for r in res.get("marl", 0.001)], [0, 1, 2])
        self.assertTrue(any("not pooled" in n for n in res.notes))

    def test_per_run_numbers(self):
        root = os.path.join(self.tmp, "root")
        team, adv = [30, 25, 10, 40], [25, 25, 20, 5]   # a win, a tie, a loss, a win
        d = synth.write_run(root, "s", "c", "sharing", 0, team_eval=team, adv_eval=adv,
                            rewards=[(10, 20, 10), (5, 5, 40), (4, 1, 5), (10, 10, 0), (0, 0, 0)])
        with synth.quiet():
            run = R.load_root(root).runs[0]
        self.assertEqual(run.path, d)
        self.assertEqual(R.eval_wins(run), (2.0, 1.0, 4))
        t, a = R.eval_per_agent(run)
        np.testing.assert_allclose(t, [6, 5, 2, 8])
        np.testing.assert_allclose(a, [5, 5, 4, 1])
        sh = R.reward_shares(run)
        np.testing.assert_allclose(sh["leader"], [0.25, 0.5, 0.25])
        np.testing.assert_allclose(sh["ally1"], [0.1, 0.1, 0.8])
        self.assertTrue(np.isnan(sh["ally4"][2]))
        self.assertEqual(R.timing_row(run)["mean_s"], 0.002)
        self.assertEqual(run.cost["updates"], 19750)
        # Explorer margin: ally1 80% minus the next highest (ally2, 50%) = 30 points.
        (g, top, name) = R.explorer_gap(run)
        self.assertAlmostEqual(g, 30.0)
        self.assertAlmostEqual(top, 80.0)
        self.assertEqual(name, "ally1")

    def test_missing_root(self):
        with synth.quiet():
            res = R.load_root(os.path.join(self.tmp, "nope"))
        self.assertEqual(res.runs, [])


# -------------------------------------------------------------------------------- figures

class FiguresTest(synth.TempDirTest):
    def test_fixture_root_writes_every_figure(self):
        out = os.path.join(self.tmp, "out")
        with synth.quiet(), contextlib.redirect_stdout(io.StringIO()):
            rc = figures.main(["--root", FIXTURE, "--out", out, "--compare-split", "4,6"])
        self.assertEqual(rc, 0)
        for name in FIGS + [f + "_lr0.01" for f in FIGS]:
            for ext in ("png", "pdf"):
                path = os.path.join(out, name + "." + ext)
                self.assertTrue(os.path.isfile(path), path)
                self.assertGreater(os.path.getsize(path), 5000, path)
        with open(os.path.join(out, "fig1_sharing_resources.png"), "rb") as f:
            self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")
        with open(os.path.join(out, "fig6_step_time.pdf"), "rb") as f:
            self.assertEqual(f.read(5), b"%PDF-")
        # Two seeds a cell: the aggregates are there, each interval undefined and saying why.
        with open(os.path.join(out, "aggregates.csv"), newline="") as f:
            rows = list(csv.DictReader(f))
        self.assertEqual({r["lr"] for r in rows}, {"0.001", "0.01"})
        self.assertTrue(rows and all(r["note"].startswith("too few seeds") for r in rows))

    def test_partial_root_skips_with_notes(self):
        root = os.path.join(self.tmp, "root")
        os.makedirs(os.path.join(root, "quick"))
        shutil.copytree(os.path.join(FIXTURE, "quick", "marl,lr=0.001"),
                        os.path.join(root, "quick", "marl,lr=0.001"))
        out = os.path.join(self.tmp, "out")
        err = io.StringIO()
        with contextlib.redirect_stderr(err):
            written = figures.make_all(root, out, compare_split=(4, 6))
        names = {os.path.basename(w) for w in written}
        # One approach: its learning curves and its seeds (the strip); nothing that compares.
        self.assertEqual(names, {"learning_curves.png", "learning_curves.pdf",
                                 "strip_wins.png", "strip_wins.pdf"})
        self.assertIn("skipped", err.getvalue())
        self.assertIn("profiles and aggregates", err.getvalue())

    def test_empty_root(self):
        with synth.quiet():
            self.assertEqual(figures.make_all(self.tmp, os.path.join(self.tmp, "o")), [])

    def test_six_splits_layout(self):
        root = os.path.join(self.tmp, "root")
        synth.paper_like_root(root, seeds=3)
        out = os.path.join(self.tmp, "out")
        with synth.quiet():
            res = R.load_root(root)
        groups = [("%d x %d" % (k.lifetimes, k.epl), res.groups[k]) for k in res.sharing_splits(0.001)]
        self.assertEqual(len(groups), 6)
        os.makedirs(out)
        written = []
        figures.fig_successes(groups, "split", "test", out, "f2", written)
        self.assertEqual(len(written), 2)


# --------------------------------------------------------------------------------- claims

PLAN = os.path.join(REPO, "suites", "confirmatory", "plan.toml")


def verdicts(rows, lr="0.001"):
    return {r["id"]: r["verdict"] for r in rows if r["lr"] == lr}


class ClaimsTest(synth.TempDirTest):
    """The claims report on synthetic pilots: the plan's rules, Holm per learning rate."""

    def run_claims(self, root, split=(10, 40), suites=report.PILOT_SUITES):
        out = os.path.join(self.tmp, "report-%d" % len(os.listdir(self.tmp)), "claims")
        with synth.quiet():
            return report.write(root, out, PLAN, split, suites=suites), out

    def test_every_claim_holds_on_paper_like_data(self):
        root = os.path.join(self.tmp, "root")
        synth.paper_like_root(root)
        rows, out = self.run_claims(root)
        v = verdicts(rows)
        for cid in ("a", "b1", "b2", "b3", "c", "d1", "d2", "d3", "e1", "e2"):
            self.assertIn(v[cid], (claims.HOLDS, claims.BOTH), (cid, v[cid]))
        self.assertEqual(v["x1"], claims.NO_DATA)   # no parameter sharing in this root
        self.assertIn("## Pilot (exploratory)", open(out + ".md").read())

    def test_every_claim_fails_on_contrary_data(self):
        root = os.path.join(self.tmp, "root")
        synth.failing_root(root)
        v = verdicts(self.run_claims(root)[0])
        for cid in ("a", "b1", "b2", "b3", "c", "d1", "d2", "d3", "e1", "e2"):
            self.assertEqual(v[cid], claims.FAILS, cid)

    def test_parameter_sharing_beyond_the_paper(self):
        for shared_wins, expected in ((46, claims.HOLDS), (20, claims.FAILS)):
            root = os.path.join(self.tmp, "root-x1-%d" % shared_wins)
            synth.paper_like_root(root)
            for s in range(5):
                t, a = synth.episodes(shared_wins + synth.NOISE[s], win_value=26, loss_value=20)
                synth.write_run(root, "approaches", "approach=shared-dqn", "shared-dqn", s,
                                team_eval=t, adv_eval=a, rewards=[(10, 10, 10)] * 5)
            self.assertEqual(verdicts(self.run_claims(root)[0])["x1"], expected)

    def test_suites_keep_out_an_identical_run_of_another_suite(self):
        root = os.path.join(self.tmp, "root")
        synth.paper_like_root(root)
        # The same configs run again by another suite, same sha, twice the CPU time: only
        # the pilot's suites (the report's default) keep them out.
        for s in range(5):
            src = os.path.join(root, "sharing", "lifetimes=10,episodes_per_lifetime=40", "seed-%d" % s)
            dst = os.path.join(root, "sensitivity", "we=0.5,wa=0.5", "seed-%d" % s)
            shutil.copytree(src, dst)
            with open(os.path.join(dst, "manifest.json")) as f:
                m = json.load(f)
            m["suite"], m["cell"] = "sensitivity", "we=0.5,wa=0.5"
            with open(os.path.join(dst, "manifest.json"), "w") as f:
                json.dump(m, f)
            p = os.path.join(dst, "cost.csv")
            with open(p) as f:
                text = f.read()
            with open(p, "w") as f:
                f.write(text.replace("train_cpu_s,%s," % (0.002 * (1 + 0.01 * s) * 80000),
                                     "train_cpu_s,%s," % (0.004 * (1 + 0.01 * s) * 80000)))
            synth.sign(dst)
        e1 = lambda rows: float(next(r for r in rows if r["id"] == "e1" and r["lr"] == "0.001")["estimate"])  # noqa
        mixed, _ = self.run_claims(root, suites=("sharing", "approaches", "sensitivity"))
        own, _ = self.run_claims(root)
        self.assertAlmostEqual(e1(mixed), 0.4, places=6)
        self.assertAlmostEqual(e1(own), 0.2, places=6)

    def test_straddling_threshold_is_undecided(self):
        root = os.path.join(self.tmp, "root")
        for s, w in enumerate([20, 30, 22, 28, 26]):   # mean 25.2 of 50: straddles 25
            t, a = synth.episodes(w, win_value=26, loss_value=24)
            synth.write_run(root, "sharing", "y", "sharing", s, team_eval=t, adv_eval=a,
                            rewards=[(10, 10, 10), (10, 10, 10 + 0.1 * (s + 1))] + [(10, 10, 10)] * 3)
        v = verdicts(self.run_claims(root)[0])
        self.assertEqual(v["b1"], claims.NO_DATA)   # one split only
        self.assertEqual(v["d1"], claims.NO_DATA)   # no MARL, no centralised
        self.assertEqual(v["a"], claims.NO_DATA)    # five splits missing
        self.assertEqual(v["c"], claims.FAILS)      # ally1 a little ahead: G far below 10

    def test_fewer_than_three_seeds_give_no_verdict(self):
        root = os.path.join(self.tmp, "root")
        for s in range(2):
            t, a = synth.episodes(45, win_value=60)
            synth.write_run(root, "sharing", "y", "sharing", s, lr=0.01, team_eval=t, adv_eval=a,
                            rewards=[(5, 5, 40 + s)] + [(10, 10, 10)] * 4)
        v = verdicts(self.run_claims(root)[0], "0.01")
        self.assertEqual(v["c"], claims.TOO_FEW)

    def test_quick_fixture_report(self):
        rows, out = self.run_claims(FIXTURE, split=(4, 6), suites=("quick",))
        self.assertTrue(os.path.isfile(out + ".md"))
        # Two seeds a cell: no claim is tested.
        self.assertTrue(all(r["verdict"] in (claims.TOO_FEW, claims.NO_DATA) for r in rows))
        with open(out + ".csv") as f:
            self.assertEqual(len(list(csv.DictReader(f))), 22)


class ComputeFloorTest(synth.TempDirTest):
    """Measured CPU against the cost model's floor, on runs whose seconds the test sets."""

    def run_with(self, suite, cell, approach, seed, cpu, wall, same_as=None):
        team, adv = synth.episodes(10, n=4)
        d = synth.write_run(self.tmp, suite, cell, approach, seed, team_eval=team,
                            adv_eval=adv, same_as=same_as)
        path = os.path.join(d, "manifest.json")
        with open(path) as f:
            m = json.load(f)
        m["cpu_s"], m["wall_s"] = cpu, wall
        with open(path, "w") as f:
            json.dump(m, f)

    def test_ratios_count_each_run_once(self):
        est = os.path.join(self.tmp, "estimates.csv")
        with open(est, "w") as f:
            f.write('suite,cell,approach,runs,estimated_s\n'
                    '"s","a=1,b=2",sharing,2,100.000\n'
                    '"s","approach=marl",marl,1,400.000\n'
                    '"t","a=1,b=2",sharing,2,100.000\n')
        self.run_with("s", "a=1,b=2", "sharing", 0, cpu=110, wall=120)
        self.run_with("s", "a=1,b=2", "sharing", 1, cpu=130, wall=130)
        self.run_with("s", "approach=marl", "marl", 0, cpu=600, wall=900)
        # A copy of an identical run (same_as): trained once, so not counted again.
        self.run_with("t", "a=1,b=2", "sharing", 0, cpu=110, wall=120, same_as="s/a=1,b=2/seed-0")
        # A run of a cell that is not listed (another suite in the same root): ignored.
        self.run_with("u", "default", "sharing", 0, cpu=1e6, wall=1e6)
        out = os.path.join(self.tmp, "compute")
        with synth.quiet(), contextlib.redirect_stdout(io.StringIO()):
            self.assertEqual(compute_floor.main(["--root", self.tmp, "--estimates", est,
                                                 "--out", out]), 0)
        with open(out + ".csv") as f:
            rows = {r["approach"]: r for r in csv.DictReader(f)}
        self.assertEqual(int(rows["sharing"]["runs"]), 2)
        self.assertAlmostEqual(float(rows["sharing"]["cpu_over_floor"]), 240 / 200)
        self.assertAlmostEqual(float(rows["sharing"]["best_cpu_over_floor"]), 1.1)
        self.assertAlmostEqual(float(rows["marl"]["cpu_over_floor"]), 1.5)
        self.assertAlmostEqual(float(rows["marl"]["wall_over_cpu"]), 1.5)
        self.assertEqual(int(rows["all"]["runs"]), 3)
        self.assertAlmostEqual(float(rows["all"]["cpu_over_floor"]), 840 / 600)
        with open(out + ".md") as f:
            md = f.read()
        self.assertIn("1.40x the floor", md)
        self.assertIn("other work shared the machine", md)

    def test_missing_estimates_is_an_error(self):
        with synth.quiet():
            self.assertEqual(compute_floor.main(["--root", self.tmp, "--estimates",
                                                 os.path.join(self.tmp, "none.csv"),
                                                 "--out", os.path.join(self.tmp, "c")]), 2)
        self.assertFalse(os.path.exists(os.path.join(self.tmp, "c.md")))


if __name__ == "__main__":
    unittest.main()
