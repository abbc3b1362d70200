"""The paper's Figs. 1-6 and the learning curves from a forage results root, and the
per-seed aggregates beside them (aggregate.py: strip, profiles, IQM and probability of
improvement).

    python3 -m forage_report figures --root results --out plots/out [--lr 0.001]
        [--compare-split 10,40] [--window 10] [--suites ...]

Runs are grouped by their manifest's config (approach, lifetime split, learning rate), so
the paper root and the quick root work alike. Figures for the main learning rate (--lr)
get plain names (fig1_sharing_resources.png, ...); every other learning rate present in the
root gets the same figures with a suffix (fig4_approach_resources_lr0.01.png, ...). A
figure whose data is absent is skipped with a note. Every figure is written as PNG and PDF
(render.save), bars in shades of grey with hatching so they read in black and white.

Every interval is a 95% interval over seeds from forage_report.stats: t intervals of means
(Welch for differences), Fieller's for the step-time ratio, the pointwise t band for the
learning curves; with fewer than stats.MIN_SEEDS seeds there is no bar but "too few seeds".
Each bar or panel states its n.

A run without its evaluation (eval.csv missing, or short of the manifest's episodes) is
dropped with a note saying why; a --root that does not exist, or a results file that is
not UTF-8 or holds a field that is not a number, is a one-line error naming it (exit 1).
"""

import argparse
import math
import os
import sys

import numpy as np

import forage_results as R

from . import aggregate, render
from . import stats as S

PAPER_RA_SHARE = 78.64  # the paper's Ra share of ally 1 (its reward breakdown, Fig. 3)


# ------------------------------------------------------------------------------ analyses
# Each returns rows (dicts of per-seed arrays and their intervals); nothing here draws.

def cell(values, bounds=None):
    """{"values": per-seed array, "ci": its mean with the t interval}; bounds: the range of
    a bounded score (wins of E), for the interval that holds its level near a bound."""
    v = np.asarray(values, dtype=float)
    v = v[~np.isnan(v)]
    return {"values": v, "ci": S.mean_ci(v, bounds=bounds)}


def resources_rows(groups):
    """Figs. 1 and 4: per group, the team's and the adversaries' resources per agent per
    evaluation episode (mean per seed) and their variance over the episodes within a seed."""
    rows = []
    for label, runs in groups:
        per = [p for p in (R.eval_per_agent(r) for r in runs) if p is not None]
        rows.append({"label": label, "n": len(per),
                     "eval_episodes": sorted({r.eval_episodes for r in runs}),
                     "team": cell([p[0].mean() for p in per]),
                     "adv": cell([p[1].mean() for p in per]),
                     "team_var": cell(S.within_seed_variance([p[0] for p in per])),
                     "adv_var": cell(S.within_seed_variance([p[1] for p in per]))})
    return rows


def successes_rows(groups):
    """Figs. 2 and 5: per group, the evaluation episodes won by the team and by the
    adversaries, per seed."""
    rows = []
    for label, runs in groups:
        w = [x for x in (R.eval_wins(r) for r in runs) if x is not None]
        e = max((x[2] for x in w), default=0)
        rows.append({"label": label, "n": len(w),
                     "eval_episodes": sorted({r.eval_episodes for r in runs}),
                     "team": cell([x[0] for x in w], (0, e)), "adv": cell([x[1] for x in w], (0, e))})
    return rows


def reward_rows(runs):
    """Fig. 3: per team agent, the shares (%) of Rc, Rc we Re and Rc wa Ra in its training
    reward, per seed, and Ra's share of Re + Ra alone (the other reading of the paper)."""
    per = [p for p in (R.reward_shares(r) for r in runs) if p]
    if not per:
        return []
    shaping = [s for s in (R.shaping_ra_shares(r) for r in runs) if s]
    agents = [a for a in ["leader"] + ["ally%d" % i for i in range(1, 10)] if a in per[0]]
    rows = []
    for a in agents:
        sh = 100 * np.array([p.get(a, (math.nan,) * 3) for p in per], dtype=float)  # seeds x 3
        rows.append({"agent": a, "n": int(np.sum(~np.isnan(sh[:, 2]))),
                     "parts": [cell(sh[:, c], (0, 100)) for c in range(3)],
                     "shaping_ra": cell([100 * s[a] for s in shaping if a in s], (0, 100))})
    return rows


