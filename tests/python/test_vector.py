"""forage_env.vector: world i of the vector is parallel_env with seed s + i, step for step
and across auto-resets; next-step autoreset; seeds; shapes and dtypes; refused actions."""

import os

import numpy as np
import pytest

import forage_env
from forage_env.vector import AUTORESET_MODE, vector_env

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
QUICK = os.path.join(ROOT, "suites", "quick.toml")
STEPS = 12  # short episodes: several of them, and their auto-resets, in a few calls


# The world these tests assume (30x30, radius 5), whatever suites/quick.toml holds.
WORLD = {"env.size": 30, "env.radius": 5}


def small_vector(num_envs, **overrides):
    return vector_env(QUICK, num_envs=num_envs, **{**WORLD, "env.steps": STEPS, **overrides})


def small_parallel(**overrides):
    return forage_env.parallel_env(QUICK, **{**WORLD, "env.steps": STEPS, **overrides})


def assert_same_world(vec, vec_obs, i, env, env_obs):
    """World i of the vector and env: observations, every agent's position, the grid."""
    assert vec_obs[i].shape == (len(env.possible_agents),) + env.observation_space("leader").shape
    for j, a in enumerate(env.possible_agents):
        assert vec_obs[i, j].dtype == env_obs[a].dtype
        assert np.array_equal(vec_obs[i, j], env_obs[a]), (i, a)
    assert vec.positions()[i].tolist() == [list(p) for p in env.positions()]
    assert np.array_equal(vec.resources()[i], env.resources())


def assert_autoreset_step(rewards, terminations, truncations, infos, i):
    assert not infos["_r_c"][i] and not infos["_collected"][i]
    assert not rewards[i].any() and not truncations[i].any() and not terminations[i].any()
    for k in ("r_c", "r_e", "r_a", "collected"):
        assert not infos[k][i].any()


def assert_same_step(i, agents, step, parallel_step):
    rewards, terminations, truncations, infos = step
    _, p_rewards, p_terms, p_truncs, p_infos = parallel_step
    assert infos["_r_c"][i] and infos["_r_e"][i] and infos["_r_a"][i] and infos["_collected"][i]
    for j, a in enumerate(agents):
        assert rewards[i, j] == p_rewards[a]  # the same doubles, not merely close
        assert bool(terminations[i, j]) == p_terms[a]
        assert bool(truncations[i, j]) == p_truncs[a]
        for k in ("r_c", "r_e", "r_a", "collected"):
            assert infos[k][i, j] == p_infos[a][k], (i, a, k)


@pytest.mark.parametrize("phase,overrides", [("simulate", {}), ("eval", {"env.allies": 2})])
def test_worlds_are_parallel_envs_step_for_step(phase, overrides):
    """Three worlds beside three parallel_envs seeded s, s+1, s+2, the same random team
    actions, three episodes and the two auto-resets between them: every array equal."""
    num_envs, seed, episodes = 3, 11, 3
    options = {"phase": phase}
    vec = small_vector(num_envs, **overrides)
    envs = [small_parallel(**overrides) for _ in range(num_envs)]
    obs, infos = vec.reset(seed=seed, options=options)
    assert infos == {}
    for i, env in enumerate(envs):
        assert_same_world(vec, obs, i, env, env.reset(seed=seed + i, options=options)[0])
    rng = np.random.default_rng(0)
    autoresets, collected = 0, 0
    for _ in range(episodes * (STEPS + 1) - 1):  # ends on the last episode's last step
        actions = rng.integers(4, size=vec.action_shape)
        obs, rewards, terminations, truncations, infos = vec.step(actions)
        for i, env in enumerate(envs):
            if not env.agents:  # its episode ended on the previous call
                env_obs, _ = env.reset(options=options)
                assert_autoreset_step(rewards, terminations, truncations, infos, i)
                autoresets += 1
            else:
                parallel_step = env.step(dict(zip(env.possible_agents, actions[i].tolist())))
                env_obs = parallel_step[0]
                assert_same_step(i, env.possible_agents,
                                 (rewards, terminations, truncations, infos), parallel_step)
            assert_same_world(vec, obs, i, env, env_obs)
        collected += int(infos["collected"].sum())
    assert autoresets == num_envs * (episodes - 1)
    assert vec.episodes().tolist() == [episodes - 1] * num_envs
    assert truncations.all() and not any(env.agents for env in envs)
    assert collected > 0  # the comparison saw rewards, not only empty steps


