"""A variant against a record: `python3 -m forage_report compare REF NEW`.

Cells are matched by name (the manifest's cell, whatever the suite), or as
``--against NEW_CELL=REF_CELL`` says (an external team, whose cell is its name, against a
forage cell of the record). For each cell both roots hold: the config keys whose values differ (seeds and output-only keys apart), then
the variant minus the record for the win rate, the team's collection per agent and the
team's Ra share, each a Welch t interval over the seeds of each side (stats.diff_ci).
Exploratory: no plan decided these comparisons, and the report says so. Writes OUT.md,
OUT.csv and OUT.png (the differences with their intervals, one panel per measure).
"""

import argparse
import json
import math
import os
import sys

import numpy as np

import forage_results as R

from . import celldata, render, stats

MEASURES = (("win_rate", "win rate (% of evaluation episodes)", 1),
            ("collection", "team's collection per agent per evaluation episode", 2),
            ("ra_share", "team's Ra share of training reward (%)", 1))
CSV_FIELDS = ["cell", "measure", "n_ref", "n_new", "ref_mean", "new_mean", "difference",
              "ci_lo", "ci_hi", "keys_that_differ"]


def ra_share(run):
    """The team's Ra share of its training reward, in percent (rewards.csv), or None."""
    shares = R.reward_shares(run)
    if not shares:
        return None
    vals = [v[2] for v in shares.values() if not math.isnan(v[2])]
    return 100.0 * float(np.mean(vals)) if vals else None


def measures(run):
    out = celldata.run_measures(run)
    share = ra_share(run)
    if share is not None:
        out["ra_share"] = share
    return out


def _flat(config):
    return {"%s.%s" % (t, k): v for t, table in config.items() if isinstance(table, dict)
            for k, v in table.items()}


# The tables an external run records: the world it was played in (its learner is its own).
EXTERNAL_TABLES = ("run", "env", "reward")


def differing_keys(ref_run, new_run):
    """["table.key: ref -> new"] of the configs' keys that differ, seeds and output-only
    keys apart (a key one side lacks shows as its default, '(absent)'); against an external
    run only the tables it records (EXTERNAL_TABLES)."""
    free = {"run.seeds"} | set(R.schema.SCHEMA.output_only_config_keys)
    a, b = _flat(ref_run.config), _flat(new_run.config)
    if new_run.external or ref_run.external:
        a, b = ({k: v for k, v in d.items() if k.split(".", 1)[0] in EXTERNAL_TABLES}
                for d in (a, b))
    out = []
    for k in sorted((set(a) | set(b)) - free):
        x, y = a.get(k, "(absent)"), b.get(k, "(absent)")
        if x != y and not (isinstance(x, (int, float)) and isinstance(y, (int, float))
                           and math.isclose(float(x), float(y), rel_tol=1e-12)):
            out.append("%s: %s -> %s" % (k, json.dumps(x), json.dumps(y)))
    return out


def by_cell(runs):
    out = {}
    for r in sorted(runs, key=lambda r: (r.manifest.get("cell", ""), r.seed)):
        out.setdefault(r.manifest.get("cell", ""), []).append(r)
    return out


def pairs(ref, new, against=None):
    """[(new cell, ref cell)]: the cells both hold by name, or the --against pairs."""
    if against:
        missing = [c for pair in against.items() for c, side in zip(pair, (new, ref))
                   if c not in side]
        if missing:
            raise R.ResultsError("--against names cells the roots do not hold: %s"
                                 % ", ".join(missing))
        return sorted(against.items())
    return [(c, c) for c in sorted(set(ref) & set(new))]


def compare(ref_runs, new_runs, against=None):
    """[row] per (cell pair, measure): the means, the difference and its interval."""
    ref, new = by_cell(ref_runs), by_cell(new_runs)
    rows = []
    for cell, ref_cell in pairs(ref, new, against):
        keys = differing_keys(ref[ref_cell][0], new[cell][0])
        if ref_cell != cell:
            keys = ["cell: %s -> %s" % (ref_cell, cell)] + keys
        m_ref = [measures(r) for r in ref[ref_cell]]
        m_new = [measures(r) for r in new[cell]]
        for name, _, _ in MEASURES:
            a = np.array([m[name] for m in m_new if name in m])
            b = np.array([m[name] for m in m_ref if name in m])
            if not len(a) or not len(b):
                continue
            rows.append({"cell": cell, "measure": name, "n_ref": len(b), "n_new": len(a),
                         "ref_mean": float(b.mean()), "new_mean": float(a.mean()),
                         "ci": stats.diff_ci(a, b), "keys": keys})
    return rows


