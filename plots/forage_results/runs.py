"""Finding, deduplicating and grouping the complete runs of a results root.

A results root holds ``<suite>/<cell>/seed-<k>/`` run directories written by the C++
runner (``forage run``). A run counts only if its manifest says it is complete and its
files check out against the manifest's files map (integrity.run_problem: every listed file
a regular file of its size and sha256, eval.csv listed when the run evaluates, no file the
reader opens there unlisted); a run that does not is left out with a note naming it and
why. Symlinks are followed, one rule for run and cell directories alike: a directory
reached twice (two links, or a link and its target) is read once, by its first path with
the fewest links; a dangling symlink is a note. Hidden directories are skipped; copies
(same ``config_sha256``) count once, the original (no ``same_as``) preferred. Runs are
grouped by what the manifest's config says they are -- approach, lifetime split and
learning rate -- never by suite or cell names, so the same code reads the paper root and
the quick root.

An external run (a team trained outside forage, played by forage_env.evaluate on a cell's
evaluation worlds; its manifest has "external") is read like any run, its files checked
against schema.json's "external_run_files". Its config holds only the played cell's run,
env and reward tables, so its Key has no learning rate (lr None) and says it is external.
load_root never pools it with forage's runs: Results keeps it apart (Results.external),
beside the runs of its world (same_world: the same env and reward tables and
run.eval_episodes), and leaves out, with a note naming it, one that played another world.
"""

import json
import math
import os

from . import csvfile, integrity, manifest, schema
from .errors import note

# Every approach, in the figures' order; the paper's three are the ones its claims name.
# The approaches as the C++ side declares them (config/approaches.h, through schema.json).
APPROACH_ORDER = tuple(a["name"] for a in schema.SCHEMA.approaches)
PAPER_APPROACHES = tuple(a["name"] for a in schema.SCHEMA.approaches if a["in_paper"])
APPROACH_LABEL = {a["name"]: a["label"] for a in schema.SCHEMA.approaches}
APPROACH_SHORT = {a["name"]: a["short_label"] for a in schema.SCHEMA.approaches}

# Config keys that tell runs of one experiment apart (its axes, and the keys that change
# no result: the schema's output_only_config_keys); every other key must be equal for
# runs to be pooled or compared (the "fingerprint").
VARIED_KEYS = (("run", "approach"), ("run", "lifetimes"), ("run", "episodes_per_lifetime"),
               ("run", "seeds"), ("dqn", "learning_rate")) + tuple(
    tuple(k.split(".", 1)) for k in schema.SCHEMA.output_only_config_keys)


class _Missing:
    def __repr__(self):
        return "missing"


MISSING = _Missing()  # the value of a key a run's config does not have (repr: missing)


def same_value(a, b):
    """Whether two config values agree: booleans only with booleans, numbers to a relative
    1e-12 (a TOML float and the manifest's JSON rendering of it), anything else by ==."""
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return math.isclose(float(a), float(b), rel_tol=1e-12, abs_tol=0.0)
    return a == b


def _isclose(a, b):
    return a is not None and b is not None and math.isclose(float(a), float(b), rel_tol=1e-9,
                                                            abs_tol=1e-15)


