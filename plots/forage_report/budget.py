"""The training budget (beyond the paper): does the ranking of the approaches
change when they train longer?

    python3 -m forage_report budget --root results --out results/budget [--figure plots/out]

Reads the runs of the suite `budget` (suites/budget.toml: every approach at 400, 800 and
1,600 training episodes, 40 episodes per lifetime, 3 seeds) and, per approach and budget,
the evaluation wins (mean over seeds with its 95% t interval, forage_report.stats; none
from fewer than 3 seeds) and the training CPU seconds; differences by Welch's t interval.
Writes OUT.md (the table, each approach's difference from model sharing with its CI,
the ranking by mean wins at each budget and the differences the seeds resolve, and
whether either changes between budgets), OUT.csv (a row per approach and budget) and,
with --figure, wins against the budget per approach (budget.png and .pdf).
"""

import argparse
import csv
import io
import math
import os
import sys

import numpy as np

import forage_results as R

from . import render
from . import stats as S

SUITE = "budget"
CSV_FIELDS = ("approach", "training_episodes", "seeds", "wins_mean", "wins_lo", "wins_hi",
              "diff_vs_sharing", "diff_lo", "diff_hi", "train_cpu_s_mean", "rank")


def budget_of(run):
    """Training episodes of a run: lifetimes x episodes per lifetime."""
    return int(run.lifetimes) * int(run.epl)


def cells(root):
    """{(approach, training episodes): [runs]} of the budget suite, each seed once."""
    runs, notes, _ = R.unique_runs(root, {SUITE}, need_eval=True)
    for n in notes:
        R.note(n)
    out = {}
    for r in runs:
        out.setdefault((r.approach, budget_of(r)), []).append(r)
    return out


def wins_of(runs):
    w = [R.eval_wins(r) for r in runs]
    return np.array([x[0] for x in w if x is not None], dtype=float)


def cpu_of(runs):
    c = [r.cost.get("train_cpu_s", math.nan) if r.cost else math.nan for r in runs]
    return float(np.nanmean(c)) if not all(math.isnan(x) for x in c) else math.nan


def rows(root):
    """A dict per (approach, budget), in approach order then budget: CSV_FIELDS plus the
    CIs `wins` and `diff`. rank: 1 for the most wins by mean at that budget (ties share)."""
    by = cells(root)
    out = []
    for (approach, budget), runs in by.items():
        w = wins_of(runs)
        ci = S.mean_ci(w, bounds=(0, max((r.eval_episodes for r in runs), default=0)))
        ref = by.get(("sharing", budget))
        diff = (S.diff_ci(w, wins_of(ref)) if ref and approach != "sharing" else None)
        out.append({"approach": approach, "training_episodes": budget, "seeds": len(w),
                    "wins": ci, "diff": diff, "wins_mean": ci.est, "wins_lo": ci.lo,
                    "wins_hi": ci.hi,
                    "diff_vs_sharing": diff.est if diff else math.nan,
                    "diff_lo": diff.lo if diff else math.nan,
                    "diff_hi": diff.hi if diff else math.nan,
                    "train_cpu_s_mean": cpu_of(runs),
                    "wins_values": w,
                    "cpu_models": sorted({str(r.manifest.get("cpu_model")) for r in runs}),
                    "eval_episodes": max(r.eval_episodes for r in runs)})
    for r in out:
        same = [o["wins_mean"] for o in out if o["training_episodes"] == r["training_episodes"]]
        r["rank"] = 1 + sum(1 for m in same
                            if m > r["wins_mean"] and not _tied(m, r["wins_mean"]))
    order = {a: i for i, a in enumerate(R.APPROACH_ORDER)}
    return sorted(out, key=lambda r: (order.get(r["approach"], 99), r["training_episodes"]))


def _tied(a, b):
    return math.isclose(a, b, rel_tol=0.0, abs_tol=1e-9)


def rankings(rs):
    """[(budget, tiers)] for each budget: the approaches by mean wins, most first, in tiers
    of equal means (a tie is no order)."""
    out = []
    for b in sorted({r["training_episodes"] for r in rs}):
        here = sorted((r for r in rs if r["training_episodes"] == b),
                      key=lambda r: (-r["wins_mean"], r["approach"]))
        tiers = []
        for r in here:
            if tiers and _tied(tiers[-1][1], r["wins_mean"]):
                tiers[-1][0].append(r["approach"])
            else:
                tiers.append(([r["approach"]], r["wins_mean"]))
        out.append((b, [t for t, _ in tiers]))
    return out


