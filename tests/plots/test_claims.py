"""forage_report's plan, claims engine, confirmatory checks, tuning rule and report.

    /usr/bin/python3 -m unittest tests/plots/test_claims.py   (from the repository root)
"""

import hashlib
import math
import os
import shutil
import sys
import unittest

import numpy as np
from statsmodels.stats.multitest import multipletests

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(REPO, "plots"))
sys.path.insert(0, HERE)

import forage_results as R  # noqa: E402
from forage_report import celldata, claims, report, tuning  # noqa: E402
from forage_report import plan as planmod  # noqa: E402
from synth import TempDirTest, episodes, quiet, write_run  # noqa: E402

PLAN = os.path.join(REPO, "suites", "confirmatory", "plan.toml")
OFFSETS = np.array([-2.0, -1.0, 0.0, 1.0, 2.0, -1.5, 1.5, 0.5])  # mean 0.0625, spread ~1.4


def cells(**means):
    """{cell: {measure: per-seed array}} with the same offsets around each mean."""
    out = {}
    for key, mean in means.items():
        cell, measure = key.rsplit("__", 1)
        out.setdefault(cell.replace("_", "-"), {})[measure] = mean + OFFSETS
    return out


class PlanTest(TempDirTest):
    def test_the_committed_plan_loads_with_its_hash(self):
        plan = planmod.load(PLAN)
        with open(PLAN, "rb") as f:
            self.assertEqual(plan.sha256, hashlib.sha256(f.read()).hexdigest())
        self.assertEqual([c.id for c in plan.family("primary")],
                         ["a", "b1", "b2", "b3", "c", "d1", "d2", "d3", "x1", "e1", "e2"])
        self.assertEqual(len(plan.seeds), len(set(plan.seeds)))
        self.assertFalse(set(plan.seeds) & set(range(10)), "confirmatory seeds overlap the pilot")
        self.assertFalse(set(plan.seeds) & set(plan.raw["tuning"]["seeds"]))

    def test_slope_weights_give_the_least_squares_slope(self):
        b1 = next(c for c in planmod.load(PLAN).claims if c.id == "b1")
        x = np.log2([2, 4, 5, 8, 10])
        means = 3.0 + 2.0 * x
        self.assertAlmostEqual(float(np.dot(b1.parts[0].weights, means)), 2.0, places=5)

    def bad(self, old, new):
        text = open(PLAN).read()
        self.assertIn(old, text)
        path = os.path.join(self.tmp, "plan.toml")
        with open(path, "w") as f:
            f.write(text.replace(old, new, 1))
        with self.assertRaises(planmod.PlanError) as e:
            planmod.load(path)
        return str(e.exception)

    def test_bad_plans_are_refused_naming_the_key(self):
        self.assertIn("unknown key 'seedz'", self.bad("eval_episodes = 500", "seedz = 1\neval_episodes = 500"))
        self.assertIn("no cell 'marl-x'", self.bad('cells = ["marl", "sharing-10x40"]', 'cells = ["marl-x", "sharing-10x40"]'))
        self.assertIn("kind", self.bad('kind = "within"', 'kind = "inside"'))
        self.assertIn("no margin", self.bad('margin_from = "collection"', 'margin_from = "collect"'))


def claim(cid):
    return next(c for c in planmod.load(PLAN).claims if c.id == cid)