def step_rows(groups):
    """Fig. 6: per approach, the wall time of a training step (timing.csv, mean per seed)
    and its variance within the seed, over every seed; the CPU milliseconds per training
    step (cost.csv train_cpu_s / training_steps) of the runs made together (one CPU model,
    the seeds every approach has on it). Returns (rows, ratio): ratio is the e1 ratio of the
    claims, single-agent / MARL CPU per step, a ratio of means with Fieller's interval over
    the paper's approaches' runs made together (None without both)."""
    together = R.common_seeds(runs for _, runs in groups)
    rows = []
    for (label, runs), made_together in zip(groups, together):
        t = [x for x in (R.timing_row(r, "step") for r in runs) if x is not None]
        cpu = [x for x in (R.step_cpu_ms(r) for r in made_together) if x is not None]
        rows.append({"label": label, "approach": runs[0].approach,
                     "wall": cell([1e3 * x["mean_s"] for x in t]),
                     "var": cell([1e6 * x["var_s"] for x in t]),
                     "cpu": cell(cpu)})
    by = {runs[0].approach: runs for _, runs in groups}
    paper = [a for a in R.PAPER_APPROACHES if a in by]
    ratio = None
    if "sharing" in paper and "marl" in paper:
        g = dict(zip(paper, R.common_seeds(by[a] for a in paper)))
        cpu = {a: [x for x in (R.step_cpu_ms(r) for r in g[a]) if x is not None]
               for a in ("sharing", "marl")}
        if cpu["sharing"] and cpu["marl"]:
            ratio = S.ratio_ci(cpu["sharing"], cpu["marl"])
    return rows, ratio


def curve_rows(groups, window):
    """Learning curves: per group, the team's and the adversaries' resources per training
    episode (moving average over `window` episodes), mean over seeds with the pointwise t
    band (None with too few seeds), and the lifetime boundaries of model sharing."""
    rows = []
    for label, runs in groups:
        trains = [r.train for r in runs if r.train is not None and "team_resources" in r.train]
        row = {"label": label, "approach": runs[0].approach, "n": len(trains), "curves": {},
               "boundaries": []}
        if trains:
            T = min(len(t["team_resources"]) for t in trains)
            for col in ("team_resources", "adversary_resources"):
                row["curves"][col] = S.mean_curve_band(
                    [S.moving_average(t[col][:T], window) for t in trains])
            if runs[0].approach == "sharing" and "lifetime" in trains[0]:
                lt = trains[0]["lifetime"][:T]
                row["boundaries"] = list(np.nonzero(np.diff(lt) != 0)[0] + 1)
            row["T"] = T
        rows.append(row)
    return rows


# ------------------------------------------------------------------------------ drawing

# A bar's seeds spread over its left part and its interval stands in its right part, so
# that many seeds close together never hide the interval.
def scatter_seeds(ax, x, values, width):
    values = np.asarray(values, dtype=float)
    if len(values) < 1:
        return
    at = np.linspace(-0.38, 0.02, len(values)) if len(values) > 1 else np.array([-0.18])
    ax.scatter(x + width * at, values, **render.SEED_MARK)


def ci_x(x, width):
    """Where the interval of the bar at x (of that width) stands: right of its seeds."""
    return np.asarray(x, dtype=float) + 0.24 * width


def paired_bars(ax, rows, team_key, adv_key, width=0.38):
    """Team and adversary bars per row with their intervals and a marker per seed."""
    x = np.arange(len(rows))
    for side, key, style in ((-1, team_key, render.TEAM), (1, adv_key, render.ADV)):
        cis = [r[key]["ci"] for r in rows]
        pos = x + side * width / 2
        ax.bar(pos, [0 if math.isnan(c.est) else c.est for c in cis], width, zorder=2, **style)
        render.ci_bars(ax, ci_x(pos, width), cis)
        for p, r in zip(pos, rows):
            scatter_seeds(ax, p, r[key]["values"], width)
    ax.set_xticks(x)
    ax.set_xticklabels(["%s\n(n=%d)" % (r["label"], r["n"]) for r in rows])
    ax.grid(axis="y", **render.GRID)
    ax.set_axisbelow(True)


