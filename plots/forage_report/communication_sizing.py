"""The communication study's power rule (docs/communication-plan.md), from the pilot.

    PYTHONPATH=plots /usr/bin/python3 -m forage_report.communication_sizing [--root results]

Prints, as markdown: the pilot runs the variance comes from (model sharing at 10 x 40,
lr 0.001, in the paper suites' config: one manifest config, each config_sha256 once), the
planning variance of a seed's win rate at E evaluation episodes, and the seeds per cell
each hypothesis of suites/communication/plan/plan.toml needs for the plan's power at the
Bonferroni level 0.05 / m of its family (a floor on Holm's power): forage_report.sizing,
the code the confirmatory plan is sized with (one-sided Welch t tests of linear contrasts
of cell means, forage_report.power), run on this plan. Then the same rule for the design
the plan reduced for cost (two levels of each limit).

The planning variance of one seed's win rate (percentage points squared) is
    the upper 80% bound of the pilot cell's seed-to-seed variance (chi-square, 9 df)
  + 2500 / E,
2500 being the largest variance one episode's win (0 or 100) can have, at a 50% rate: a
degraded cell's rate is unknown before its runs, so its evaluation part is taken at its
maximum, not at the pilot's 74%. One variance for every cell: the pilot's MARL (5 seeds)
and shared-dqn (8) spread less between seeds than its sharing 10 x 40.
"""

import argparse
import math
import os
import sys
import warnings

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import numpy as np

import forage_results as R

from . import plan as planmod
from . import power as P
from . import sizing

PLAN = os.path.join(REPO, "suites", "communication", "plan", "plan.toml")
CONFIDENCE = 0.80          # the upper bound of the seed-to-seed variance, as the confirmatory plan
EPISODE_VAR_MAX = 2500.0   # 100^2 x 0.5 x 0.5: one episode's win, 0 or 100, at a 50% rate
E_CHOICES = (50, 200, 500, 1000)

# The design the plan reduced: two levels of each limit (sensor_noise 0.05 and 0.2,
# actuator_failure 0.1 and 0.3): 3 x 4 drops and 2 x 4 graceful contrasts in "limits".
# {family: {kind: claims}}; each claim two hypotheses.
REDUCED_FROM = {"channel": {"drop": 8 + 3}, "limits": {"drop": 3 * 4, "graceful": 2 * 4}}
KIND_WEIGHTS = {"drop": (1.0, -1.0), "graceful": (1.0, -1.0, -1.0, 1.0)}


def pilot_runs(root):
    """(runs, run directories): the pilot's runs of model sharing at 10 x 40,
    lr 0.001, whose config (seeds and output-only keys apart: Run.fingerprint) is the one
    the paper suite "sharing" ran; one run per config_sha256 (copies once), by seed."""
    runs, _ = R.complete_runs(root, need_config=True)
    key = [r for r in runs if not r.external and r.approach == "sharing"
           and r.lifetimes == 10 and r.epl == 40 and R.runs._isclose(r.lr, 0.001)]
    paper = {r.fingerprint() for r in key if r.manifest.get("suite") == "sharing"}
    if len(paper) != 1:
        raise SystemExit("expected one config of the paper suite's sharing 10 x 40 runs "
                         "under %s, found %d" % (root, len(paper)))
    fp = paper.pop()
    same = [r for r in key if r.fingerprint() == fp]
    out = sorted(R.dedupe(same), key=lambda r: r.seed)
    seeds = [r.seed for r in out]
    if len(set(seeds)) != len(seeds):
        raise SystemExit("two different runs of one seed in one config: %s" % seeds)
    return out, same


def win_scores(run):
    """100 x (the team out-collected the adversaries per agent), per evaluation episode."""
    team, adv = R.eval_per_agent(run)
    return 100.0 * (np.asarray(team) > np.asarray(adv))


def pilot_variance(runs):
    """(per-seed win rates, mean within-seed episode variance, seed-to-seed variance, its
    upper bound, the pilot's evaluation episodes)."""
    scores = [win_scores(r) for r in runs]
    e_pilot = len(scores[0])
    if any(len(s) != e_pilot for s in scores):
        raise SystemExit("the pilot's runs do not all have %d evaluation episodes" % e_pilot)
    means = [float(s.mean()) for s in scores]
    within = [float(s.var(ddof=1)) for s in scores]
    seed_v = P.seed_variance(means, within, e_pilot)
    _, upper = P.pooled_upper([seed_v], [len(runs) - 1], CONFIDENCE)
    return means, float(np.mean(within)), seed_v, upper, e_pilot


def planning_variance(upper, episodes):
    return P.score_variance(upper, EPISODE_VAR_MAX, episodes)


def plan_seeds(plan, var):
    """forage_report.sizing's rows for every family of the plan at one variance, and the
    most seeds any hypothesis needs."""
    with warnings.catch_warnings():  # scipy's nct at 3 seeds and tiny alpha
        warnings.simplefilter("ignore", RuntimeWarning)
        rows = sizing.size(plan, {"win_rate": var}, plan.families())
    return rows, max(r["seeds"] for r in rows)


