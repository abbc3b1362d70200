"""Tests of forage_report's figures: the intervals they draw (forage_report.stats, checked
here against numbers computed another way), the per-seed aggregates (strip_wins, profiles,
aggregates and aggregates.csv), Fig. 3's paper marker, Fig. 6's e1 ratio, and render (the
one style: colours per approach with a fallback, atomic saves, "too few seeds").

    cd /work/main && /usr/bin/python3 -m unittest discover -s tests/plots -v

The synthetic roots (synth.py) have known wins per seed: in paper_like_root, sharing 10 x 40
wins 39, 40, 41, 40, 42 of 50, MARL 44, 45, 45, 45, 46 and the centralised DQN 41, 40, 42,
39, 40; every step of sharing takes a fifth of MARL's CPU time.
"""

import csv
import glob
import math
import os
import sys
import unittest
from unittest import mock

import numpy as np
from scipy import stats as sps
from statsmodels.stats.proportion import proportion_confint

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(REPO, "plots"))
sys.path.insert(0, HERE)

import forage_results as R  # noqa: E402
import synth  # noqa: E402
from forage_report import aggregate, budget, figures, pareto, render  # noqa: E402
from forage_report import stats as S  # noqa: E402

SHARING = [39, 40, 41, 40, 42]
MARL = [44, 45, 45, 45, 46]
CENTRAL = [41, 40, 42, 39, 40]


def t_interval(x):
    """The textbook t interval of a mean, computed here without forage_report.stats."""
    x = np.asarray(x, dtype=float)
    h = sps.t.ppf(0.975, len(x) - 1) * x.std(ddof=1) / math.sqrt(len(x))
    return x.mean() - h, x.mean() + h


def bounded_interval(x, lo, hi):
    """The design-effect Wilson interval of a bounded mean, computed here without
    forage_report.stats: the m in [0, 1] with (u - m)^2 <= q^2 v m (1 - m) / (u (1 - u)), u the
    mean on the unit scale, v its variance s^2 / n, q = t(n - 1), solved as a quadratic."""
    u = (np.asarray(x, dtype=float) - lo) / (hi - lo)
    n, m = len(u), u.mean()
    c = sps.t.ppf(0.975, n - 1) ** 2 * (u.var(ddof=1) / n) / (m * (1 - m))
    roots = np.sort(np.roots([1 + c, -(2 * m + c), m * m]).real)
    return lo + (hi - lo) * roots[0], lo + (hi - lo) * roots[1]


def pairs_beat(x, y):
    """P(X > Y) + P(X = Y) / 2 by counting every pair."""
    return sum(1.0 if a > b else 0.5 if a == b else 0.0 for a in x for b in y) / (len(x) * len(y))


class Captured:
    """render.save patched: keeps each figure open for the test, writes nothing."""

    def __init__(self):
        self.figs = []

    def __call__(self, fig, prefix, **kw):
        self.figs.append((os.path.basename(prefix), fig))
        return [prefix + ".png"]

    def texts(self, name):
        fig = dict(self.figs)[name]
        out = [t.get_text() for t in fig.findobj(match=lambda o: hasattr(o, "get_text"))]
        return [t for t in out if t]