class Key:
    """What a group of runs is: approach, split (sharing only), learning rate (None for an
    external run, which has none) and whether it is an external team."""

    __slots__ = ("approach", "lifetimes", "epl", "lr", "external")

    def __init__(self, approach, lifetimes, epl, lr, external=False):
        self.approach = approach
        self.external = bool(external)
        # The split only matters to model sharing; the baselines train the same episodes.
        sharing = approach == "sharing" and not self.external
        self.lifetimes = int(lifetimes) if sharing and lifetimes is not None else None
        self.epl = int(epl) if sharing and epl is not None else None
        self.lr = float(lr) if lr is not None else None

    def _t(self):
        return (self.approach, self.lifetimes, self.epl, self.lr, self.external)

    def __eq__(self, other):
        return isinstance(other, Key) and self._t() == other._t()

    def __hash__(self):
        return hash(self._t())

    def __repr__(self):
        return "Key(%s)" % self.label(lr=True)

    def split(self):
        return None if self.lifetimes is None else "%dx%d" % (self.lifetimes, self.epl)

    def label(self, lr=False):
        """"sharing 10 x 40", "MARL"; an external team's "<name> (external)"; lr: with the
        learning rate (", lr 0.001"; an external team has none)."""
        if self.external:
            s = "%s (external)" % self.approach
        else:
            s = APPROACH_SHORT.get(self.approach, self.approach)
        if self.lifetimes is not None:
            s += " %d x %d" % (self.lifetimes, self.epl)
        if lr:
            s += ", lr %g" % self.lr if self.lr is not None else ", no learning rate"
        return s

    def sort_key(self):
        """Learning rate (none first), forage's approaches before external teams, then the
        approaches' order (others by name) and the split."""
        a = APPROACH_ORDER.index(self.approach) if self.approach in APPROACH_ORDER else 99
        return (self.lr is not None, self.lr or 0.0, self.external, a, str(self.approach),
                self.lifetimes or 0, self.epl or 0)


class Run:
    """One complete run directory; its CSV files are parsed on first use, from bytes
    checked against the manifest's files map as they are read (csvfile.read_csv).
    external: whether forage_env.evaluate wrote it (a team trained elsewhere);
    external_info: then its manifest's "external" object ({"version", "facts", "played",
    "reported"}), else None. An external run has no learning rate (lr None), no train.csv
    and no timing.csv."""

    def __init__(self, path, manifest_):
        self.path = path
        self.manifest = manifest_
        self.config = manifest_.get("config") or {}
        run = self.config.get("run", {})
        env = self.config.get("env", {})
        self.external = manifest.is_external(manifest_)
        self.external_info = manifest_.get(manifest.EXTERNAL) if self.external else None
        self.approach = run.get("approach", manifest_.get("approach"))
        self.lifetimes = run.get("lifetimes")
        self.epl = run.get("episodes_per_lifetime")
        self.lr = self.config.get("dqn", {}).get("learning_rate")
        self.seed = manifest_.get("seed")
        self.sha = manifest_.get("config_sha256")
        self.same_as = manifest_.get(manifest.SAME_AS)
        self.n_team = 1 + int(env.get("allies", 4))
        self.n_adv = int(env.get("adversaries", 5))
        self.eval_episodes = int(manifest_.get("eval_episodes") or run.get("eval_episodes") or 0)
        self.key = Key(self.approach, self.lifetimes, self.epl, self.lr, self.external)
        self._cache = {}

    @property
    def manifest_path(self):
        return manifest.path_in(self.path)

    def csv(self, name):
        """One of the run's CSV files (csvfile's names), parsed once; None when absent."""
        if name not in self._cache:
            self._cache[name] = csvfile.read_csv(os.path.join(self.path, name),
                                                 csvfile.TEXT_COLUMNS.get(name),
                                                 files=integrity.files_of(self.manifest))
        return self._cache[name]

    @property
    def train(self):
        return self.csv(csvfile.TRAIN)

    @property
    def eval(self):
        return self.csv(csvfile.EVAL)

    @property
    def rewards(self):
        return self.csv(csvfile.REWARDS)

    @property
    def roles(self):
        return self.csv(csvfile.ROLES)

    @property
    def timing(self):
        return self.csv(csvfile.TIMING)

    @property
    def cost(self):
        """{metric: value} from cost.csv, or None."""
        c = self.csv(csvfile.COST)
        if c is None or "metric" not in c or "value" not in c:
            return None
        return {str(m): float(v) for m, v in zip(c["metric"], c["value"])}

    @property
    def wall_s(self):
        """The run's wall seconds from its manifest, NaN when not recorded."""
        return manifest.seconds(self.manifest, manifest.WALL_S, self.manifest_path)

    @property
    def cpu_s(self):
        """The run's CPU seconds from its manifest, NaN when not recorded."""
        return manifest.seconds(self.manifest, manifest.CPU_S, self.manifest_path)

    @property
    def started(self):
        """When the run started (UTC datetime), None when its manifest does not say."""
        return manifest.utc_time(self.manifest, manifest.STARTED_UTC, self.manifest_path)

    @property
    def finished(self):
        """When the run finished (UTC datetime), None when its manifest does not say."""
        return manifest.utc_time(self.manifest, manifest.FINISHED_UTC, self.manifest_path)

    def facts(self, kinds=("bit_deciding", "machine")):
        """{key: value} of the manifest keys of these kinds (schema.json) that it holds."""
        return {k: self.manifest[k] for kind in kinds for k in schema.SCHEMA.keys(kind)
                if k in self.manifest}

    def fingerprint(self, free_keys=VARIED_KEYS):
        """The config without the (table, key)s in free_keys, as a string: equal for runs
        of one experiment."""
        cfg = json.loads(json.dumps(self.config))
        for table, key in free_keys:
            cfg.get(table, {}).pop(key, None)
        return json.dumps(cfg, sort_keys=True)

    def config_value(self, table, key, missing=None):
        """The run's config value of table.key: its manifest's, else the key's default when
        the manifest records it only when set (schema defaults_when_unrecorded), else
        missing."""
        got = self.config.get(table, {}).get(key, MISSING)
        if got is MISSING:
            got = schema.SCHEMA.defaults_when_unrecorded.get("%s.%s" % (table, key), missing)
        return got

    def disagreement(self, values):
        """The first key of values, {(table, key): value} in sorted order, whose config value
        differs (same_value) from it, as (table, key, the run's value or missing), or None."""
        for (t, k), want in sorted(values.items()):
            got = self.config_value(t, k, MISSING)
            if got is MISSING or not same_value(got, want):
                return t, k, got
        return None

    def world(self):
        """What decides the evaluation worlds a run plays: its config's env and reward
        tables and run.eval_episodes (the manifest's eval_episodes where the config has
        none)."""
        run = self.config.get("run", {})
        episodes = run.get("eval_episodes", self.manifest.get("eval_episodes"))
        return {"env": self.config.get("env", {}), "reward": self.config.get("reward", {}),
                "run.eval_episodes": episodes}

    def __repr__(self):
        return "Run(%s seed %s)" % (self.key.label(lr=True), self.seed)


