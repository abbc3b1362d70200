"""Tests of external runs in the analysis package: teams trained outside forage and played
by forage_env.evaluate on a cell's evaluation worlds (docs/results-format.md, "External
runs"). The reader reads them like any run, checks their files against schema.json's
"external_run_files", keeps them apart from forage's runs (no learning rate, never pooled,
never choosing the family) and beside the runs of their world only (same_world); the
claims report shows them in a table of their own and the Pareto figure and table beside
the approaches, at every learning rate, in no claim, family, Holm correction or frontier.

    cd /work/main && /usr/bin/python3 -m unittest discover -s tests/plots -v

The synthetic external runs (synth.write_external_run) are checked against what
forage_env.evaluate writes, where the build has it (build/python).
"""

import contextlib
import csv
import io
import json
import os
import sys
import unittest
from unittest import mock

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(REPO, "plots"))
sys.path.insert(0, HERE)

import forage_results as R  # noqa: E402
from forage_report import external, pareto, report  # noqa: E402
import synth  # noqa: E402
import test_pareto  # noqa: E402

PLAN = os.path.join(REPO, "suites", "confirmatory", "plan.toml")
BUILD_PYTHON = os.path.join(REPO, "build", "python")


def forage_root(root, seeds=3, lr=0.001):
    """Three forage cells (sharing 10 x 40, MARL, centralised) of `seeds` seeds."""
    for approach, cell in (("sharing", "sharing"), ("marl", "marl"), ("centralised", "central")):
        for s in range(seeds):
            team, adv = synth.episodes(20 + s)
            synth.write_run(root, "suite", cell, approach, s, lr=lr, team_eval=team,
                            adv_eval=adv, rewards=[(10, 10, 10)] * 5, train_episodes=5)


def external_root(root, approach="team-py", seeds=3, wins=35, cpus=(10.0, 20.0, 30.0), **kw):
    for s in range(seeds):
        team, adv = synth.episodes(wins)
        synth.write_external_run(root, approach, s, team_eval=team, adv_eval=adv,
                                 train_cpu_s=cpus[s % len(cpus)], **kw)


def load(root, **kw):
    with synth.quiet():
        return R.load_root(root, **kw)


edit_manifest = synth.edit_manifest


