"""Shared loader and statistics for forage results.

A results root holds ``<suite>/<cell>/seed-<k>/`` run directories written by the C++
runner (``forage run``). This module finds the complete runs under a root, parses their
files, deduplicates copies (same ``config_sha256``), and groups the runs by what the
manifest's config says they are -- approach, lifetime split and learning rate -- never by
suite or cell names, so the same code reads the paper root and the quick root.

Statistics: a seeded percentile bootstrap over seeds (seeds are the unit of replication;
episodes within a run are not independent replicates of the training), and the mean over
seeds of the within-seed variance over the evaluation episodes.

A results file that cannot be read as the runner writes it (not UTF-8, a field that is
not a number, a row of the wrong length) raises ResultsError, whose message is one line
naming the file and the problem; a complete run without its evaluation (eval.csv missing,
or fewer rows than the manifest's eval_episodes) is dropped with a note saying why.

Only numpy and the standard library are used.
"""

import csv
import io
import json
import math
import os
import sys

import numpy as np

# The bootstrap's defaults: fixed so every report and figure is reproducible byte for byte.
N_BOOT = 10000
BOOT_SEED = 20240501
LEVEL = 0.95

APPROACH_ORDER = ("sharing", "marl", "centralised")
APPROACH_LABEL = {"sharing": "single-agent learning\n(model sharing)",
                  "marl": "MARL", "centralised": "centralised DQN"}
APPROACH_SHORT = {"sharing": "sharing", "marl": "MARL", "centralised": "centralised"}

# Config keys that tell runs of one experiment apart; every other key must be equal for
# runs to be pooled or compared (the "fingerprint").
_VARIED_KEYS = (("run", "approach"), ("run", "lifetimes"), ("run", "episodes_per_lifetime"),
                ("run", "seeds"), ("run", "trace_eval"), ("dqn", "learning_rate"))


def note(msg):
    """A note for the user on stderr (skipped data, ignored runs)."""
    print("note: " + msg, file=sys.stderr)


class ResultsError(Exception):
    """A results root or file that cannot be read: the message is one line naming the path
    and the problem (scripts print it as "error: ..." and exit 1)."""


def _excepthook(kind, value, tb, _default=sys.excepthook):
    # A script that does not catch ResultsError still ends in one line, not a traceback
    # (the exit status of an uncaught exception is 1).
    if issubclass(kind, ResultsError):
        print("error: %s" % value, file=sys.stderr)
    else:
        _default(kind, value, tb)


if sys.excepthook is sys.__excepthook__:
    sys.excepthook = _excepthook


def check_root(root):
    """Raise ResultsError unless root is an existing directory."""
    if not os.path.exists(root):
        raise ResultsError("results root %s does not exist" % root)
    if not os.path.isdir(root):
        raise ResultsError("results root %s is not a directory" % root)


# ----------------------------------------------------------------------------- parsing

# The columns of the runner's CSV files that hold text (src/run/runner.cc); every other
# column of these files is a number.
TEXT_COLUMNS = {
    "train.csv": (), "eval.csv": (), "rewards.csv": ("role",), "roles.csv": ("phase", "role"),
    "timing.csv": ("phase",), "cost.csv": ("metric", "unit"),
}


