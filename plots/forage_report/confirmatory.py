"""Which runs count in the confirmatory study, and how far it has come.

A run counts when its manifest carries the plan's sha256, the plan's own commit (the
commit that last changed plan.toml, made before the run started), a seed and evaluation
episodes its part of the plan names, and the portable numerics; and when its config
agrees with its suite (a suite file beside the plan that points at it) on every key that
suite sets. The keys the suites leave to forage's defaults must take one value over all
the study's runs, and the timing rounds one thread and one CPU model. The tuned rates are
the plan's rule applied to the tuning runs that count; tuned.toml must say the same."""

import datetime
import math
import os
import subprocess
import tomllib
from dataclasses import dataclass, field

import forage_results as R

from . import celldata, claims, tuning
from . import plan as planmod

MAIN, TIMING, TUNING = "main", "timing", "tuning"
PLANNED, IN_PROGRESS, COMPLETE = "planned", "in progress", "complete"
# Keys that differ between the runs of one cell (the seed) or are not in a run's config.
_OWN_KEYS = {("run", "seeds"), ("run", "plan")}


@dataclass
class Suite:
    name: str
    path: str
    part: str                 # MAIN, TIMING or TUNING
    keys: dict                # {(table, key): value} the suite sets outside its sweeps
    sweeps: list              # [((table, key), ...), [value tuple, ...]] per [[sweep]]
    sweep_names: list = field(default_factory=list)   # each [[sweep]]'s name list, or None

    def sets(self):
        return set(self.keys) | {k for keys, _ in self.sweeps for k in keys}


@dataclass
class Study:
    state: str                # PLANNED, IN_PROGRESS, COMPLETE, or why it cannot be decided
    results: dict = field(default_factory=dict)   # family -> [claims.Result]
    seeds: dict = field(default_factory=dict)     # cell -> [seeds that count]
    dropped: list = field(default_factory=list)   # [(run, why)]
    commits: list = field(default_factory=list)
    cpus: list = field(default_factory=list)      # CPU models of the timing rounds that count
    counted: list = field(default_factory=list)   # the main cells' runs that count
    tuned: dict = field(default_factory=dict)     # approach -> tuned rate (tuning done)
    tuning: str = ""          # "" when tuning is done and tuned.toml agrees, else why not
    tuned_family: str = ""    # what became of the tuned family, in words
    notes: list = field(default_factory=list)

    def counted_results(self, root):
        """The runs that count, grouped as forage_results does (the figures' and readers'
        view of the study)."""
        return R.Results(root, self.counted)


def plan_commit(plan_path):
    """(commit, commit time UTC, problem): the commit that last changed the plan file, by
    git; problem is "" or why the commit cannot be taken (no history, or the file differs
    from its commit)."""
    d, name = os.path.split(os.path.abspath(plan_path))
    try:
        log = subprocess.run(["git", "log", "-1", "--format=%H %ct", "--", name], cwd=d,
                             capture_output=True, text=True, timeout=60)
        diff = subprocess.run(["git", "diff", "--quiet", "HEAD", "--", name], cwd=d,
                              capture_output=True, timeout=60)
    except (OSError, subprocess.SubprocessError) as e:
        return None, None, "git cannot tell the plan's commit (%s)" % e
    parts = log.stdout.split()
    if log.returncode or len(parts) != 2:
        return None, None, "%s has no git history: the plan's commit is unknown" % plan_path
    if diff.returncode:
        return None, None, "%s differs from its last commit: a changed plan is a new plan" % plan_path
    when = datetime.datetime.fromtimestamp(int(parts[1]), datetime.timezone.utc)
    return parts[0], when, ""


