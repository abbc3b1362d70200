"""The communication study (docs/communication-plan.md), exploratory: which runs count,
each cell's win rates, and the verdicts of its two families by the plan's rules.

A run counts when its manifest carries the plan's sha256, a clean commit made after the
plan's (not -dirty, not unknown), one of the plan's seeds, its evaluation episodes and the
portable numerics; and when its config is one a cell of the plan gives: every key that
cell's suite sets, with the cell's sweep values, as the run's config holds it (the keys
the suites leave to forage's defaults take one value over all the study's runs). One
config counts in every cell that gives it: the three perfect cells share their runs, so a
copy and its original are one run. A family is decided only when every cell of its claims
has every seed of the plan."""

import math
import os
from dataclasses import dataclass, field

import numpy as np

import forage_results as R

from . import celldata, claims, communication_figures, confirmatory, render, report, stats
from . import plan as planmod

PLAN = "suites/communication/plan/plan.toml"
# The suites in the order they run; a study stopped short stops by whole suites, from the end.
SUITES = ("communication-channel", "communication-limits", "communication-sparse")
FAMILIES = ("channel", "limits")
PLANNED, IN_PROGRESS, COMPLETE = confirmatory.PLANNED, confirmatory.IN_PROGRESS, \
    confirmatory.COMPLETE


@dataclass
class Study:
    state: str                # PLANNED, IN_PROGRESS, COMPLETE, or why it cannot be decided
    families: dict = field(default_factory=dict)  # family -> "decided" or what it lacks
    results: dict = field(default_factory=dict)   # decided family -> [claims.ClaimResult]
    seeds: dict = field(default_factory=dict)     # cell -> [seeds that count]
    runs: dict = field(default_factory=dict)      # cell -> [runs that count, by seed]
    dropped: list = field(default_factory=list)   # [(run, why)]
    commits: list = field(default_factory=list)
    cpus: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    stopped: bool = False     # read as stopped short, by whole suites (--stopped)
    not_run: list = field(default_factory=list)   # then the suites never run


def cell_values(suite, cell):
    """{(table, key): value} the suite gives its cell named `cell` (each [[sweep]]'s part by
    its name list), or None when no cell of the suite has that name."""
    if not suite.sweeps:
        return dict(suite.keys) if cell == "default" else None
    parts = cell.split(",")
    if len(parts) != len(suite.sweeps) or None in suite.sweep_names:
        return None
    out = dict(suite.keys)
    for (keys, combos), names, part in zip(suite.sweeps, suite.sweep_names, parts):
        if part not in names:
            return None
        out.update(zip(keys, combos[names.index(part)]))
    return out


def plan_cells(plan, suites):
    """{plan cell: (its suite's name, {(table, key): value})}. PlanError when a cell's suite
    or name is not one of the suites beside the plan."""
    by_name = {s.name: s for s in suites.values()}
    out = {}
    for name, cell in plan.cells.items():
        suite = by_name.get(cell.suite)
        values = cell_values(suite, name.split("/", 1)[-1]) if suite else None
        if values is None:
            raise planmod.PlanError("%s: cell %r is no cell of a suite beside the plan (%s)" % (
                plan.path, name, ", ".join(sorted(by_name)) or "none"))
        out[name] = (cell.suite, values)
    return out


def disagreement(run, values):
    """The first key where the run's config differs from a cell's values, in words, or ""."""
    bad = run.disagreement(values)
    if not bad:
        return ""
    t, k, got = bad
    return "%s.%s is %r, the cell's %r" % (t, k, got, values[t, k])


def run_problem(plan, run, committed):
    """Why a run cannot count, from its manifest alone (not its config), or ""."""
    m = run.manifest
    commit = str(m.get("git_commit") or "unknown")
    if m.get("plan_sha256") != plan.sha256:
        return "plan_sha256 %s is not this plan's" % (m.get("plan_sha256") or "missing")
    if commit == "unknown" or commit.endswith("-dirty"):
        return "commit %s is not a clean commit" % commit
    if run.started is None or run.started < committed:
        return "started %s, not after the plan's commit (%s)" % (
            m.get("started_utc") or "(not recorded)", committed.strftime("%Y-%m-%dT%H:%M:%SZ"))
    if run.seed not in plan.seeds:
        return "seed %s is not one of the plan's" % run.seed
    if run.eval_episodes != plan.eval_episodes:
        return "%d evaluation episodes, the plan says %d" % (run.eval_episodes, plan.eval_episodes)
    if m.get("numerics") != "portable":
        return "numerics %s, the plan needs portable" % m.get("numerics")
    return ""


