#!/usr/bin/python3
"""Compares a Google Benchmark JSON run against a committed baseline.

Usage: bench_compare.py BASELINE.json NEW.json

Both files come from `make bench` (repetitions with aggregates). For each benchmark it
prints the baseline and new mean time and the change, and names the ones that moved
beyond their measured noise: |change| > 3 x the larger coefficient of variation of the
two runs and more than 5%. Exit status 0 always: on a shared machine timing is judged
by a person, not by CI (Google Benchmark's own tools/compare.py, installed by
libbenchmark-tools at /usr/share/benchmark/compare.py, gives U-test p-values too).
"""
import sys

from bench_json import aggregates


def _time(s):
    for unit, scale in (("s", 1.0), ("ms", 1e-3), ("us", 1e-6)):
        if s >= scale:
            return "%.4g %s" % (s / scale, unit)
    return "%.4g ns" % (s * 1e9)


def main(argv):
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    base, base_ctx = aggregates(argv[0])
    new, new_ctx = aggregates(argv[1])
    print("baseline: %s (%s)" % (argv[0], base_ctx.get("date", "?")))
    print("new:      %s (%s)" % (argv[1], new_ctx.get("date", "?")))
    print("%-36s %14s %14s %8s  %s" % ("benchmark", "baseline", "new", "change", "verdict"))
    moved = []
    for name in sorted(set(base) & set(new)):
        b, n = base[name], new[name]
        if "mean" not in b or "mean" not in n:
            continue
        change = n["mean"]["real"] / b["mean"]["real"] - 1
        noise = max(b.get("cv", {}).get("real", 0.0), n.get("cv", {}).get("real", 0.0))
        beyond = abs(change) > max(3 * noise, 0.05)
        verdict = ("SLOWER" if change > 0 else "faster") + " beyond noise" if beyond else "within noise"
        if beyond:
            moved.append(name)
        print("%-36s %14s %14s %+7.1f%%  %s (cv %.1f%%)" % (
            name, _time(b["mean"]["real"]), _time(n["mean"]["real"]), 100 * change, verdict,
            100 * noise))
    for name in sorted(set(base) ^ set(new)):
        print("%-36s only in %s" % (name, "baseline" if name in base else "new"))
    print("moved beyond noise: %s" % (", ".join(moved) if moved else "none"))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
