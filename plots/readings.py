#!/usr/bin/python3
"""The readings audit (issue 14): which reading of the paper's open points makes its
claims hold.

    /usr/bin/python3 plots/readings.py --root results --out results/readings [--figure plots/out]

Reads the runs of the suites `readings` (suites/readings/sharing.toml: each reading alone
against SPEC's defaults, model sharing 10 x 40) and `readings-optimizer`
(suites/readings/optimizer.toml: the three approaches at the paper's learning rate with
each optimiser), grouped by their manifests' suite and cell. For each reading it
evaluates, with plots/claims.py's own rules, the claims the reading can change: a (model
sharing wins more than half and out-collects the adversaries, at 10 x 40) and c (an
explorer emerges) for every reading; d1-d3, e1 and e2 where every approach ran under it.
Writes OUT.md (a row per reading, a column per claim: verdict, measured value and CI, the
explorer index and wins), OUT.csv (a row per reading and claim) and, with --figure, the
readings x claims grid coloured by verdict (readings.png and .pdf).
"""

import argparse
import csv
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import claims as C  # noqa: E402
import forage_results as R  # noqa: E402
import roles  # noqa: E402

SUITES = ("readings", "readings-optimizer")
COMBINED = "combined"  # the cell of every reading that moved a claim toward the paper
SPLIT = (10, 40)
COLUMNS = ("a", "c", "d1", "d2", "d3", "e1", "e2")
# The keys a reading may change, with SPEC's value: what a row says it changed.
READING_KEYS = {
    ("epsilon", "schedule"): "multiplicative", ("mutation", "mode"): "absolute",
    ("mutation", "probability"): 1.0, ("mutation", "lineage"): "fresh",
    ("env", "move_order"): "simultaneous", ("reward", "shaping"): "on_collect",
    ("dqn", "optimizer"): "adam", ("dqn", "learning_rate"): 0.001,
}


def changed(run):
    """'table.key = value' for every audit key of the run away from SPEC's value (keys a
    manifest leaves out hold their default)."""
    out = []
    for (table, key), spec in READING_KEYS.items():
        v = run.config.get(table, {}).get(key, spec)
        if v != spec and not (isinstance(v, float) and isinstance(spec, float)
                              and math.isclose(v, spec)):
            out.append("%s.%s = %s" % (table, key, v))
    return ", ".join(out) or "SPEC's defaults"


def readings(root):
    """[(name, description, Results)]: one per reading, the sharing suite's cells first;
    the optimiser suite gives one reading per optimiser (its three approaches together)."""
    runs, notes = R.complete_runs(root, need_config=True)
    for n in notes:
        R.note(n)
    by = {}
    for r in runs:
        suite = r.manifest.get("suite")
        if suite not in SUITES:
            continue
        why = R.eval_problem(r)
        if why:
            R.note("dropped %s: %s" % (r.path, why))
            continue
        if suite == "readings":
            name = r.manifest.get("cell")
        else:
            name = "lr 0.01, " + str(r.config.get("dqn", {}).get("optimizer", "adam"))
        # spec first, the combined cell last, the other readings by name between.
        order = 0 if name == "spec" else 2 if name == COMBINED else 1
        by.setdefault((SUITES.index(suite), order, name), []).append(r)
    out = []
    for (_, _, name), rs in sorted(by.items()):
        # Each seed once per reading; a reading that is another's config again (the combined
        # cell when one reading alone moved) keeps its own row.
        rs = R.dedupe(rs)
        sharing = [r for r in rs if r.approach == "sharing"]
        out.append((name, changed(sharing[0] if sharing else rs[0]), R.Results(root, rs)))
    return out


def explorer_index(res, lr):
    """The evaluation explorer index (roles.csv, plots/roles.py) of model sharing, over seeds."""
    runs = res.get("sharing", lr, SPLIT) or []
    idx = [roles.run_index(r.path).get("eval") for r in runs]
    idx = [x["explorer_index_pts"] for x in idx if x]
    return R.mean_ci(np.array(idx, dtype=float)) if idx else None