def test_shapes_and_dtypes_are_parallel_envs_stacked():
    vec = small_vector(4)
    w = 2 * 5 + 1  # the quick world's radius is 5
    obs, _ = vec.reset(seed=0)
    assert obs.dtype == np.float32 and obs.shape == (4, 5, 3, w, w) == vec.observation_shape
    assert vec.possible_agents == small_parallel().possible_agents
    assert all(vec.observation_space("leader").contains(o) for o in obs.reshape(-1, 3, w, w))
    assert vec.action_space("ally_4").n == 4 and vec.action_shape == (4, 5)
    obs, rewards, terminations, truncations, infos = vec.step(np.zeros((4, 5), np.int64))
    assert obs.dtype == np.float32 and obs.shape == (4, 5, 3, w, w)
    assert rewards.dtype == np.float64 and rewards.shape == (4, 5)
    for flags in (terminations, truncations, infos["collected"]):
        assert flags.dtype == np.bool_ and flags.shape == (4, 5)
    for k in ("r_c", "r_e", "r_a"):
        assert infos[k].dtype == np.float64 and infos[k].shape == (4, 5)
    assert np.array_equal(rewards, infos["r_c"] + infos["r_e"] + infos["r_a"])
    for k in ("r_c", "r_e", "r_a", "collected"):
        assert infos["_" + k].dtype == np.bool_ and infos["_" + k].shape == (4,)
    assert set(infos) == {"r_c", "r_e", "r_a", "collected", "_r_c", "_r_e", "_r_a", "_collected"}


def test_each_step_returns_new_arrays():
    vec = small_vector(2)
    first, _ = vec.reset(seed=3)
    kept = first.copy()
    second, *_ = vec.step(np.full((2, 5), 3))
    assert second is not first and np.array_equal(first, kept)
    assert not np.array_equal(first, second)


def test_next_step_autoreset():
    """The step after the last one starts the next episode, ignores its actions and
    reports no reward; the last step's observations are the episode's own."""
    assert getattr(AUTORESET_MODE, "value", AUTORESET_MODE) == "NextStep"
    assert small_vector(1).metadata["autoreset_mode"] == AUTORESET_MODE
    a, b = small_vector(3), small_vector(3)
    a.reset(seed=5)
    b.reset(seed=5)
    moves = np.random.default_rng(1).integers(4, size=(STEPS, 3, 5))
    for t in range(STEPS):
        final_a = a.step(moves[t])
        final_b = b.step(moves[t])
        assert final_a[3].all() == (t == STEPS - 1) and final_a[3].any() == (t == STEPS - 1)
        assert not final_a[2].any()
    assert a.step_counts().tolist() == [STEPS] * 3
    reset_a = a.step(np.zeros((3, 5), np.int64))
    reset_b = b.step(np.full((3, 5), 3, np.int64))  # other actions, ignored
    for x, y in zip(reset_a[:4], reset_b[:4]):
        assert np.array_equal(x, y)
    assert not reset_a[1].any() and not reset_a[3].any()
    assert not reset_a[4]["_r_c"].any()
    assert not np.array_equal(reset_a[0], final_a[0])  # the new episode, not the final step
    assert np.array_equal(final_a[0], final_b[0])
    assert a.episodes().tolist() == [1] * 3 and a.step_counts().tolist() == [0] * 3
    _, _, _, _, infos = a.step(np.zeros((3, 5), np.int64))
    assert infos["_r_c"].all() and a.step_counts().tolist() == [1] * 3


