"""Tests of forage_report.roles, .replay and .sensitivity, and of the roles.csv
and trace readers of plots/forage_results they use.

    cd /work/main && /usr/bin/python3 -m unittest discover -s tests/plots -v

Fixtures (tests/plots/fixtures_roles/): ``explorer/roles.csv`` and ``flat/roles.csv`` are
hand-written with numbers chosen so the index is known (an explorer 19 points above the
next; a flat team, 5 points); ``traced-run/`` is a real tiny run (traced-run.toml) whose
every evaluation episode is traced, so the roles.csv the C++ runner wrote can be checked
against the same numbers recomputed from its trace. The replay trace and the sensitivity
roots are written by the tests into temporary directories.
"""

import contextlib
import csv
import hashlib
import io
import json
import math
import os
import shutil
import sys
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(REPO, "plots"))
sys.path.insert(0, HERE)

import forage_results as R  # noqa: E402
import synth  # noqa: E402
from forage_report import replay, roles, sensitivity  # noqa: E402

FIX = os.path.join(HERE, "fixtures_roles")


# ------------------------------------------------------------------------ role metrics

class DifferentiationTest(unittest.TestCase):
    def test_top_minus_second(self):
        a, pts = roles.differentiation({0: 0.2, 1: 0.79, 2: 0.60, 3: 0.2})
        self.assertEqual(a, 1)
        self.assertAlmostEqual(pts, 19.0)

    def test_nan_ignored_and_too_few(self):
        a, pts = roles.differentiation({0: math.nan, 1: 0.3, 2: 0.25})
        self.assertEqual(a, 1)
        self.assertAlmostEqual(pts, 5.0)
        a, pts = roles.differentiation({0: math.nan, 1: 0.3})
        self.assertIsNone(a)
        self.assertTrue(math.isnan(pts))

    def test_tie_has_no_top_agent(self):
        self.assertEqual(roles.differentiation({0: 0.0, 1: 0.0, 2: 0.0}), (None, 0.0))

    def test_claim_is_strictly_above_ten_points(self):
        self.assertEqual(roles.claim(19.0), roles.HOLDS)
        self.assertEqual(roles.claim(10.0), roles.NOT_HOLDS)
        self.assertEqual(roles.claim(10.001), roles.HOLDS)
        self.assertEqual(roles.claim(5.0), roles.NOT_HOLDS)
        self.assertEqual(roles.claim(math.nan), roles.NO_DATA)