def bottom_legend(fig, ax, ncol=2, space=0.1):
    """The legend below the axes (never over the bars), then the layout around it."""
    h, l = ax.get_legend_handles_labels()
    fig.legend(h, l, loc="lower center", ncol=ncol, bbox_to_anchor=(0.5, 0.0))
    fig.tight_layout(rect=(0, space, 1, 1))


CI_NOTE = "mean over seeds (o = one seed), 95% t CI; n = seeds under each bar"


def draw_resources(rows, xlabel, title, prefix):
    plt = render.pyplot()
    eps = "/".join(str(e) for e in sorted({e for r in rows for e in r["eval_episodes"]}))
    if len(rows) <= 3:
        fig, axes = plt.subplots(1, 2, figsize=(10.0, 3.9))
    else:  # many splits: the two panels one above the other
        fig, axes = plt.subplots(2, 1, figsize=(1.15 * len(rows) + 2.5, 7.4))
    paired_bars(axes[0], rows, "team", "adv")
    axes[0].set_ylabel("resources collected per agent per episode\n(count, team total / 5, "
                       "adversary total / 5)")
    axes[0].set_title("mean per evaluation episode\n(%s)" % CI_NOTE)
    paired_bars(axes[1], rows, "team_var", "adv_var")
    axes[1].set_ylabel("variance of resources per agent per episode\n(count$^2$)")
    axes[1].set_title("variance within seed over the %s evaluation episodes\n(%s)" % (eps, CI_NOTE))
    for ax in axes:
        ax.set_xlabel(xlabel)
        ax.set_ylim(bottom=0)
    fig.suptitle(title)
    bottom_legend(fig, axes[0], space=0.08 if len(rows) <= 3 else 0.05)
    return render.save(fig, prefix)


def draw_successes(rows, xlabel, title, prefix):
    plt = render.pyplot()
    eps = sorted({e for r in rows for e in r["eval_episodes"]})
    fig, ax = plt.subplots(figsize=(max(6.0, 1.3 * len(rows) + 1.5), 4.3))
    paired_bars(ax, rows, "team", "adv")
    for i, e in enumerate(eps):
        ax.axhline(e / 2.0, color="black", linestyle="--", linewidth=0.8, zorder=1,
                   label="half of the evaluation episodes" if i == 0 else None)
    ax.set_ylim(0, max(eps) * 1.05)
    ax.set_ylabel("evaluation episodes won (of %s)" % "/".join(str(e) for e in eps))
    ax.set_xlabel(xlabel)
    ax.set_title("%s\nwin = more resources than the other team; ties count for neither\n(%s)"
                 % (title, CI_NOTE))
    bottom_legend(fig, ax, ncol=3, space=0.09)
    return render.save(fig, prefix)


COMPONENTS = (("$R_c$ (collection)", "white", "////"),
              ("$R_c\\,w_e R_e$ (near adversaries)", "0.8", "...."),
              ("$R_c\\,w_a R_a$ (away from allies)", "0.45", "xxxx"))


def _ra_ranges(rows, paper):
    """The y ranges of Fig. 3's Ra panel: one range when the paper's value is near the
    data, else (data range, range around the paper's value) for a broken axis."""
    lo = min([r["parts"][2]["ci"].lo if r["parts"][2]["ci"].defined() else np.nanmin(
        r["parts"][2]["values"]) for r in rows] + [np.nanmin(r["parts"][2]["values"])
                                                    for r in rows])
    hi = max([r["parts"][2]["ci"].hi if r["parts"][2]["ci"].defined() else np.nanmax(
        r["parts"][2]["values"]) for r in rows] + [np.nanmax(r["parts"][2]["values"])
                                                    for r in rows])
    pad = max(0.15 * (hi - lo), 0.3)
    lo, hi = lo - pad, hi + pad
    if hi >= paper - 10:
        return [(0.0, 100.0)]
    return [(max(lo, 0.0), hi), (paper - 1.5, paper + 1.5)]


