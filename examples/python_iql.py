"""Independent DQN (IQL) on forage's foraging world, from Python: every team agent learns
its own Q-network from its own transitions, on num_envs worlds stepped at once
(forage_env.vector_env), then plays the cell's evaluation worlds greedily through
forage_env.evaluate, which writes them as an external run directory that forage status,
forage verify and the report read beside forage's own runs. Its settings are
the suite's (SPEC's DQN: discount, replay, warm-up, an update every update_every
transitions, the target period, the epsilon schedule, the network), read from the cell's
resolved configuration, so that it is compared with forage's approaches on their terms.
A starting point to copy, not a result of the paper.

    PYTHONPATH=build/python /usr/bin/python3 examples/python_iql.py --out iql.csv \
        --results out/iql        # out/iql/iql-py/seed-0/: eval.csv, roles.csv, cost.csv, ...
"""

import argparse
import csv
import math
import os
import time
import tomllib

import numpy as np
import torch
import torch.nn as nn

import forage_env
from forage_env.vector import vector_env


class QNet(nn.Module):
    """forage's Q-network: a 3x3 convolution (padding 1), a 3x3 stride-2 convolution, a
    hidden linear layer and the four action values, sized by the suite's [network]."""

    def __init__(self, channels, window, actions, net):
        super().__init__()
        side = (window - 3) // 2 + 1
        c1, c2, hidden = net["conv1_channels"], net["conv2_channels"], net["hidden"]
        self.net = nn.Sequential(
            nn.Conv2d(channels, c1, 3, padding=1), nn.ReLU(),
            nn.Conv2d(c1, c2, 3, stride=2), nn.ReLU(), nn.Flatten(),
            nn.Linear(c2 * side * side, hidden), nn.ReLU(), nn.Linear(hidden, actions))

    def forward(self, x):
        return self.net(x)


class Replay:
    def __init__(self, capacity, obs_shape):
        self.obs = np.zeros((capacity, *obs_shape), np.float32)
        self.next_obs = np.zeros_like(self.obs)
        self.action = np.zeros(capacity, np.int64)
        self.reward = np.zeros(capacity, np.float32)
        self.capacity, self.size, self.at = capacity, 0, 0

    def add(self, o, a, r, o2):
        """A batch of transitions (one per world)."""
        for k in range(len(a)):
            i = self.at
            self.obs[i], self.action[i], self.reward[i], self.next_obs[i] = o[k], a[k], r[k], o2[k]
            self.at = (i + 1) % self.capacity
            self.size = min(self.size + 1, self.capacity)

    def sample(self, n, rng):
        i = rng.integers(self.size, size=n)
        return (torch.from_numpy(self.obs[i]), torch.from_numpy(self.action[i]),
                torch.from_numpy(self.reward[i]), torch.from_numpy(self.next_obs[i]))


class Learner:
    """One agent's DQN: online and target networks, the suite's optimiser step (Adam at
    dqn.learning_rate, Huber loss, gradient clipping), its own replay."""

    def __init__(self, obs_shape, actions, cfg):
        self.dqn = cfg["dqn"]
        self.q = QNet(obs_shape[0], obs_shape[1], actions, cfg["network"])
        self.target = QNet(obs_shape[0], obs_shape[1], actions, cfg["network"])
        self.target.load_state_dict(self.q.state_dict())
        self.opt = torch.optim.Adam(self.q.parameters(), lr=self.dqn["learning_rate"])
        self.replay = Replay(self.dqn["replay_capacity"], obs_shape)
        self.updates = 0
        self.due = 0.0  # updates owed: one per update_every stored transitions

    def act(self, obs, epsilon, rng):
        """Actions for a batch of observations (one per world), epsilon-greedy per world."""
        with torch.no_grad():
            greedy = self.q(torch.from_numpy(obs)).argmax(1).numpy()
        if rng is None:  # evaluation: epsilon 0
            return greedy
        explore = rng.random(len(obs)) < epsilon
        return np.where(explore, rng.integers(4, size=len(obs)), greedy)

    def store_and_learn(self, o, a, r, o2, rng):
        self.replay.add(o, a, r, o2)
        if self.replay.size < max(self.dqn["warmup"], 1):
            return
        self.due += len(a) / self.dqn["update_every"]
        while self.due >= 1:
            self.due -= 1
            self.update(rng)

    def update(self, rng):
        o, a, r, o2 = self.replay.sample(self.dqn["batch_size"], rng)
        with torch.no_grad():
            # Episodes end only by their length: no terminal state to cut the bootstrap.
            y = r + self.dqn["discount"] * self.target(o2).max(1).values
        q = self.q(o).gather(1, a[:, None])[:, 0]
        loss = nn.functional.huber_loss(q, y, delta=self.dqn["huber_delta"])
        self.opt.zero_grad()
        loss.backward()
        if self.dqn["grad_clip"] > 0:
            nn.utils.clip_grad_norm_(self.q.parameters(), self.dqn["grad_clip"])
        self.opt.step()
        self.updates += 1
        if self.updates % self.dqn["target_update"] == 0:
            self.target.load_state_dict(self.q.state_dict())


