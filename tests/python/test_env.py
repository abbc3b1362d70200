"""forage_env from Python: the same episodes as `forage simulate`, the PettingZoo
parallel API's rules (ported from PettingZoo's parallel_api_test and seed_test, which is
not in Debian), seeding, and bad overrides."""

import csv
import os
import subprocess
import tempfile
from collections import defaultdict

import numpy as np
import pytest

import forage_env

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
QUICK = os.path.join(ROOT, "suites", "quick.toml")
FORAGE = os.environ.get("FORAGE", os.path.join(ROOT, "build", "forage"))
ACTION_INDEX = {name: i for i, name in enumerate(forage_env.ACTIONS)}


# The world these tests assume (30x30, radius 5), whatever suites/quick.toml holds.
WORLD = {"env.size": 30, "env.radius": 5}


def small_env(**overrides):
    return forage_env.parallel_env(QUICK, **{**WORLD, "env.steps": 20, **overrides})


def simulate(tmp, seed, episodes, policy):
    subprocess.run([FORAGE, "simulate", QUICK, "--seed", str(seed), "--episodes",
                    str(episodes), "--team-policy", policy, "--trace", tmp],
                   check=True, capture_output=True)
    rows = defaultdict(list)  # (episode, step) -> rows in agent order
    with open(os.path.join(tmp, "trace.csv")) as f:
        for r in csv.DictReader(f):
            rows[int(r["episode"]), int(r["step"])].append(r)
    resources = defaultdict(set)
    with open(os.path.join(tmp, "resources.csv")) as f:
        for r in csv.DictReader(f):
            resources[int(r["episode"])].add((int(r["x"]), int(r["y"])))
    return rows, resources


@pytest.mark.parametrize("policy", ["greedy", "random"])
def test_python_episode_is_the_simulate_trace(policy):
    """Replaying the trace's team moves through the Python env gives, step for step, its
    positions (adversaries too), collections and reward parts."""
    seed, episodes = 7, 2
    with tempfile.TemporaryDirectory() as tmp:
        rows, resources = simulate(tmp, seed, episodes, policy)
    env = forage_env.parallel_env(QUICK)
    assert env.config_toml().splitlines()[0] == "[env]"
    checked = 0
    for episode in range(episodes):
        obs, _ = env.reset(seed=seed if episode == 0 else None)
        grid = env.resources()
        assert {(x, y) for y, x in zip(*np.nonzero(grid))} == resources[episode]
        assert [(int(r["x"]), int(r["y"])) for r in rows[episode, 0]] == env.positions()
        step = 1
        while env.agents:
            trace = rows[episode, step]
            team = {a: ACTION_INDEX[trace[i]["action"]] for i, a in enumerate(env.agents)}
            obs, rewards, _, _, infos = env.step(team)
            assert [(int(r["x"]), int(r["y"])) for r in trace] == env.positions()
            for r, (collected, r_c, r_e, r_a) in zip(trace, env.outcomes()):
                assert int(r["collected"]) == int(collected)
                assert [r["r_c"], r["r_e"], r["r_a"]] == ["%.10g" % v for v in (r_c, r_e, r_a)]
            for i, a in enumerate(env.possible_agents):
                assert "%.10g" % rewards[a] == trace[i]["reward"]
                assert infos[a]["collected"] == (trace[i]["collected"] == "1")
            checked += 1
            step += 1
        assert step - 1 == env.max_cycles
    assert checked == episodes * 50
    assert any(r["collected"] == "1" for rs in rows.values() for r in rs if r["role"] != "adversary")


def test_observations_are_the_windows_of_the_state():
    env = small_env()
    obs, _ = env.reset(seed=1)
    for _ in range(5):
        obs, *_ = env.step({a: 3 for a in env.agents})
    state, w = env.state(), env.observation_space("leader").shape[1]
    r = w // 2
    for i, a in enumerate(env.possible_agents):
        x, y = env.positions()[i]
        padded = np.pad(state, ((0, 0), (r, r), (r, r)))
        window = padded[:, y:y + w, x:x + w].copy()
        window[1, r, r] = 0  # an agent does not see itself
        # The team channel of the observation counts the other team agents only.
        assert np.array_equal(obs[a][0], window[0])
        assert np.array_equal(obs[a][2], window[2])
        assert np.array_equal(obs[a][1] > 0, window[1] > 0)


