"""Per-timestep timing (suites/timing.toml) and the scaling study (suites/scaling.toml).

  python3 -m forage_report timing [timing] --root results/timing --out plots/out/timing
  python3 -m forage_report timing scaling --root results/scaling --out plots/out/scaling

timing: a table per phase (observe, act, adversaries, env, learn, share, step) and
approach, mean and variance of the wall time, with the ratios single-agent / MARL and
centralised / single-agent taken in the same run; Fig. 6 (mean and variance of the step
time per approach) as PNG and PDF; timing.md and timing.csv.

scaling: cost per training time step (mean wall time of `step`, and CPU seconds per step)
and bytes communicated per training episode (model sharing: parameter bytes sent to the
allies; centralised: observation bytes sent to the central learner; MARL: none) against
the number of team agents, with a least-squares slope per approach; scaling.md, .csv and
a figure. README shows the numbers.
"""
import argparse
import os
import sys

import numpy as np

import forage_results as R
from forage_results import APPROACH_ORDER, APPROACH_SHORT

from . import render

PHASES = ("observe", "act", "adversaries", "env", "learn", "share", "step")
LINES = render.ByApproach({"sharing": "-", "marl": "--", "centralised": ":"}, lambda a: "-.")


def runs(root):
    """Every complete run under root (copies included, not deduplicated), as a
    dict of what the tables need; the runs skipped are noted."""
    complete, notes = R.complete_runs(root)
    for n in notes:
        R.note(n)
    out = []
    for r in complete:
        m = r.manifest
        out.append({"dir": r.path, "m": m, "approach": m["approach"],
                    "phases": R.timing_phases(r), "cost": r.cost or {},
                    "team": 1 + int(m["config"]["env"]["allies"]),
                    "episodes": int(m["training_episodes"])})
    return out


def save(fig, out, name):
    return render.save(fig, os.path.join(out, name), tight=True, dpi=130)


def timing(root, out):
    rs = {r["approach"]: r for r in runs(root)}
    present = [a for a in APPROACH_ORDER if a in rs]
    if not present:
        print("timing: no complete runs under %s" % root, file=sys.stderr)
        return 1
    lines = ["# Per-timestep timing", "",
             "From `%s` (one run per approach, one thread each). Wall time per phase of a"
             " training time step, in microseconds: mean (variance in us^2)." % root, "",
             "| phase | " + " | ".join(APPROACH_SHORT[a] for a in present) + " |",
             "|---|" + "---|" * len(present)]
    rows = [["phase", "approach", "count", "mean_s", "var_s"]]
    for p in PHASES:
        cells = []
        for a in present:
            ph = rs[a]["phases"].get(p)
            if ph is None:
                cells.append("-")
                continue
            cells.append("%.1f (%.3g)" % (ph["mean_s"] * 1e6, ph["var_s"] * 1e12))
            rows.append([p, a, "%d" % ph["count"], repr(ph["mean_s"]), repr(ph["var_s"])])
        lines.append("| %s | %s |" % (p, " | ".join(cells)))
    step = {a: rs[a]["phases"]["step"]["mean_s"] for a in present if "step" in rs[a]["phases"]}
    lines.append("")
    if "sharing" in step and "marl" in step:
        lines.append("- single-agent / MARL step time: **%.3f** (the paper reports about 0.2)"
                     % (step["sharing"] / step["marl"]))
    if "sharing" in step and "centralised" in step:
        lines.append("- centralised / single-agent step time: **%.3f** (the paper: centralised is "
                     "the fastest, i.e. below 1)" % (step["centralised"] / step["sharing"]))
    render.write_text(os.path.join(out, "timing.md"), "\n".join(lines) + "\n")
    render.write_text(os.path.join(out, "timing.csv"), "\n".join(",".join(r) for r in rows) + "\n")
    plt = render.pyplot()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.6))
    x = np.arange(len(present))
    means = [rs[a]["phases"]["step"]["mean_s"] * 1e3 for a in present]
    sds = [np.sqrt(rs[a]["phases"]["step"]["var_s"]) * 1e3 for a in present]
    for i, a in enumerate(present):
        bar = dict(color="white", edgecolor=render.APPROACH_COLOUR[a],
                   hatch=render.APPROACH_HATCH[a], linewidth=1.2)
        a1.bar(x[i], means[i], **bar)
        a2.bar(x[i], sds[i] ** 2, **bar)
    for ax, lab in ((a1, "mean step time (ms)"), (a2, "variance of step time (ms$^2$)")):
        ax.set_xticks(x, [APPROACH_SHORT[a] for a in present])
        ax.set_ylabel(lab)
        ax.set_xlabel("approach")
    title = "Fig. 6: wall time of one training time step"
    if "sharing" in step and "marl" in step:
        title += " (single-agent / MARL = %.2f)" % (step["sharing"] / step["marl"])
    title += ("\none run per approach (n = 1 run each, the steps of 20 training episodes): "
              "no interval over seeds")
    fig.suptitle(title)
    save(fig, out, "fig6_timing_suite")
    print("\n".join(lines))
    return 0