def draw_rewards(rows, label, prefix):
    plt = render.pyplot()
    n = render.seeds([r["n"] for r in rows])
    fig = plt.figure(figsize=(12.0, 4.9))
    gs = fig.add_gridspec(1, 2, width_ratios=(1.75, 1), wspace=0.28, left=0.06, right=0.99,
                          bottom=0.2, top=0.8)
    ax = fig.add_subplot(gs[0])
    agents = [r["agent"] for r in rows]
    x = np.arange(len(agents)) * 1.5
    w = 0.7
    bottom = np.zeros(len(agents))
    for c, (clabel, face, hatch) in enumerate(COMPONENTS):
        cis = [r["parts"][c]["ci"] for r in rows]
        h = np.array([ci.est for ci in cis])
        ax.bar(x, h, w, bottom=bottom, facecolor=face, edgecolor="black", hatch=hatch,
               label=clabel, zorder=2)
        for i, ci in enumerate(cis):
            txt = "%.1f%%" % ci.est + ("\n[%.1f, %.1f]" % (ci.lo, ci.hi) if ci.defined() else "")
            ax.text(x[i] + w / 2 + 0.04, bottom[i] + h[i] / 2, txt, va="center", ha="left",
                    fontsize=6.5)
        bottom = bottom + h
    for i, r in enumerate(rows):
        ci = r["shaping_ra"]["ci"]
        if len(r["shaping_ra"]["values"]):
            ax.text(x[i], 101, "Ra/(Re+Ra)\n%.1f%%" % ci.est, ha="center", va="bottom",
                    fontsize=6.5)
    ax.set_xticks(x)
    ax.set_xticklabels(agents)
    ax.set_xlim(-0.6, x[-1] + 1.0)
    ax.set_ylim(0, 100)
    ax.set_ylabel("share of the agent's total training reward (%)")
    ax.set_xlabel("team agent (the leader learns; allies hold mutated copies of its network)")
    undefined = [render.why(p["ci"]) for r in rows for p in r["parts"] if render.why(p["ci"])]
    ax.set_title("shares of the training reward, stacked\nlabels: mean [95%% t CI] of each "
                 "share, %s%s" % (n, "; no CI: " + undefined[0].replace("\n", " ")
                                  if undefined else ""), pad=24)
    h, l = ax.get_legend_handles_labels()
    fig.legend(h, l, loc="lower left", ncol=3, bbox_to_anchor=(0.06, 0.0))

    # Ra's share alone, where its intervals can be seen, against the paper's ally 1.
    ranges = _ra_ranges(rows, PAPER_RA_SHARE)
    sub = gs[1].subgridspec(len(ranges), 1, height_ratios=[3, 1][:len(ranges)][::-1]
                            if len(ranges) == 2 else [1], hspace=0.08)
    axes = [fig.add_subplot(sub[i]) for i in range(len(ranges))]
    order = list(reversed(ranges)) if len(ranges) == 2 else ranges  # the paper's range on top
    xs = np.arange(len(agents))
    for a, (lo, hi) in zip(axes, order):
        cis = [r["parts"][2]["ci"] for r in rows]
        for i, r in enumerate(rows):
            scatter_seeds(a, xs[i], r["parts"][2]["values"], 0.5)
        a.scatter(ci_x(xs, 0.5), [c.est for c in cis], marker="_", s=260, color="black",
                  zorder=5, label="mean over seeds, 95%% t CI (%s)" % n)
        render.ci_bars(a, ci_x(xs, 0.5), cis, note=(lo, hi) == order[-1], capsize=5,
                       elinewidth=1.2)
        a1 = agents.index("ally1") if "ally1" in agents else None
        a.axhline(PAPER_RA_SHARE, color="#D55E00", linestyle="--", linewidth=1.0, zorder=1,
                  label="paper: 78.64% (ally 1's Ra share)")
        if a1 is not None:
            a.scatter([xs[a1]], [PAPER_RA_SHARE], marker="*", s=90, color="#D55E00", zorder=6)
        a.set_ylim(lo, hi)
        a.set_xlim(-0.6, len(agents) - 0.4)
        a.grid(axis="y", **render.GRID)
        a.set_axisbelow(True)
        a.set_xticks(xs)
        a.set_xticklabels(agents)
    if len(axes) == 2:  # a broken axis: the spines between the two parts hidden, // marks
        top, low = axes
        top.spines["bottom"].set_visible(False)
        top.tick_params(axis="x", bottom=False, labelbottom=False)
        for a, at in ((top, 0.0), (low, 1.0)):
            a.annotate("//", (0, at), xycoords="axes fraction", ha="center", va="center",
                       fontsize=10, annotation_clip=False,
                       bbox=dict(facecolor="white", edgecolor="none", pad=0.5))
        top.text(0.99, 0.5, "paper: 78.64%", transform=top.transAxes, ha="right",
                 va="bottom", fontsize=7.5, color="#D55E00")
    axes[0].set_title("Ra's share of the training reward per agent\n(o = one seed; %s%s)"
                      % (n, "; the axis is broken (//)" if len(axes) == 2 else ""))
    axes[-1].set_xlabel("team agent")
    axes[-1].set_ylabel("Ra share of the total reward (%)")
    axes[-1].yaxis.set_label_coords(-0.11, 0.5 if len(axes) == 1 else 0.67)
    h, l = axes[-1].get_legend_handles_labels()
    fig.legend(h, l, loc="lower right", ncol=1, bbox_to_anchor=(0.99, 0.0))
    fig.suptitle("Fig. 3: reward breakdown over training, %s" % label)
    return render.save(fig, prefix)