def test_parallel_api_rules():
    """PettingZoo's parallel_api_test, its warnings made assertions."""
    env = small_env()
    assert env.unwrapped is env
    env.reset(seed=0, options={"options": 1})
    for _ in range(2):
        obs, infos = env.reset()
        assert isinstance(obs, dict) and isinstance(infos, dict)
        assert set(env.agents) == set(obs) == set(infos) == set(env.possible_agents)
        live, finished = set(env.agents), set()
        for _ in range(1000):
            actions = {a: env.action_space(a).sample() for a in env.agents}
            obs, rew, term, trunc, info = env.step(actions)
            for a in env.agents:
                assert a not in finished, "agent cannot be revived once dead"
            for d in (obs, rew, term, trunc, info):
                assert isinstance(d, dict) and set(d) == live
            for a, o in obs.items():
                assert env.observation_space(a).contains(o)
                assert o.dtype == np.float32 and o.shape == env.observation_space(a).shape
                assert isinstance(rew[a], float)
            for a in env.agents:
                assert env.observation_space(a) is env.observation_space(a)
                assert env.action_space(a) is env.action_space(a)
            finished |= {a for a in live if term[a] or trunc[a]}
            live -= finished
            assert set(env.agents) == live
            if not live:
                break
        assert finished == set(env.possible_agents)
        assert not env.agents
    with pytest.raises(RuntimeError):
        env.step({})


def run_episode(env, seed, action_seed):
    obs, _ = env.reset(seed=seed)
    for a in env.possible_agents:
        env.action_space(a).seed(action_seed)
    out = [obs]
    while env.agents:
        actions = {a: env.action_space(a).sample() for a in env.agents}
        out.append((actions,) + env.step(actions))
    return out


def same(a, b):
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, np.ndarray):
        return a.dtype == b.dtype and np.array_equal(a, b)
    return a == b


def test_seeding():
    """PettingZoo's seed_test: same seed, same episode (two envs); another seed, another."""
    a = run_episode(small_env(), seed=3, action_seed=11)
    b = run_episode(small_env(), seed=3, action_seed=11)
    c = run_episode(small_env(), seed=4, action_seed=11)
    assert same(a, b)
    assert not same(a, c)


def test_reset_without_seed_plays_the_next_episode():
    env = small_env()
    first, _ = env.reset(seed=5)
    second, _ = env.reset()
    again, _ = env.reset(seed=5)
    assert same(first, again)
    assert not same(first, second)


def test_overrides_are_checked_by_the_loader():
    env = forage_env.parallel_env(QUICK, **{"env.size": 16, "env.radius": 2}, env__allies=2)
    assert env.possible_agents == ["leader", "ally_1", "ally_2"]
    assert env.observation_space("leader").shape == (3, 5, 5)
    assert "size = 16" in env.config_toml()
    cases = {"env.sise": "env.sise", "env.size": "env.size", "nodot": "nodot",
             "env.steps": "env.steps"}
    values = {"env.sise": 3, "env.size": -3, "nodot": 1, "env.steps": "fifty"}
    for key, named in cases.items():
        with pytest.raises(ValueError, match=named.replace(".", r"\.")):
            forage_env.parallel_env(QUICK, **{key: values[key]})
    with pytest.raises(ValueError, match="did you mean 'size'"):
        forage_env.parallel_env(QUICK, **{"env.sise": 3})
    with pytest.raises(ValueError, match="no cell named 'nope'"):
        forage_env.parallel_env(QUICK, cell="nope")
    with pytest.raises(ValueError, match="no-such.toml"):
        forage_env.parallel_env(os.path.join(ROOT, "no-such.toml"))


def test_bad_actions_are_refused():
    env = small_env()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="not one of 0..3"):
        env.step({a: 4 for a in env.agents})
    with pytest.raises(ValueError, match="no action for ally_2"):
        env.step({a: 0 for a in env.agents if a != "ally_2"})


