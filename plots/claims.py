#!/usr/bin/python3
"""Check the paper's claims against a forage results root and write the report.

    /usr/bin/python3 plots/claims.py --root results --out results/claims [--compare-split 10,40]

Writes OUT.md (the report), OUT.csv (one row per claim and learning rate) and cost.csv
beside them (the cost of training per approach). Every claim is evaluated at SPEC's default
learning rate (0.001) and at the paper's 0.01, side by side, from the seeds of each cell:
the unit of replication is the seed, and every interval is a percentile bootstrap 95% CI
over seeds (scipy.stats.bootstrap, forage_results.N_BOOT resamples, fixed numpy Generator
seed, so the report is deterministic).

Verdicts: `holds`, `does not hold`, `not significant` (the CI straddles the threshold, or
there is a single seed and so no CI), and `no data`. Each claim's rule is printed in the
report. Beside the verdict, every claim about a difference or a trend (b1-b3, d1-d3, x1)
has an equivalence verdict against a margin delta fixed by rule (EQUIV_RULES, stated in the
report before any number): `equivalent` (no effect of delta or more), `not equivalent`,
`undecided`; and, while it is undecided, the seeds per cell that would decide it at the
present estimate and spread (SEEDS_RULE). Nothing here is tuned toward the paper: a claim
that does not reproduce is reported as not holding.
"""

import argparse
import csv
import datetime
import math
import os
import sys

import numpy as np
from scipy import stats as sps

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import forage_results as R  # noqa: E402
import pareto  # noqa: E402
import roles  # noqa: E402

HOLDS, FAILS, NS, NODATA = "holds", "does not hold", "not significant", "no data"
EQUIV, NOT_EQUIV, UNDECIDED = "equivalent", "not equivalent", "undecided"
LRS = (0.001, 0.01)
EXPLORER_GAP_PP = 10.0
RATIO_BAND = (0.15, 0.25)

RULES = {
    "a": "Per split: W = mean over seeds of the team's evaluation wins (episodes where the team "
         "collects more than the adversaries), M = mean over seeds of (team - adversary) "
         "resources per agent per evaluation episode. Wins part: holds if the CI lower bound of "
         "W > E/2 (E evaluation episodes), does not hold if the CI upper bound <= E/2. "
         "Collection part: holds if the CI lower bound of M > 0, does not hold if the upper "
         "bound <= 0. A split holds if both parts hold, does not hold if either does not hold, "
         "else not significant. The overall row (every split) holds if every split holds and "
         "does not hold if any split does not hold.",
    "b1": "Splits ordered by sharing frequency (number of lifetimes). Least-squares slope of W "
          "(mean wins) against log2(lifetimes) over every split except the most frequent one, "
          "bootstrapped by resampling the seeds of each split: holds if the CI lower bound > 0, "
          "does not hold if the CI upper bound <= 0.",
    "b2": "D = W(best of the other splits, by mean) - W(most frequent split): holds if the CI "
          "lower bound of D > 0, does not hold if the upper bound <= 0.",
    "b3": "B = the interior split (neither the least nor the most frequent) with the highest "
          "mean W; D1 = W(B) - W(least frequent), D2 = W(B) - W(most frequent): holds if both CI "
          "lower bounds > 0, does not hold if either CI upper bound <= 0, else not significant. "
          "(B is chosen on the same data, which slightly favours the claim.)",
    "c": "Training reward totals (rewards.csv) at the comparison split. Per seed, each team "
         "agent's Ra share = Rc wa Ra / (Rc + Rc we Re + Rc wa Ra); G = highest ally Ra share "
         "minus the highest Ra share of the other four team agents (leader included), in "
         "percentage points. Holds if the CI lower bound of mean G > 10, does not hold if the "
         "CI upper bound <= 10. The count of seeds with G > 10 is reported.",
    "d1": "Team wins per approach (sharing at the comparison split). Holds if the CIs of both "
          "MARL - sharing and MARL - centralised have lower bound > 0; does not hold if either "
          "upper bound <= 0; else not significant.",
    "d2": "Team resources per agent per evaluation episode (mean over episodes, per seed). "
          "Holds if the CIs of both sharing - MARL and sharing - centralised have lower bound > "
          "0; does not hold if either upper bound <= 0; else not significant.",
    "d3": "D = team wins (centralised) - team wins (sharing). 'Equal' means the 95% CI of D "
          "includes 0: holds if it does, does not hold if it excludes 0. (With few seeds this "
          "is a weak test: absence of a difference, not evidence of equality.)",
    "x1": "D = team wins (shared-dqn) - team wins (sharing at the comparison split): holds if "
          "the CI lower bound > 0, does not hold if the upper bound <= 0, else not "
          "significant. Both make one update every update_every steps (the same compute); "
          "shared-dqn trains on every agent's transitions, sharing on the leader's.",
    "e1": "Ratio of CPU time per training step (cost.csv: train_cpu_s / training_steps) "
          "sharing / MARL, CI by resampling the seeds of each approach: holds if the CI overlaps "
          "[0.15, 0.25], does not hold if it lies wholly outside. CPU time, not wall time, so "
          "that other work sharing the machine does not count (its wall-time ratio, and the "
          "quiet timing suite's when ROOT/timing holds it, are in the detail). Only the runs "
          "made together: one CPU model (manifest cpu_model) and the seeds every approach has "
          "on it; seeds added to some cells later may have run on other hardware.",
    "e2": "The same CPU time per training step: holds if the CIs of both sharing - centralised "
          "and MARL - centralised have lower bound > 0; does not hold if either upper bound "
          "<= 0; else not significant. The same seeds as e1.",
}

