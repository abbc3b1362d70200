"""Tests of plots/forage_results, the one reader of run directories: its lists come from
plots/schema.json (and follow an edited copy), a key it reads by name that the schema does
not have fails in one line, symlinked run and cell directories are followed and read once,
and claims.md says when the runs were made from the manifests' started_utc /
finished_utc, or that it is not recorded, never from file times. (Its integrity checks:
test_trust.py.)

    cd /work/main && /usr/bin/python3 -m unittest discover -s tests/plots -v
"""

import glob
import json
import os
import re
import sys
import unittest
from unittest import mock

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
PLOTS = os.path.join(REPO, "plots")
SCHEMA_JSON = os.path.join(PLOTS, "schema.json")
sys.path.insert(0, PLOTS)
sys.path.insert(0, HERE)

import forage_results as R  # noqa: E402
from forage_report import report  # noqa: E402
import synth  # noqa: E402


class ReaderTestCase(synth.TempDirTest):
    """A temporary directory, with edited copies of schema.json and of run directories."""

    def edited_schema(self, change):
        """A copy of plots/schema.json with change(dict) applied, loaded."""
        with open(SCHEMA_JSON) as f:
            data = json.load(f)
        change(data)
        path = os.path.join(self.tmp, "schema.json")
        with open(path, "w") as f:
            json.dump(data, f)
        return R.schema.load(path)

    def run_dir(self, seed=0, root=None):
        team, adv = synth.episodes(3, n=4)
        return synth.write_run(root or os.path.join(self.tmp, "root"), "s", "c", "sharing", seed,
                               team_eval=team, adv_eval=adv, rewards=[(10, 10, 10)] * 5)

    def edit_manifest(self, d, change):
        return synth.edit_manifest(d, change)


class SchemaTest(ReaderTestCase):
    def test_the_lists_are_schema_json(self):
        with open(SCHEMA_JSON) as f:
            data = json.load(f)
        s = R.schema.SCHEMA
        for k in ("run_files", "trace_files", "external_run_files", "bit_deciding_keys",
                  "machine_keys", "provenance_keys", "timing_keys"):
            self.assertEqual(list(getattr(s, k)), data[k], k)
        for k in ("manifest", "integrity_key", "timing_column_suffix", "timing_metric_suffix"):
            self.assertEqual(getattr(s, k), data[k], k)
        self.assertEqual(s.fact_keys(), tuple(data["bit_deciding_keys"] + data["machine_keys"]))
        for kind in R.schema.KINDS:
            for key in data[kind + "_keys"]:
                self.assertEqual(s.kind(key), kind, key)
        self.assertEqual(s.kind(data["integrity_key"]), "integrity")
        self.assertIsNone(s.kind("config_sha256"))

    def test_every_csv_of_the_schema_has_its_text_columns(self):
        # A CSV the C++ side adds must get a strict reading (its text columns) here.
        s = R.schema.SCHEMA
        csvs = {f for f in s.run_files + s.trace_files if f.endswith(".csv")}
        self.assertEqual(set(R.TEXT_COLUMNS), csvs)

    def test_the_reader_follows_an_edited_schema(self):
        d = self.run_dir()
        root = os.path.dirname(os.path.dirname(os.path.dirname(d)))
        self.edit_manifest(d, lambda m: m.update(gpu_model="Test GPU"))
        os.rename(os.path.join(d, "manifest.json"), os.path.join(d, "run.json"))
        s = self.edited_schema(lambda j: (j.update(manifest="run.json"),
                                          j["machine_keys"].append("gpu_model"),
                                          j.update(timing_column_suffix="mean_s")))
        self.assertEqual(R.find_run_dirs(root), [])  # the committed schema: no manifest.json
        with mock.patch.object(R.schema, "SCHEMA", s):
            self.assertEqual(R.find_run_dirs(root), [d])
            with synth.quiet():
                run = R.load_root(root).runs[0]
            self.assertEqual(s.kind("gpu_model"), "machine")
            self.assertEqual(run.facts()["gpu_model"], "Test GPU")
            self.assertNotIn("gpu_model", run.facts(kinds=("bit_deciding",)))
            # Timing columns are those ending in the schema's suffix: here only mean_s.
            self.assertEqual(sorted(R.timing_row(run)), ["count", "mean_s"])
            # A CSV beside the schema's manifest is a run's file, read strictly.
            self.assertTrue(R.csvfile.in_run_dir(os.path.join(d, "eval.csv")))
        self.assertNotIn("gpu_model", R.Run(d, run.manifest).facts())
        self.assertEqual(sorted(R.timing_row(run)), ["count", "mean_s", "p50_s", "p99_s", "var_s"])

    def test_a_key_read_by_name_missing_from_the_schema_is_a_one_line_error(self):
        def rename(j):
            j["timing_keys"] = ["wall_seconds" if k == "wall_s" else k for k in j["timing_keys"]]
        s = self.edited_schema(rename)
        with self.assertRaises(R.ResultsError) as cm:
            R.manifest.check(s)
        msg = str(cm.exception)
        self.assertIn(s.path, msg)
        self.assertIn("'wall_s'", msg)
        self.assertNotIn("\n", msg)
        s = self.edited_schema(lambda j: j["run_files"].remove("eval.csv"))
        with self.assertRaises(R.ResultsError) as cm:
            R.csvfile.check(s)
        self.assertIn("'eval.csv'", str(cm.exception))
        # The committed schema has every one of them.
        R.manifest.check(R.schema.SCHEMA)
        R.csvfile.check(R.schema.SCHEMA)

    def test_a_damaged_schema_names_the_file(self):
        path = os.path.join(self.tmp, "schema.json")
        with open(path, "w") as f:
            f.write('{"run_files": "train.csv"}')
        with self.assertRaises(R.ResultsError) as cm:
            R.schema.load(path)
        self.assertIn(path, str(cm.exception))
        self.assertIn("run_files", str(cm.exception))

    def test_no_script_reads_a_run_directory_itself(self):
        # The package is the one reader: the scripts and forage_report neither open a
        # manifest nor take file times, and none imports a reader of its own.
        paths = (glob.glob(os.path.join(PLOTS, "*.py"))
                 + glob.glob(os.path.join(PLOTS, "forage_report", "*.py")))
        self.assertTrue(any(p.endswith("figures.py") for p in paths))
        for path in paths:
            with open(path) as f:
                text = f.read()
            for pattern in (r"manifest\.json", r"json\.load", r"getmtime", r"import results\b",
                            r"from results\b"):
                self.assertIsNone(re.search(pattern, text), (path, pattern))
        self.assertFalse(os.path.exists(os.path.join(PLOTS, "results.py")))


