"""The claims report (claims.md, claims.csv, cost.csv): the confirmatory verdicts from the
plan's own runs first (or "planned, not run"), then the pilot's runs under the same rules,
labelled exploratory, at each learning rate."""

import datetime
import math
import os
import platform

import numpy as np

import forage_results as R

from . import celldata, claims, confirmatory, render, stats
from . import plan as planmod

PILOT_SUITES = ("sharing", "approaches", "paper-lr", "seeds-sharing", "seeds-approaches",
                "seeds-paper-lr")
CONFIRMATORY_SUITES = ("confirmatory-sharing", "confirmatory-approaches", "confirmatory-timing",
                       "confirmatory-tuned")
TUNING_SUITE = "tuning"
PILOT_LRS = (0.001, 0.01)
PAPER_RA_SHARE = 78.64
UNITS = {"win_rate": "%", "lead": " per agent", "collection": " per agent", "explorer_gap": " points",
         "step_ms": " ms"}


def environment():
    """The versions of the analysis environment, as one line."""
    import matplotlib
    import scipy
    import statsmodels
    return "Python %s, numpy %s, scipy %s, statsmodels %s, matplotlib %s" % (
        platform.python_version(), np.__version__, scipy.__version__, statsmodels.__version__,
        matplotlib.__version__)


def _utc(t):
    return t.strftime("%Y-%m-%d %H:%M UTC")


def run_times(runs):
    """When the runs were made, from the manifests' started_utc and finished_utc, never
    from file times (a fresh clone would give the clone's time); '' without runs."""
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


# The machine facts the report shows (schema.json's bit-deciding, machine and provenance
# keys), checked against the schema so a renamed key fails loudly.
REPORTED_FACTS = ("torch_version", "blas", "blas_core", "threads", "openblas_coretype")
REPORTED_PROVENANCE = ("cpu_model",)
R.schema.SCHEMA.check_named([(k, ("bit_deciding_keys", "machine_keys")) for k in REPORTED_FACTS],
                            "forage_report/report.py")
R.schema.SCHEMA.check_named([(k, ("provenance_keys",)) for k in REPORTED_PROVENANCE],
                            "forage_report/report.py")


def machine_facts(runs):
    """[(key, 'value (n runs), ...')] for the reported facts."""
    facts = []
    for key in REPORTED_FACTS + REPORTED_PROVENANCE:
        vals = {}
        for r in runs:
            v = str(r.facts(("bit_deciding", "machine", "provenance")).get(key))
            vals[v] = vals.get(v, 0) + 1
        facts.append((key, ", ".join("%s (%d runs)" % (v, n) if len(vals) > 1 else v
                                     for v, n in sorted(vals.items()))))
    return facts


def _cell_label(name):
    return name.replace("@tuned", " (tuned rate)")


def part_text(pr, claim):
    """One part's estimate and interval, in words."""
    p = pr.part
    if claim.kind == "ratio_within":
        what = "%s / %s" % tuple(_cell_label(c) for c in p.cells)
        return "%s %s" % (what, pr.ci.fmt(3))
    if any(abs(abs(w) - 1) > 1e-12 for w in p.weights):
        what = "slope over " + ", ".join(_cell_label(c) for c in p.cells)
    elif len(p.cells) == 2:
        what = "%s - %s" % (_cell_label(p.cells[0]), _cell_label(p.cells[1]))
    elif len(p.cells) > 2:
        what = " ".join(("+ " if w > 0 else "- ") + _cell_label(c)
                        for c, w in zip(p.cells, p.weights)).removeprefix("+ ")
    else:
        what = _cell_label(p.cells[0])
    digits = 3 if p.measure == "step_ms" else 1 if p.measure == "win_rate" else 2
    unit = UNITS[p.measure]
    if p.measure == "win_rate" and len(p.cells) > 1:
        unit = " points" + (" per doubling" if "slope" in what else "")
    return "%s %s: %s%s" % (p.measure, what, pr.ci.fmt(digits), unit)


