"""forage_report's plan, claims engine, confirmatory checks, tuning rule and report.

    /usr/bin/python3 -m unittest tests/plots/test_claims.py   (from the repository root)
"""

import hashlib
import json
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
from forage_report import celldata, claims, confirmatory, figures, report, tuning  # noqa: E402
from forage_report import plan as planmod  # noqa: E402
from synth import TempDirTest, episodes, quiet, sign, write_run  # noqa: E402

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


STARTED = "2026-06-01T00:00:00Z"  # after the copied plan's commit (GIT_COMMITTER_DATE)


def committed_plan(tmp):
    """suites/confirmatory copied to tmp/plan and committed there: (plan, commit)."""
    import subprocess
    d = os.path.join(tmp, "plan")
    os.makedirs(d)
    for f in ("plan.toml", "sharing.toml", "approaches.toml", "timing.toml", "tuning.toml"):
        shutil.copy(os.path.join(os.path.dirname(PLAN), f), d)
    env = dict(os.environ, GIT_COMMITTER_DATE="2026-01-01T00:00:00Z",
               GIT_AUTHOR_DATE="2026-01-01T00:00:00Z", GIT_AUTHOR_NAME="t",
               GIT_AUTHOR_EMAIL="t@t", GIT_COMMITTER_NAME="t", GIT_COMMITTER_EMAIL="t@t")
    for cmd in (["init", "-q"], ["add", "."], ["commit", "-q", "-m", "plan"]):
        subprocess.run(["git", *cmd], cwd=d, env=env, check=True, capture_output=True)
    commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=d, capture_output=True,
                            text=True, check=True).stdout.strip()
    return planmod.load(os.path.join(d, "plan.toml")), commit


def suite_config(plan, suite):
    """{table: {key: value}} of every key the plan's suite named `suite` sets."""
    cfg = {}
    known = confirmatory.plan_suites(plan)
    for (t, k), v in (known[suite].keys.items() if suite in known else ()):
        cfg.setdefault(t, {})[k] = v
    return cfg


def conf_run(root, plan, commit, suite, cell, approach, seed, wins, **kw):
    """A run of the plan's suite, as the plan's commit writes it."""
    n = 0 if suite == "confirmatory-timing" else plan.eval_episodes
    team, adv = episodes(wins, n=n, win_value=30, loss_value=20) if n else ([], [])
    m = {"plan_sha256": plan.sha256, "numerics": "portable", "git_commit": commit,
         "started_utc": STARTED, "cpu_model": "AMD EPYC"}
    m.update(kw.pop("manifest", {}))
    cfg = suite_config(plan, suite)
    for table, keys in kw.pop("config", {}).items():
        cfg.setdefault(table, {}).update(keys)
    if suite == "confirmatory-timing":
        kw.setdefault("lifetimes", 2)
        kw.setdefault("epl", 10)
    return write_run(root, suite, cell, approach, seed, team_eval=team, adv_eval=adv,
                     rewards=[(10, 10, 10)] * 5, extra_manifest=m, extra_config=cfg, **kw)


