"""The readings audit (exploratory): which reading of the paper's open points moves its
claims.

Reads the runs of the suites `readings` (suites/readings/sharing.toml: each reading alone
against SPEC's defaults, model sharing 10 x 40, 3 seeds) and `readings-optimizer`
(suites/readings/optimizer.toml: the three approaches at the paper's learning rate with
each optimiser), grouped by their manifests' suite and cell. Each reading is decided by
the plan's own claims (forage_report.claims) that it can change, Holm over the claims of
that reading: a at 10 x 40 (its 10 x 40 parts) and c for every reading; d1-d3, e1 and e2
where every approach ran under it. Writes OUT.md, OUT.csv and, with --figure, the readings
x claims grid coloured by verdict (readings.png and .pdf)."""

import dataclasses
import math
import os

import numpy as np

import forage_results as R

from . import celldata, claims, render, report, stats
from . import plan as planmod

SUITES = ("readings", "readings-optimizer")
COMBINED = "combined"  # the cell of every reading that moved a claim toward the paper
COLUMNS = ("a", "c", "d1", "d2", "d3", "e1", "e2")
# The keys a reading may change, with SPEC's value: what a row says it changed.
READING_KEYS = {
    ("epsilon", "schedule"): "multiplicative", ("mutation", "mode"): "absolute",
    ("mutation", "probability"): 1.0, ("mutation", "lineage"): "fresh",
    ("env", "move_order"): "simultaneous", ("reward", "shaping"): "on_collect",
    ("dqn", "optimizer"): "adam", ("dqn", "learning_rate"): 0.001,
}


def changed(run):
    """'table.key = value' for every audit key of the run away from SPEC's value."""
    out = []
    for (table, key), spec in READING_KEYS.items():
        v = run.config.get(table, {}).get(key, spec)
        if v != spec and not (isinstance(v, float) and isinstance(spec, float)
                              and math.isclose(v, spec)):
            out.append("%s.%s = %s" % (table, key, v))
    return ", ".join(out) or "SPEC's defaults"


def readings(root):
    """[(name, description, runs)]: one per reading, the sharing suite's cells first; the
    optimiser suite gives one reading per optimiser (its three approaches together)."""
    runs, notes = R.complete_runs(root, need_config=True)
    for n in notes:
        R.note(n)
    by = {}
    for r in runs:
        suite = r.manifest.get("suite")
        if suite not in SUITES:
            continue
        if r.external:  # a team trained outside forage: no reading of the paper's
            R.note("%s: an external run (%s), in no reading" % (r.path, r.approach))
            continue
        why = R.eval_problem(r)
        if why:
            R.note("dropped %s: %s" % (r.path, why))
            continue
        if suite == "readings":
            name = r.manifest.get("cell")
        else:
            name = "lr 0.01, " + str(r.config.get("dqn", {}).get("optimizer", "adam"))
        order = 0 if name == "spec" else 2 if name == COMBINED else 1
        by.setdefault((SUITES.index(suite), order, name), []).append(r)
    out = []
    for (_, _, name), rs in sorted(by.items()):
        rs = R.dedupe(rs)
        sharing = [r for r in rs if r.approach == "sharing"]
        out.append((name, changed(sharing[0] if sharing else rs[0]), rs))
    return out


def reading_claims(plan):
    """The plan's claims a reading can move: a reduced to its 10 x 40 parts, and c, d1-d3,
    e1, e2 as the plan states them."""
    by_id = {c.id: c for c in plan.family("primary")}
    a = by_id["a"]
    a10 = dataclasses.replace(a, parts=[p for p in a.parts if p.cells == ("sharing-10x40",)])
    return [a10] + [by_id[i] for i in COLUMNS[1:]]


def decide(plan, runs, lr):
    """{claim id: ClaimResult} of one reading (Holm over the claims it tests)."""
    data, _ = celldata.gather(plan, runs, lr, step="cpu")
    for name in ("timing-sharing", "timing-marl", "timing-centralised"):
        cell = "sharing-10x40" if name == "timing-sharing" else name[len("timing-"):]
        if cell in data:
            data[name] = {"step_ms": data[cell]["step_ms"]}
    results = claims.evaluate_family(reading_claims(plan), data, 1 - plan.level)
    return {r.claim.id: r for r in results}, data


def audit(root, plan):
    rows = []
    for name, what, runs in readings(root):
        lr = sorted({r.lr for r in runs})[0]
        got, data = decide(plan, runs, lr)
        s = data.get("sharing-10x40", {})
        wins = s.get("win_rate", np.array([]))
        gaps = s.get("explorer_gap", np.array([]))
        rows.append({"reading": name, "changes": what, "lr": lr, "n": len(wins),
                     "wins": stats.mean_ci(wins, bounds=(0, 100)), "gap": stats.mean_ci(gaps), "claims": got,
                     "seeds": s})
    return rows


def toward_paper(rows):
    """The readings whose lead (claim a), explorer gap G (claim c) or win rate is above
    SPEC's row with a Welch 95% interval of the difference wholly above 0."""
    spec = next((r for r in rows if r["reading"] == "spec"), None)
    if spec is None:
        return []
    out = []
    for r in rows:
        if r is spec or r["lr"] != spec["lr"] or r["reading"] == COMBINED:
            continue
        better = [label for m, label in (("lead", "a"), ("explorer_gap", "c"), ("win_rate", "wins"))
                  if _up(r["seeds"].get(m), spec["seeds"].get(m))]
        if better:
            out.append((r["reading"], better))
    return out


def _up(x, y):
    if x is None or y is None:
        return False
    d = stats.diff_ci(x, y)
    return d.defined() and d.lo > 0