# Equivalence margins: fixed by these rules, from the design of the runs (E, the world), never
# from a measured difference. Appended to RULES (and so printed with each claim's rule).
WINS_MARGIN = "delta = E/10 wins (a tenth of the evaluation episodes)"
EQUIV_RULES = {
    "b1": "delta = (E/10) / (max - min of log2(lifetimes) over the splits in the fit): the slope "
          "that changes W by E/10 across the whole range fitted. Equivalent if the slope's CI "
          "lies inside (-delta, delta).",
    "b2": WINS_MARGIN + "; equivalent if the CI of D lies inside (-delta, delta).",
    "b3": WINS_MARGIN + "; per part, equivalent if its CI lies inside (-delta, delta); the "
          "claim (both parts needed) is equivalent if either part is, not equivalent if both "
          "are, else undecided.",
    "d1": WINS_MARGIN + "; per difference, equivalent if its CI lies inside (-delta, delta); "
          "the claim (both needed) is equivalent if either difference is, not equivalent if "
          "both are, else undecided.",
    "d2": "delta = a tenth of an equal share of an episode's resources, density x size^2 / "
          "(1 + allies + adversaries) / 10 resources per agent per episode; per difference, "
          "equivalent if its CI lies inside (-delta, delta); the claim (both needed) is "
          "equivalent if either difference is, not equivalent if both are, else undecided.",
    "d3": WINS_MARGIN + "; equivalent if the CI of D lies inside (-delta, delta): the test of "
          "equality that the verdict's 'CI includes 0' is not.",
    "x1": WINS_MARGIN + "; equivalent if the CI of D lies inside (-delta, delta).",
}
for _k, _v in EQUIV_RULES.items():
    RULES[_k] += " Equivalence: " + _v

EQUIV_RULE = (
    "a difference (or b1's slope) is `equivalent` - no effect of delta or more - when its "
    "95% CI lies inside (-delta, delta), `not equivalent` when the CI lies wholly outside it "
    "(an effect of delta or more, of either sign), else `undecided` (also with one seed: no "
    "CI). delta is fixed by rule before any number, from the design, never from the measured "
    "difference: " + WINS_MARGIN + " for the claims on wins (b2, b3, d1, d3, x1); for b1's "
    "slope, (E/10) / (the range of log2(lifetimes) over the splits fitted), the slope that "
    "changes wins by E/10 across that range; for the collection claim d2, a tenth of an equal "
    "share of an episode's resources, density x size^2 / (1 + allies + adversaries) / 10 per "
    "agent per episode. Conjunctions (b3, d1, d2 need both their differences above 0): "
    "equivalent when either part is equivalent (the claimed effect is absent, at size delta, "
    "from a part the claim needs), not equivalent when both are, else undecided. Claims a, c "
    "(thresholds, not differences) and e1, e2 (measured time) have no margin.")
SEEDS_RULE = (
    "for a claim with a margin that is still undecided - its verdict neither holds nor does "
    "not hold and it is not equivalent (for d3, whose verdict only asks whether the CI "
    "includes 0: neither does not hold nor equivalent) - the seeds per cell that would decide "
    "it if the estimate stayed where it is and the seed-to-seed spread stayed as measured. "
    "Approximation: the CI's half-width at m seeds per cell is z SE sqrt(n/m), SE the "
    "bootstrap standard error at the present n seeds (the fewest of the cells compared), "
    "z = scipy.stats.norm.ppf(0.975) = 1.96; "
    "m is the smallest count above n at which it falls below |estimate| (deciding the "
    "direction) or below delta - |estimate| (deciding equivalence), whichever is smaller. A "
    "conjunction is decided at the first count at which one part alone decides it (a part "
    "whose estimate is <= 0 gets its direction, so it does not hold; or a part becomes "
    "equivalent), or else when every undecided part is decided (the largest of their "
    "counts). A projection, not a promise: the estimate moves as seeds are added, "
    "and the percentile CI is a little narrow at few seeds, so the counts are optimistic; "
    "where the cells compared have unequal seeds, the count is of the cell with the fewest "
    "and treats the others as growing with it, so it is more optimistic still.")
Z_CI = float(sps.norm.ppf(0.5 + 0.95 / 2.0))

PAPER = {
    "a": "All cases of model sharing outperform the adversarial agents, all winning more than "
         "50% of games and averaging more resources collected per agent.",
    "b1": "Performance rises with model-sharing frequency ...",
    "b2": "... but the highest frequency (20 x 20) does not continue the trend ...",
    "b3": "... which suggests an optimal frequency exists.",
    "c": "In 10 x 40, Ally 1 receives 78.64% of its total reward from Ra, more than 10% greater "
         "than the next highest (an explorer emerges).",
    "d1": "MARL shows the highest team success.",
    "d2": "Single-agent learning (model sharing) has the highest mean resource collection.",
    "d3": "Centralised DQN performs equally to single-agent learning in success rate.",
    "x1": "Beyond the paper: not a claim of the paper. Parameter sharing (one network every "
          "agent acts on and trains, the standard MARL baseline) at model sharing's compute.",
    "e1": "The single-agent step time is about 20% of MARL's.",
    "e2": "Centralised DQN is the fastest per step.",
}


# ------------------------------------------------------------------------ verdict rules

def verdict_greater(ci, threshold):
    """'value > threshold': holds if CI lo > t, does not hold if CI hi <= t."""
    if ci is None or ci.n == 0 or math.isnan(ci.est):
        return NODATA
    if not ci.defined():
        return NS
    if ci.lo > threshold:
        return HOLDS
    if ci.hi <= threshold:
        return FAILS
    return NS


def verdict_all(verdicts):
    """Conjunction: does not hold if any part does not hold, holds if all hold."""
    verdicts = list(verdicts)
    if not verdicts or any(v == NODATA for v in verdicts):
        return NODATA
    if any(v == FAILS for v in verdicts):
        return FAILS
    if all(v == HOLDS for v in verdicts):
        return HOLDS
    return NS


def verdict_equal(ci):
    """'equal': holds if the CI of the difference includes 0."""
    if ci is None or ci.n == 0 or math.isnan(ci.est):
        return NODATA
    if not ci.defined():
        return NS
    return HOLDS if ci.lo <= 0.0 <= ci.hi else FAILS


def verdict_overlap(ci, band):
    """Holds if the CI overlaps [band lo, band hi]."""
    if ci is None or ci.n == 0 or math.isnan(ci.est):
        return NODATA
    if not ci.defined():
        return NS
    return HOLDS if ci.lo <= band[1] and ci.hi >= band[0] else FAILS


