"""forage_env.evaluate: a team trained outside forage, played on a cell's evaluation worlds
and written as a run directory by forage's own writers (train/external.h). A saved team
replayed through it gives its run's eval.csv byte for byte; forage status and verify read
the directory like any run; bad input writes nothing."""

import json
import os
import shutil
import subprocess

import numpy as np
import pytest

import forage_env

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
FORAGE = os.environ.get("FORAGE", os.path.join(ROOT, "build", "forage"))
APPROACHES = ["sharing", "marl", "centralised", "shared-dqn"]


@pytest.fixture(scope="module")
def runs(saved_runs):
    """A directory holding runs/ (conftest.saved_runs), the tests' outputs beside it."""
    return saved_runs


def read(path):
    with open(path, "rb") as f:
        return f.read()


@pytest.mark.parametrize("approach", APPROACHES)
def test_a_saved_team_replayed_through_evaluate_gives_its_runs_eval_csv(runs, approach):
    run_dir = os.path.join(runs, "runs", approach, "seed-0")
    team = forage_env.load_team(run_dir)
    out = os.path.join(runs, "external")
    made = forage_env.evaluate(team.batch, run_dir, out=out, approach=approach + "-replay")
    assert made == os.path.join(out, approach + "-replay", "seed-0")
    assert read(os.path.join(made, "eval.csv")) == read(os.path.join(run_dir, "eval.csv"))
    m = json.load(open(os.path.join(made, "manifest.json")))
    assert m["approach"] == m["cell"] == approach + "-replay"
    assert m["external"]["played"].endswith("seed 0 evaluation worlds")
    assert m["config"]["run"]["approach"] == approach + "-replay"
    assert "dqn" not in m["config"]
    source = json.load(open(os.path.join(run_dir, "manifest.json")))
    assert m["config_sha256"] != source["config_sha256"]
    assert m["eval_successes"] == source["eval_successes"]
    # The evaluation rows of roles.csv are the run's; training happened elsewhere.
    roles = read(os.path.join(run_dir, "roles.csv")).decode().splitlines()
    ours = read(os.path.join(made, "roles.csv")).decode().splitlines()
    assert ours == [roles[0]] + [r for r in roles[1:] if r.startswith("eval,")]
    assert read(os.path.join(made, "rewards.csv")).decode().count("\n") == 1


def random_policy(seed):
    rng = np.random.default_rng(seed)

    def policy(batch):
        assert batch.dtype == np.float32 and batch.ndim == 4 and batch.shape[1] == 3
        return rng.integers(0, 4, size=len(batch))
    return policy


def test_an_external_run_passes_status_and_verify_against_itself(runs):
    suite = os.path.join(ROOT, "tests", "data", "eval.toml")
    root = os.path.join(runs, "status")
    for seed in (0, 1):
        forage_env.evaluate(random_policy(seed), suite, out=os.path.join(root, "a"),
                            approach="random-py", seed=seed, cell="marl", version="1.0",
                            training_steps=123, train_cpu_s=4.5, bytes_shared=7)
    shutil.copytree(os.path.join(root, "a"), os.path.join(root, "b"))
    status = subprocess.run([FORAGE, "status", os.path.join(root, "a")], capture_output=True,
                            text=True)
    assert status.returncode == 0, status.stdout + status.stderr
    assert "2 done" in status.stdout
    verify = subprocess.run([FORAGE, "verify", os.path.join(root, "a"), os.path.join(root, "b"),
                             "--report", os.path.join(root, "verification")],
                            capture_output=True, text=True)
    assert verify.returncode == 0, verify.stdout + verify.stderr
    cost = read(os.path.join(root, "a", "random-py", "seed-0", "cost.csv")).decode()
    assert "training_steps,123,steps" in cost and "bytes_shared,7,bytes" in cost
    assert "train_cpu_s,4.5,seconds" in cost


def test_the_same_policy_gives_the_same_bytes(runs):
    suite = os.path.join(ROOT, "tests", "data", "eval.toml")
    a = forage_env.evaluate(random_policy(3), suite, out=os.path.join(runs, "same-a"),
                            approach="random-py", seed=2, cell="marl")
    b = forage_env.evaluate(random_policy(3), suite, out=os.path.join(runs, "same-b"),
                            approach="random-py", seed=2, cell="marl")
    for name in ("eval.csv", "roles.csv", "rewards.csv"):
        assert read(os.path.join(a, name)) == read(os.path.join(b, name))
    # Another seed plays other worlds.
    c = forage_env.evaluate(random_policy(3), suite, out=os.path.join(runs, "same-c"),
                            approach="random-py", seed=5, cell="marl")
    assert read(os.path.join(a, "eval.csv")) != read(os.path.join(c, "eval.csv"))


def test_bad_input_is_refused_and_writes_nothing(runs):
    suite = os.path.join(ROOT, "tests", "data", "eval.toml")
    out = os.path.join(runs, "bad")
    with pytest.raises(ValueError, match="forage's own"):
        forage_env.evaluate(random_policy(0), suite, out=out, approach="marl", seed=0,
                            cell="marl")
    with pytest.raises(ValueError, match="lower-case"):
        forage_env.evaluate(random_policy(0), suite, out=out, approach="My IQL", seed=0,
                            cell="marl")
    with pytest.raises(ValueError, match="needs seed"):
        forage_env.evaluate(random_policy(0), suite, out=out, approach="x")
    with pytest.raises(ValueError, match="actions are 0..3"):
        forage_env.evaluate(lambda b: np.full(len(b), 7), suite, out=out, approach="x",
                            seed=0, cell="marl")
    with pytest.raises(ValueError, match="returned 1 actions"):
        forage_env.evaluate(lambda b: [0], suite, out=out, approach="x", seed=0, cell="marl")
    with pytest.raises(ZeroDivisionError):
        forage_env.evaluate(lambda b: 1 / 0, suite, out=out, approach="x", seed=0, cell="marl")
    assert not os.path.exists(os.path.join(out, "x", "seed-0"))
    # A forage run is never replaced by an external one.
    forage_run = os.path.join(runs, "runs", "marl", "seed-0")
    os.makedirs(os.path.join(runs, "clash", "marl-py"), exist_ok=True)
    shutil.copytree(forage_run, os.path.join(runs, "clash", "marl-py", "seed-0"))
    before = read(os.path.join(runs, "clash", "marl-py", "seed-0", "manifest.json"))
    with pytest.raises(RuntimeError, match="holds a forage run"):
        forage_env.evaluate(random_policy(0), suite, out=os.path.join(runs, "clash"),
                            approach="marl-py", seed=0, cell="marl")
    assert read(os.path.join(runs, "clash", "marl-py", "seed-0", "manifest.json")) == before
