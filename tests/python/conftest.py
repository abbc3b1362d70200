"""Fixtures the Python tests share."""

import os
import shutil
import subprocess
import tempfile

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
FORAGE = os.environ.get("FORAGE", os.path.join(ROOT, "build", "forage"))


@pytest.fixture(scope="module")
def saved_runs():
    """A fresh directory holding runs/: tests/data/eval.toml made by forage run (every
    approach, tiny runs that save their networks and trace two evaluation episodes)."""
    tmp = tempfile.mkdtemp(prefix="forage-saved-runs-")
    subprocess.run([FORAGE, "run", os.path.join(ROOT, "tests", "data", "eval.toml"), "-o",
                    os.path.join(tmp, "runs"), "-j", "2"], check=True, capture_output=True)
    yield tmp
    shutil.rmtree(tmp, ignore_errors=True)