class PaperLikeTest(synth.TempDirTest):
    def setUp(self):
        super().setUp()
        self.root = os.path.join(self.tmp, "root")
        synth.paper_like_root(self.root)
        with synth.quiet():
            self.res = R.load_root(self.root)
        self.ag = self.res.approach_groups(0.001, (10, 40))

    def test_strip_rows_are_the_seeds_with_bounded_intervals(self):
        splits = [("%d x %d" % (k.lifetimes, k.epl), self.res.groups[k])
                  for k in self.res.sharing_splits(0.001)]
        rows = aggregate.strip_rows(splits, self.ag, (10, 40))
        self.assertEqual([r["panel"] for r in rows], ["splits"] * 6 + ["approaches"] * 3)
        got = {r["label"]: r for r in rows if r["panel"] == "approaches"}
        for label, wins in (("sharing 10x40", SHARING), ("MARL", MARL), ("centralised", CENTRAL)):
            want = np.array(wins) * 2.0  # % of 50 episodes
            np.testing.assert_allclose(np.sort(got[label]["values"]), np.sort(want))
            lo, hi = bounded_interval(want, 0, 100)
            self.assertAlmostEqual(got[label]["ci"].lo, lo)
            self.assertAlmostEqual(got[label]["ci"].hi, hi)

    def test_profiles_and_their_bands(self):
        taus = np.array([0.0, 79.0, 80.0, 84.0, 100.0])
        rows = {r["approach"]: r for r in aggregate.profile_rows(self.ag, (10, 40), taus)}
        # sharing: 78, 80, 82, 80, 84 %: above 79 four, above 80 two, above 84 none.
        np.testing.assert_allclose(rows["sharing"]["profile"], [1.0, 0.8, 0.4, 0.0, 0.0])
        for i, k in enumerate([5, 4, 2, 0, 0]):
            lo, hi = proportion_confint(k, 5, alpha=0.05, method="beta")
            self.assertAlmostEqual(rows["sharing"]["lo"][i], 0.0 if k == 0 else lo)
            self.assertAlmostEqual(rows["sharing"]["hi"][i], 1.0 if k == 5 else hi)
        self.assertEqual(rows["marl"]["n"], 5)

    def test_aggregates_csv_has_the_iqm_and_every_pair(self):
        out = os.path.join(self.tmp, "out")
        with synth.quiet():
            written = figures.make_all(self.root, out)
        for name in ("strip_wins", "profiles", "aggregates"):
            for ext in ("png", "pdf"):
                self.assertIn(os.path.join(out, name + "." + ext), written)
        with open(os.path.join(out, "aggregates.csv"), newline="") as f:
            rows = list(csv.DictReader(f))
        self.assertEqual(tuple(rows[0]), aggregate.CSV_FIELDS)
        iqm = {r["x"]: r for r in rows if r["metric"] == "iqm_win_rate_pct"}
        for label, wins in (("sharing 10x40", SHARING), ("MARL", MARL), ("centralised", CENTRAL)):
            middle = sorted(2.0 * w for w in wins)[1:-1]  # 5 seeds: one trimmed at each end
            self.assertAlmostEqual(float(iqm[label]["estimate"]), sum(middle) / 3, places=4)
            self.assertLessEqual(float(iqm[label]["ci_lo"]), float(iqm[label]["estimate"]))
            self.assertGreaterEqual(float(iqm[label]["ci_hi"]), float(iqm[label]["estimate"]))
            self.assertEqual(iqm[label]["note"], "")
        poi = {(r["x"], r["y"]): r for r in rows if r["metric"] == "p_x_beats_y"}
        self.assertEqual(set(poi), {("sharing 10x40", "MARL"), ("sharing 10x40", "centralised"),
                                    ("MARL", "centralised")})
        for (x, y), (wx, wy) in {("sharing 10x40", "MARL"): (SHARING, MARL),
                                 ("sharing 10x40", "centralised"): (SHARING, CENTRAL),
                                 ("MARL", "centralised"): (MARL, CENTRAL)}.items():
            self.assertAlmostEqual(float(poi[x, y]["estimate"]), pairs_beat(wx, wy), places=5)
            self.assertEqual((poi[x, y]["n_x"], poi[x, y]["n_y"]), ("5", "5"))

    def test_aggregate_labels_stay_inside_their_axes(self):
        # P(sharing > MARL) is 0 and P(MARL > centralised) 1 here: labels at both edges.
        iqm, poi = aggregate.aggregate_rows(self.ag, (10, 40))
        self.assertEqual(sorted(r["ci"].est for r in poi)[::2], [0.0, 1.0])
        cap = Captured()
        with mock.patch.object(render, "save", cap):
            aggregate.draw_aggregates(iqm, poi, "aggregates", os.path.join(self.tmp, "ag"))
        fig = dict(cap.figs)["ag"]
        r = fig.canvas.get_renderer()
        for ax in fig.axes:
            box = ax.get_window_extent(r)
            for t in ax.texts:
                e = t.get_window_extent(r)
                self.assertTrue(box.x0 <= e.x0 and e.x1 <= box.x1, (t.get_text(), e, box))

    def test_aggregate_axis_labels_fit_the_figure_with_rates_in_the_labels(self):
        # The tuned family's labels carry each approach's rate: long tick labels narrow the
        # probability axis, and its label must still fit inside the figure.
        rates = {"sharing": 0.0003, "marl": 0.0003, "centralised": 0.0003}
        iqm, poi = aggregate.aggregate_rows(self.ag, (10, 40), rates)
        self.assertIn("MARL (lr 0.0003)", [r["label"] for r in iqm])
        cap = Captured()
        with mock.patch.object(render, "save", cap):
            aggregate.draw_aggregates(iqm, poi, "aggregates", os.path.join(self.tmp, "ag"))
        fig = dict(cap.figs)["ag"]
        r = fig.canvas.get_renderer()
        page = fig.get_window_extent(r)
        for ax in fig.axes:
            e = ax.xaxis.label.get_window_extent(r)
            self.assertTrue(page.x0 <= e.x0 and e.x1 <= page.x1, (ax.get_xlabel(), e, page))

    def test_profile_panels_have_no_legend_over_their_data(self):
        rows = aggregate.profile_rows(self.ag, (10, 40))
        cap = Captured()
        with mock.patch.object(render, "save", cap):
            aggregate.draw_profiles(rows, "profiles", os.path.join(self.tmp, "pr"))
        fig = dict(cap.figs)["pr"]
        self.assertEqual([ax.get_legend() for ax in fig.axes], [None] * len(rows))
        self.assertIn("Clopper-Pearson", fig._suptitle.get_text())
        r = fig.canvas.get_renderer()
        page, e = fig.get_window_extent(r), fig._suptitle.get_window_extent(r)
        self.assertTrue(page.x0 <= e.x0 and e.x1 <= page.x1, (e, page))  # three panels wide

    def test_aggregate_markers_never_hide_their_intervals(self):
        # An interval narrower than its marker (MARL's IQM over 18 seeds) must still show:
        # every estimate marker is hollow and lies beneath the bars.
        from matplotlib.collections import LineCollection, PathCollection
        iqm, poi = aggregate.aggregate_rows(self.ag, (10, 40))
        cap = Captured()
        with mock.patch.object(render, "save", cap):
            aggregate.draw_aggregates(iqm, poi, "aggregates", os.path.join(self.tmp, "ag"))
        fig = dict(cap.figs)["ag"]
        for i, ax in enumerate(fig.axes):
            marks = [c for c in ax.collections if isinstance(c, PathCollection)]
            bars = [c for c in ax.collections if isinstance(c, LineCollection)]
            self.assertTrue(marks and bars, i)
            self.assertLess(max(c.get_zorder() for c in marks),
                            min(c.get_zorder() for c in bars), i)
            for c in marks:
                faces = c.get_facecolors()
                self.assertTrue(len(faces) == 0 or all(f[3] == 0 for f in faces), (i, faces))

    def test_every_interval_stands_right_of_its_bars_seeds(self):
        # Seeds close together (18 within a few wins) must not cover the interval.
        from matplotlib.collections import LineCollection, PathCollection
        groups = [(label, runs) for label, runs in self.ag]
        rows = figures.successes_rows(groups)
        cap = Captured()
        with mock.patch.object(render, "save", cap):
            figures.draw_successes(rows, "approach", "Fig. 5", os.path.join(self.tmp, "f5"))
        ax = dict(cap.figs)["f5"].axes[0]
        seeds = sorted((c.get_offsets()[:, 0] for c in ax.collections
                        if isinstance(c, PathCollection) and len(c.get_offsets())),
                       key=lambda xs: xs.min())
        bars = sorted(seg[0][0] for c in ax.collections if isinstance(c, LineCollection)
                      for seg in c.get_segments() if seg[0][0] == seg[1][0])  # vertical
        self.assertEqual(len(seeds), 2 * len(rows))  # team and adversaries, every row
        self.assertEqual(len(bars), len(seeds))
        for xs, bar in zip(seeds, bars):
            self.assertLess(xs.max(), bar)
        self.assertTrue(all(len(x) == 5 for x in seeds))
        # Fig. 3's Ra panel: per agent the seeds, then the mean's dash on its interval.
        cap = Captured()
        with mock.patch.object(render, "save", cap):
            figures.draw_rewards(figures.reward_rows(self.res.get("sharing", 0.001, (10, 40))),
                                 "f3", os.path.join(self.tmp, "f3"))
        ax = dict(cap.figs)["f3"].axes[-1]
        dots = [c for c in ax.collections if isinstance(c, PathCollection)]
        mean = next(c for c in dots if c.get_label().startswith("mean over seeds"))
        seeds = [c.get_offsets()[:, 0] for c in dots
                 if len(c.get_offsets()) > 1 and c is not mean]  # not the paper's star
        bars = sorted(seg[0][0] for c in ax.collections if isinstance(c, LineCollection)
                      for seg in c.get_segments() if seg[0][0] == seg[1][0])
        self.assertEqual(len(seeds), 5)  # leader and four allies
        np.testing.assert_allclose(sorted(mean.get_offsets()[:, 0]), bars)
        for xs, bar in zip(sorted(seeds, key=lambda xs: xs.min()), bars):
            self.assertLess(xs.max(), bar)

    def test_step_ratio_is_the_claims_cpu_ratio_with_fieller(self):
        # Seeds 5-9 of sharing 10x40 added later at three times the CPU: the ratio compares
        # the runs made together (seeds 0-4), as claim e1 does.
        for s in range(5, 10):
            t, a = synth.episodes(40, win_value=60, loss_value=20)
            synth.write_run(self.root, "seeds-sharing", "lifetimes=10,episodes_per_lifetime=40",
                            "sharing", s, team_eval=t, adv_eval=a, rewards=[(10, 10, 10)] * 5,
                            step_mean_s=0.006)
        with synth.quiet():
            res = R.load_root(self.root)
        groups = [(a, runs) for a, runs in res.approach_groups(0.001, (10, 40))]
        rows, ratio = figures.step_rows(groups)
        self.assertEqual(ratio.n, 5)
        self.assertAlmostEqual(ratio.est, 0.2, places=9)
        # Fieller: the interval's ends are where (m_a - r m_b)^2 = q^2 (v_a + r^2 v_b).
        a = np.array([2.0 * (1 + 0.01 * s) for s in range(5)])  # CPU ms per step
        b = np.array([10.0 * (1 + 0.01 * s) for s in range(5)])
        va, vb = a.var(ddof=1) / 5, b.var(ddof=1) / 5
        q = sps.t.ppf(0.975, 8)  # Welch df of a - 0.2 b: both terms equal, 2 x 4
        for r in (ratio.lo, ratio.hi):
            self.assertAlmostEqual((a.mean() - r * b.mean()) ** 2, q * q * (va + r * r * vb),
                                   places=9)
        self.assertLess(ratio.lo, 0.2)
        self.assertGreater(ratio.hi, 0.2)
        # The panel's bars: the wall time over every seed (10 for sharing), CPU over 0-4.
        by = {r["approach"]: r for r in rows}
        self.assertEqual(len(by["sharing"]["wall"]["values"]), 10)
        self.assertEqual(len(by["sharing"]["cpu"]["values"]), 5)
        cap = Captured()
        with mock.patch.object(render, "save", cap):
            figures.draw_step_time(rows, ratio, "Fig. 6", os.path.join(self.tmp, "f6"))
        title = dict(cap.figs)["f6"]._suptitle.get_text()
        self.assertIn("CPU per step = %s" % ratio.fmt(3), title)
        self.assertIn("Fieller", title)
        self.assertIn("claim e1", title)
        # Where e1 is decided on other runs (the confirmatory timing rounds), these runs'
        # ratio is exploratory and not called the claim.
        with mock.patch.object(render, "save", cap):
            figures.draw_step_time(rows, ratio, "Fig. 6", os.path.join(self.tmp, "f6c"),
                                   e1_elsewhere=True)
        title = dict(cap.figs)["f6c"]._suptitle.get_text()
        self.assertIn("CPU per step = %s" % ratio.fmt(3), title)
        self.assertNotIn("claim e1:", title)
        self.assertIn("exploratory: claim e1 is decided on the timing rounds", title)

    def test_fig3_marks_the_paper_and_breaks_the_axis_only_when_far(self):
        rows = figures.reward_rows(self.res.get("sharing", 0.001, (10, 40)))
        # ally1 takes 80% from Ra here, near the paper's 78.64: one axis, 0-100.
        self.assertEqual(figures._ra_ranges(rows, figures.PAPER_RA_SHARE), [(0.0, 100.0)])
        flat = os.path.join(self.tmp, "flat")
        synth.failing_root(flat)
        with synth.quiet():
            frows = figures.reward_rows(R.load_root(flat).get("sharing", 0.001, (10, 40)))
        (lo, hi), (plo, phi) = figures._ra_ranges(frows, figures.PAPER_RA_SHARE)
        self.assertLess(hi, 40)
        self.assertTrue(plo < figures.PAPER_RA_SHARE < phi)
        for r in frows:  # every interval inside the data range, so it is drawn
            self.assertTrue(lo <= r["parts"][2]["ci"].lo <= r["parts"][2]["ci"].hi <= hi)
        cap = Captured()
        with mock.patch.object(render, "save", cap):
            figures.draw_rewards(frows, "flat", os.path.join(self.tmp, "f3"))
        self.assertTrue(any("paper: 78.64%" in t for t in cap.texts("f3")))


