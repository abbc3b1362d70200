"""Per-seed views of the evaluation wins beside Figs. 1-6: every seed shown, and the
rliable-style aggregates over seeds.

    strip_wins       the win rate of every seed per cell (the sharing splits, the
                     approaches), the mean with its t interval, n under each cell
    profiles         performance profiles of the approaches: the fraction of seeds whose win
                     rate exceeds tau, with pointwise Clopper-Pearson bands
    aggregates       the IQM of the win rate per approach with its interval, and the
                     probability of improvement P(X > Y) of every pair of approaches
                     (plus aggregates.csv with those numbers)

Drawn by `python3 -m forage_report figures` (make_all calls make()); `_lr<lr>` suffixes for
learning rates other than the main one, `_tuned` for the confirmatory study's tuned family
(every approach at the rate tuning gave it). The win rate is 100 x the team's evaluation wins
/ the evaluation episodes (ties count for neither), as in the claims report. An interval
from fewer than stats.MIN_SEEDS seeds is not drawn: its reason is written instead.
"""

import math
import os

import numpy as np

import forage_results as R

from . import render
from . import stats as S

CSV_FIELDS = ("lr", "metric", "x", "y", "n_x", "n_y", "estimate", "ci_lo", "ci_hi", "note")
TAUS = np.linspace(0.0, 100.0, 401)


# ------------------------------------------------------------------------------ analyses

def win_rates(runs):
    """Per seed, the team's evaluation wins in % of the evaluation episodes."""
    w = [x for x in (R.eval_wins(r) for r in runs) if x is not None and x[2]]
    return np.array([100.0 * x[0] / x[2] for x in w], dtype=float)


def label(approach, split, rate=None):
    """The approach's short name, sharing's split, and its learning rate when cells of one
    figure train at different rates (the tuned family)."""
    s = R.APPROACH_SHORT.get(approach, approach)
    s += " %dx%d" % tuple(split) if approach == "sharing" else ""
    return s + (" (lr %g)" % rate if rate is not None else "")


def strip_rows(split_groups, approach_groups, split, rates=None):
    """One row per cell: panel ("splits" or "approaches"), label, approach, per-seed win
    rates, their mean with the t interval. rates: approach -> its learning rate, for the
    labels of a figure whose approaches train at different rates."""
    rates = rates or {}
    rows = []
    for lab, runs in split_groups:
        v = win_rates(runs)
        rows.append({"panel": "splits", "label": lab.replace(" x ", "x"), "approach": "sharing",
                     "values": v, "ci": S.mean_ci(v, bounds=(0, 100))})
    for a, runs in approach_groups:
        v = win_rates(runs)
        rows.append({"panel": "approaches", "label": label(a, split, rates.get(a)), "approach": a,
                     "values": v, "ci": S.mean_ci(v, bounds=(0, 100))})
    return rows


def profile_rows(approach_groups, split, taus=TAUS, rates=None):
    """Per approach: the performance profile over taus and its Clopper-Pearson band."""
    rates = rates or {}
    rows = []
    for a, runs in approach_groups:
        v = win_rates(runs)
        if not len(v):
            continue
        lo, hi = S.profile_band(v, taus)
        rows.append({"approach": a, "label": label(a, split, rates.get(a)), "n": len(v),
                     "taus": taus,
                     "profile": S.performance_profile(v, taus), "lo": lo, "hi": hi})
    return rows


def aggregate_rows(approach_groups, split, rates=None):
    """(iqm, poi): per approach its IQM with the interval; per pair of approaches (in
    approach order) P(X > Y) with the interval."""
    rates = rates or {}
    vals = [(a, label(a, split, rates.get(a)), win_rates(runs)) for a, runs in approach_groups]
    vals = [v for v in vals if len(v[2])]
    iqm = [{"approach": a, "label": lab, "n": len(v), "ci": S.iqm_ci(v)} for a, lab, v in vals]
    poi = []
    for i, (a, la, va) in enumerate(vals):
        for b, lb, vb in vals[i + 1:]:
            poi.append({"x": a, "y": b, "x_label": la, "y_label": lb, "n_x": len(va),
                        "n_y": len(vb), "ci": S.poi_ci(va, vb)})
    return iqm, poi


def csv_rows(iqm, poi, lr):
    """aggregates.csv's rows; lr a rate, or a word ("tuned") for cells at several rates."""
    def num(v):
        return "" if v is None or math.isnan(v) else "%.6g" % v

    lr = lr if isinstance(lr, str) else "%g" % lr
    out = []
    for r in iqm:
        c = r["ci"]
        out.append({"lr": lr, "metric": "iqm_win_rate_pct", "x": r["label"], "y": "",
                    "n_x": r["n"], "n_y": "", "estimate": num(c.est), "ci_lo": num(c.lo),
                    "ci_hi": num(c.hi), "note": c.why})
    for r in poi:
        c = r["ci"]
        out.append({"lr": lr, "metric": "p_x_beats_y", "x": r["x_label"],
                    "y": r["y_label"], "n_x": r["n_x"], "n_y": r["n_y"], "estimate": num(c.est),
                    "ci_lo": num(c.lo), "ci_hi": num(c.hi), "note": c.why})
    return out