def fit(xs, ys):
    if len(xs) < 2:
        return float("nan"), float("nan")
    slope, intercept = np.polyfit(np.asarray(xs, float), np.asarray(ys, float), 1)
    return slope, intercept


def scaling(root, out):
    rs = runs(root)
    if not rs:
        print("scaling: no complete runs under %s" % root, file=sys.stderr)
        return 1
    table = [["approach", "team_agents", "step_ms", "cpu_ms_per_step", "bytes_per_episode"]]
    series = {}
    for r in sorted(rs, key=lambda r: (r["approach"], r["team"])):
        steps = r["cost"].get("training_steps", 0) or 1
        step_ms = r["phases"].get("step", {}).get("mean_s", float("nan")) * 1e3
        cpu_ms = r["cost"].get("train_cpu_s", float("nan")) / steps * 1e3
        sent = r["cost"].get("bytes_shared", 0) + r["cost"].get("central_obs_bytes", 0)
        per_ep = sent / max(1, r["episodes"])
        series.setdefault(r["approach"], []).append((r["team"], step_ms, cpu_ms, per_ep))
        table.append([r["approach"], str(r["team"]), "%.4g" % step_ms, "%.4g" % cpu_ms, "%.6g" % per_ep])
    render.write_text(os.path.join(out, "scaling.csv"), "\n".join(",".join(r) for r in table) + "\n")
    lines = ["# Scaling with the team size", "",
             "| approach | team agents | step (ms) | CPU per step (ms) | bytes sent per episode |",
             "|---|---|---|---|---|"]
    for row in table[1:]:
        lines.append("| %s | %s | %s | %s | %s |" % tuple(row))
    lines += ["", "Least-squares slopes against the number of team agents:", ""]
    plt = render.pyplot()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.8))
    for a in APPROACH_ORDER:
        if a not in series:
            continue
        pts = sorted(series[a])
        n = [p[0] for p in pts]
        cpu = [p[2] for p in pts]
        sent = [p[3] for p in pts]
        s_cpu, _ = fit(n, cpu)
        s_sent, _ = fit(n, sent)
        lines.append("- %s: %.3g ms of CPU per step per added agent; %.4g bytes per episode per "
                     "added agent" % (APPROACH_SHORT[a], s_cpu, s_sent))
        lab = "%s (slope %.2g ms/agent)" % (APPROACH_SHORT[a], s_cpu)
        line = dict(linestyle=LINES[a], marker=render.APPROACH_MARKER[a],
                    color=render.APPROACH_COLOUR[a], mfc="white")
        a1.plot(n, cpu, label=lab, **line)
        a2.plot(n, [max(v, 1) for v in sent],
                label="%s (slope %.3g B/agent)" % (APPROACH_SHORT[a], s_sent), **line)
    a1.set_xlabel("team agents (as many adversaries)")
    a1.set_ylabel("CPU time per training step (ms)")
    a2.set_xlabel("team agents (as many adversaries)")
    a2.set_ylabel("bytes communicated per episode\n(log scale; MARL sends none)")
    a2.set_yscale("log")
    for ax in (a1, a2):
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    fig.suptitle("Cost of the approaches against the team size (one run per approach and "
                 "size: no interval)")
    fig.subplots_adjust(wspace=0.4)
    save(fig, out, "scaling")
    render.write_text(os.path.join(out, "scaling.md"), "\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


def add_arguments(p):
    p.add_argument("what", nargs="?", choices=("timing", "scaling"), default="timing",
                   help="timing (default): the timing suite; scaling: the scaling suite")
    p.add_argument("--root", required=True)
    p.add_argument("--out", required=True)


def run(a):
    return timing(a.root, a.out) if a.what == "timing" else scaling(a.root, a.out)


def main(argv=None):
    p = argparse.ArgumentParser(prog="forage_report timing", description=__doc__.split("\n")[0])
    add_arguments(p)
    return run(p.parse_args(argv))
