"""Regenerate the paper's Figs. 1-6 and the learning curves from a forage results root.

    python3 -m forage_report figures --root results --out plots/out [--lr 0.001]
        [--compare-split 10,40]

Runs are grouped by their manifest's config (approach, lifetime split, learning rate), so
the paper root and the quick root work alike. Figures for the main learning rate (--lr)
get plain names (fig1_sharing_resources.png, ...); every other learning rate present in the
root gets the same figures with a suffix (fig4_approach_resources_lr0.01.png, ...). A
figure whose data is absent is skipped with a note. Every figure is written as PNG and PDF,
in shades of grey with hatching and markers so it reads in black and white.

A run without its evaluation (eval.csv missing, or short of the manifest's episodes) is
dropped with a note saying why; a --root that does not exist, or a results file that is
not UTF-8 or holds a field that is not a number, is a one-line error naming it (exit 1).
"""

import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import forage_results as R

plt.rcParams.update({
    "font.size": 9, "axes.titlesize": 9, "axes.labelsize": 9, "legend.fontsize": 8,
    "xtick.labelsize": 8, "ytick.labelsize": 8, "figure.titlesize": 10,
    "hatch.linewidth": 0.6, "axes.spines.top": False, "axes.spines.right": False,
    "savefig.dpi": 150,
})

TEAM = dict(facecolor="white", edgecolor="black", hatch="////", label="team (leader + allies)")
ADV = dict(facecolor="0.65", edgecolor="black", hatch="....", label="adversaries (greedy)")
SEED_MARK = dict(marker="o", s=10, facecolors="none", edgecolors="black", linewidths=0.6,
                 zorder=4)
ERR = dict(ecolor="black", capsize=3, elinewidth=0.9, capthick=0.9, zorder=5)


def bottom_legend(fig, ax, ncol=2, space=0.1):
    """The legend below the axes (never over the bars), then the layout around it."""
    h, l = ax.get_legend_handles_labels()
    fig.legend(h, l, loc="lower center", ncol=ncol, frameon=False, bbox_to_anchor=(0.5, 0.0))
    fig.tight_layout(rect=(0, space, 1, 1))


def save(fig, out, name, written):
    for ext in ("png", "pdf"):
        path = os.path.join(out, name + "." + ext)
        meta = {"CreationDate": None} if ext == "pdf" else {}
        fig.savefig(path, metadata=meta)
        written.append(path)
    plt.close(fig)


def seeds_phrase(groups):
    ns = sorted({len(runs) for _, runs in groups})
    if len(ns) == 1:
        return "mean over %d seed%s, 95%% bootstrap CI" % (ns[0], "" if ns[0] == 1 else "s")
    return "mean over %d-%d seeds (n under each group), 95%% bootstrap CI" % (ns[0], ns[-1])


def eval_phrase(groups):
    es = sorted({r.eval_episodes for _, runs in groups for r in runs})
    return "/".join(str(e) for e in es)


def xticklabels(groups):
    return ["%s\n(n=%d)" % (label, len(runs)) for label, runs in groups]


def scatter_seeds(ax, x, values, width):
    values = np.asarray(values, dtype=float)
    if len(values) < 2:
        return
    jitter = np.linspace(-width * 0.25, width * 0.25, len(values))
    ax.scatter(x + jitter, values, **SEED_MARK)


def paired_bars(ax, groups, per_seed_team, per_seed_adv, width=0.38):
    """Team and adversary bars per group with CI error bars and per-seed markers."""
    x = np.arange(len(groups))
    for side, vals, style in ((-1, per_seed_team, TEAM), (1, per_seed_adv, ADV)):
        cis = [R.mean_ci(v) for v in vals]
        pos = x + side * width / 2
        ax.bar(pos, [c.est for c in cis], width, zorder=2, **style)
        ax.errorbar(pos, [c.est for c in cis], yerr=np.array([c.err() for c in cis]).T,
                    fmt="none", **ERR)
        for p, v in zip(pos, vals):
            scatter_seeds(ax, p, v, width)
    ax.set_xticks(x)
    ax.set_xticklabels(xticklabels(groups))
    ax.grid(axis="y", color="0.85", linewidth=0.6, zorder=0)
    ax.set_axisbelow(True)


# ----------------------------------------------------------------------------- Figs 1, 4