# ------------------------------------------------------------------------------ drawing

def _jitter(n, width):
    return np.linspace(-width, width, n) if n > 1 else np.zeros(n)


def draw_strip(rows, title, prefix):
    plt = render.pyplot()
    panels = [p for p in ("splits", "approaches") if any(r["panel"] == p for r in rows)]
    widths = [max(2, sum(r["panel"] == p for r in rows)) for p in panels]
    # At least as wide as its two-line title.
    fig, axes = plt.subplots(1, len(panels), figsize=(max(1.05 * sum(widths) + 2.6, 8.4), 4.4),
                             sharey=True, squeeze=False,
                             gridspec_kw={"width_ratios": widths})
    axes = axes[0]
    for ax, p in zip(axes, panels):
        mine = [r for r in rows if r["panel"] == p]
        for i, r in enumerate(mine):
            c = render.APPROACH_COLOUR[r["approach"]]
            v = np.sort(r["values"])
            ax.scatter(i + _jitter(len(v), 0.18), v, s=16, facecolors="white", edgecolors=c,
                       linewidths=1.0, marker=render.APPROACH_MARKER[r["approach"]], zorder=4)
            ci = r["ci"]
            if not math.isnan(ci.est):
                ax.plot([i - 0.3, i + 0.3], [ci.est] * 2, color="black", linewidth=1.6, zorder=5)
            render.ci_bars(ax, [i + 0.32], [ci], capsize=4)
        ax.axhline(50, color="black", linestyle="--", linewidth=0.8, zorder=1,
                   label="half of the evaluation episodes")
        ax.set_xticks(range(len(mine)))
        ax.set_xticklabels(["%s\n(n=%d)" % (r["label"], len(r["values"])) for r in mine])
        ax.set_xlim(-0.6, len(mine) - 0.4)
        ax.set_title("model sharing, per lifetime split" if p == "splits" else
                     "approaches (sharing at the comparison split)")
        ax.grid(axis="y", **render.GRID)
        ax.set_axisbelow(True)
    axes[0].set_ylim(-3, 103)
    axes[0].set_ylabel("evaluation episodes won by the team (%)")
    fig.suptitle("%s\none marker per seed; bar: mean over seeds with its 95%% t CI (right of "
                 "the seeds); n = seeds under each cell" % title)
    h, l = axes[0].get_legend_handles_labels()
    fig.legend(h, l, loc="lower center", bbox_to_anchor=(0.5, 0.0))
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    return render.save(fig, prefix)


def draw_profiles(rows, title, prefix):
    """One panel per approach (its profile and band), the other approaches' profiles thin
    and grey behind it for comparison."""
    plt = render.pyplot()
    fig, axes = plt.subplots(1, len(rows), figsize=(3.3 * len(rows) + 0.8, 3.9), sharey=True,
                             squeeze=False)
    axes = axes[0]
    for ax, r in zip(axes, rows):
        for o in rows:
            if o is not r:
                ax.step(o["taus"], o["profile"], where="post", color="0.75", linewidth=0.8,
                        zorder=2)
        c = render.APPROACH_COLOUR[r["approach"]]
        ax.fill_between(r["taus"], r["lo"], r["hi"], color=c, alpha=0.22, linewidth=0,
                        step="post", zorder=1)
        ax.step(r["taus"], r["profile"], where="post", color=c, linewidth=1.8, zorder=3)
        ax.axvline(50, color="black", linestyle=":", linewidth=0.8)
        ax.set_xlim(0, 100)
        ax.set_ylim(-0.02, 1.02)
        ax.set_title("%s (n = %d seeds)" % (r["label"], r["n"]))
        ax.set_xlabel("tau: win rate threshold (%)")
        ax.grid(**render.GRID)
    axes[0].set_ylabel("fraction of seeds with a win rate above tau")
    # Said once above the panels: a legend inside one would lie over a band or a profile.
    fig.suptitle("%s\nline: the fraction of the seeds whose win rate exceeds tau (grey: the "
                 "other approaches)\nband: its pointwise 95%% Clopper-Pearson interval (exact "
                 "binomial)" % title)
    fig.tight_layout()
    return render.save(fig, prefix)


def _inside(x, lo, hi):
    """The alignment that keeps a label at x inside the axis lo..hi: it runs away from the
    nearer edge when x is within a sixth of the range of it."""
    edge = (hi - lo) / 6
    return "left" if x < lo + edge else "right" if x > hi - edge else "center"