class EngineTest(unittest.TestCase):
    def test_x1_holds_fails_both_and_undecided(self):
        x1 = claim("x1")  # shared-dqn - sharing > 0; fails below the 10-point margin
        def verdict(diff, scale=1.0):
            d = {"shared-dqn": {"win_rate": 60 + diff + scale * OFFSETS},
                 "sharing-10x40": {"win_rate": 60 + scale * OFFSETS[::-1]}}
            return claims.evaluate_family([x1], d)[0].verdict
        self.assertEqual(verdict(25), claims.HOLDS)
        self.assertEqual(verdict(-3), claims.FAILS)
        self.assertEqual(verdict(5, scale=0.3), claims.BOTH)
        self.assertEqual(verdict(5, scale=10), claims.UNDECIDED)

    def test_an_intersection_union_claim_needs_every_part(self):
        d1 = claim("d1")
        d = {"marl": {"win_rate": 80 + OFFSETS}, "sharing-10x40": {"win_rate": 50 + OFFSETS},
             "centralised": {"win_rate": 85 + OFFSETS}}
        r = claims.evaluate(d1, d)
        self.assertEqual(r.p_holds, max(p.p_holds for p in r.parts))
        self.assertGreater(r.p_holds, 0.5)  # MARL is below the centralised DQN
        self.assertEqual(claims.decide([r], 0.05)[0].verdict, claims.FAILS)

    def test_within_and_ratio_bands(self):
        d3 = claim("d3")
        same = {"centralised": {"win_rate": 50 + OFFSETS}, "sharing-10x40": {"win_rate": 50 + OFFSETS[::-1]}}
        far = {"centralised": {"win_rate": 20 + OFFSETS}, "sharing-10x40": {"win_rate": 60 + OFFSETS}}
        self.assertEqual(claims.evaluate_family([d3], same)[0].verdict, claims.HOLDS)
        self.assertEqual(claims.evaluate_family([d3], far)[0].verdict, claims.FAILS)
        e1 = claim("e1")
        def ratio(r):
            d = {"timing-sharing": {"step_ms": r * 8 + 0.02 * OFFSETS},
                 "timing-marl": {"step_ms": 8 + 0.05 * OFFSETS[::-1]}}
            res = claims.evaluate_family([e1], d)[0]
            self.assertAlmostEqual(res.parts[0].ci.est, np.mean(d["timing-sharing"]["step_ms"]) / np.mean(d["timing-marl"]["step_ms"]))
            return res.verdict
        self.assertEqual(ratio(0.20), claims.HOLDS)
        self.assertEqual(ratio(0.40), claims.FAILS)
        self.assertEqual(ratio(0.249), claims.UNDECIDED)

    def test_holm_over_the_family(self):
        fam = [claim(i) for i in ("b2", "x1", "d3")]
        d = {"sharing-10x40": {"win_rate": 60 + 3 * OFFSETS}, "sharing-20x20": {"win_rate": 55 + 3 * OFFSETS[::-1]},
             "shared-dqn": {"win_rate": 64 + 3 * OFFSETS[::-1]}, "centralised": {"win_rate": 30 + 3 * OFFSETS}}
        res = claims.evaluate_family(fam, d)
        raw = [x for r in res for x in (r.p_holds, r.p_fails)]
        want = multipletests(raw, alpha=0.05, method="holm")[1]
        got = [x for r in res for x in (r.adj_holds, r.adj_fails)]
        np.testing.assert_allclose(got, want)
        # b2 alone (unadjusted) would hold; within the family of six hypotheses it does not.
        self.assertLess(res[0].p_holds, 0.05)
        self.assertEqual(res[0].verdict, claims.UNDECIDED)

    def test_too_few_seeds_no_spread_and_no_data(self):
        x1 = claim("x1")
        two = {"shared-dqn": {"win_rate": np.array([60.0, 70.0])}, "sharing-10x40": {"win_rate": 60 + OFFSETS}}
        flat = {"shared-dqn": {"win_rate": np.zeros(5)}, "sharing-10x40": {"win_rate": np.zeros(5)}}
        self.assertEqual(claims.evaluate_family([x1], two)[0].verdict, claims.TOO_FEW)
        self.assertEqual(claims.evaluate_family([x1], flat)[0].verdict, claims.NO_SPREAD)
        r = claims.evaluate_family([x1], {"sharing-10x40": {"win_rate": 60 + OFFSETS}})[0]
        self.assertEqual(r.verdict, claims.NO_DATA)
        self.assertTrue(math.isnan(r.adj_holds))


def conf_run(root, plan, suite, cell, approach, seed, wins, **kw):
    team, adv = episodes(wins, n=plan.eval_episodes, win_value=30, loss_value=20)
    m = {"plan_sha256": plan.sha256, "numerics": "portable", "git_commit": "a" * 40}
    m.update(kw.pop("manifest", {}))
    return write_run(root, suite, cell, approach, seed, team_eval=team, adv_eval=adv,
                     rewards=[(10, 10, 10)] * 5, extra_manifest=m, **kw)


