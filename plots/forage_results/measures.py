"""Per-run numbers read from a run's files: evaluation wins and collection, reward shares,
timing phases, and the rows of roles.csv."""

import math

import numpy as np

from . import schema
from .csvfile import ROLES, read_file, rows_of


def eval_per_agent(run):
    """(team, adversaries): resources collected per agent in each evaluation episode
    (team total / team size, adversary total / adversary count), or None."""
    e = run.eval
    if e is None or "team_resources" not in e or "adversary_resources" not in e:
        return None
    if len(e["team_resources"]) == 0:
        return None
    return e["team_resources"] / run.n_team, e["adversary_resources"] / run.n_adv


def eval_wins(run):
    """(team wins, adversary wins, episodes) over the evaluation episodes. A team win is an
    episode where the team collects more than the adversaries (the runner's `success`), an
    adversary win one where the adversaries collect more; ties count for neither."""
    e = run.eval
    if e is None or "team_resources" not in e or len(e["team_resources"]) == 0:
        return None
    team, adv = e["team_resources"], e["adversary_resources"]
    team_wins = float(np.sum(team > adv))
    return team_wins, float(np.sum(adv > team)), len(team)


def reward_shares(run):
    """{agent name: (share_c, share_e, share_a)} from rewards.csv (training totals), with
    shares = r_c, r_e, r_a over their sum (r_e and r_a already carry Rc * we and Rc * wa).
    Agent 0 is the leader, agent i the i-th ally. Agents with zero total are NaN."""
    r = run.rewards
    if r is None or not all(c in r for c in ("agent", "r_c", "r_e", "r_a")):
        return None
    out = {}
    for i in range(len(r["agent"])):
        a = int(r["agent"][i])
        name = "leader" if a == 0 else "ally%d" % a
        parts = np.array([r["r_c"][i], r["r_e"][i], r["r_a"][i]], dtype=float)
        tot = parts.sum()
        out[name] = tuple(parts / tot) if tot > 0 else (math.nan,) * 3
    return out


def shaping_ra_shares(run):
    """{agent name: Ra / (Re + Ra)} from rewards.csv (training totals): the share of Ra in
    the proximity reward alone (the paper's "balanced reward distribution from Ra and Re"
    may mean this), NaN where Re + Ra is 0."""
    s = reward_shares(run)
    if s is None:
        return None
    return {a: (v[2] / (v[1] + v[2]) if v[1] + v[2] > 0 else math.nan) for a, v in s.items()}


def timing_phases(run):
    """{phase: {'count', and every timing column (mean_s, var_s, p50_s, p99_s)}} from
    timing.csv, in its order; {} without the file. Timing columns are those schema.json
    says are timing (their names end in its timing suffix)."""
    t = run.timing
    if t is None or "phase" not in t:
        return {}
    cols = [k for k in t if k == "count" or schema.SCHEMA.is_timing_column(k)]
    out = {}
    for i, p in enumerate(t["phase"]):
        out.setdefault(str(p), {k: float(t[k][i]) for k in cols})
    return out


def timing_row(run, phase="step"):
    """The count and timing columns of one timing.csv phase, or None."""
    return timing_phases(run).get(phase)


def read_roles(path):
    """roles.csv (a file, or a run directory holding one) -> list of row dicts with
    ``phase`` and ``role`` strings, ``agent`` and ``episodes`` ints, every other column a
    float (NaN when empty) and ``resources_per_episode``. None when the file is missing or
    has no rows."""
    rows = []
    for r in rows_of(read_file(path, ROLES)):
        if not r.get("phase"):
            continue
        d = {"phase": r["phase"], "role": r.get("role", ""), "agent": int(r["agent"])}
        eps = r.get("episodes", math.nan)
        d["episodes"] = 0 if math.isnan(eps) else int(eps)
        for k, v in r.items():
            if k not in d:
                d[k] = v
        eps = d["episodes"]
        d["resources_per_episode"] = d.get("resources", math.nan) / eps if eps > 0 else math.nan
        rows.append(d)
    return rows or None


def explorer_gap(run, of="total"):
    """(G, top ally's Ra share, top ally's name) in percentage points of the training
    reward, or None: G is the highest ally's Ra share minus the highest Ra share of the
    other team agents (leader included). of: "total" (Ra's share of the whole reward) or
    "shaping" (Ra's share of Re + Ra)."""
    s = reward_shares(run) if of == "total" else shaping_ra_shares(run)
    if not s:
        return None
    share = (lambda v: v[2]) if of == "total" else (lambda v: v)
    a = {name: 100.0 * share(v) for name, v in s.items() if not math.isnan(share(v))}
    allies = {k: v for k, v in a.items() if k != "leader"}
    if not allies or len(a) < 2:
        return None
    top = max(sorted(allies), key=lambda k: allies[k])
    rest = max(v for k, v in a.items() if k != top)
    return a[top] - rest, a[top], top


def step_wall_ms(run):
    """Mean wall milliseconds of a training step (timing.csv, phase step), or None."""
    t = timing_row(run, "step")
    return None if t is None else 1000.0 * t["mean_s"]


def step_cpu_ms(run):
    """CPU milliseconds of training per training step (cost.csv), or None."""
    c = run.cost
    if not c or not c.get("train_cpu_s") or not c.get("training_steps"):
        return None
    return 1000.0 * c["train_cpu_s"] / c["training_steps"]
