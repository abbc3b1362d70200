#!/usr/bin/python3
"""Portable against native numerics, side by side, from interleaved bench rounds.

Usage: bench_modes.py OUT.md ROUND.json [ROUND.json ...]

Each ROUND.json is one `forage_bench --numerics MODE` run (its context names the mode).
Per benchmark and mode, the minimum over the rounds' repetitions of the CPU time per
iteration (the least disturbed on a shared machine) and the ratio native / portable of
those minimums, taken in one run. Writes a Markdown table to OUT.md and prints it.
"""
import json
import sys


def main(argv):
    if len(argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    out, rounds = argv[0], argv[1:]
    best = {}  # (mode, name) -> seconds
    facts = {}
    order = []
    for path in rounds:
        with open(path) as f:
            data = json.load(f)
        mode = data["context"].get("numerics", "?")
        facts[mode] = "OpenBLAS %s, oneDNN %s, ATen %s" % (
            data["context"].get("openblas_core"), data["context"].get("onednn_isa"),
            data["context"].get("aten_capability"))
        for b in data["benchmarks"]:
            if b.get("run_type") == "aggregate":
                continue
            name = b["run_name"]
            if name not in order:
                order.append(name)
            scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[b.get("time_unit", "ns")]
            t = b["cpu_time"] * scale
            key = (mode, name)
            best[key] = min(best.get(key, t), t)
    lines = ["| benchmark | portable | native | native / portable |", "|---|---|---|---|"]
    for name in order:
        p, n = best.get(("portable", name)), best.get(("native", name))
        if p is None or n is None:
            continue
        fmt = (lambda s: "%.2f ms" % (s * 1e3)) if p > 1e-4 else (lambda s: "%.2f us" % (s * 1e6))
        lines.append("| %s | %s | %s | %.2f |" % (name, fmt(p), fmt(n), n / p))
    text = "\n".join(lines) + "\n\nKernels: " + "; ".join(
        "%s: %s" % (m, f) for m, f in sorted(facts.items())) + \
        "\n\nMinimum CPU time per iteration over %d interleaved rounds.\n" % (len(rounds) // 2)
    with open(out, "w") as f:
        f.write(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