def cells_of(run, cells):
    """(the plan cells whose config the run has, "") or ([], why none): its own cell (its
    manifest's suite and cell) must be one of them."""
    m = run.manifest
    own = next((c for c, (suite, _) in cells.items()
                if suite == m.get("suite") and c.split("/", 1)[-1] == m.get("cell")), None)
    if own is None:
        return [], "suite %r cell %r is no cell of the plan" % (m.get("suite"), m.get("cell"))
    why = disagreement(run, cells[own][1])
    if why:
        return [], "config %s (cell %s)" % (why, own)
    return [c for c, (_, v) in cells.items() if not disagreement(run, v)], ""


def sort_runs(plan, runs, cells, committed):
    """({plan cell: {seed: run}}, [(run, why)]) of the runs that count and the others. A
    copy (the same config_sha256) is one run with its original, taken after the checks so
    that a copy that counts stands in for an original that does not."""
    counted, dropped, passing = {c: {} for c in cells}, [], {}
    for r in runs:
        why = run_problem(plan, r, committed)
        mine, why = ([], why) if why else cells_of(r, cells)
        if why:
            dropped.append((r, why))
        else:
            passing[r.path] = mine
    for r in R.dedupe([r for r in runs if r.path in passing]):
        for c in passing[r.path]:
            if r.seed in counted[c]:
                dropped.append((r, "a second run of cell %s seed %s (%s counts)" % (
                    c, r.seed, counted[c][r.seed].path)))
            else:
                counted[c][r.seed] = r
    return counted, dropped


def measures(runs, episodes=None):
    """{measure: array over the runs}: the win rate, lead and collection (celldata's), and
    bytes_shared (cost.csv)."""
    per = [celldata.run_measures(r, episodes) for r in runs]
    out = {m: np.array([p[m] for p in per if m in p]) for m in ("win_rate", "lead", "collection")}
    cost = [r.cost or {} for r in runs]
    out["bytes_shared"] = np.array([float(c.get("bytes_shared", math.nan)) for c in cost])
    # What a training episode sends, as the Pareto figure counts it: model copies and the
    # centralised DQN's observations.
    out["bytes_per_episode"] = np.array([
        (float(c.get("bytes_shared", math.nan)) + float(c.get("central_obs_bytes", 0))) /
        float(r.manifest.get("training_episodes") or math.nan) for c, r in zip(cost, runs)])
    return out


def family_cells(plan, family):
    return sorted({c for cl in plan.family(family) for c in cl.cells()})


def _family_state(plan, fam, seeds, unrun):
    """"decided", or what the family lacks. unrun: the cells of suites that never ran,
    which count as no data (the study stopped short by whole suites)."""
    every = family_cells(plan, fam)
    cells = [c for c in every if c not in unrun]
    short = [c for c in cells if sorted(seeds.get(c, [])) != sorted(plan.seeds)]
    if short:
        return "in progress: %d of its %d cells with every seed" % (
            len(cells) - len(short), len(every))
    return "decided" if cells else "not run"


def stop_problem(plan, cells, seeds, used):
    """(the cells of the suites never run, why the study cannot be read as stopped short
    or ""). It stops by whole suites, from the end of SUITES: every suite that ran is
    complete, and the suites never run follow every suite that ran."""
    own = {r.manifest.get("suite") for r in used}
    part = [s for s in SUITES if s in own and any(
        sorted(seeds.get(c, [])) != sorted(plan.seeds) for c, (suite, _) in cells.items()
        if suite == s)]
    if part:
        return set(), "%s ran in part: a study stops by whole suites, never by seeds" % ", ".join(part)
    ran = [s in own for s in SUITES]
    if any(ran[i + 1] and not ran[i] for i in range(len(ran) - 1)):
        return set(), "the suites stop in the order %s; %s ran and %s did not" % (
            ", ".join(SUITES), ", ".join(s for s, r in zip(SUITES, ran) if r),
            ", ".join(s for s, r in zip(SUITES, ran) if not r))
    return {c for c, (suite, _) in cells.items() if suite not in own}, ""