def _suite(path, plan_ref, plan):
    with open(path, "rb") as f:
        raw = tomllib.load(f)
    if not isinstance(raw.get("suite"), dict) or raw.get("run", {}).get("plan") != plan_ref:
        return None
    keys = {(t, k): v for t, table in raw.items() if t not in ("suite", "sweep")
            and isinstance(table, dict) for k, v in table.items()}
    sweeps, sweep_names = [], []
    for sw in raw.get("sweep", []):
        names = tuple(tuple(k.split(".", 1)) for k in sw if k != "name")
        sweeps.append((names, list(zip(*(sw[".".join(n)] for n in names)))))
        sweep_names.append(list(sw["name"]) if "name" in sw else None)
    for keys_, _ in sweeps:
        for k in keys_:
            keys.pop(k, None)
    for k in _OWN_KEYS:
        keys.pop(k, None)
    base = os.path.basename(path)
    part = TIMING if base == plan.raw.get("timing", {}).get("suite") else \
        TUNING if base == plan.raw.get("tuning", {}).get("suite") else MAIN
    return Suite(raw["suite"].get("name", ""), path, part, keys, sweeps, sweep_names)


def plan_suites(plan, folder=None):
    """{suite name: Suite} of the suite files in folder (the plan's own by default) whose
    run.plan names the plan, as a path from that folder."""
    d = folder or os.path.dirname(plan.path)
    ref = os.path.relpath(plan.path, d or ".")
    out = {}
    for f in sorted(os.listdir(d or ".")):
        path = os.path.join(d, f)
        if f.endswith(".toml") and os.path.isfile(path) and \
                os.path.abspath(path) != os.path.abspath(plan.path):
            s = _suite(path, ref, plan)
            if s is not None:
                out[s.name] = s
    return out


def config_problem(run, suite):
    """Why the run's config disagrees with its suite's keys and sweeps, or ""."""
    bad = run.disagreement(suite.keys)
    if bad:
        t, k, got = bad
        return "config %s.%s is %r, %s says %r" % (t, k, got, os.path.basename(suite.path),
                                                     suite.keys[t, k])
    for keys, combos in suite.sweeps:
        got = tuple(run.config_value(t, k, R.MISSING) for t, k in keys)
        if not any(all(R.same_value(g, c) for g, c in zip(got, combo)) for combo in combos):
            return "config (%s) = %r is none of %s's sweep" % (
                ", ".join("%s.%s" % k for k in keys), got, os.path.basename(suite.path))
    return ""


def run_problem(plan, run, suite, commit, committed):
    """Why a run cannot count in the study, or "" when it can."""
    m = run.manifest
    if m.get("plan_sha256") != plan.sha256:
        return "plan_sha256 %s is not this plan's" % (m.get("plan_sha256") or "missing")
    if m.get("git_commit") != commit:
        return "commit %s is not the plan's commit %s" % (m.get("git_commit") or "missing", commit)
    if run.started is None or run.started < committed:
        return "started %s, not after the plan's commit (%s)" % (
            m.get("started_utc") or "(not recorded)", committed.strftime("%Y-%m-%dT%H:%M:%SZ"))
    seeds = {MAIN: plan.seeds, TIMING: plan.raw["timing"]["seeds"],
             TUNING: plan.raw["tuning"]["seeds"]}[suite.part]
    if run.seed not in seeds:
        return "seed %s is not one the plan names for its %s runs" % (run.seed, suite.part)
    if suite.part != TIMING and run.eval_episodes != plan.eval_episodes:
        return "%d evaluation episodes, the plan says %d" % (run.eval_episodes, plan.eval_episodes)
    if m.get("numerics") != "portable":
        return "numerics %s, the plan needs portable" % m.get("numerics")
    if suite.part == TIMING and m.get("threads") != 1:
        return "a timing round on %s threads; the plan's rounds run on one thread" % m.get("threads")
    return config_problem(run, suite)