def test_seeds():
    """seed=s is seeds [s, s+1, ...]; worlds differ; a vector's world i does not depend
    on num_envs; no seed plays the next episode, or seed=0's on the first reset and in a
    new phase."""
    obs, _ = small_vector(3).reset(seed=20)
    listed, _ = small_vector(3).reset(seed=[20, 21, 22])
    assert np.array_equal(obs, listed)
    assert not np.array_equal(obs[0], obs[1]) and not np.array_equal(obs[1], obs[2])
    wider, _ = small_vector(5).reset(seed=20)
    assert np.array_equal(wider[:3], obs)
    other, _ = small_vector(3).reset(seed=21)
    assert np.array_equal(other[:2], obs[1:]) and not np.array_equal(other, obs)
    unseeded, _ = small_vector(2).reset()
    assert np.array_equal(unseeded, small_vector(2).reset(seed=0)[0])

    vec = small_vector(2)
    vec.reset(seed=20)
    following, _ = vec.reset()
    assert vec.episodes().tolist() == [1, 1]
    for i in range(2):
        env = small_parallel()
        env.reset(seed=20 + i)
        assert_same_world(vec, following, i, env, env.reset()[0])
    evaluation, _ = vec.reset(options={"phase": "eval"})
    assert vec.episodes().tolist() == [0, 0]
    for i in range(2):
        env = small_parallel()
        assert_same_world(vec, evaluation, i, env, env.reset(seed=i, options={"phase": "eval"})[0])


def test_actions_are_checked_before_any_world_steps():
    vec = small_vector(2)
    with pytest.raises(RuntimeError, match="before reset"):
        vec.step(np.zeros((2, 5), np.int64))
    vec.reset(seed=0)
    cases = [
        (np.zeros(5, np.int64), ValueError, r"shape \(5,\): .*\(2, 5\)"),
        (np.zeros((5, 2), np.int64), ValueError, r"shape \(5, 2\)"),
        (np.zeros((2, 5, 1), np.int64), ValueError, r"shape \(2, 5, 1\)"),
        (np.zeros((2, 5)), TypeError, "dtype float64"),
        (np.zeros((2, 5), bool), TypeError, "dtype bool"),
        ([[0] * 5, [0] * 4], ValueError, "actions"),
        ({"leader": 0}, TypeError, "dtype object"),
        (np.full((2, 5), 4), ValueError, r"actions\[0, 0\] = 4 is not one of 0..3"),
    ]
    negative = np.zeros((2, 5), np.int32)
    negative[1, 3] = -1
    cases.append((negative, ValueError, r"actions\[1, 3\] = -1"))
    for actions, error, message in cases:
        with pytest.raises(error, match=message):
            vec.step(actions)
    assert vec.step_counts().tolist() == [0, 0]


def test_any_integer_layout_is_the_same_actions():
    moves = np.random.default_rng(2).integers(4, size=(2, 10))
    layouts = [moves[:, ::2], np.asfortranarray(moves[:, ::2]).astype(np.uint8),
               moves[:, ::2].astype(np.int32).tolist()]
    results = []
    for actions in layouts:
        vec = small_vector(2)
        vec.reset(seed=9)
        results.append(vec.step(actions))
    for other in results[1:]:
        for x, y in zip(results[0][:4], other[:4]):
            assert np.array_equal(x, y)


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="num_envs 0"):
        vector_env(QUICK, num_envs=0)
    for bad in (2.0, True, "2"):
        with pytest.raises(TypeError, match="num_envs"):
            vector_env(QUICK, num_envs=bad)
    with pytest.raises(ValueError, match="did you mean 'size'"):
        vector_env(QUICK, num_envs=2, **{"env.sise": 3})
    vec = small_vector(2)
    with pytest.raises(ValueError, match="3 seeds for 2 worlds"):
        vec.reset(seed=[1, 2, 3])
    with pytest.raises(ValueError, match="seed -1"):
        vec.reset(seed=-1)
    for bad in ("a", 1.5, [1, 2.5], True):
        with pytest.raises(TypeError, match="seed"):
            vec.reset(seed=bad)
    with pytest.raises(ValueError, match="phase 'train'"):
        vec.reset(options={"phase": "train"})


def test_overrides_and_config():
    vec = vector_env(QUICK, num_envs=2, **{"env.size": 16, "env.radius": 2}, env__allies=2)
    assert vec.possible_agents == ["leader", "ally_1", "ally_2"]
    obs, _ = vec.reset(seed=1)
    assert obs.shape == (2, 3, 3, 5, 5) and vec.resources().shape == (2, 16, 16)
    assert vec.positions().shape == (2, 3 + 5, 2)
    assert "size = 16" in vec.config_toml()