def measured(r):
    if r.missing:
        return r.missing
    return "; ".join(part_text(p, r.claim) for p in r.parts) + " (n = %d seeds)" % r.seeds


def _p(v):
    return "" if math.isnan(v) else ("%.2g" % v if v >= 1e-4 else "<0.0001")


def verdict_table(results):
    rows = []
    for r in results:
        rows.append([r.claim.id, measured(r), _p(r.adj_holds), _p(r.adj_fails),
                     "**%s**" % r.verdict])
    return render.md_table(["id", "measured [95% CI]", "p holds (Holm)", "p fails (Holm)",
                            "verdict"], rows)


def csv_rows(results, label):
    out = []
    for r in results:
        first = r.parts[0].ci if r.parts else None
        out.append({"id": r.claim.id, "lr": label, "family": r.claim.family,
                    "claim": r.claim.paper, "measured": measured(r), "n_seeds": r.seeds,
                    "estimate": first.est if first else "", "ci_lo": first.lo if first else "",
                    "ci_hi": first.hi if first else "",
                    "p_holds": r.p_holds, "p_fails": r.p_fails, "p_holds_holm": r.adj_holds,
                    "p_fails_holm": r.adj_fails, "verdict": r.verdict,
                    "depends_on": "timing" if r.claim.id.startswith("e") else "results"})
    return out


CSV_FIELDS = ["id", "lr", "family", "claim", "measured", "n_seeds", "estimate", "ci_lo",
              "ci_hi", "p_holds", "p_fails",
              "p_holds_holm", "p_fails_holm", "verdict", "depends_on"]


def pilot_timing(plan, res, lr, data, split=(10, 40)):
    """The pilot has no timing rounds: its timing cells are the CPU ms per training step
    of the approaches' runs made together (one CPU model, common seeds), exploratory."""
    groups = []
    for name in ("timing-sharing", "timing-marl", "timing-centralised"):
        a = plan.cells[name].approach
        groups.append(res.get(a, lr, split if a == "sharing" else None))
    together = R.common_seeds(groups)
    for name, runs in zip(("timing-sharing", "timing-marl", "timing-centralised"), together):
        ms = [R.step_cpu_ms(r) for r in runs]
        data[name] = {"step_ms": np.array([m for m in ms if m is not None])}
    return data


def pilot_results(plan, res, lr, split=(10, 40)):
    """The primary family on the pilot's runs at lr; split stands for the plan's 10 x 40
    (a smaller world's own split)."""
    split = None if tuple(split) == (10, 40) else tuple(split)
    data, seeds = celldata.gather(plan, res.runs, lr, step="cpu", split=split)
    data = pilot_timing(plan, res, lr, data, split or (10, 40))
    return claims.evaluate_family(plan.family("primary"), data, 1 - plan.level), seeds, data


def seeds_table(seeds_by_set):
    names = sorted({c for s in seeds_by_set.values() for c in s})
    rows = [[_cell_label(c)] + [_seed_list(s.get(c)) for s in seeds_by_set.values()] for c in names]
    return render.md_table(["cell"] + list(seeds_by_set), rows)


def _seed_list(seeds):
    if not seeds:
        return "-"
    return "%d (%s)" % (len(seeds), ", ".join(str(s) for s in seeds))


def _dropped_lines(dropped, limit=10):
    """One line per distinct (run, why), the first `limit` of them."""
    seen = list(dict.fromkeys((r.path, why) for r, why in dropped))
    lines = ["- %s: %s" % (path, render.md_escape(why)) for path, why in seen[:limit]]
    if len(seen) > limit:
        lines.append("- ... and %d more" % (len(seen) - limit))
    return lines