def world_difference(a, b):
    """How the worlds of runs a and b differ (Run.world), in words ("env.size 20, not 15;
    reward.w_ally 0.2, not 0.5"), or "" when they played the same world."""
    wa, wb = a.world(), b.world()
    out = []
    for part in ("env", "reward"):
        ta, tb = wa[part] if isinstance(wa[part], dict) else {}, \
            wb[part] if isinstance(wb[part], dict) else {}
        for k in sorted(set(ta) | set(tb)):
            if ta.get(k) != tb.get(k):
                out.append("%s.%s %s, not %s" % (part, k, ta.get(k, "unset"), tb.get(k, "unset")))
    if wa["run.eval_episodes"] != wb["run.eval_episodes"]:
        out.append("run.eval_episodes %s, not %s" % (wa["run.eval_episodes"],
                                                     wb["run.eval_episodes"]))
    return "; ".join(out)


def same_world(a, b):
    """Whether runs a and b played the same evaluation worlds: the same env and reward
    tables and run.eval_episodes (Run.world). The one test of whether an external run is
    shown beside forage's runs."""
    return a.world() == b.world()


def eval_problem(run):
    """Why the evaluation of a complete run cannot be used, or None: eval.csv missing,
    empty, or with fewer rows than the manifest's eval_episodes (a run that evaluates
    nothing, as the timing suites do, has a header-only eval.csv and is fine). Raises
    ResultsError when the file is damaged (read_csv)."""
    if not os.path.exists(os.path.join(run.path, csvfile.EVAL)):
        return "eval.csv is missing"
    e = run.eval
    if e is None:
        return "eval.csv is empty"
    rows = len(next(iter(e.values()))) if e else 0
    if rows < run.eval_episodes:
        return "eval.csv has %d of the %d evaluation episodes" % (rows, run.eval_episodes)
    return None