class RolesFixtureTest(unittest.TestCase):
    def test_explorer_fixture_holds_with_19_points(self):
        rows = R.read_roles(os.path.join(FIX, "explorer"))
        x = roles.role_index(rows, "train")
        self.assertEqual(x["explorer_agent"], 1)
        self.assertAlmostEqual(x["explorer_index_pts"], 19.0)  # 0.79 - 0.60
        self.assertEqual(x["paper_role_claim"], "holds")
        self.assertEqual(x["disruptor_agent"], 3)
        self.assertAlmostEqual(x["disruptor_index_pts"], 5.0)  # 0.55 - 0.50 (the leader)
        # Team means over the five active agents; agent 4 has no distances (no collection).
        self.assertAlmostEqual(x["team_resources_per_episode"],
                               (30 / 40 + 11 / 36 + 20 / 36 + 25 / 36 + 0) / 5)
        self.assertAlmostEqual(x["team_mean_d_adversary"], (3 + 12 + 6 + 2) / 4)
        self.assertAlmostEqual(x["team_mean_d_teammate"], (4 + 15 + 8 + 5) / 4)
        self.assertAlmostEqual(x["team_cells_per_episode"], (50 + 90 + 60 + 40 + 30) / 5)
        self.assertAlmostEqual(x["explorer_mean_d_teammate"], 15)
        self.assertAlmostEqual(x["others_mean_d_teammate"], (4 + 8 + 5) / 3)
        self.assertAlmostEqual(x["disruptor_mean_d_adversary"], 2)
        self.assertAlmostEqual(x["others_mean_d_adversary"], (3 + 12 + 6) / 3)
        self.assertAlmostEqual(x["agent1_share_a"], 0.79)
        self.assertTrue(math.isnan(x["agent4_share_a"]))

    def test_explorer_fixture_eval_does_not_hold_and_tied_disruptor(self):
        x = roles.role_index(R.read_roles(os.path.join(FIX, "explorer")), "eval")
        self.assertEqual(x["explorer_agent"], 0)
        self.assertAlmostEqual(x["explorer_index_pts"], 5.0)  # 0.30 - 0.25
        self.assertEqual(x["paper_role_claim"], "does not hold")
        self.assertIsNone(x["disruptor_agent"])  # four allies tie at 0.30
        self.assertEqual(x["disruptor_index_pts"], 0.0)

    def test_flat_fixture_does_not_hold(self):
        rows = R.read_roles(os.path.join(FIX, "flat", "roles.csv"))
        x = roles.role_index(rows, "train")
        self.assertEqual(x["explorer_agent"], 1)
        self.assertAlmostEqual(x["explorer_index_pts"], 5.0)  # 0.30 - 0.25
        self.assertEqual(x["paper_role_claim"], "does not hold")
        self.assertEqual(x["disruptor_agent"], 0)
        self.assertAlmostEqual(x["disruptor_index_pts"], 2.0)
        # eval: only one agent earned anything: no index; inactive agents left out of means.
        e = roles.role_index(rows, "eval")
        self.assertTrue(math.isnan(e["explorer_index_pts"]))
        self.assertEqual(e["paper_role_claim"], "no data")
        self.assertAlmostEqual(e["team_resources_per_episode"], (0 + 2 / 10) / 2)
        self.assertAlmostEqual(e["team_cells_per_episode"], (12 + 14) / 2)
        self.assertAlmostEqual(e["team_mean_d_adversary"], 3.0)

    def test_shares(self):
        s = roles.reward_shares(R.read_roles(os.path.join(FIX, "explorer")), "train")
        self.assertEqual(sorted(s), [0, 1, 2, 3, 4])
        self.assertEqual(s[1], (0.11, 0.1, 0.79))
        self.assertAlmostEqual(sum(s[0]), 1.0)

    def test_missing_file(self):
        self.assertIsNone(R.read_roles(os.path.join(FIX, "nowhere")))
        self.assertEqual(roles.run_index(os.path.join(FIX, "nowhere")), {})


class TraceBehaviourTest(unittest.TestCase):
    def test_hand_built_trace(self):
        # Leader (0) and ally (1) on a 5 x 5 grid, one adversary (2).
        def row(step, agent, role, x, y, c=0, parts=(0, 0, 0)):
            return {"episode": 0, "step": step, "agent": agent, "role": role, "x": x, "y": y,
                    "collected": c, "r_c": parts[0], "r_e": parts[1], "r_a": parts[2]}
        rows = [row(0, 0, "leader", 0, 0), row(0, 1, "ally", 4, 4), row(0, 2, "adversary", 2, 0),
                # step 1: the leader collects at (1, 0): adversary (2, 1) 1 + 1 = 2 away, ally (4, 3)
                # 3 + 3 = 6 away
                row(1, 0, "leader", 1, 0, 1, (1, 2, 1)), row(1, 1, "ally", 4, 3),
                row(1, 2, "adversary", 2, 1),
                # step 2: the ally collects at (4, 2): adversary |4-2|+|2-2| = 2, leader 3 + 2 = 5
                row(2, 0, "leader", 1, 0), row(2, 1, "ally", 4, 2, 1, (1, 1, 2)),
                row(2, 2, "adversary", 2, 2)]
        b = roles.trace_behaviour(rows)
        self.assertEqual(sorted(b), [0, 1])  # team agents only
        self.assertEqual(b[0]["resources"], 1)
        self.assertEqual(b[0]["mean_d_adversary"], 2)
        self.assertEqual(b[0]["mean_d_teammate"], 6)
        self.assertEqual(b[0]["cells_per_episode"], 2)  # (0,0), (1,0)
        self.assertEqual(b[1]["mean_d_adversary"], 2)
        self.assertEqual(b[1]["mean_d_teammate"], 5)
        self.assertEqual(b[1]["cells_per_episode"], 3)
        self.assertAlmostEqual(b[0]["share_e"], 0.5)
        self.assertAlmostEqual(b[1]["share_a"], 0.5)

    def test_runner_roles_csv_agrees_with_its_trace(self):
        # A real run whose every evaluation episode is traced: the runner's roles.csv eval
        # rows must be what the trace gives.
        d = os.path.join(FIX, "traced-run")
        with open(os.path.join(d, "manifest.json")) as f:
            m = json.load(f)
        self.assertEqual(m["config"]["run"]["trace_eval"], m["config"]["run"]["eval_episodes"])
        got = roles.trace_behaviour(R.read_trace(os.path.join(d, "trace.csv")))
        want = roles.phase_rows(R.read_roles(d), "eval")
        self.assertEqual(sorted(got), sorted(want))
        self.assertGreater(sum(got[a]["resources"] for a in got), 5)  # a non-trivial check
        for a in want:
            self.assertEqual(got[a]["episodes"], want[a]["episodes"])
            for k in ("resources", "mean_d_adversary", "mean_d_teammate", "cells_per_episode",
                      "share_c", "share_e", "share_a"):
                w, g = want[a][k], got[a][k]
                if math.isnan(w):
                    self.assertTrue(math.isnan(g), (a, k, g))
                else:
                    self.assertAlmostEqual(g, w, places=6, msg=(a, k))


