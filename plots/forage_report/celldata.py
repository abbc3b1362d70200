"""Runs to the plan's cells and per-seed measures: {cell: {measure: array over seeds}}.

A run belongs to a plan cell by its manifest's config (approach, lifetime split, learning
rate, training episodes), never by suite or cell names. Confirmatory runs must also carry
the plan's sha256, a seed the plan names, the plan's evaluation episodes, the portable
numerics and a clean commit; the runs that do not are listed with the reason."""

import math

import numpy as np

import forage_results as R

from . import plan as planmod

MAIN_EPISODES, TIMING_EPISODES = 400, 20


def _close(a, b):
    return a is not None and b is not None and math.isclose(float(a), float(b), rel_tol=1e-9)


def matches(cell, run, lr, split=None):
    """Whether run is one of cell's runs at learning rate lr. split: the (lifetimes,
    episodes per lifetime) that stands for sharing-10x40 (a smaller world's own split)."""
    if run.approach != cell.approach or not _close(run.lr, lr):
        return False
    episodes = run.manifest.get("training_episodes")
    timing = cell.suite == "timing"
    if episodes is not None and int(episodes) != (TIMING_EPISODES if timing else MAIN_EPISODES) \
            and split is None:
        return False
    if cell.approach == "sharing":
        want = (cell.lifetimes, cell.episodes_per_lifetime)
        if split is not None and want == (10, 40):
            want = split
        return (run.lifetimes, run.epl) == tuple(want)
    return True


def run_measures(run, episodes=None, step="wall"):
    """{measure: value} of one run; episodes: only the first `episodes` evaluation
    episodes (the worlds are prefix-stable); step: "wall" (timing.csv) or "cpu" (cost.csv)
    milliseconds per step."""
    out = {}
    pa = R.eval_per_agent(run)
    if pa is not None:
        team, adv = pa[0][:episodes], pa[1][:episodes]
        out["win_rate"] = 100.0 * float(np.mean(team > adv))
        out["lead"] = float(np.mean(team - adv))
        out["collection"] = float(np.mean(team))
    g = R.explorer_gap(run)
    if g is not None:
        out["explorer_gap"] = g[0]
    ms = R.step_wall_ms(run) if step == "wall" else R.step_cpu_ms(run)
    if ms is not None:
        out["step_ms"] = ms
    return out


def gather(plan, runs, lr, episodes=None, step="wall", split=None, tuned=None):
    """{cell: {measure: array over seeds (sorted by seed)}} and {cell: [seeds]} for the
    plan's cells (and cell@tuned at tuned[approach], when given) from runs."""
    cells = dict(plan.cells)
    rates = {name: lr for name in cells}
    for name, cell in plan.cells.items():
        if tuned and cell.approach in tuned:
            cells[name + planmod.TUNED] = cell
            rates[name + planmod.TUNED] = tuned[cell.approach]
    data, seeds = {}, {}
    for name, cell in cells.items():
        mine = sorted((r for r in runs if matches(cell, r, rates[name], split)),
                      key=lambda r: r.seed)
        if not mine:
            continue
        per = [run_measures(r, episodes, step) for r in mine]
        data[name] = {m: np.array([p[m] for p in per if m in p]) for m in planmod.MEASURES}
        seeds[name] = [r.seed for r in mine]
    return data, seeds


def confirmatory_problem(plan, run, timing=False):
    """Why a run cannot count as confirmatory under the plan, or "" when it can."""
    m = run.manifest
    if m.get("plan_sha256") != plan.sha256:
        return "plan_sha256 %s is not this plan's" % (m.get("plan_sha256") or "missing")
    seeds = plan.raw["timing"]["seeds"] if timing else plan.seeds
    if run.seed not in seeds:
        return "seed %s is not one the plan names" % run.seed
    if not timing and run.eval_episodes != plan.eval_episodes:
        return "%d evaluation episodes, the plan says %d" % (run.eval_episodes, plan.eval_episodes)
    if m.get("numerics") != "portable":
        return "numerics %s, the plan needs portable" % m.get("numerics")
    if str(m.get("git_commit", "")).endswith("-dirty") or not m.get("git_commit"):
        return "commit %s is not a clean commit" % (m.get("git_commit") or "missing")
    return ""


def confirmatory_runs(plan, runs):
    """(the runs that count, [(run, why)] of the others, the commits of those that
    count). A plan run is a timing run when it trained TIMING_EPISODES episodes."""
    keep, dropped = [], []
    for r in runs:
        timing = int(r.manifest.get("training_episodes") or 0) == TIMING_EPISODES
        why = confirmatory_problem(plan, r, timing)
        (dropped.append((r, why)) if why else keep.append(r))
    commits = sorted({r.manifest.get("git_commit") for r in keep})
    return keep, dropped, commits
