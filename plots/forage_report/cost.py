"""The cost of training per approach and split (cost.csv): CPU, updates, forward passes,
bytes communicated, parameters trained, mean over the runs made together."""

import math

import numpy as np

import forage_results as R

from . import render, stats

METRICS = ("train_cpu_s", "updates", "act_forwards", "bytes_shared", "central_obs_bytes",
           "training_steps", "parameters_trained")
FIELDS = ("approach", "split", "lr", "n_seeds", "train_cpu_s", "train_cpu_s_lo",
          "train_cpu_s_hi", "updates", "act_forwards", "bytes_shared", "central_obs_bytes",
          "bytes_communicated", "training_steps", "parameters_trained")


def rows(res, lrs, split):
    """One row per approach (sharing at split) and per other sharing split, per lr. CPU
    seconds are compared between cells, so only the runs made together count (one CPU
    model, the seeds every cell has on it)."""
    out = []
    for lr in lrs:
        groups = list(res.approach_groups(lr, split))
        groups += [("sharing", res.groups[k]) for k in res.sharing_splits(lr)
                   if (k.lifetimes, k.epl) != tuple(split)]
        together = R.common_seeds(r for _, r in groups)
        for (a, _), runs in zip(groups, together):
            costs = [r.cost for r in runs if r.cost]
            if not costs:
                continue
            d = {"approach": a, "split": runs[0].key.split() or "", "lr": lr,
                 "n_seeds": len(costs)}
            for m in METRICS:
                v = np.array([c.get(m, math.nan) for c in costs], dtype=float)
                d[m] = float(np.nanmean(v)) if np.any(~np.isnan(v)) else math.nan
            d["bytes_communicated"] = d["bytes_shared"] + d["central_obs_bytes"]
            ci = stats.mean_ci([c.get("train_cpu_s", math.nan) for c in costs])
            d["train_cpu_s_lo"], d["train_cpu_s_hi"] = ci.lo, ci.hi
            out.append(d)
    return out


def _num(v):
    return "" if v is None or (isinstance(v, float) and math.isnan(v)) else "{:,.0f}".format(v)


def section(costs):
    out = ["## Cost of training (mean over seeds)", "",
           "bytes communicated = bytes_shared (model copies sent to the allies, sharing) + "
           "central_obs_bytes (the team's observations gathered by the centralised learner); "
           "MARL and parameter sharing communicate nothing. Forward passes = act_forwards. "
           "Seeds: the runs made together (one CPU model, the seeds every cell at the learning "
           "rate has on it), since CPU time depends on the hardware. Full table: `cost.csv`.", ""]
    table = []
    for c in costs:
        ci = stats.CI(c["train_cpu_s"], c["train_cpu_s_lo"], c["train_cpu_s_hi"], c["n_seeds"],
                      why="too few seeds")
        table.append([R.APPROACH_SHORT.get(c["approach"], c["approach"]), c["split"] or "-",
                      "%g" % c["lr"], c["n_seeds"], ci.fmt(1), _num(c["updates"]),
                      _num(c["act_forwards"]), _num(c["bytes_communicated"]),
                      _num(c["parameters_trained"])])
    out.append(render.md_table(["approach", "split", "lr", "seeds", "training CPU s [95% CI]",
                                "optimiser updates", "forward passes", "bytes communicated",
                                "parameters trained"], table))
    return out