class Results:
    """The complete, deduplicated runs of one results root, grouped by Key. External runs
    among `runs` are kept apart, never in runs, groups or lrs(): external (their runs) and
    external_groups ({Key: runs by seed}, one per team), shown beside the forage runs of
    their world by the reports that show them, in none of their claims."""

    def __init__(self, root, runs, ignored_notes=(), left_out=()):
        self.root = root
        self.runs = [r for r in runs if not r.external]
        self.external = [r for r in runs if r.external]
        # [(path, why)]: the external runs load_root left out (another world).
        self.external_left_out = list(left_out)
        self.notes = list(ignored_notes)
        self.groups = self._group(self.runs)
        self.external_groups = self._group(self.external)

    def _group(self, runs):
        groups = {}
        for r in runs:
            groups.setdefault(r.key, []).append(r)
        for k in list(groups):
            by_seed = {}
            for r in sorted(groups[k], key=lambda r: (r.seed, r.path)):
                if r.seed in by_seed:
                    self.notes.append("%s: two runs of seed %s with different configs; kept %s"
                                      % (k.label(lr=True), r.seed, by_seed[r.seed].path))
                    continue
                by_seed[r.seed] = r
            groups[k] = list(by_seed.values())
        return groups

    def keys(self):
        return sorted(self.groups, key=Key.sort_key)

    def external_entries(self):
        """[(Key, runs sorted by seed)] of the external teams, by name."""
        return [(k, self.external_groups[k])
                for k in sorted(self.external_groups, key=Key.sort_key)]

    def lrs(self):
        return sorted({k.lr for k in self.groups if k.lr is not None})

    def has_lr(self, lr):
        return any(_isclose(lr, x) for x in self.lrs())

    def get(self, approach, lr, split=None):
        """The runs of one group (sorted by seed), [] when absent. split = (L, E)."""
        for k, runs in self.groups.items():
            if k.approach != approach or not _isclose(k.lr, lr):
                continue
            if approach == "sharing":
                if split is None or (k.lifetimes, k.epl) != tuple(int(x) for x in split):
                    continue
            return runs
        return []

    def sharing_splits(self, lr):
        """Sharing keys at a learning rate, from the least to the most frequent sharing."""
        ks = [k for k in self.groups if k.approach == "sharing" and _isclose(k.lr, lr)]
        return sorted(ks, key=lambda k: (k.lifetimes, k.epl))

    def approach_groups(self, lr, split):
        """[(approach, runs)] for sharing at `split`, MARL and centralised, where present."""
        out = []
        for a in APPROACH_ORDER:
            runs = self.get(a, lr, split if a == "sharing" else None)
            if runs:
                out.append((a, runs))
        return out


# ------------------------------------------------------------------------- the loaders

def _walk(root):
    """(run directories, notes): the directories under root holding a manifest, in
    directory order, hidden directories skipped. Symlinked directories are followed, each
    directory read once by its real path (os.path.realpath), so a link loop ends and two
    names of one run count once: the tree without links first, then what the links reach,
    level by level (a directory is known by its first path with the fewest links). A
    dangling symlink outside a run directory is a note (one inside is the integrity
    check's: a listed file missing)."""
    name = schema.SCHEMA.manifest
    found, notes, seen = [], [], set()
    pending = [root]
    while pending:
        links = []
        for top in pending:
            if os.path.realpath(top) in seen:
                continue
            for dirpath, dirnames, filenames in os.walk(top):
                real = os.path.realpath(dirpath)
                if real in seen:
                    dirnames[:] = []
                    continue
                seen.add(real)
                keep = []
                for d in sorted(dirnames):
                    if d.startswith("."):
                        continue
                    if os.path.islink(os.path.join(dirpath, d)):
                        links.append(os.path.join(dirpath, d))  # followed on the next level
                    else:
                        keep.append(d)
                dirnames[:] = keep
                if name in filenames:
                    found.append(dirpath)
                    continue
                for f in sorted(filenames):
                    p = os.path.join(dirpath, f)
                    if not f.startswith(".") and os.path.islink(p) and not os.path.exists(p):
                        try:
                            target = os.readlink(p)
                        except OSError:
                            target = "?"
                        notes.append("%s: a dangling symlink (to %s), skipped" % (p, target))
        pending = links
    # Directory order whatever the links: by path components (the order of a walk that
    # visits each directory's entries sorted).
    found.sort(key=lambda d: os.path.relpath(d, root).split(os.sep))
    return found, sorted(notes)