class SymlinkTest(ReaderTestCase):
    """One rule for symlinks in the one reader : run and cell
    directories that are symlinks are followed, each directory is read once however many
    names it has (a loop ends), and a dangling symlink is a note."""

    def setUp(self):
        super().setUp()
        self.root = os.path.join(self.tmp, "root")
        self.store = os.path.join(self.tmp, "store")  # outside the root

    def load(self):
        with synth.quiet():
            runs, notes, n_found = R.unique_runs(self.root, need_eval=True)
            res = R.load_root(self.root)
        self.assertEqual(len(runs), n_found)
        return res, notes, n_found

    def test_a_symlinked_run_directory_is_read(self):
        self.run_dir(1)
        real = self.run_dir(0, root=self.store)  # store/s/c/seed-0
        link = os.path.join(self.root, "s", "c", "seed-0")
        os.symlink(real, link)
        res, notes, n = self.load()
        self.assertEqual(n, 2, notes)
        self.assertEqual(sorted(r.path for r in res.runs),
                         [link, os.path.join(self.root, "s", "c", "seed-1")])
        self.assertEqual(R.find_run_dirs(self.root),
                         [link, os.path.join(self.root, "s", "c", "seed-1")])
        runs, _ = R.complete_runs(self.root)
        self.assertEqual(len(runs), 2)
        # A second name for the same run (a link beside it) counts it once, by the name
        # with the fewest links.
        os.symlink(link, os.path.join(self.root, "s", "c", "seed-9"))
        os.symlink(os.path.join(self.root, "s", "c", "seed-1"),
                   os.path.join(self.root, "s", "c", "seed-8"))
        res, notes, n = self.load()
        self.assertEqual(n, 2, notes)
        self.assertEqual(sorted(r.path for r in res.runs),
                         [link, os.path.join(self.root, "s", "c", "seed-1")])

    def test_a_symlinked_cell_directory_is_read_once(self):
        for s in range(3):
            self.run_dir(s, root=self.store)
        os.makedirs(os.path.join(self.root, "s"))
        cell = os.path.join(self.root, "s", "c")
        os.symlink(os.path.join(self.store, "s", "c"), cell)
        # Another name of the same cell, and a link back up to the root (a loop).
        os.symlink(cell, os.path.join(self.root, "s", "c-again"))
        os.symlink(self.root, os.path.join(self.store, "s", "c", "seed-0", "loop"))
        res, notes, n = self.load()
        self.assertEqual(n, 3, notes)
        self.assertEqual([r.path for r in res.runs],
                         [os.path.join(cell, "seed-%d" % s) for s in range(3)])
        self.assertEqual(res.notes, [])

    def test_the_root_itself_may_be_a_symlink(self):
        self.run_dir(0, root=self.store)
        os.symlink(self.store, self.root)
        res, notes, n = self.load()
        self.assertEqual([r.path for r in res.runs], [os.path.join(self.root, "s", "c", "seed-0")])

    def test_a_dangling_symlink_is_a_note(self):
        self.run_dir(0)
        gone = os.path.join(self.tmp, "gone")
        dangling = os.path.join(self.root, "s", "c", "seed-1")
        os.symlink(gone, dangling)
        res, notes, n = self.load()
        self.assertEqual(n, 1)
        self.assertTrue(any(dangling in x and "dangling symlink" in x and gone in x
                            for x in res.notes), res.notes)
        runs, notes = R.complete_runs(self.root)
        self.assertEqual(len(runs), 1)
        self.assertTrue(any(dangling in x and "dangling symlink" in x for x in notes), notes)


