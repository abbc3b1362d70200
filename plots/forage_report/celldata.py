"""Runs to the plan's cells and per-seed measures: {cell: {measure: array over seeds}}.

A run belongs to a plan cell by its manifest's config (approach, lifetime split, learning
rate) and training episodes, never by suite or cell names. Which runs count in the
confirmatory study is forage_report.confirmatory's question."""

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
    if not isinstance(episodes, int) or isinstance(episodes, bool):
        return False  # unknown training: neither a main cell nor a timing round
    if episodes != (TIMING_EPISODES if cell.suite == "timing" else MAIN_EPISODES) \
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


def gather(plan, runs, lr, episodes=None, step="wall", split=None, tuned=None, need=None,
           skipped=None):
    """{cell: {measure: array over seeds (sorted by seed)}} and {cell: [seeds]} for the
    plan's cells (and cell@tuned at tuned[approach], when given) from runs. need: {cell:
    measures}; a run without one of its cell's is left out, and listed in skipped as
    (run, why)."""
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
        if need:
            lacking = [sorted(set(need.get(name, ())) - set(p)) for p in per]
            if skipped is not None:
                skipped += [(r, "no %s for cell %s" % (", ".join(m), name))
                            for r, m in zip(mine, lacking) if m]
            mine = [r for r, m in zip(mine, lacking) if not m]
            per = [p for p, m in zip(per, lacking) if not m]
            if not mine:
                continue
        data[name] = {m: np.array([p[m] for p in per if m in p]) for m in planmod.MEASURES}
        seeds[name] = [r.seed for r in mine]
    return data, seeds