class ConfirmatoryTest(TempDirTest):
    def setUp(self):
        super().setUp()
        self.plan = planmod.load(PLAN)

    def test_a_run_counts_only_with_the_plans_hash_seed_episodes_numerics_and_a_clean_commit(self):
        p, s = self.plan, self.plan.seeds[0]
        def why(**kw):
            m = kw.pop("manifest", {})
            d = conf_run(self.tmp, p, "confirmatory-approaches", "x%d" % len(os.listdir(self.tmp)),
                         "marl", kw.pop("seed", s), 300, manifest=m)
            run, _ = R.runs._read_run(d, need_config=True)
            return celldata.confirmatory_problem(p, run)
        self.assertEqual(why(), "")
        self.assertIn("not this plan's", why(manifest={"plan_sha256": "0" * 64}))
        self.assertIn("not one the plan names", why(seed=3))
        self.assertIn("portable", why(manifest={"numerics": "native"}))
        self.assertIn("clean commit", why(manifest={"git_commit": "a" * 40 + "-dirty"}))

    def state(self):
        runs, _, _ = R.unique_runs(self.tmp, suites=set(report.CONFIRMATORY_SUITES))
        return report.confirmatory_state(self.plan, runs)

    def test_planned_then_in_progress(self):
        self.assertEqual(self.state()[0], "planned")
        conf_run(self.tmp, self.plan, "confirmatory-approaches", "marl", "marl", self.plan.seeds[0], 300)
        self.assertEqual(self.state()[0], "in progress")

    def test_complete_gives_verdicts_and_mixed_commits_none(self):
        p = self.plan
        wins = {"marl": 380, "centralised": 150, "shared-dqn": 340, "sharing": 360}
        timing_ms = {"sharing": 0.0018, "marl": 0.0080, "centralised": 0.0021}
        for i, s in enumerate(p.raw["timing"]["seeds"]):
            for name, cell in p.cells.items():
                if cell.suite == "timing":
                    write_run(self.tmp, "confirmatory-timing", name, cell.approach, s,
                              lifetimes=2 if cell.approach == "sharing" else 1,
                              epl=10 if cell.approach == "sharing" else 20, team_eval=[],
                              adv_eval=[], step_mean_s=timing_ms[cell.approach] * (1 + 0.01 * (i % 3)),
                              extra_manifest={"plan_sha256": p.sha256, "numerics": "portable",
                                              "git_commit": "a" * 40})
        for i, s in enumerate(p.seeds):
            for name, cell in p.cells.items():
                if cell.suite != "timing":
                    conf_run(self.tmp, p, "confirmatory-sharing", name, cell.approach, s,
                             wins[cell.approach] + (i % 5) * 5,
                             lifetimes=cell.lifetimes or 10, epl=cell.episodes_per_lifetime or 40)
        state, results, seeds, dropped, commits = self.state()
        self.assertEqual((state, commits), ("complete", ["a" * 40]), dropped[:3])
        v = {r.claim.id: r.verdict for r in results["primary"]}
        self.assertEqual(v["d3"], claims.FAILS)       # centralised wins far less
        self.assertEqual(v["e1"], claims.HOLDS)       # 1.8 / 8.0 = 0.225
        self.assertEqual(v["e2"], claims.FAILS)       # sharing is faster than centralised
        self.assertNotIn("tuned", results)            # no tuning: the primary rate only
        paper = next(v for k, v in results.items() if k.startswith("paper protocol"))
        # Every synthetic run wins its first episodes (episodes() puts the wins first), so the
        # first 50 alone leave no spread between seeds: they alone were read.
        self.assertEqual(next(r for r in paper if r.claim.id == "d1").verdict, claims.NO_SPREAD)
        self.assertEqual(next(r for r in paper if r.claim.id == "e1").verdict, claims.HOLDS)
        # Tuning moved MARL to 0.003 (tuned.toml beside a copy of the plan): the tuned cells
        # are needed too, so the study is in progress until they exist.
        shutil.copy(PLAN, os.path.join(self.tmp, "plan.toml"))
        with open(os.path.join(self.tmp, "tuned.toml"), "w") as f:
            f.write("[tuned]\n[tuned.rates]\nsharing = 0.001\nmarl = 0.003\n"
                    "centralised = 0.001\nshared-dqn = 0.001\n")
        primary_plan, self.plan = self.plan, planmod.load(os.path.join(self.tmp, "plan.toml"))
        self.assertEqual(self.state()[0], "in progress")
        for s in p.seeds:
            conf_run(self.tmp, p, "confirmatory-tuned", "marl-tuned", "marl", s, 390, lr=0.003)
        state, results, _, _, _ = self.state()
        self.assertEqual(state, "complete")
        self.assertIn("tuned", results)
        self.plan = primary_plan
        # One run from another commit: no confirmatory verdicts.
        d = os.path.join(self.tmp, "confirmatory-sharing", "marl", "seed-%d" % p.seeds[0])
        shutil.rmtree(d)
        conf_run(self.tmp, p, "confirmatory-sharing", "marl", "marl", p.seeds[0], 380,
                 manifest={"git_commit": "b" * 40})
        self.assertEqual(self.state()[0], "mixed commits")