class RunTimesTest(ReaderTestCase):
    def report(self, root):
        out = os.path.join(self.tmp, "out", "claims")
        with synth.quiet():
            report.write(root, out, os.path.join(REPO, "suites", "confirmatory", "plan.toml"),
                         suites=("s",))
        with open(out + ".md") as f:
            return f.read().splitlines()[2]

    def runs(self, n):
        dirs = [self.run_dir(s) for s in range(n)]
        for d in dirs:
            # File times far from the manifests' times: the report must not use them.
            os.utime(os.path.join(d, "manifest.json"), (978307200, 978307200))  # 2001-01-01
        return os.path.join(self.tmp, "root"), dirs

    def test_manifests_without_times_say_not_recorded(self):
        root, _ = self.runs(3)
        line = self.report(root)
        self.assertIn("when the runs were made is not recorded: none of the 3 runs' manifests "
                      "has started_utc and finished_utc", line)
        self.assertNotIn("2001", line)

    def test_manifests_with_times_give_the_range(self):
        root, dirs = self.runs(3)
        times = [("2026-12-15T15:56:05Z", "2026-12-15T16:25:49Z"),
                 ("2026-12-15T14:02:00Z", "2026-12-15T14:40:10Z"),
                 ("2026-12-16T09:00:00Z", "2026-12-16T10:31:59Z")]
        for d, (s, f) in zip(dirs, times):
            self.edit_manifest(d, lambda m: m.update(started_utc=s, finished_utc=f))
        line = self.report(root)
        self.assertIn("(runs made 2026-12-15 14:02 UTC to 2026-12-16 10:31 UTC, by their "
                      "manifests)", line)
        self.assertNotIn("2001", line)
        # One manifest from before the keys existed: counted, the others still give the range.
        self.edit_manifest(dirs[2], lambda m: (m.pop("started_utc"), m.pop("finished_utc")))
        line = self.report(root)
        self.assertIn("(runs made 2026-12-15 14:02 UTC to 2026-12-15 16:25 UTC, by their "
                      "manifests; not recorded for 1 of the 3 runs)", line)

    def test_a_time_that_is_not_iso_names_the_manifest(self):
        root, dirs = self.runs(2)
        path = self.edit_manifest(dirs[1], lambda m: m.update(started_utc="yesterday",
                                                              finished_utc="today"))
        with self.assertRaises(R.ResultsError) as cm:
            self.report(root)
        self.assertIn(path, str(cm.exception))
        self.assertIn("started_utc", str(cm.exception))

    def test_run_period(self):
        root, dirs = self.runs(2)
        self.edit_manifest(dirs[0], lambda m: m.update(started_utc="2026-12-15T15:56:05Z",
                                                       finished_utc="2026-12-15T16:25:49Z"))
        with synth.quiet():
            runs = R.load_root(root).runs
        first, last, missing = R.run_period(runs)
        self.assertEqual((first.isoformat(), last.isoformat(), missing),
                         ("2026-12-15T15:56:05+00:00", "2026-12-15T16:25:49+00:00", 1))
        self.assertEqual(R.run_period([]), (None, None, 0))


if __name__ == "__main__":
    unittest.main()
