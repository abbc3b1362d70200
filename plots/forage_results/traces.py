"""The trace of a run's first evaluation episodes, or of `forage simulate --trace DIR`.

A trace directory holds trace.csv (a row per active agent and step), resources.csv (the
resources at each episode's start) and, for the grid size, config.toml.
"""

import math
import os
import re

from . import integrity
from .csvfile import CONFIG, RESOURCES, TRACE, in_run_dir, read_file, rows_of

_INTS = ("episode", "step", "agent", "x", "y")
_PARTS = ("r_c", "r_e", "r_a", "reward")


def has_trace(trace_dir):
    return os.path.exists(os.path.join(trace_dir, TRACE))


def _or(v, default):
    return default if isinstance(v, float) and math.isnan(v) else v


def read_trace(path):
    """trace.csv (the file or its directory) -> list of row dicts (ints for episode, step,
    agent, x, y, collected; floats for the reward parts, 0 when empty; strings for role and
    action); None when the file does not exist."""
    cols = read_file(path, TRACE)
    if cols is None:
        return None
    rows = []
    for r in rows_of(cols):
        if math.isnan(r.get("episode", math.nan)):
            continue
        d = {k: int(r[k]) for k in _INTS}
        d["role"] = r["role"]
        d["action"] = r.get("action", "")
        d["collected"] = int(_or(r.get("collected", 0.0), 0.0))
        d.update({k: _or(r.get(k, 0.0), 0.0) for k in _PARTS})
        rows.append(d)
    return rows


def read_resources(path):
    """resources.csv (the file or its directory) -> {episode: [(x, y), ...]} (the resources
    at the episode's start); {} when the file does not exist."""
    out = {}
    for r in rows_of(read_file(path, RESOURCES)):
        if not math.isnan(r.get("episode", math.nan)):
            out.setdefault(int(r["episode"]), []).append((int(r["x"]), int(r["y"])))
    return out


def config_size(trace_dir):
    """``size`` under ``[env]`` in trace_dir/config.toml, or None (no such file)."""
    path = os.path.join(trace_dir, CONFIG)
    # In a run directory, checked against its manifest as the CSV files are; a FIFO or a
    # directory in its place is a ResultsError, never opened.
    data = integrity.read_listed(path, integrity.files_beside(path) if in_run_dir(path) else None)
    if data is None:
        return None
    try:
        import tomllib
        size = tomllib.loads(data.decode()).get("env", {}).get("size")
        return int(size) if size is not None else None
    except Exception:  # noqa: BLE001 - fall back to a plain scan of the [env] table
        table = None
        for line in data.decode(errors="replace").splitlines():
            line = line.split("#", 1)[0].strip()
            m = re.match(r"^\[([^\]]+)\]$", line)
            if m:
                table = m.group(1).strip()
                continue
            m = re.match(r"^size\s*=\s*([0-9]+)", line)
            if m and table == "env":
                return int(m.group(1))
    return None