class FewSeedsTest(synth.TempDirTest):
    def root(self, seeds):
        for s in range(seeds):
            for approach, w in (("sharing", 30), ("marl", 35)):
                t, a = synth.episodes(w + s)
                synth.write_run(self.tmp, "x", approach, approach, s, team_eval=t, adv_eval=a,
                                rewards=[(10, 10, 10)] * 5)
        with synth.quiet():
            return R.load_root(self.tmp)

    def test_two_seeds_give_no_interval_and_say_why(self):
        res = self.root(2)
        ag = res.approach_groups(0.001, (10, 40))
        iqm, poi = aggregate.aggregate_rows(ag, (10, 40))
        self.assertTrue(all(not r["ci"].defined() for r in iqm + poi))
        rows = aggregate.csv_rows(iqm, poi, 0.001)
        self.assertTrue(all(r["note"].startswith("too few seeds") for r in rows))
        self.assertTrue(all(r["ci_lo"] == "" for r in rows))
        cap = Captured()
        with mock.patch.object(render, "save", cap):
            figures.draw_successes(figures.successes_rows(
                [(a, runs) for a, runs in ag]), "approach", "Fig. 5", os.path.join(self.tmp, "f5"))
        self.assertEqual(sum(t == "too few seeds" for t in cap.texts("f5")), 4)  # 2 cells x 2
        fig = dict(cap.figs)["f5"]
        self.assertEqual(fig.axes[0].containers[2:], [])  # the two bar sets, no error bars

    def test_three_seeds_give_intervals(self):
        res = self.root(3)
        rows = figures.successes_rows([(a, runs) for a, runs in
                                       res.approach_groups(0.001, (10, 40))])
        for r in rows:
            self.assertTrue(r["team"]["ci"].defined())
            lo, hi = bounded_interval(r["team"]["values"], 0, 50)
            self.assertAlmostEqual(r["team"]["ci"].lo, lo)