def _write_manifest(d, suite, cell, seed, config, status="complete", same_as=None):
    os.makedirs(d, exist_ok=True)
    sha = hashlib.sha256((json.dumps(config, sort_keys=True) + str(seed)).encode()).hexdigest()
    # No evaluation: the roles index reads roles.csv alone.
    m = {"suite": suite, "cell": cell, "approach": config["run"]["approach"], "seed": seed,
         "config_sha256": sha, "status": status, "training_episodes": 400,
         "eval_episodes": 0, "eval_successes": 0, "config": config}
    if same_as:
        m["same_as"] = same_as
    with open(os.path.join(d, "manifest.json"), "w") as f:
        json.dump(m, f)


class IndexCliTest(synth.TempDirTest):
    def test_cli_writes_one_row_per_run_and_phase(self):
        cfg = synth.config("sharing", 10, 40, 0.001, 0)
        for seed, fx in ((0, "explorer"), (1, "flat")):
            d = os.path.join(self.tmp, "sens", "we=1", "seed-%d" % seed)
            _write_manifest(d, "sens", "we=1", seed, cfg)
            shutil.copy(os.path.join(FIX, fx, "roles.csv"), d)
            synth.sign(d)
        d = os.path.join(self.tmp, "sens", "we=1", "seed-2")  # unfinished: skipped
        _write_manifest(d, "sens", "we=1", 2, cfg, status="running")
        shutil.copy(os.path.join(FIX, "explorer", "roles.csv"), d)
        out = os.path.join(self.tmp, "idx.csv")
        with synth.quiet(), contextlib.redirect_stdout(io.StringIO()):
            self.assertEqual(roles.main(["--root", self.tmp, "--out", out]), 0)
        with open(out, newline="") as f:
            rows = list(csv.DictReader(f))
        self.assertEqual([(r["seed"], r["phase"]) for r in rows],
                         [("0", "train"), ("0", "eval"), ("1", "train"), ("1", "eval")])
        self.assertEqual(rows[0]["explorer_agent"], "1")
        self.assertAlmostEqual(float(rows[0]["explorer_index_pts"]), 19.0)
        self.assertEqual(rows[0]["paper_role_claim"], "holds")
        self.assertEqual(rows[0]["suite"], "sens")
        self.assertEqual(rows[0]["cell"], "we=1")
        self.assertEqual(rows[1]["disruptor_agent"], "")  # tie
        self.assertEqual(rows[2]["paper_role_claim"], "does not hold")
        self.assertEqual(rows[3]["paper_role_claim"], "no data")
        self.assertEqual(rows[3]["explorer_index_pts"], "")
        self.assertEqual(list(rows[0])[:13], roles.COLUMNS[:13])
        # default output path
        with synth.quiet(), contextlib.redirect_stdout(io.StringIO()):
            roles.main(["--root", self.tmp])
        self.assertTrue(os.path.exists(os.path.join(self.tmp, "roles_index.csv")))