def sort_runs(plan, runs, suites, commit, committed):
    """({part: [runs that count]}, [(run, why)] of the others). Copies (one config_sha256)
    are one run, taken after the checks: one that counts stands in for an identical one
    that does not, so runs is best read with unique_runs(keep_copies=True)."""
    keep, dropped = {MAIN: [], TIMING: [], TUNING: []}, []
    for r in runs:
        suite = suites.get(r.manifest.get("suite"))
        why = "suite %r is none of the plan's suites (%s)" % (
            r.manifest.get("suite"), ", ".join(sorted(suites))) if suite is None else \
            run_problem(plan, r, suite, commit, committed)
        if why:
            dropped.append((r, why))
        else:
            keep[suite.part].append(r)
    return {part: R.dedupe(rs) for part, rs in keep.items()}, dropped


def mixed_defaults(runs, suites):
    """["key takes values"] of the config keys that no suite of theirs sets and that take
    more than one value over runs, a key a run lacks counting as "(absent)": forage's
    defaults must be one set for the whole study. Keys that change no result (the
    schema's output_only_config_keys) are left out."""
    free = _OWN_KEYS | {tuple(k.split(".", 1)) for k in R.schema.SCHEMA.output_only_config_keys}
    flat = []
    for r in runs:
        keys = {(t, k): repr(v) for t, table in r.config.items() if isinstance(table, dict)
                for k, v in table.items()}
        # A key recorded only when set is its default where the manifest leaves it out.
        for path, v in R.schema.SCHEMA.defaults_when_unrecorded.items():
            keys.setdefault(tuple(path.split(".", 1)), repr(v))
        flat.append((suites[r.manifest["suite"]].sets() | free, keys))
    seen = {}
    for key in sorted({k for _, keys in flat for k in keys} - free):
        for sets, keys in flat:
            if key not in sets:
                seen.setdefault(key, set()).add(keys.get(key, "(absent)"))
    return ["%s.%s takes %s" % (t, k, ", ".join(sorted(v)))
            for (t, k), v in sorted(seen.items()) if len(v) > 1]


def check_tuned(plan, tuning_runs):
    """({approach: rate}, problem): the plan's rule on the tuning runs that count, and ""
    when tuned.toml beside the plan says the same, else why the tuned rates are not
    settled (tuning not done, tuned.toml missing, of another plan or saying otherwise)."""
    wins = tuning.win_rates(plan, tuning_runs)
    if not tuning.complete(plan, wins):
        have = sum(len(w) for by_lr in wins.values() for w in by_lr.values())
        want = len(wins) * len(plan.raw["tuning"]["learning_rates"]) * len(plan.raw["tuning"]["seeds"])
        return {}, "tuning not done: %d of its %d runs" % (have, want)
    rule = {plan.cells[n].approach: tuning.choose(by_lr, plan.learning_rate)
            for n, by_lr in wins.items()}
    path = os.path.join(os.path.dirname(plan.path), "tuned.toml")
    try:
        with open(path, "rb") as f:
            said = tomllib.load(f).get("tuned", {})
    except (OSError, tomllib.TOMLDecodeError) as e:
        return rule, "%s cannot be read (%s): run `python3 -m forage_report tuning`" % (path, e)
    rates = said.get("rates", {})
    if said.get("plan_sha256") != plan.sha256:
        return rule, "%s is not of this plan (plan_sha256 %s)" % (path, said.get("plan_sha256"))
    if set(rates) != set(rule) or any(not R.same_value(float(rates[a]), rule[a]) for a in rule):
        return rule, "%s says %s; the tuning runs give %s by the plan's rule" % (
            path, dict(sorted(rates.items())), dict(sorted(rule.items())))
    return rule, ""


def needs(plan):
    """{cell: {measures}} the plan's claims read of each cell (tuned cells by @tuned name)."""
    out = {}
    for c in plan.claims:
        for p in c.parts:
            for name in p.cells:
                out.setdefault(name, set()).add(p.measure)
    return out


def moved(plan, tuned):
    """The approaches whose tuned rate is not the primary one."""
    return {a for a, r in tuned.items() if not math.isclose(r, plan.learning_rate)}


