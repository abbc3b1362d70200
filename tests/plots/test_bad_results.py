"""Damaged results roots: each is a one-line error naming the file and the problem (exit 1),
or a run dropped with the reason on stderr, never a traceback or a silent drop.

The files damaged here are recorded in their manifests (synth.sign), as if the runner had
written them so: what is tested is the parsing of bytes the manifest vouches for. A file
changed behind its manifest's back is a run dropped before anything parses it
(test_trust.py).

    cd /work/main && /usr/bin/python3 -m unittest discover -s tests/plots -v
"""

import contextlib
import io
import os
import subprocess
import sys
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(REPO, "plots"))
sys.path.insert(0, HERE)

import forage_results as R  # noqa: E402
from forage_report import figures  # noqa: E402
import synth  # noqa: E402

# The subcommand as a user runs it, plots/ on PYTHONPATH.
FIGURES = [sys.executable, "-m", "forage_report", "figures"]
ENV = dict(os.environ, PYTHONPATH=os.path.join(REPO, "plots"))


class DamagedRootTest(synth.TempDirTest):
    def setUp(self):
        super().setUp()
        self.root = os.path.join(self.tmp, "root")
        self.out = os.path.join(self.tmp, "out")
        # Three seeds each of sharing 10 x 40 and MARL: every approach figure has data.
        team, adv = synth.episodes(3, n=4)
        self.dirs = {}
        for approach in ("sharing", "marl"):
            for s in range(3):
                self.dirs[approach, s] = synth.write_run(
                    self.root, "s", approach, approach, s, team_eval=team, adv_eval=adv,
                    rewards=[(10, 10, 10)] * 5, train_episodes=20)

    def main(self, *args):
        """figures.main in process: (exit code, stdout, stderr)."""
        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = figures.main(["--root", self.root, "--out", self.out] + list(args))
        return rc, out.getvalue(), err.getvalue()

    def edit(self, approach, seed, name, change):
        """Change a run's file and record it in the manifest, as if the runner wrote it so."""
        path = os.path.join(self.dirs[approach, seed], name)
        with open(path, "rb") as f:
            data = f.read()
        with open(path, "wb") as f:
            f.write(change(data))
        synth.sign(self.dirs[approach, seed])
        return path

    def assert_one_line_error(self, rc, err, *parts):
        self.assertEqual(rc, 1, err)
        errors = [line for line in err.splitlines() if line.startswith("error:")]
        self.assertEqual(len(errors), 1, err)
        for p in parts:
            self.assertIn(p, errors[0])
        self.assertNotIn("Traceback", err)

    def test_intact_root(self):
        rc, out, err = self.main()
        self.assertEqual(rc, 0, err)
        self.assertNotIn("dropped", err)
        self.assertIn("files written", out)

    def test_non_numeric_eval_csv(self):
        # Line 3 of eval.csv (the second episode): the team total is not a number.
        path = self.edit("marl", 1, "eval.csv",
                         lambda d: d.replace(b"\n1,30,", b"\n1,thirty,", 1))
        rc, _, err = self.main()
        self.assert_one_line_error(rc, err, path, "line 3", "team_resources", "'thirty'",
                                   "not a number")

    def test_non_numeric_train_csv(self):
        path = self.edit("sharing", 0, "train.csv",
                         lambda d: d.replace(b"\n5,0,", b"\n5,zero,", 1))
        rc, _, err = self.main()
        self.assert_one_line_error(rc, err, path, "line 7", "lifetime", "'zero'")

    def test_non_utf8_csv(self):
        path = self.edit("sharing", 2, "timing.csv", lambda d: d.replace(b"step", b"st\xffp", 1))
        rc, _, err = self.main()
        self.assert_one_line_error(rc, err, path, "not UTF-8")

    def test_ragged_row(self):
        path = self.edit("marl", 0, "eval.csv", lambda d: d.replace(b"\n2,30,25,", b"\n2,30\n", 1))
        rc, _, err = self.main()
        self.assert_one_line_error(rc, err, path, "line 4", "fields")

    def test_the_library_raises_a_named_error(self):
        path = self.edit("marl", 1, "eval.csv", lambda d: d.replace(b"\n1,30,", b"\n1,x,", 1))
        with self.assertRaises(R.ResultsError) as cm, contextlib.redirect_stderr(io.StringIO()):
            R.load_root(self.root)
        self.assertIn(path, str(cm.exception))
        # A file of text columns reads as before.
        t = R.read_csv(os.path.join(self.dirs["marl", 0], "timing.csv"))
        self.assertEqual(list(t["phase"]), ["observe", "step"])

    def test_missing_eval_csv_drops_the_run_and_says_why(self):
        os.remove(os.path.join(self.dirs["marl", 1], "eval.csv"))
        rc, out, err = self.main()
        self.assertEqual(rc, 0, err)
        self.assertIn("dropped %s: eval.csv: missing" % self.dirs["marl", 1], err)
        self.assertNotIn("Traceback", err)
        # Its manifest rewritten without it: a run with evaluation episodes must list one.
        synth.sign(self.dirs["marl", 1])
        rc, out, err = self.main()
        self.assertEqual(rc, 0, err)
        self.assertIn("dropped %s: manifest does not list eval.csv" % self.dirs["marl", 1], err)
        self.assertNotIn("Traceback", err)
        with contextlib.redirect_stderr(io.StringIO()):
            res = R.load_root(self.root)
        self.assertEqual([r.seed for r in res.get("marl", 0.001)], [0, 2])

    def test_empty_eval_csv_drops_the_run_and_says_why(self):
        self.edit("marl", 2, "eval.csv", lambda d: b"")
        self.edit("sharing", 1, "eval.csv", lambda d: d.split(b"\n", 1)[0] + b"\n")
        rc, out, err = self.main()
        self.assertEqual(rc, 0, err)
        self.assertIn("dropped %s: eval.csv is empty" % self.dirs["marl", 2], err)
        self.assertIn("dropped %s: eval.csv has 0 of the 4 evaluation episodes"
                      % self.dirs["sharing", 1], err)
        with contextlib.redirect_stderr(io.StringIO()):
            res = R.load_root(self.root)
        self.assertEqual([r.seed for r in res.get("marl", 0.001)], [0, 1])
        self.assertEqual([r.seed for r in res.get("sharing", 0.001, (10, 40))], [0, 2])

    def test_no_evaluation_episodes_is_not_a_drop(self):
        # A timing suite evaluates nothing (eval_episodes = 0): a header-only eval.csv.
        d = synth.write_run(os.path.join(self.tmp, "timing"), "t", "c", "marl", 0,
                            team_eval=[], adv_eval=[])
        err = io.StringIO()
        with contextlib.redirect_stderr(err):
            res = R.load_root(os.path.join(self.tmp, "timing"))
        self.assertEqual([r.path for r in res.runs], [d])
        self.assertNotIn("dropped", err.getvalue())

    def test_missing_root(self):
        missing = os.path.join(self.tmp, "no-such-root")
        rc, out, err = self.main("--root", missing)
        self.assert_one_line_error(rc, err, missing, "does not exist")
        self.assertNotIn("files written", out)
        self.assertFalse(os.path.exists(self.out))

    def test_root_is_a_file(self):
        f = os.path.join(self.tmp, "a-file")
        open(f, "w").close()
        rc, _, err = self.main("--root", f)
        self.assert_one_line_error(rc, err, f, "not a directory")

    def test_command_line(self):
        # The script as a user runs it: exit status 1, one line on stderr, no traceback.
        self.edit("sharing", 0, "eval.csv", lambda d: d + b"\xc3\x28\n")
        p = subprocess.run(FIGURES + ["--root", self.root, "--out", self.out],
                           capture_output=True, text=True, env=ENV)
        self.assertEqual(p.returncode, 1, p.stderr)
        self.assertEqual(p.stderr.count("\n"), 1, p.stderr)
        self.assertIn(os.path.join(self.dirs["sharing", 0], "eval.csv"), p.stderr)
        self.assertIn("not UTF-8", p.stderr)
        p = subprocess.run(FIGURES + ["--root", self.tmp + "/none", "--out", self.out],
                           capture_output=True, text=True, env=ENV)
        self.assertEqual(p.returncode, 1, p.stderr)
        self.assertIn(self.tmp + "/none", p.stderr)
        self.assertEqual(p.stdout, "")


if __name__ == "__main__":
    unittest.main()
