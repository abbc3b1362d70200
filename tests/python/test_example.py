"""examples/python_iql.py runs as a user copies it: a few episodes, learning included."""

import csv
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def test_iql_example_trains_and_writes_its_curve():
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "iql.csv")
        # 3 episodes of 50 steps with a warmup of 40: every learner makes updates.
        run = subprocess.run([sys.executable, os.path.join(ROOT, "examples", "python_iql.py"),
                              "--episodes", "3", "--warmup", "40", "--out", out],
                             cwd=ROOT, capture_output=True, text=True, env=os.environ)
        assert run.returncode == 0, run.stderr
        assert "steps/s from Python" in run.stdout
        with open(out) as f:
            rows = list(csv.DictReader(f))
    assert [int(r["episode"]) for r in rows] == [0, 1, 2]
    assert all(int(r["team_resources"]) >= 0 for r in rows)
    assert float(rows[0]["epsilon"]) == 1.0