def _approaches(rs, budget=None):
    """The approaches of rs (at budget, when given) in R.APPROACH_ORDER, others after."""
    have = {r["approach"] for r in rs if budget is None or r["training_episodes"] == budget}
    return ([a for a in R.APPROACH_ORDER if a in have]
            + sorted(have - set(R.APPROACH_ORDER)))


def _consecutive(rs):
    """(budget a, budget b, approaches run at both) for each pair of consecutive budgets."""
    budgets = sorted({r["training_episodes"] for r in rs})
    at = {b: _approaches(rs, b) for b in budgets}
    return [(a, b, [x for x in at[a] if x in at[b]]) for a, b in zip(budgets, budgets[1:])]


def ranking_changes(rs):
    """[(budget a, budget b, [(x, y), ...])] for consecutive budgets where approaches run at
    both swap order by mean wins: x above y at a, y above x at b (a tie is not a swap)."""
    mean = {(r["approach"], r["training_episodes"]): r["wins_mean"] for r in rs}
    changes = []
    for a, b, common in _consecutive(rs):
        swaps = [(x, y) for x in common for y in common
                 if mean[x, a] > mean[y, a] and not _tied(mean[x, a], mean[y, a])
                 and mean[y, b] > mean[x, b] and not _tied(mean[x, b], mean[y, b])]
        if swaps:
            changes.append((a, b, swaps))
    return changes


def resolved(rs):
    """[(budget, [(x, y, ci), ...])] for each budget: the pairs whose difference of mean
    wins x - y (Welch's 95% t interval over seeds) lies above 0, in approach order."""
    cell = {(r["approach"], r["training_episodes"]): r for r in rs}
    budgets = sorted({r["training_episodes"] for r in rs})
    out = []
    for b in budgets:
        here = _approaches(rs, b)
        pairs = []
        for x in here:
            for y in here:
                if x == y:
                    continue
                ci = S.diff_ci(cell[x, b]["wins_values"], cell[y, b]["wins_values"])
                if ci.defined() and ci.lo > 0:
                    pairs.append((x, y, ci))
        out.append((b, pairs))
    return out


def resolved_changes(rs, res=None):
    """[(budget a, budget b, lost, gained, reversed)] for consecutive budgets whose resolved
    differences among the approaches run at both differ: (x, y) pairs resolved x > y at a
    only, at b only, and resolved x > y at a but y > x at b. res: resolved(rs), if at hand."""
    res = {b: {(x, y) for x, y, _ in pairs} for b, pairs in (res or resolved(rs))}
    changes = []
    for a, b, common in _consecutive(rs):
        ra = {p for p in res[a] if p[0] in common and p[1] in common}
        rb = {p for p in res[b] if p[0] in common and p[1] in common}
        rev = sorted(p for p in ra if (p[1], p[0]) in rb)
        lost = sorted(p for p in ra - rb if p not in rev)
        gained = sorted(p for p in rb - ra if (p[1], p[0]) not in ra)
        if lost or gained or rev:
            changes.append((a, b, lost, gained, rev))
    return changes


def max_seeds(rs):
    return max(r["seeds"] for r in rs)


def incomplete(rs):
    """[(approach, budget, seeds)] of the cells with fewer seeds than the fullest cell: a
    run still to come (every cell of the suite has the same seeds)."""
    n = max_seeds(rs)
    return [(r["approach"], r["training_episodes"], r["seeds"]) for r in rs if r["seeds"] < n]


def _fmt(ci, digits=1):
    return ci.fmt(digits) if ci is not None else "-"


