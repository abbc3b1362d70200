#!/usr/bin/python3
"""Ratios of benchmarks to their reference in one Google Benchmark JSON run (aggregates of
interleaved repetitions), as a Markdown table: speed is compared within one run.

Usage: bench_ratios.py RUN.json NAME=REFERENCE [NAME=REFERENCE ...]

Each row: the benchmark's and its reference's median CPU time per iteration, their ratio,
and the larger coefficient of variation of the two (the run's noise)."""
import json
import sys

SCALE = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}


def medians(data):
    """{run_name: (median CPU s, cv)} of the aggregates."""
    out = {}
    for b in data["benchmarks"]:
        if b.get("run_type") != "aggregate":
            continue
        t = b["cpu_time"] * SCALE[b.get("time_unit", "ns")]
        entry = out.setdefault(b["run_name"], [None, 0.0])
        if b["aggregate_name"] == "median":
            entry[0] = t
        elif b["aggregate_name"] == "cv":
            entry[1] = b["cpu_time"]  # a cv aggregate's time is the ratio itself
    return out


def fmt(t):
    return "%.2f ms" % (t * 1e3) if t >= 1e-3 else "%.2f us" % (t * 1e6)


def main(argv):
    if len(argv) < 3 or any("=" not in a for a in argv[2:]):
        print(__doc__, file=sys.stderr)
        return 2
    with open(argv[1]) as f:
        data = json.load(f)
    m = medians(data)
    ctx = data.get("context", {})
    rows = []
    for pair in argv[2:]:
        name, ref = pair.split("=", 1)
        missing = [b for b in (name, ref) if b not in m or m[b][0] is None]
        if missing:
            print("bench_ratios: %s has no median of %s (run with --benchmark_repetitions)"
                  % (argv[1], missing[0]), file=sys.stderr)
            return 2
        (t, cv), (r, rcv) = m[name], m[ref]
        rows.append("| %s | %s | %s | %s | %.2f | %.1f%% |" % (name, fmt(t), ref, fmt(r), t / r,
                                                             100 * max(cv, rcv)))
    print("| benchmark | median CPU | reference | its median CPU | ratio | noise (CV) |")
    print("|---|---|---|---|---|---|")
    print("\n".join(rows))
    print()
    print("One run of %s on %s (%s CPUs), %s; median of interleaved repetitions." % (
        ctx.get("executable", "forage_bench"), ctx.get("host_name", "?"), ctx.get("num_cpus", "?"),
        ctx.get("date", "?")))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