def verdict_equivalent(ci, delta):
    """No effect of delta or more: equivalent if the CI lies inside (-delta, delta), not
    equivalent if it lies wholly outside, else undecided (also without a CI)."""
    if ci is None or ci.n == 0 or math.isnan(ci.est) or delta is None or math.isnan(delta):
        return NODATA
    if not ci.defined():
        return UNDECIDED
    if -delta < ci.lo and ci.hi < delta:
        return EQUIV
    if ci.lo >= delta or ci.hi <= -delta:
        return NOT_EQUIV
    return UNDECIDED


def equivalence_all(verdicts):
    """A conjunction's equivalence: equivalent if any part is (the claim needs every part),
    not equivalent if every part is, else undecided."""
    verdicts = list(verdicts)
    if not verdicts or any(v == NODATA for v in verdicts):
        return NODATA
    if any(v == EQUIV for v in verdicts):
        return EQUIV
    if all(v == NOT_EQUIV for v in verdicts):
        return NOT_EQUIV
    return UNDECIDED


def seeds_routes(ci, delta):
    """(m_direction, m_equivalence): the smallest m > n seeds per cell at which Z_CI SE
    sqrt(n/m) < |est| (the CI then excludes 0) and < delta - |est| (the CI then lies inside
    (-delta, delta)), at the present estimate and spread (SEEDS_RULE); None for a route that
    no count reaches, both None without a measured spread (one seed, SE 0 or NaN)."""
    if ci is None or ci.n < 2 or math.isnan(ci.est) or not (ci.se > 0) or math.isinf(ci.se):
        return None, None
    e = abs(ci.est)

    def m(target):
        if not target > 0:
            return None
        return max(math.floor(ci.n * (Z_CI * ci.se / target) ** 2) + 1, ci.n + 1)

    return m(e), (m(delta - e) if delta is not None and not math.isnan(delta) else None)


def seeds_for(ci, delta):
    """Seeds per cell that would decide one difference (either route, the smaller count);
    None when neither route can be projected."""
    ms = [x for x in seeds_routes(ci, delta) if x is not None]
    return min(ms) if ms else None


def decide(r, parts, delta, equality=False):
    """Sets the row's delta, equivalence, equivalence_parts and seeds_to_decide. parts:
    [(name, CI)] (one for a single difference); equality: the claim is d3's 'equal' (the
    verdict asks whether the CI includes 0), else 'greater than 0'."""
    r["delta"] = delta
    eqs = [verdict_equivalent(ci, delta) for _, ci in parts]
    r["equivalence"] = eqs[0] if len(parts) == 1 else equivalence_all(eqs)
    if len(parts) > 1:
        r["equivalence_parts"] = ", ".join("%s %s" % (name, e) for (name, _), e in zip(parts, eqs))
    if r["verdict"] == NODATA or r["equivalence"] == NODATA:
        return r

    def decided(verdict, eq):
        if equality:
            return verdict == FAILS or eq == EQUIV
        return verdict in (HOLDS, FAILS) or eq == EQUIV

    if decided(r["verdict"], r["equivalence"]):
        return r
    r["undecided"] = True
    # A single difference: the smaller of its two routes. A conjunction: the first count at
    # which one part alone decides it (that part does not hold: its estimate is <= 0 and
    # the direction is decided; or it is equivalent), or else every undecided part is
    # decided (the largest of their counts).
    every, alone = [], []
    for (_, ci), eq in zip(parts, eqs):
        v = verdict_equal(ci) if equality else verdict_greater(ci, 0.0)
        if decided(v, eq):
            continue
        m_dir, m_eq = seeds_routes(ci, delta)
        every.append(seeds_for(ci, delta))
        alone += [m_eq] + ([m_dir] if ci.est <= 0 else [])
    counts = [x for x in alone if x is not None]
    if every and None not in every:
        counts.append(max(every))
    r["seeds_to_decide"] = min(counts) if counts else None
    return r


def wins_margin(E):
    return E / 10.0


def collection_margin(runs):
    """d2's delta: a tenth of an equal share of an episode's resources per agent."""
    env = runs[0].config.get("env", {})
    try:
        agents = 1 + int(env["allies"]) + int(env["adversaries"])
        return float(env["density"]) * float(env["size"]) ** 2 / agents / 10.0
    except (KeyError, TypeError, ValueError):
        return math.nan


# ------------------------------------------------------------------ per-seed quantities

def wins(runs):
    w = [R.eval_wins(r) for r in runs]
    return np.array([x[0] for x in w if x is not None], dtype=float)


def collection(runs):
    """Team resources per agent per evaluation episode, mean over episodes, per seed."""
    p = [R.eval_per_agent(r) for r in runs]
    return np.array([x[0].mean() for x in p if x is not None], dtype=float)


def margin(runs):
    p = [R.eval_per_agent(r) for r in runs]
    return np.array([x[0].mean() - x[1].mean() for x in p if x is not None], dtype=float)


def n_eval(runs):
    return max(r.eval_episodes for r in runs)


def step_means(runs):
    """Per run: mean wall seconds of a training step (timing.csv, phase step)."""
    t = [R.timing_row(r, "step") for r in runs]
    return np.array([x["mean_s"] for x in t if x is not None], dtype=float)


def step_cpu(runs):
    """Per run: CPU seconds of training per training step (cost.csv)."""
    c = [x.cost for x in runs]
    return np.array([x["train_cpu_s"] / x["training_steps"] for x in c
                     if x and x.get("train_cpu_s") and x.get("training_steps")], dtype=float)


def timing_suite_steps(root):
    """{approach: mean wall seconds of a training step} from ROOT/timing (suites/timing.toml,
    one run at a time on a quiet machine), or {} when it is not there."""
    d = os.path.join(root, "timing")
    if not os.path.isdir(d):
        return {}
    out = {}
    for r in R.load_root(d, quiet=True).runs:
        t = R.timing_row(r, "step")
        if t is not None:
            out.setdefault(r.approach, t["mean_s"])
    return out