def read_csv(path, text_columns=None):
    """Parse a CSV file into {column: array}; None when the file does not exist.

    For the runner's files in a run directory (TEXT_COLUMNS, by file name, beside a
    manifest.json) or when text_columns is given, the file is checked: every row has as
    many fields as the header, and every field of a column that is not text is a number
    (empty fields are NaN); anything else raises ResultsError naming the file, line and
    column. Text columns are arrays of strings. Other files are read leniently: a column
    with a non-numeric field stays strings. A file that is not UTF-8 text, or cannot be
    read, raises ResultsError."""
    if text_columns is None and os.path.exists(os.path.join(os.path.dirname(path),
                                                             "manifest.json")):
        text_columns = TEXT_COLUMNS.get(os.path.basename(path))  # a run directory's file
    strict = text_columns is not None
    try:
        with open(path, "rb") as f:
            data = f.read()
    except FileNotFoundError:
        return None
    except OSError as e:
        raise ResultsError("%s: cannot be read (%s)" % (path, e.strerror or e)) from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise ResultsError("%s: line %d: not UTF-8 text (byte 0x%02x at offset %d)"
                           % (path, data.count(b"\n", 0, e.start) + 1, data[e.start], e.start)) \
            from None
    try:
        rows = list(csv.reader(io.StringIO(text, newline="")))
    except csv.Error as e:
        raise ResultsError("%s: not a CSV file (%s)" % (path, e)) from None
    if not rows:
        return None
    header = [h.strip() for h in rows[0]]
    body = []
    for line, r in enumerate(rows[1:], start=2):
        if not r or not any(x.strip() for x in r):
            continue
        if strict and len(r) != len(header):
            raise ResultsError("%s: line %d has %d fields, the header %d"
                               % (path, line, len(r), len(header)))
        body.append((line, r))
    cols = {}
    for j, name in enumerate(header):
        raw = [(r[j].strip() if j < len(r) else "") for _, r in body]
        if strict and name in text_columns:
            cols[name] = np.array(raw, dtype=object)
            continue
        try:
            cols[name] = np.array([float(x) if x != "" else math.nan for x in raw], dtype=float)
        except ValueError:
            if strict:
                for (line, _), x in zip(body, raw):
                    try:
                        float(x or "nan")
                    except ValueError:
                        raise ResultsError("%s: line %d, column '%s': %r is not a number"
                                           % (path, line, name, x)) from None
            cols[name] = np.array(raw, dtype=object)
    return cols


def eval_problem(run):
    """Why the evaluation of a complete run cannot be used, or None: eval.csv missing,
    empty, or with fewer rows than the manifest's eval_episodes (a run that evaluates
    nothing, as the timing suites do, has a header-only eval.csv and is fine). Raises
    ResultsError when the file is damaged (read_csv)."""
    if not os.path.exists(os.path.join(run.path, "eval.csv")):
        return "eval.csv is missing"
    e = run.eval
    if e is None:
        return "eval.csv is empty"
    rows = len(next(iter(e.values()))) if e else 0
    if rows < run.eval_episodes:
        return "eval.csv has %d of the %d evaluation episodes" % (rows, run.eval_episodes)
    return None


def _isclose(a, b):
    return a is not None and b is not None and math.isclose(float(a), float(b), rel_tol=1e-9,
                                                            abs_tol=1e-15)


class Key:
    """What a group of runs is: approach, split (sharing only) and learning rate."""

    __slots__ = ("approach", "lifetimes", "epl", "lr")

    def __init__(self, approach, lifetimes, epl, lr):
        self.approach = approach
        # The split only matters to model sharing; the baselines train the same episodes.
        self.lifetimes = int(lifetimes) if approach == "sharing" and lifetimes is not None else None
        self.epl = int(epl) if approach == "sharing" and epl is not None else None
        self.lr = float(lr) if lr is not None else None

    def _t(self):
        return (self.approach, self.lifetimes, self.epl, self.lr)

    def __eq__(self, other):
        return isinstance(other, Key) and self._t() == other._t()

    def __hash__(self):
        return hash(self._t())

    def __repr__(self):
        return "Key(%s)" % self.label(lr=True)

    def split(self):
        return None if self.lifetimes is None else "%dx%d" % (self.lifetimes, self.epl)

    def label(self, lr=False):
        s = APPROACH_SHORT.get(self.approach, self.approach)
        if self.lifetimes is not None:
            s += " %d x %d" % (self.lifetimes, self.epl)
        if lr:
            s += ", lr %g" % self.lr
        return s

    def sort_key(self):
        a = APPROACH_ORDER.index(self.approach) if self.approach in APPROACH_ORDER else 99
        return (self.lr or 0.0, a, self.lifetimes or 0, self.epl or 0)