def _bar_panel(ax, rows, key, ylabel, title):
    x = np.arange(len(rows))
    cis = [r[key]["ci"] for r in rows]
    for i, (r, ci) in enumerate(zip(rows, cis)):
        a = r["approach"]
        ax.bar(x[i], 0 if math.isnan(ci.est) else ci.est, 0.62, facecolor="white",
               edgecolor=render.APPROACH_COLOUR[a], hatch=render.APPROACH_HATCH[a],
               linewidth=1.3, zorder=2)
        scatter_seeds(ax, x[i], r[key]["values"], 0.62)
    render.ci_bars(ax, ci_x(x, 0.62), cis)
    ax.set_xticks(x)
    ax.set_xticklabels(["%s\n(n=%d)" % (r["label"], len(r[key]["values"])) for r in rows])
    ax.set_ylabel(ylabel)
    ax.set_ylim(bottom=0)
    ax.set_title(title)
    ax.grid(axis="y", **render.GRID)
    ax.set_axisbelow(True)


def draw_step_time(rows, ratio, title, prefix, e1_elsewhere=False):
    """Fig. 6. e1_elsewhere: claim e1 is decided on other runs (the confirmatory timing
    rounds), so the ratio of these runs is labelled exploratory, not as the claim."""
    plt = render.pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(12.5, 4.6))
    _bar_panel(axes[0], rows, "wall", "wall time of one training time step (ms)",
               "wall time per step (timing.csv)\nmean per seed, every seed")
    _bar_panel(axes[1], rows, "var", "variance of the step wall time (ms$^2$)",
               "variance within seed of the step\nwall time, every seed")
    _bar_panel(axes[2], rows, "cpu", "CPU time per training step (ms)",
               "CPU time per step (cost.csv)\nthe runs made together (one CPU)")
    lines = [title, "bars: mean over seeds (o = one seed), 95% t CI; n = seeds under each bar"]
    if ratio is not None:
        value = ratio.fmt(3) if ratio.defined() else "%.3f (%s)" % (
            ratio.est, render.why(ratio).replace("\n", " "))
        lines.append("%ssingle-agent learning / MARL, CPU per step = %s (ratio of "
                     "means, Fieller 95%% CI, n = %d seeds each; paper: about 0.20)"
                     % ("" if e1_elsewhere else "claim e1: ", value, ratio.n))
        if e1_elsewhere:
            lines.append("exploratory: claim e1 is decided on the timing rounds "
                         "(results/claims.md)")
    fig.suptitle("\n".join(lines))
    fig.tight_layout()
    return render.save(fig, prefix)


