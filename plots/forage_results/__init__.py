"""The one reader of forage run directories.

Every analysis module reads a results root (``<suite>/<cell>/seed-<k>/``, written by
``forage run``) through this package and nothing else: it finds the complete runs whose
files check out against their manifests (size, then sha256, of every file listed), parses
their manifests and CSV files (results and traces), deduplicates copies (same
``config_sha256``) and groups the runs by what their config says they are. The format of a
run directory -- its files, the manifest's name, the manifest keys by kind, which columns
are timing -- comes from plots/schema.json, the output of ``forage schema --json``.

    schema     plots/schema.json: the files, the key kinds, the timing suffixes
    integrity  a run's files against its manifest's "files" (regular file, size, sha256);
               the checked bytes the parsers read
    manifest   reading a manifest, the complete-run check, the keys read by name
    csvfile    the run's CSV files, parsed strictly (ResultsError naming file and line)
    traces     trace.csv, resources.csv and the grid size of a trace directory
    runs       Run, Key, Results; find (symlinks followed, each directory once), dedupe,
               group, load_root; when the runs were made; external runs (forage_env.evaluate)
               kept apart, beside the runs of their world (same_world)
    measures   per-run numbers: evaluation wins and collection, reward shares, timing

A results file that cannot be read as the runner writes it (not UTF-8, a field that is
not a number, a row of the wrong length) raises ResultsError, whose message is one line
naming the file and the problem; a complete run whose files do not check out (a manifest
without "files", or not listing eval.csv; a listed file missing, not a regular file, of
another size or sha256; a file the reader opens there unlisted) or without its evaluation
(fewer rows than the manifest's eval_episodes) is dropped with a note naming it and why,
which the reports print ("Notes from loading"). A run's file parsed is read once, hashed
as it is read and compared with the manifest: a file changed after its run was checked is
a ResultsError, never unchecked data.

The statistics over these runs live in forage_report.stats.
"""

from . import csvfile, integrity, manifest, schema
from .csvfile import TEXT_COLUMNS, csv_cell, read_csv
from .errors import ResultsError, check_root, note
from .measures import (eval_per_agent, eval_wins, explorer_gap, read_roles, reward_shares,
                       shaping_ra_shares, step_cpu_ms, step_wall_ms,
                       timing_phases, timing_row)
from .runs import (APPROACH_LABEL, APPROACH_ORDER, APPROACH_SHORT, MISSING, PAPER_APPROACHES,
                   VARIED_KEYS, Key, Results, Run, common_seeds, complete_runs, dedupe,
                   eval_problem, find_run_dirs, largest_family, load_root, parse_split,
                   parse_suites, run_period, same_value, same_world, unique_runs,
                   world_difference)
from .traces import config_size, has_trace, read_resources, read_trace

__all__ = [
    "csv_cell",
    "schema", "manifest", "csvfile", "integrity",
    "TEXT_COLUMNS", "read_csv", "ResultsError", "check_root", "note",
    "eval_per_agent", "eval_wins", "explorer_gap", "step_cpu_ms", "step_wall_ms", "read_roles", "reward_shares", "shaping_ra_shares", "timing_phases", "timing_row",
    "APPROACH_LABEL", "APPROACH_ORDER", "APPROACH_SHORT", "PAPER_APPROACHES", "VARIED_KEYS", "Key", "Results", "Run",
    "common_seeds", "complete_runs", "dedupe", "eval_problem", "find_run_dirs", "largest_family", "load_root",
    "parse_split", "parse_suites", "run_period", "same_world", "unique_runs", "world_difference",
    "config_size", "has_trace", "read_resources", "read_trace",
]