# ----------------------------------------------------------------------------- replay

TRACE = """episode,step,agent,role,x,y,action,collected,r_c,r_e,r_a,reward
0,0,0,leader,0,0,none,0,0,0,0,0
0,0,1,ally,4,1,none,0,0,0,0,0
0,0,2,adversary,2,1,none,0,0,0,0,0
0,1,0,leader,1,0,right,1,1,0.5,0.5,2
0,1,1,ally,4,2,down,0,0,0,0,0
0,1,2,adversary,2,2,down,1,1,0,0,1
0,2,0,leader,1,1,down,0,0,0,0,0
0,2,1,ally,4,3,down,0,0,0,0,0
0,2,2,adversary,2,2,stay,0,0,0,0,0
0,3,0,leader,1,0,up,0,0,0,0,0
0,3,1,ally,4,4,down,0,0,0,0,0
0,3,2,adversary,3,2,right,0,0,0,0,0
0,4,0,leader,1,0,stay,0,0,0,0,0
0,4,1,ally,3,4,left,1,1,0.2,0.8,2
0,4,2,adversary,3,3,down,1,1,0,0,1
1,0,0,leader,2,2,none,0,0,0,0,0
1,0,2,adversary,0,0,none,0,0,0,0,0
1,1,0,leader,2,3,down,1,1,0,0,1
1,1,2,adversary,0,1,down,0,0,0,0,0
"""
# Episode 0's resources: (1,0) collected at step 1 by the leader, (2,2) at step 1 by the
# adversary, (4,4) never (the ally stands on it at step 3 without collecting), (3,4) at
# step 4 by the ally; the adversary's collected=1 at (3,3) is not a resource (ignored), and
# the leader back on (1,0) at step 3 changes nothing.
RESOURCES = """episode,x,y
0,1,0
0,2,2
0,4,4
0,3,4
1,2,3
1,4,0
"""