def explorer_gaps(runs, of="total"):
    """Per seed: (G in percentage points, top ally Ra share %, name of the top ally). of:
    "total", Ra's share of the agent's whole reward (claim c's rule); "shaping", Ra's
    share of Re + Ra (the other reading of the paper's reward distribution)."""
    out = []
    for r in runs:
        s = R.reward_shares(r) if of == "total" else R.shaping_ra_shares(r)
        if not s:
            continue
        share = (lambda v: v[2]) if of == "total" else (lambda v: v)
        a = {name: 100.0 * share(v) for name, v in s.items() if not math.isnan(share(v))}
        allies = {k: v for k, v in a.items() if k != "leader"}
        if not allies or len(a) < 2:
            continue
        top = max(sorted(allies), key=lambda k: allies[k])
        rest = max(v for k, v in a.items() if k != top)
        out.append((a[top] - rest, a[top], top))
    return out


def slope_vs_log(xs, groups):
    """Bootstrap CI of the least-squares slope of the group means against xs."""
    x = np.asarray(xs, dtype=float)
    xc = x - x.mean()
    den = float((xc ** 2).sum())

    def stat(*means):  # K scalars (the estimate) or K arrays of B resampled means
        m = np.stack([np.asarray(v, dtype=float) for v in means])
        return np.tensordot(xc, m, axes=1) / den

    return R.bootstrap(groups, stat=stat)


# ----------------------------------------------------------------------------- claims

# Claims whose verdict rests on measured time (CPU per step): machine- and load-dependent,
# so `forage verify` shows them without counting them (the column `depends_on`).
TIMING_CLAIMS = ("e1", "e2")


def row(cid, lr, claim, measured, ci, n, verdict, detail=""):
    return {"id": cid, "depends_on": "timing" if cid.split(".")[0] in TIMING_CLAIMS else "results", "lr": lr, "claim": claim, "paper": PAPER[cid.split(".")[0]],
            "rule": RULES[cid.split(".")[0]], "measured": measured,
            "estimate": None if ci is None else ci.est, "ci_lo": None if ci is None else ci.lo,
            "ci_hi": None if ci is None else ci.hi, "n_seeds": n, "verdict": verdict,
            "detail": detail, "delta": None,
            "equivalence": NODATA if verdict == NODATA and cid in EQUIV_RULES else "",
            "seeds_to_decide": None}


def nodata(cid, lr, claim, why):
    return row(cid, lr, claim, "no data (%s)" % why, None, 0, NODATA)


def claims_a(res, lr):
    rows = []
    splits = res.sharing_splits(lr)
    verdicts = []
    for k in splits:
        runs = res.groups[k]
        E = n_eval(runs)
        w, m = R.mean_ci(wins(runs)), R.mean_ci(margin(runs))
        v = verdict_all([verdict_greater(w, E / 2.0), verdict_greater(m, 0.0)])
        verdicts.append(v)
        rows.append(row("a." + k.split(), lr, "sharing %d x %d wins > %g of %d and collects more "
                        "per agent than the adversaries" % (k.lifetimes, k.epl, E / 2.0, E),
                        "wins %s of %d; team - adversary per agent %s" % (w.fmt(1), E, m.fmt(2)),
                        w, len(runs), v))
    if not splits:
        return [nodata("a", lr, "every sharing split wins > half and out-collects", "no sharing runs")]
    n_hold = sum(v == HOLDS for v in verdicts)
    summary = row("a", lr, "every sharing split wins more than half of the evaluation episodes "
                  "and collects more per agent than the adversaries",
                  "%d of %d splits hold (%s)" % (n_hold, len(splits),
                                                 ", ".join(k.split() for k in splits)),
                  None, min(len(res.groups[k]) for k in splits), verdict_all(verdicts))
    return [summary] + rows


def claims_b(res, lr):
    splits = res.sharing_splits(lr)
    t1 = "team wins rise with sharing frequency (splits below the most frequent)"
    t2 = "the most frequent split wins less than the best other split"
    t3 = "an interior optimum: the best split is neither the least nor the most frequent"
    if len(splits) < 3:
        why = "%d sharing split(s) at this learning rate, need 3" % len(splits)
        return [nodata("b1", lr, t1, why), nodata("b2", lr, t2, why), nodata("b3", lr, t3, why)]
    W = [wins(res.groups[k]) for k in splits]
    means = [w.mean() for w in W]
    names = [k.split() for k in splits]
    n = min(len(w) for w in W)
    seq = ", ".join("%s %.1f" % (s, m) for s, m in zip(names, means))
    rows = []
    # b1: slope over every split but the most frequent.
    E = max(n_eval(res.groups[k]) for k in splits)
    lts = [math.log2(k.lifetimes) for k in splits[:-1]]
    sl = slope_vs_log(lts, W[:-1])
    span = max(lts) - min(lts)
    rows.append(decide(row("b1", lr, t1, "slope %s wins per doubling of lifetimes (mean wins: %s)"
                           % (sl.fmt(2), seq), sl, n, verdict_greater(sl, 0.0)),
                       [("slope", sl)], wins_margin(E) / span if span > 0 else math.nan))
    # b2: best of the others minus the most frequent.
    others = list(range(len(splits) - 1))
    b = max(others, key=lambda i: (means[i], -i))
    d = R.diff_ci(W[b], W[-1])
    rows.append(decide(row("b2", lr, t2, "W(%s) - W(%s) = %s" % (names[b], names[-1], d.fmt(1)),
                           d, n, verdict_greater(d, 0.0)), [("D", d)], wins_margin(E)))
    # b3: interior optimum.
    interior = list(range(1, len(splits) - 1))
    bi = max(interior, key=lambda i: (means[i], -i))
    d1, d2 = R.diff_ci(W[bi], W[0]), R.diff_ci(W[bi], W[-1])
    overall = int(np.argmax(means))
    v = verdict_all([verdict_greater(d1, 0.0), verdict_greater(d2, 0.0)])
    rows.append(decide(row("b3", lr, t3, "best by mean: %s; best interior %s: - %s = %s, - %s = %s"
                           % (names[overall], names[bi], names[0], d1.fmt(1), names[-1], d2.fmt(1)),
                           None, n, v),
                       [("D1 (- %s)" % names[0], d1), ("D2 (- %s)" % names[-1], d2)],
                       wins_margin(E)))
    return rows


