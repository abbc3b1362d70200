"""ci/commit_runs.py: a study's finished runs that count are committed, one commit per cell,
and nothing else is; on synthetic runs under a committed copy of each plan, with the
results root inside that copy's git repository.

    /usr/bin/python3 -m unittest tests/ci/test_commit_runs.py   (from the repository root)
"""

import contextlib
import importlib.util
import io
import json
import os
import subprocess
import sys
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(REPO, "tests", "plots"))

import test_claims  # noqa: E402
import test_communication  # noqa: E402
from synth import TempDirTest, quiet  # noqa: E402

spec = importlib.util.spec_from_file_location("commit_runs", os.path.join(REPO, "ci",
                                                                           "commit_runs.py"))
commit_runs = importlib.util.module_from_spec(spec)
spec.loader.exec_module(commit_runs)


def git(top, *args):
    return subprocess.run(["git", *args], cwd=top, capture_output=True, text=True,
                          check=True).stdout


class CommitRunsTest(TempDirTest):
    def commit_runs(self, top, plan, study="confirmatory", *extra):
        for k, v in (("user.name", "t"), ("user.email", "t@t")):
            git(top, "config", k, v)
        out = io.StringIO()
        with contextlib.redirect_stdout(out), quiet():
            rc = commit_runs.main([study, "--root", os.path.join(top, "results"),
                                   "--plan", plan.path, *extra])
        return rc, out.getvalue()

    def commits(self, top):
        """[(subject, [files])] of the commits after the plan's, oldest first."""
        subjects = git(top, "log", "--reverse", "--format=%H %s").splitlines()[1:]
        return [(s.split(" ", 1)[1], [f for f in git(top, "show", "-z", "--name-only",
                                                     "--format=", s.split()[0]).split("\0")
                                      if f.strip()]) for s in subjects]

    def confirmatory_root(self):
        plan, commit = test_claims.committed_plan(self.tmp)
        top = os.path.dirname(plan.path)
        root = os.path.join(top, "results")

        def run(cell, approach, seed, suite="confirmatory-approaches", **kw):
            return test_claims.conf_run(root, plan, commit, suite, cell, approach, seed,
                                        300 + seed % 10, **kw)
        return plan, commit, top, root, run

    def test_the_confirmatory_runs_that_count_are_committed_one_commit_per_cell(self):
        plan, commit, top, root, run = self.confirmatory_root()
        run("marl", "marl", 100)
        run("marl", "marl", 101)
        run("shared dqn", "shared-dqn", 100)  # a cell name git status would quote
        run("centralised", "centralised", 100, manifest={"git_commit": commit + "-dirty"})
        # A run in flight, and a run of a suite that is not the study's: neither is touched.
        os.rename(run("marl", "marl", 102), os.path.join(root, "confirmatory-approaches",
                                                          "marl", ".seed-102.tmp-1@vm"))
        test_claims.conf_run(root, plan, commit, "other", "marl", "marl", 100, 300)
        # A file staged by someone else stays out of the commits.
        with open(os.path.join(top, "unrelated.txt"), "w") as f:
            f.write("x\n")
        git(top, "add", "unrelated.txt")
        rc, out = self.commit_runs(top, plan, "confirmatory", "--dry-run")
        self.assertEqual((rc, self.commits(top)), (1, []))  # nothing committed
        self.assertIn("would commit: results/confirmatory-approaches: marl at lr 0.001, "
                      "seeds 100-101 (300 and 301 of 500 won)", out)
        rc, out = self.commit_runs(top, plan)
        self.assertEqual(rc, 1)
        got = self.commits(top)
        cpu_s = commit_runs._span([round(commit_runs.manifest_of(os.path.join(
            root, "confirmatory-approaches", "marl", "seed-%d" % k))["cpu_s"]) for k in (100, 101)],
            "%d")
        self.assertEqual([s.split(",")[0] for s, _ in got],
                         ["results/confirmatory-approaches: marl at lr 0.001",
                          "results/confirmatory-approaches: shared dqn at lr 0.001"])
        self.assertEqual(got[0][0], "results/confirmatory-approaches: marl at lr 0.001, seeds "
                         "100-101 (300 and 301 of 500 won); plan %s, commit %s, portable "
                         "numerics, AMD EPYC, %s CPU s" % (plan.sha256[:8], commit[:7], cpu_s))
        self.assertEqual({f.split("/")[2:4][0] for _, files in got for f in files},
                         {"marl", "shared dqn"})
        self.assertTrue(all(f.startswith("results/confirmatory-approaches/") for _, files in got
                            for f in files))
        self.assertIn("results/confirmatory-approaches/marl/seed-101/eval.csv", got[0][1])
        self.assertIn("left: results/confirmatory-approaches/centralised/seed-100: commit "
                      "%s-dirty is not the plan's commit" % commit, out)
        self.assertEqual(git(top, "diff", "--cached", "--name-only"), "unrelated.txt\n")
        # Again: nothing new to commit, the dropped run still named.
        rc, out = self.commit_runs(top, plan)
        self.assertEqual((rc, len(self.commits(top))), (1, 2))
        self.assertNotIn("committed:", out)
        self.assertIn("left: results/confirmatory-approaches/centralised/seed-100", out)

    def test_copies_timing_rounds_and_runs_the_reader_drops(self):
        plan, commit, top, root, run = self.confirmatory_root()
        orig = run("marl", "marl", 100)
        with open(os.path.join(orig, "manifest.json")) as f:
            sha = json.load(f)["config_sha256"]
        run("marl-copy", "marl", 100, same_as=os.path.relpath(orig, root),
            manifest={"config_sha256": sha})
        for seed in range(100, 108):  # timing rounds the plan names
            run("timing-marl", "marl", seed, suite="confirmatory-timing")
        damaged = run("shared-dqn", "shared-dqn", 100)
        with open(os.path.join(damaged, "eval.csv"), "a") as f:
            f.write("1,2,3\n")  # no longer the file its manifest lists
        rc, out = self.commit_runs(top, plan)
        subjects = [s for s, _ in self.commits(top)]
        self.assertIn(next(s for s in subjects if ": marl-copy" in s).split(";")[0],
                      "results/confirmatory-approaches: marl-copy at lr 0.001, seed 100 (300 "
                      "of 500 won), 1 of them copies (same_as)")
        timing = next(s for s in subjects if ": timing-marl" in s)
        self.assertTrue(timing.startswith("results/confirmatory-timing: timing-marl at lr "
                                          "0.001, seeds 100-107; plan"), timing)  # no wins
        self.assertEqual(rc, 1)
        self.assertRegex(out, r"left: results/confirmatory-approaches/shared-dqn/seed-100: .*"
                              r"eval\.csv")
        self.assertNotIn("not read as a run of the study", out)

    def test_the_communication_runs_that_count_are_committed_per_cell(self):
        plan = test_communication.committed_plan(self.tmp)
        cells = test_communication.plan_cells(plan)
        top = os.path.dirname(os.path.dirname(plan.path))
        root = os.path.join(top, "results")
        for seed in (200, 201):
            test_communication.comm_run(root, plan, cells, "channel/fp16,loss-0", seed)
        test_communication.comm_run(root, plan, cells, "channel/int8,loss-0", 200,
                                    manifest={"plan_sha256": "0" * 64})
        rc, out = self.commit_runs(top, plan, "communication")
        self.assertEqual(rc, 1)
        got = self.commits(top)
        self.assertEqual(len(got), 1, got)
        self.assertIn(": fp16,loss-0 at lr 0.001, seeds 200-201 (300 and 300 of 500 won); "
                      "plan %s, commit ccccccc" % plan.sha256[:8], got[0][0])
        self.assertTrue(any("fp16,loss-0/seed-201/manifest.json" in f for f in got[0][1]))
        self.assertFalse([f for f in got[0][1] if "int8" in f])
        self.assertIn("int8,loss-0/seed-200: ", out)
        self.assertIn("not this plan's", out)


if __name__ == "__main__":
    unittest.main()
