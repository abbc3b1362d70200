"""The foraging world of forage as a PettingZoo-style parallel environment.

    import forage_env
    env = forage_env.parallel_env(suite="suites/quick.toml", **{"env.size": 20})
    observations, infos = env.reset(seed=0)
    while env.agents:
        actions = {a: env.action_space(a).sample() for a in env.agents}
        observations, rewards, terminations, truncations, infos = env.step(actions)

The team agents (the leader and its allies) are the agents; the greedy adversaries are
part of the environment. It is the runner's own C++ world (no second implementation):
the same seed and team actions give the episode of `forage simulate --seed`.
"""

import json
import os

import numpy as np

from . import spaces
from ._forage_env import EnvCore
from .vector import vector_env, VectorEnv  # noqa: E402 (vector imports this module's names)

__all__ = ["parallel_env", "ParallelEnv", "vector_env", "VectorEnv", "ACTIONS", "load_team",
           "TeamPolicy", "evaluate"]

ACTIONS = ("up", "down", "left", "right")


def _toml_value(key, value):
    """A Python value as a TOML literal, for the loader to check like a suite file's."""
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        text = repr(float(value))
        return text if any(c in text for c in ".einf") else text + ".0"
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(key, v) for v in value) + "]"
    raise ValueError(f"override {key}: a {type(value).__name__} is not a suite value "
                     "(int, float, bool, str or a list of them)")


SEED_MAX = 2**63 - 1  # forage's seeds: 0 to INT64_MAX, as `forage simulate --seed`
PHASES = ("simulate", "eval")