def fig_resources(groups, xlabel, title, out, name, written):
    team_mean, adv_mean, team_var, adv_var = [], [], [], []
    for _, runs in groups:
        per = [R.eval_per_agent(r) for r in runs]
        per = [p for p in per if p is not None]
        team_mean.append([p[0].mean() for p in per])
        adv_mean.append([p[1].mean() for p in per])
        team_var.append(R.within_seed_variance([p[0] for p in per]))
        adv_var.append(R.within_seed_variance([p[1] for p in per]))
    n_ep = eval_phrase(groups)
    if len(groups) <= 3:
        fig, axes = plt.subplots(1, 2, figsize=(10.0, 3.8))
    else:  # many splits: the two panels one above the other
        fig, axes = plt.subplots(2, 1, figsize=(1.15 * len(groups) + 2.5, 7.2))
    paired_bars(axes[0], groups, team_mean, adv_mean)
    axes[0].set_ylabel("resources collected per agent per episode\n(count, team total / 5, "
                       "adversary total / 5)")
    axes[0].set_title("mean per evaluation episode\n(%s; o = one seed)" % seeds_phrase(groups))
    paired_bars(axes[1], groups, team_var, adv_var)
    axes[1].set_ylabel("variance of resources per agent per episode\n(count$^2$)")
    axes[1].set_title("variance within seed over the %s evaluation episodes\n(%s)"
                      % (n_ep, seeds_phrase(groups)))
    for ax in axes:
        ax.set_xlabel(xlabel)
        ax.set_ylim(bottom=0)
    fig.suptitle(title)
    bottom_legend(fig, axes[0], space=0.08 if len(groups) <= 3 else 0.05)
    save(fig, out, name, written)


# ----------------------------------------------------------------------------- Figs 2, 5

def fig_successes(groups, xlabel, title, out, name, written):
    team, adv = [], []
    for _, runs in groups:
        w = [R.eval_wins(r) for r in runs]
        w = [x for x in w if x is not None]
        team.append([x[0] for x in w])
        adv.append([x[1] for x in w])
    eps = sorted({r.eval_episodes for _, runs in groups for r in runs})
    fig, ax = plt.subplots(figsize=(max(6.0, 1.3 * len(groups) + 1.5), 4.2))
    paired_bars(ax, groups, team, adv)
    for i, e in enumerate(eps):
        ax.axhline(e / 2.0, color="black", linestyle="--", linewidth=0.8, zorder=1,
                   label="half of the evaluation episodes" if i == 0 else None)
    ax.set_ylim(0, max(eps) * 1.05)
    ax.set_ylabel("evaluation episodes won (of %s)" % "/".join(str(e) for e in eps))
    ax.set_xlabel(xlabel)
    ax.set_title("%s\nwin = more resources than the other team; ties count for neither\n(%s; "
                 "o = one seed)" % (title, seeds_phrase(groups)))
    bottom_legend(fig, ax, ncol=3, space=0.09)
    save(fig, out, name, written)


# --------------------------------------------------------------------------------- Fig 3

COMPONENTS = (("$R_c$ (collection)", "white", "////"),
              ("$R_c\\,w_e R_e$ (near adversaries)", "0.8", "...."),
              ("$R_c\\,w_a R_a$ (away from allies)", "0.45", "xxxx"))