def confirmatory_section(plan, st):
    """The confirmatory verdicts of a confirmatory.Study, or how far the study has come."""
    out = ["## Confirmatory verdicts", ""]
    head = "Plan `%s`, sha256 `%s`, committed before its runs (`git log %s`)." % (
        plan.path, plan.sha256, plan.path)
    if st.state == confirmatory.PLANNED:
        out += [head + " **Planned, not run**: no run in this root counts in the study. "
                "The study runs with `make confirmatory` (docs/confirmatory-plan.md).", ""]
        rows = [[c.id, c.family, c.paper, "planned, not run"] for c in plan.claims]
        out.append(render.md_table(["id", "family", "the paper", "verdict"], rows))
    elif st.state != confirmatory.COMPLETE:
        why = ("**in progress**: a verdict needs every seed the plan names in every cell"
               if st.state == confirmatory.IN_PROGRESS else "**%s**" % st.state)
        every = {c: st.seeds.get(c, []) for c in list(plan.cells) + sorted(set(st.seeds) - set(plan.cells))}
        out += [head + " " + why + ".", "", seeds_table({"confirmatory seeds (of the plan's)": every})]
    else:
        made_on = sorted({str(r.manifest.get("cpu_model")) for r in st.counted})
        out += [head + " Runs from the plan's commit `%s`, %d evaluation episodes, portable "
                "numerics, made on %s (the bits do not depend on the CPU); timing rounds on %s; "
                "verdicts by the plan's rules, Holm over each family." % (
                    st.commits[0], plan.eval_episodes, ", ".join(made_on) or "-",
                    ", ".join(st.cpus) or "-"), ""]
        for fam, res in st.results.items():
            out += ["### Family %s" % fam, "", verdict_table(res)]
    out += ["- Tuning: %s." % (st.tuning or "done; tuned.toml follows from the tuning runs "
                               "(%s)" % ", ".join("%s %g" % kv for kv in sorted(st.tuned.items())))]
    if st.tuned_family:
        out.append("- The tuned family: %s." % st.tuned_family)
    out.append("")
    if st.dropped:
        out += ["Runs of the plan's suites that do not count in it (%d):" % len(
            {r.path for r, _ in st.dropped}), ""] + _dropped_lines(st.dropped) + [""]
    if st.notes:
        out += ["Notes from loading the study's runs:", ""] + \
               ["- " + render.md_escape(n) for n in st.notes] + [""]
    return out


def against_pilot(plan, st, by_lr):
    """One line per primary claim: its confirmatory verdict beside the pilot's at the
    plan's learning rate, and whether they differ (the study complete), else []."""
    if st.state != confirmatory.COMPLETE or "primary" not in st.results:
        return []
    lr = plan.learning_rate
    pilot = {r.claim.id: r.verdict for k, rs in by_lr.items() if math.isclose(k, lr) for r in rs}
    out = ["### Against the pilot", "",
           "Each primary claim's confirmatory verdict beside the pilot's (exploratory, lr %g, "
           "its own seeds and 50 evaluation episodes a run):" % lr, ""]
    for r in st.results["primary"]:
        was = pilot.get(r.claim.id, "no pilot verdict")
        out.append("- %s: confirmatory **%s**; pilot %s: %s." % (
            r.claim.id, r.verdict, was, "the same" if was == r.verdict else "**differs**"))
    return out + [""]


def rules_section(plan):
    out = ["## The claims and their rules", "",
           "Each claim is two hypotheses, H_holds (the paper's claim) and H_fails (its "
           "negation at the margin), tested by one-sided Welch t tests of linear contrasts "
           "of cell means; a claim of several parts is an intersection-union test for "
           "H_holds (the largest part p) and a Bonferroni union for H_fails (the smallest "
           "part p times the parts). Holm's correction runs over the family's hypotheses. "
           "`holds`: H_holds rejected; `does not hold`: H_fails rejected; `holds, by less "
           "than the margin`: both; `undecided`: neither. Intervals: 95%% Welch t (Fieller "
           "for a ratio), unadjusted. No test from fewer than %d seeds (`too few seeds`) or "
           "when every seed scored the same (`no spread`). docs/confirmatory-plan.md gives "
           "the margins' reasons." % stats.MIN_SEEDS, ""]
    for c in plan.claims:
        if c.family != "primary":
            continue
        rule = {"greater": "every part > its threshold; fails: a part < threshold + %g" % c.margin,
                "within": "the part inside (%g, %g); fails: outside" % c.band,
                "ratio_within": "the ratio inside (%g, %g); fails: outside" % c.band}[c.kind]
        parts = "; ".join("%s of %s (weights %s) vs %g" % (
            p.measure, ", ".join(p.cells), ", ".join("%.3g" % w for w in p.weights) or "-",
            p.threshold) for p in c.parts)
        out.append("- **%s** - paper: %s  \n  contrast: %s. Rule: %s." % (c.id, c.paper, parts, rule))
    return out + [""]