class Run:
    """One complete run directory; its CSV files are parsed on first use."""

    def __init__(self, path, manifest):
        self.path = path
        self.manifest = manifest
        self.config = manifest.get("config") or {}
        run = self.config.get("run", {})
        env = self.config.get("env", {})
        self.approach = run.get("approach", manifest.get("approach"))
        self.lifetimes = run.get("lifetimes")
        self.epl = run.get("episodes_per_lifetime")
        self.lr = self.config.get("dqn", {}).get("learning_rate")
        self.seed = manifest.get("seed")
        self.sha = manifest.get("config_sha256")
        self.same_as = manifest.get("same_as")
        self.n_team = 1 + int(env.get("allies", 4))
        self.n_adv = int(env.get("adversaries", 5))
        self.eval_episodes = int(manifest.get("eval_episodes") or run.get("eval_episodes") or 0)
        self.key = Key(self.approach, self.lifetimes, self.epl, self.lr)
        self._cache = {}

    def _csv(self, name):
        if name not in self._cache:
            self._cache[name] = read_csv(os.path.join(self.path, name + ".csv"),
                                         TEXT_COLUMNS.get(name + ".csv"))
        return self._cache[name]

    @property
    def train(self):
        return self._csv("train")

    @property
    def eval(self):
        return self._csv("eval")

    @property
    def rewards(self):
        return self._csv("rewards")

    @property
    def roles(self):
        return self._csv("roles")

    @property
    def timing(self):
        return self._csv("timing")

    @property
    def cost(self):
        """{metric: value} from cost.csv, or None."""
        c = self._csv("cost")
        if c is None or "metric" not in c or "value" not in c:
            return None
        return {str(m): float(v) for m, v in zip(c["metric"], c["value"])}

    def fingerprint(self):
        cfg = json.loads(json.dumps(self.config))
        for table, key in _VARIED_KEYS:
            cfg.get(table, {}).pop(key, None)
        return json.dumps(cfg, sort_keys=True)

    def __repr__(self):
        return "Run(%s seed %s)" % (self.key.label(lr=True), self.seed)


# ------------------------------------------------------------- per-run derived numbers

def eval_per_agent(run):
    """(team, adversaries): resources collected per agent in each evaluation episode
    (team total / team size, adversary total / adversary count), or None."""
    e = run.eval
    if e is None or "team_resources" not in e or "adversary_resources" not in e:
        return None
    if len(e["team_resources"]) == 0:
        return None
    return e["team_resources"] / run.n_team, e["adversary_resources"] / run.n_adv


def eval_wins(run):
    """(team wins, adversary wins, episodes) over the evaluation episodes. A team win is an
    episode where the team collects more than the adversaries (the runner's `success`), an
    adversary win one where the adversaries collect more; ties count for neither."""
    e = run.eval
    if e is None or "team_resources" not in e or len(e["team_resources"]) == 0:
        return None
    team, adv = e["team_resources"], e["adversary_resources"]
    team_wins = float(np.sum(team > adv))
    return team_wins, float(np.sum(adv > team)), len(team)


def reward_shares(run):
    """{agent name: (share_c, share_e, share_a)} from rewards.csv (training totals), with
    shares = r_c, r_e, r_a over their sum (r_e and r_a already carry Rc * we and Rc * wa).
    Agent 0 is the leader, agent i the i-th ally. Agents with zero total are NaN."""
    r = run.rewards
    if r is None or not all(c in r for c in ("agent", "r_c", "r_e", "r_a")):
        return None
    out = {}
    for i in range(len(r["agent"])):
        a = int(r["agent"][i])
        name = "leader" if a == 0 else "ally%d" % a
        parts = np.array([r["r_c"][i], r["r_e"][i], r["r_a"][i]], dtype=float)
        tot = parts.sum()
        out[name] = tuple(parts / tot) if tot > 0 else (math.nan,) * 3
    return out


def timing_row(run, phase="step"):
    """{'count','mean_s','var_s','p50_s','p99_s'} of one timing.csv phase, or None."""
    t = run.timing
    if t is None or "phase" not in t:
        return None
    for i, p in enumerate(t["phase"]):
        if str(p) == phase:
            return {k: float(t[k][i]) for k in ("count", "mean_s", "var_s", "p50_s", "p99_s") if k in t}
    return None


# ------------------------------------------------------------------------- the loader

class Results:
    """The complete, deduplicated runs of one results root, grouped by Key."""

    def __init__(self, root, runs, ignored_notes=()):
        self.root = root
        self.runs = runs
        self.notes = list(ignored_notes)
        self.groups = {}
        for r in runs:
            self.groups.setdefault(r.key, []).append(r)
        for k in list(self.groups):
            by_seed = {}
            for r in sorted(self.groups[k], key=lambda r: (r.seed, r.path)):
                if r.seed in by_seed:
                    self.notes.append("%s: two runs of seed %s with different configs; kept %s"
                                      % (k.label(lr=True), r.seed, by_seed[r.seed].path))
                    continue
                by_seed[r.seed] = r
            self.groups[k] = list(by_seed.values())

    def keys(self):
        return sorted(self.groups, key=Key.sort_key)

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