def audit(root):
    """Rows: one dict per reading with its claims' rows by column."""
    rows = []
    for name, what, res in readings(root):
        lrs = sorted({k.lr for k in res.groups})
        lr = lrs[0]
        got = {}
        for r in C.claims_a(res, lr) + C.claims_c(res, lr, SPLIT):
            if r["id"] in ("a", "c"):
                got[r["id"]] = r
        approaches = {k.approach for k in res.groups}
        if set(R.PAPER_APPROACHES) <= approaches:
            for r in C.claims_d(res, lr, SPLIT) + C.claims_e(res, lr, SPLIT):
                got[r["id"]] = r
        sharing = res.get("sharing", lr, SPLIT) or []
        wins = R.mean_ci(C.wins(sharing)) if sharing else None
        rows.append({"reading": name, "changes": what, "lr": lr, "n": len(sharing),
                     "wins": wins, "explorer": explorer_index(res, lr), "claims": got,
                     # Per seed, for the differences from SPEC's row (toward_paper).
                     "wins_seeds": C.wins(sharing) if sharing else np.array([]),
                     "margin_seeds": C.margin(sharing) if sharing else np.array([]),
                     "gaps_seeds": np.array([g[0] for g in C.explorer_gaps(sharing)])})
    return rows


def fmt_ci(ci, digits=1):
    return "—" if ci is None else ci.fmt(digits)


def moved_up(values, spec_values):
    """Whether mean(values) - mean(spec_values) has a 95% CI wholly above 0: a move the
    seeds resolve, not a difference of means that noise alone gives half the readings."""
    if len(values) < 2 or len(spec_values) < 2:
        return False
    d = R.diff_ci(np.asarray(values, dtype=float), np.asarray(spec_values, dtype=float))
    return d.defined() and d.lo > 0


def toward_paper(rows):
    """The readings that moved a claim toward the paper against the SPEC row: a's collection
    margin (team - adversary per agent), c's gap G or model sharing's wins higher, with the
    CI of the difference of means above 0 (the combined cell takes them all). Not a's
    verdict: with 3 seeds SPEC's own a is not significant (one seed at 25 wins), so every
    reading with a narrower interval "improved" it, noise and all."""
    spec = next((r for r in rows if r["reading"] == "spec"), None)
    if spec is None:
        return []
    out = []
    for r in rows:
        if r is spec or r["lr"] != spec["lr"] or r["reading"] == COMBINED:
            continue
        better = []
        if moved_up(r["margin_seeds"], spec["margin_seeds"]):
            better.append("a")
        if moved_up(r["gaps_seeds"], spec["gaps_seeds"]):
            better.append("c")
        if moved_up(r["wins_seeds"], spec["wins_seeds"]):
            better.append("wins")
        if better:
            out.append((r["reading"], better))
    return out


def write_md(rows, path):
    L = ["# The readings audit", "",
         "Made by `make readings` (plots/readings.py) from the runs of `suites/readings/`. "
         "Each row is one reading of an open point of the paper, alone against SPEC's "
         "defaults (model sharing at 10 x 40, 3 seeds), or, for the optimiser, every "
         "approach at the paper's learning rate 0.01. Each cell is the claim's verdict by "
         "plots/claims.py's rule, with its measured value and 95% CI over seeds; — where the "
         "reading was not run for every approach (d, e) or has no value.", "",
         "| reading | changes | seeds | sharing wins of 50 | explorer index (pts) | "
         + " | ".join(COLUMNS) + " |",
         "|---|---|---|---|---|" + "---|" * len(COLUMNS)]
    for r in rows:
        cells = []
        for cid in COLUMNS:
            c = r["claims"].get(cid)
            cells.append("—" if c is None else "**%s**: %s" % (c["verdict"], C.md_escape(
                c["measured"])))
        L.append("| %s | %s | %d | %s | %s | %s |" % (
            r["reading"], r["changes"], r["n"], fmt_ci(r["wins"]), fmt_ci(r["explorer"]),
            " | ".join(cells)))
    L += ["", "## Rules", ""]
    for cid in COLUMNS:
        L.append("- **%s** (paper: %s) %s" % (cid, C.PAPER[cid], C.RULES[cid]))
    moved = toward_paper(rows)
    L += ["", "## Toward the paper", "",
          "Readings whose collection margin (claim a: team - adversary resources per agent), "
          "explorer gap G (claim c) or model sharing's wins are above SPEC's row with the 95% "
          "CI of the difference of means above 0 (the combined reading takes every one of "
          "them): "
          + ("; ".join("%s (%s)" % (n, ", ".join(b)) for n, b in moved) if moved else "none.")]
    with open(path, "w") as f:
        f.write("\n".join(L) + "\n")