class RenderTest(synth.TempDirTest):
    def test_every_approach_has_a_style_and_a_new_one_does_not_raise(self):
        for a in R.APPROACH_ORDER:
            self.assertIn(a, render.APPROACH_COLOUR)
            self.assertIn(a, render.APPROACH_MARKER)
        self.assertEqual(len({render.APPROACH_COLOUR[a] for a in R.APPROACH_ORDER}),
                         len(R.APPROACH_ORDER))
        new = render.APPROACH_COLOUR["ppo"]
        self.assertEqual(new, render.APPROACH_COLOUR["ppo"])  # the same every time
        self.assertNotIn(new, [render.APPROACH_COLOUR[a] for a in R.APPROACH_ORDER])
        self.assertTrue(render.APPROACH_MARKER["ppo"] and render.APPROACH_HATCH["ppo"])

    def test_save_writes_both_formats_atomically_and_repeatably(self):
        plt = render.pyplot()
        paths = []
        for name in ("a", "b"):
            fig, ax = plt.subplots()
            ax.plot([0, 1], [1, 0])
            paths.append(render.save(fig, os.path.join(self.tmp, "sub", name)))
        self.assertEqual([os.path.basename(p) for p in paths[0]], ["a.png", "a.pdf"])
        self.assertEqual(glob.glob(os.path.join(self.tmp, "sub", ".*")), [])  # no temp left
        with open(paths[0][1], "rb") as f, open(paths[1][1], "rb") as g:
            self.assertEqual(f.read(), g.read())  # no creation date in the PDF

    def test_ci_bars_draw_defined_intervals_and_name_the_others(self):
        plt = render.pyplot()
        fig, ax = plt.subplots()
        render.ci_bars(ax, [0, 1], [S.mean_ci([1.0, 2.0, 4.0]), S.mean_ci([1.0, 2.0])])
        self.assertEqual(len(ax.containers), 1)
        self.assertEqual([t.get_text() for t in ax.texts], ["too few seeds"])
        self.assertEqual(render.why(S.mean_ci([1.0, 2.0])), "too few seeds\n(n = 2, need 3)")
        self.assertEqual(render.seeds([5, 10]), "n = 5-10 seeds")
        self.assertEqual(render.seeds(1), "n = 1 seed")
        plt.close(fig)


    def test_dodge_spreads_close_points_about_their_centre_and_leaves_far_ones(self):
        rng = np.random.default_rng(7)
        for xs in ([0, 0, 0], [0, 5, 100], [0, 0, 0, 20, 20, 20], [3, 1], [],
                   list(rng.uniform(0, 60, 12)), list(rng.integers(0, 4, 9).astype(float))):
            moved = [x + d for x, d in zip(xs, render.dodge(xs, 8))]
            order = sorted(range(len(xs)), key=lambda i: xs[i])  # ties in their given order
            self.assertEqual(sorted(range(len(xs)), key=lambda i: moved[i]), order, xs)
            self.assertTrue(all(np.diff(sorted(moved)) >= 8 - 1e-9), (xs, moved))
            self.assertAlmostEqual(sum(moved), sum(xs))  # each run about its centre
        self.assertEqual(render.dodge([0, 0, 0], 8), [-8.0, 0.0, 8.0])
        self.assertEqual(render.dodge([0, 5, 100], 8), [-1.5, 1.5, 0.0])  # 100 stays

