"""A run directory's manifest: reading it, the complete-run check, the keys read by name.

The manifest's name and its keys by kind come from schema.json. The reader needs a few
keys by name (the run's seconds, when it ran, the run it copies); check() ties each to
its kind in the schema.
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


def check(s):
    """Raise ResultsError unless schema s has every key read here by name, of its kind."""
    s.check_named([(WALL_S, "timing_keys"), (CPU_S, "timing_keys"),
                   (STARTED_UTC, "provenance_keys"), (FINISHED_UTC, "provenance_keys"),
                   (SAME_AS, "provenance_keys")], "plots/forage_results")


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