class ReplayTest(synth.TempDirTest):
    def setUp(self):
        super().setUp()
        self.dir = os.path.join(self.tmp, "trace")
        os.makedirs(self.dir)
        with open(os.path.join(self.dir, "trace.csv"), "w") as f:
            f.write(TRACE)
        with open(os.path.join(self.dir, "resources.csv"), "w") as f:
            f.write(RESOURCES)
        self.rows = R.read_trace(os.path.join(self.dir, "trace.csv"))
        self.res = R.read_resources(os.path.join(self.dir, "resources.csv"))

    def test_remaining_resources_per_step(self):
        ep = replay.episode_rows(self.rows, 0)
        res = self.res[0]
        self.assertEqual(replay.remaining_resources(res, ep, 0), [(1, 0), (2, 2), (3, 4), (4, 4)])
        self.assertEqual(replay.remaining_resources(res, ep, 1), [(3, 4), (4, 4)])
        self.assertEqual(replay.remaining_resources(res, ep, 2), [(3, 4), (4, 4)])
        self.assertEqual(replay.remaining_resources(res, ep, 3), [(3, 4), (4, 4)])
        self.assertEqual(replay.remaining_resources(res, ep, 4), [(4, 4)])
        steps, by = replay.collection_steps(res, ep)
        self.assertEqual(steps, {(1, 0): 1, (2, 2): 1, (4, 4): None, (3, 4): 4})
        self.assertEqual(by, {(1, 0): "leader", (2, 2): "adversary", (3, 4): "ally"})
        # episode 1 is separate
        ep1 = replay.episode_rows(self.rows, 1)
        self.assertEqual(replay.remaining_resources(self.res[1], ep1, 1), [(4, 0)])

    def test_episode_counts_and_grid(self):
        e = replay.Episode(self.dir, 0)
        self.assertEqual(e.size, 5)  # no config.toml: 1 + the largest coordinate
        self.assertEqual(e.collected_by(1), (1, 1))
        self.assertEqual(e.collected_by(4), (2, 1))
        self.assertEqual(e.labels, {0: "L", 1: "A1", 2: "X1"})
        with open(os.path.join(self.dir, "config.toml"), "w") as f:
            f.write("[run]\nsize = 3\n\n[env]\ndensity = 0.1\nsize = 7   # cells\n")
        self.assertEqual(replay.Episode(self.dir, 0).size, 7)

    def test_emergent_roles_tagged_from_roles_csv(self):
        self.assertEqual(replay.Episode(self.dir, 0).roles_line, "")  # no roles.csv
        header = ("phase,agent,role,episodes,resources,r_c,r_e,r_a,share_c,share_e,share_a,"
                  "mean_d_adversary,mean_d_teammate,cells_per_episode\n")
        with open(os.path.join(self.dir, "roles.csv"), "w") as f:
            # Evaluation: the ally takes 0.7 of its reward from Ra against the leader's 0.2
            # (explorer, 50 points); Re 0.2 against 0.1 (10 points: not above 10, no role).
            f.write(header + "eval,0,leader,2,3,1,1,1,0.7,0.1,0.2,4,5,30\n"
                             "eval,1,ally,2,3,1,1,1,0.1,0.2,0.7,4,5,30\n"
                             "train,0,leader,2,3,1,1,1,0.1,0.8,0.1,4,5,30\n"
                             "train,1,ally,2,3,1,1,1,0.8,0.1,0.1,4,5,30\n")
        e = replay.Episode(self.dir, 0)
        self.assertEqual(e.labels, {0: "L", 1: "A1 explorer", 2: "X1"})
        self.assertIn("explorer A1: Ra share +50.0 pts", e.roles_line)
        self.assertIn("disruptor A1: Re share +10.0 pts over the next agent (not above 10: no role)",
                      e.roles_line)

    def test_choose_frames(self):
        self.assertEqual(replay.choose_frames(range(5), 120), [0, 1, 2, 3, 4])
        f = replay.choose_frames(range(201), 10)
        self.assertEqual(len(f), 10)
        self.assertEqual((f[0], f[-1]), (0, 200))
        self.assertEqual(f, sorted(set(f)))

    def test_renders_gif_and_png(self):
        prefix = os.path.join(self.tmp, "out", "ep0")
        with contextlib.redirect_stdout(io.StringIO()):
            rc = replay.main([self.dir, "--episode", "0", "--out", prefix, "--fps", "4",
                              "--max-frames", "3"])
        self.assertEqual(rc, 0)
        for ext in ("gif", "png"):
            p = prefix + "." + ext
            self.assertTrue(os.path.exists(p), p)
            self.assertGreater(os.path.getsize(p), 1000, p)
        from PIL import Image
        with Image.open(prefix + ".gif") as im:
            self.assertEqual(im.n_frames, 3)  # steps 0, 2, 4
        with Image.open(prefix + ".png") as im:
            self.assertGreater(im.size[0], 200)

    def test_missing_episode(self):
        with self.assertRaises(SystemExit):
            replay.Episode(self.dir, 9)


# ------------------------------------------------------------------------- sensitivity

