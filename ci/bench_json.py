"""The one reader of Google Benchmark's JSON output (a run with --benchmark_repetitions),
for ci/bench_compare.py and ci/bench_ratios.py."""
import json

SCALE = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}


def aggregates(path):
    """(aggregates, context) of a JSON run: aggregates {run_name: {aggregate_name: {"real":
    s, "cpu": s}}} in seconds per iteration, but a cv aggregate's values are the ratios
    themselves; context is the run's own (executable, host_name, num_cpus, date, ...)."""
    with open(path) as f:
        data = json.load(f)
    out = {}
    for b in data["benchmarks"]:
        if b.get("run_type") != "aggregate":
            continue
        name = b["aggregate_name"]
        scale = 1.0 if name == "cv" else SCALE[b.get("time_unit", "ns")]
        out.setdefault(b["run_name"], {})[name] = {
            "real": b["real_time"] * scale, "cpu": b["cpu_time"] * scale}
    return out, data.get("context", {})
