"""Independent DQN (IQL) on forage's foraging world, from Python: every team agent learns
its own Q-network from its own transitions. A starting point to copy, not a result of
the paper: about 150 lines of PyTorch against forage_env's parallel API.

    PYTHONPATH=build/python /usr/bin/python3 examples/python_iql.py --episodes 60 --out iql.csv
"""

import argparse
import csv
import time

import numpy as np
import torch
import torch.nn as nn

import forage_env


class QNet(nn.Module):
    """forage's Q-network shape: two convolutions and two linear layers."""

    def __init__(self, channels, window, actions):
        super().__init__()
        side = (window - 3) // 2 + 1
        self.net = nn.Sequential(
            nn.Conv2d(channels, 16, 3, padding=1), nn.ReLU(),
            nn.Conv2d(16, 32, 3, stride=2), nn.ReLU(), nn.Flatten(),
            nn.Linear(32 * side * side, 128), nn.ReLU(), nn.Linear(128, actions))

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
        i = self.at
        self.obs[i], self.action[i], self.reward[i], self.next_obs[i] = o, a, r, o2
        self.at = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample(self, n, rng):
        i = rng.integers(self.size, size=n)
        return (torch.from_numpy(self.obs[i]), torch.from_numpy(self.action[i]),
                torch.from_numpy(self.reward[i]), torch.from_numpy(self.next_obs[i]))


class Learner:
    """One agent's DQN: online and target networks, Adam, its own replay."""

    def __init__(self, obs_shape, actions, args):
        self.q = QNet(obs_shape[0], obs_shape[1], actions)
        self.target = QNet(obs_shape[0], obs_shape[1], actions)
        self.target.load_state_dict(self.q.state_dict())
        self.opt = torch.optim.Adam(self.q.parameters(), lr=args.lr)
        self.replay = Replay(args.replay, obs_shape)
        self.args, self.updates = args, 0

    def act(self, obs, epsilon, rng):
        if rng.random() < epsilon:
            return int(rng.integers(4))
        with torch.no_grad():
            return int(self.q(torch.from_numpy(obs)[None]).argmax())

    def learn(self, rng):
        if self.replay.size < self.args.warmup:
            return
        o, a, r, o2 = self.replay.sample(self.args.batch, rng)
        with torch.no_grad():
            # Episodes end only by their length: no terminal state to cut the bootstrap.
            y = r + self.args.gamma * self.target(o2).max(1).values
        q = self.q(o).gather(1, a[:, None])[:, 0]
        loss = nn.functional.smooth_l1_loss(q, y)
        self.opt.zero_grad()
        loss.backward()
        self.opt.step()
        self.updates += 1
        if self.updates % self.args.target_every == 0:
            self.target.load_state_dict(self.q.state_dict())


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--suite", default="suites/quick.toml")
    p.add_argument("--episodes", type=int, default=60)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--lr", type=float, default=1e-3)
    p.add_argument("--gamma", type=float, default=0.9)
    p.add_argument("--batch", type=int, default=32)
    p.add_argument("--replay", type=int, default=5000)
    p.add_argument("--warmup", type=int, default=200)
    p.add_argument("--target-every", type=int, default=100)
    p.add_argument("--out", help="CSV of the learning curve: a row per episode")
    args = p.parse_args()

    torch.set_num_threads(1)
    torch.manual_seed(args.seed)
    rng = np.random.default_rng(args.seed)
    env = forage_env.parallel_env(args.suite)
    shape = env.observation_space("leader").shape
    learners = {a: Learner(shape, env.action_space(a).n, args) for a in env.possible_agents}

    rows, env_seconds, env_steps = [], 0.0, 0
    start = time.perf_counter()
    for episode in range(args.episodes):
        epsilon = max(0.05, 1.0 - episode / (0.6 * args.episodes))
        obs, _ = env.reset(seed=args.seed if episode == 0 else None)
        team = adversaries = 0
        returns = dict.fromkeys(env.possible_agents, 0.0)
        while env.agents:
            actions = {a: learners[a].act(obs[a], epsilon, rng) for a in env.agents}
            t = time.perf_counter()
            next_obs, rewards, _, _, infos = env.step(actions)
            env_seconds += time.perf_counter() - t
            env_steps += 1
            for a, learner in learners.items():
                learner.replay.add(obs[a], actions[a], rewards[a], next_obs[a])
                learner.learn(rng)
                returns[a] += rewards[a]
                team += infos[a]["collected"]
            # The adversaries are the environment's: what they collected is in outcomes().
            adversaries += sum(o[0] for o in env.outcomes()[len(env.possible_agents):])
            obs = next_obs
        rows.append({"episode": episode, "epsilon": round(epsilon, 4), "team_resources": team,
                     "adversary_resources": adversaries, "success": int(team > adversaries),
                     "team_return": round(sum(returns.values()), 4)})
        print(f"episode {episode:4d}  epsilon {epsilon:.2f}  team {team:3d}  "
              f"adversaries {adversaries:3d}", flush=True)
    wall = time.perf_counter() - start
    updates = sum(learner.updates for learner in learners.values())
    print(f"{args.episodes} episodes, {updates} updates in {wall:.1f} s; env.step: {env_steps / env_seconds:.0f} "
          f"steps/s from Python ({1e6 * env_seconds / env_steps:.1f} us per joint step)")
    if args.out:
        with open(args.out, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)


if __name__ == "__main__":
    main()