def report(rs):
    budgets = sorted({r["training_episodes"] for r in rs})
    approaches = [a for a in R.APPROACH_ORDER if any(r["approach"] == a for r in rs)]
    cell = {(r["approach"], r["training_episodes"]): r for r in rs}
    E = max(r["eval_episodes"] for r in rs)
    short = incomplete(rs)
    n_max, short_cells = max_seeds(rs), {(a, b) for a, b, _ in short}
    L = ["# The training budget (beyond the paper)", "",
         "Evaluation wins of %d episodes (mean over seeds and its 95%% t interval) of each "
         "approach after %s training episodes (40 per lifetime for model sharing); "
         "`-` where no run of the cell is complete. Suite `budget`, suites/budget.toml."
         % (E, ", ".join("{:,}".format(b) for b in budgets)), ""]
    if short:
        L += ["**Incomplete:** %s have fewer seeds than the %d of the fullest cell (`make "
              "budget` resumes them); the rankings that involve them are provisional."
              % (", ".join("%s at %s (%d of %d)" % (R.APPROACH_SHORT.get(a, a),
                                                     "{:,}".format(b), n, n_max)
                           for a, b, n in short), n_max), ""]
    L += ["| approach | " + " | ".join("{:,} episodes".format(b) for b in budgets) + " |",
          "|---|" + "---|" * len(budgets)]
    for a in approaches:
        L.append("| %s | " % R.APPROACH_SHORT.get(a, a) + " | ".join(
            "%s (%d seeds%s)" % (_fmt(cell[(a, b)]["wins"]), cell[(a, b)]["seeds"],
                                 ", incomplete" if (a, b) in short_cells else "")
            if (a, b) in cell else "-" for b in budgets) + " |")
    L += ["", "## Difference from model sharing (wins, Welch's t interval of the difference "
          "of means)", "",
          "| approach | " + " | ".join("{:,}".format(b) for b in budgets) + " |",
          "|---|" + "---|" * len(budgets)]
    for a in approaches:
        if a == "sharing":
            continue
        L.append("| %s - sharing | " % R.APPROACH_SHORT.get(a, a) + " | ".join(
            _fmt(cell[(a, b)]["diff"]) if (a, b) in cell else "-" for b in budgets) + " |")
    L += ["", "## Training CPU seconds per run (mean over seeds)", "",
          "| approach | " + " | ".join("{:,}".format(b) for b in budgets) + " |",
          "|---|" + "---|" * len(budgets)]
    for a in approaches:
        L.append("| %s | " % R.APPROACH_SHORT.get(a, a) + " | ".join(
            "{:,.0f}".format(cell[(a, b)]["train_cpu_s_mean"])
            if (a, b) in cell and not math.isnan(cell[(a, b)]["train_cpu_s_mean"]) else "-"
            for b in budgets) + " |")
    models = {b: sorted({m for r in rs if r["training_episodes"] == b for m in r["cpu_models"]})
              for b in budgets}
    if len({m for ms in models.values() for m in ms}) > 1:
        L += ["", "The runs ran on more than one CPU (manifest cpu_model): %s. CPU seconds "
              "depend on it: compare them within a budget run on one CPU, not across CPUs."
              % "; ".join("{:,}: ".format(b) + ", ".join(ms) for b, ms in models.items())]
    S = lambda a: R.APPROACH_SHORT.get(a, a)  # noqa: E731
    L += ["", "## Ranking by mean wins", ""]
    for b, tiers in rankings(rs):
        L.append("- {:,} episodes: ".format(b) + " > ".join(
            " = ".join(S(a) for a in t) for t in tiers))
    ch = ranking_changes(rs)
    L.append("")
    if ch:
        for a, b, swaps in ch:
            L.append("By mean, %s swap from {:,} to {:,} episodes.".format(a, b) % "; ".join(
                "%s and %s" % (S(x), S(y)) for x, y in swaps))
    else:
        L.append("By mean, no pair swaps order between consecutive budgets (among the "
                 "approaches run at both).")
    L += ["", "## Resolved differences (the 95% CI of the difference of mean wins excludes 0)",
          "", "Welch's t intervals from %d seeds a cell, one per pair with no correction "
          "for the number of pairs: read these as the differences the seeds resolve, not as "
          "tests." % n_max, ""]
    res = resolved(rs)
    for b, pairs in res:
        L.append("- {:,} episodes: ".format(b) + ("; ".join(
            "%s > %s %s" % (S(x), S(y), ci.fmt(1)) for x, y, ci in pairs) or "none"))
    rc = resolved_changes(rs, res)
    L.append("")
    if rc:
        for a, b, lost, gained, rev in rc:
            parts = ["%s > %s at {:,} and %s > %s at {:,}".format(a, b)
                     % (S(x), S(y), S(y), S(x)) for x, y in rev]
            parts += ["%s > %s is resolved at {:,} and not at {:,}".format(a, b)
                      % (S(x), S(y)) for x, y in lost]
            parts += ["%s > %s is resolved at {:,} and not at {:,}".format(b, a)
                      % (S(x), S(y)) for x, y in gained]
            L.append("From {:,} to {:,} episodes: ".format(a, b) + "; ".join(parts) + ".")
    else:
        L.append("Between consecutive budgets, among the approaches run at both, no resolved "
                 "difference appears, disappears or reverses.")
    return "\n".join(L) + "\n"