def write_csv(rows, path):
    fields = ["reading", "changes", "lr", "claim", "verdict", "estimate", "ci_lo", "ci_hi",
              "n_seeds", "measured"]
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, lineterminator="\n")
        w.writeheader()
        for r in rows:
            for cid in COLUMNS:
                c = r["claims"].get(cid)
                if c is None:
                    continue
                w.writerow({"reading": r["reading"], "changes": r["changes"], "lr": r["lr"],
                            "claim": cid, "verdict": c["verdict"],
                            "estimate": C.fmt_num(c["estimate"], 4),
                            "ci_lo": C.fmt_num(c["ci_lo"], 4), "ci_hi": C.fmt_num(c["ci_hi"], 4),
                            "n_seeds": c["n_seeds"], "measured": c["measured"]})


COLOURS = {C.HOLDS: "#7fbf7f", C.FAILS: "#e08080", C.NS: "#d9d9d9", C.NODATA: "#ffffff"}


def figure(rows, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch
    fig, ax = plt.subplots(figsize=(1.3 * len(COLUMNS) + 3, 0.45 * len(rows) + 1.6))
    for i, r in enumerate(rows):
        for j, cid in enumerate(COLUMNS):
            c = r["claims"].get(cid)
            v = c["verdict"] if c else C.NODATA
            ax.add_patch(plt.Rectangle((j, i), 1, 1, facecolor=COLOURS[v], edgecolor="white"))
            if c and c["estimate"] is not None and not math.isnan(c["estimate"]):
                ax.text(j + 0.5, i + 0.5, "%.2g" % c["estimate"], ha="center", va="center",
                        fontsize=7)
    ax.set_xlim(0, len(COLUMNS))
    ax.set_ylim(len(rows), 0)
    ax.set_xticks(np.arange(len(COLUMNS)) + 0.5)
    ax.set_xticklabels(COLUMNS)
    ax.set_yticks(np.arange(len(rows)) + 0.5)
    ax.set_yticklabels([r["reading"] for r in rows], fontsize=8)
    ax.set_title("Readings audit: each claim's verdict per reading (labels: estimate)", fontsize=9)
    ax.legend(handles=[Patch(facecolor=COLOURS[v], edgecolor="grey", label=v) for v in COLOURS],
              loc="upper center", bbox_to_anchor=(0.5, -0.06), ncol=4, fontsize=7, frameon=False)
    fig.tight_layout()
    os.makedirs(out, exist_ok=True)
    for ext in ("png", "pdf"):
        fig.savefig(os.path.join(out, "readings." + ext), dpi=130,
                    **({"metadata": {"CreationDate": None}} if ext == "pdf" else {}))
    plt.close(fig)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--root", default="results")
    p.add_argument("--out", default="results/readings", help="writes OUT.md and OUT.csv")
    p.add_argument("--figure", help="a directory for readings.png and .pdf")
    a = p.parse_args(argv)
    rows = audit(a.root)
    if not rows:
        R.note("no runs of the suites %s under %s" % (", ".join(SUITES), a.root))
        return 1
    write_md(rows, a.out + ".md")
    write_csv(rows, a.out + ".csv")
    if a.figure:
        figure(rows, a.figure)
    print("wrote %s.md and %s.csv (%d readings)" % (a.out, a.out, len(rows)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
