#!/usr/bin/python3
"""The training budget (issue 15, beyond the paper): does the ranking of the approaches
change when they train longer?

    /usr/bin/python3 plots/budget.py --root results --out results/budget [--figure plots/out]

Reads the runs of the suite `budget` (suites/budget.toml: every approach at 400, 800 and
1,600 training episodes, 40 episodes per lifetime, 3 seeds) and, per approach and budget,
the evaluation wins (mean and bootstrap 95% CI over seeds) and the training CPU seconds.
Writes OUT.md (the table, the ranking by mean wins at each budget, and each approach's
difference from model sharing with its CI), OUT.csv (a row per approach and budget) and,
with --figure, wins against the budget per approach (budget.png and .pdf).
"""

import argparse
import csv
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import forage_results as R  # noqa: E402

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
        ci = R.mean_ci(w)
        ref = by.get(("sharing", budget))
        diff = (R.diff_ci(w, wins_of(ref)) if ref and approach != "sharing" else None)
        out.append({"approach": approach, "training_episodes": budget, "seeds": len(w),
                    "wins": ci, "diff": diff, "wins_mean": ci.est, "wins_lo": ci.lo,
                    "wins_hi": ci.hi,
                    "diff_vs_sharing": diff.est if diff else math.nan,
                    "diff_lo": diff.lo if diff else math.nan,
                    "diff_hi": diff.hi if diff else math.nan,
                    "train_cpu_s_mean": cpu_of(runs),
                    "cpu_models": sorted({str(r.manifest.get("cpu_model")) for r in runs}),
                    "eval_episodes": max(r.eval_episodes for r in runs)})
    for r in out:
        same = [o["wins_mean"] for o in out if o["training_episodes"] == r["training_episodes"]]
        r["rank"] = 1 + sum(1 for m in same if m > r["wins_mean"])
    order = {a: i for i, a in enumerate(R.APPROACH_ORDER)}
    return sorted(out, key=lambda r: (order.get(r["approach"], 99), r["training_episodes"]))


def rankings(rs):
    """[(budget, [approach, ...] by mean wins, most first)] for each budget."""
    out = []
    for b in sorted({r["training_episodes"] for r in rs}):
        here = sorted((r for r in rs if r["training_episodes"] == b),
                      key=lambda r: (-r["wins_mean"], r["approach"]))
        out.append((b, [r["approach"] for r in here]))
    return out


def ranking_changes(rs):
    """Whether the order by mean wins of the approaches that ran at every pair of budgets
    changes: [(budget a, budget b, order at a, order at b)] where it does."""
    ranks = rankings(rs)
    changes = []
    for (a, ra), (b, rb) in zip(ranks, ranks[1:]):
        common = [x for x in ra if x in rb]
        ob = [x for x in rb if x in common]
        if common != ob:
            changes.append((a, b, common, ob))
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
         "Evaluation wins of %d episodes (mean and bootstrap 95%% CI over seeds) of each "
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
    L += ["", "## Difference from model sharing (wins, CI of the difference of means)", "",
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
    L += ["", "## Ranking by mean wins", ""]
    for b, order in rankings(rs):
        L.append("- {:,} episodes: ".format(b) + " > ".join(
            R.APPROACH_SHORT.get(a, a) for a in order))
    ch = ranking_changes(rs)
    L.append("")
    if ch:
        for a, b, oa, ob in ch:
            L.append("The order of %s changes from {:,} to {:,} episodes (by mean; see the CIs "
                     "above for which differences are resolved)."
                     .format(a, b) % ", ".join(R.APPROACH_SHORT.get(x, x) for x in oa))
    else:
        L.append("The order by mean wins of the approaches run at consecutive budgets does "
                 "not change.")
    return "\n".join(L) + "\n"


def write_csv(path, rs):
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(CSV_FIELDS)
        for r in rs:
            w.writerow([R.csv_cell(r[k]) for k in CSV_FIELDS])


MARK = {"sharing": "o", "marl": "s", "centralised": "D", "shared-dqn": "^"}


def draw(rs, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    plt.rcParams.update({"font.size": 9, "axes.spines.top": False,
                         "axes.spines.right": False})
    fig, ax = plt.subplots(figsize=(6.0, 3.8))
    approaches = [a for a in R.APPROACH_ORDER if any(r["approach"] == a for r in rs)]
    budgets = sorted({r["training_episodes"] for r in rs})
    for i, a in enumerate(approaches):
        mine = [r for r in rs if r["approach"] == a]
        x = np.array([r["training_episodes"] for r in mine], dtype=float)
        x = x * (1.0 + 0.025 * (i - (len(approaches) - 1) / 2.0))  # dodge the error bars
        y = [r["wins"].est for r in mine]
        err = np.array([r["wins"].err() for r in mine]).T
        ax.errorbar(x, y, yerr=err, marker=MARK.get(a, "o"), capsize=3, linewidth=1.2,
                    markersize=5, label=R.APPROACH_LABEL.get(a, a))
    E = max(r["eval_episodes"] for r in rs)
    ax.axhline(E / 2.0, color="black", linestyle="--", linewidth=0.8)
    ax.set_xscale("log", base=2)
    ax.set_xticks(budgets)
    ax.set_xticklabels(["{:,}".format(b) for b in budgets])
    ax.minorticks_off()
    ax.set_xlabel("training episodes")
    ax.set_ylabel("evaluation wins of %d (mean, 95%% CI)" % E)
    ax.set_ylim(0, E)
    ax.set_title("The training budget (beyond the paper): wins against episodes trained")
    ax.grid(axis="y", color="0.85", linewidth=0.6)
    ax.legend(frameon=False, fontsize=8, loc="lower right")
    fig.tight_layout()
    written = []
    for ext in ("png", "pdf"):
        path = os.path.join(out, "budget." + ext)
        fig.savefig(path, dpi=130, **({"metadata": {"CreationDate": None}}
                                      if ext == "pdf" else {}))
        written.append(path)
    plt.close(fig)
    return written


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--root", required=True, help="results root (suite/cell/seed-k dirs)")
    p.add_argument("--out", required=True, help="OUT.md and OUT.csv are written")
    p.add_argument("--figure", help="directory for budget.png and budget.pdf")
    a = p.parse_args(argv)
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
    with open(written[0], "w") as f:
        f.write(report(rs))
    write_csv(written[1], rs)
    if a.figure:
        os.makedirs(a.figure, exist_ok=True)
        written += draw(rs, a.figure)
    for w in written:
        print(w)
    return 0


if __name__ == "__main__":
    sys.exit(main())