class CommandLineTest(TempDirTest):
    def run_cli(self, *args):
        import subprocess
        env = dict(os.environ, PYTHONPATH=os.path.join(REPO, "plots"))
        return subprocess.run([sys.executable, "-m", "forage_report", *args], cwd=REPO, env=env,
                              capture_output=True, text=True)

    def test_a_missing_root_or_a_bad_plan_is_exit_2_and_nothing_written(self):
        out = os.path.join(self.tmp, "out", "claims")
        p = self.run_cli("claims", "--root", os.path.join(self.tmp, "nope"), "--out", out)
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertIn("does not exist", p.stderr)
        bad = os.path.join(self.tmp, "plan.toml")
        with open(bad, "w") as f:
            f.write("[plan]\nseedz = 1\n")
        p = self.run_cli("claims", "--root", self.tmp, "--out", out, "--plan", bad)
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertEqual(len(p.stderr.strip().splitlines()), 1, p.stderr)
        self.assertFalse(os.path.exists(os.path.dirname(out)))


class TuningRuleTest(unittest.TestCase):
    def test_highest_mean_then_the_primary_rate_then_the_lower(self):
        self.assertEqual(tuning.choose({0.0003: [50, 52], 0.001: [50, 51], 0.003: [60, 61]}, 0.001), 0.003)
        self.assertEqual(tuning.choose({0.0003: [60, 61], 0.001: [61, 60], 0.003: [1, 2]}, 0.001), 0.001)
        self.assertEqual(tuning.choose({0.0003: [60, 61], 0.001: [1, 2], 0.003: [61, 60]}, 0.001), 0.0003)

    def test_a_tuned_suite_only_for_a_rate_other_than_the_primary(self):
        plan = planmod.load(PLAN)
        with open(os.path.join(REPO, "suites", "confirmatory", "approaches.toml")) as f:
            template = f.read()
        same = {n: 0.001 for n in plan.raw["tuning"]["approaches"]}
        self.assertIsNone(tuning.cells_suite(plan, same, template))
        other = dict(same, marl=0.003)
        text = tuning.cells_suite(plan, other, template)
        self.assertIn('name = "confirmatory-tuned"', text)
        self.assertIn('"run.approach" = ["marl"]', text)
        self.assertIn('"dqn.learning_rate" = [0.003]', text)
        self.assertIn('plan = "plan.toml"', text)


class ReportTest(TempDirTest):
    def test_the_report_says_planned_not_run_and_labels_the_pilot(self):
        from synth import paper_like_root
        paper_like_root(self.tmp)
        out = os.path.join(self.tmp, "out", "claims")
        with quiet():
            rows = report.write(self.tmp, out, PLAN)
        md = open(out + ".md").read()
        self.assertIn("**Planned, not run**", md)
        self.assertIn(planmod.load(PLAN).sha256, md)
        self.assertIn("## Pilot (exploratory)", md)
        self.assertIn("statsmodels", md)
        self.assertTrue(all(r["lr"] in ("0.001", "0.01") for r in rows))
        by = {r["id"]: r for r in rows if r["lr"] == "0.001"}
        self.assertEqual(by["d3"]["depends_on"], "results")
        self.assertEqual(by["e1"]["depends_on"], "timing")


if __name__ == "__main__":
    unittest.main()