def find_run_dirs(root):
    """Directories under root holding a manifest, in directory order; hidden directories
    are skipped, symlinked ones followed (each directory once, _walk)."""
    return _walk(root)[0]


def _read_run(d, need_config, suites=None):
    """(Run, None) for a complete run directory whose files check out, else (None, the
    note saying why not). suites: the manifest's suite must be one of them, else
    (None, None) before any file is checked."""
    m, why = manifest.read(d)
    if why:
        return None, "%s: %s, skipped" % (d, why)
    if not manifest.is_complete(m):
        status = m.get("status") if isinstance(m, dict) else None
        return None, "%s: status %r, skipped" % (d, status)
    if need_config and not m.get("config"):
        return None, "%s: manifest without config, skipped" % d
    why = manifest.place_problem(d, m)
    if why:
        return None, "dropped %s: its manifest %s" % (d, why)
    if suites is not None and m.get("suite") not in suites:
        return None, None
    why = integrity.run_problem(d, m)
    if why:
        return None, "dropped %s: %s" % (d, why)
    return Run(d, m), None


def _run_dirs(root, notes):
    if not os.path.isdir(root):
        return []
    dirs, walk_notes = _walk(root)
    notes.extend(walk_notes)
    return dirs


def complete_runs(root, need_config=False):
    """(runs, notes): a Run for every directory under root whose manifest says it is
    complete and whose files check out (integrity.run_problem), in directory order,
    copies included. notes say which were skipped and why (an unreadable manifest, another
    status, no config when need_config, a file not as the manifest lists it, a dangling
    symlink)."""
    runs, notes = [], []
    for d in _run_dirs(root, notes):
        run, why = _read_run(d, need_config)
        if why:
            notes.append(why)
        else:
            runs.append(run)
    return runs, notes


def dedupe(runs):
    """One run per config_sha256: the original (no same_as) preferred, then the first path."""
    by_sha = {}
    for r in sorted(runs, key=lambda r: (r.same_as is not None, r.path)):
        if r.sha and r.sha in by_sha:
            continue
        by_sha[r.sha or r.path] = r
    return list(by_sha.values())


def unique_runs(root, suites=None, need_eval=False, keep_copies=False):
    """(runs, notes, n_found): every complete run under root whose files check out (of
    `suites` only, when given, by manifest "suite": the others' files are not checked),
    deduplicated by config_sha256 preferring the original (no same_as), then the first
    path; n_found counts the complete runs before deduplication.
    need_eval: drop (with a note saying why) the runs whose evaluation cannot be used
    (eval_problem), before deduplication, so an intact copy stands in for a damaged one.
    keep_copies: no deduplication (a caller that drops runs first dedupes after)."""
    notes = []
    runs = []
    other_suites = 0
    if not os.path.isdir(root):
        notes.append("results root %s does not exist" % root)
    for d in _run_dirs(root, notes):
        run, why = _read_run(d, need_config=True, suites=suites)
        if why:
            notes.append(why)
            continue
        if run is None:
            other_suites += 1
            continue
        why = eval_problem(run) if need_eval else None
        if why:
            notes.append("dropped %s: %s" % (d, why))
            continue
        runs.append(run)
    if other_suites:
        notes.append("%d run(s) of suites other than %s left out" % (
            other_suites, ", ".join(sorted(suites))))
    return (runs if keep_copies else dedupe(runs)), notes, len(runs)


def largest_family(runs, free_keys=VARIED_KEYS):
    """The runs of the largest family equal in everything but free_keys (Run.fingerprint),
    in their given order; ties go to the first fingerprint in sorted order."""
    fams = {}
    for r in runs:
        fams.setdefault(r.fingerprint(free_keys), []).append(r)
    if not fams:
        return []
    return fams[max(sorted(fams), key=lambda f: len(fams[f]))]


