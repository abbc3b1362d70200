#!/usr/bin/python3
"""Compares two results trees file by file, timing and wall-clock parts apart.

Usage: compare_results.py A B [--summary-tolerance REL]

Exact mode (default): every result file under A must exist under B with the same
content once timing is removed: columns whose name ends in `_s` in CSV files (mean_step_s
of train.csv; mean_s, var_s, p50_s, p99_s of timing.csv), the `*_cpu_s` rows of cost.csv,
and the wall_s / cpu_s / machine lines of manifest.json. Prints the first differing file
and line and exits 1.

With --summary-tolerance REL (for results made with another BLAS kernel or thread count,
where bit-identity is not expected: floating-point sums in another order change the
greedy actions and then the whole trajectory), each run's evaluation means (team and
adversary resources, successes) must agree within REL relative difference instead.
"""
import csv
import io
import json
import os
import sys

MACHINE_KEYS = ("wall_s", "cpu_s", "blas", "blas_core", "threads", "openblas_coretype",
                "torch_version", "numerics", "openblas", "blas_variant", "openblas_core", "onednn_version",
                "onednn_isa", "aten_capability", "cpu_model", "forage_version", "git_commit",
                "started_utc", "finished_utc", "files")


def strip(path):
    """The deterministic part of a result file, as a list of lines."""
    name = os.path.basename(path)
    with open(path, newline="") as f:
        text = f.read()
    if name == "manifest.json":
        return [l for l in text.splitlines()
                if not any(l.strip().startswith('"%s"' % k) for k in MACHINE_KEYS)]
    if name.endswith(".csv"):
        rows = list(csv.reader(io.StringIO(text)))
        if not rows:
            return []
        header = rows[0]
        keep = [i for i, h in enumerate(header) if not h.endswith("_s")]
        out = []
        for row in rows:
            if name == "cost.csv" and row and row[0].endswith("_cpu_s"):
                continue
            out.append(",".join(row[i] for i in keep if i < len(row)))
        return out
    return text.splitlines()


def result_files(root):
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames[:] = sorted(d for d in dirnames if not d.startswith("."))
        for f in sorted(filenames):
            if f.endswith((".csv", ".json", ".toml")):
                yield os.path.relpath(os.path.join(dirpath, f), root)


def eval_summary(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    n = max(1, len(rows))
    return {k: sum(float(r[k]) for r in rows) / n
            for k in ("team_resources", "adversary_resources", "success")}


def main(argv):
    args = [a for a in argv if not a.startswith("--")]
    tol = None
    if "--summary-tolerance" in argv:
        tol = float(argv[argv.index("--summary-tolerance") + 1])
        args = [a for a in args if a != str(argv[argv.index("--summary-tolerance") + 1])]
    if len(args) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    a, b = args
    files = list(result_files(a))
    if not files:
        print("compare: no result files under %s" % a, file=sys.stderr)
        return 1
    for rel in files:
        pb = os.path.join(b, rel)
        if not os.path.exists(pb):
            print("compare: %s is missing from %s" % (rel, b), file=sys.stderr)
            return 1
        if tol is not None:
            if os.path.basename(rel) != "eval.csv":
                continue
            sa, sb = eval_summary(os.path.join(a, rel)), eval_summary(pb)
            for k in sa:
                scale = max(abs(sa[k]), abs(sb[k]), 1e-12)
                if abs(sa[k] - sb[k]) / scale > tol:
                    print("compare: %s: mean %s %.4g vs %.4g differs by more than %.0f%%"
                          % (rel, k, sa[k], sb[k], 100 * tol), file=sys.stderr)
                    return 1
            continue
        la, lb = strip(os.path.join(a, rel)), strip(pb)
        for i in range(max(len(la), len(lb))):
            x = la[i] if i < len(la) else "<end of file>"
            y = lb[i] if i < len(lb) else "<end of file>"
            if x != y:
                print("compare: %s differs at line %d:\n  %s: %s\n  %s: %s"
                      % (rel, i + 1, a, x, b, y), file=sys.stderr)
                return 1
    mode = "within %.0f%% on evaluation means" % (100 * tol) if tol is not None else "identical"
    print("compare: %d files %s (timing apart)" % (len(files), mode))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