def fig_rewards(runs, label, out, name, written):
    per = [R.reward_shares(r) for r in runs]
    per = [p for p in per if p]
    if not per:
        R.note("Fig. 3 (%s): no rewards.csv, skipped" % label)
        return
    agents = [a for a in ["leader"] + ["ally%d" % i for i in range(1, 10)] if a in per[0]]
    shares = np.array([[p.get(a, (np.nan,) * 3) for a in agents] for p in per])  # seeds x A x 3
    fig, ax = plt.subplots(figsize=(8.4, 4.6))
    x = np.arange(len(agents)) * 1.5
    w = 0.7
    bottom = np.zeros(len(agents))
    for c, (clabel, face, hatch) in enumerate(COMPONENTS):
        cis = [R.mean_ci(100 * shares[:, i, c]) for i in range(len(agents))]
        h = np.array([ci.est for ci in cis])
        ax.bar(x, h, w, bottom=bottom, facecolor=face, edgecolor="black", hatch=hatch,
               label=clabel, zorder=2)
        for i, ci in enumerate(cis):
            txt = "%.1f%%" % ci.est
            if ci.defined():
                txt += "\n[%.1f, %.1f]" % (ci.lo, ci.hi)
            ax.text(x[i] + w / 2 + 0.04, bottom[i] + h[i] / 2, txt, va="center", ha="left",
                    fontsize=6.5)
        bottom = bottom + h
        if c < 2:  # CI of the cumulative boundary between this component and the next
            cum = [R.mean_ci(100 * shares[:, i, :c + 1].sum(axis=1)) for i in range(len(agents))]
            ax.errorbar(x, [q.est for q in cum], yerr=np.array([q.err() for q in cum]).T,
                        fmt="none", **ERR)
    # The other reading of the paper's reward distribution: Ra's share of Re + Ra alone.
    for i, a in enumerate(agents):
        sh = [s for s in (R.shaping_ra_shares(r) for r in runs) if s and a in s]
        ci = R.mean_ci(np.array([100 * s[a] for s in sh], dtype=float))
        if ci.n:
            ax.text(x[i], 101, "Ra/(Re+Ra)\n%.1f%%" % ci.est, ha="center", va="bottom",
                    fontsize=6.5)
    ax.set_xticks(x)
    ax.set_xticklabels(agents)
    ax.set_xlim(-0.6, x[-1] + 1.0)
    ax.set_ylim(0, 100)
    ax.set_ylabel("share of the agent's total training reward (%)")
    ax.set_xlabel("team agent (the leader learns; allies hold mutated copies of its network)")
    ax.set_title("Fig. 3: reward breakdown over training, %s\n%s\nlabels: mean [CI] of each "
                 "share; error bars: CI of each boundary" % (label, seeds_phrase([(label, per)])),
                 pad=22)
    bottom_legend(fig, ax, ncol=3, space=0.07)
    save(fig, out, name, written)


# --------------------------------------------------------------------------------- Fig 6

def fig_step_time(groups, title, out, name, written):
    means, vars_ = [], []
    for _, runs in groups:
        rows = [R.timing_row(r, "step") for r in runs]
        rows = [t for t in rows if t is not None]
        means.append(np.array([t["mean_s"] for t in rows]) * 1e3)
        vars_.append(np.array([t["var_s"] for t in rows]) * 1e6)
    fig, axes = plt.subplots(1, 2, figsize=(8.0, 3.8))
    x = np.arange(len(groups))
    styles = [dict(facecolor="white", hatch="////"), dict(facecolor="0.8", hatch="...."),
              dict(facecolor="0.45", hatch="xxxx")]
    for ax, vals, ylabel, sub in (
            (axes[0], means, "wall time of one training time step (ms)", "mean per seed"),
            (axes[1], vars_, "variance of the step wall time (ms$^2$)", "variance within seed")):
        cis = [R.mean_ci(v) for v in vals]
        for i, ci in enumerate(cis):
            ax.bar(x[i], ci.est, 0.6, edgecolor="black", zorder=2, **styles[i % 3])
            scatter_seeds(ax, x[i], vals[i], 0.6)
        ax.errorbar(x, [c.est for c in cis], yerr=np.array([c.err() for c in cis]).T, fmt="none",
                    **ERR)
        ax.set_xticks(x)
        ax.set_xticklabels(xticklabels(groups))
        ax.set_ylabel(ylabel)
        ax.set_ylim(bottom=0)
        ax.set_title("%s over the training steps\n(%s)" % (sub, seeds_phrase(groups)))
        ax.grid(axis="y", color="0.85", linewidth=0.6, zorder=0)
        ax.set_axisbelow(True)
    names = [runs[0].approach for _, runs in groups]
    if "sharing" in names and "marl" in names:
        r = R.ratio_ci(means[names.index("sharing")], means[names.index("marl")])
        title += ("\nratio of mean step times, single-agent learning / MARL = %s "
                  "(95%% bootstrap CI; paper: about 0.20)" % r.fmt(2))
    fig.suptitle(title)
    fig.tight_layout()
    save(fig, out, name, written)


# ------------------------------------------------------------------------ learning curves

