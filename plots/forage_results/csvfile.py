"""The CSV files of a run directory (results and traces), parsed strictly.

The runner writes every number as a number; the columns that hold text are listed here by
file. A run's file that does not read as the runner writes it (not UTF-8, a field that is
not a number, a row of the wrong length) raises ResultsError naming the file, line and
column. A run's file is parsed from the bytes checked against its manifest as they were read
(integrity.read_listed), so what is parsed is what was checked.
"""

import csv
import io
import math
import os

import numpy as np

from . import integrity, schema
from .errors import ResultsError

# The files the reader opens by name; check() ties each to schema.json's lists.
TRAIN, EVAL, REWARDS, ROLES, TIMING, COST = (
    "train.csv", "eval.csv", "rewards.csv", "roles.csv", "timing.csv", "cost.csv")
CONFIG = "config.toml"
TRACE, RESOURCES = "trace.csv", "resources.csv"

# The columns of the runner's CSV files that hold text; every other column is a number.
TEXT_COLUMNS = {
    TRAIN: (), EVAL: (), REWARDS: ("role",), ROLES: ("phase", "role"), TIMING: ("phase",),
    COST: ("metric", "unit"), TRACE: ("role", "action"), RESOURCES: (),
}


def check(s):
    """Raise ResultsError unless schema s lists every file read here by name."""
    s.check_named([(f, "run_files") for f in (TRAIN, EVAL, REWARDS, ROLES, TIMING, COST, CONFIG)]
                  + [(f, "trace_files") for f in (TRACE, RESOURCES)], "plots/forage_results")


check(schema.SCHEMA)


def in_run_dir(path):
    """Whether a file lies in a run directory (beside the schema's manifest)."""
    return os.path.exists(os.path.join(os.path.dirname(path), schema.SCHEMA.manifest))


_BESIDE = object()  # read_csv's files default: the map of the manifest beside the file


def read_csv(path, text_columns=None, files=_BESIDE):
    """Parse a CSV file into {column: array}; None when the file does not exist.

    For the runner's files in a run directory (TEXT_COLUMNS, by file name, beside a
    manifest) or when text_columns is given, the file is checked: every row has as many
    fields as the header, and every field of a column that is not text is a number (empty
    fields are NaN); anything else raises ResultsError naming the file, line and column.
    Text columns are arrays of strings. Other files are read leniently: a column with a
    non-numeric field stays strings. A file that is not UTF-8 text, or cannot be read,
    raises ResultsError.

    A file in a run directory is checked against its manifest's files map before it is
    parsed (integrity.read_listed): the bytes parsed are the bytes whose size and sha256
    were compared, and a file there unlisted, or not as listed, raises ResultsError. files:
    that map (Run passes its manifest's, read once), None for no check; by default the map
    of the manifest beside the file, if any. Only regular files are opened (a FIFO in a
    file's place is a ResultsError, not a hang)."""
    run_file = in_run_dir(path)
    if text_columns is None and run_file:
        text_columns = TEXT_COLUMNS.get(os.path.basename(path))  # a run directory's file
    if files is _BESIDE:
        files = integrity.files_beside(path) if run_file else None
    data = integrity.read_listed(path, files)
    if data is None:
        return None
    return parse_csv(path, data, text_columns)


def parse_csv(path, data, text_columns=None):
    """The bytes of a CSV file (named path in errors) parsed as read_csv says."""
    strict = text_columns is not None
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


def read_file(path_or_dir, name):
    """A run's (or trace directory's) CSV `name`, given the file or its directory, parsed
    strictly by its TEXT_COLUMNS; None when it does not exist."""
    path = os.path.join(path_or_dir, name) if os.path.isdir(path_or_dir) else path_or_dir
    return read_csv(path, TEXT_COLUMNS[name])


def rows_of(cols):
    """{column: array} -> one dict per row (numbers as floats, text as strings)."""
    if not cols:
        return []
    names = list(cols)
    n = len(cols[names[0]])
    return [{k: (cols[k][i] if cols[k].dtype == object else float(cols[k][i])) for k in names}
            for i in range(n)]


def csv_cell(v):
    """A value as the reports' CSVs write it: "" for None and NaN, floats in %.10g."""
    if v is None:
        return ""
    if isinstance(v, float):
        return "" if math.isnan(v) else "%.10g" % v
    return v