def sens_run(root, suite, cell, seed, we, wa, sigma, index_pts, wins, *, lifetimes=10, epl=40,
             approach="sharing", same_as=None):
    """A sharing run at (we, wa, sigma) whose explorer (agent 1) stands index_pts points
    above the next team agent in the training Ra shares, and whose team wins `wins` of 10
    evaluation episodes (team total 30 in a win, 20 otherwise: mean 20 + wins)."""
    t, a = synth.episodes(wins, n=10)
    d = synth.write_run(root, suite, cell, approach, seed, lifetimes=lifetimes, epl=epl,
                        team_eval=t, adv_eval=a, train_episodes=2, same_as=same_as)
    with open(os.path.join(d, "manifest.json")) as f:
        m = json.load(f)
    m["config"]["reward"].update({"w_adversary": we, "w_ally": wa})
    m["config"]["mutation"]["sigma"] = sigma
    m["config"]["run"]["trace_eval"] = 1
    m["config_sha256"] = hashlib.sha256(
        (json.dumps(m["config"], sort_keys=True) + str(seed)).encode()).hexdigest()
    with open(os.path.join(d, "manifest.json"), "w") as f:
        json.dump(m, f)
    share_a = [0.10, 0.20 + index_pts / 100.0, 0.20, 0.15, 0.10]
    with open(os.path.join(d, "roles.csv"), "w") as f:
        f.write("phase,agent,role,episodes,resources,r_c,r_e,r_a,share_c,share_e,share_a,"
                "mean_d_adversary,mean_d_teammate,cells_per_episode\n")
        for ph in ("train", "eval"):
            for i, s in enumerate(share_a):
                f.write("%s,%d,%s,40,10,1,1,1,%g,%g,%g,5,5,30\n" % (
                    ph, i, "leader" if i == 0 else "ally", (1 - s) / 2, (1 - s) / 2, s))
    synth.sign(d)  # the manifest names its files as the runner's would
    return d


# (we, wa) at sigma 0.01 -> per-seed explorer index, per-seed wins
GRID = {(0.5, 0.5): ([5, 12, 8], [4, 5, 6]),    # 1 of 3 seeds > 10: no
        (0.5, 2.0): ([15, 20, 9], [1, 2, 3]),   # 2 of 3: holds
        (1.0, 0.5): ([11, 3, 4], [7, 7, 7]),    # 1 of 3: no
        (1.0, 2.0): ([30, 25, 12], [0, 0, 3])}  # 3 of 3: holds
SIGMAS = {0.1: ([20, 30, 2], [5, 5, 5]), 0.3: ([1, 2, 3], [9, 8, 7])}


def sensitivity_root(root):
    for (we, wa), (idx, wins) in GRID.items():
        for s in range(3):
            sens_run(root, "sensitivity", "we=%g,wa=%g" % (we, wa), s, we, wa, 0.01, idx[s], wins[s])
    for sigma, (idx, wins) in SIGMAS.items():
        for s in range(3):
            sens_run(root, "sensitivity-sigma", "sigma=%g" % sigma, s, 0.5, 0.5, sigma, idx[s], wins[s])
    for s in range(3):  # the shared cell: a copy of we=0.5,wa=0.5 (same config) counts once
        idx, wins = GRID[(0.5, 0.5)]
        sens_run(root, "sensitivity-sigma", "sigma=0.01", s, 0.5, 0.5, 0.01, idx[s], wins[s],
                 same_as="sensitivity/we=0.5,wa=0.5/seed-%d" % s)
    # Not in the family: another split, and MARL.
    sens_run(root, "sharing", "L5", 0, 0.5, 0.5, 0.01, 50, 10, lifetimes=5, epl=80)
    sens_run(root, "approaches", "marl", 0, 0.5, 0.5, 0.01, 50, 10, approach="marl")


