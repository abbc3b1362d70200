"""Many worlds of one cell stepped in one C++ call: a Gymnasium-style vector environment
(next-step autoreset) whose arrays carry the team's agents on a second axis.

    import numpy as np
    from forage_env.vector import vector_env
    env = vector_env("suites/quick.toml", num_envs=8)
    observations, infos = env.reset(seed=0)            # float32 (8, 5, 3, w, w)
    actions = np.zeros((8, 5), dtype=np.int64)         # (num_envs, team agents), 0..3
    observations, rewards, terminations, truncations, infos = env.step(actions)

World i of reset(seed=s) is parallel_env(...) after reset(seed=s + i), and its later
episodes are those of parallel_env's reset() without a seed (docs/python.md). Each world
is the C++ world parallel_env plays, through the same code (VectorCore in module.cc).
"""

import numbers

import numpy as np

from . import spaces
from ._forage_env import VectorCore

__all__ = ["vector_env", "VectorEnv", "AUTORESET_MODE"]

try:  # Gymnasium 1.x names the modes; without it, the value of its NEXT_STEP
    from gymnasium.vector import AutoresetMode

    AUTORESET_MODE = AutoresetMode.NEXT_STEP
except ImportError:
    AUTORESET_MODE = "NextStep"

def _is_int(x):
    return isinstance(x, numbers.Integral) and not isinstance(x, (bool, np.bool_))


class VectorEnv:
    """num_envs worlds of one cell with Gymnasium's vector step and next-step autoreset:
    the step after a world's last one (truncations True) starts that world's next
    episode, ignores its actions and returns the new episode's first observations, with
    rewards 0 and infos["_r_c"] (and the other "_" masks) False for that world."""

    metadata = {"autoreset_mode": AUTORESET_MODE, "name": "forage_vector_v0"}

    def __init__(self, suite, num_envs, cell=None, **overrides):
        if not _is_int(num_envs):
            raise TypeError(f"num_envs {num_envs!r}: it is an int, 1 or more")
        # Imported here, not at the top: the package's __init__ may import this module
        # before it defines _toml_value, the one reader of overrides.
        from . import _toml_value

        pairs = [(k.replace("__", "."), _toml_value(k, v)) for k, v in overrides.items()]
        self._core = VectorCore(str(suite), cell or "", pairs, int(num_envs))
        self.num_envs = self._core.num_envs
        n, w = self._core.team_size, self._core.window
        # The team, in every world; no agent leaves, as worlds auto-reset.
        self.possible_agents = ["leader"] + [f"ally_{i}" for i in range(1, n)]
        # One agent's spaces, as parallel_env's; the arrays stack them (num_envs, agents).
        self.observation_spaces = {
            a: spaces.Box(0.0, 1.0, (3, w, w), np.float32) for a in self.possible_agents}
        self.action_spaces = {a: spaces.Discrete(4) for a in self.possible_agents}
        self.observation_shape = (self.num_envs, n, 3, w, w)
        self.action_shape = (self.num_envs, n)
        self.max_cycles = self._core.steps

    def observation_space(self, agent):
        return self.observation_spaces[agent]

    def action_space(self, agent):
        return self.action_spaces[agent]

    @property
    def unwrapped(self):
        return self

    def reset(self, seed=None, options=None):
        """(observations, {}): every world starts an episode. seed=s starts world i's
        streams anew with seed s + i; a sequence gives each world its own seed; no seed
        plays each world's next episode (the first reset, or one in a new phase, is
        seed=0's). options={"phase": "eval"} plays the worlds of a run's evaluation, as
        parallel_env's."""
        phase = (options or {}).get("phase", "simulate")
        return self._core.reset(self._seeds(seed), phase), {}

    def _seeds(self, seed):
        if seed is None:
            return None
        if _is_int(seed):
            seeds = [int(seed) + i for i in range(self.num_envs)]
        elif isinstance(seed, (list, tuple, np.ndarray)) and all(_is_int(s) for s in seed):
            seeds = [int(s) for s in seed]
        else:
            raise TypeError(f"seed {seed!r}: it is an int, or a sequence of one int per world")
        bad = [s for s in seeds if not 0 <= s < 2**64]
        if bad:
            raise ValueError(f"seed {bad[0]}: seeds are integers in 0..2**64 - 1")
        return seeds

    def step(self, actions):
        """actions: integers 0..3, shape (num_envs, team agents). Returns observations
        float32 (num_envs, agents, 3, w, w); rewards float64 (num_envs, agents), r_c + r_e +
        r_a; terminations (always False) and truncations, bool (num_envs, agents); infos:
        "r_c", "r_e", "r_a" float64 and "collected" bool, (num_envs, agents) each, with
        Gymnasium's masks "_r_c" ... (num_envs,): False where the world auto-reset."""
        if not isinstance(actions, np.ndarray):
            try:
                actions = np.asarray(actions)
            except ValueError as e:  # a ragged nesting
                raise ValueError(f"actions: {e}") from None
        return self._core.step(actions)

    def close(self):
        pass

    # Beyond Gymnasium: what tests and replays need.
    def positions(self):
        """int (num_envs, all agents, 2): (x, y) of every agent by id, the team first
        (leader 0), then the adversaries."""
        return self._core.positions()

    def resources(self):
        """uint8 (num_envs, size, size): 1 where a resource lies, indexed [world, y, x]."""
        return self._core.resources()

    def episodes(self):
        """Each world's episode number in its streams (0 after a seeded reset)."""
        return np.array(self._core.episodes())

    def step_counts(self):
        """Each world's steps taken in its present episode."""
        return np.array(self._core.step_counts())

    def config_toml(self):
        """The resolved configuration, every key, as `forage simulate` writes it."""
        return self._core.config_toml()


def vector_env(suite="suites/quick.toml", num_envs=1, cell=None, **overrides):
    """num_envs worlds of `suite`'s cell `cell` (as parallel_env's), with suite keys
    overridden: vector_env("suites/quick.toml", num_envs=8, **{"env.size": 20})."""
    return VectorEnv(suite, num_envs, cell=cell, **overrides)