def markdown(ref_root, new_root, rows, unmatched):
    out = ["# %s against %s" % (new_root, ref_root), "",
           "**Exploratory**: no plan fixed these comparisons before the data; the intervals "
           "are 95% Welch t intervals of variant minus record over each side's seeds, "
           "unadjusted for the number of cells and measures.", ""]
    keys = {}
    for r in rows:
        keys.setdefault(tuple(r["keys"]), []).append(r["cell"])
    out += ["## The keys that differ", ""]
    for k, cells in keys.items():
        cells = sorted(set(cells))
        out.append("- %s: %s" % (", ".join(cells), "; ".join(k) if k else "none (the same "
                                 "config: a rerun)"))
    out += ["", "## Variant minus record", ""]
    table = []
    for r in rows:
        digits = dict((m, d) for m, _, d in MEASURES)[r["measure"]]
        table.append([r["cell"], r["measure"], "%d / %d" % (r["n_ref"], r["n_new"]),
                      "%.*f" % (digits, r["ref_mean"]), "%.*f" % (digits, r["new_mean"]),
                      r["ci"].fmt(digits)])
    out.append(render.md_table(["cell", "measure", "seeds (record / variant)", "record",
                                "variant", "variant - record [95% CI]"], table))
    if unmatched:
        out += ["Cells only one side holds (not compared): " + ", ".join(sorted(unmatched)), ""]
    return "\n".join(out) + "\n"


def draw(rows, prefix):
    """One panel per measure: each cell's difference with its interval, n beside it."""
    import matplotlib.pyplot as plt
    render.style()
    present = [m for m in MEASURES if any(r["measure"] == m[0] for r in rows)]
    if not present:
        return []
    fig, axes = plt.subplots(1, len(present), figsize=(4.2 * len(present), 0.5 + 0.45 * max(
        3, len({r["cell"] for r in rows}))), squeeze=False)
    for ax, (name, label, _) in zip(axes[0], present):
        mine = [r for r in rows if r["measure"] == name]
        y = np.arange(len(mine))
        est = np.array([r["ci"].est for r in mine])
        lo = np.array([r["ci"].lo for r in mine])
        hi = np.array([r["ci"].hi for r in mine])
        ok = np.isfinite(lo) & np.isfinite(hi)
        ax.errorbar(est[ok], y[ok], xerr=[est[ok] - lo[ok], hi[ok] - est[ok]], fmt="o",
                    color="C0", capsize=3)
        ax.plot(est[~ok], y[~ok], "o", color="C7")
        ax.axvline(0, color="0.5", lw=0.8)
        ax.set_yticks(y)
        ax.set_yticklabels(["%s (n=%d/%d)" % (r["cell"], r["n_ref"], r["n_new"]) for r in mine])
        ax.set_xlabel("variant - record")
        ax.set_title(label, fontsize=9)
        ax.invert_yaxis()
    fig.suptitle("Variant minus record, 95% Welch t intervals (exploratory)", fontsize=10)
    return render.save(fig, prefix, tight=True)


def write(ref_root, new_root, out_prefix, against=None):
    ref_runs, _, _ = R.unique_runs(ref_root, need_eval=True)
    new_runs, _, _ = R.unique_runs(new_root, need_eval=True)
    if not new_runs:
        raise R.ResultsError("%s: no complete run to compare" % new_root)
    rows = compare(ref_runs, new_runs, against)
    cells_ref, cells_new = set(by_cell(ref_runs)), set(by_cell(new_runs))
    unmatched = set() if against else cells_ref ^ cells_new
    if not rows:
        raise R.ResultsError("%s and %s hold no cell in common (cells by name)" % (ref_root,
                                                                                   new_root))
    render.write_text(out_prefix + ".md", markdown(ref_root, new_root, rows, unmatched))
    render.write_csv(out_prefix + ".csv", CSV_FIELDS, [
        {"cell": r["cell"], "measure": r["measure"], "n_ref": r["n_ref"], "n_new": r["n_new"],
         "ref_mean": r["ref_mean"], "new_mean": r["new_mean"], "difference": r["ci"].est,
         "ci_lo": r["ci"].lo, "ci_hi": r["ci"].hi, "keys_that_differ": "; ".join(r["keys"])}
        for r in rows])
    return [out_prefix + ".md", out_prefix + ".csv"] + draw(rows, out_prefix)


def add_arguments(p):
    p.add_argument("reference", help="the record's results root (e.g. tests/golden/quick)")
    p.add_argument("new", help="the variant's results root")
    p.add_argument("--out", default=None, help="output prefix (default NEW/compare)")
    p.add_argument("--against", action="append", default=[], metavar="NEW_CELL=REF_CELL",
                   help="compare NEW's cell with the record's cell of another name (an "
                   "external team against a forage cell); repeat for more")


def parse_against(items):
    """{new cell: ref cell} from NEW_CELL=REF_CELL items; ValueError naming a bad one."""
    out = {}
    for item in items:
        new, sep, ref = item.partition("=")
        if not sep or not new or not ref:
            raise ValueError("--against %s: it is NEW_CELL=REF_CELL" % item)
        out[new] = ref
    return out


def run(a):
    R.check_root(a.reference)
    R.check_root(a.new)
    try:
        against = parse_against(a.against)
    except ValueError as e:
        print("forage_report compare: %s" % e, file=sys.stderr)
        return 2
    for w in write(a.reference, a.new, a.out or os.path.join(a.new, "compare"), against):
        print(w)
    return 0


def main(argv=None):
    p = argparse.ArgumentParser(prog="forage_report compare", description=__doc__.split("\n\n")[0])
    add_arguments(p)
    return run(p.parse_args(argv))
