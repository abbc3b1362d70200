"""The run directory's format, as the C++ side states it.

plots/schema.json is the output of `forage schema --json` (a ctest keeps the two equal):
the run files, the trace files, the files an external run (forage_env.evaluate) must list,
the manifest's name, the manifest keys by kind
(bit-deciding, machine, provenance, timing, integrity), which result columns and cost
metrics are timing, the config keys that change no result, the defaults of the config keys
a manifest records only when set (defaults_when_unrecorded), and the approaches (their
order, labels and marks, from config/approaches.h). The reader takes every such list from here and repeats none of them;
a key or file the reader needs by name is checked against it (check_named), so a rename on
the C++ side fails in one line instead of reading as absent.

Everything reads the active schema as `schema.SCHEMA` at call time; a test may put another
one there (load(path) of an edited copy) and see the reader follow it.
"""

import json
import os

from .errors import ResultsError

SCHEMA_PATH = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                           "schema.json")

_LISTS = ("run_files", "trace_files", "external_run_files", "bit_deciding_keys", "machine_keys",
          "provenance_keys", "timing_keys", "output_only_config_keys")
_STRINGS = ("manifest", "integrity_key", "timing_column_suffix", "timing_metric_suffix")
# Each approach row's text fields (config/approaches.h, in the order the C++ lists them).
_APPROACH_FIELDS = ("name", "label", "short_label", "colour", "marker", "hatch")
# The manifest key kinds, in the order `forage schema` prints them.
KINDS = ("bit_deciding", "machine", "provenance", "timing")


class Schema:
    """One schema.json: its lists as tuples and its strings as attributes."""

    def __init__(self, data, path):
        self.path = path
        for k in _LISTS:
            v = data.get(k)
            if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
                raise ResultsError("%s: '%s' is not a list of names" % (path, k))
            setattr(self, k, tuple(v))
        for k in _STRINGS:
            v = data.get(k)
            if not isinstance(v, str) or not v:
                raise ResultsError("%s: '%s' is not a name" % (path, k))
            setattr(self, k, v)
        unrecorded = data.get("defaults_when_unrecorded")
        if not isinstance(unrecorded, dict) or not all(
                isinstance(k, str) and "." in k and isinstance(v, (str, int, float, bool))
                for k, v in unrecorded.items()):
            raise ResultsError("%s: 'defaults_when_unrecorded' is not an object of "
                               "table.key: default" % path)
        self.defaults_when_unrecorded = dict(unrecorded)
        approaches = data.get("approaches")
        if not isinstance(approaches, list) or not approaches or not all(
                isinstance(a, dict) and all(isinstance(a.get(f), str) for f in _APPROACH_FIELDS)
                and isinstance(a.get("in_paper"), bool) for a in approaches):
            raise ResultsError("%s: 'approaches' is not a list of approach rows (%s, in_paper)"
                               % (path, ", ".join(_APPROACH_FIELDS)))
        self.approaches = tuple(dict(a) for a in approaches)

    def keys(self, kind):
        """The manifest keys of one kind (KINDS)."""
        return getattr(self, kind + "_keys")

    def kind(self, key):
        """The kind of a manifest key (KINDS, or "integrity"), None for the others."""
        if key == self.integrity_key:
            return "integrity"
        return next((k for k in KINDS if key in self.keys(k)), None)

    def fact_keys(self):
        """Bit-deciding then machine keys: the facts of the machine a run was made on."""
        return self.bit_deciding_keys + self.machine_keys

    def is_timing_column(self, name):
        """A result CSV column that holds timing (its name ends in the timing suffix)."""
        s = self.timing_column_suffix
        return len(name) >= len(s) and name.endswith(s)

    def is_timing_metric(self, metric):
        """A cost.csv metric that holds timing."""
        return metric.endswith(self.timing_metric_suffix)

    def check_named(self, names, where):
        """Raise ResultsError unless every (name, lists) in names is in one of those lists
        (an attribute name, or a tuple of them): the names a reader uses for files and keys,
        checked against this schema."""
        for name, lists in names:
            lists = (lists,) if isinstance(lists, str) else tuple(lists)
            if not any(name in getattr(self, a) for a in lists):
                raise ResultsError("%s: %s reads '%s', which is not among its %s"
                                   % (self.path, where, name, " or ".join(lists)))


def load(path=SCHEMA_PATH):
    """Read a schema.json; ResultsError naming the file when it cannot be read."""
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except (OSError, ValueError) as e:
        raise ResultsError("%s: cannot be read as the run directory's schema (%s)"
                           % (path, e)) from None
    if not isinstance(data, dict):
        raise ResultsError("%s: not a JSON object" % path)
    return Schema(data, path)


SCHEMA = load()
