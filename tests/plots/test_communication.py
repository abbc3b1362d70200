"""forage_report.communication: the communication study's runs read into the plan's cells
(suites/communication/plan/plan.toml), which runs count, the families decided only when
complete, the report and the figures; on synthetic runs under a committed copy of the plan.

    /usr/bin/python3 -m unittest tests/plots/test_communication.py   (from the repository root)
"""

import os
import shutil
import subprocess
import sys
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(REPO, "plots"))
sys.path.insert(0, HERE)

import numpy as np  # noqa: E402

import forage_results as R  # noqa: E402
from forage_report import claims, communication  # noqa: E402
from forage_report import plan as planmod  # noqa: E402
from synth import TempDirTest, episodes, quiet, write_run  # noqa: E402

STUDY = os.path.join(REPO, "suites", "communication")


def ci(est, lo, hi, n=18):
    from forage_report import stats
    return stats.CI(est, lo, hi, n)
STARTED = "2026-06-01T00:00:00Z"  # after the copied plan's commit (GIT_COMMITTER_DATE)
PERFECT = ("channel/fp32,loss-0", "sparse/top-1", "limits/sharing-10x40,none")
# Wins of 500 per cell at the first seed (each later seed adds (i % 5) * 5): a cost of
# 30 points at int8 and loss 0.5, none at fp16; sharing drops 5 under each limit, MARL 35.
WINS = {"channel/fp32,loss-0": 370, "channel/fp16,loss-0": 370, "channel/int8,loss-0.5": 220,
        "limits/marl,none": 380, "limits/marl,sensor-0.1": 205, "limits/marl,actuator-0.2": 205,
        "limits/sharing-10x40,sensor-0.1": 345, "limits/sharing-10x40,actuator-0.2": 345}


def committed_plan(tmp):
    """suites/communication copied to tmp/communication and committed there: the plan."""
    d = os.path.join(tmp, "communication")
    shutil.copytree(STUDY, d)
    env = dict(os.environ, GIT_COMMITTER_DATE="2026-01-01T00:00:00Z",
               GIT_AUTHOR_DATE="2026-01-01T00:00:00Z", GIT_AUTHOR_NAME="t",
               GIT_AUTHOR_EMAIL="t@t", GIT_COMMITTER_NAME="t", GIT_COMMITTER_EMAIL="t@t")
    for cmd in (["init", "-q"], ["add", "."], ["commit", "-q", "-m", "plan"]):
        subprocess.run(["git", *cmd], cwd=d, env=env, check=True, capture_output=True)
    return planmod.load(os.path.join(d, "plan", "plan.toml"))


def plan_cells(plan):
    """{plan cell: (suite, {(table, key): value})} of a committed copy of the plan."""
    suites = communication.confirmatory.plan_suites(
        plan, os.path.dirname(os.path.dirname(plan.path)))
    return communication.plan_cells(plan, suites)


def comm_run(root, plan, cells, cell, seed, wins=300, manifest=None, config=None, name=None,
             n_eval=None, **kw):
    """A run of the plan cell `cell` as forage writes it (its suite's keys and the cell's
    sweep values in the config), or of another config (config: {table: {key: value}})."""
    suite, values = cells[cell]
    cfg = {}
    unrecorded = R.schema.SCHEMA.defaults_when_unrecorded
    for (t, k), v in values.items():
        # forage's manifest leaves out a key recorded only when set that is its default
        if unrecorded.get("%s.%s" % (t, k), object()) != v:
            cfg.setdefault(t, {})[k] = v
    for t, keys in (config or {}).items():
        cfg.setdefault(t, {}).update(keys)
    m = {"plan_sha256": plan.sha256, "numerics": "portable", "git_commit": "c" * 40,
         "started_utc": STARTED, "cpu_model": "AMD EPYC"}
    m.update(manifest or {})
    team, adv = episodes(min(wins, n_eval or wins), n=n_eval or plan.eval_episodes)
    return write_run(root, suite, name or cell.split("/", 1)[1], values[("run", "approach")],
                     seed, team_eval=team, adv_eval=adv, rewards=[(10, 10, 10)] * 5,
                     extra_manifest=m, extra_config=cfg, train_episodes=2, **kw)