class ReaderTest(synth.TempDirTest):
    def setUp(self):
        super().setUp()
        self.root = os.path.join(self.tmp, "root")
        forage_root(self.root)

    def test_an_external_run_is_read_apart_from_the_forage_runs(self):
        external_root(self.root, version="v1")
        res = load(self.root)
        self.assertEqual(len(res.runs), 9)
        self.assertFalse(any(r.external for r in res.runs))
        self.assertEqual(len(res.external), 3)
        r = res.external[0]
        self.assertTrue(r.external)
        self.assertEqual(r.external_info["version"], "v1")
        self.assertIn("played", r.external_info)
        self.assertIsNone(r.lr)
        self.assertIsNone(r.key.lr)
        self.assertTrue(r.key.external)
        self.assertEqual(r.key.label(), "team-py (external)")
        self.assertEqual(r.key.label(lr=True), "team-py (external), no learning rate")
        self.assertIn("team-py", repr(r))
        # No train.csv, no timing.csv, no dqn table: nothing read from them raises.
        self.assertIsNone(r.train)
        self.assertIsNone(r.timing)
        self.assertIsNone(R.step_wall_ms(r))
        self.assertIsNone(R.explorer_gap(r))
        self.assertEqual(R.step_cpu_ms(r), 1000.0 * 10.0 / 1000)
        self.assertEqual(R.eval_wins(r), (35.0, 15.0, 50))
        self.assertIn('"env"', r.fingerprint())
        # The forage runs' groups, learning rates and keys are as without it.
        self.assertEqual(res.lrs(), [0.001])
        self.assertEqual(len(res.groups), 3)
        self.assertEqual([k.label() for k, _ in res.external_entries()], ["team-py (external)"])
        self.assertEqual(len(res.external_entries()[0][1]), 3)
        forage = R.Run(res.runs[0].path, res.runs[0].manifest)
        self.assertFalse(forage.external)
        self.assertIsNone(forage.external_info)

    def test_results_of_mixed_runs_sort_and_group_without_a_learning_rate(self):
        external_root(self.root)
        runs, _, _ = R.unique_runs(self.root, need_eval=True)
        res = R.Results(self.root, runs)
        self.assertEqual(res.lrs(), [0.001])
        self.assertEqual(len(res.keys()), 3)
        self.assertEqual(len(res.external), 3)
        keys = sorted({r.key for r in runs}, key=R.Key.sort_key)
        self.assertEqual(keys[0].label(), "team-py (external)")  # no learning rate first
        self.assertEqual(R.Key("marl", None, None, None, external=True),
                         R.Key("marl", None, None, None, external=True))
        self.assertNotEqual(R.Key("marl", None, None, None, external=True),
                            R.Key("marl", None, None, None))
        self.assertEqual(res.get("team-py", 0.001), [])
        self.assertEqual(len(R.largest_family(runs)), 9)

    def test_external_runs_never_choose_the_family(self):
        # More external runs than forage runs: the forage runs are still the ones used.
        for name in ("a-py", "b-py", "c-py", "d-py"):
            external_root(self.root, approach=name)
        res = load(self.root)
        self.assertEqual(len(res.runs), 9)
        self.assertEqual(len(res.external), 12)
        self.assertFalse([n for n in res.notes if "not pooled" in n])

    def test_an_external_run_of_another_world_is_left_out_with_a_note(self):
        cases = {"size": dict(size=60), "reward": dict(extra_world={"reward": {"w_ally": 0.2}}),
                 "episodes": dict(seeds=1)}
        for name, kw in cases.items():
            with self.subTest(name):
                root = os.path.join(self.tmp, name)
                forage_root(root)
                if name == "episodes":
                    team, adv = synth.episodes(10, n=40)
                    d = synth.write_external_run(root, "team-py", 0, team_eval=team, adv_eval=adv)
                else:
                    external_root(root, seeds=1, **kw)
                    d = os.path.join(root, "team-py", "seed-0")
                res = load(root)
                self.assertEqual(res.external, [])
                self.assertEqual([p for p, _ in res.external_left_out], [d])
                why = {"size": "env.size 60, not 100", "reward": "reward.w_ally 0.2, not 0.5",
                       "episodes": "run.eval_episodes 40, not 50"}[name]
                self.assertIn(why, res.external_left_out[0][1])
                note = [n for n in res.notes if d in n]
                self.assertEqual(len(note), 1, res.notes)
                self.assertIn(why, note[0])

    def test_same_world(self):
        external_root(self.root, seeds=1)
        external_root(self.root, approach="wide-py", seeds=1, size=60)
        runs, _, _ = R.unique_runs(self.root, need_eval=True)
        by = {r.approach: r for r in runs}
        self.assertTrue(R.same_world(by["team-py"], by["marl"]))
        self.assertTrue(R.same_world(by["sharing"], by["marl"]))
        self.assertFalse(R.same_world(by["wide-py"], by["marl"]))
        self.assertEqual(R.world_difference(by["team-py"], by["marl"]), "")
        self.assertEqual(R.world_difference(by["wide-py"], by["marl"]), "env.size 60, not 100")

    def test_no_forage_run_of_its_world(self):
        root = os.path.join(self.tmp, "only")
        external_root(root)
        res = load(root)
        self.assertEqual((res.runs, res.external), ([], []))
        self.assertEqual(len(res.external_left_out), 3)
        self.assertIn("no forage run of its world", res.external_left_out[0][1])

    def test_the_integrity_check_takes_the_external_run_files(self):
        # An external run must list every file of schema.json's external_run_files (a
        # forage run need not list roles.csv: synth's forage runs have none).
        self.assertEqual(R.schema.SCHEMA.external_run_files, synth.EXTERNAL_FILES)
        for name in ("roles.csv", "rewards.csv", "cost.csv"):
            with self.subTest(name):
                root = os.path.join(self.tmp, "no-" + name)
                forage_root(root, seeds=1)
                external_root(root, seeds=1, skip=(name,))
                with synth.quiet():
                    runs, notes = R.complete_runs(root)
                self.assertEqual(sorted(r.approach for r in runs),
                                 ["centralised", "marl", "sharing"])
                self.assertTrue(any("manifest does not list %s" % name in n for n in notes), notes)
        # The list is the schema's: an edited schema asking for timing.csv drops the run.
        external_root(self.root, seeds=1)
        with open(R.schema.SCHEMA_PATH) as f:
            data = json.load(f)
        data["external_run_files"].append("timing.csv")
        path = os.path.join(self.tmp, "schema.json")
        with open(path, "w") as f:
            json.dump(data, f)
        with mock.patch.object(R.schema, "SCHEMA", R.schema.load(path)):
            with synth.quiet():
                runs, notes = R.complete_runs(self.root)
        self.assertFalse(any(r.external for r in runs))
        self.assertTrue(any("manifest does not list timing.csv" in n for n in notes), notes)
        # A forage run is checked as before: its run_files need not all be listed.
        self.assertEqual(len(runs), 9)

    def test_a_file_the_reader_opens_there_unlisted_drops_it(self):
        external_root(self.root, seeds=1)
        d = os.path.join(self.root, "team-py", "seed-0")
        with open(os.path.join(d, "train.csv"), "w") as f:
            f.write("episode\n")
        with synth.quiet():
            runs, notes = R.complete_runs(self.root)
        self.assertFalse(any(r.external for r in runs))
        self.assertTrue(any("train.csv is not in the manifest's files" in n for n in notes), notes)

    def test_external_that_is_not_an_object_is_dropped(self):
        external_root(self.root, seeds=1)
        d = os.path.join(self.root, "team-py", "seed-0")
        edit_manifest(d, lambda m: m.update(external="yes"))
        with synth.quiet():
            runs, notes = R.complete_runs(self.root)
        self.assertFalse(any(r.external for r in runs))
        self.assertTrue(any("external is 'yes', not an object" in n for n in notes), notes)