def _integer(name, value, lo, hi):
    """value as an int in [lo, hi], else TypeError (not an integer: 1.7, True, "3") or
    ValueError (out of range) naming it."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name}: {value!r} is not an integer")
    if not lo <= int(value) <= hi:
        raise ValueError(f"{name}: {int(value)} is not one of {lo}..{hi}")
    return int(value)


def _observations(core, agents, observations):
    """The team's observations as float32 arrays of the window's shape, all finite, else
    ValueError or TypeError naming the agent."""
    if not isinstance(observations, dict):
        raise TypeError(f"observations: a dict by agent name, not {type(observations).__name__}")
    unknown = sorted(set(observations) - set(agents))
    if unknown:
        raise ValueError(f"observations: unknown agents {', '.join(map(str, unknown))}")
    w = core.window
    out = []
    for a in agents:
        if a not in observations:
            raise ValueError(f"observations: none for {a}")
        o = np.asarray(observations[a], dtype=np.float32)
        if o.shape != (3, w, w):
            raise ValueError(f"observations[{a!r}]: shape {o.shape}, the window's is {(3, w, w)}")
        if not np.isfinite(o).all():
            raise ValueError(f"observations[{a!r}]: not finite (NaN or infinity)")
        out.append(o)
    return out


class ParallelEnv:
    """PettingZoo's ParallelEnv API, without importing PettingZoo (not in Debian)."""

    metadata = {"render_modes": ["rgb_array"], "name": "forage_v0", "is_parallelizable": True}

    def __init__(self, suite, cell=None, render_mode=None, **overrides):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode {render_mode!r}: the one mode is 'rgb_array'")
        if not isinstance(suite, (str, os.PathLike)):
            raise TypeError(f"suite: a path, not {type(suite).__name__}")
        if cell is not None and not isinstance(cell, str):
            raise TypeError(f"cell: a cell's name (str), not {type(cell).__name__}")
        # Keys as in a suite file: "env.size" (pass with **{...}) or env__size.
        pairs = [(k.replace("__", "."), _toml_value(k, v)) for k, v in overrides.items()]
        self._core = EnvCore(str(suite), cell or "", pairs)
        self.render_mode = render_mode
        n = self._core.team_size
        self.possible_agents = ["leader"] + [f"ally_{i}" for i in range(1, n)]
        self.agent_ids = {a: i for i, a in enumerate(self.possible_agents)}
        self.agents = []
        w = self._core.window
        self.observation_spaces = {
            a: spaces.Box(0.0, 1.0, (3, w, w), np.float32) for a in self.possible_agents}
        self.action_spaces = {a: spaces.Discrete(4) for a in self.possible_agents}
        self.max_cycles = self._core.steps
        self._outcomes = []

    # PettingZoo's accessors.
    def observation_space(self, agent):
        return self.observation_spaces[agent]

    def action_space(self, agent):
        return self.action_spaces[agent]

    @property
    def unwrapped(self):
        return self

    @property
    def num_agents(self):
        return len(self.agents)

    @property
    def max_num_agents(self):
        return len(self.possible_agents)

    def reset(self, seed=None, options=None):
        """A seed starts the world's streams anew; no seed plays the next episode of the
        same streams (seed 0 if none was given). options={"phase": "eval"} plays the worlds
        of a run's evaluation for that seed (default "simulate": those of `forage simulate`,
        the leader at the centre in the first episode)."""
        if options is not None and not isinstance(options, dict):
            raise TypeError(f"options: a dict, not {type(options).__name__}")
        # Other keys are left alone, as PettingZoo's parallel_api_test passes one of its own.
        phase = (options or {}).get("phase", "simulate")
        if phase not in PHASES:
            raise ValueError(f"options: phase {phase!r} is none of {', '.join(PHASES)}")
        if seed is not None:
            seed = _integer("seed", seed, 0, SEED_MAX)
        obs = self._core.reset(seed, phase)
        self.agents = list(self.possible_agents)
        return dict(zip(self.agents, obs)), {a: {} for a in self.agents}

    def step(self, actions):
        if not self.agents:
            raise RuntimeError("step() after the episode ended: call reset()")
        if not isinstance(actions, dict):
            raise TypeError(f"step(): actions is a dict by agent name, not {type(actions).__name__}")
        missing = [a for a in self.agents if a not in actions]
        if missing:
            raise ValueError(f"step(): no action for {', '.join(missing)}")
        unknown = sorted(map(str, set(actions) - set(self.agents)))
        if unknown:
            raise ValueError(f"step(): unknown agents {', '.join(unknown)}")
        team = [_integer(f"step(): the action of {a}", actions[a], 0, len(ACTIONS) - 1)
                for a in self.possible_agents]
        obs, outcomes = self._core.step(team)
        self._outcomes = outcomes
        done = self._core.step_count >= self._core.steps
        observations, rewards, infos = {}, {}, {}
        for i, a in enumerate(self.possible_agents):
            collected, r_c, r_e, r_a = outcomes[i]
            observations[a] = obs[i]
            rewards[a] = r_c + r_e + r_a
            infos[a] = {"r_c": r_c, "r_e": r_e, "r_a": r_a, "collected": bool(collected)}
        # The episode has no terminal state, only its length: every agent is truncated
        # at the last step and leaves together.
        terminations = {a: False for a in self.agents}
        truncations = {a: done for a in self.agents}
        if done:
            self.agents = []
        return observations, rewards, terminations, truncations, infos

    def render(self):
        if self.render_mode is None:
            return None
        return self._core.render(4)

    def close(self):
        pass

    def state(self):
        """The whole grid as the three observation channels see it: resources, team,
        adversaries ([channel, y, x])."""
        n = self._core.size
        s = np.zeros((3, n, n), dtype=np.float32)
        s[0] = self._core.resources()
        for i, (x, y) in enumerate(self._core.positions()):
            s[1 if i < self._core.team_size else 2, y, x] = 1.0
        return s

    # Beyond PettingZoo: what tests and replays need.
    def positions(self):
        """(x, y) of every agent by id: the team first (leader 0), then the adversaries."""
        return self._core.positions()

    def resources(self):
        """The grid, 1 where a resource lies, indexed [y, x]."""
        return self._core.resources()

    def outcomes(self):
        """The last step's (collected, r_c, r_e, r_a) of every agent by id, adversaries
        included."""
        return list(self._outcomes)

    def config_toml(self):
        """The resolved configuration, every key, as `forage simulate` writes it."""
        return self._core.config_toml()


def parallel_env(suite="suites/quick.toml", cell=None, render_mode=None, **overrides):
    """The environment of `suite`'s cell `cell` (needed only when the suite's cells play
    different worlds), with suite keys overridden: parallel_env(**{"env.size": 20})."""
    return ParallelEnv(suite, cell=cell, render_mode=render_mode, **overrides)