def load_root(root, quiet=False, suites=None):
    """Load every complete run under root (dropping, with a note, those whose eval.csv is
    missing or short), dedupe by config_sha256, and keep the runs of
    the largest family of comparable configs (equal in everything but approach, split,
    learning rate and seed), so a sensitivity suite in the same root is not pooled in.
    suites: only the runs of these suites (manifest "suite"), so that an identical run of
    another suite (the sensitivity suite's default cell is the paper's 10 x 40 cell) does
    not stand in for the paper suite's own, with its own timing.
    External runs are never pooled (nor counted in choosing the family): those that played
    the world of the runs used (same_world) are the Results' external runs; the others are
    left out with a note naming each (Results.external_left_out)."""
    unique, notes, n_found = unique_runs(root, suites, need_eval=True)
    external = [r for r in unique if r.external]
    chosen = largest_family([r for r in unique if not r.external])
    others = len(unique) - len(external) - len(chosen)
    if chosen and others:
        notes.append("%d run(s) with other settings (e.g. another suite's world or reward "
                     "weights) are not pooled with the %d runs used" % (others, len(chosen)))
    beside, left_out = [], []
    for r in sorted(external, key=lambda r: r.path):
        if chosen and same_world(r, chosen[0]):
            beside.append(r)
            continue
        why = ("it played another world than the %d forage runs used (%s)" % (
            len(chosen), world_difference(r, chosen[0])) if chosen
            else "no forage run of its world to show it beside")
        left_out.append((r.path, why))
        notes.append("left out %s, an external run (%s): %s" % (r.path, r.approach, why))
    res = Results(root, sorted(chosen, key=lambda r: r.path) + beside, notes, left_out)
    res.n_found = n_found
    res.n_unique = len(unique)
    if not quiet:
        for n in res.notes:
            note(n)
    return res


def common_seeds(groups):
    """[runs] of each group, kept to the runs made together: one CPU model (manifest
    cpu_model) and the seeds that every group has on it, of the CPU model with the most
    such seeds (ties: the first name). Time compared between cells must come from the same
    hardware: the seed suites add seeds to some cells later, on whatever CPU the machine
    then has. With no seed common to every group on any one CPU, every run: there is no
    subset to prefer."""
    groups = [list(g) for g in groups]
    if not groups:
        return []
    cpu = lambda r: r.manifest.get("cpu_model")  # noqa: E731
    best, best_seeds = None, set()
    for m in sorted({str(cpu(r)) for g in groups for r in g}):
        seeds = set.intersection(*[{r.seed for r in g if str(cpu(r)) == m} for g in groups])
        if len(seeds) > len(best_seeds):
            best, best_seeds = m, seeds
    if not best_seeds:
        return groups
    return [[r for r in g if str(cpu(r)) == best and r.seed in best_seeds] for g in groups]


def run_period(runs):
    """(first start, last finish, n without times) over runs, from their manifests'
    started_utc and finished_utc; a run missing either is counted as without times, and
    first / last are None when no run has both. Never the files' modification times: a
    fresh clone would give the clone's time."""
    starts, finishes, missing = [], [], 0
    for r in runs:
        s, f = r.started, r.finished
        if s is None or f is None:
            missing += 1
            continue
        starts.append(s)
        finishes.append(f)
    if not starts:
        return None, None, missing
    return min(starts), max(finishes), missing


def parse_suites(text):
    """'a,b' -> {'a', 'b'}; None or '' -> None (every suite)."""
    if not text:
        return None
    return {x.strip() for x in text.split(",") if x.strip()}


def parse_split(text):
    """'10,40' or '10x40' -> (10, 40)."""
    parts = text.replace("x", ",").replace("X", ",").split(",")
    if len(parts) != 2:
        raise ValueError("a split is L,E (lifetimes, episodes per lifetime), got %r" % text)
    return int(parts[0]), int(parts[1])