def claims_c(res, lr, split):
    t = "in %d x %d one ally takes > 10 points more of its reward from Ra than any other team " \
        "agent" % split
    runs = res.get("sharing", lr, split)
    if not runs:
        return [nodata("c", lr, t, "no sharing %d x %d runs" % split)]
    g = explorer_gaps(runs)
    if not g:
        return [nodata("c", lr, t, "no rewards.csv")]
    gaps = np.array([x[0] for x in g])
    ci = R.mean_ci(gaps)
    top = R.mean_ci(np.array([x[1] for x in g]))
    k = int(np.sum(gaps > EXPLORER_GAP_PP))
    detail = ["top ally per seed: " + ", ".join(x[2] for x in g)]
    # The same test on Ra's share of Re + Ra alone (issue 14: both readings, everywhere).
    gs = explorer_gaps(runs, of="shaping")
    if gs:
        detail.append("of Re + Ra alone: G = %s points, top ally's Ra / (Re + Ra) %s%%, G > 10 "
                      "in %d of %d seeds" % (
                          R.mean_ci(np.array([x[0] for x in gs])).fmt(1),
                          R.mean_ci(np.array([x[1] for x in gs])).fmt(1),
                          int(np.sum(np.array([x[0] for x in gs]) > EXPLORER_GAP_PP)), len(gs)))
    # The role indices of roles.csv (plots/roles.py): the same test over every team agent,
    # in training and in evaluation, and the disruptor index (Re) beside it.
    for phase in ("train", "eval"):
        idx = [roles.run_index(r.path).get(phase) for r in runs]
        idx = [x for x in idx if x]
        if not idx:
            continue
        ex = R.mean_ci(np.array([x["explorer_index_pts"] for x in idx], dtype=float))
        di = R.mean_ci(np.array([x["disruptor_index_pts"] for x in idx], dtype=float))
        detail.append("roles.csv %s: explorer index %s points, disruptor index %s points" % (
            "training" if phase == "train" else "evaluation", ex.fmt(1), di.fmt(1)))
    return [row("c", lr, t, "G = %s points; top ally's Ra share %s%% (paper 78.64%%); explorer "
                "(G > 10) in %d of %d seeds" % (ci.fmt(1), top.fmt(1), k, len(g)), ci, len(g),
                verdict_greater(ci, EXPLORER_GAP_PP), detail="; ".join(detail))]


def claims_d(res, lr, split):
    t1, t2, t3 = ("MARL has the highest team success count",
                  "single-agent learning (sharing) has the highest mean collection",
                  "centralised has equal success to single-agent learning")
    g = dict(res.approach_groups(lr, split))
    missing = [a for a in R.PAPER_APPROACHES if a not in g]
    if missing:
        why = "missing: " + ", ".join(missing)
        return [nodata("d1", lr, t1, why), nodata("d2", lr, t2, why), nodata("d3", lr, t3, why)]
    n = min(len(v) for v in g.values())
    W = {a: wins(g[a]) for a in g}
    C = {a: collection(g[a]) for a in g}
    wm = ", ".join("%s %s" % (R.APPROACH_SHORT[a], R.mean_ci(W[a]).fmt(1)) for a in R.PAPER_APPROACHES)
    cm = ", ".join("%s %s" % (R.APPROACH_SHORT[a], R.mean_ci(C[a]).fmt(2)) for a in R.PAPER_APPROACHES)
    d1a, d1b = R.diff_ci(W["marl"], W["sharing"]), R.diff_ci(W["marl"], W["centralised"])
    d2a, d2b = R.diff_ci(C["sharing"], C["marl"]), R.diff_ci(C["sharing"], C["centralised"])
    d3 = R.diff_ci(W["centralised"], W["sharing"])
    E = max(n_eval(g[a]) for a in R.PAPER_APPROACHES)
    dw, dc = wins_margin(E), collection_margin(g["sharing"])
    return [
        decide(row("d1", lr, t1, "wins: %s; MARL - sharing %s, MARL - centralised %s"
                   % (wm, d1a.fmt(1), d1b.fmt(1)), None, n,
                   verdict_all([verdict_greater(d1a, 0), verdict_greater(d1b, 0)])),
               [("MARL - sharing", d1a), ("MARL - centralised", d1b)], dw),
        decide(row("d2", lr, t2, "per agent per episode: %s; sharing - MARL %s, sharing - "
                   "centralised %s" % (cm, d2a.fmt(2), d2b.fmt(2)), None, n,
                   verdict_all([verdict_greater(d2a, 0), verdict_greater(d2b, 0)])),
               [("sharing - MARL", d2a), ("sharing - centralised", d2b)], dc),
        decide(row("d3", lr, t3, "centralised - sharing wins = %s" % d3.fmt(1), d3, n,
                   verdict_equal(d3)), [("D", d3)], dw, equality=True),
    ]


def claims_x(res, lr, split):
    """Beyond the paper: parameter sharing against model sharing, where shared-dqn ran (a
    root without it has no row: it is not a claim of the paper)."""
    t = "parameter sharing (shared-dqn) wins more than model sharing (beyond the paper)"
    g = dict(res.approach_groups(lr, split))
    if "shared-dqn" not in g:
        return []
    if "sharing" not in g:
        return [nodata("x1", lr, t, "missing: " + ", ".join(
            a for a in ("sharing", "shared-dqn") if a not in g))]
    ws, wp = wins(g["sharing"]), wins(g["shared-dqn"])
    d = R.diff_ci(wp, ws)
    E = max(n_eval(g["sharing"]), n_eval(g["shared-dqn"]))
    return [decide(row("x1", lr, t, "wins: shared-dqn %s, sharing %s; shared-dqn - sharing %s"
                       % (R.mean_ci(wp).fmt(1), R.mean_ci(ws).fmt(1), d.fmt(1)), d,
                       min(len(g["sharing"]), len(g["shared-dqn"])), verdict_greater(d, 0)),
                   [("D", d)], wins_margin(E))]