def design_seeds(design, var, margins, alpha=0.05, power=0.80):
    """{family: {kind: seeds}} for a design given as claim counts, by the same tests."""
    out = {}
    for fam, kinds in design.items():
        m = 2 * sum(kinds.values())
        out[fam] = {"m": m}
        for kind in kinds:
            w = np.asarray(KIND_WEIGHTS[kind])
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                out[fam][kind] = P.seeds_for(
                    lambda n: P.power_greater(margins[kind], var, w, n, alpha / m), power, 3, 1000)
    return out


def statsmodels_check(var, margin, m, alpha=0.05, power=0.80):
    """A drop's seeds by statsmodels' two-sample t test (equal variances: at equal n and
    variance, Welch's df is 2n - 2 and the test is the same)."""
    from statsmodels.stats.power import TTestIndPower
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        n = TTestIndPower().solve_power(effect_size=margin / math.sqrt(var), alpha=alpha / m,
                                        power=power, alternative="larger")
    return math.ceil(n)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--root", default=os.path.join(REPO, "results"))
    ap.add_argument("--plan", default=PLAN)
    a = ap.parse_args(argv)
    plan = planmod.load(a.plan)
    margins = {k: float(v["value"]) for k, v in plan.raw["margins"].items()}
    runs, dirs = pilot_runs(a.root)
    means, within, seed_v, upper, e_pilot = pilot_variance(runs)
    print("## The pilot\n")
    print("Model sharing at 10 x 40, lr 0.001, the paper suites' config: %d run directories, "
          "%d distinct runs (one per config_sha256), seeds %s, %d evaluation episodes "
          "each.\n" % (len(dirs), len(runs), ", ".join(str(r.seed) for r in runs), e_pilot))
    print("| seed | run (first path of its config_sha256) | win rate |")
    print("|---|---|---|")
    for r, w in zip(runs, means):
        print("| %d | `%s` | %.0f |" % (r.seed, os.path.relpath(r.path, a.root), w))
    print()
    print("Variance of the seeds' win rates %.2f; mean within-seed episode variance %.2f "
          "(over %d episodes: %.2f); seed-to-seed part %.2f; its upper %d%% bound (%d df) "
          "%.2f.\n" % (float(np.var(means, ddof=1)), within, e_pilot, within / e_pilot,
                       seed_v, int(CONFIDENCE * 100), len(runs) - 1, upper))
    print("## Seeds per cell (plan `%s`, sha256 `%s`)\n" % (plan.raw["plan"]["id"], plan.sha256[:8]))
    print("Planning variance = %.2f + %.0f / E. %d%% power at the Bonferroni level 0.05 / m "
          "of each family; margins %s.\n" % (upper, EPISODE_VAR_MAX, int(100 * float(
              plan.raw["plan"]["power"])), ", ".join("%s %.2f" % kv for kv in margins.items())))
    print("| E | variance | family | m | seeds (drop claims) | seeds (graceful claims) | seeds a cell |")
    print("|---|---|---|---|---|---|---|")
    for e in E_CHOICES:
        var = planning_variance(upper, e)
        rows, most = plan_seeds(plan, var)
        for fam in plan.families():
            claims = {c.id: c for c in plan.family(fam)}
            def need(graceful):
                s = {r["seeds"] for r in rows if r["family"] == fam
                     and (len(claims[r["claim"]].parts[0].cells) == 4) == graceful}
                return "-" if not s else "/".join(str(x) for x in sorted(s))
            print("| %d | %.1f | %s | %d | %s | %s | %d |" % (
                e, var, fam, 2 * len(claims), need(False), need(True), most))
    var = planning_variance(upper, plan.eval_episodes)
    rows, most = plan_seeds(plan, var)
    print("\nAt the plan's E = %d: %d seeds a cell; the plan names %d (%d-%d)." % (
        plan.eval_episodes, most, len(plan.seeds), min(plan.seeds), max(plan.seeds)))
    m = 2 * len(plan.family("channel"))
    print("Check: statsmodels' TTestIndPower gives %d seeds for a drop at E = %d, m = %d." % (
        statsmodels_check(var, margins["wins"], m), plan.eval_episodes, m))
    print("\n## The design the plan reduced (two levels of each limit)\n")
    print("| E | family | m | seeds (drop) | seeds (graceful) |")
    print("|---|---|---|---|---|")
    for e in E_CHOICES:
        d = design_seeds(REDUCED_FROM, planning_variance(upper, e),
                         {"drop": margins["wins"], "graceful": margins["graceful"]})
        for fam, row in d.items():
            print("| %d | %s | %d | %s | %s |" % (e, fam, row["m"], row.get("drop", "-"),
                                                row.get("graceful", "-")))


if __name__ == "__main__":
    main()
