"""Role metrics of forage runs: reward shares, the role-differentiation index, behaviour.

Reads the ``roles.csv`` the C++ runner writes into every run directory (columns
``phase,agent,role,episodes,resources,r_c,r_e,r_a,share_c,share_e,share_a,
mean_d_adversary,mean_d_teammate,cells_per_episode``; one row per team agent and phase,
``train`` or ``eval``; shares are fractions of the agent's total reward, empty when the
agent earned nothing), through plots/forage_results (read_roles).

Per run and phase:

* the reward shares (Rc, we Re, wa Ra as fractions of the agent's total) per team agent;
* the explorer index: the highest ``share_a`` among the team agents minus the second
  highest, in percentage points, with the agent id of the top one; the disruptor index:
  the same for ``share_e``. Agents without a share (no reward at all) are left out; with
  fewer than two agents left the index is undefined (NaN);
* the paper's role claim: it holds when the explorer index is above 10 points (Ally 1's
  78.64% Ra share, "more than 10% greater than the next highest").

Note: claims.py's claim (c) compares the top *ally* with every other team agent; the index
here ranks all team agents, leader included, so the two agree whenever an ally is on top.

CLI::

    python3 -m forage_report roles --root results [--out results/roles_index.csv]

writes one row per complete run and phase (see COLUMNS).
"""

import argparse
import csv
import math
import os

import forage_results as R

PHASES = ("train", "eval")
CLAIM_PP = 10.0  # the paper's test: the explorer stands more than 10 points above the next
SHARES = ("share_c", "share_e", "share_a")
BEHAVIOUR = ("resources_per_episode", "mean_d_adversary", "mean_d_teammate", "cells_per_episode")

HOLDS, NOT_HOLDS, NO_DATA = "holds", "does not hold", "no data"

COLUMNS = (["suite", "cell", "seed", "phase", "approach", "w_adversary", "w_ally", "sigma",
            "explorer_agent", "explorer_index_pts", "disruptor_agent", "disruptor_index_pts",
            "paper_role_claim"]
           + ["team_" + b for b in BEHAVIOUR]
           + ["explorer_mean_d_teammate", "others_mean_d_teammate",
              "disruptor_mean_d_adversary", "others_mean_d_adversary"]
           + ["agent%d_%s" % (i, c) for i in range(5) for c in SHARES + BEHAVIOUR])


def phase_rows(rows, phase):
    """{agent id: row} of one phase."""
    return {r["agent"]: r for r in rows or () if r["phase"] == phase}


def reward_shares(rows, phase):
    """{agent id: (share_c, share_e, share_a)} of one phase; NaN where the agent earned
    nothing."""
    return {a: tuple(r.get(s, math.nan) for s in SHARES) for a, r in sorted(phase_rows(rows, phase).items())}


def differentiation(values):
    """values: {agent id: share (fraction)}. Returns (top agent, index in percentage points):
    the highest share minus the second highest. NaN values are ignored; (None, NaN) with
    fewer than two agents left. A tie at the top has no top agent: (None, 0.0)."""
    v = sorted(((a, float(s)) for a, s in values.items() if s is not None and not math.isnan(s)),
               key=lambda t: (-t[1], t[0]))
    if len(v) < 2:
        return None, math.nan
    if v[0][1] == v[1][1]:
        return None, 0.0
    return v[0][0], 100.0 * (v[0][1] - v[1][1])


def claim(index_pts):
    """The paper's role test on an explorer index: holds / does not hold / no data."""
    if index_pts is None or math.isnan(index_pts):
        return NO_DATA
    return HOLDS if index_pts > CLAIM_PP else NOT_HOLDS


def _nanmean(xs):
    xs = [x for x in xs if x is not None and not math.isnan(x)]
    return sum(xs) / len(xs) if xs else math.nan


def role_index(rows, phase):
    """The index of one run and phase: a dict with explorer_agent, explorer_index_pts,
    disruptor_agent, disruptor_index_pts, paper_role_claim, the team means of the behaviour
    columns (team_*), the explorer's / disruptor's distance against the other agents' mean,
    and per agent its shares and behaviour (agent<i>_<column>). None when the phase has no
    rows."""
    by = phase_rows(rows, phase)
    if not by:
        return None
    ea, ei = differentiation({a: r.get("share_a", math.nan) for a, r in by.items()})
    da, di = differentiation({a: r.get("share_e", math.nan) for a, r in by.items()})
    out = {"explorer_agent": ea, "explorer_index_pts": ei, "disruptor_agent": da,
           "disruptor_index_pts": di, "paper_role_claim": claim(ei)}
    active = [r for r in by.values() if r["episodes"] > 0]
    for b in BEHAVIOUR:
        out["team_" + b] = _nanmean([r.get(b, math.nan) for r in active])

    def split(agent, col):
        if agent is None:
            return math.nan, math.nan
        return (by[agent].get(col, math.nan),
                _nanmean([r.get(col, math.nan) for a, r in by.items() if a != agent and r["episodes"] > 0]))

    out["explorer_mean_d_teammate"], out["others_mean_d_teammate"] = split(ea, "mean_d_teammate")
    out["disruptor_mean_d_adversary"], out["others_mean_d_adversary"] = split(da, "mean_d_adversary")
    for a, r in by.items():
        for c in SHARES + BEHAVIOUR:
            out["agent%d_%s" % (a, c)] = r.get(c, math.nan)
    return out


def run_index(run_dir):
    """{phase: role_index} of one run directory ({} without roles.csv)."""
    rows = R.read_roles(run_dir)
    out = {}
    for p in PHASES:
        x = role_index(rows, p) if rows else None
        if x is not None:
            out[p] = x
    return out


