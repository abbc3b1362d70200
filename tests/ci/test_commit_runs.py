"""ci/commit_runs.py: a study's finished runs that count are committed, one commit per cell,
and nothing else is; on synthetic runs under a committed copy of each plan, with the
results root inside that copy's git repository.

    /usr/bin/python3 -m unittest tests/ci/test_commit_runs.py   (from the repository root)
"""

import contextlib
import importlib.util
import io
import os
import subprocess
import sys
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(REPO, "tests", "plots"))

import test_claims  # noqa: E402
import test_communication  # noqa: E402
from synth import TempDirTest  # noqa: E402

spec = importlib.util.spec_from_file_location("commit_runs", os.path.join(REPO, "ci",
                                                                           "commit_runs.py"))
commit_runs = importlib.util.module_from_spec(spec)
spec.loader.exec_module(commit_runs)


def git(top, *args):
    return subprocess.run(["git", "-c", "user.name=t", "-c", "user.email=t@t", *args], cwd=top,
                          capture_output=True, text=True, check=True).stdout


class CommitRunsTest(TempDirTest):
    def commit_runs(self, study, plan, *extra):
        top = os.path.dirname(os.path.dirname(plan.path)) if study == "communication" \
            else os.path.dirname(plan.path)
        for k, v in (("user.name", "t"), ("user.email", "t@t")):
            git(top, "config", k, v)
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            rc = commit_runs.main([study, "--root", os.path.join(top, "results"),
                                   "--plan", plan.path, *extra])
        return rc, out.getvalue(), top

    def test_the_confirmatory_runs_that_count_are_committed_per_cell(self):
        plan, commit = test_claims.committed_plan(self.tmp)
        root = os.path.join(os.path.dirname(plan.path), "results")
        run = lambda cell, approach, seed, **kw: test_claims.conf_run(  # noqa: E731
            root, plan, commit, "confirmatory-approaches", cell, approach, seed, 300 + seed % 10,
            **kw)
        run("marl", "marl", 100)
        run("marl", "marl", 101)
        run("centralised", "centralised", 100, manifest={"git_commit": commit + "-dirty"})
        # A run in flight, and a run of a suite that is not the study's: neither is touched.
        os.rename(run("marl", "marl", 102), os.path.join(root, "confirmatory-approaches",
                                                          "marl", ".seed-102.tmp-1@vm"))
        test_claims.conf_run(root, plan, commit, "other", "marl", "marl", 100, 300)
        rc, out, top = self.commit_runs("confirmatory", plan, "--dry-run")
        self.assertEqual(rc, 1)
        self.assertEqual(git(top, "log", "--format=%s"), "plan\n")  # nothing committed
        rc, out, top = self.commit_runs("confirmatory", plan)
        self.assertEqual(rc, 1)
        log = git(top, "log", "--format=%s").splitlines()
        self.assertEqual(len(log), 2, log)
        self.assertTrue(log[0].startswith(
            "results/confirmatory-approaches: marl at lr 0.001, seeds 100-101 (300 and 301 of "
            "500 won); plan %s, commit %s, portable numerics, AMD EPYC" % (
                plan.sha256[:8], commit[:7])), log[0])
        tracked = git(top, "ls-files", "results").split()
        self.assertIn("results/confirmatory-approaches/marl/seed-100/manifest.json", tracked)
        self.assertIn("results/confirmatory-approaches/marl/seed-101/eval.csv", tracked)
        self.assertFalse([t for t in tracked if "centralised" in t or ".tmp" in t
                          or t.startswith("results/other")], tracked)
        self.assertIn("left: results/confirmatory-approaches/centralised/seed-100: commit "
                      "%s-dirty is not the plan's commit" % commit, out)
        # Again: nothing new to commit, the dropped run still named.
        rc, out, top = self.commit_runs("confirmatory", plan)
        self.assertEqual((rc, len(git(top, "log", "--format=%s").splitlines())), (1, 2))
        self.assertNotIn("committed:", out)

    def test_the_communication_runs_that_count_are_committed_per_cell(self):
        plan = test_communication.committed_plan(self.tmp)
        cells = test_communication.plan_cells(plan)
        root = os.path.join(os.path.dirname(os.path.dirname(plan.path)), "results")
        for seed in (200, 201):
            test_communication.comm_run(root, plan, cells, "channel/fp16,loss-0", seed)
        test_communication.comm_run(root, plan, cells, "channel/int8,loss-0", 200,
                                    manifest={"plan_sha256": "0" * 64})
        rc, out, top = self.commit_runs("communication", plan)
        self.assertEqual(rc, 1)
        log = git(top, "log", "--format=%s").splitlines()
        self.assertEqual(len(log), 2, log)
        self.assertIn(": fp16,loss-0 at lr 0.001, seeds 200-201 (300 and 300 of 500 won); "
                      "plan %s, commit ccccccc" % plan.sha256[:8], log[0])
        tracked = git(top, "ls-files", "results").split()
        self.assertTrue(any("fp16,loss-0/seed-201/manifest.json" in t for t in tracked))
        self.assertFalse([t for t in tracked if "int8" in t], tracked)
        self.assertIn("int8,loss-0/seed-200: ", out)
        self.assertIn("not this plan's", out)


if __name__ == "__main__":
    unittest.main()
