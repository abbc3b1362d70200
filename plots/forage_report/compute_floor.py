"""How close the runs came to the floor: measured CPU and wall time of every run against
the network-work floor that `forage list` estimates for it.

    python3 -m forage_report compute-floor --root results --estimates results/estimates.csv \
        --out results/compute

ESTIMATES is `forage list --csv SUITES...` (suite, cell, approach, runs, estimated_s): the
cost model of src/learn/cost_model.cc, i.e. the multiply-adds of every update and forward
pass at the rates bench/learn_bench.cc measured, plus the simulator: what the runs would
cost with nothing but the network work and the simulator on their cores. Each
complete run under ROOT whose (suite, cell) is listed counts once: a run copied from an
identical one (`same_as` in its manifest) is not counted again, since it cost nothing.

Writes OUT.md and OUT.csv: per approach the number of runs, the floor, the measured CPU
seconds and their ratio to the floor, the wall seconds and wall / CPU (near 1 when a run had
its core to itself; well above 1 when other work shared the machine).
"""

import argparse
import csv
import os
import sys

import forage_results as R

FIELDS = ("approach", "runs", "floor_cpu_s", "cpu_s", "cpu_over_floor", "best_cpu_over_floor",
          "wall_s", "wall_over_cpu")


def read_estimates(path):
    """{(suite, cell): estimated seconds of one run}."""
    out = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            out[(row["suite"], row["cell"])] = float(row["estimated_s"])
    return out


def collect(root, estimates):
    """[(approach, floor_s, cpu_s, wall_s)] for each counted run, and notes."""
    # Only the listed suites, so that an identical run of another suite is not taken for
    # theirs; a copy (same_as) is left out even alone: its seconds are its source's.
    unique, _, _ = R.unique_runs(root, suites={s for s, _ in estimates})
    runs = [(r.approach, estimates[key], r.cpu_s, r.wall_s)
            for r in unique
            for key in [(r.manifest.get("suite"), r.manifest.get("cell"))]
            if key in estimates and not r.same_as]
    notes = [] if runs else ["no complete run of the listed cells under %s" % root]
    return runs, notes


def summarise(runs):
    rows = []
    order = R.APPROACH_ORDER
    approaches = sorted({r[0] for r in runs}, key=lambda a: (order.index(a) if a in order else 9, a))
    for a in approaches + ["all"]:
        sel = [r for r in runs if a == "all" or r[0] == a]
        floor = sum(r[1] for r in sel)
        cpu = sum(r[2] for r in sel)
        wall = sum(r[3] for r in sel)
        rows.append({"approach": a, "runs": len(sel), "floor_cpu_s": floor, "cpu_s": cpu,
                     "cpu_over_floor": cpu / floor if floor else float("nan"),
                     "best_cpu_over_floor": min((r[2] / r[1] for r in sel if r[1]),
                                                default=float("nan")),
                     "wall_s": wall,
                     "wall_over_cpu": wall / cpu if cpu else float("nan")})
    return rows


def write(rows, notes, out, cores):
    with open(out + ".csv.tmp", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(FIELDS)
        for r in rows:
            w.writerow([r[k] if isinstance(r[k], (int, str)) else "%.6g" % r[k] for k in FIELDS])
    os.replace(out + ".csv.tmp", out + ".csv")
    total = rows[-1] if rows else None
    L = ["# Compute against the floor", ""]
    L.append("Floor: the network work of each run (every update and forward pass at the "
             "multiply-add rates `make bench` measured, plus the simulator), as `forage list` "
             "estimates it. Measured: the CPU and wall seconds in each run's manifest. Runs "
             "copied from an identical run are counted once.")
    L.append("")
    L.append("| approach | runs | floor (CPU s) | measured CPU s | CPU / floor | best run's "
             "CPU / floor | wall s | wall / CPU |")
    L.append("|---|---|---|---|---|---|---|---|")
    for r in rows:
        L.append("| %s | %d | %.0f | %.0f | %.2f | %.2f | %.0f | %.2f |" % (
            R.APPROACH_SHORT.get(r["approach"], r["approach"]), r["runs"], r["floor_cpu_s"],
            r["cpu_s"], r["cpu_over_floor"], r["best_cpu_over_floor"], r["wall_s"],
            r["wall_over_cpu"]))
    L.append("")
    if total and total["runs"]:
        L.append("On %d cores, two runs at a time: floor %.1f min, measured CPU %.1f min "
                 "(**%.2fx the floor**), wall %.1f min." % (
                     cores, total["floor_cpu_s"] / 60 / cores, total["cpu_s"] / 60 / cores,
                     total["cpu_over_floor"], total["wall_s"] / 60 / cores))
        if total["wall_over_cpu"] > 1.1:
            L.append("")
            L.append("Wall time exceeds CPU time by %.0f%%: other work shared the machine "
                     "while some runs ran, so the CPU ratio is the one to read." % (
                         100 * (total["wall_over_cpu"] - 1)))
    for n in notes:
        L.append("")
        L.append("- " + n)
    L.append("")
    with open(out + ".md.tmp", "w") as f:
        f.write("\n".join(L))
    os.replace(out + ".md.tmp", out + ".md")
    return "\n".join(L)


def add_arguments(p):
    p.add_argument("--root", required=True, help="results root (as make reproduce's --root)")
    p.add_argument("--estimates", required=True, help="CSV of `forage list --csv SUITES`")
    p.add_argument("--out", required=True, help="output prefix: writes OUT.md and OUT.csv")
    p.add_argument("--cores", type=int, default=2, help="cores the runs shared (default 2)")


def run(a):
    if not os.path.isfile(a.estimates):
        print("compute-floor: %s: no such file (make it with forage list --csv)" % a.estimates,
              file=sys.stderr)
        return 2
    runs, notes = collect(a.root, read_estimates(a.estimates))
    print(write(summarise(runs), notes, a.out, a.cores))
    return 0


def main(argv=None):
    p = argparse.ArgumentParser(prog="forage_report compute-floor", description=__doc__.split("\n\n")[0])
    add_arguments(p)
    return run(p.parse_args(argv))
