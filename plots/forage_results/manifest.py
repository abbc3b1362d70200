"""A run directory's manifest: reading it, the complete-run check, the keys read by name.

The manifest's name and its keys by kind come from schema.json. The reader needs a few
keys by name (the run's seconds, when it ran, the run it copies, whether it is an
external run); check() ties each to its kind in the schema.
"""

import datetime
import json
import math
import os

from . import integrity, schema
from .errors import ResultsError

COMPLETE = "complete"  # manifest "status" of a finished run (the runner writes it last)

# Manifest keys read by name, with their kind in schema.json.
WALL_S, CPU_S = "wall_s", "cpu_s"
STARTED_UTC, FINISHED_UTC = "started_utc", "finished_utc"
SAME_AS = "same_as"
EXTERNAL = integrity.EXTERNAL  # {"version", "facts", "played", "reported"}: forage_env.evaluate's


def check(s):
    """Raise ResultsError unless schema s has every key read here by name, of its kind."""
    s.check_named([(WALL_S, "timing_keys"), (CPU_S, "timing_keys"),
                   (STARTED_UTC, "provenance_keys"), (FINISHED_UTC, "provenance_keys"),
                   (SAME_AS, "provenance_keys"), (EXTERNAL, "provenance_keys")],
                  "plots/forage_results")


check(schema.SCHEMA)


def path_in(run_dir):
    """The manifest's path in a run directory."""
    return os.path.join(run_dir, schema.SCHEMA.manifest)


def read(run_dir):
    """(the parsed manifest, None), or (None, why) when it cannot be read as JSON (or is
    not a regular file: a FIFO there is refused unopened, integrity.read_bytes)."""
    try:
        data = integrity.read_bytes(path_in(run_dir))
        if data is None:
            raise FileNotFoundError("no %s" % schema.SCHEMA.manifest)
        return json.loads(data.decode("utf-8")), None
    except ResultsError as e:
        return None, "unreadable manifest (%s)" % str(e).split(": ", 1)[-1]
    except (OSError, ValueError) as e:
        return None, "unreadable manifest (%s)" % e


def is_external(m):
    """Whether a manifest is an external run's (integrity.is_external)."""
    return integrity.is_external(m)


def is_complete(m):
    """Whether a manifest says its run finished."""
    return isinstance(m, dict) and m.get("status") == COMPLETE


def seconds(m, key, where):
    """A timing key of a manifest as a float, NaN when absent; ResultsError naming the
    manifest when it is not a number."""
    v = m.get(key)
    if v is None:
        return math.nan
    try:
        return float(v)
    except (TypeError, ValueError):
        raise ResultsError("%s: %s %r is not a number" % (where, key, v)) from None


def utc_time(m, key, where):
    """A provenance time ("2026-12-15T15:56:05Z") as an aware datetime, None when absent
    (manifests written before the runner recorded times); ResultsError naming the manifest
    when it is not an ISO 8601 time."""
    v = m.get(key)
    if v is None:
        return None
    try:
        t = datetime.datetime.fromisoformat(str(v).replace("Z", "+00:00"))
    except ValueError:
        raise ResultsError("%s: %s %r is not an ISO 8601 UTC time" % (where, key, v)) from None
    if t.tzinfo is None:
        t = t.replace(tzinfo=datetime.timezone.utc)
    return t.astimezone(datetime.timezone.utc)


# The config keys the reader reads by name (runs.Run), with their types.
_TYPED_CONFIG = (("run", "approach", str), ("run", "lifetimes", int),
                 ("run", "episodes_per_lifetime", int), ("run", "eval_episodes", int),
                 ("dqn", "learning_rate", (int, float)), ("env", "allies", int),
                 ("env", "adversaries", int), ("env", "size", int))


def place_problem(run_dir, m):
    """Why manifest m disagrees with where it is or with itself, or None: a directory
    named seed-K holds seed K's manifest, in its cell's directory; the seed and episode
    counts are integers, not negative; the config is a table (forage's InspectRun checks
    the same); an external run's "external" is an object."""
    import re
    ints = {k: m.get(k) for k in ("seed", "training_episodes", "eval_episodes", "eval_successes")}
    for k, v in ints.items():
        if not isinstance(v, int) or isinstance(v, bool) or v < 0:
            return "%s is %r, not a count" % (k, v)
    if ints["eval_successes"] > ints["eval_episodes"]:
        return "eval_successes %d exceeds eval_episodes %d" % (ints["eval_successes"],
                                                              ints["eval_episodes"])
    if is_external(m) and not isinstance(m[EXTERNAL], dict):
        return "%s is %r, not an object" % (EXTERNAL, m[EXTERNAL])
    cfg = m.get("config")
    if "config" in m and not isinstance(cfg, dict):
        return "config is not a table"
    if cfg is not None:
        for table in cfg.values():
            if not isinstance(table, dict):
                return "config is not a table of tables"
        for t, k, kind in _TYPED_CONFIG:
            v = cfg.get(t, {}).get(k)
            if v is not None and (not isinstance(v, kind) or isinstance(v, bool)):
                return "config %s.%s is %r" % (t, k, v)
    path = os.path.normpath(run_dir)
    match = re.fullmatch(r"seed-([0-9]+)", os.path.basename(path))
    if match:
        if int(match.group(1)) != ints["seed"]:
            return "says seed %d, its directory is %s" % (ints["seed"], os.path.basename(path))
        cell = os.path.basename(os.path.dirname(path))
        if cell and cell != m.get("cell"):
            return "says cell %r, its directory is %s" % (m.get("cell"), cell)
    return None