@unittest.skipUnless(os.path.isdir(os.path.join(BUILD_PYTHON, "forage_env")),
                     "forage_env is not built (build/python)")
class ForageEnvTest(synth.TempDirTest):
    """synth.write_external_run against what forage_env.evaluate writes."""

    def test_synth_writes_what_forage_env_writes(self):
        sys.path.insert(0, BUILD_PYTHON)
        try:
            import forage_env
        except ImportError as e:  # built without its libraries on this machine
            self.skipTest("forage_env cannot be imported: %s" % e)
        finally:
            sys.path.remove(BUILD_PYTHON)
        import numpy as np
        out = os.path.join(self.tmp, "ext")
        rng = np.random.default_rng(0)
        real = forage_env.evaluate(lambda b: rng.integers(0, 4, len(b)),
                                   os.path.join(REPO, "suites", "quick.toml"), out=out,
                                   approach="random-py", seed=0, training_steps=1000,
                                   train_cpu_s=2.0)
        team, adv = synth.episodes(3, n=20)
        ours = synth.write_external_run(os.path.join(self.tmp, "synth"), "random-py", 0,
                                        team_eval=team, adv_eval=adv)
        with synth.quiet():
            (run,), notes = R.complete_runs(out)
        self.assertEqual(notes, [])
        mine = R.complete_runs(os.path.join(self.tmp, "synth"))[0][0]
        self.assertTrue(run.external)
        self.assertEqual(sorted(os.listdir(real)), sorted(os.listdir(ours)))
        self.assertEqual(sorted(run.manifest["files"]), sorted(mine.manifest["files"]))
        self.assertEqual(sorted(run.external_info), sorted(mine.external_info))
        self.assertEqual(sorted(run.config), sorted(mine.config))
        for table in run.config:
            self.assertEqual(sorted(run.config[table]), sorted(mine.config[table]), table)
        self.assertEqual(set(mine.manifest) - set(run.manifest), set())
        for name in synth.EXTERNAL_FILES:
            self.assertEqual(list(run.csv(name)), list(mine.csv(name)), name)
        self.assertEqual(run.cost["train_cpu_s"], 2.0)
        self.assertIsNone(run.lr)


def _pareto_main(root, out, *args):
    err = io.StringIO()
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
        rc = pareto.main(["--root", root, "--out", out] + list(args))
    return rc, err.getvalue()


