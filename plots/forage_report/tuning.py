"""The tuning report (plan.toml [tuning]): the win rate per learning rate per approach
over the tuning seeds, and the rate the plan's rule gives each approach. Writes
results/tuning.md, and suites/confirmatory/tuned.toml (the rates) with, when some
approach's rate is not the primary one, suites/confirmatory/tuned-cells.toml (its cells
at that rate, with the plan's seeds). Nothing is written before every tuning run exists."""

import math
import os
import re

import numpy as np

import forage_results as R

from . import celldata, render, stats
from . import plan as planmod


def win_rates(plan, runs):
    """{cell name: {lr: [win rate per tuning seed]}} of the plan's tuning runs."""
    t = plan.raw["tuning"]
    out = {}
    for name in t["approaches"]:
        cell = plan.cells[name]
        for lr in t["learning_rates"]:
            mine = [r for r in runs if celldata.matches(cell, r, lr) and r.seed in t["seeds"]
                    and r.manifest.get("plan_sha256") == plan.sha256]
            out.setdefault(name, {})[lr] = [celldata.run_measures(r)["win_rate"]
                                            for r in sorted(mine, key=lambda r: r.seed)]
    return out


def choose(rates_to_wins, primary):
    """The plan's rule: the highest mean win rate; a tie goes to the primary rate, then to
    the lower rate."""
    means = {lr: float(np.mean(w)) for lr, w in rates_to_wins.items()}
    best = max(means.values())
    tied = [lr for lr, m in means.items() if math.isclose(m, best, abs_tol=1e-9)]
    if any(math.isclose(lr, primary) for lr in tied):
        return primary
    return min(tied)


def complete(plan, wins):
    want = len(plan.raw["tuning"]["seeds"])
    return all(len(w) == want for by_lr in wins.values() for w in by_lr.values())


def report(plan, wins, chosen):
    t = plan.raw["tuning"]
    lrs = t["learning_rates"]
    rows = []
    for name, by_lr in wins.items():
        cells = [stats.mean_ci(by_lr[lr], bounds=(0, 100)).fmt(1) + " (n = %d)" % len(by_lr[lr]) for lr in lrs]
        rows.append([name] + cells + ["%g" % chosen[name] if name in chosen else "-"])
    return "\n".join([
        "# Tuning for the confirmatory study", "",
        "Plan `%s` (sha256 `%s`), [tuning]: every approach at %s with %s, seeds %s, %d "
        "evaluation episodes. Win rate in %% of evaluation episodes, mean over the seeds "
        "[95%% t interval]. The rule: the highest mean picks the rate; a tie goes to the "
        "primary rate %g, then to the lower." % (
            plan.path, plan.sha256, ", ".join("%g" % x for x in lrs), t["optimizer"],
            ", ".join(str(s) for s in t["seeds"]), plan.eval_episodes, plan.learning_rate), "",
        render.md_table(["approach"] + ["lr %g" % x for x in lrs] + ["tuned rate"], rows)])


def tuned_toml(plan, chosen):
    lines = ["# Written by `python3 -m forage_report tuning` from the tuning runs, by the rule",
             "# of plan.toml [tuning]; an output of the plan, not part of it.",
             "[tuned]", 'plan_sha256 = "%s"' % plan.sha256, "[tuned.rates]"]
    lines += ['%s = %r' % (plan.cells[n].approach, chosen[n]) for n in chosen]
    return "\n".join(lines) + "\n"


def cells_suite(plan, chosen, template):
    """The suite of the cells at a tuned rate other than the primary one, from the
    confirmatory approaches suite's text (template), or None when there is none."""
    other = {plan.cells[n].approach: lr for n, lr in chosen.items()
             if not math.isclose(lr, plan.learning_rate)}
    if not other:
        return None
    text = re.sub(r'^name = ".*"$', 'name = "confirmatory-tuned"', template, flags=re.M)
    # The template's words are the primary protocol's: these cells say what they are.
    text = ("# The confirmatory study's tuned cells (plan.toml [tuning]), written by `python3 -m\n"
            "# forage_report tuning` from the tuning runs: each approach whose tuned rate is\n"
            "# not the primary one, at that rate (the sweep at the end). Every other key is the\n"
            "# primary protocol's (approaches.toml).\n" + text[text.index("[suite]"):])
    text = re.sub(r'^description = ".*"$', 'description = "the confirmatory study\'s tuned '
                  'cells: each approach whose tuned rate is not the primary one, at that rate, '
                  'the plan\'s %d seeds, %d evaluation episodes"'
                  % (len(plan.seeds), plan.eval_episodes), text, flags=re.M)
    text = re.sub(r'^(learning_rate = \S+ +)#.*$', r"\1# each cell's tuned rate replaces it (the sweep)",
                  text, flags=re.M)
    text = text[:text.index("[[sweep]]")]
    approaches = sorted(other)
    text += ("# The approaches whose tuned rate is not the primary one (tuned.toml), each at\n"
             "# its tuned rate.\n[[sweep]]\n\"run.approach\" = [%s]\n\"dqn.learning_rate\" = [%s]\n"
             % (", ".join('"%s"' % a for a in approaches),
                ", ".join("%r" % other[a] for a in approaches)))
    return text


def counted_runs(plan, root):
    """(the tuning runs under root that count in the study, [(run, why)] of the others,
    the reader's notes), by forage_report.confirmatory's checks."""
    from . import confirmatory
    runs, notes, _ = R.unique_runs(root, suites={"tuning"}, need_eval=True, keep_copies=True)
    commit, committed, why = confirmatory.plan_commit(plan.path)
    if why:
        return [], [(r, why) for r in runs], notes
    keep, dropped = confirmatory.sort_runs(plan, runs, confirmatory.plan_suites(plan),
                                           commit, committed)
    return keep[confirmatory.TUNING], dropped, notes


def write(root, plan_path, out_md):
    plan = planmod.load(plan_path)
    runs, dropped, notes = counted_runs(plan, root)
    for r, why in dropped:
        print("tuning: %s does not count: %s" % (r.path, why))
    for n in notes:
        print("tuning: " + n)
    wins = win_rates(plan, runs)
    if not complete(plan, wins):
        have = sum(len(w) for by_lr in wins.values() for w in by_lr.values())
        want = len(wins) * len(plan.raw["tuning"]["learning_rates"]) * len(plan.raw["tuning"]["seeds"])
        print("tuning: %d of %d runs; nothing written until every one exists" % (have, want))
        return 1
    chosen = {name: choose(by_lr, plan.learning_rate) for name, by_lr in wins.items()}
    render.write_text(out_md, report(plan, wins, chosen) + "\n")
    d = os.path.dirname(plan.path)
    render.write_text(os.path.join(d, "tuned.toml"), tuned_toml(plan, chosen))
    with open(os.path.join(d, "approaches.toml")) as f:
        suite = cells_suite(plan, chosen, f.read())
    if suite:
        render.write_text(os.path.join(d, "tuned-cells.toml"), suite)
    for n, lr in chosen.items():
        print("%-14s tuned rate %g" % (n, lr))
    return 0