def study(plan, runs, notes=(), stopped=False):
    """The Study of the plan from runs (of its suites, copies included: sort_runs dedupes).
    stopped: the study stopped short, by whole suites (docs/communication-plan.md): the
    cells of a suite no run names are without data, and Holm runs over what was tested."""
    s = Study(PLANNED, notes=list(notes), stopped=stopped)
    if not runs:
        return s
    commit, committed, why = confirmatory.plan_commit(plan.path)
    if why:
        s.state, s.dropped = "not checked: " + why, [(r, why) for r in runs]
        return s
    suites = confirmatory.plan_suites(plan, os.path.dirname(os.path.dirname(plan.path)))
    cells = plan_cells(plan, suites)
    counted, s.dropped = sort_runs(plan, runs, cells, committed)
    s.runs = {c: [by[k] for k in sorted(by)] for c, by in counted.items() if by}
    s.seeds = {c: [r.seed for r in rs] for c, rs in s.runs.items()}
    used = list({r.path: r for rs in s.runs.values() for r in rs}.values())
    s.commits = sorted({str(r.manifest.get("git_commit")) for r in used})
    s.cpus = sorted({str(r.manifest.get("cpu_model")) for r in used})
    if not used:
        return s
    unrun, why = stop_problem(plan, cells, s.seeds, used) if stopped else (set(), "")
    mixed = confirmatory.mixed_defaults(used, suites)
    if why or mixed:
        s.state = "not decided: " + (why or "the runs' configs differ in keys their suites "
                                     "leave to forage's defaults (%s)" % "; ".join(mixed))
        s.families = {fam: s.state for fam in FAMILIES}
        return s
    s.families = {fam: _family_state(plan, fam, s.seeds, unrun) for fam in FAMILIES}
    s.not_run = sorted({cells[c][0] for c in unrun})
    s.state = COMPLETE if all(v == "decided" for v in s.families.values()) else IN_PROGRESS
    data = {c: measures(rs) for c, rs in s.runs.items() if c not in unrun}
    for fam, state in s.families.items():
        if state == "decided":
            s.results[fam] = claims.evaluate_family(plan.family(fam), data, 1 - plan.level)
    return s


# ---- the report ----------------------------------------------------------------------

def read_runs(root):
    """(runs, notes): the runs of the study's suites under root, copies kept, and why the
    others were not read; an external run is no run of the study (a note names it)."""
    runs, notes, _ = R.unique_runs(root, suites=set(SUITES), need_eval=True, keep_copies=True)
    notes = [n for n in notes if "left out" not in n]
    notes += ["%s: an external run (%s), not a run of the study" % (r.path, r.approach)
              for r in runs if r.external]
    return [r for r in runs if not r.external], notes


def load(root, plan, stopped=False):
    """The Study of the plan's runs under root (read_runs)."""
    return study(plan, *read_runs(root), stopped=stopped)


def _mb(x):
    x = x[~np.isnan(x)] if len(x) else x
    return "%.2f MB" % (np.mean(x) / 1e6) if len(x) else "-"


def cell_rows(plan, st):
    """One row per plan cell: seeds, win rate (of the plan's episodes, and of the paper's
    first 50), collection and bytes shared: descriptive."""
    first = int(plan.raw["evaluation"]["paper_episodes"])
    rows = []
    for name in plan.cells:
        runs = st.runs.get(name, [])
        m, short = measures(runs), measures(runs, first)
        win = stats.mean_ci(m["win_rate"], bounds=(0, 100))
        rows.append({"cell": name, "n": len(runs), "win": win,
                     "sd": float(np.std(m["win_rate"], ddof=1)) if len(runs) > 1 else math.nan,
                     "paper": stats.mean_ci(short["win_rate"], bounds=(0, 100)),
                     "collection": stats.mean_ci(m["collection"]), "bytes": m["bytes_shared"],
                     "bytes_per_episode": m["bytes_per_episode"],
                     "values": m["win_rate"]})
    return rows


