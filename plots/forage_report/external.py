"""External entries in the claims report: teams trained outside forage and played by
forage_env.evaluate on the evaluation worlds of the runs they are shown beside.

The reader (forage_results.load_root) keeps them apart from forage's runs and keeps only
those of the same world (forage_results.same_world: the same env and reward tables and
run.eval_episodes); one of another world is left out with a note naming it. Here they are
set beside the paper's approaches -- sharing at the comparison split, MARL, centralised DQN
and parameter sharing -- at every learning rate of the report (they have none), with the
same per-seed measures (celldata.run_measures) and the same intervals (forage_report.stats)
as the pilot's claims and aggregates: the mean win rate, lead and collection with their t
intervals, the IQM of the win rate, and P(X > sharing) of a seed of the entry over a seed of
model sharing. Exploratory: nothing here enters a claim's verdict, a family or Holm's
correction (the claims read res.runs, which holds no external run)."""

import os

from . import celldata, render, stats

HEADING = "## External entries (exploratory; not part of any claim)"


def _measures(runs):
    """{measure: [value per seed]} of the runs (celldata.run_measures, CPU ms per step)."""
    per = [celldata.run_measures(r, step="cpu") for r in runs]
    return {m: [p[m] for p in per if m in p] for m in ("win_rate", "lead", "collection")}


def entry_rows(res, lr, split):
    """[(label, kind, runs)] at one learning rate: the paper's approaches (sharing at
    split, MARL, centralised, shared-dqn where present), then the external entries."""
    out = []
    for a, runs in res.approach_groups(lr, split):
        out.append((runs[0].key.label(), "forage, lr %g" % lr, runs))
    for key, runs in res.external_entries():
        out.append((key.label(), "external (no lr)", runs))
    return out


def table(res, lr, split):
    """The Markdown table of one learning rate: every entry's seeds, win rate, IQM, P(X >
    sharing at split), lead and collection, with their 95% intervals."""
    rows_ = entry_rows(res, lr, split)
    sharing = next((_measures(runs)["win_rate"] for label, kind, runs in rows_
                    if not runs[0].external and runs[0].approach == "sharing"), None)
    rows = []
    for label, kind, runs in rows_:
        m = _measures(runs)
        is_sharing = not runs[0].external and runs[0].approach == "sharing"
        poi = "-" if sharing is None or is_sharing else \
            stats.poi_ci(m["win_rate"], sharing).fmt(2)
        rows.append([label, kind, len(runs), stats.mean_ci(m["win_rate"]).fmt(1),
                     stats.iqm_ci(m["win_rate"]).fmt(1), poi, stats.mean_ci(m["lead"]).fmt(2),
                     stats.mean_ci(m["collection"]).fmt(2)])
    return render.md_table(
        ["entry", "trained", "seeds", "win rate % [95% CI]", "IQM win rate % [95% CI]",
         "P(X > sharing %d x %d) [95%% CI]" % tuple(split), "lead per agent [95% CI]",
         "collection per agent [95% CI]"], rows)


def _info(run, key):
    v = (run.external_info or {}).get(key)
    return str(v) if v not in (None, "") else "not given"


def describe(res):
    """One line per external entry: its seeds, the version and what its maker reported."""
    out = []
    for key, runs in res.external_entries():
        versions = sorted({_info(r, "version") for r in runs})
        out.append("- %s: seeds %s; version %s; reported: %s; cost.csv's training CPU s and "
                   "bytes as reported (`%s`)." % (
                       render.md_escape(key.label()), ", ".join(str(r.seed) for r in runs),
                       render.md_escape(", ".join(versions)),
                       render.md_escape(_info(runs[0], "reported")),
                       render.md_escape(os.path.dirname(runs[0].path))))
    return out


def section(res, lrs, split):
    """The claims report's section on the external entries, or [] when the root has none
    (and none left out)."""
    if not res.external and not res.external_left_out:
        return []
    out = [HEADING, "",
           "**Exploratory; not part of any claim.** Teams trained outside forage, played by "
           "`forage_env.evaluate` on the evaluation worlds of the runs beside them (the same "
           "env and reward tables and run.eval_episodes; seed K plays seed K's worlds). "
           "Nothing here enters a claim's verdict, a family or Holm's correction. They have "
           "no learning rate: the same runs stand beside each learning rate's approaches. "
           "Win rate, lead and collection: mean over seeds with its 95%% t interval; IQM "
           "and P(X > Y) (a seed of X over a seed of sharing %d x %d, ties half) as in the "
           "aggregates (forage_report.stats; no interval from fewer than %d seeds, %d for "
           "the IQM). Their training cost is in the last section, as reported."
           % (tuple(split) + (stats.MIN_SEEDS, stats.IQM_MIN_SEEDS)), ""]
    if res.external:
        out += describe(res) + [""]
        for lr in lrs:
            if res.has_lr(lr):
                out += ["### Beside lr %g" % lr, "", table(res, lr, split)]
    else:
        out += ["No external run of this world.", ""]
    if res.external_left_out:
        out += ["External runs left out (another world than the runs used):", ""] + [
            "- %s: %s" % (path, render.md_escape(why)) for path, why in res.external_left_out]
        out.append("")
    return out