def draw_aggregates(iqm, poi, title, prefix):
    plt = render.pyplot()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11.5, 0.5 * max(len(iqm), len(poi)) + 2.4),
                                 gridspec_kw={"width_ratios": (1, 1.25)})
    y = np.arange(len(iqm))[::-1]
    for yi, r in zip(y, iqm):
        a = r["approach"]
        # Hollow and beneath the bar: an interval narrower than the marker still shows.
        a1.scatter([r["ci"].est], [yi], marker=render.APPROACH_MARKER[a], s=40, zorder=4,
                   facecolors="none", edgecolors=render.APPROACH_COLOUR[a], linewidths=1.4)
    render.ci_bars(a1, y, [r["ci"] for r in iqm], horizontal=True, note=False)
    for yi, r in zip(y, iqm):
        a1.annotate(r["ci"].fmt(1) if not render.why(r["ci"]) else "%.1f (%s)" % (
            r["ci"].est, render.why(r["ci"]).replace("\n", " ")), (r["ci"].est, yi),
            xytext=(0, -9), textcoords="offset points", ha=_inside(r["ci"].est, 0, 100),
            va="top", fontsize=7)
    a1.set_yticks(y)
    a1.set_yticklabels(["%s\n(n=%d)" % (r["label"], r["n"]) for r in iqm])
    a1.set_xlim(-4, 104)
    a1.set_ylim(-0.8, len(iqm) - 0.4)
    a1.axvline(50, color="black", linestyle=":", linewidth=0.8)
    a1.set_xlabel("IQM of the win rate over seeds (%)")
    a1.set_title("interquartile mean over seeds, 95% CI (stats.iqm_ci)")
    a1.grid(axis="x", **render.GRID)
    y = np.arange(len(poi))[::-1]
    a2.scatter([r["ci"].est for r in poi], y, s=24, zorder=4, facecolors="none",
               edgecolors="black", linewidths=1.2)
    render.ci_bars(a2, y, [r["ci"] for r in poi], horizontal=True, note=False)
    for yi, r in zip(y, poi):
        c = r["ci"]
        note = render.why(c).replace("\n", " ")
        a2.annotate(c.fmt(2) if not note else "%.2f (%s)" % (c.est, note), (c.est, yi),
                    xytext=(0, -9), textcoords="offset points", ha=_inside(c.est, 0, 1),
                    va="top", fontsize=7)
    a2.set_yticks(y)
    a2.set_yticklabels(["P(%s > %s)\n(n = %d vs %d)" % (r["x_label"], r["y_label"], r["n_x"],
                                                         r["n_y"]) for r in poi])
    a2.set_xlim(-0.06, 1.06)
    a2.set_ylim(-0.8, len(poi) - 0.4)
    a2.axvline(0.5, color="black", linestyle=":", linewidth=0.8)
    # Two lines: long tick labels (a rate in each) leave the axis narrower than one line.
    a2.set_xlabel("probability that a seed of X wins more than a seed of Y\n(ties count half)")
    a2.set_title("probability of improvement, 95% CI (stats.poi_ci)")
    a2.grid(axis="x", **render.GRID)
    fig.suptitle(title)
    fig.tight_layout()
    return render.save(fig, prefix)


def make(split_groups, approach_groups, split, lr, out, sfx, written, rates=None):
    """Draw strip_wins, profiles and aggregates at one learning rate, or with rates
    (approach -> rate) each approach at its own; returns the CSV rows."""
    at = "learning rate %g" % lr if rates is None else "each approach at its tuned learning rate"
    rows = strip_rows(split_groups, approach_groups, split, rates)
    if any(len(r["values"]) for r in rows):
        written += draw_strip(rows, "Evaluation win rate per seed, per cell (%s)" % at,
                              os.path.join(out, "strip_wins" + sfx))
    if len(approach_groups) < 2:
        R.note("profiles and aggregates at %s: %d approach(es), need 2, skipped"
               % (at, len(approach_groups)))
        return []
    profiles = profile_rows(approach_groups, split, rates=rates)
    if not profiles:  # runs without evaluation (timing rounds): no win rates to profile
        R.note("profiles and aggregates at %s: no approach has evaluation wins, skipped" % at)
        return []
    written += draw_profiles(profiles, "Win rate of the approaches over seeds (%s)" % at,
                             os.path.join(out, "profiles" + sfx))
    iqm, poi = aggregate_rows(approach_groups, split, rates)
    written += draw_aggregates(iqm, poi, "Aggregates of the win rate over seeds (%s)" % at,
                               os.path.join(out, "aggregates" + sfx))
    return csv_rows(iqm, poi, "tuned" if rates is not None else lr)
