#!/usr/bin/env python3
"""Commit a study's finished runs that count in it, one commit per cell.

    /usr/bin/python3 ci/commit_runs.py confirmatory|communication [--root results]
        [--plan PLAN] [--dry-run]

A run is committed only when the study's own reader (forage_report) reads it and does not
drop it: the plan's sha256 and commit, a plan seed, its evaluation episodes, the numerics
and its config are checked there, not here. A copy (same_as) that passes goes with its
cell. Runs git already tracks and runs in flight (.seed-N.tmp-*) are left alone; an
untracked finished run that does not count is named with the reason and the exit is 1.
The commit message says the cell, the seeds, the wins, the plan, the commit, the numerics,
the CPU and the CPU seconds, from the manifests.
"""

import argparse
import json
import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "plots"))

import forage_results as R  # noqa: E402
from forage_report import communication, report  # noqa: E402
from forage_report import plan as planmod  # noqa: E402

PLANS = {"confirmatory": "suites/confirmatory/plan.toml", "communication": communication.PLAN}


def git(top, *args):
    return subprocess.run(["git", *args], cwd=top, capture_output=True, text=True,
                          check=True).stdout


def suites_of(study):
    if study == "confirmatory":
        return set(report.CONFIRMATORY_SUITES) | {report.TUNING_SUITE}
    return set(communication.SUITES)


def untracked_runs(top, root, suites):
    """Absolute paths of the finished run directories of the suites under root that git
    does not track (root/SUITE/CELL/seed-N)."""
    out = git(top, "status", "--porcelain", "--untracked-files=all", "--",
              *(os.path.join(root, s) for s in sorted(suites)))
    dirs = {os.path.dirname(line[3:]) for line in out.splitlines()
            if line.startswith("?? ") and line.endswith("/manifest.json")}
    return sorted(os.path.join(top, d) for d in dirs if not os.path.basename(d).startswith("."))


def study_verdicts(study, plan, root):
    """({path: ""} for the runs the study reads and keeps, {path: why} for those it drops)."""
    if study == "confirmatory":
        st, runs = report.study(plan, root)
    else:
        runs, notes, _ = R.unique_runs(root, suites=suites_of(study), need_eval=True,
                                       keep_copies=True)
        runs = [r for r in runs if not r.external]
        st = communication.study(plan, runs, notes)
    why = {os.path.realpath(r.path): w for r, w in st.dropped}
    return {os.path.realpath(r.path): why.get(os.path.realpath(r.path), "") for r in runs}


def _seeds(seeds):
    if len(seeds) == 1:
        return "seed %d" % seeds[0]
    if seeds == list(range(seeds[0], seeds[-1] + 1)):
        return "seeds %d-%d" % (seeds[0], seeds[-1])
    return "seeds " + ", ".join(map(str, seeds))


def _one_or_span(values, fmt="%s"):
    vals = sorted(set(values))
    return fmt % vals[0] if len(vals) == 1 else (fmt + "-" + fmt) % (vals[0], vals[-1])


def message(top, cell_dir, run_dirs):
    """The commit message of one cell's runs, from their manifests and configs."""
    ms = []
    for d in run_dirs:
        with open(os.path.join(d, "manifest.json"), encoding="utf-8") as f:
            ms.append(json.load(f))
    lr = R.Run(run_dirs[0], ms[0]).lr  # the manifest's config, as the report reads it
    ms.sort(key=lambda m: m["seed"])
    wins = ["%d" % m["eval_successes"] for m in ms]
    won = wins[0] if len(wins) == 1 else ", ".join(wins[:-1]) + " and " + wins[-1]
    copies = sum(1 for m in ms if m.get("same_as"))
    return "%s: %s%s, %s (%s of %s won)%s; plan %s, commit %s, %s numerics, %s, %s CPU s" % (
        os.path.relpath(os.path.dirname(cell_dir), top), os.path.basename(cell_dir),
        "" if lr is None else " at lr %g" % lr, _seeds([m["seed"] for m in ms]), won,
        _one_or_span([m["eval_episodes"] for m in ms]),
        "" if not copies else ", %d of them copies (same_as)" % copies,
        _one_or_span([m.get("plan_sha256", "-")[:8] for m in ms]),
        _one_or_span([m.get("git_commit", "-")[:7] for m in ms]),
        _one_or_span([m.get("numerics", "-") for m in ms]),
        " and ".join(sorted({str(m.get("cpu_model")) for m in ms})),
        _one_or_span([round(m.get("cpu_s", 0)) for m in ms], "%d"))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("study", choices=sorted(PLANS))
    p.add_argument("--root", default="results", help="the results root (default results)")
    p.add_argument("--plan", help="the study's plan (default %s)" % ", ".join(
        "%s: %s" % kv for kv in sorted(PLANS.items())))
    p.add_argument("--dry-run", action="store_true", help="say what would be committed")
    a = p.parse_args(argv)
    root = os.path.realpath(a.root)
    top = git(root, "rev-parse", "--show-toplevel").strip()
    plan = planmod.load(a.plan or os.path.join(top, PLANS[a.study]))
    found = untracked_runs(top, root, suites_of(a.study))
    verdict = study_verdicts(a.study, plan, root)
    cells, left = {}, []
    for d in found:
        why = verdict.get(os.path.realpath(d), "not a finished run of the study's suites")
        if why:
            left.append((d, why))
        else:
            cells.setdefault(os.path.dirname(d), []).append(d)
    for cell_dir, dirs in sorted(cells.items()):
        msg = message(top, cell_dir, dirs)
        print(("would commit: " if a.dry_run else "committed: ") + msg)
        if not a.dry_run:
            git(top, "add", "--", *dirs)
            git(top, "commit", "-q", "-m", msg, "--", *dirs)
    for d, why in left:
        print("left: %s: %s" % (os.path.relpath(d, top), why))
    return 1 if left else 0


if __name__ == "__main__":
    sys.exit(main())