def draw_learning_curves(rows, window, title, prefix):
    plt = render.pyplot()
    fig, axes = plt.subplots(1, len(rows), figsize=(max(7.0, 3.6 * len(rows) + 0.6), 3.7),
                             sharey=True, squeeze=False)
    axes = axes[0]
    for ax, r in zip(axes, rows):
        if not r["curves"]:
            ax.set_title(r["label"].replace("\n", " ") + ": no train.csv")
            continue
        ep = np.arange(r["T"])
        band = False
        for col, style, lab in (
                ("team_resources", dict(color=render.APPROACH_COLOUR[r["approach"]],
                                        linestyle="-"), "team"),
                ("adversary_resources", dict(color="0.4", linestyle="--"), "adversaries")):
            m, lo, hi = r["curves"][col]
            if lo is not None:
                band = True
                ax.fill_between(ep, lo, hi, color=style["color"], alpha=0.2, linewidth=0,
                                zorder=1)
            ax.plot(ep, m, linewidth=1.1, zorder=3, label=lab, **style)
        for b in r["boundaries"]:
            ax.axvline(b - 0.5, color="black", linestyle=":", linewidth=0.6, zorder=2)
        ax.set_xlabel("training episode")
        ax.set_title("%s (n=%d)%s" % (r["label"].replace("\n", " "), r["n"],
                                      "" if band else "\nno band: too few seeds"))
        ax.set_xlim(0, r["T"] - 1)
        ax.grid(axis="y", **render.GRID)
        ax.legend(loc="lower right")
    axes[0].set_ylabel("resources collected per episode\n(team total / adversary total, count)")
    fig.suptitle("%s\nmoving average over %d episodes, mean over seeds, band: pointwise 95%% t "
                 "CI; n = seeds per panel\ndotted: lifetime boundaries (model sharing)"
                 % (title, window))
    fig.tight_layout()
    return render.save(fig, prefix)


# ---------------------------------------------------------------- analysis + drawing

def fig_resources(groups, xlabel, title, out, name, written):
    written += draw_resources(resources_rows(groups), xlabel, title, os.path.join(out, name))


def fig_successes(groups, xlabel, title, out, name, written):
    written += draw_successes(successes_rows(groups), xlabel, title, os.path.join(out, name))


def fig_rewards(runs, label, out, name, written):
    rows = reward_rows(runs)
    if not rows:
        R.note("Fig. 3 (%s): no rewards.csv, skipped" % label)
        return
    written += draw_rewards(rows, label, os.path.join(out, name))


def fig_step_time(groups, title, out, name, written, e1_elsewhere=False):
    rows, ratio = step_rows(groups)
    written += draw_step_time(rows, ratio, title, os.path.join(out, name), e1_elsewhere)


def fig_learning_curves(groups, window, title, out, name, written):
    written += draw_learning_curves(curve_rows(groups, window), window, title,
                                    os.path.join(out, name))


# ------------------------------------------------------------------------------- driver

def approach_label(a, split, short=False, rate=None):
    """The approach's name (sharing with its split), and its rate when the approaches of one
    figure train at different rates (the tuned family)."""
    at = " (lr %g)" % rate if rate is not None else ""
    if short:
        base = R.APPROACH_SHORT.get(a, a)
        return base + ("\n%dx%d" % tuple(split) if a == "sharing" else "") + at
    return R.APPROACH_LABEL.get(a, a) + (" %dx%d" % tuple(split) if a == "sharing" else "") + at


def make_all(root, out, lr=0.001, compare_split=(10, 40), window=10, suites=None):
    """Write every figure the data allows (and aggregates.csv); returns the files written."""
    return draw_all(R.load_root(root, suites=suites), root, out, lr, compare_split, window)