class SensitivityTest(synth.TempDirTest):
    def setUp(self):
        super().setUp()
        self.root = os.path.join(self.tmp, "root")
        sensitivity_root(self.root)

    def test_cells_and_verdicts(self):
        with synth.quiet():
            pts = sensitivity.load_points(self.root)
        self.assertEqual(len(pts), 3 * (len(GRID) + len(SIGMAS)))  # copies and outsiders out
        cells = sensitivity.group_cells(pts)
        for (we, wa), (idx, wins) in GRID.items():
            c = cells[(we, wa, 0.01)]
            self.assertEqual(c.seeds, [0, 1, 2])
            self.assertAlmostEqual(c.mean("explorer_index"), sum(idx) / 3.0, places=9)
            self.assertAlmostEqual(c.mean("successes"), sum(wins) / 3.0)
            self.assertAlmostEqual(c.mean("team_resources"), 20 + sum(wins) / 3.0)
            self.assertEqual(c.eval_n, 10)
        self.assertFalse(cells[(0.5, 0.5, 0.01)].holds())
        self.assertTrue(cells[(0.5, 2.0, 0.01)].holds())
        self.assertFalse(cells[(1.0, 0.5, 0.01)].holds())
        self.assertTrue(cells[(1.0, 2.0, 0.01)].holds())
        self.assertEqual(cells[(1.0, 2.0, 0.01)].claim_seeds, 3)
        self.assertTrue(cells[(0.5, 0.5, 0.1)].holds())
        self.assertFalse(cells[(0.5, 0.5, 0.3)].holds())
        wes, was, grid = sensitivity.weight_grid(cells, 0.01)
        self.assertEqual((wes, was), ([0.5, 1.0], [0.5, 2.0]))
        self.assertEqual(grid[(1, 1)].we, 1.0)
        self.assertEqual(grid[(1, 1)].wa, 2.0)
        self.assertEqual([c.sigma for c in sensitivity.sigma_line(cells)], [0.01, 0.1, 0.3])

    def test_seed_filter_and_strict_majority(self):
        with synth.quiet():
            cells = sensitivity.group_cells(sensitivity.load_points(self.root, seeds={0, 1}))
        self.assertTrue(cells[(0.5, 2.0, 0.01)].holds())    # 15, 20: 2 of 2
        self.assertFalse(cells[(0.5, 0.5, 0.01)].holds())   # 5, 12: 1 of 2 is no majority
        self.assertFalse(cells[(1.0, 0.5, 0.01)].holds())   # 11, 3
        self.assertEqual(len(cells[(1.0, 2.0, 0.01)].pts), 2)

    def test_draws_every_figure_and_summary(self):
        out = os.path.join(self.tmp, "figs")
        with synth.quiet(), contextlib.redirect_stdout(io.StringIO()):
            self.assertEqual(sensitivity.main(["--root", self.root, "--out", out]), 0)
        for stem in ("weights_explorer_index", "weights_successes", "weights_team_resources",
                     "sigma_explorer_index", "sigma_successes", "sigma_team_resources"):
            for ext in ("png", "pdf"):
                p = os.path.join(out, stem + "." + ext)
                self.assertTrue(os.path.exists(p), p)
                self.assertGreater(os.path.getsize(p), 1000, p)
        with open(os.path.join(out, "sensitivity.csv"), newline="") as f:
            rows = {(r["w_adversary"], r["w_ally"], r["sigma"]): r for r in csv.DictReader(f)}
        self.assertEqual(len(rows), 6)
        r = rows[("1", "2", "0.01")]
        self.assertEqual(r["paper_role_claim"], "holds")
        self.assertEqual(r["seeds_index_gt_10"], "3")
        self.assertAlmostEqual(float(r["explorer_index_mean_pts"]), (30 + 25 + 12) / 3.0, places=2)
        self.assertEqual(r["explorer_agent_per_seed"], "1 1 1")
        self.assertEqual(rows[("0.5", "0.5", "0.01")]["paper_role_claim"], "does not hold")
        self.assertAlmostEqual(float(rows[("0.5", "0.5", "0.3")]["successes_mean"]), 8.0)

    def test_absent_data_is_skipped(self):
        out = os.path.join(self.tmp, "none")
        with synth.quiet():
            self.assertEqual(sensitivity.draw(os.path.join(self.tmp, "missing"), out), [])
        self.assertFalse(os.path.exists(out))
        # Only the sigma suite: the heatmaps are skipped, the sigma figures drawn.
        only = os.path.join(self.tmp, "only-sigma")
        for sigma, (idx, wins) in SIGMAS.items():
            sens_run(only, "sensitivity-sigma", "s%g" % sigma, 0, 0.5, 0.5, sigma, idx[0], wins[0])
        err = io.StringIO()
        with contextlib.redirect_stderr(err):
            written = sensitivity.draw(only, out)
        names = {os.path.basename(p) for p in written}
        self.assertIn("sigma_successes.png", names)
        self.assertNotIn("weights_successes.png", names)
        self.assertIn("heatmaps skipped", err.getvalue())


if __name__ == "__main__":
    unittest.main()