class ParetoTest(synth.TempDirTest):
    def setUp(self):
        super().setUp()
        self.root = os.path.join(self.tmp, "root")
        self.out = os.path.join(self.tmp, "out")
        test_pareto.write_root(self.root)
        # Wins 35 at 20 CPU s and 0 bytes: were it a point of the frontier, it would take
        # both frontiers from forage's points.
        external_root(self.root, wins=35, cpus=(10.0, 20.0, 30.0))

    def test_external_entries_beside_the_points_on_no_frontier(self):
        base = os.path.join(self.tmp, "base")
        test_pareto.write_root(base)
        rc, err = _pareto_main(base, os.path.join(self.tmp, "base-out"))
        self.assertEqual(rc, 0, err)
        rc, err = _pareto_main(self.root, self.out)
        self.assertEqual(rc, 0, err)
        rows = test_pareto.read_rows(os.path.join(self.out, "pareto.csv"))
        self.assertEqual(tuple(rows[0]), pareto.CSV_FIELDS + pareto.EXTERNAL_FIELDS)
        ours = [r for r in rows if r["external"] == "0"]
        before = test_pareto.read_rows(os.path.join(self.tmp, "base-out", "pareto.csv"))
        self.assertEqual([{k: r[k] for k in pareto.CSV_FIELDS} for r in ours], before)
        ext = [r for r in rows if r["external"] == "1"]
        self.assertEqual(len(ext), 1)
        e = ext[0]
        self.assertEqual((e["approach"], e["lr"], e["beside_lr"], e["seeds"]),
                         ("team-py", "", "0.001", "3"))
        self.assertAlmostEqual(float(e["wins_mean"]), 35.0)
        self.assertAlmostEqual(float(e["train_cpu_s_mean"]), 20.0)
        self.assertLess(float(e["train_cpu_s_lo"]), 20.0)  # the same t interval, 3 seeds
        self.assertAlmostEqual(float(e["bytes"]), 0.0)
        self.assertEqual((e["frontier_cpu"], e["frontier_bytes"]), ("", ""))
        with open(os.path.join(self.out, "pareto.md")) as f:
            md = f.read()
        line = next(x for x in md.splitlines() if x.startswith("| team-py (external) |"))
        self.assertIn("| none (beside 0.001) | 3 | 35.0 [35.0, 35.0] | 20.0 [", line)
        self.assertIn("(reported) | 0 (reported) |", line)
        self.assertTrue(line.endswith("| - (external) |"))
        self.assertIn("External entries", md)
        # Without external entries, the files are as they were: no new columns, no text.
        with open(os.path.join(self.tmp, "base-out", "pareto.md")) as f:
            self.assertNotIn("external", f.read())

    def test_shown_at_every_learning_rate(self):
        test_pareto.write_root(self.root, test_pareto.CELLS[:2], lr=0.01, suite="other-lr")
        rc, err = _pareto_main(self.root, self.out)
        self.assertEqual(rc, 0, err)
        self.assertTrue(os.path.exists(os.path.join(self.out, "pareto_lr0.01.png")))
        rows = test_pareto.read_rows(os.path.join(self.out, "pareto.csv"))
        ext = [r["beside_lr"] for r in rows if r["external"] == "1"]
        self.assertEqual(ext, ["0.001", "0.01"])
        self.assertEqual(rows[-1]["approach"], "team-py")  # after the lr 0.01 points

    def test_another_world_is_left_out_naming_it(self):
        external_root(self.root, approach="wide-py", seeds=1, size=60)
        rc, err = _pareto_main(self.root, self.out)
        self.assertEqual(rc, 0, err)
        d = os.path.join(self.root, "wide-py", "seed-0")
        self.assertIn("left out %s" % d, err)
        rows = test_pareto.read_rows(os.path.join(self.out, "pareto.csv"))
        self.assertNotIn("wide-py", {r["approach"] for r in rows})
        with open(os.path.join(self.out, "pareto.md")) as f:
            md = f.read()
        self.assertIn("- %s: it played another world" % d, md)

    def test_the_figure_marks_them_external_with_n(self):
        figs = []

        def keep(fig, prefix, **kw):
            figs.append(fig)
            return [prefix + ".png"]
        with mock.patch.object(pareto.render, "save", keep), synth.quiet():
            pareto.make(self.root, self.out)
        fig = figs[0]
        legend = [t.get_text() for t in fig.legends[0].get_texts()]
        self.assertIn("team-py (external; n = 3 seeds; CPU s, bytes reported)", legend)
        self.assertIn("MARL (n = 3 seeds)", legend)
        labels = [t.get_text() for ax in fig.axes for t in ax.texts]
        self.assertEqual(labels.count("team-py (external)"), 2)  # one per panel
        self.assertIn("external entries", fig._suptitle.get_text())
        # Its marker is none of forage's approaches'.
        pts = pareto.rows(R.load_root(self.root, quiet=True), [0.001], (10, 40))
        marker, colour = pareto.external_marks(pts)["team-py"]
        self.assertNotIn(marker, set(pareto.render.APPROACH_MARKER.values()))
        self.assertNotIn(colour, set(pareto.render.APPROACH_COLOUR.values()))
        for ax in fig.axes:  # the external entry's wins interval is drawn
            self.assertTrue(any(abs(c.get_offsets()[0][1] - 35.0) < 1e-9
                                for c in ax.collections if len(c.get_offsets()) == 1))

    def test_labels_do_not_overlap(self):
        # Crowded: every point at 0 wins, the external entry far above (its interval wide).
        root = os.path.join(self.tmp, "crowded")
        cells = [c[:2] + (0,) + c[3:] for c in test_pareto.CELLS]
        test_pareto.write_root(root, cells)
        for s, w in enumerate((2, 30, 45)):
            team, adv = synth.episodes(w)
            synth.write_external_run(root, "team-py", s, team_eval=team, adv_eval=adv,
                                     train_cpu_s=100.0 + s)
        figs = []

        def keep(fig, prefix, **kw):
            figs.append(fig)
            return [prefix + ".png"]
        from matplotlib.text import Text
        with mock.patch.object(pareto.render, "save", keep), synth.quiet():
            pareto.make(root, self.out)
        fig = figs[0]
        r = fig.canvas.get_renderer()
        for ax in fig.axes:
            boxes = [Text.get_window_extent(t, r) for t in ax.texts if t.get_text() != "//"]
            for i, a in enumerate(boxes):
                for b in boxes[i + 1:]:
                    self.assertFalse(a.overlaps(b), (a, b))