def fig_learning_curves(groups, window, title, out, name, written):
    fig, axes = plt.subplots(1, len(groups), figsize=(max(7.0, 3.6 * len(groups) + 0.6), 3.6),
                             sharey=True, squeeze=False)
    axes = axes[0]
    for ax, (label, runs) in zip(axes, groups):
        trains = [r.train for r in runs if r.train is not None and "team_resources" in r.train]
        if not trains:
            ax.set_title(label.replace("\n", " ") + ": no train.csv")
            continue
        T = min(len(t["team_resources"]) for t in trains)
        ep = np.arange(T)
        for col, style, lab in (("team_resources", dict(color="black", linestyle="-"), "team"),
                                ("adversary_resources", dict(color="0.45", linestyle="--"),
                                 "adversaries")):
            curves = [R.moving_average(t[col][:T], window) for t in trains]
            m, lo, hi = R.bootstrap_curves(curves)
            if lo is not None:
                ax.fill_between(ep, lo, hi, color="0.85" if col == "team_resources" else "0.92",
                                linewidth=0, zorder=1)
            ax.plot(ep, m, linewidth=1.1, zorder=3, label=lab, **style)
        if runs[0].approach == "sharing" and "lifetime" in trains[0]:
            lt = trains[0]["lifetime"][:T]
            for b in np.nonzero(np.diff(lt) != 0)[0] + 1:
                ax.axvline(b - 0.5, color="black", linestyle=":", linewidth=0.6, zorder=2)
        ax.set_xlabel("training episode")
        ax.set_title("%s (n=%d)" % (label.replace("\n", " "), len(trains)))
        ax.set_xlim(0, T - 1)
        ax.grid(axis="y", color="0.9", linewidth=0.5)
    axes[0].set_ylabel("resources collected per episode\n(team total / adversary total, count)")
    axes[0].legend(loc="best", frameon=False)
    fig.suptitle("%s\nmoving average over %d episodes, mean over seeds, band: pointwise 95%% "
                 "bootstrap CI\ndotted: lifetime boundaries (model sharing)" % (title, window))
    fig.tight_layout()
    save(fig, out, name, written)


# ------------------------------------------------------------------------------- driver

def make_all(root, out, lr=0.001, compare_split=(10, 40), window=10, suites=None):
    """Write every figure the data allows; returns the list of files written."""
    res = R.load_root(root, suites=suites)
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
    L, E = compare_split
    for this_lr in order:
        sfx = "" if np.isclose(this_lr, lr) else "_lr%g" % this_lr
        at = "learning rate %g" % this_lr
        splits = res.sharing_splits(this_lr)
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
        sharing = res.get("sharing", this_lr, compare_split)
        if sharing:
            fig_rewards(sharing, "model sharing %d x %d, %s" % (L, E, at), out,
                        "fig3_reward_breakdown" + sfx, written)
        else:
            R.note("Fig. 3 at %s: no sharing %d x %d runs, skipped" % (at, L, E))
        ag = res.approach_groups(this_lr, compare_split)
        groups = [(R.APPROACH_LABEL[a] + (" %dx%d" % (L, E) if a == "sharing" else ""), runs)
                  for a, runs in ag]
        if len(groups) >= 2:
            fig_resources(groups, "approach", "Fig. 4: resources collected per agent, per approach"
                          " (%s)" % at, out, "fig4_approach_resources" + sfx, written)
            fig_successes(groups, "approach", "Fig. 5: evaluation episodes won per team, per "
                          "approach\n(%s)" % at, out, "fig5_approach_successes" + sfx, written)
            fig_step_time(groups, "Fig. 6: wall time of one training time step, per approach (%s)"
                          % at, out, "fig6_step_time" + sfx, written)
        else:
            R.note("Figs. 4-6 at %s: %d approach(es) present, need 2, skipped" % (at, len(groups)))
        if groups:
            fig_learning_curves(groups, window, "Learning curves per approach (%s)" % at, out,
                                "learning_curves" + sfx, written)
    return written


def add_arguments(p):
    p.add_argument("--root", required=True, help="results root (suite/cell/seed-k dirs)")
    p.add_argument("--out", required=True, help="output directory for PNG and PDF files")
    p.add_argument("--lr", type=float, default=0.001, help="main learning rate (default 0.001)")
    p.add_argument("--compare-split", default="10,40",
                   help="sharing split L,E for Figs. 3-6 and the learning curves (default 10,40)")
    p.add_argument("--window", type=int, default=10, help="learning-curve moving average")
    p.add_argument("--suites", help="comma-separated suite names: only their runs (default: all)")


def run(a):
    try:
        R.check_root(a.root)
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
    p = argparse.ArgumentParser(prog="forage_report figures", description=__doc__.split("\n\n")[0])
    add_arguments(p)
    return run(p.parse_args(argv))