def confirmatory(root, out, plan_path, window=10):
    """The figures of the confirmatory study's runs that count (forage_report.confirmatory):
    at the plan's primary rate, and once tuning moved a rate, the tuned family's (suffix
    _tuned); returns the files written, [] while no run counts."""
    from . import confirmatory as conf
    from . import plan as planmod
    from . import report
    plan = planmod.load(plan_path)
    st, _ = report.study(plan, root)
    if not st.counted:
        R.note("no confirmatory run counts under %s (%s): no figures" % (root, st.state))
        return []
    res = st.counted_results(root)
    split = (10, 40)
    os.makedirs(out, exist_ok=True)
    written = []
    rows = draw_rate(res, plan.learning_rate, "", out, split, window, written, e1_elsewhere=True)
    if st.tuned_family.startswith("tested"):
        rows += draw_tuned(res, st.tuned, out, split, window, written)
    elif not st.tuning and conf.moved(plan, st.tuned):
        R.note("no tuned figures: the tuned family is %s" % st.tuned_family)
    write_aggregates(out, rows, written)
    return written


def draw_all(res, root, out, lr=0.001, compare_split=(10, 40), window=10):
    """make_all's figures from the runs of res (an R.Results), every learning rate's."""
    os.makedirs(out, exist_ok=True)
    written = []
    lrs = res.lrs()
    if not lrs:
        R.note("no complete runs under %s: no figures" % root)
        return written
    if not res.has_lr(lr):
        R.note("no runs at the main learning rate %g; figures for %s only"
               % (lr, ", ".join("%g" % x for x in lrs)))
    order = [x for x in lrs if np.isclose(x, lr)] + [x for x in lrs if not np.isclose(x, lr)]
    rows = []
    for this_lr in order:
        sfx = "" if np.isclose(this_lr, lr) else "_lr%g" % this_lr
        rows += draw_rate(res, this_lr, sfx, out, compare_split, window, written)
    write_aggregates(out, rows, written)
    return written


def write_aggregates(out, rows, written):
    if rows:
        path = os.path.join(out, "aggregates.csv")
        render.write_csv(path, aggregate.CSV_FIELDS, rows)
        written.append(path)


def draw_rate(res, lr, sfx, out, compare_split, window, written, e1_elsewhere=False):
    """Every figure of the runs at one learning rate (file names + sfx); returns the
    aggregates' CSV rows. e1_elsewhere as in draw_step_time."""
    at = "learning rate %g" % lr
    L, E = compare_split
    splits = res.sharing_splits(lr)
    split_groups = [("%d x %d" % (k.lifetimes, k.epl), res.groups[k]) for k in splits]
    xl = "lifetime split: lifetimes x episodes per lifetime (model sharing)"
    if len(split_groups) >= 2:
        fig_resources(split_groups, xl, "Fig. 1: resources collected per agent, per lifetime "
                      "split (model sharing, %s)" % at, out, "fig1_sharing_resources" + sfx,
                      written)
        fig_successes(split_groups, xl, "Fig. 2: evaluation episodes won per team, per lifetime"
                      " split\n(model sharing, %s)" % at, out, "fig2_sharing_successes" + sfx,
                      written)
    else:
        R.note("Figs. 1-2 at %s: %d sharing split(s), need 2, skipped" % (at, len(split_groups)))
    sharing = res.get("sharing", lr, compare_split)
    if sharing:
        fig_rewards(sharing, "model sharing %d x %d, %s" % (L, E, at), out,
                    "fig3_reward_breakdown" + sfx, written)
    else:
        R.note("Fig. 3 at %s: no sharing %d x %d runs, skipped" % (at, L, E))
    ag = res.approach_groups(lr, compare_split)
    approach_figures(ag, compare_split, at, sfx, out, window, written, step_time=True,
                     e1_elsewhere=e1_elsewhere)
    return aggregate.make(split_groups, ag, compare_split, lr, out, sfx, written)