class OtherFiguresTest(synth.TempDirTest):
    def test_pareto_draws_an_approach_it_does_not_know(self):
        # pareto.py once indexed MARK[a]: a new approach raised KeyError.
        for approach in ("sharing", "marl"):
            for s in range(3):
                t, a = synth.episodes(30 + s)
                synth.write_run(self.tmp, "x", approach, approach, s, team_eval=t, adv_eval=a)
        with synth.quiet():
            pts = pareto.points(R.load_root(self.tmp), 0.001, (10, 40))
        pts[1]["approach"] = "brand-new"
        cap = Captured()
        with mock.patch.object(render, "save", cap):
            pareto.draw(pts, self.tmp, "p", "test")
        self.assertIn("brand-new (n = 3 seeds)", cap.texts("p"))
        self.assertIn("sharing (n = 3 seeds)", cap.texts("p"))

    def test_budget_figure_states_n(self):
        for s in range(3):
            for lifetimes in (10, 20):
                t, a = synth.episodes(30 + s)
                synth.write_run(self.tmp, "budget", "sharing,%d" % lifetimes, "sharing", s,
                                lifetimes=lifetimes, team_eval=t, adv_eval=a)
        with synth.quiet():
            rs = budget.rows(self.tmp)
        cap = Captured()
        with mock.patch.object(render, "save", cap):
            budget.draw(rs, self.tmp)
        self.assertTrue(any(t.endswith("(n = 3 seeds)") for t in cap.texts("budget")))
        ci = rs[0]["wins"]
        lo, hi = bounded_interval(ci_values := np.array([30.0, 31.0, 32.0]), 0, 50)
        self.assertAlmostEqual(ci.lo, lo)
        self.assertAlmostEqual(ci.hi, hi)
        self.assertAlmostEqual(ci.est, ci_values.mean())


if __name__ == "__main__":
    unittest.main()