class ConfirmatoryTest(TempDirTest):
    WINS = {"marl": 380, "centralised": 150, "shared-dqn": 340, "sharing": 360}
    TIMING_MS = {"sharing": 0.0018, "marl": 0.0080, "centralised": 0.0021}

    def setUp(self):
        super().setUp()
        self.plan, self.commit = committed_plan(self.tmp)
        self.root = os.path.join(self.tmp, "results")

    def run_of(self, suite, cell, approach, seed, wins=300, **kw):
        return conf_run(self.root, self.plan, self.commit, suite, cell, approach, seed, wins, **kw)

    def study(self):
        return report.study(self.plan, self.root)[0]

    def why(self, suite="confirmatory-approaches", approach="marl", seed=None, **kw):
        """Why one run of the plan's suite cannot count ("" when it can)."""
        shutil.rmtree(self.root, ignore_errors=True)
        self.run_of(suite, "c", approach, self.plan.seeds[0] if seed is None else seed, **kw)
        st = self.study()
        return "; ".join(why for _, why in st.dropped)

    def test_a_run_counts_only_as_the_plans_commit_wrote_it_for_its_suite(self):
        self.assertEqual(self.why(), "")
        self.assertEqual(self.why("confirmatory-timing", "marl", lifetimes=2, epl=10), "")
        self.assertIn("not this plan's", self.why(manifest={"plan_sha256": "0" * 64}))
        self.assertIn("not one the plan names", self.why(seed=3))
        self.assertIn("not one the plan names", self.why("tuning", seed=self.plan.seeds[0]))
        self.assertIn("portable", self.why(manifest={"numerics": "native"}))
        for other in (self.commit + "-dirty", "unknown", "b" * 40):
            self.assertIn("not the plan's commit", self.why(manifest={"git_commit": other}))
        self.assertIn("not after the plan's commit",
                      self.why(manifest={"started_utc": "2025-12-31T00:00:00Z"}))
        self.assertIn("env.density", self.why(config={"env": {"density": 0.2}}))
        self.assertIn("dqn.batch_size", self.why(config={"dqn": {"batch_size": 64}}))
        self.assertIn("sweep", self.why(config={"run": {"approach": "random"}}, approach="random"))
        self.assertIn("one thread", self.why("confirmatory-timing", manifest={"threads": 2}))
        self.assertIn("none of the plan's suites", self.why("confirmatory-tuned"))

    def test_a_run_that_counts_stands_in_for_an_identical_one_that_does_not(self):
        d = self.run_of("confirmatory-approaches", "a-marl", "marl", 100,
                        manifest={"git_commit": self.commit + "-dirty"})
        with open(os.path.join(d, "manifest.json")) as f:
            sha = json.load(f)["config_sha256"]
        self.run_of("confirmatory-approaches", "marl", "marl", 100, manifest={"config_sha256": sha})
        st = self.study()
        self.assertEqual(st.seeds, {"marl": [100]})
        self.assertEqual([why for _, why in st.dropped],
                         ["commit %s-dirty is not the plan's commit %s" % (self.commit, self.commit)])

    def test_a_manifest_without_training_episodes_is_no_cell_at_all(self):
        d = self.run_of("confirmatory-timing", "t", "marl", 100,
                        manifest={"training_episodes": None})
        run, why = R.runs._read_run(d, need_config=True)
        self.assertIsNone(run)  # the reader drops it...
        self.assertIn("training_episodes is None", why)
        with open(os.path.join(d, "manifest.json")) as f:
            m = json.load(f)
        m.pop("training_episodes")
        # ...and were it read, it would match neither a main cell nor a timing round.
        self.assertFalse(any(celldata.matches(c, R.Run(d, m), 0.001)
                             for c in self.plan.cells.values()))

    def test_planned_then_in_progress(self):
        self.assertEqual(self.study().state, confirmatory.PLANNED)
        self.run_of("confirmatory-approaches", "marl", "marl", self.plan.seeds[0])
        st = self.study()
        self.assertEqual(st.state, confirmatory.IN_PROGRESS)
        self.assertEqual(st.seeds, {"marl": [self.plan.seeds[0]]})
        self.assertIn("tuning not done: 0 of its 36 runs", st.tuning)

    def complete_root(self, skip_timing=None):
        p = self.plan
        for i, s in enumerate(p.raw["timing"]["seeds"]):
            for name, cell in p.cells.items():
                if cell.suite == "timing" and (name, s) != skip_timing:
                    self.run_of("confirmatory-timing", name, cell.approach, s, step_mean_s=(
                        self.TIMING_MS[cell.approach] * (1 + 0.01 * (i % 3))))
        for i, s in enumerate(p.seeds):
            for name, cell in p.cells.items():
                if cell.suite != "timing":
                    suite = "confirmatory-sharing" if cell.lifetimes not in (0, 10) \
                        else "confirmatory-approaches"
                    self.run_of(suite, name, cell.approach, s,
                                self.WINS[cell.approach] + (i % 5) * 5,
                                lifetimes=cell.lifetimes or 10, epl=cell.episodes_per_lifetime or 40)

    def test_complete_gives_verdicts(self):
        self.complete_root()
        st = self.study()
        self.assertEqual((st.state, st.commits, st.cpus),
                         (confirmatory.COMPLETE, [self.commit], ["AMD EPYC"]), st.dropped[:3])
        v = {r.claim.id: r.verdict for r in st.results["primary"]}
        self.assertEqual(v["d3"], claims.FAILS)       # centralised wins far less
        self.assertEqual(v["e1"], claims.HOLDS)       # 1.8 / 8.0 = 0.225
        self.assertEqual(v["e2"], claims.FAILS)       # sharing is faster than centralised
        self.assertNotIn("tuned", st.results)
        self.assertIn("tuning not done", st.tuned_family)
        paper = next(v for k, v in st.results.items() if k.startswith("paper protocol"))
        # Every synthetic run wins its first episodes (episodes() puts the wins first), so the
        # first 50 alone leave no spread between seeds: they alone were read.
        self.assertEqual(next(r for r in paper if r.claim.id == "d1").verdict, claims.NO_SPREAD)
        self.assertEqual(next(r for r in paper if r.claim.id == "e1").verdict, claims.HOLDS)
        # The figures of the runs that count: the per-seed strips, the profiles and the
        # aggregates (probability of improvement), Figs. 4 and 5; a run that does not count
        # (another seed) is in none of them.
        self.run_of("confirmatory-approaches", "marl", "marl", 3, 0)
        out = os.path.join(self.tmp, "figures")
        with quiet():
            written = figures.confirmatory(self.root, out, self.plan.path)
        names = {os.path.basename(w) for w in written}
        for want in ("strip_wins.png", "profiles.png", "aggregates.png",
                     "fig4_approach_resources.png", "fig5_approach_successes.png"):
            self.assertIn(want, names)
        import csv
        with open(os.path.join(out, "aggregates.csv")) as f:
            iqm = {r["x"]: r for r in csv.DictReader(f) if r["metric"] == "iqm_win_rate_pct"}
        self.assertEqual(iqm["MARL"]["n_x"], str(len(self.plan.seeds)))  # not seed 3's run
        self.assertEqual(len(self.study().counted), 9 * len(self.plan.seeds))

    def test_the_report_says_per_claim_where_the_pilot_differs(self):
        from synth import paper_like_root
        self.complete_root()
        paper_like_root(self.root)
        out = os.path.join(self.tmp, "out", "claims")
        with quiet():
            report.write(self.root, out, self.plan.path)
        with open(out + ".md") as f:
            md = f.read()
        pilot = {r.claim.id: r.verdict for r in report.pilot_results(
            self.plan, R.load_root(self.root, quiet=True, suites=set(report.PILOT_SUITES)),
            0.001)[0]}
        conf = {r.claim.id: r.verdict for r in self.study().results["primary"]}
        self.assertIn("made on AMD EPYC (the bits do not depend on the CPU)", md)
        self.assertEqual(conf["d3"], claims.FAILS)
        self.assertNotEqual(pilot["d3"], claims.FAILS)  # paper_like_root: every claim holds
        # The confirmatory verdicts lead: the first section, the pilot's facts in its own.
        heads = [ln for ln in md.splitlines() if ln.startswith("## ")]
        self.assertEqual(heads[0], "## Confirmatory verdicts")
        self.assertGreater(md.index("- Pilot runs:"), md.index("## Pilot (exploratory)"))
        # Claim c in words from the confirmatory runs too, before the pilot's part.
        ahead = md.split("## Pilot (exploratory)")[0]
        self.assertIn("- Claim c, confirmatory runs, at lr 0.001 (sharing 10 x 40, %d seeds)"
                      % len(self.plan.seeds), ahead)
        section = md.split("### Against the pilot")[1].split("##")[0]
        for cid, v in conf.items():
            line = next(x for x in section.splitlines() if x.startswith("- %s:" % cid))
            self.assertIn("confirmatory **%s**; pilot %s" % (v, pilot[cid]), line)
            self.assertEqual("**differs**" in line, v != pilot[cid], line)

    def test_a_run_without_a_measure_its_claims_need_keeps_the_study_in_progress(self):
        self.complete_root()
        d = os.path.join(self.root, "confirmatory-timing", "timing-marl", "seed-100")
        os.remove(os.path.join(d, "timing.csv"))
        sign(d)
        st = self.study()
        self.assertEqual(st.state, confirmatory.IN_PROGRESS)
        self.assertIn("no step_ms for cell timing-marl", " ".join(w for _, w in st.dropped))

    def test_a_default_that_differs_or_a_second_cpu_leaves_it_undecided(self):
        self.complete_root(skip_timing=("timing-marl", 100))
        self.run_of("confirmatory-timing", "timing-marl", "marl", 100, step_mean_s=0.008,
                    manifest={"cpu_model": "Intel Xeon"})
        st = self.study()
        self.assertIn("2 CPU models (AMD EPYC, Intel Xeon)", st.state)
        self.assertFalse(st.results)
        d = os.path.join(self.root, "confirmatory-sharing", "sharing-2x200", "seed-100")
        shutil.rmtree(d)
        self.run_of("confirmatory-sharing", "sharing-2x200", "sharing", 100, 360, lifetimes=2,
                    epl=200, config={"env": {"move_order": "sequential"}})
        # Left out, a key recorded only when set is its default.
        self.assertIn("env.move_order takes 'sequential', 'simultaneous'", self.study().state)

    def tune(self, winner_lr=None, tuned_toml=True):
        """The 36 tuning runs: the win rate rises with lr for MARL when winner_lr says so."""
        t = self.plan.raw["tuning"]
        for name in t["approaches"]:
            cell = self.plan.cells[name]
            for lr in t["learning_rates"]:
                for s in t["seeds"]:
                    up = cell.approach == "marl" and winner_lr and math.isclose(lr, winner_lr)
                    self.run_of("tuning", "%s,lr=%g" % (name, lr), cell.approach, s,
                                300 + (50 if up else 0) + s % 3, lr=lr)
        if tuned_toml:
            self.assertEqual(tuning.write(self.root, self.plan.path,
                                          os.path.join(self.tmp, "tuning.md")), 0)

    def test_the_tuned_family_follows_the_tuning_runs(self):
        self.complete_root()
        self.tune(winner_lr=None)
        st = self.study()
        self.assertEqual(st.tuning, "")
        self.assertIn("kept the primary rate", st.tuned_family)
        # MARL tuned to 0.003: d1.tuned (it compares MARL) is tested, x1.tuned is not.
        shutil.rmtree(os.path.join(self.root, "tuning"))
        self.tune(winner_lr=0.003)
        self.assertEqual(self.study().tuned["marl"], 0.003)
        self.assertIn("in progress: marl@tuned", self.study().tuned_family)
        with quiet():  # no tuned figures of a family still running
            early = figures.confirmatory(self.root, os.path.join(self.tmp, "early"),
                                         self.plan.path)
        self.assertTrue(early)
        self.assertFalse([w for w in early if "_tuned" in w], early)
        with open(os.path.join(os.path.dirname(self.plan.path), "tuned-cells.toml")) as f:
            self.assertIn('"dqn.learning_rate" = [0.003]', f.read())
        for s in self.plan.seeds:
            self.run_of("confirmatory-tuned", "marl-tuned", "marl", s, 390, lr=0.003)
        st = self.study()
        self.assertEqual(st.state, confirmatory.COMPLETE, st.dropped[:3])
        self.assertEqual(sorted(r.claim.id for r in st.results["tuned"]),
                         ["d1.tuned", "d2.tuned"])
        # Its figures put every approach at its tuned rate side by side, the rate in the
        # label; the primary rate's figures hold none of the tuned runs.
        out = os.path.join(self.tmp, "figures")
        with quiet():
            names = {os.path.basename(w) for w in figures.confirmatory(self.root, out,
                                                                          self.plan.path)}
        for want in ("strip_wins_tuned.png", "aggregates_tuned.png", "profiles_tuned.png",
                     "fig3_reward_breakdown_tuned.png", "learning_curves_tuned.png",
                     "fig4_approach_resources_tuned.png", "fig5_approach_successes_tuned.png"):
            self.assertIn(want, names)
        self.assertFalse([n for n in names if "_lr" in n], names)
        import csv
        with open(os.path.join(out, "aggregates.csv")) as f:
            iqm = {(r["lr"], r["x"]): r["n_x"] for r in csv.DictReader(f)
                   if r["metric"] == "iqm_win_rate_pct"}
        n = str(len(self.plan.seeds))
        self.assertEqual((iqm[("tuned", "MARL (lr 0.003)")], iqm[("0.001", "MARL")]), (n, n))
        self.assertEqual(iqm[("tuned", "sharing 10x40 (lr 0.001)")], n)
        # tuned.toml that says otherwise than the runs: the tuned family is not tested.
        path = os.path.join(os.path.dirname(self.plan.path), "tuned.toml")
        text = open(path).read().replace("marl = 0.003", "marl = 0.0003")
        with open(path, "w") as f:
            f.write(text)
        st = self.study()
        self.assertIn("the tuning runs give", st.tuning)
        self.assertNotIn("tuned", st.results)

    def test_the_committed_study_runs_count(self):
        """Every run of the plan's suites committed under results/ passes every check."""
        real = planmod.load(PLAN)
        st, runs = report.study(real, os.path.join(REPO, "results"))
        self.assertTrue(runs, "no committed run of the plan's suites")
        self.assertEqual(st.dropped, [])
        self.assertEqual(st.notes, [])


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
        # Its words are the tuned cells', not the primary protocol's it is copied from.
        self.assertNotIn("at lr 0.001", text)
        self.assertNotIn("SPEC's one rate for every approach", text)
        self.assertIn("tuned cells", text)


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