class ClaimsTest(synth.TempDirTest):
    def write(self, root, name):
        out = os.path.join(self.tmp, name, "claims")
        with synth.quiet(), contextlib.redirect_stdout(io.StringIO()):
            report.write(root, out, PLAN, suites=None)
        with open(out + ".md") as f:
            md = f.read()
        with open(out + ".csv", newline="") as f:
            rows = list(csv.DictReader(f))
        return md, rows

    def test_a_table_of_their_own_in_no_claim(self):
        base = os.path.join(self.tmp, "base")
        synth.paper_like_root(base)
        md0, rows0 = self.write(base, "out0")
        root = os.path.join(self.tmp, "root")
        synth.paper_like_root(root)
        # An external team that wins every episode: were it in a claim, d1 would move.
        external_root(root, seeds=5, wins=50)
        # One played on a confirmatory suite's cell: no run of the study.
        team, adv = synth.episodes(45)
        conf = synth.write_external_run(root, "conf-py", 0, team_eval=team, adv_eval=adv,
                                        suite="confirmatory-approaches")
        md, rows = self.write(root, "out")
        self.assertEqual(rows, rows0)  # claims.csv: every verdict and p as without them
        self.assertNotIn("external", "".join(r["measured"] for r in rows))
        self.assertNotIn(external.HEADING, md0)
        self.assertIn(external.HEADING, md)
        heads = [x for x in md.splitlines() if x.startswith("## ")]
        self.assertLess(heads.index("## Pilot (exploratory): the plan's rules on the runs of this "
                                    "root"), heads.index(external.HEADING))
        section = md.split(external.HEADING)[1].split("\n## ")[0]
        self.assertIn("not part of any claim", section)
        self.assertIn("### Beside lr 0.001", section)
        row = next(x for x in section.splitlines() if x.startswith("| team-py (external) |"))
        cells = [c.strip() for c in row.strip("|").split("|")]
        self.assertEqual(cells[1:3], ["external (no lr)", "5"])
        self.assertEqual(cells[3], "100.0 [100.0, 100.0]")
        self.assertTrue(cells[4].startswith("100.0 ["))  # IQM, 5 seeds
        self.assertEqual(cells[5], "1.00 [0.57, 1.00]")  # P(X > sharing 10 x 40), Wilson, n 5
        self.assertTrue(any(x.startswith("| sharing 10 x 40 | forage, lr 0.001 | 5 |")
                            for x in section.splitlines()))
        # The pilot's verdict tables are the same tables: no external row in them (its
        # facts line counts the run directories, the external ones among them).
        def pilot_part(text, end):
            part = text.split("## Pilot (exploratory)")[1].split(end)[0]
            return [ln for ln in part.splitlines() if not ln.startswith("- Pilot runs:")]
        self.assertEqual(pilot_part(md, external.HEADING),
                         pilot_part(md0, "## The claims and their rules"))
        self.assertIn("external run(s) (trained outside forage)",
                      md.split("## Pilot (exploratory)")[1])
        # The confirmatory study: still planned, the external run named in its notes.
        conf_part = md.split("## Confirmatory verdicts")[1].split("## Pilot")[0]
        self.assertIn("Planned, not run", conf_part)
        self.assertIn("%s: an external run (conf-py), not a run of the confirmatory study"
                      % conf, conf_part)
        # The Pareto section lists it too, with its cost as reported.
        last = md.split("## Success per unit of compute (beyond the paper)")[1]
        self.assertIn("| team-py (external) | - | none (beside 0.001) | 5 |", last)


if __name__ == "__main__":
    unittest.main()
