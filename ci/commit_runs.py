#!/usr/bin/env python3
"""Commit a study's finished runs that count in it, one commit per cell.

    /usr/bin/python3 ci/commit_runs.py confirmatory|communication [--root ROOT]
        [--plan PLAN] [--dry-run]

A run is committed only when the study's own reader (forage_report) reads it and does not
drop it: the plan's sha256 and commit, a plan seed, its evaluation episodes, the numerics
and its config are checked there, not here. A copy (same_as) that passes goes with its
cell. The runs are those of the study's suites (by their manifests' "suite") that HEAD does
not hold, staged or not; runs in flight (.seed-N.tmp-*) are left alone. A finished run
that does not count is named with the reader's reason and the exit is 1. The commit
message says the cell, the seeds, the wins, the plan, the commit, the numerics, the CPU
and the CPU seconds, from the manifests.
"""

import argparse
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "plots"))

import forage_results as R  # noqa: E402
from forage_report import communication, report  # noqa: E402
from forage_report import plan as planmod  # noqa: E402

PLANS = {"confirmatory": "suites/confirmatory/plan.toml", "communication": communication.PLAN}
LISTED = 6  # up to this many seeds a commit message lists each run's wins, else their span


def git(top, *args, check=True):
    # Literal pathspecs: a cell's name is a directory, never a pattern.
    env = dict(os.environ, GIT_LITERAL_PATHSPECS="1")
    return subprocess.run(["git", *args], cwd=top, env=env, capture_output=True, text=True,
                          check=check).stdout


def suites_of(study):
    if study == "confirmatory":
        return set(report.CONFIRMATORY_SUITES) | {report.TUNING_SUITE}
    return set(communication.SUITES)


def manifest_of(run_dir):
    try:
        with open(os.path.join(run_dir, "manifest.json"), encoding="utf-8") as f:
            m = json.load(f)
        return m if isinstance(m, dict) else {}
    except (OSError, ValueError):
        return {}


def new_runs(top, root, suites):
    """Absolute paths of the run directories under root (a manifest.json, not in flight)
    that HEAD does not hold and whose manifest names one of the suites, or that have no
    readable manifest."""
    held = set(git(top, "ls-tree", "-r", "-z", "--name-only", "HEAD", "--",
                   os.path.relpath(root, top)).split("\0"))
    found = []
    for d, subdirs, files in os.walk(root):
        subdirs[:] = sorted(s for s in subdirs if not s.startswith("."))
        if "manifest.json" not in files or \
                os.path.relpath(os.path.join(d, "manifest.json"), top) in held:
            continue
        suite = manifest_of(d).get("suite")
        if suite is None or suite in suites:
            found.append(d)
    return found


def study_verdicts(study, plan, root):
    """({real path: ""} for the runs the study reads and keeps, {real path: why} for those
    it drops; the reader's notes (why it read no run from a directory)."""
    if study == "confirmatory":
        st, runs = report.study(plan, root)
    else:
        runs, notes = communication.read_runs(root)
        st = communication.study(plan, runs, notes)
    why = {os.path.realpath(r.path): w for r, w in st.dropped}
    return {os.path.realpath(r.path): why.get(os.path.realpath(r.path), "") for r in runs}, \
        st.notes


def _seeds(seeds):
    if len(seeds) == 1:
        return "seed %d" % seeds[0]
    if seeds == list(range(seeds[0], seeds[-1] + 1)):
        return "seeds %d-%d" % (seeds[0], seeds[-1])
    return "seeds " + ", ".join(map(str, seeds))


def _span(values, fmt="%s"):
    vals = sorted(set(values))
    return fmt % vals[0] if len(vals) == 1 else (fmt + "-" + fmt) % (vals[0], vals[-1])


def _won(ms):
    """' (w1, ... and wN of E won)', or their span past LISTED runs; '' for timing rounds."""
    if not any(m.get("eval_episodes") for m in ms):
        return ""
    wins = [m["eval_successes"] for m in ms]
    if len(wins) == 1:
        listed = "%d" % wins[0]
    elif len(wins) <= LISTED:
        listed = ", ".join("%d" % w for w in wins[:-1]) + " and %d" % wins[-1]
    else:
        listed = _span(wins, "%d")
    return " (%s of %s won)" % (listed, _span([m["eval_episodes"] for m in ms]))


def message(top, cell_dir, run_dirs):
    """The commit message of one cell's runs, from their manifests."""
    ms = sorted((manifest_of(d) for d in run_dirs), key=lambda m: m["seed"])
    lr = R.Run(run_dirs[0], ms[0]).lr  # as the report reads it; one rate a cell
    copies = sum(1 for m in ms if m.get("same_as"))
    return "%s: %s%s, %s%s%s; plan %s, commit %s, %s numerics, %s, %s CPU s" % (
        os.path.relpath(os.path.dirname(cell_dir), top), os.path.basename(cell_dir),
        "" if lr is None else " at lr %g" % lr, _seeds([m["seed"] for m in ms]), _won(ms),
        "" if not copies else ", %d of them copies (same_as)" % copies,
        _span([m.get("plan_sha256", "-")[:8] for m in ms]),
        _span([m.get("git_commit", "-")[:7] for m in ms]),
        _span([m.get("numerics", "-") for m in ms]),
        " and ".join(sorted({str(m.get("cpu_model")) for m in ms})),
        _span([round(m.get("cpu_s", 0)) for m in ms], "%d"))


def commit(top, dirs, msg):
    """Commit dirs alone; on failure unstage them and say git's reason."""
    try:
        git(top, "add", "--", *dirs)
        git(top, "commit", "-q", "-m", msg, "--", *dirs)
        return True
    except subprocess.CalledProcessError as e:
        git(top, "reset", "-q", "--", *dirs, check=False)
        print("commit_runs: git %s failed: %s" % (e.cmd[1], (e.stderr or e.stdout).strip()),
              file=sys.stderr)
        return False


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("study", choices=sorted(PLANS))
    p.add_argument("--root", help="the results root (default: results/ of this checkout)")
    p.add_argument("--plan", help="the study's plan (default %s)" % ", ".join(
        "%s: %s" % kv for kv in sorted(PLANS.items())))
    p.add_argument("--dry-run", action="store_true", help="say what would be committed")
    a = p.parse_args(argv)
    try:
        top = git(a.root or os.getcwd(), "rev-parse", "--show-toplevel").strip()
    except (OSError, subprocess.CalledProcessError):
        p.error("%s is not inside a git checkout" % (a.root or os.getcwd()))
    root = os.path.realpath(a.root or os.path.join(top, "results"))
    if not os.path.isdir(root):
        p.error("results root %s is not a directory" % root)
    plan = planmod.load(a.plan or os.path.join(top, PLANS[a.study]))
    verdict, notes = study_verdicts(a.study, plan, root)
    cells, left = {}, []
    for d in new_runs(top, root, suites_of(a.study)):
        why = verdict.get(os.path.realpath(d))
        if why is None:  # the reader read no run here: its note says why
            why = next((n for n in notes if d in n), "not read as a run of the study")
        if why:
            left.append((d, why))
        else:
            cells.setdefault(os.path.dirname(d), []).append(d)
    ok = True
    for cell_dir, dirs in sorted(cells.items()):
        msg = message(top, cell_dir, dirs)
        if a.dry_run:
            print("would commit: " + msg)
        elif commit(top, dirs, msg):
            print("committed: " + msg)
        else:
            ok = False
    for d, why in left:
        print("left: %s: %s" % (os.path.relpath(d, top), why))
    return 0 if ok and not left else 1


if __name__ == "__main__":
    sys.exit(main())
