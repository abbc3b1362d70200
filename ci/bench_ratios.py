#!/usr/bin/python3
"""Ratios of benchmarks to their reference in one Google Benchmark JSON run (aggregates of
interleaved repetitions), as a Markdown table: speed is compared within one run.

Usage: bench_ratios.py RUN.json NAME=REFERENCE [NAME=REFERENCE ...]

Each row: the benchmark's and its reference's median CPU time per iteration, their ratio,
and the larger coefficient of variation of the two (the run's noise)."""
import sys

from bench_json import aggregates


def medians(agg):
    """{run_name: (median CPU s or None, cv)} of a run's aggregates."""
    return {name: (a.get("median", {}).get("cpu"), a.get("cv", {}).get("cpu", 0.0))
            for name, a in agg.items()}


def fmt(t):
    return "%.2f ms" % (t * 1e3) if t >= 1e-3 else "%.2f us" % (t * 1e6)


def main(argv):
    if len(argv) < 3 or any("=" not in a for a in argv[2:]):
        print(__doc__, file=sys.stderr)
        return 2
    agg, ctx = aggregates(argv[1])
    m = medians(agg)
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