def explorer_index(run_dir, phase="train"):
    """(top agent, explorer index in points) of one run and phase, (None, NaN) when absent."""
    x = run_index(run_dir).get(phase)
    return (None, math.nan) if x is None else (x["explorer_agent"], x["explorer_index_pts"])


def trace_behaviour(rows):
    """The behaviour columns recomputed from trace rows (dicts with episode, step, agent,
    role, x, y, collected, as forage_results.read_trace gives), for the team agents:
    {agent: {"episodes", "resources", "resources_per_episode", "mean_d_adversary",
    "mean_d_teammate", "cells_per_episode"}}. At every step where a team agent has
    collected = 1, the Manhattan distance to the nearest adversary and to the nearest other
    team agent at that step's positions; cells = distinct cells the agent stood on in an
    episode (its start cell included). The runner computes the same from the evaluation
    episodes, so a run traced over all of them (run.trace_eval = run.eval_episodes) must
    agree with its roles.csv eval rows (a test checks this)."""
    team = ("leader", "ally")
    at = {}
    for r in rows:
        at.setdefault((r["episode"], r["step"]), []).append(r)
    acc = {}
    for (_, _), rs in at.items():
        for r in rs:
            if r["role"] not in team or r["collected"] != 1:
                continue
            a = acc.setdefault(r["agent"], {"resources": 0, "da": [], "dt": [], "parts": [0.0] * 3})
            a["resources"] += 1
            for i, k in enumerate(("r_c", "r_e", "r_a")):
                a["parts"][i] += float(r.get(k, 0.0))
            da = [abs(o["x"] - r["x"]) + abs(o["y"] - r["y"]) for o in rs if o["role"] not in team]
            dt = [abs(o["x"] - r["x"]) + abs(o["y"] - r["y"]) for o in rs
                  if o["role"] in team and o["agent"] != r["agent"]]
            if da:
                a["da"].append(min(da))
            if dt:
                a["dt"].append(min(dt))
    cells = {}
    for r in rows:
        if r["role"] in team:
            cells.setdefault(r["agent"], {}).setdefault(r["episode"], set()).add((r["x"], r["y"]))
    out = {}
    for agent, per_ep in sorted(cells.items()):
        a = acc.get(agent, {"resources": 0, "da": [], "dt": [], "parts": [0.0] * 3})
        n = len(per_ep)
        tot = sum(a["parts"])
        shares = {s: (p / tot if tot > 0 else math.nan) for s, p in zip(SHARES, a["parts"])}
        out[agent] = dict(shares, **{
            "episodes": n, "resources": a["resources"],
            "resources_per_episode": a["resources"] / n if n else math.nan,
            "mean_d_adversary": sum(a["da"]) / len(a["da"]) if a["da"] else math.nan,
            "mean_d_teammate": sum(a["dt"]) / len(a["dt"]) if a["dt"] else math.nan,
            "cells_per_episode": sum(len(c) for c in per_ep.values()) / n if n else math.nan,
        })
    return out


def index_rows(root):
    """Rows (dicts over COLUMNS) for every complete run under root with a roles.csv, sorted
    by suite, cell, seed, phase. Copies (same_as) are listed under their own suite/cell."""
    out = []
    # Runs that are not complete have no roles to index: skipped without a note.
    runs, _ = R.complete_runs(root)
    for run in runs:
        d, m = run.path, run.manifest
        idx = run_index(d)
        if not idx:
            R.note("%s: no roles.csv, skipped" % d)
            continue
        cfg = m.get("config") or {}
        parts = os.path.normpath(os.path.relpath(d, root)).split(os.sep)
        base = {"suite": m.get("suite", parts[0] if len(parts) > 2 else ""),
                "cell": m.get("cell", parts[-2] if len(parts) > 1 else ""),
                "seed": m.get("seed", ""), "approach": m.get("approach", ""),
                "w_adversary": cfg.get("reward", {}).get("w_adversary", ""),
                "w_ally": cfg.get("reward", {}).get("w_ally", ""),
                "sigma": cfg.get("mutation", {}).get("sigma", "")}
        for p in PHASES:
            if p in idx:
                row = dict(base, phase=p)
                row.update(idx[p])
                out.append(row)
    order = {p: i for i, p in enumerate(PHASES)}
    return sorted(out, key=lambda r: (str(r["suite"]), str(r["cell"]), int(r["seed"] or 0), order[r["phase"]]))


def _fmt(v):
    if v is None:
        return ""
    if isinstance(v, float):
        return "" if math.isnan(v) else "%.6g" % v
    return str(v)


def write_index(rows, path):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    tmp = path + ".tmp"
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        for r in rows:
            w.writerow([_fmt(r.get(c)) for c in COLUMNS])
    os.replace(tmp, path)


def add_arguments(p):
    p.add_argument("--root", required=True, help="results root (<suite>/<cell>/seed-<k>/)")
    p.add_argument("--out", help="CSV to write (default ROOT/roles_index.csv)")


def run(a):
    if not os.path.isdir(a.root):
        R.note("results root %s does not exist; nothing written" % a.root)
        return 0
    rows = index_rows(a.root)
    out = a.out or os.path.join(a.root, "roles_index.csv")
    write_index(rows, out)
    holds = sum(1 for r in rows if r["paper_role_claim"] == HOLDS)
    print("%s: %d rows (%d runs); role claim holds in %d" % (out, len(rows),
          len({(r["suite"], r["cell"], r["seed"]) for r in rows}), holds))
    return 0


def main(argv=None):
    p = argparse.ArgumentParser(prog="forage_report roles", description=__doc__.split("\n")[0])
    add_arguments(p)
    return run(p.parse_args(argv))