def find_run_dirs(root):
    """Directories under root holding a manifest.json; hidden directories are skipped."""
    found = []
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames[:] = sorted(d for d in dirnames if not d.startswith("."))
        if "manifest.json" in filenames:
            found.append(dirpath)
    return found


def unique_runs(root, suites=None, need_eval=False):
    """(runs, notes, n_found): every complete run under root (of `suites` only, when
    given, by manifest "suite"), deduplicated by config_sha256 preferring the original (no
    same_as), then the first path; n_found counts the complete runs before deduplication.
    need_eval: drop (with a note saying why) the runs whose evaluation cannot be used
    (eval_problem), before deduplication, so an intact copy stands in for a damaged one."""
    notes = []
    runs = []
    other_suites = 0
    if not os.path.isdir(root):
        notes.append("results root %s does not exist" % root)
    for d in find_run_dirs(root) if os.path.isdir(root) else []:
        try:
            with open(os.path.join(d, "manifest.json")) as f:
                m = json.load(f)
        except (OSError, ValueError) as e:
            notes.append("%s: unreadable manifest (%s), skipped" % (d, e))
            continue
        if not isinstance(m, dict) or m.get("status") != "complete":
            notes.append("%s: status %r, skipped" % (d, m.get("status") if isinstance(m, dict) else None))
            continue
        if not m.get("config"):
            notes.append("%s: manifest without config, skipped" % d)
            continue
        if suites is not None and m.get("suite") not in suites:
            other_suites += 1
            continue
        run = Run(d, m)
        why = eval_problem(run) if need_eval else None
        if why:
            notes.append("dropped %s: %s" % (d, why))
            continue
        runs.append(run)
    if other_suites:
        notes.append("%d run(s) of suites other than %s left out" % (
            other_suites, ", ".join(sorted(suites))))
    by_sha = {}
    for r in sorted(runs, key=lambda r: (r.same_as is not None, r.path)):
        if r.sha and r.sha in by_sha:
            continue
        by_sha[r.sha or r.path] = r
    return list(by_sha.values()), notes, len(runs)


def load_root(root, quiet=False, suites=None):
    """Load every complete run under root (dropping, with a note, those whose eval.csv is
    missing or short), dedupe by config_sha256, and keep the runs of
    the largest family of comparable configs (equal in everything but approach, split,
    learning rate and seed), so a sensitivity suite in the same root is not pooled in.
    suites: only the runs of these suites (manifest "suite"), so that an identical run of
    another suite (the sensitivity suite's default cell is the paper's 10 x 40 cell) does
    not stand in for the paper suite's own, with its own timing."""
    unique, notes, n_found = unique_runs(root, suites, need_eval=True)

    # One family of comparable configs.
    fams = {}
    for r in unique:
        fams.setdefault(r.fingerprint(), []).append(r)
    chosen = []
    if fams:
        best = max(sorted(fams), key=lambda f: len(fams[f]))
        chosen = fams[best]
        others = len(unique) - len(chosen)
        if others:
            notes.append("%d run(s) with other settings (e.g. another suite's world or reward "
                         "weights) are not pooled with the %d runs used" % (others, len(chosen)))
    res = Results(root, sorted(chosen, key=lambda r: r.path), notes)
    res.n_found = n_found
    res.n_unique = len(unique)
    if not quiet:
        for n in res.notes:
            note(n)
    return res


# --------------------------------------------------------------------------- statistics

class CI:
    """A point estimate with its bootstrap interval (lo, hi NaN when undefined)."""

    __slots__ = ("est", "lo", "hi", "n")

    def __init__(self, est, lo, hi, n):
        self.est, self.lo, self.hi, self.n = float(est), float(lo), float(hi), n

    def defined(self):
        return not (math.isnan(self.lo) or math.isnan(self.hi))

    def err(self):
        """Asymmetric error-bar half widths (for matplotlib), 0 when undefined."""
        if not self.defined():
            return (0.0, 0.0)
        return (max(self.est - self.lo, 0.0), max(self.hi - self.est, 0.0))

    def fmt(self, digits=1, scale=1.0, unit=""):
        f = "%%.%df" % digits
        s = f % (self.est * scale) + unit
        if self.defined():
            s += " [" + f % (self.lo * scale) + ", " + f % (self.hi * scale) + "]"
        else:
            s += " [CI n/a]"
        return s

    def __repr__(self):
        return "CI(%g, [%g, %g], n=%s)" % (self.est, self.lo, self.hi, self.n)


