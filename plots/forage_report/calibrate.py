"""The cost model's calibration: what runs measured against its floor, per CPU model and
approach, for training and for evaluation (bench/calibration.json, which `forage list`
and the end of `forage run` read), and how well it predicts (OUT.md).

    python3 -m forage_report calibrate --root results --estimates EST.csv \\
        --holdout tuning,confirmatory-timing --json bench/calibration.json \\
        --out results/bench/estimates

EST is `forage list --csv` of the suites (its train_s and eval_s: the floor's parts). A
run counts when it is complete, not a copy (same_as), of portable numerics, and of a listed
cell. Its training time is cost.csv's train_cpu_s, its evaluation the rest of its CPU time;
each factor is the median over a CPU model's runs of an approach of measured / floor. The
suites named by --holdout are left out of the fit and reported as held out: the check
that the factors predict runs they were not fitted on.
"""

import json
import os
import statistics
import sys

import forage_results as R

FORMAT = "forage-calibration-1"
TOLERANCE = 1.3  # the estimate should be within this factor of the measured time


def read_floors(path):
    """{(suite, cell): (train_s, eval_s)} of `forage list --csv`."""
    import csv
    out = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            out[(row["suite"], row["cell"])] = (float(row["train_s"]), float(row["eval_s"]))
    return out


def measured(run):
    """(train CPU s, eval CPU s) of a run from its cost.csv and manifest, or None."""
    c = run.cost
    total = run.manifest.get("cpu_s")
    if not c or not c.get("train_cpu_s") or not isinstance(total, (int, float)):
        return None
    train = float(c["train_cpu_s"])
    return train, max(0.0, float(total) - train)


def collect(root, floors):
    """[{suite, cpu, approach, floor: (train, eval), cpu_s: (train, eval)}] and notes."""
    runs, notes, _ = R.unique_runs(root, suites={s for s, _ in floors})
    out = []
    for r in runs:
        key = (r.manifest.get("suite"), r.manifest.get("cell"))
        if key not in floors or r.same_as or r.manifest.get("numerics") != "portable":
            continue
        m = measured(r)
        if m is None:
            notes.append("%s: no train_cpu_s or cpu_s, left out" % r.path)
            continue
        out.append({"suite": key[0], "cpu": r.manifest.get("cpu_model", "unknown"),
                    "approach": r.approach, "floor": floors[key], "cpu_s": m})
    return out, notes


def ratio_median(pairs):
    """The median of measured / floor over the pairs whose floor is positive, or None."""
    v = [m / f for f, m in pairs if f > 0]
    return statistics.median(v) if v else None


def fit(runs):
    """{cpu: {approach: {"train", "eval", "runs"}}}: a factor with no data takes the other."""
    groups = {}
    for r in runs:
        groups.setdefault(r["cpu"], {}).setdefault(r["approach"], []).append(r)
    out = {}
    for cpu, per in sorted(groups.items()):
        for approach, sel in sorted(per.items()):
            train = ratio_median([(r["floor"][0], r["cpu_s"][0]) for r in sel])
            evaluation = ratio_median([(r["floor"][1], r["cpu_s"][1]) for r in sel])
            if train is None and evaluation is None:
                continue
            out.setdefault(cpu, {})[approach] = {
                "train": round(train or evaluation, 4), "eval": round(evaluation or train, 4),
                "runs": len(sel)}
    return out


def expected(run, factors):
    """A run's expected CPU seconds under the fitted factors (its CPU's and approach's)."""
    f = factors.get(run["cpu"], {}).get(run["approach"])
    if f is None:
        return None
    return run["floor"][0] * f["train"] + run["floor"][1] * f["eval"]


def check(runs, factors, holdout):
    """Per (suite, cpu): runs, expected, measured, measured / expected, held out or fitted,
    and the share of its runs within TOLERANCE."""
    rows = {}
    for r in runs:
        e = expected(r, factors)
        if e is None:
            continue
        row = rows.setdefault((r["suite"], r["cpu"]), {
            "suite": r["suite"], "cpu": r["cpu"], "runs": 0, "expected_s": 0.0,
            "measured_s": 0.0, "within": 0, "held_out": r["suite"] in holdout})
        m = sum(r["cpu_s"])
        row["runs"] += 1
        row["expected_s"] += e
        row["measured_s"] += m
        row["within"] += 1 / TOLERANCE <= m / e <= TOLERANCE if e > 0 else 0
    return sorted(rows.values(), key=lambda x: (x["held_out"], x["cpu"], x["suite"]))


def render(factors, rows, fitted_from):
    L = ["# The cost model's estimate against measured time", "",
         "`forage list` and the end of `forage run` give the expected CPU seconds of a run: the "
         "cost model's floor (src/learn/cost_model.cc) for its training and its evaluation "
         "episodes, each times a factor fitted per CPU model and approach from the record's "
         "runs (bench/calibration.json; `make calibrate`). Fitted from %s." % fitted_from, "",
         "| CPU | approach | runs | training: measured / floor | evaluation: measured / floor |",
         "|---|---|---|---|---|"]
    for cpu, per in factors.items():
        for a, f in per.items():
            L.append("| %s | %s | %d | %.2f | %.2f |" % (cpu, a, f["runs"], f["train"], f["eval"]))
    L += ["", "Each suite's runs on each CPU: the measured CPU seconds against the expected. "
          "Held-out suites are not in the fit. The aim is within %.1fx." % TOLERANCE, "",
          "| suite | CPU | runs | expected CPU s | measured CPU s | measured / expected | "
          "runs within %.1fx | |" % TOLERANCE, "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        ratio = r["measured_s"] / r["expected_s"] if r["expected_s"] else float("nan")
        L.append("| %s | %s | %d | %.0f | %.0f | %.2f | %d of %d | %s |" % (
            r["suite"], r["cpu"], r["runs"], r["expected_s"], r["measured_s"], ratio,
            r["within"], r["runs"], "held out" if r["held_out"] else "fitted"))
    L.append("")
    return "\n".join(L)


def write_atomic(path, text):
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    with open(path + ".tmp", "w") as f:
        f.write(text)
    os.replace(path + ".tmp", path)


def add_arguments(p):
    p.add_argument("--root", default="results")
    p.add_argument("--estimates", required=True, help="CSV of `forage list --csv SUITES`")
    p.add_argument("--holdout", default="", help="suites left out of the fit (comma-separated)")
    p.add_argument("--json", default="bench/calibration.json", help="the calibration written")
    p.add_argument("--out", default="results/bench/estimates", help="writes OUT.md")


def run(a):
    R.check_root(a.root)
    if not os.path.isfile(a.estimates):
        print("calibrate: %s: no such file (make it with forage list --csv)" % a.estimates,
              file=sys.stderr)
        return 2
    holdout = set(R.parse_suites(a.holdout)) if a.holdout else set()
    runs, notes = collect(a.root, read_floors(a.estimates))
    fitted = [r for r in runs if r["suite"] not in holdout]
    factors = fit(fitted)
    fitted_from = "%d runs of %d suites under %s" % (
        len(fitted), len({r["suite"] for r in fitted}), a.root)
    doc = {"format": FORMAT, "fitted_from": fitted_from, "cpus": factors}
    write_atomic(a.json, json.dumps(doc, indent=1, sort_keys=True) + "\n")
    text = render(factors, check(runs, factors, holdout), fitted_from)
    write_atomic(a.out + ".md", text + "".join("\n- " + n for n in notes[:20]))
    print(text)
    return 0