def write_md(rows, path, plan):
    L = ["# The readings audit (exploratory)", "",
         "Made by `make readings` (`python3 -m forage_report readings`) from the runs of "
         "`suites/readings/`. Each row is one reading of an open point of the paper, alone "
         "against SPEC's defaults (model sharing at 10 x 40, 3 seeds), or, for the "
         "optimiser, every approach at the paper's learning rate 0.01. Each cell is the "
         "claim's verdict by the plan's rule (%s; claim a on its 10 x 40 parts only), Holm "
         "over the claims of the row, with its measured value and 95%% interval; — where the "
         "reading was not run for every approach. **Exploratory**: about 40 verdicts from 3 "
         "seeds each, chosen to probe the paper, none planned." % plan.path, "",
         "| reading | changes | seeds | sharing win rate % | explorer gap G (points) | "
         + " | ".join(COLUMNS) + " |",
         "|---|---|---|---|---|" + "---|" * len(COLUMNS)]
    for r in rows:
        cells = []
        for cid in COLUMNS:
            c = r["claims"].get(cid)
            cells.append("—" if c is None or c.verdict == claims.NO_DATA else
                         "**%s**: %s" % (c.verdict, render.md_escape(report.measured(c))))
        L.append("| %s | %s | %d | %s | %s | %s |" % (
            r["reading"], r["changes"], r["n"], r["wins"].fmt(1), r["gap"].fmt(2),
            " | ".join(cells)))
    moved = toward_paper(rows)
    L += ["", "## Toward the paper", "",
          "Readings whose lead over the adversaries (claim a), explorer gap G (claim c) or "
          "model sharing's win rate is above SPEC's row with the Welch 95% interval of the "
          "difference above 0: "
          + ("; ".join("%s (%s)" % (n, ", ".join(b)) for n, b in moved) if moved else "none.")]
    render.write_text(path, "\n".join(L) + "\n")


CSV_FIELDS = ["reading", "changes", "lr", "claim", "verdict", "n_seeds", "p_holds_holm",
              "p_fails_holm", "measured"]


def write_csv(rows, path):
    out = []
    for r in rows:
        for cid in COLUMNS:
            c = r["claims"].get(cid)
            if c is None or c.verdict == claims.NO_DATA:
                continue
            out.append({"reading": r["reading"], "changes": r["changes"], "lr": r["lr"],
                        "claim": cid, "verdict": c.verdict, "n_seeds": c.seeds,
                        "p_holds_holm": c.adj_holds, "p_fails_holm": c.adj_fails,
                        "measured": report.measured(c)})
    render.write_csv(path, CSV_FIELDS, out)


COLOURS = {claims.HOLDS: "#7fbf7f", claims.BOTH: "#b5d99c", claims.FAILS: "#e08080",
           claims.UNDECIDED: "#d9d9d9", claims.TOO_FEW: "#f2f2f2", claims.NO_SPREAD: "#f2f2f2",
           claims.NO_DATA: "#ffffff"}


def figure(rows, out):
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch
    from . import render as rd
    rd.style()
    fig, ax = plt.subplots(figsize=(0.55 * len(COLUMNS) + 1.0, 0.24 * len(rows) + 0.9))
    for i, r in enumerate(rows):
        for j, cid in enumerate(COLUMNS):
            c = r["claims"].get(cid)
            v = c.verdict if c else claims.NO_DATA
            ax.add_patch(plt.Rectangle((j, i), 1, 1, facecolor=COLOURS[v],
                                       edgecolor="0.8" if v == claims.NO_DATA else "white",
                                       hatch="///" if v == claims.NO_DATA else None))
    ax.set_xlim(0, len(COLUMNS))
    ax.set_ylim(len(rows), 0)
    ax.set_xticks(np.arange(len(COLUMNS)) + 0.5)
    ax.set_xticklabels(COLUMNS)
    ax.xaxis.tick_top()
    ax.set_yticks(np.arange(len(rows)) + 0.5)
    ax.set_yticklabels(["%s (n = %d)" % (r["reading"], r["n"]) for r in rows], fontsize=7)
    ax.tick_params(length=0)
    used = [v for v in COLOURS if any((r["claims"].get(c).verdict if r["claims"].get(c)
                                        else claims.NO_DATA) == v for r in rows for c in COLUMNS)]
    label = {claims.NO_DATA: "not run for every approach"}
    ax.legend(handles=[Patch(facecolor=COLOURS[v], edgecolor="grey", label=label.get(v, v),
                             hatch="///" if v == claims.NO_DATA else None) for v in used],
              loc="upper center", bbox_to_anchor=(0.5, 0.0), ncol=2, fontsize=6.5, frameon=False)
    ax.set_title("Readings audit (exploratory): each claim's verdict per reading", fontsize=8,
                 pad=18)
    for side in ("top", "right", "bottom", "left"):
        ax.spines[side].set_visible(False)
    rd.save(fig, os.path.join(out, "readings"), tight=True, dpi=160)


def add_arguments(p):
    p.add_argument("--root", default="results")
    p.add_argument("--out", default="results/readings", help="writes OUT.md and OUT.csv")
    p.add_argument("--figure", help="a directory for readings.png and .pdf")
    p.add_argument("--plan", default="suites/confirmatory/plan.toml")


def run(args):
    plan = planmod.load(args.plan)
    rows = audit(args.root, plan)
    if not rows:
        R.note("no runs of the suites %s under %s" % (", ".join(SUITES), args.root))
        return 1
    write_md(rows, args.out + ".md", plan)
    write_csv(rows, args.out + ".csv")
    if args.figure:
        figure(rows, args.figure)
    print("wrote %s.md and %s.csv (%d readings)" % (args.out, args.out, len(rows)))
    return 0
