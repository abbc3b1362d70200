"""The reader counts a run only when its files check out against its manifest (the
checks the analysis relies on): every file the manifest's "files" lists is a
regular file of the listed size and sha256, and the manifest lists at least eval.csv. A
damaged or untrusted run is left out of every figure and claim, with a note naming its
directory and the reason, which the claims report prints under "Notes from loading".

    cd /work/main && /usr/bin/python3 -m unittest discover -s tests/plots -v
"""

import json
import os
import subprocess
import sys
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(REPO, "plots"))
sys.path.insert(0, HERE)

import forage_results as R  # noqa: E402
import synth  # noqa: E402

ENV = dict(os.environ, PYTHONPATH=os.path.join(REPO, "plots"))
# How long the reader may take on a tiny root in a child process before the test calls it
# hung (a FIFO read waits for a writer forever): far above the second it needs.
HANG_S = 30


class TrustTest(synth.TempDirTest):
    """Three seeds each of sharing 10 x 40 and MARL, 4 evaluation episodes each: 3 wins
    (team 30 against 25) and a loss (team 20)."""

    def setUp(self):
        super().setUp()
        self.root = os.path.join(self.tmp, "root")
        team, adv = synth.episodes(3, n=4)
        self.dirs = {}
        for approach in ("sharing", "marl"):
            for s in range(3):
                self.dirs[approach, s] = synth.write_run(
                    self.root, "s", approach, approach, s, team_eval=team, adv_eval=adv,
                    rewards=[(10, 10, 10)] * 5, train_episodes=20)
        self.victim = self.dirs["marl", 1]

    def load(self):
        with synth.quiet():
            return R.load_root(self.root)

    def assert_dropped(self, res, d, *reason):
        """d is in no group of res, and one note names it with every part of reason."""
        self.assertNotIn(d, [r.path for r in res.runs])
        mine = [n for n in res.notes if d in n]
        self.assertEqual(len(mine), 1, res.notes)
        for part in reason:
            self.assertIn(part, mine[0])
        # The others are all there.
        self.assertEqual(len(res.runs), 5, res.notes)

    def edit_eval(self, old, new):
        path = os.path.join(self.victim, "eval.csv")
        with open(path, "rb") as f:
            data = f.read()
        self.assertIn(old, data)
        with open(path, "wb") as f:
            f.write(data.replace(old, new, 1))
        return path

    def edit_manifest(self, change):
        path = os.path.join(self.victim, "manifest.json")
        with open(path) as f:
            m = json.load(f)
        change(m)
        with open(path, "w") as f:
            json.dump(m, f)

    def test_an_intact_root_is_read_whole(self):
        res = self.load()
        self.assertEqual(len(res.runs), 6)
        self.assertEqual(res.notes, [])
        self.assertEqual(R.eval_wins(res.get("marl", 0.001)[1]), (3.0, 1.0, 4))

    def test_eval_csv_edited_to_the_same_size_is_dropped(self):
        # The reproduction: the loss (line 5, team 20 against 25) made a win of
        # the same number of bytes; the size check passes and the sha256 does not.
        self.edit_eval(b"\n3,20,25,0,20,", b"\n3,90,25,1,90,")
        with open(os.path.join(self.victim, "manifest.json")) as f:
            listed = json.load(f)["files"]["eval.csv"]["bytes"]
        self.assertEqual(os.path.getsize(os.path.join(self.victim, "eval.csv")), listed)
        res = self.load()
        self.assert_dropped(res, self.victim, "eval.csv: sha256 differs from the manifest")
        self.assertEqual([r.seed for r in res.get("marl", 0.001)], [0, 2])

    def test_eval_csv_edited_to_another_size_is_dropped(self):
        self.edit_eval(b"\n3,20,25,0,20,", b"\n3,100,25,1,100,")
        res = self.load()
        self.assert_dropped(res, self.victim, "eval.csv", "bytes, the manifest says")

    def test_a_manifest_without_files_is_not_trusted(self):
        self.edit_manifest(lambda m: m.pop("files"))
        self.assert_dropped(self.load(), self.victim, "manifest lists no files")
        # An empty map lists nothing either.
        self.edit_manifest(lambda m: m.update(files={}))
        self.assert_dropped(self.load(), self.victim, "manifest lists no files")

    def test_a_manifest_that_disagrees_with_its_place_or_itself_is_not_trusted(self):
        # seed -1 in seed-1/, a cell of another directory, config null,
        # eval_episodes -3 (the manifest is not in its own files map: no re-signing).
        for change, reason in ((lambda m: m.update(seed=-1), "seed is -1"),
                               (lambda m: m.update(seed=2), "says seed 2, its directory is seed-1"),
                               (lambda m: m.update(cell="../../etc"), "says cell '../../etc'"),
                               (lambda m: m.update(config=None), "config"),
                               (lambda m: m.update(config=[1]), "config is not a table"),
                               (lambda m: m.update(eval_episodes=-3), "eval_episodes is -3"),
                               (lambda m: m.update(eval_successes=9), "exceeds eval_episodes"),
                               # a config the reader cannot use: a note, no traceback
                               (lambda m: m.update(config={"run": 5}), "not a table of tables"),
                               (lambda m: m["config"]["env"].update(allies="x"),
                                "config env.allies is 'x'")):
            with open(os.path.join(self.victim, "manifest.json")) as f:
                before = f.read()
            self.edit_manifest(change)
            self.assert_dropped(self.load(), self.victim, reason)
            with open(os.path.join(self.victim, "manifest.json"), "w") as f:
                f.write(before)
        self.assertEqual(len(self.load().runs), 6)

    def test_a_manifest_listing_no_eval_csv_is_not_trusted(self):
        self.edit_manifest(lambda m: m["files"].pop("eval.csv"))
        self.assert_dropped(self.load(), self.victim, "eval.csv")

    def test_a_manifest_entry_that_is_not_a_size_and_hash_is_not_trusted(self):
        self.edit_manifest(lambda m: m["files"]["eval.csv"].update(sha256="0" * 10))
        self.assert_dropped(self.load(), self.victim, "eval.csv", "sha256")
        self.edit_manifest(lambda m: m["files"].update({"../x": {"bytes": 0, "sha256": "0" * 64}}))
        self.assert_dropped(self.load(), self.victim, "'../x'")

    def test_a_listed_file_missing_is_dropped(self):
        os.remove(os.path.join(self.victim, "rewards.csv"))
        self.assert_dropped(self.load(), self.victim, "rewards.csv: missing")

    def test_a_file_the_reader_opens_unlisted_is_dropped(self):
        # A rewards.csv edited and its entry deleted: unchecked bytes are never read.
        self.edit_manifest(lambda m: m["files"].pop("rewards.csv"))
        self.assert_dropped(self.load(), self.victim, "rewards.csv is not in the manifest's files")

    def test_a_directory_or_a_device_in_a_files_place_is_dropped(self):
        p = os.path.join(self.victim, "eval.csv")
        os.remove(p)
        os.mkdir(p)
        self.assert_dropped(self.load(), self.victim, "eval.csv: a directory, not a regular file")
        os.rmdir(p)
        os.symlink(os.devnull, p)
        self.assert_dropped(self.load(), self.victim,
                            "eval.csv: a character device, not a regular file")

    def reader_in_a_child(self, code):
        """Run code (with R imported and root set) in a child process; its stdout. A child
        that takes HANG_S seconds has hung: the test fails, and finishes."""
        prog = "import json, forage_results as R\nroot = %r\n%s" % (self.root, code)
        try:
            p = subprocess.run([sys.executable, "-c", prog], capture_output=True, text=True,
                               env=ENV, timeout=HANG_S)
        except subprocess.TimeoutExpired:
            self.fail("the reader hung on a FIFO (no answer in %d s)" % HANG_S)
        self.assertEqual(p.returncode, 0, p.stderr)
        return p.stdout

    def test_a_fifo_in_place_of_eval_csv_does_not_hang(self):
        p = os.path.join(self.victim, "eval.csv")
        os.remove(p)
        os.mkfifo(p)
        out = self.reader_in_a_child(
            "res = R.load_root(root, quiet=True)\n"
            "print(json.dumps([[r.path for r in res.runs], res.notes]))")
        paths, notes = json.loads(out)
        self.assertNotIn(self.victim, paths)
        self.assertEqual(len(paths), 5)
        self.assertTrue(any(self.victim in n and "eval.csv: a FIFO, not a regular file" in n
                            for n in notes), notes)

    def test_a_fifo_manifest_or_a_fifo_unlisted_file_does_not_hang(self):
        os.mkfifo(os.path.join(self.dirs["sharing", 0], "roles.csv"))  # not listed
        m = os.path.join(self.dirs["sharing", 1], "manifest.json")
        os.remove(m)
        os.mkfifo(m)
        os.mkfifo(os.path.join(self.tmp, "fifo.csv"))  # outside any run directory
        out = self.reader_in_a_child(
            "runs, notes = R.complete_runs(root)\n"
            "print(json.dumps([[r.path for r in runs], notes]))\n"
            "try:\n"
            "    R.read_csv(%r)\n"
            "except R.ResultsError as e:\n"
            "    print(json.dumps(str(e)))\n"
            "try:\n"
            "    R.read_csv(%r)\n"
            "except R.ResultsError as e:\n"
            "    print(json.dumps(str(e)))\n" % (os.path.join(self.dirs["sharing", 0], "roles.csv"),
                                              os.path.join(self.tmp, "fifo.csv")))
        lines = out.splitlines()
        paths, notes = json.loads(lines[0])
        self.assertEqual(len(paths), 4, notes)
        joined = "\n".join(notes)
        self.assertIn("roles.csv is not in the manifest's files", joined)
        self.assertIn("%s: unreadable manifest (a FIFO, not a regular file)"
                      % self.dirs["sharing", 1], joined)
        self.assertIn("roles.csv: not in its manifest's files, not read", json.loads(lines[1]))
        self.assertIn("a FIFO, not a regular file", json.loads(lines[2]))

    def test_a_file_changed_after_its_run_was_checked_is_an_error(self):
        # What is parsed is what was hashed: a change between the check and the parse is
        # a one-line error naming the file, never data the check did not see.
        res = self.load()
        run = res.get("marl", 0.001)[1]
        self.assertEqual(run.path, self.victim)
        path = os.path.join(self.victim, "train.csv")
        with open(path, "rb") as f:
            data = f.read()
        with open(path, "wb") as f:
            f.write(data.replace(b"\n3,0,", b"\n3,1,", 1))
        with self.assertRaises(R.ResultsError) as cm:
            run.train
        self.assertIn(path, str(cm.exception))
        self.assertIn("sha256 differs from the manifest", str(cm.exception))
        # eval.csv was parsed from the bytes checked when the run was loaded: an edit since
        # changes nothing.
        self.edit_eval(b"\n3,20,25,0,20,", b"\n3,90,25,1,90,")
        self.assertEqual(R.eval_wins(run), (3.0, 1.0, 4))
        # And a run's file read by its path (as roles and replay read theirs) is checked
        # against the manifest beside it in the same way.
        with self.assertRaises(R.ResultsError) as cm:
            R.read_csv(os.path.join(self.victim, "eval.csv"))
        self.assertIn("sha256 differs from the manifest", str(cm.exception))

    def test_the_claims_report_names_the_dropped_run(self):
        # The reproduction end to end: the claims subcommand leaves the edited run
        # out of the claims and says so under "Notes from loading".
        root = os.path.join(self.tmp, "paper")
        synth.paper_like_root(root, seeds=3)
        victim = os.path.join(root, "approaches", "approach=marl", "seed-1")
        path = os.path.join(victim, "eval.csv")
        with open(path, "rb") as f:
            data = f.read()
        old = b"\n49,20,25,0,20,"
        self.assertIn(old, data)
        with open(path, "wb") as f:
            f.write(data.replace(old, b"\n49,60,25,1,60,", 1))
        out = os.path.join(self.tmp, "out", "claims")
        p = subprocess.run([sys.executable, "-m", "forage_report", "claims", "--root", root,
                            "--out", out], capture_output=True, text=True, env=ENV, cwd=REPO,
                           timeout=600)
        self.assertEqual(p.returncode, 0, p.stderr)
        with open(out + ".md") as f:
            md = f.read()
        self.assertIn("## Notes from loading", md)
        notes = md.split("## Notes from loading", 1)[1].split("\n## ", 1)[0]
        self.assertIn(victim, notes.replace("\\", ""))
        self.assertIn("eval.csv: sha256 differs from the manifest", notes)
        with synth.quiet():
            res = R.load_root(root)
        self.assertEqual([r.seed for r in res.get("marl", 0.001)], [0, 2])


if __name__ == "__main__":
    unittest.main()