def pilot_section(plan, res, lrs, split=(10, 40), facts=()):
    """The pilot's runs under the plan's rules, one Holm family per learning rate; facts:
    lines on the runs, after the section's opening paragraph."""
    out = ["## Pilot (exploratory): the plan's rules on the runs of this root", "",
           "**Exploratory.** These runs sized the plan: their margins were first written after "
           "their numbers had been read, and their last seeds were added after a first look, "
           "so their verdicts are not confirmatory. The timing claims use the CPU ms per "
           "training step of the runs made together (one CPU model, common seeds); the "
           "confirmatory study has timing rounds of its own.", ""] + list(facts)
    by_lr, csv, seeds_by = {}, [], {}
    for lr in lrs:
        if not res.has_lr(lr):
            continue
        results, seeds, _ = pilot_results(plan, res, lr, split)
        by_lr[lr] = results
        seeds_by["lr %g" % lr] = seeds
        out += ["### lr %g" % lr, "", verdict_table(results)]
        csv += csv_rows(results, "%g" % lr)
    out += ["### Seeds per cell", "", seeds_table(seeds_by)]
    return out, by_lr, csv


def explorer_detail(res, lr, whose=None):
    """Claim c in words: the top ally's and the leader's Ra share, against the paper's;
    whose names the runs ("confirmatory runs") where they are not the pilot's."""
    runs = res.get("sharing", lr, (10, 40))
    shares = [R.reward_shares(r) for r in runs]
    shares = [s for s in shares if s]
    if len(shares) < stats.MIN_SEEDS:
        return []
    gaps = [R.explorer_gap(r) for r in runs]
    top = stats.mean_ci([g[1] for g in gaps if g], bounds=(0, 100))
    leader = stats.mean_ci([100 * s["leader"][2] for s in shares], bounds=(0, 100))
    n_expl = sum(1 for g in gaps if g and g[0] > 10)
    return ["- Claim c%s at lr %g (sharing 10 x 40, %d seeds): the top ally takes %s%% of its "
            "training reward from Ra and the leader %s%%, against the paper's %.2f%% for "
            "ally 1; an explorer (G > 10 points) in %d of %d seeds." % (
                ", %s," % whose if whose else "", lr, len(shares), top.fmt(1), leader.fmt(1),
                PAPER_RA_SHARE, n_expl, len(gaps))]


def aggregates_section(data, seeds):
    """rliable-style aggregates of the win rate per approach: IQM with its interval and the
    probability of improvement of every pair (exploratory)."""
    cells = [c for c in ("sharing-10x40", "marl", "centralised", "shared-dqn") if c in data]
    out = ["### Aggregates of the win rate (exploratory)", "",
           "IQM (interquartile mean over seeds) and the probability of improvement P(X > Y) "
           "of a seed of X over a seed of Y (ties count half), with their intervals "
           "(forage_report.stats; `too few seeds` where an interval does not hold its level "
           "at that count).", ""]
    rows = [[c, len(data[c]["win_rate"]), stats.iqm_ci(data[c]["win_rate"]).fmt(1)] for c in cells]
    out.append(render.md_table(["cell", "seeds", "IQM win rate % [95% CI]"], rows))
    pairs = []
    for i, x in enumerate(cells):
        for y in cells[i + 1:]:
            pairs.append([x, y, stats.poi_ci(data[x]["win_rate"], data[y]["win_rate"]).fmt(2)])
    out.append(render.md_table(["X", "Y", "P(X > Y) [95% CI]"], pairs))
    return out