def approach_figures(ag, split, at, sfx, out, window, written, rates=None, step_time=False,
                     e1_elsewhere=False):
    """Figs. 4-5 (Fig. 6 with step_time) and the learning curves of ag, [(approach, runs)];
    rates: approach -> its learning rate, in the labels, when they differ."""
    rates = rates or {}
    groups = [(approach_label(a, split, rate=rates.get(a)), runs) for a, runs in ag]
    if len(groups) >= 2:
        fig_resources(groups, "approach", "Fig. 4: resources collected per agent, per approach"
                      " (%s)" % at, out, "fig4_approach_resources" + sfx, written)
        fig_successes(groups, "approach", "Fig. 5: evaluation episodes won per team, per "
                      "approach\n(%s)" % at, out, "fig5_approach_successes" + sfx, written)
        if step_time:
            short = [(approach_label(a, split, short=True), runs) for a, runs in ag]
            fig_step_time(short, "Fig. 6: time of one training time step, per approach (%s)"
                          % at, out, "fig6_step_time" + sfx, written, e1_elsewhere)
    else:
        R.note("Figs. 4-6 at %s: %d approach(es) present, need 2, skipped" % (at, len(groups)))
    if groups:
        fig_learning_curves(groups, window, "Learning curves per approach (%s)" % at, out,
                            "learning_curves" + sfx, written)


def draw_tuned(res, tuned, out, split, window, written):
    """The tuned family's figures (suffix _tuned): every approach at the rate tuning gave it
    (tuned: approach -> rate), its rate in its label; returns the aggregates' CSV rows.
    Fig. 6 is left out: the family has no timing claim."""
    ag = []
    for a in R.APPROACH_ORDER:
        runs = res.get(a, tuned[a], split if a == "sharing" else None) if a in tuned else []
        if runs:
            ag.append((a, runs))
        elif any(k.approach == a for k in res.groups):
            R.note("tuned figures: no %s runs at %s" % (a, "its tuned rate %g" % tuned[a]
                                                        if a in tuned else "a tuned rate"))
    rates = {a: tuned[a] for a, _ in ag}
    sharing = dict(ag).get("sharing")
    if sharing:
        fig_rewards(sharing, "model sharing %d x %d, learning rate %g (tuned)"
                    % (split[0], split[1], tuned["sharing"]), out, "fig3_reward_breakdown_tuned",
                    written)
    approach_figures(ag, split, "each approach at its tuned learning rate", "_tuned", out,
                     window, written, rates)
    return aggregate.make([], ag, split, None, out, "_tuned", written, rates=rates)


def add_arguments(p):
    p.add_argument("--root", required=True, help="results root (suite/cell/seed-k dirs)")
    p.add_argument("--out", required=True, help="output directory for PNG and PDF files")
    p.add_argument("--lr", type=float, default=0.001, help="main learning rate (default 0.001)")
    p.add_argument("--compare-split", default="10,40",
                   help="sharing split L,E for Figs. 3-6 and the learning curves (default 10,40)")
    p.add_argument("--window", type=int, default=10, help="learning-curve moving average")
    p.add_argument("--suites", help="comma-separated suite names: only their runs (default: all)")
    p.add_argument("--confirmatory", metavar="PLAN",
                   help="the confirmatory study of this plan instead: its runs that count, at "
                        "its primary rate (--lr, --compare-split and --suites are ignored)")


def run(a):
    try:
        R.check_root(a.root)
        if a.confirmatory:
            written = confirmatory(a.root, a.out, a.confirmatory, a.window)
        else:
            written = make_all(a.root, a.out, a.lr, R.parse_split(a.compare_split), a.window,
                               R.parse_suites(a.suites))
    except R.ResultsError as e:
        print("error: %s" % e, file=sys.stderr)
        return 1
    for w in written:
        print(w)
    print("%d files written to %s" % (len(written), a.out))
    return 0


def main(argv=None):
    p = argparse.ArgumentParser(prog="forage_report figures",
                                description=__doc__.split("\n\n")[0])
    add_arguments(p)
    return run(p.parse_args(argv))