def claims_e(res, lr, split, quiet_steps=None):
    t1, t2 = ("single-agent step time is about 20% of MARL's", "centralised is the fastest per step")
    g = dict(res.approach_groups(lr, split))
    # The time of runs made together only: one CPU model, the seeds every approach has on it.
    paper = [a for a in R.PAPER_APPROACHES if a in g]
    g = dict(zip(paper, R.common_seeds(g[a] for a in paper)))
    S = {a: step_cpu(g[a]) for a in g}
    W = {a: step_means(g[a]) for a in g}
    Q = quiet_steps or {}
    rows = []
    if "sharing" in S and "marl" in S and len(S["sharing"]) and len(S["marl"]):
        r = R.ratio_ci(S["sharing"], S["marl"])
        det = []
        if len(W["sharing"]) and len(W["marl"]):
            det.append("wall-time ratio of the same runs %s" % R.ratio_ci(W["sharing"],
                                                                        W["marl"]).fmt(3))
        if "sharing" in Q and "marl" in Q:
            det.append("quiet timing suite (one run at a time): %.3f" % (Q["sharing"] / Q["marl"]))
        rows.append(row("e1", lr, t1, "ratio %s (sharing %s ms, MARL %s ms of CPU per step)"
                        % (r.fmt(3), R.mean_ci(S["sharing"] * 1e3).fmt(3),
                           R.mean_ci(S["marl"] * 1e3).fmt(3)), r,
                        min(len(S["sharing"]), len(S["marl"])), verdict_overlap(r, RATIO_BAND),
                        detail="; ".join(det)))
    else:
        rows.append(nodata("e1", lr, t1, "need sharing and MARL costs"))
    if all(a in S and len(S[a]) for a in R.PAPER_APPROACHES):
        da, db = R.diff_ci(S["sharing"], S["centralised"]), R.diff_ci(S["marl"], S["centralised"])
        ms = ", ".join("%s %s ms" % (R.APPROACH_SHORT[a], R.mean_ci(S[a] * 1e3).fmt(3))
                       for a in R.PAPER_APPROACHES)
        det = ""
        if all(a in Q for a in R.PAPER_APPROACHES):
            det = "quiet timing suite, wall ms per step: " + ", ".join(
                "%s %.3f" % (R.APPROACH_SHORT[a], Q[a] * 1e3) for a in R.PAPER_APPROACHES)
        rows.append(row("e2", lr, t2, "CPU per step: %s; sharing - centralised %s ms, MARL - "
                        "centralised %s ms"
                        % (ms, R.CI(da.est * 1e3, da.lo * 1e3, da.hi * 1e3, da.n).fmt(3),
                           R.CI(db.est * 1e3, db.lo * 1e3, db.hi * 1e3, db.n).fmt(3)), None,
                        min(len(S[a]) for a in S),
                        verdict_all([verdict_greater(da, 0), verdict_greater(db, 0)]),
                        detail=det))
    else:
        rows.append(nodata("e2", lr, t2, "need costs of all three approaches"))
    return rows


def evaluate(res, lr, split, quiet_steps=None):
    """Every claim at one learning rate: list of row dicts."""
    return (claims_a(res, lr) + claims_b(res, lr) + claims_c(res, lr, split)
            + claims_d(res, lr, split) + claims_x(res, lr, split)
            + claims_e(res, lr, split, quiet_steps))


# ------------------------------------------------------------------------------ costs

COST_METRICS = ("train_cpu_s", "updates", "act_forwards", "bytes_shared", "central_obs_bytes",
                "training_steps", "parameters_trained")


def cost_rows(res, lrs, split):
    out = []
    for lr in lrs:
        groups = [(a, runs) for a, runs in res.approach_groups(lr, split)]
        groups += [("sharing", res.groups[k]) for k in res.sharing_splits(lr)
                   if (k.lifetimes, k.epl) != tuple(split)]
        # CPU seconds are compared between cells: runs made together (one CPU, common seeds).
        groups = list(zip([a for a, _ in groups], R.common_seeds(r for _, r in groups)))
        for a, runs in groups:
            costs = [r.cost for r in runs if r.cost]
            if not costs:
                continue
            d = {"approach": a, "split": runs[0].key.split() or "", "lr": lr,
                 "n_seeds": len(costs)}
            for m in COST_METRICS:
                v = np.array([c.get(m, math.nan) for c in costs], dtype=float)
                d[m] = float(np.nanmean(v)) if np.any(~np.isnan(v)) else math.nan
            d["bytes_communicated"] = d["bytes_shared"] + d["central_obs_bytes"]
            ci = R.mean_ci(np.array([c.get("train_cpu_s", math.nan) for c in costs]))
            d["train_cpu_s_lo"], d["train_cpu_s_hi"] = ci.lo, ci.hi
            out.append(d)
    return out


# ----------------------------------------------------------------------------- report

def fmt_num(v, digits=0):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return ""
    if digits == 0:
        return "{:,.0f}".format(v)
    return ("{:,.%df}" % digits).format(v)


# The machine facts the report shows: a selection of schema.json's bit-deciding and machine
# keys (the torch and BLAS that ran, the threads), checked against it.
REPORTED_FACTS = ("torch_version", "blas", "blas_core", "threads", "openblas_coretype")
R.schema.SCHEMA.check_named([(k, ("bit_deciding_keys", "machine_keys")) for k in REPORTED_FACTS],
                            "plots/claims.py")
# The CPU that ran them (provenance: it does not decide the bits, but it does the time).
REPORTED_PROVENANCE = ("cpu_model",)
R.schema.SCHEMA.check_named([(k, ("provenance_keys",)) for k in REPORTED_PROVENANCE],
                            "plots/claims.py")


def machine_facts(runs):
    facts = []
    for key in REPORTED_FACTS + REPORTED_PROVENANCE:
        vals = {}
        for r in runs:
            v = r.facts(("bit_deciding", "machine", "provenance")).get(key)
            vals[str(v)] = vals.get(str(v), 0) + 1
        facts.append((key, ", ".join("%s (%d runs)" % (v, n) if len(vals) > 1 else v
                                     for v, n in sorted(vals.items()))))
    return facts


def _utc(t):
    return t.strftime("%Y-%m-%d %H:%M UTC")