def study(plan, root):
    """(the confirmatory.Study of the plan's runs under root, those runs). An external run
    (forage_env.evaluate's) of the plan's suites is no run of the study: a note names it."""
    runs, notes, _ = R.unique_runs(root, suites=set(CONFIRMATORY_SUITES), need_eval=True,
                                   keep_copies=True)
    tuning_runs, tnotes, _ = R.unique_runs(root, suites={TUNING_SUITE}, need_eval=True,
                                           keep_copies=True)
    notes = [n for n in notes + tnotes if "left out" not in n]
    notes += ["%s: an external run (%s), not a run of the confirmatory study" % (r.path, r.approach)
              for r in runs + tuning_runs if r.external]
    runs = [r for r in runs if not r.external]
    tuning_runs = [r for r in tuning_runs if not r.external]
    return confirmatory.study(plan, runs, tuning_runs, notes), runs + tuning_runs


def write(root, out_prefix, plan_path, split=(10, 40), lrs=PILOT_LRS, suites=PILOT_SUITES):
    """claims.md, claims.csv and cost.csv from a results root; returns the CSV rows. External
    runs of the pilot's world are in a section of their own and in the Pareto section,
    never in a claim, a family or claims.csv."""
    from . import cost, external, pareto
    plan = planmod.load(plan_path)
    res = R.load_root(root, quiet=True, suites=set(suites) if suites else None)
    st, conf_runs = study(plan, root)
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    L = ["# forage: the paper's claims, decided", "",
         "Produced %s by `python3 -m forage_report claims` from the results root `%s`%s. "
         "Analysis environment: %s." % (now, root, run_times(res.runs + conf_runs),
                                        environment()), ""]
    pilot_runs = ["- Pilot runs: %d complete run directories of the pilot's suites, %d unique "
                  "after deduplicating copies (same config_sha256), %d used." % (
                      getattr(res, "n_found", len(res.runs)),
                      getattr(res, "n_unique", len(res.runs)), len(res.runs)) + (
                      " Besides them, %d external run(s) (trained outside forage) are shown "
                      "beside the pilot's, in no claim (External entries)." % len(res.external)
                      if res.external else "")]
    pilot_runs += ["- %s: %s" % kv for kv in machine_facts(res.runs)] + [""]
    # The confirmatory verdicts lead; the facts of the pilot's runs open the pilot's part.
    pilot, by_lr, pilot_csv = pilot_section(plan, res, lrs, split, facts=pilot_runs)
    L += confirmatory_section(plan, st) + against_pilot(plan, st, by_lr)
    if st.state == confirmatory.COMPLETE:
        L += explorer_detail(st.counted_results(root), plan.learning_rate,
                             "confirmatory runs") + [""]
    csv = [r for name, fam in st.results.items() if "exploratory" not in name
           for r in csv_rows(fam, "confirmatory")]
    L += pilot + [""]
    csv += pilot_csv
    for lr in lrs:
        L += explorer_detail(res, lr)
    if res.has_lr(lrs[0]):
        data, cell_seeds = celldata.gather(plan, res.runs, lrs[0], step="cpu")
        L += [""] + aggregates_section(data, cell_seeds)
    L += external.section(res, lrs, split)
    L += rules_section(plan)
    costs = cost.rows(res, lrs, split)
    L += cost.section(costs) + [""]
    if res.notes:
        L += ["## Notes from loading", ""] + ["- " + render.md_escape(n) for n in res.notes] + [""]
    L += pareto.report_section(res, lrs, split)
    d = os.path.dirname(out_prefix)
    render.write_text(out_prefix + ".md", "\n".join(L) + "\n")
    render.write_csv(out_prefix + ".csv", CSV_FIELDS, csv)
    render.write_csv(os.path.join(d, "cost.csv"), cost.FIELDS, costs)
    return csv