def _claims_section(plan, st):
    out = []
    data = {c: measures(rs) for c, rs in st.runs.items()}
    for fam in FAMILIES:
        state = st.families.get(fam, "planned, not run")
        tested = [r for r in st.results.get(fam, []) if not r.missing]
        out += ["### Family %s (%d claims; %s)" % (
            fam, len(plan.family(fam)), "Holm over the %d hypotheses tested" % (2 * len(tested))
            if fam in st.results else "Holm over %d hypotheses" % (2 * len(plan.family(fam)))), ""]
        if fam in st.results:
            out += [report.verdict_table(st.results[fam]), ""]
            continue
        out += ["**%s**: no verdict until every cell of its claims has the plan's %d seeds; "
                "estimates only (no test)." % (state[0].upper() + state[1:], len(plan.seeds)), ""]
        rows = [[c.id, c.paper, report.measured(claims.evaluate(c, data))] for c in plan.family(fam)]
        out.append(render.md_table(["id", "claim", "estimate [95% CI] so far"], rows))
    return out


def _cells_section(plan, rows):
    out = ["## Cells (descriptive)", "",
           "Win rate: the team's share of the %d evaluation episodes won, mean over seeds with "
           "its 95%% t interval; SD over seeds; the paper's protocol (its first %d episodes); "
           "bytes shared: cost.csv's bytes_shared, mean per run." % (
               plan.eval_episodes, int(plan.raw["evaluation"]["paper_episodes"])), ""]
    table = [[r["cell"], "%d of %d" % (r["n"], len(plan.seeds)), r["win"].fmt(1),
              "-" if math.isnan(r["sd"]) else "%.1f" % r["sd"], r["paper"].fmt(1),
              r["collection"].fmt(2), _mb(r["bytes"])] if r["n"] else
             [r["cell"], "0 of %d" % len(plan.seeds)] + ["-"] * 5 for r in rows]
    out.append(render.md_table(["cell", "seeds", "win rate % [95% CI]", "SD", "first 50 episodes %",
                                "collection per agent", "bytes shared"], table))
    return out


def shrink_summary(plan, st, rows):
    """How far the channel shrinks, in the plan's words: the channel and sparse cells whose
    drop is shown to be under the margin (their claim "does not hold", or "holds, by less
    than the margin"), the fewest bytes per training episode among them; [] until the
    channel family is decided."""
    if "channel" not in st.results:
        return []
    sent = {r["cell"]: float(np.mean(b)) for r in rows
            for b in [r["bytes_per_episode"][~np.isnan(r["bytes_per_episode"])]] if len(b)}
    within = [(r.claim.parts[0].cells[1], r.verdict) for r in st.results["channel"]
              if r.verdict in (claims.FAILS, claims.BOTH)]
    margin = st.results["channel"][0].claim.margin
    head = "- How far the channel shrinks: "
    if not within:
        return [head + "no degraded channel is shown to cost less than %g points of wins." %
                margin, ""]
    out = head + "%d of the %d degraded channels %s shown to cost less than %g points of wins " \
        "(%s)" % (len(within), len(st.results["channel"]), "is" if len(within) == 1 else "are",
                  margin, ", ".join(c for c, _ in within))
    known = sorted((sent[c], c, v) for c, v in within if c in sent)
    full = sent.get("channel/fp32,loss-0")
    if not known or not full:
        return [out + "; bytes sent not recorded for them all.", ""]
    b, cell, verdict = known[0]
    return [out + "; the one sending least, %s, sends %.0f bytes a training episode, %.3g%% of "
            "the perfect channel's %.0f (its claim: %s)." % (cell, b, 100 * b / full, full, verdict),
            ""]