def epsilon_at(eps, episode):
    """The suite's [epsilon] schedule at a training episode (forage's EpsilonAt)."""
    if eps["schedule"] == "exponential":
        return max(eps["min"], eps["start"] * math.exp(-eps["decay"] * episode))
    return max(eps["min"], eps["start"] * eps["decay"] ** episode)


def train(args, cfg, rng):
    """Training on num_envs worlds, args.episodes rounded up to a multiple of num_envs:
    rows of the learning curve (a row per world-episode), the learners, the world steps."""
    env = vector_env(args.suite, num_envs=args.num_envs, cell=args.cell)
    n, steps = env.num_envs, cfg["env"]["steps"]
    shape = env.observation_space("leader").shape
    learners = [Learner(shape, 4, cfg) for _ in env.possible_agents]
    rows, done = [], 0
    obs, _ = env.reset(seed=args.seed)
    while done < args.episodes:
        # World i plays training episode done + i, at that episode's epsilon.
        epsilon = np.array([epsilon_at(cfg["epsilon"], done + i) for i in range(n)])
        team = np.zeros(n)
        for _ in range(steps):
            actions = np.stack([l.act(obs[:, k], epsilon, rng) for k, l in enumerate(learners)], 1)
            next_obs, rewards, _, truncations, infos = env.step(actions)
            for k, learner in enumerate(learners):
                learner.store_and_learn(obs[:, k], actions[:, k], rewards[:, k], next_obs[:, k], rng)
            team += infos["collected"].sum(1)
            obs = next_obs
        assert truncations.all()  # every world's episode has the same length
        obs, *_ = env.step(np.zeros_like(actions))  # next-step autoreset: the new episodes
        for i in range(n):
            rows.append({"episode": done + i, "epsilon": round(float(epsilon[i]), 4),
                         "team_resources": int(team[i])})
        done += n
        print(f"episodes {done:5d}  epsilon {epsilon[0]:.2f}  team {team.mean():5.1f} a world",
              flush=True)
    return rows, learners, done * steps


def team_policy(learners):
    """The trained team as forage_env.evaluate takes it: the team's observations (leader
    first, one row per agent) to one action each, epsilon 0."""
    def policy(batch):
        return [int(learner.act(batch[k][None], 0.0, None)[0])
                for k, learner in enumerate(learners)]
    return policy


def write_csv(path, rows):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--suite", default="suites/quick.toml")
    p.add_argument("--cell", help="the cell whose world and settings to take (default: the first)")
    p.add_argument("--num-envs", type=int, default=8, help="worlds stepped at once")
    p.add_argument("--episodes", type=int, help="training episodes (default: the suite's)")
    p.add_argument("--warmup", type=int, help="replay warm-up in transitions (default: the suite's)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", help="CSV of the learning curve: a row per training episode")
    p.add_argument("--results", help="results root of the evaluation: an external run "
                   "directory RESULTS/iql-py/seed-SEED (forage_env.evaluate)")
    p.add_argument("--approach", default="iql-py", help="the external team's name")
    args = p.parse_args()

    probe = forage_env.parallel_env(args.suite, cell=args.cell)
    cfg = tomllib.loads(probe.config_toml())
    run = cfg["run"]
    args.episodes = args.episodes or run["lifetimes"] * run["episodes_per_lifetime"]
    if args.warmup is not None:
        cfg["dqn"]["warmup"] = args.warmup
    print("settings:", {k: cfg["dqn"][k] for k in ("discount", "learning_rate", "batch_size",
                                                   "replay_capacity", "warmup", "update_every",
                                                   "target_update")}, cfg["epsilon"])

    torch.set_num_threads(1)
    torch.manual_seed(args.seed)
    rng = np.random.default_rng(args.seed)
    start = time.process_time()
    rows, learners, steps = train(args, cfg, rng)
    train_cpu = time.process_time() - start
    updates = sum(learner.updates for learner in learners)
    print(f"{len(rows)} training episodes on {args.num_envs} worlds at once, {steps} world "
          f"steps, {updates} updates, {train_cpu:.1f} CPU s")
    if args.out:
        write_csv(args.out, rows)
    if args.results:
        # The evaluation's episodes are the cell's (run.eval_episodes): a fair comparison.
        run_dir = forage_env.evaluate(
            team_policy(learners), args.suite, out=args.results, approach=args.approach,
            seed=args.seed, cell=args.cell, version="examples/python_iql.py",
            facts=f"torch {torch.__version__}, numpy {np.__version__}, 1 thread",
            training_episodes=len(rows), training_steps=steps, train_cpu_s=train_cpu)
        with open(os.path.join(run_dir, "eval.csv")) as f:
            evaluation = list(csv.DictReader(f))
        wins = sum(int(r["success"]) for r in evaluation)
        print(f"evaluation: {wins} of {len(evaluation)} episodes won against the greedy "
              f"adversaries ({run_dir})")


if __name__ == "__main__":
    main()