def tuned_claims(plan, tuned):
    """The tuned family's claims that compare an approach whose tuned rate moved: the
    plan tests only those."""
    mv = moved(plan, tuned)
    return [c for c in plan.family("tuned")
            if any(plan.cells[n.removesuffix(planmod.TUNED)].approach in mv for n in c.cells())]


def _want(plan, names):
    return {n: (plan.raw["timing"]["seeds"] if plan.cells[n.removesuffix(planmod.TUNED)].suite
                == TIMING else plan.seeds) for n in names}


def _short(want, seeds):
    return [c for c, s in want.items() if sorted(seeds.get(c, [])) != sorted(s)]


def study(plan, runs, tuning_runs=(), notes=()):
    """The Study of the plan from the runs of its suites (tuning_runs: of its tuning
    suite); notes: the reader's, shown with it."""
    s = Study(PLANNED, notes=list(notes))
    everything = list(runs) + list(tuning_runs)
    if not everything:
        return s
    commit, committed, why = plan_commit(plan.path)
    if why:
        s.state, s.dropped = "not checked: " + why, [(r, why) for r in everything]
        return s
    suites = plan_suites(plan)
    keep, s.dropped = sort_runs(plan, everything, suites, commit, committed)
    s.tuned, s.tuning = check_tuned(plan, keep[TUNING])
    tuned = s.tuned if not s.tuning else None
    counted = keep[MAIN] + keep[TIMING]
    data, s.seeds = celldata.gather(plan, counted, plan.learning_rate, tuned=tuned,
                                    need=needs(plan), skipped=s.dropped)
    s.commits = sorted({r.manifest.get("git_commit") for r in counted + keep[TUNING]})
    s.cpus = sorted({str(r.manifest.get("cpu_model")) for r in keep[TIMING]})
    dropped = {r.path for r, _ in s.dropped}
    s.counted = [r for r in keep[MAIN] if r.path not in dropped]
    if not counted:
        return s
    primary = [c for cl in plan.family("primary") for c in cl.cells()]
    mixed = mixed_defaults(counted + keep[TUNING], suites)
    if _short(_want(plan, primary), s.seeds):
        s.state = IN_PROGRESS
    elif mixed:
        s.state = "not decided: the runs' configs differ in keys their suites leave to " \
                  "forage's defaults (%s)" % "; ".join(mixed)
    elif len(s.cpus) > 1:
        s.state = "not decided: the timing rounds were made on %d CPU models (%s); the " \
                  "time claims need one" % (len(s.cpus), ", ".join(s.cpus))
    else:
        s.state = COMPLETE
        _decide(plan, s, counted, data, tuned)
    return s


def _decide(plan, s, counted, data, tuned):
    alpha = 1 - plan.level
    s.results["primary"] = claims.evaluate_family(plan.family("primary"), data, alpha)
    if s.tuning:
        s.tuned_family = "not tested: " + s.tuning
    elif not tuned_claims(plan, tuned):
        s.tuned_family = "not tested: tuning kept the primary rate for every approach " \
                         "the tuned claims compare"
    else:
        family = tuned_claims(plan, tuned)
        names = {n for c in family for n in c.cells()}
        short = _short(_want(plan, names), s.seeds)
        if short:
            s.tuned_family = "in progress: %s short of the plan's seeds" % ", ".join(sorted(short))
        else:
            s.results["tuned"] = claims.evaluate_family(family, data, alpha)
            s.tuned_family = "tested: %s" % ", ".join(c.id for c in family)
    # The paper's protocol from the first episodes of each run (the worlds are
    # prefix-stable): exploratory, beside the plan's own.
    first = int(plan.raw["evaluation"]["paper_episodes"])
    short_data, _ = celldata.gather(plan, counted, plan.learning_rate, episodes=first)
    for name, cell in plan.cells.items():
        if cell.suite == TIMING and name in data:
            short_data[name] = data[name]
    s.results["paper protocol (first %d episodes, exploratory)" % first] = \
        claims.evaluate_family(plan.family("primary"), short_data, alpha)
