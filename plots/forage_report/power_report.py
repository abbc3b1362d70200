"""The plan's power analysis as a report (results/plan-power.md): the pilot's spread per
cell, the planning variances, the seeds per cell each test needs at several evaluation
episode counts, and the CPU the plan's runs cost at the pilot's rates."""

import datetime

import numpy as np

import forage_results as R

from . import render, sizing

EPISODE_CHOICES = (50, 200, 500, 1000)


def _cpu_rates(res, lr):
    """{approach: (training CPU s per run, evaluation CPU s per episode)} from the pilot's
    cost.csv (total_cpu_s - train_cpu_s is the evaluation's CPU)."""
    out = {}
    for key in res.keys():
        if not R.runs._isclose(key.lr, lr) or key.approach in out:
            continue
        runs = res.get(key.approach, key.lr, (key.lifetimes, key.epl) if key.approach == "sharing" else None)
        c = [r.cost for r in runs if r.cost and r.cost.get("total_cpu_s")]
        train = float(np.mean([x["train_cpu_s"] for x in c]))
        ev = float(np.mean([(x["total_cpu_s"] - x["train_cpu_s"]) / r.eval_episodes
                            for x, r in zip(c, runs)]))
        out[key.approach] = (train, ev)
    return out


def _cost(plan, rates, episodes, seeds):
    """CPU seconds of the plan's main cells (every cell, `seeds` seeds, `episodes`
    evaluation episodes) at the pilot's rates."""
    total = 0.0
    for cell in plan.cells.values():
        if cell.suite == "timing":
            continue
        train, ev = rates[cell.approach]
        total += seeds * (train + ev * episodes)
    return total


def _needed(plan, spread, families):
    rows = sizing.size(plan, spread, families)
    main = [r["seeds"] for r in rows if not r["timing"]]
    return rows, max(main)


def write(plan, res, out):
    lr = plan.learning_rate
    extra = sizing.pilot_extra_spread(res, lr)
    rates = _cpu_rates(res, lr)
    by_e = {}
    for e in EPISODE_CHOICES:
        spread, cells = sizing.pilot_spread(res, lr, e)
        spread.update(extra)
        by_e[e] = (_needed(plan, spread, ["primary"]), spread)
    (rows, n_main), spread = by_e[plan.eval_episodes]
    n_timing = max(r["seeds"] for r in rows if r["timing"])
    text = ["# The confirmatory plan's power analysis", "",
            "Generated %s by `python3 -m forage_report power` from the pilot in `results/` "
            "(the paper suites' runs at lr %g) and `%s` (sha256 `%s`)." % (
                datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
                lr, plan.path, plan.sha256), "",
            "## The pilot's spread per cell", "",
            "Per cell: the variance of the seed's score over seeds (total), its seed-to-seed "
            "part with the evaluation noise taken out (seed), and the mean within-seed "
            "variance over episodes (episode). Win rate in percentage points.", ""]
    hdr = ["cell", "seeds", "episodes"] + ["%s %s" % (m, p) for m in ("win_rate", "lead", "collection")
                                         for p in ("total", "seed", "episode")]
    text.append(render.md_table(hdr, [[c["cell"], c["seeds"], c["episodes"]] +
                                      ["%.2f" % x for m in ("win_rate", "lead", "collection") for x in c[m]]
                                      for c in cells]))
    text += ["Planning variance of one seed's score at E evaluation episodes: the upper 80%% "
             "confidence bound of the pooled seed-to-seed variance plus the largest mean "
             "episode variance over E. At the plan's E = %d: %s." % (
                 plan.eval_episodes, ", ".join("%s %s" % (k, _fmt_spread(v)) for k, v in spread.items())), ""]
    text += ["## Seeds per cell each test needs", "",
             "80%% power at the Bonferroni level 0.05 / %d (%d claims, two hypotheses each, in "
             "the primary family), at each hypothesis's alternative (plan.toml). H_holds: "
             "the paper's claim; H_fails: its negation at the margin." % (
                 2 * len(plan.family("primary")), len(plan.family("primary"))), ""]
    hdr = ["claim", "hypothesis"] + ["E = %d" % e for e in EPISODE_CHOICES]
    table = []
    for i, r in enumerate(rows):
        table.append([r["claim"], r["hypothesis"] + (" (timing rounds)" if r["timing"] else "")] +
                     [str(by_e[e][0][0][i]["seeds"]) for e in EPISODE_CHOICES])
    text.append(render.md_table(hdr, table))
    text += ["Seeds per main cell (the most any outcome test needs): " +
             ", ".join("E = %d: %d" % (e, by_e[e][0][1]) for e in EPISODE_CHOICES) + ".", "",
             "## Cost at the pilot's CPU rates", "",
             "Per approach, the pilot's training CPU s per run and evaluation CPU s per episode: " +
             ", ".join("%s %.0f s + %.3f s/episode" % (a, t, e) for a, (t, e) in sorted(rates.items())) + ".", ""]
    cost_rows = [["E = %d" % e, by_e[e][0][1], "%.0f" % _cost(plan, rates, e, by_e[e][0][1]),
                  "%.1f" % (_cost(plan, rates, e, by_e[e][0][1]) / 7200)] for e in EPISODE_CHOICES]
    text.append(render.md_table(["evaluation episodes", "seeds per cell", "CPU s (9 cells)",
                                 "hours on 2 cores"], cost_rows))
    n_plan, t_plan = len(plan.seeds), len(plan.raw["timing"]["seeds"])
    text += ["The tests need %d seeds a cell at E = %d and %d timing rounds; the plan takes "
             "%d seeds a cell and %d rounds: %.0f CPU s, about %.1f hours on 2 cores at the "
             "pilot's rates, before the tuning runs and any tuned cell." % (
                 n_main, plan.eval_episodes, n_timing, n_plan, t_plan,
                 _cost(plan, rates, plan.eval_episodes, n_plan),
                 _cost(plan, rates, plan.eval_episodes, n_plan) / 7200), ""]
    render.write_text(out, "\n".join(text))
    return rows


def _fmt_spread(v):
    if isinstance(v, dict):
        return "(" + ", ".join("%s %.3g" % (k, x) for k, x in v.items()) + ")"
    return "%.3g" % v