class CommunicationStudyTest(TempDirTest):
    def setUp(self):
        super().setUp()
        self.plan = committed_plan(self.tmp)
        self.cells = plan_cells(self.plan)
        self.root = os.path.join(self.tmp, "results")

    def run_of(self, cell, seed, wins=300, **kw):
        return comm_run(self.root, self.plan, self.cells, cell, seed, wins, **kw)

    def study(self):
        return communication.load(self.root, self.plan)

    def figures(self, draw, *args):
        """{file name: figure} of what draw(*args) would save, kept in memory instead."""
        from unittest import mock
        from forage_report import render
        got = {}
        with mock.patch.object(render, "save", lambda fig, prefix, **kw:
                               got.update({os.path.basename(prefix): fig}) or []):
            draw(*args)
        return got

    def bytes_figure(self, rows):
        """draw_bytes's figure, kept in memory rather than saved."""
        return self.figures(communication.communication_figures.draw_bytes, rows, "bytes")["bytes"]

    def why(self, cell="channel/fp16,loss-0", seed=200, **kw):
        shutil.rmtree(self.root, ignore_errors=True)
        self.run_of(cell, seed, **kw)
        return "; ".join(w for _, w in self.study().dropped)

    def test_every_plan_cell_is_a_cell_of_its_suite(self):
        self.assertEqual(set(self.cells), set(self.plan.cells))
        _, v = self.cells["channel/int8,loss-0.5"]
        self.assertEqual((v[("channel", "precision")], v[("channel", "loss")]), ("int8", 0.5))
        _, v = self.cells["limits/marl,actuator-0.2"]
        self.assertEqual((v[("run", "approach")], v[("env", "actuator_failure")],
                          v[("env", "sensor_noise")]), ("marl", 0.2, 0.0))
        # The three perfect cells are one config.
        self.assertEqual(len({tuple(sorted(self.cells[c][1].items())) for c in PERFECT}), 1)

    def test_a_run_counts_only_as_the_plan_says(self):
        self.assertEqual(self.why(), "")
        self.assertIn("not this plan's", self.why(manifest={"plan_sha256": "0" * 64}))
        for commit in ("c" * 40 + "-dirty", "unknown"):
            self.assertIn("not a clean commit", self.why(manifest={"git_commit": commit}))
        self.assertIn("not after the plan's commit",
                      self.why(manifest={"started_utc": "2025-12-31T00:00:00Z"}))
        self.assertIn("not one of the plan's", self.why(seed=100))
        self.assertIn("portable", self.why(manifest={"numerics": "native"}))
        self.assertIn("evaluation episodes, the plan says 500",
                      self.why(n_eval=50, config={"run": {"eval_episodes": 50}}))
        self.assertIn("channel.precision is 'fp32'",
                      self.why(config={"channel": {"precision": "fp32"}}))
        self.assertIn("dqn.learning_rate", self.why(config={"dqn": {"learning_rate": 0.0003}}))
        self.assertIn("cell 'fp64,loss-0' is no cell of the plan",
                      self.why(name="fp64,loss-0"))

    def test_one_config_counts_in_every_perfect_cell_and_a_copy_is_the_same_run(self):
        d = self.run_of("channel/fp32,loss-0", 200)
        st = self.study()
        self.assertEqual({c: st.seeds.get(c) for c in PERFECT}, {c: [200] for c in PERFECT})
        self.assertEqual(st.state, communication.IN_PROGRESS)
        # forage's copy of it in sparse/top-1 (same config_sha256, same_as): still one run.
        import json
        with open(os.path.join(d, "manifest.json")) as f:
            m = json.load(f)
        self.run_of("sparse/top-1", 200, manifest={"same_as": "x", "config_sha256": m["config_sha256"]})
        st = self.study()
        self.assertEqual((st.dropped, [len(st.runs[c]) for c in PERFECT]), ([], [1, 1, 1]))

    def test_a_run_that_counts_stands_in_for_an_identical_one_that_does_not(self):
        d = self.run_of("channel/fp32,loss-0", 200, manifest={"git_commit": "c" * 40 + "-dirty"})
        import json
        with open(os.path.join(d, "manifest.json")) as f:
            sha = json.load(f)["config_sha256"]
        self.run_of("sparse/top-1", 200, manifest={"config_sha256": sha})
        st = self.study()
        self.assertEqual({c: st.seeds.get(c) for c in PERFECT}, {c: [200] for c in PERFECT})
        self.assertEqual([w for _, w in st.dropped], ["commit %s-dirty is not a clean commit" % ("c" * 40)])

    def complete_root(self, skip=()):
        for i, seed in enumerate(self.plan.seeds):
            for cell in self.plan.cells:
                if cell in PERFECT[1:] or (cell, seed) in skip:
                    continue  # the perfect cells share channel/fp32,loss-0's runs
                v = self.cells[cell][1]
                full = {"fp32": 6.6e7, "fp16": 3.3e7, "int8": 1.7e7}[v[("channel", "precision")]]
                top = v[("channel", "top_fraction")]
                sent = full if top == 1 else 2 * full * top
                self.run_of(cell, seed, WINS.get(cell, 360) + (i % 5) * 5,
                            cost={"bytes_shared": 0 if "sharing" not in cell and
                                  cell.startswith("limits/") else sent})

    def test_complete_gives_the_plans_verdicts_report_and_figures(self):
        self.complete_root()
        out = os.path.join(self.tmp, "out", "communication")
        figs = os.path.join(self.tmp, "figures")
        with quiet():
            st, written = communication.write(self.root, out, self.plan.path, figs)
        self.assertEqual((st.state, st.dropped), (communication.COMPLETE, []))
        self.assertEqual(len({r.path for rs in st.runs.values() for r in rs}),
                         (len(self.plan.cells) - 2) * len(self.plan.seeds))
        v = {r.claim.id: r.verdict for fam in st.results.values() for r in fam}
        self.assertEqual(len(v), len(self.plan.claims))
        self.assertEqual(v["ch-int8-l0.5"], claims.HOLDS)   # 30 points lost
        self.assertEqual(v["ch-fp16-l0"], claims.FAILS)     # nothing lost
        self.assertEqual(v["lim-marl-sensor"], claims.HOLDS)
        self.assertEqual(v["grace-marl-sensor"], claims.HOLDS)          # 35 against 5 points
        self.assertEqual(v["grace-sdqn-sensor"], claims.FAILS)    # 5 against 5
        self.assertEqual(v["lim-sharing-sensor"], claims.BOTH)          # 5 points, < 10
        with open(out + ".md") as f:
            text = f.read()
        self.assertIn("**Complete**", text)
        self.assertIn("| ch-int8-l0.5 |", text)
        # fp16 at no loss costs nothing (does not hold); the losses and int8 cost 2 points
        # (by less than the margin); int8 at 0.5 costs 30. top 0.001 sends least.
        self.assertIn("How far the channel shrinks: 10 of the 11 degraded channels are shown "
                      "to cost less than 10 points of wins", text)
        self.assertIn("sparse/top-0.001, sends 330 bytes a training episode, 0.2% of the "
                      "perfect channel's 165000 (its claim: holds, by less than the margin)", text)
        # A graceful contrast names its four cells with their signs.
        self.assertIn("win_rate limits/marl,none - limits/marl,sensor-0.1 - "
                      "limits/sharing-10x40,none + limits/sharing-10x40,sensor-0.1: 30.0", text)
        self.assertIn("%d of %d" % (len(self.plan.seeds), len(self.plan.seeds)), text)
        with open(out + ".csv") as f:
            self.assertEqual(sum(1 for _ in f), 1 + len(self.plan.claims))
        figs = communication.communication_figures
        pts = {p["cell"]: p for p in figs.bytes_points(communication.cell_rows(self.plan, st))}
        # The perfect cell once, the approaches with perfect robots beside the channel's cells.
        self.assertNotIn("sparse/top-1", pts)
        self.assertEqual((pts["channel/fp32,loss-0"]["bytes"], pts["limits/marl,none"]["bytes"]),
                         (6.6e7 / 400, 0.0))
        self.assertNotIn("limits/marl,sensor-0.1", pts)
        # MARL sends nothing and wins the most: it alone is on the frontier.
        self.assertEqual(figs.frontier(list(pts.values())), {"limits/marl,none"})
        self.assertEqual(sorted(os.path.basename(w) for w in written),
                         ["bytes.pdf", "bytes.png", "channel.pdf", "channel.png", "limits.pdf",
                          "limits.png"])
        self.assertEqual(figs.progress(st, ["channel", "limits"]), "")  # decided: no line
        # Another study's centralised DQN beside the approaches, its n in its own label; every
        # marker beneath its bar, hollow off the frontier (a narrow interval still shows).
        from matplotlib.collections import LineCollection, PathCollection
        ref = {"cell": "confirmatory/centralised", "n": 18, "seeds": list(range(100, 118)),
               "win": ci(34.5, 33.2, 35.9), "bytes_per_episode": np.array([1.2e7] * 18)}
        ax = self.bytes_figure(communication.cell_rows(self.plan, st) + [ref]).axes[0]
        self.assertIn("centralised, perfect robots\n(confirmatory study, n = 18,\nseeds 100-117)",
                      [t.get_text() for t in ax.get_legend().get_texts()])
        self.assertIn("n = %d seeds a cell" % len(self.plan.seeds), ax.get_title())
        marks = [c for c in ax.collections if isinstance(c, PathCollection)]
        bars = [c for c in ax.collections if isinstance(c, LineCollection)]
        self.assertLess(max(c.get_zorder() for c in marks), min(c.get_zorder() for c in bars))
        self.assertTrue(any(len(c.get_facecolors()) == 0 or c.get_facecolors()[0][3] == 0
                            for c in marks))

    def test_no_two_markers_of_the_bytes_figure_collide_and_each_keeps_its_bytes(self):
        self.complete_root()  # int8 sends about what top-0.1 does; MARL and shared-dqn 0
        from matplotlib.collections import LineCollection, PathCollection
        figs = communication.communication_figures
        with quiet():
            rows = communication.cell_rows(self.plan, self.study())
        fig = self.bytes_figure(rows)
        ax = fig.axes[0]
        marks = [c for c in ax.collections if isinstance(c, PathCollection)]
        bars = [c for c in ax.collections if isinstance(c, LineCollection)]
        at = [c.get_offset_transform().transform(c.get_offsets())[0] for c in marks]
        xs = sorted(x * 72.0 / fig.dpi for x, _ in at)  # display points
        self.assertEqual(len(xs), len(figs.bytes_points(rows)))
        # wider apart than a marker (MARKER_AREA points squared) and a cap (3 points a side)
        self.assertGreater(min(np.diff(xs)), max(np.sqrt(figs.MARKER_AREA), 2 * 3))
        # every bar through its marker
        ends = [c.get_transform().transform(c.get_segments()[0]) for c in bars]
        self.assertEqual(sorted(round(e[0][0], 6) for e in ends),
                         sorted(round(x, 6) for x, _ in at))
        # in data, fp32's three losses at their bytes: the frontier's x
        self.assertEqual(sum(1 for c in marks if c.get_offsets()[0][0] == 6.6e7 / 400), 3)

    def test_a_sparse_share_short_of_seeds_says_its_n_beside_its_k(self):
        self.complete_root(skip={("sparse/top-0.01", self.plan.seeds[-1])})
        with quiet():
            ax = self.bytes_figure(communication.cell_rows(self.plan, self.study())).axes[0]
        notes = [t.get_text() for t in ax.texts if t.get_text().startswith("top-")]
        self.assertEqual(sorted(notes), ["top-0.001", "top-0.01 (n = 31)", "top-0.1"])
        legend = [t.get_text() for t in ax.get_legend().get_texts()]
        self.assertEqual([t for t in legend if "n = " in t], [])  # one sparse entry, no n
        self.assertIn("sparse (fp32, no loss)", legend)

    def test_no_label_of_the_committed_bytes_figure_crosses_a_marker_or_a_bar(self):
        # The record's own geometry: top-0.1 wins about 10 points under int8 at about the
        # same bytes, so a label centred over its bar ran into int8's marker.
        from matplotlib.collections import LineCollection, PathCollection
        from matplotlib.transforms import Bbox
        plan = planmod.load(os.path.join(REPO, communication.PLAN))
        results = os.path.join(REPO, "results")
        with quiet():
            st = communication.load(results, plan)
            rows = communication.cell_rows(plan, st)
            ref = communication.reference_rows(results, plan)
        figs = communication.communication_figures
        fig = self.figures(figs.draw, plan, st, rows, "unsaved", ref)["bytes"]
        ax, renderer = fig.axes[0], fig.canvas.get_renderer()
        half = np.sqrt(figs.MARKER_AREA) / 2 * fig.dpi / 72.0  # pixels
        boxes = [Bbox.from_extents(x - half, y - half, x + half, y + half)
                 for c in ax.collections if isinstance(c, PathCollection)
                 for x, y in c.get_offset_transform().transform(c.get_offsets())]
        for c in ax.collections:
            if isinstance(c, LineCollection):
                for seg in c.get_segments():
                    (x0, y0), (x1, y1) = c.get_transform().transform(seg)
                    boxes.append(Bbox.from_extents(min(x0, x1), min(y0, y1), max(x0, x1) + 1,
                                                   max(y0, y1) + 1))
        labels = [t for t in ax.texts if t.get_text().startswith("top-")]
        self.assertTrue(labels)
        for t in labels:
            box = t.get_window_extent(renderer)
            hit = [b for b in boxes if box.overlaps(b)]
            self.assertEqual(hit, [], "%r crosses a marker or bar" % t.get_text())

    def test_the_bytes_figure_takes_the_centralised_dqn_from_the_confirmatory_record(self):
        plan = planmod.load(os.path.join(REPO, communication.PLAN))
        conf = planmod.load(os.path.join(REPO, "suites", "confirmatory", "plan.toml"))
        with quiet():
            rows = communication.reference_rows(os.path.join(REPO, "results"), plan)
            self.assertEqual(communication.reference_rows(self.root, plan), [])  # none here
        self.assertEqual([r["cell"] for r in rows], ["confirmatory/centralised"])
        self.assertEqual(sorted(rows[0]["seeds"]), sorted(conf.seeds))
        self.assertTrue((rows[0]["bytes_per_episode"] > 0).all())  # it sends observations
        self.assertLess(rows[0]["win"].hi, 50)

    def test_a_family_short_of_one_seed_gives_estimates_only(self):
        self.complete_root(skip={("limits/marl,none", self.plan.seeds[-1])})
        st = self.study()
        self.assertEqual(st.state, communication.IN_PROGRESS)
        self.assertEqual(sorted(st.results), ["channel"])
        self.assertIn("in progress", st.families["limits"])
        lines = communication.report_lines(self.plan, st, self.root)
        limits = "\n".join(lines).split("### Family limits")[1].split("## Cells")[0]
        self.assertIn("estimates only (no test)", limits)
        self.assertIn("| lim-marl-sensor | Beyond the paper", limits)
        self.assertNotIn("p holds", limits)
        for verdict in (claims.HOLDS, claims.FAILS, claims.UNDECIDED):
            self.assertNotIn("**%s**" % verdict, limits)
        # A figure of a family still running says so in its title; a decided one does not.
        from unittest import mock
        from forage_report import render
        titles = {}

        def save(fig, prefix, **kw):
            titles[os.path.basename(prefix)] = " ".join(
                t.get_text() for t in fig.findobj(match=lambda o: hasattr(o, "get_text")))
            return [prefix + ".png"]

        with mock.patch.object(render, "save", save):
            communication.communication_figures.draw(
                self.plan, st, communication.cell_rows(self.plan, st), self.tmp)
        self.assertIn("in progress, no verdict yet: limits 8 of its 9 cells with every seed",
                      titles["limits"])
        self.assertIn("in progress, no verdict yet: limits", titles["bytes"])
        self.assertNotIn("in progress", titles["channel"])
        # The title's seed range names no cell: the one short of seeds says its n.
        self.assertIn("n = 31-32 seeds a cell", titles["bytes"])
        self.assertIn("marl, perfect robots (n = 31)", titles["bytes"])
        self.assertEqual(titles["bytes"].count("(n = "),
                         titles["bytes"].count("marl, perfect robots (n = 31)"))
        st.families["limits"] = "not decided: the runs' configs differ"
        self.assertEqual(communication.communication_figures.progress(st, ["limits", "x"]),
                         "no verdict: limits not decided: the runs' configs differ; x not run\n")

    def test_a_study_stopped_short_by_a_whole_suite_decides_what_ran(self):
        self.complete_root(skip={(c, s) for c in self.plan.cells if c.startswith("sparse/")
                                 for s in self.plan.seeds})
        self.assertEqual(self.study().families["channel"],
                         "in progress: 10 of its 13 cells with every seed")
        st = communication.load(self.root, self.plan, stopped=True)
        self.assertEqual(st.state, communication.COMPLETE)
        v = {r.claim.id: r.verdict for r in st.results["channel"]}
        self.assertEqual((v["sp-0.1"], v["ch-int8-l0.5"]), (claims.NO_DATA, claims.HOLDS))
        self.assertEqual(st.not_run, ["communication-sparse"])
        text = "\n".join(communication.report_lines(self.plan, st, self.root))
        self.assertIn("### Family channel (11 claims; Holm over the 16 hypotheses tested)", text)
        self.assertIn("Suites never run: communication-sparse.", text)
        # A cell without runs reads "-", not "nan [no data]".
        self.assertIn("| sparse/top-0.1 | 0 of %d | - | - | - | - | - |" % len(self.plan.seeds),
                      text)
        self.assertNotIn("nan", text)
        # Without the sparse suite no sparse panel is drawn; limits ran, so its figure is.
        rows = communication.cell_rows(self.plan, st)
        figs = communication.communication_figures
        self.assertEqual({r["cell"] for r in figs.ran(rows, "sparse/")}, set())
        self.assertTrue(figs.ran(rows, "limits/"))
        # A suite begun and not finished: the study stopped by seeds, which it never does.
        self.run_of("sparse/top-0.1", 200, 300)
        st = communication.load(self.root, self.plan, stopped=True)
        self.assertEqual(st.results, {})
        self.assertIn("communication-sparse ran in part", st.state)
        self.assertIn("communication-sparse ran in part", st.families["channel"])

    def test_stopped_short_needs_the_suites_never_run_at_the_end(self):
        # limits never ran, sparse did: not the plan's order (channel, limits, sparse).
        self.complete_root(skip={(c, s) for c in self.plan.cells if c.startswith("limits/")
                                 for s in self.plan.seeds})
        st = communication.load(self.root, self.plan, stopped=True)
        self.assertIn("the suites stop in the order", st.state)
        self.assertEqual(st.results, {})
        # Only the channel suite ran: no limits figure, though its perfect cell has runs.
        rows = communication.cell_rows(self.plan, communication.load(self.root, self.plan))
        self.assertEqual(communication.communication_figures.ran(rows, "limits/"), [])

    def test_a_default_that_differs_leaves_it_undecided(self):
        self.complete_root(skip={("channel/fp16,loss-0", 200)})
        self.run_of("channel/fp16,loss-0", 200, 370, config={"dqn": {"double_q": True}})
        st = self.study()
        self.assertIn("dqn.double_q takes (absent), True", st.state)
        self.assertEqual(st.results, {})
        self.assertEqual(set(st.families.values()), {st.state})
        self.assertNotIn("Decided", "\n".join(communication.report_lines(self.plan, st, self.root)))

    def test_an_empty_root_is_planned_and_draws_nothing(self):
        os.makedirs(self.root)
        out = os.path.join(self.tmp, "c")
        st, written = communication.write(self.root, out, self.plan.path, os.path.join(self.tmp, "f"))
        self.assertEqual((st.state, written), (communication.PLANNED, []))
        with open(out + ".md") as f:
            self.assertIn("**Planned, not run**", f.read())

    def test_a_key_recorded_only_when_set_is_its_default_when_absent(self):
        conf = communication.confirmatory
        suite = conf.Suite("s", "s.toml", conf.MAIN, {("env", "move_order"): "simultaneous",
                                                       ("channel", "loss"): 0.0}, [])
        run = R.Run(self.tmp, {"config": {"env": {"size": 100}}})
        self.assertEqual((run.config_value("env", "move_order"), run.config_value("env", "size"),
                          run.config_value("env", "nothing", "-")), ("simultaneous", 100, "-"))
        self.assertEqual(conf.config_problem(run, suite), "")
        run = R.Run(self.tmp, {"config": {"env": {"move_order": "sequential"}}})
        self.assertIn("env.move_order is 'sequential'", conf.config_problem(run, suite))
        # A key recorded always is missing when absent.
        suite.keys[("env", "size")] = 100
        self.assertIn("env.size is missing", conf.config_problem(R.Run(self.tmp, {"config": {}}), suite))

    def test_both_studies_compare_config_values_by_one_rule(self):
        run = R.Run(self.tmp, {"config": {"dqn": {"learning_rate": 0.001 * (1 + 1e-14),
                                                   "double": True, "batch_size": 32}}})
        self.assertIsNone(run.disagreement({("dqn", "learning_rate"): 0.001,
                                            ("dqn", "batch_size"): 32.0}))
        # A boolean is never the number 1; the first differing key in sorted order is named.
        self.assertEqual(run.disagreement({("dqn", "double"): 1, ("dqn", "learning_rate"): 0.1}),
                         ("dqn", "double", True))
        self.assertEqual(run.disagreement({("dqn", "gone"): 1}), ("dqn", "gone", R.MISSING))
        self.assertEqual(communication.disagreement(run, {("dqn", "learning_rate"): 0.0011}),
                         "dqn.learning_rate is %r, the cell's 0.0011" % (0.001 * (1 + 1e-14)))
        self.assertEqual(communication.disagreement(run, {("dqn", "gone"): 1}),
                         "dqn.gone is missing, the cell's 1")
        conf = communication.confirmatory
        sweep = [((("dqn", "batch_size"), ("dqn", "gone")), [(32, 1), (64, 2)])]
        self.assertEqual(conf.config_problem(run, conf.Suite("s", "s.toml", conf.MAIN, {}, sweep)),
                         "config (dqn.batch_size, dqn.gone) = (32, missing) is none of s.toml's "
                         "sweep")

    def test_how_far_the_channel_shrinks_with_equal_or_unrecorded_bytes(self):
        import numpy as np
        fam = self.plan.family("channel")
        results = [claims.ClaimResult(c, verdict=claims.FAILS if c.id == "ch-fp32-l0.25"
                                      else claims.HOLDS) for c in fam]
        st = communication.Study(communication.COMPLETE, results={"channel": results})
        rows = [{"cell": "channel/fp32,loss-0", "bytes_per_episode": np.array([165000.0])},
                {"cell": "channel/fp32,loss-0.25", "bytes_per_episode": np.array([165000.0])}]
        text = "".join(communication.shrink_summary(self.plan, st, rows))
        # A lossy fp32 channel sends what the perfect one sends: 100%, not 1e+02%.
        self.assertIn("1 of the 11 degraded channels is shown", text)
        self.assertIn("sends 165000 bytes a training episode, 100% of the perfect", text)
        rows[1]["bytes_per_episode"] = np.array([np.nan])
        self.assertIn("bytes sent not recorded",
                      "".join(communication.shrink_summary(self.plan, st, rows)))

    def test_the_shipped_plan_reads_its_suites(self):
        plan = planmod.load(communication.PLAN if os.path.isabs(communication.PLAN)
                            else os.path.join(REPO, communication.PLAN))
        suites = communication.confirmatory.plan_suites(plan, STUDY)
        self.assertEqual(set(suites), set(communication.SUITES))
        self.assertEqual(set(communication.plan_cells(plan, suites)), set(plan.cells))
        self.assertEqual(sorted({c.family for c in plan.claims}), sorted(communication.FAMILIES))


if __name__ == "__main__":
    unittest.main()