def report_lines(plan, st, root):
    commit, _, why = confirmatory.plan_commit(plan.path)
    out = ["# The communication study (exploratory)", "",
           "Produced by `python3 -m forage_report communication` from the results root `%s`. "
           "Plan `%s`, sha256 `%s`, %s (docs/communication-plan.md). **Exploratory**: outside "
           "the confirmatory families, and no claim of the paper; its verdicts are tests "
           "planned before their data, Holm within each family." % (
               root, plan.path, plan.sha256,
               "committed in %s before its runs" % commit[:12] if commit else why), ""]
    state = {PLANNED: "**Planned, not run**: no run in this root counts in the study "
                      "(`make communication` runs it).",
             IN_PROGRESS: "**In progress**: a family is decided when every cell of its claims "
                          "has every seed the plan names.",
             COMPLETE: "**Complete**: both families decided by the plan's rules."}
    out += [state.get(st.state, "**%s**." % st.state), ""]
    if st.stopped:
        out += ["Read as **stopped short** (`--stopped`): a suite no run names is without "
                "data, and Holm runs over the hypotheses tested (docs/communication-plan.md). "
                "Suites never run: %s." % (", ".join(st.not_run) or "none"), ""]
    if st.runs:
        n = len({r.path for rs in st.runs.values() for r in rs})
        out += ["- Runs that count: %d distinct (the perfect cells share theirs), from commit(s) "
                "%s, on %s; portable numerics." % (n, ", ".join(c[:12] for c in st.commits),
                                                   ", ".join(st.cpus)), ""]
    rows = cell_rows(plan, st)
    out += ["## Verdicts", ""] + shrink_summary(plan, st, rows) + _claims_section(plan, st) + [""]
    out += _cells_section(plan, rows) + [""]
    if st.dropped:
        out += ["## Runs of the study's suites that do not count (%d)" % len(
            {r.path for r, _ in st.dropped}), ""] + report._dropped_lines(st.dropped) + [""]
    if st.notes:
        out += ["## Notes from loading", ""] + ["- " + render.md_escape(n) for n in st.notes] + [""]
    return out


def csv_rows(plan, st):
    rows = [r for fam in FAMILIES if fam in st.results
            for r in report.csv_rows(st.results[fam], "%g" % plan.learning_rate)]
    for r in rows:
        r["depends_on"] = "results"
    return rows


def reference_rows(root, plan):
    """The centralised DQN's cell of the confirmatory study's primary runs, as cell_rows
    rows ([] without them): the one approach that sends observations, which this study does
    not run, drawn beside its approaches (another study: its own seeds, the same world,
    protocol and learning rate)."""
    path = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(plan.path))),
                        "confirmatory", "plan.toml")
    if not os.path.exists(path):
        return []
    conf = planmod.load(path)
    st, _ = report.study(conf, root)
    runs = st.counted_results(root).get("centralised", conf.learning_rate) if st.counted else []
    if not runs:
        return []
    m = measures(runs)
    return [{"cell": "confirmatory/centralised", "n": len(runs), "seeds": [r.seed for r in runs],
             "win": stats.mean_ci(m["win_rate"], bounds=(0, 100)),
             "bytes_per_episode": m["bytes_per_episode"]}]


def write(root, out_prefix, plan_path=PLAN, figures_out=None, stopped=False):
    """OUT.md and OUT.csv (the decided claims), and the figures under figures_out when
    given; returns (the Study, the figure paths written)."""
    plan = planmod.load(plan_path)
    st = load(root, plan, stopped)
    written = communication_figures.draw(plan, st, cell_rows(plan, st), figures_out,
                                         reference_rows(root, plan)) if figures_out else []
    render.write_text(out_prefix + ".md", "\n".join(report_lines(plan, st, root)) + "\n")
    render.write_csv(out_prefix + ".csv", report.CSV_FIELDS, csv_rows(plan, st))
    return st, written


def add_arguments(p):
    p.add_argument("--root", default="results", help="the study's results root")
    p.add_argument("--plan", default=PLAN)
    p.add_argument("--out", default="results/communication",
                   help="output prefix: OUT.md and OUT.csv")
    p.add_argument("--figures", default="plots/out/communication",
                   help="the figures' folder ('' for none)")
    p.add_argument("--stopped", action="store_true",
                   help="the study stopped short by whole suites: decide a family whose "
                        "suites that ran are complete, a suite never run without data")


def run(a):
    R.check_root(a.root)
    st, written = write(a.root, a.out, a.plan, a.figures or None, a.stopped)
    print("communication study: %s" % st.state)
    for fam in FAMILIES:
        print("  %-8s %s" % (fam, st.families.get(fam, "planned, not run")))
        for r in st.results.get(fam, []):
            print("    %-10s %s" % (r.claim.id, r.verdict))
    print("wrote %s.md, %s.csv%s" % (a.out, a.out, "".join("\n  " + w for w in written)))
    return 0