def run_times(runs):
    """When the runs were made, as the report says it: from the manifests' started_utc and
    finished_utc, never from file times (a fresh clone would give the clone's time). Runs
    whose manifests predate those keys are counted as not recorded. '' without runs."""
    if not runs:
        return ""
    first, last, missing = R.run_period(runs)
    if first is None:
        return " (when the runs were made is not recorded: none of the %d runs' manifests " \
               "has started_utc and finished_utc)" % missing
    said = " (runs made %s to %s, by their manifests" % (_utc(first), _utc(last))
    if missing:
        said += "; not recorded for %d of the %d runs" % (missing, len(runs))
    return said + ")"


def md_escape(s):
    return str(s).replace("|", "\\|").replace("\n", " ")


def fmt_delta(d):
    return "" if d is None or math.isnan(d) else "%.3g" % d


def equivalence_section(rows_by_lr, lrs, ids):
    """The report's table of equivalence verdicts and seeds to decide, and the list of the
    claims still undecided."""
    L = ["## Equivalence and seeds to decide", "",
         "Every claim about a difference or a trend, against its margin delta (the header's "
         "rule). Seeds to decide: per cell, for a claim still undecided, at the present "
         "estimate and spread (the header's approximation); empty for a decided claim.", "",
         "| id | " + " | ".join("lr %g: delta | equivalence | seeds to decide" % lr
                              for lr in lrs) + " |",
         "|---|" + "---|---|---|" * len(lrs)]
    undecided = []
    for cid in ids:
        if cid not in EQUIV_RULES:
            continue
        cells = []
        for lr in lrs:
            r = next((x for x in rows_by_lr[lr] if x["id"] == cid), None)
            if r is None:
                cells += ["-", NODATA, ""]
                continue
            eq = "**%s**" % r["equivalence"]
            if r.get("equivalence_parts"):
                eq += " (" + r["equivalence_parts"] + ")"
            n = r.get("seeds_to_decide")
            cells += [fmt_delta(r["delta"]), md_escape(eq), "" if n is None else str(n)]
            if r.get("undecided"):
                undecided.append((cid, lr, r))
        L.append("| %s | %s |" % (cid, " | ".join(cells)))
    L += ["", "### Undecided claims", ""]
    if not undecided:
        L.append("None: every claim with a margin is decided (holds, does not hold, or "
                 "equivalent) or has no data.")
        return L
    for cid, lr, r in undecided:
        n = r.get("seeds_to_decide")
        L.append("- %s at lr %g (%d seeds now, verdict %s, equivalence %s): %s" % (
            cid, lr, r["n_seeds"], r["verdict"], r["equivalence"],
            "about %d seeds per cell" % n if n is not None
            else "no count (no seed-to-seed spread measured)"))
    few = ["%s (lr %g, %d)" % (c, lr, r["seeds_to_decide"]) for c, lr, r in undecided
           if r.get("seeds_to_decide") is not None and r["seeds_to_decide"] <= 10]
    L.append("")
    L.append("Decided with 10 seeds per cell or fewer: %s." % (", ".join(few) if few else "none"))
    return L


def write_report(res, rows_by_lr, costs, split, out_md, root, lrs):
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    L = []
    L.append("# forage: the paper's claims, checked")
    L.append("")
    L.append("Produced %s by `plots/claims.py` from the results root `%s`%s." % (
        now, root, run_times(res.runs)))
    L.append("")
    L.append("- Runs: %d complete run directories, %d unique after deduplicating copies (same "
             "config_sha256), %d used." % (getattr(res, "n_found", len(res.runs)),
                                           getattr(res, "n_unique", len(res.runs)), len(res.runs)))
    if not res.runs:
        L.append("- No complete runs under this root: every claim below has no data.")
    for k, v in machine_facts(res.runs) if res.runs else []:
        L.append("- %s: %s" % (k, v))
    load = [r.cpu_s / r.wall_s for r in res.runs if r.cpu_s > 0 and r.wall_s > 0]
    if load:
        L.append("- Load: cpu_s / wall_s per run from %.2f to %.2f (median %.2f); 1.00 means the "
                 "run had its core to itself, lower means it waited for the CPU and its wall "
                 "times (Fig. 6) include that wait; claims e1-e2 use CPU time." % (
                     min(load), max(load), float(np.median(load))))
    L.append("- Comparison split for claims c-e (sharing): %d x %d." % split)
    L.append("- Statistics: seeds are the unit; 95%% CIs are percentile bootstraps over seeds "
             "(scipy.stats.bootstrap, method percentile, %d resamples, numpy Generator seed %d); "
             "differences and ratios between cells resample each cell's seeds independently."
             % (R.N_BOOT, R.BOOT_SEED))
    L.append("- Equivalence (the rule, fixed before any number of this report): " + EQUIV_RULE)
    L.append("- Seeds to decide: " + SEEDS_RULE)
    if res.runs:
        env = res.runs[0].config.get("env", {})
        L.append("- World: %s x %s grid, %s steps per episode, %s allies, %s adversaries, "
                 "%s training episodes, %s evaluation episodes." % (
                     env.get("size"), env.get("size"), env.get("steps"), env.get("allies"),
                     env.get("adversaries"), res.runs[0].config.get("run", {}).get("total_episodes"),
                     res.runs[0].eval_episodes))
    L.append("")
    L.append("## Seeds per cell")
    L.append("")
    L.append("| cell | " + " | ".join("lr %g" % lr for lr in lrs) + " |")
    L.append("|---|" + "---|" * len(lrs))
    labels = []
    for k in res.keys():
        lab = k.label()
        if lab not in labels:
            labels.append(lab)
    for lab in labels:
        cells = []
        for lr in lrs:
            runs = [rs for k, rs in res.groups.items() if k.label() == lab and np.isclose(k.lr, lr)]
            cells.append("%d (seeds %s)" % (len(runs[0]), ",".join(str(r.seed) for r in runs[0]))
                         if runs else "-")
        L.append("| %s | %s |" % (lab, " | ".join(cells)))
    L.append("")
    L.append("## Claims")
    L.append("")
    L.append("| id | claim | " + " | ".join("lr %g: measured [95%% CI] | verdict" % lr
                                            for lr in lrs) + " |")
    L.append("|---|---|" + "---|---|" * len(lrs))
    ids = []
    for lr in lrs:
        for r in rows_by_lr[lr]:
            if r["id"] not in ids:
                ids.append(r["id"])
    for cid in ids:
        cells, claim = [], ""
        for lr in lrs:
            r = next((x for x in rows_by_lr[lr] if x["id"] == cid), None)
            if r is None:
                cells += ["-", NODATA]
            else:
                claim = claim or r["claim"]
                m = r["measured"] + ("; " + r["detail"] if r["detail"] else "")
                cells += [md_escape(m), "**%s**" % r["verdict"]]
        L.append("| %s | %s | %s |" % (cid, md_escape(claim), " | ".join(cells)))
    L.append("")
    L += equivalence_section(rows_by_lr, lrs, ids)
    L.append("")
    L.append("## What the paper says, and the rule for each verdict")
    L.append("")
    for cid in ("a", "b1", "b2", "b3", "c", "d1", "d2", "d3", "x1", "e1", "e2"):
        if cid != "x1" or cid in ids:
            L.append("- **%s** - paper: %s  \n  rule: %s" % (cid, PAPER[cid], RULES[cid]))
    L.append("")
    L.append("Verdicts: `holds` / `does not hold` as the rule says; `not significant` when the "
             "CI straddles the threshold or a cell has a single seed (no CI); `no data` when the "
             "cells are missing from the root. W is in evaluation episodes won (of E). "
             "Equivalence: `equivalent` (no effect of delta or more), `not equivalent` (an "
             "effect of delta or more), `undecided`, as the header's rule says.")
    L.append("")
    L.append("## Cost of training (mean over seeds)")
    L.append("")
    L.append("bytes communicated = bytes_shared (model copies sent to the allies, sharing) + "
             "central_obs_bytes (the team's observations gathered by the centralised learner); "
             "MARL communicates nothing. Forward passes = act_forwards (network evaluations to "
             "choose actions). Seeds: the runs made together, one CPU model and the seeds every "
             "cell at the learning rate has on it, since CPU time depends on the hardware. "
             "Full table in `cost.csv`.")
    L.append("")
    L.append("| approach | split | lr | seeds | training CPU s [95% CI] | optimiser updates | "
             "forward passes | bytes communicated | parameters trained |")
    L.append("|---|---|---|---|---|---|---|---|---|")
    for c in costs:
        ci = R.CI(c["train_cpu_s"], c["train_cpu_s_lo"], c["train_cpu_s_hi"], c["n_seeds"])
        L.append("| %s | %s | %g | %d | %s | %s | %s | %s | %s |" % (
            R.APPROACH_SHORT.get(c["approach"], c["approach"]), c["split"] or "-", c["lr"],
            c["n_seeds"], ci.fmt(1), fmt_num(c["updates"]), fmt_num(c["act_forwards"]),
            fmt_num(c["bytes_communicated"]), fmt_num(c["parameters_trained"])))
    if res.notes:
        L.append("")
        L.append("## Notes from loading")
        L.append("")
        for n in res.notes:
            L.append("- " + md_escape(n))
    L.append("")
    # Beyond the paper, last: wins per CPU hour and per MB communicated (plots/pareto.py).
    L += pareto.report_section(res, lrs, split)
    with open(out_md, "w") as f:
        f.write("\n".join(L))


