"""The communication study's plan (suites/communication/plan/plan.toml) against its
suites and the power rule of docs/communication-plan.md: the plan loads in the
confirmatory plan's format, names exactly the suites' cells, every suite runs the plan's
seeds and evaluation episodes under run.plan, ci/communication.sh runs the suites in the
plan's stopping order, the seeds are fresh, every contrast compares a cell with its own
approach's perfect cell, the claims engine decides the plan's claims, and the pilot in
results/ sizes the plan at the seeds it names.

    /usr/bin/python3 -m unittest tests/plots/test_communication_plan.py   (from the repository root)
"""

import glob
import itertools
import os
import re
import sys
import tomllib
import unittest

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
STUDY = os.path.join(REPO, "suites", "communication")
sys.path.insert(0, os.path.join(REPO, "plots"))

from forage_report import claims, communication  # noqa: E402
from forage_report import plan as planmod  # noqa: E402

PLAN = os.path.join(STUDY, "plan", "plan.toml")
SUITES = {"channel": "channel.toml", "sparse": "sparse.toml", "limits": "limits.toml"}
# The perfect channel and robots: SPEC's defaults (docs/params.md).
PERFECT = {"channel.precision": "fp32", "channel.loss": 0.0, "channel.top_fraction": 1.0,
           "env.sensor_noise": 0.0, "env.actuator_failure": 0.0}


def load_sizing():
    """forage_report.communication_sizing, the study's power rule."""
    from forage_report import communication_sizing
    return communication_sizing


def read(path):
    with open(path, "rb") as f:
        return tomllib.load(f)


def cells_of(suite):
    """{cell name: {key: value}} of a suite: its tables' values with each [[sweep]]
    axis's values set, named as the loader names them (an axis's name list, else
    key=value joined by commas; axes joined by commas, the last fastest)."""
    base = {"%s.%s" % (t, k): v for t, table in suite.items() if t not in ("suite", "sweep")
            for k, v in table.items()}
    axes = []
    for axis in suite.get("sweep", []):
        keys = [k for k in axis if k != "name"]
        n = len(axis[keys[0]])
        vals = [{k: axis[k][i] for k in keys} for i in range(n)]
        names = axis.get("name") or [",".join("%s=%s" % (k.split(".", 1)[1], v[k]) for k in keys)
                                     for v in vals]
        axes.append(list(zip(names, vals)))
    out = {}
    for combo in itertools.product(*axes):
        cfg = dict(base)
        for _, v in combo:
            cfg.update(v)
        out[",".join(n for n, _ in combo) or "default"] = cfg
    return out


class CommunicationPlanTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.plan = planmod.load(PLAN)
        cls.suites = {k: read(os.path.join(STUDY, f)) for k, f in SUITES.items()}
        cls.cells = {k: cells_of(s) for k, s in cls.suites.items()}

    def cell_config(self, name):
        short, cell = name.split("/", 1)
        return self.cells[short][cell]

    def test_the_plan_loads_exploratory_families(self):
        p = self.plan
        self.assertEqual(p.raw["plan"]["id"], "communication-1")
        self.assertEqual(p.families(), ["channel", "limits"])
        self.assertEqual(len(p.family("channel")), 11)  # 8 channel cells, 3 sparse
        self.assertEqual(len(p.family("limits")), 10)   # 6 drops, 4 graceful
        self.assertEqual(p.level, 0.95)
        self.assertEqual(p.raw["plan"]["correction"], "holm")
        self.assertEqual(float(p.raw["plan"]["power"]), 0.80)
        self.assertEqual(p.seeds, list(range(200, 232)))
        self.assertNotIn(p.families()[0], ("primary", "tuned"))

    def test_the_plan_document_quotes_the_plans_sha256(self):
        with open(os.path.join(REPO, "docs", "communication-plan.md")) as f:
            doc = f.read()
        self.assertIn("`%s`" % self.plan.sha256, doc.replace("\n", ""))

    def test_the_study_runs_its_suites_in_the_plans_stopping_order(self):
        # The plan fixed the order before any data (docs/communication-plan.md: a study
        # stopped short stops by whole suites, channel, limits, sparse); the script runs
        # them so, and the report's --stopped reads them so.
        with open(os.path.join(REPO, "ci", "communication.sh")) as f:
            runs = [line for line in f if re.match(r'"\$forage" run ', line)]
        ran = [m for line in runs for m in re.findall(r'\$suites/(\w+)\.toml', line)]
        self.assertEqual(["communication-" + s for s in ran], list(communication.SUITES))
        with open(os.path.join(REPO, "docs", "communication-plan.md")) as f:
            doc = " ".join(f.read().split())
        self.assertIn("stops by whole suites in that order (%s)" % ", ".join(
            s.split("-", 1)[1] for s in communication.SUITES), doc)

    def test_the_plan_names_exactly_the_suites_cells(self):
        want = {"%s/%s" % (k, c) for k, cells in self.cells.items() for c in cells}
        self.assertEqual(set(self.plan.cells), want)
        for name, cell in self.plan.cells.items():
            cfg = self.cell_config(name)
            suite = self.suites[name.split("/", 1)[0]]
            self.assertEqual(cell.suite, suite["suite"]["name"], name)
            self.assertEqual(cell.approach, cfg["run.approach"], name)
            if cell.approach == "sharing":
                self.assertEqual((cell.lifetimes, cell.episodes_per_lifetime),
                                 (cfg["run.lifetimes"], cfg["run.episodes_per_lifetime"]), name)
        self.assertEqual(len(self.cells["channel"]), 9)
        self.assertEqual(len(self.cells["sparse"]), 4)
        self.assertEqual(len(self.cells["limits"]), 9)

    def test_every_suite_runs_the_plans_seeds_episodes_rate_and_plan(self):
        for short, suite in self.suites.items():
            run = suite["run"]
            self.assertEqual(run["seeds"], self.plan.seeds, short)
            self.assertEqual(run["eval_episodes"], self.plan.eval_episodes, short)
            self.assertEqual(suite["dqn"]["learning_rate"], self.plan.learning_rate, short)
            self.assertEqual(os.path.realpath(os.path.join(STUDY, run["plan"])),
                             os.path.realpath(PLAN), short)
            self.assertEqual(run["total_episodes"], 400, short)
            self.assertEqual(suite["env"]["limits_apply_to"], "all", short)

    def test_the_seeds_are_fresh(self):
        used = set()
        for path in glob.glob(os.path.join(REPO, "suites", "**", "*.toml"), recursive=True):
            if os.path.dirname(os.path.realpath(path)).startswith(os.path.realpath(STUDY)):
                continue
            data = read(path)
            if "run" in data and "seeds" in data["run"]:
                used |= set(data["run"]["seeds"])
            for table in ("plan", "tuning", "timing"):  # a plan file's seed lists
                used |= set(data.get(table, {}).get("seeds", []))
        self.assertTrue(set(range(10)) | {50, 51, 52} | set(range(100, 140)) <= used)
        self.assertFalse(set(self.plan.seeds) & used)

    def test_every_contrast_is_against_its_own_approachs_perfect_cell(self):
        for c in self.plan.claims:
            (part,) = c.parts
            self.assertEqual(part.measure, "win_rate")
            self.assertEqual(part.threshold, 0.0)
            cfgs = [self.cell_config(x) for x in part.cells]
            perfect = [all(cfg.get(k, v) == v for k, v in PERFECT.items()) for cfg in cfgs]
            if len(part.cells) == 2:  # a drop: perfect minus degraded, one approach
                self.assertEqual(part.weights, (1.0, -1.0), c.id)
                self.assertEqual(perfect, [True, False], c.id)
                self.assertEqual(cfgs[0]["run.approach"], cfgs[1]["run.approach"], c.id)
                self.assertEqual(c.margin, 10.0, c.id)
            else:  # graceful: (other's drop) - (sharing's drop) at one limit
                self.assertEqual(part.weights, (1.0, -1.0, -1.0, 1.0), c.id)
                self.assertEqual(perfect, [True, False, True, False], c.id)
                approaches = [cfg["run.approach"] for cfg in cfgs]
                self.assertEqual(approaches[2:], ["sharing", "sharing"], c.id)
                self.assertIn(approaches[0], ("marl", "shared-dqn"), c.id)
                self.assertEqual(approaches[0], approaches[1], c.id)
                limit = {k: cfgs[1][k] for k in PERFECT}
                self.assertEqual(limit, {k: cfgs[3][k] for k in PERFECT}, c.id)
                self.assertAlmostEqual(c.margin, 10.0 * np.sqrt(2.0), places=5)
        # Every degraded cell has its drop claim.
        degraded = {x for c in self.plan.claims for x in c.parts[0].cells[1::2]}
        every = {n for n in self.plan.cells
                 if not all(self.cell_config(n).get(k, v) == v for k, v in PERFECT.items())}
        self.assertEqual(degraded, every)

    def test_the_claims_engine_decides_the_plans_claims(self):
        rng = np.random.default_rng(0)
        noise = rng.normal(0.0, 3.0, len(self.plan.seeds))
        means = {n: 70.0 for n in self.plan.cells}
        means["channel/int8,loss-0.5"] = 40.0        # a large cost
        means["limits/marl,sensor-0.1"] = 30.0       # MARL drops 40, sharing 0
        data = {n: {"win_rate": m + noise} for n, m in means.items()}
        for fam in self.plan.families():
            results = {r.claim.id: r for r in
                       claims.evaluate_family(self.plan.family(fam), data)}
            for cid, r in results.items():
                want = claims.HOLDS if cid in ("ch-int8-l0.5", "lim-marl-sensor",
                                               "grace-marl-sensor") else claims.FAILS
                self.assertEqual(r.verdict, want, cid)

    def test_the_pilot_sizes_the_plan_at_its_seeds(self):
        root = os.path.join(REPO, "results")
        if not os.path.isdir(os.path.join(root, "sharing")):
            self.skipTest("no pilot under results/")
        sizing = load_sizing()
        runs, dirs = sizing.pilot_runs(root)
        self.assertEqual([r.seed for r in runs], list(range(10)))
        self.assertEqual({r.eval_episodes for r in runs}, {50})
        _, _, seed_v, upper, _ = sizing.pilot_variance(runs)
        self.assertAlmostEqual(seed_v, 63.02, places=1)
        self.assertAlmostEqual(upper, 105.43, places=1)
        var = sizing.planning_variance(upper, self.plan.eval_episodes)
        _, most = sizing.plan_seeds(self.plan, var)
        self.assertEqual(most, len(self.plan.seeds))


if __name__ == "__main__":
    unittest.main()
