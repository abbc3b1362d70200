"""forage_env.load_team: a run's saved networks acting from Python play the run's own
evaluation episodes, step for step (its trace.csv), for every approach."""

import csv
import os
import shutil
from collections import defaultdict

import numpy as np
import pytest

import forage_env

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
APPROACHES = ["sharing", "marl", "centralised", "shared-dqn"]


@pytest.fixture(scope="module")
def runs(saved_runs):
    """tests/data/eval.toml's runs (conftest.saved_runs)."""
    return os.path.join(saved_runs, "runs")


def trace_rows(run_dir):
    rows = defaultdict(list)
    with open(os.path.join(run_dir, "trace.csv")) as f:
        for r in csv.DictReader(f):
            rows[int(r["episode"]), int(r["step"])].append(r)
    return rows


@pytest.mark.parametrize("approach", APPROACHES)
def test_saved_team_replays_the_runs_evaluation(runs, approach):
    run_dir = os.path.join(runs, approach, "seed-0")
    policy = forage_env.load_team(run_dir)
    assert policy.approach == approach
    # The run's config.toml is itself a suite: the same world.
    env = forage_env.parallel_env(os.path.join(run_dir, "config.toml"))
    assert policy.agents == env.possible_agents
    rows = trace_rows(run_dir)
    moves = 0
    for episode in range(2):
        obs, _ = env.reset(seed=policy.seed if episode == 0 else None, options={"phase": "eval"})
        assert [(int(r["x"]), int(r["y"])) for r in rows[episode, 0]] == env.positions()
        step = 1
        while env.agents:
            actions = policy(obs)
            trace = rows[episode, step]
            assert [forage_env.ACTIONS[actions[a]] for a in env.agents] == \
                [r["action"] for r in trace[:len(env.agents)]]
            obs, rewards, *_ = env.step(actions)
            assert [(int(r["x"]), int(r["y"])) for r in trace] == env.positions()
            moves += len(actions)
            step += 1
    assert moves == 2 * 30 * len(env.possible_agents)


def test_a_run_without_models_is_refused(runs):
    bare = os.path.join(runs, "bare")
    shutil.copytree(os.path.join(runs, "marl", "seed-0"), bare)
    for name in os.listdir(bare):
        if name.endswith(".pt"):
            os.remove(os.path.join(bare, name))
    with pytest.raises(ValueError, match="not a complete run|no model files"):
        forage_env.load_team(bare)
    with pytest.raises(ValueError, match="holds no forage run"):
        forage_env.load_team(os.path.join(runs, "nothing-here"))


def test_a_tampered_model_is_refused(runs):
    bad = os.path.join(runs, "tampered")
    shutil.copytree(os.path.join(runs, "centralised", "seed-0"), bad)
    with open(os.path.join(bad, "central.pt"), "r+b") as f:
        f.seek(100)
        f.write(b"\x00\x01")
    with pytest.raises(ValueError, match="tampered|not a complete run|sha256"):
        forage_env.load_team(bad)


def test_a_policy_refuses_observations_it_cannot_act_on(runs):
    """NaN, a wrong shape, a missing or unknown agent: a ValueError naming it, never an
    action from garbage."""
    policy = forage_env.load_team(os.path.join(runs, "marl", "seed-0"))
    env = forage_env.parallel_env(os.path.join(ROOT, "tests", "data", "eval.toml"), cell="marl")
    obs, _ = env.reset(seed=policy.seed, options={"phase": "eval"})
    policy(obs)
    bad = dict(obs, leader=np.full_like(obs["leader"], np.nan))
    with pytest.raises(ValueError, match="observations\\['leader'\\]: not finite"):
        policy(bad)
    with pytest.raises(ValueError, match="shape"):
        policy(dict(obs, leader=obs["leader"][:, :-1]))
    with pytest.raises(ValueError, match="none for leader"):
        policy({a: o for a, o in obs.items() if a != "leader"})
    with pytest.raises(ValueError, match="unknown agents x"):
        policy(dict(obs, x=obs["leader"]))


def test_reset_phase_is_checked():
    env = forage_env.parallel_env(os.path.join(ROOT, "suites", "quick.toml"))
    with pytest.raises(ValueError, match="phase 'train'"):
        env.reset(seed=0, options={"phase": "train"})