CSV_FIELDS = ("id", "lr", "claim", "paper", "rule", "measured", "estimate", "ci_lo", "ci_hi",
              "n_seeds", "verdict", "detail", "depends_on", "delta", "equivalence",
              "seeds_to_decide")
COST_FIELDS = ("approach", "split", "lr", "n_seeds", "train_cpu_s", "train_cpu_s_lo",
               "train_cpu_s_hi", "updates", "act_forwards", "bytes_shared", "central_obs_bytes",
               "bytes_communicated", "training_steps", "parameters_trained")


def write_csv(path, fields, rows):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(fields)
        for r in rows:
            w.writerow([R.csv_cell(r.get(k)) for k in fields])


def run(root, out, split=(10, 40), lrs=LRS, suites=None):
    """Evaluate and write OUT.md, OUT.csv and cost.csv; returns {lr: rows}."""
    res = R.load_root(root, suites=suites)
    if out.endswith(".md") or out.endswith(".csv"):
        out = os.path.splitext(out)[0]
    d = os.path.dirname(out)
    if d:
        os.makedirs(d, exist_ok=True)
    quiet_steps = timing_suite_steps(root)
    rows_by_lr = {lr: evaluate(res, lr, split, quiet_steps) for lr in lrs}
    costs = cost_rows(res, lrs, split)
    write_report(res, rows_by_lr, costs, split, out + ".md", root, lrs)
    write_csv(out + ".csv", CSV_FIELDS, [r for lr in lrs for r in rows_by_lr[lr]])
    write_csv(os.path.join(d, "cost.csv"), COST_FIELDS, costs)
    return rows_by_lr, out


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--root", required=True)
    p.add_argument("--out", required=True, help="output prefix: writes OUT.md, OUT.csv and "
                   "cost.csv in OUT's directory")
    p.add_argument("--compare-split", default="10,40", help="sharing split L,E for claims c-e")
    p.add_argument("--lrs", default=",".join("%g" % x for x in LRS),
                   help="learning rates side by side (default 0.001,0.01)")
    p.add_argument("--suites", help="comma-separated suite names: only their runs (default: all)")
    a = p.parse_args(argv)
    lrs = tuple(float(x) for x in a.lrs.split(","))
    rows_by_lr, out = run(a.root, a.out, R.parse_split(a.compare_split), lrs,
                          R.parse_suites(a.suites))
    for lr in lrs:
        for r in rows_by_lr[lr]:
            if "." not in r["id"]:
                eq = (" [%s%s]" % (r["equivalence"], "" if r["seeds_to_decide"] is None else
                                   ", %d seeds to decide" % r["seeds_to_decide"])
                      if r["equivalence"] else "")
                print("lr %-6g %-4s %-16s %s%s" % (lr, r["id"], r["verdict"], r["measured"], eq))
    print("wrote %s.md, %s.csv, %s" % (out, out, os.path.join(os.path.dirname(out), "cost.csv")))
    return 0


if __name__ == "__main__":
    sys.exit(main())