def write_csv(path, rs):
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_FIELDS)
    for r in rs:
        w.writerow([R.csv_cell(r[k]) for k in CSV_FIELDS])
    render.write_text(path, buf.getvalue())


def draw(rs, out):
    """budget.png and .pdf in out: wins against the training budget per approach, each
    approach's seeds in the legend; returns the paths written."""
    plt = render.pyplot()
    fig, ax = plt.subplots(figsize=(7.0, 4.4))
    approaches = _approaches(rs)
    budgets = sorted({r["training_episodes"] for r in rs})
    for i, a in enumerate(approaches):
        mine = [r for r in rs if r["approach"] == a]
        x = np.array([r["training_episodes"] for r in mine], dtype=float)
        x = x * (1.0 + 0.025 * (i - (len(approaches) - 1) / 2.0))  # dodge the error bars
        c = render.APPROACH_COLOUR[a]
        ax.plot(x, [r["wins"].est for r in mine], color=c, linewidth=1.2, zorder=3,
                marker=render.APPROACH_MARKER[a], markersize=5, markerfacecolor="white",
                label="%s (%s)" % (R.APPROACH_LABEL.get(a, a).replace("\n", " "),
                                   render.seeds([r["seeds"] for r in mine])))
        render.ci_bars(ax, x, [r["wins"] for r in mine], ecolor=c)
    E = max(r["eval_episodes"] for r in rs)
    ax.axhline(E / 2.0, color="black", linestyle="--", linewidth=0.8,
               label="half the episodes won")
    ax.set_xscale("log", base=2)
    ax.set_xticks(budgets)
    ax.set_xticklabels(["{:,}".format(b) for b in budgets])
    ax.minorticks_off()
    ax.set_xlabel("training episodes")
    ax.set_ylabel("evaluation wins of %d (mean over seeds, 95%% t CI)" % E)
    his = [r["wins"].hi for r in rs if r["wins"].defined()]
    los = [r["wins"].lo for r in rs if r["wins"].defined()]
    ax.set_ylim(min([0.0] + los) - 0.5, max([float(E)] + his) + 1.0)  # t intervals may pass 0..E
    if his and max(his) > E:
        ax.axhline(E, color="0.5", linestyle=":", linewidth=0.8,
                   label="all %d episodes (a t interval may pass it)" % E)
    ax.set_title("The training budget (beyond the paper): wins against episodes trained\n"
                 "n = seeds per approach in the legend; no bar where a cell has too few seeds")
    ax.grid(axis="y", **render.GRID)
    ax.legend(loc="lower right", fontsize=7.5)
    fig.tight_layout()
    return render.save(fig, os.path.join(out, "budget"))


def add_arguments(p):
    p.add_argument("--root", required=True, help="results root (suite/cell/seed-k dirs)")
    p.add_argument("--out", required=True, help="OUT.md and OUT.csv are written")
    p.add_argument("--figure", help="directory for budget.png and budget.pdf")


def run(a):
    try:
        R.check_root(a.root)
        rs = rows(a.root)
        if not rs:
            raise R.ResultsError("results root %s has no complete runs of suite %s"
                                 % (a.root, SUITE))
    except R.ResultsError as e:
        print("error: %s" % e, file=sys.stderr)
        return 1
    written = [a.out + ".md", a.out + ".csv"]
    render.write_text(written[0], report(rs))
    write_csv(written[1], rs)
    if a.figure:
        written += draw(rs, a.figure)
    for w in written:
        print(w)
    return 0


def main(argv=None):
    p = argparse.ArgumentParser(prog="forage_report budget", description=__doc__.split("\n\n")[0])
    add_arguments(p)
    return run(p.parse_args(argv))
