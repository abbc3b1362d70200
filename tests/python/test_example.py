"""examples/python_iql.py runs as a user copies it: a few episodes on vector_env at the
suite's settings, learning included, then the cell's evaluation worlds through
forage_env.evaluate, as an external run directory."""

import csv
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def test_iql_example_trains_evaluates_and_writes_both():
    with tempfile.TemporaryDirectory() as tmp:
        out, results = os.path.join(tmp, "iql.csv"), os.path.join(tmp, "results")
        # 4 worlds x 2 episodes of 50 steps with a warm-up of 40: every learner updates.
        run = subprocess.run([sys.executable, os.path.join(ROOT, "examples", "python_iql.py"),
                              "--num-envs", "4", "--episodes", "8", "--warmup", "40",
                              "--seed", "3", "--out", out, "--results", results],
                             cwd=ROOT, capture_output=True, text=True, env=os.environ)
        assert run.returncode == 0, run.stderr
        # The suite's DQN settings, not the example's own: SPEC's discount 0.8.
        assert "'discount': 0.8" in run.stdout and "'update_every': 4" in run.stdout
        assert "8 training episodes on 4 worlds at once, 400 world steps" in run.stdout
        with open(out) as f:
            rows = list(csv.DictReader(f))
        run_dir = os.path.join(results, "iql-py", "seed-3")
        with open(os.path.join(run_dir, "eval.csv")) as f:
            evaluation = list(csv.DictReader(f))
        with open(os.path.join(run_dir, "manifest.json")) as f:
            manifest = json.load(f)
        with open(os.path.join(run_dir, "cost.csv")) as f:
            cost = {r["metric"]: r["value"] for r in csv.DictReader(f)}
    assert [int(r["episode"]) for r in rows] == list(range(8))
    # World i of the first batch plays training episode i at its epsilon (start 1, x 0.995).
    assert [float(r["epsilon"]) for r in rows[:2]] == [1.0, 0.995]
    # The quick suite's 20 evaluation episodes, recorded as an external run of seed 3.
    assert len(evaluation) == 20 and manifest["eval_episodes"] == 20
    assert manifest["external"]["version"] == "examples/python_iql.py"
    assert manifest["training_episodes"] == 8 and cost["training_steps"] == "400"
    assert float(cost["train_cpu_s"]) > 0
    assert sum(int(r["success"]) for r in evaluation) == manifest["eval_successes"]
    for r in evaluation:
        assert int(r["success"]) == int(int(r["team_resources"]) > int(r["adversary_resources"]))
        assert int(r["adversary_resources"]) > 0  # the greedy adversaries collect