def test_bad_arguments_raise_value_or_type_errors_naming_them():
    """Nothing truncated or accepted silently, no pybind11 TypeError
    with C++ signatures."""
    env = small_env()
    env.reset(seed=0)
    zeros = {a: 0 for a in env.agents}
    for action, error, says in ((1.7, TypeError, "not an integer"),
                                (True, TypeError, "not an integer"),
                                ("1", TypeError, "not an integer"),
                                (2**70, ValueError, "not one of 0..3"),
                                (-1, ValueError, "not one of 0..3")):
        with pytest.raises(error, match=says):
            env.step(dict(zeros, leader=action))
    with pytest.raises(ValueError, match="unknown agents adv1"):
        env.step(dict(zeros, adv1=0))
    with pytest.raises(TypeError, match="actions is a dict"):
        env.step([0] * len(zeros))
    env.step(dict(zeros, leader=np.int64(2)))  # numpy integers are integers
    for seed, error in ((1.9, TypeError), ("3", TypeError), (True, TypeError),
                        (-1, ValueError), (2**64, ValueError)):
        with pytest.raises(error, match="seed"):
            env.reset(seed=seed)
    with pytest.raises(TypeError, match="options: a dict"):
        env.reset(seed=0, options=5)
    with pytest.raises(ValueError, match="phase 'evl' is none of simulate, eval"):
        env.reset(seed=0, options={"phase": "evl"})
    with pytest.raises(TypeError, match="cell: a cell's name"):
        forage_env.parallel_env(QUICK, cell=5)
    with pytest.raises(TypeError, match="suite: a path"):
        forage_env.parallel_env(5)


def test_render_and_spaces():
    env = small_env(render_mode="rgb_array")
    env.reset(seed=2)
    img = env.render()
    n = 30 * 4
    assert img.shape == (n, n, 3) and img.dtype == np.uint8
    x, y = env.positions()[0]
    assert tuple(img[y * 4, x * 4]) == (20, 60, 200)  # the leader
    assert small_env().render() is None
    space = env.action_space("leader")
    assert space.n == 4 and all(space.contains(space.sample()) for _ in range(20))
    assert not space.contains(4)
    box = env.observation_space("leader")
    assert box.contains(box.sample()) and not box.contains(np.full(box.shape, 2, np.float32))
    with pytest.raises(ValueError):
        forage_env.parallel_env(QUICK, render_mode="human")


def test_the_robots_limits_are_overrides_and_zero_changes_nothing():
    """env.sensor_noise and env.actuator_failure reach the C++ world through overrides: at 0
    the episode is the default's, above 0 another."""
    def episode(**overrides):
        env = forage_env.parallel_env(QUICK, **WORLD, **overrides)
        obs, _ = env.reset(seed=4)
        seen = [obs["leader"].copy()]
        while env.agents:
            obs, *_ = env.step({a: 0 for a in env.agents})
            if env.agents:
                seen.append(obs["leader"].copy())
        return np.stack(seen), env.positions()
    base = episode()
    zero = episode(**{"env.sensor_noise": 0.0, "env.actuator_failure": 0.0})
    assert np.array_equal(base[0], zero[0]) and base[1] == zero[1]
    noisy = episode(**{"env.sensor_noise": 0.2})
    assert not np.array_equal(base[0][:, 0], noisy[0][:, 0])
    # Every team move fails; the adversaries move.
    env = forage_env.parallel_env(QUICK, **WORLD, **{"env.actuator_failure": 1.0,
                                              "env.limits_apply_to": "team"})
    env.reset(seed=4)
    team = len(env.possible_agents)
    start = env.positions()
    while env.agents:
        env.step({a: 3 for a in env.agents})
    assert env.positions()[:team] == start[:team] and env.positions()[team:] != start[team:]
    with pytest.raises(ValueError, match="sensor_noise"):
        forage_env.parallel_env(QUICK, **WORLD, **{"env.sensor_noise": 1.5})