def bootstrap(groups, stat=None, n_boot=N_BOOT, level=LEVEL, seed=BOOT_SEED):
    """Percentile bootstrap of stat(mean of group 1, mean of group 2, ...).

    groups: sequence of 1-D arrays, each the per-seed values of one group; each group is
    resampled with replacement independently (seeds of different cells are independent
    runs). stat works elementwise on arrays (default: the single group's mean). The
    estimate is stat of the observed means; the interval is NaN when any group has fewer
    than 2 values (no spread to resample) or a group is empty."""
    groups = [np.asarray(g, dtype=float).ravel() for g in groups]
    groups = [g[~np.isnan(g)] for g in groups]
    if stat is None:
        if len(groups) != 1:
            raise ValueError("stat is required with several groups")
        stat = lambda m: m  # noqa: E731
    n = min((len(g) for g in groups), default=0)
    if n == 0:
        return CI(math.nan, math.nan, math.nan, 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        est = stat(*[g.mean() for g in groups])
    if n < 2:
        return CI(est, math.nan, math.nan, n)
    rng = np.random.default_rng(seed)
    means = []
    for g in groups:
        idx = rng.integers(0, len(g), size=(n_boot, len(g)))
        means.append(g[idx].mean(axis=1))
    with np.errstate(divide="ignore", invalid="ignore"):
        boot = np.asarray(stat(*means), dtype=float)
    boot = boot[~np.isnan(boot)]
    if boot.size == 0:
        return CI(est, math.nan, math.nan, n)
    a = (1.0 - level) / 2.0
    lo, hi = np.percentile(boot, [100 * a, 100 * (1 - a)])
    # Floating-point noise around a degenerate distribution must not exclude the estimate.
    if np.isclose(lo, est):
        lo = min(lo, est)
    if np.isclose(hi, est):
        hi = max(hi, est)
    return CI(est, lo, hi, n)


def mean_ci(values, **kw):
    """Mean over seeds with its bootstrap 95% CI."""
    return bootstrap([values], **kw)


def diff_ci(a, b, **kw):
    """mean(a) - mean(b), a and b independent per-seed samples."""
    return bootstrap([a, b], stat=lambda x, y: x - y, **kw)


def ratio_ci(a, b, **kw):
    """mean(a) / mean(b), a and b independent per-seed samples."""
    return bootstrap([a, b], stat=lambda x, y: x / y, **kw)


def within_seed_variance(per_seed_values, ddof=1):
    """Per seed, the variance over that seed's evaluation episodes (sample variance,
    ddof=1); returns the per-seed array (NaN for a seed with too few episodes)."""
    out = []
    for v in per_seed_values:
        v = np.asarray(v, dtype=float)
        out.append(float(np.var(v, ddof=ddof)) if len(v) > ddof else math.nan)
    return np.array(out)


def mean_within_seed_variance(per_seed_values, **kw):
    """Mean over seeds of the within-seed variance, with its bootstrap CI over seeds."""
    return mean_ci(within_seed_variance(per_seed_values), **kw)


def bootstrap_curves(curves, n_boot=2000, level=LEVEL, seed=BOOT_SEED):
    """Mean over seeds of equal-length curves (seeds x T) and its pointwise bootstrap band;
    the band is None with fewer than 2 seeds."""
    c = np.asarray(curves, dtype=float)
    mean = c.mean(axis=0)
    if c.shape[0] < 2:
        return mean, None, None
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, c.shape[0], size=(n_boot, c.shape[0]))
    boots = c[idx].mean(axis=1)
    a = (1.0 - level) / 2.0
    lo, hi = np.percentile(boots, [100 * a, 100 * (1 - a)], axis=0)
    return mean, lo, hi


def moving_average(x, window):
    """Trailing-edge-safe moving average: the mean of the last `window` values (fewer at
    the start), same length as x."""
    x = np.asarray(x, dtype=float)
    if window <= 1 or len(x) == 0:
        return x.copy()
    c = np.cumsum(np.insert(x, 0, 0.0))
    out = np.empty_like(x)
    for i in range(len(x)):
        j = max(0, i + 1 - window)
        out[i] = (c[i + 1] - c[j]) / (i + 1 - j)
    return out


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