class TeamPolicy:
    """A saved team acting as in evaluation (epsilon 0, argmax): policy(observations) ->
    actions, dicts by agent name as the environment's."""

    def __init__(self, core):
        self._core = core
        self.agents = ["leader"] + [f"ally_{i}" for i in range(1, core.team_size)]
        self.approach = core.approach
        self.seed = core.seed

    def __call__(self, observations):
        return dict(zip(self.agents, self._core.act(_observations(self._core, self.agents,
                                                                  observations))))

    def batch(self, observations):
        """Actions (team order) from a team x 3 x window x window array: the policy form
        evaluate() takes."""
        return self._core.act(list(np.asarray(observations, dtype=np.float32)))

    def config_toml(self):
        """The run's config (every key), as its config.toml."""
        return self._core.config_toml()


def load_team(run_dir):
    """The team a run saved (made with run.save_models = true): its networks loaded and
    checked by the same code as `forage eval`. A bad run raises ValueError naming it.

        policy = forage_env.load_team("results/replay/default/seed-0")
        env = forage_env.parallel_env(...the run's suite...)
        obs, _ = env.reset(seed=policy.seed, options={"phase": "eval"})
        obs, *_ = env.step(policy(obs))
    """
    from ._forage_team import TeamCore  # LibTorch is loaded here, not at import
    return TeamPolicy(TeamCore(str(run_dir)))



def evaluate(policy, run_dir_or_suite, out, approach, seed=None, cell=None, version="",
             facts="", training_episodes=0, training_steps=0, train_cpu_s=0.0,
             bytes_shared=0):
    """Plays `policy` on the evaluation worlds of a suite's cell -- the worlds and episodes
    a forage run of that cell and seed plays -- and writes the results as a run directory,
    out/<approach>/seed-<seed>/, marked external: forage status, forage verify and the
    analysis package read it like any run. Returns its path.

    policy: a callable from the team's observations, a (team, 3, window, window) float32
        array (leader first, then the allies), to one action (0..3) per team agent.
    run_dir_or_suite: a run directory (its config.toml and seed), or a suite file with
        `seed` (and `cell` when its cells play different worlds or evaluation episodes).
    approach: the team's name (lower-case letters, digits, '-'; none of forage's own).
    version, facts: its code's version and what decided its bits, recorded as given.
    training_episodes, training_steps, train_cpu_s, bytes_shared: what training cost, as
        the caller measured it; recorded in cost.csv and the manifest as reported.

    An existing out/<approach>/seed-<seed> is replaced only when it is an external run
    that forage wrote. Bad input raises ValueError (TypeError for a non-integer seed).
    """
    from ._forage_team import ExternalTeam, evaluate_external  # LibTorch loads here
    source = os.fspath(run_dir_or_suite)
    suite_name = cell_name = ""
    if os.path.isdir(source):
        manifest_path = os.path.join(source, "manifest.json")
        if not os.path.isfile(manifest_path):
            raise ValueError(f"{source} holds no forage run (no manifest.json)")
        with open(manifest_path, encoding="utf-8") as f:
            m = json.load(f)
        if m.get("external") is not None:
            raise ValueError(f"{source} is an external run: play the run it played")
        if seed is not None and _integer("seed", seed, 0, SEED_MAX) != m["seed"]:
            raise ValueError(f"seed {seed}: {source} is seed {m['seed']}'s run")
        seed, suite_name, cell_name = m["seed"], m["suite"], m["cell"]
        source, cell = os.path.join(source, "config.toml"), ""
    elif seed is None:
        raise ValueError("evaluate(...) on a suite needs seed=K: the evaluation worlds are "
                         "seed K's")
    seed = _integer("seed", seed, 0, SEED_MAX)
    team = ExternalTeam()
    team.approach, team.version, team.facts = str(approach), str(version), str(facts)
    team.training_episodes = _integer("training_episodes", training_episodes, 0, SEED_MAX)
    team.training_steps = _integer("training_steps", training_steps, 0, SEED_MAX)
    team.bytes_shared = _integer("bytes_shared", bytes_shared, 0, SEED_MAX)
    team.train_cpu_s = float(train_cpu_s)
    run_dir = os.path.join(os.fspath(out), team.approach, f"seed-{seed}")
    evaluate_external(source, cell or "", seed, run_dir, team, policy, suite_name, cell_name)
    return run_dir
