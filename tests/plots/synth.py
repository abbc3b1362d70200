"""The one helper module of the plots tests. Hand-made results roots: run directories
written from Python with exactly the layout the C++ runner writes (manifest.json, eval.csv,
train.csv, rewards.csv, timing.csv, cost.csv), with numbers chosen by the test so the
expected verdicts are known; and the fixtures every test file shares: a temporary directory
per test (TempDirTest) and a silenced stderr (quiet).

Like the runner, write_run writes the manifest last, with its "files" map: the size and
sha256 of every file it wrote. A test that changes a run's files afterwards as if the runner
had written them so (a roles.csv added, a CSV rewritten) calls sign(run_dir) to record them
again; without it the reader rightly finds the run damaged.
"""

import contextlib
import hashlib
import io
import json
import os
import shutil
import tempfile
import unittest

TEAM = ["leader", "ally1", "ally2", "ally3", "ally4"]
ADVS = ["adv1", "adv2", "adv3", "adv4", "adv5"]


def quiet():
    """A context that swallows stderr: the warnings the code under test prints."""
    return contextlib.redirect_stderr(io.StringIO())


class TempDirTest(unittest.TestCase):
    """A test case with a fresh temporary directory self.tmp, removed after each test."""

    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="forage-plots-test-")

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)


def config(approach, lifetimes, epl, lr, seed, eval_episodes=50, size=100):
    return {
        "env": {"size": size, "density": 0.1, "steps": 200, "radius": 10, "spawn_sigma": 10.0,
                "allies": 4, "adversaries": 5},
        "reward": {"collect": 1.0, "w_adversary": 0.5, "w_ally": 0.5},
        "run": {"approach": approach, "lifetimes": lifetimes, "episodes_per_lifetime": epl,
                "total_episodes": lifetimes * epl, "eval_episodes": eval_episodes,
                "seeds": [seed], "trace_eval": 0},
        "network": {"conv1_channels": 16, "conv2_channels": 32, "hidden": 128},
        "dqn": {"learning_rate": lr, "discount": 0.8},
        "epsilon": {"schedule": "multiplicative", "start": 1.0, "decay": 0.995, "min": 0.1},
        "mutation": {"sigma": 0.01, "mode": "absolute"},
    }


def files_map(run_dir):
    """{name: {"bytes", "sha256"}} of every file of a run directory but its manifest (and
    hidden files), as the runner's manifest lists them."""
    out = {}
    for name in sorted(os.listdir(run_dir)):
        p = os.path.join(run_dir, name)
        if name == "manifest.json" or name.startswith(".") or not os.path.isfile(p):
            continue
        with open(p, "rb") as f:
            data = f.read()
        out[name] = {"bytes": len(data), "sha256": hashlib.sha256(data).hexdigest()}
    return out


def sign(run_dir):
    """Record the run directory's files as they are now in its manifest's "files" (after a
    test changed them as if the runner had written them so). Returns the manifest's path."""
    path = os.path.join(run_dir, "manifest.json")
    with open(path) as f:
        m = json.load(f)
    m["files"] = files_map(run_dir)
    with open(path, "w") as f:
        json.dump(m, f, indent=2)
    return path


def _csv(path, header, rows):
    with open(path, "w") as f:
        f.write(",".join(header) + "\n")
        for r in rows:
            f.write(",".join(str(x) for x in r) + "\n")


def write_run(root, suite, cell, approach, seed, *, lifetimes=10, epl=40, lr=0.001,
              team_eval, adv_eval, rewards=None, step_mean_s=0.002, step_var_s=1e-6,
              cost=None, status="complete", size=100, train_episodes=None, same_as=None,
              extra_config=None, extra_manifest=None):
    """One run directory. team_eval / adv_eval: per evaluation episode team and adversary
    totals. rewards: 5 tuples (r_c, r_e, r_a) for leader, ally1..4. extra_config:
    {table: {key: value}} set in the manifest's config; extra_manifest: keys set in the
    manifest itself ("files" among them replaces the map of the files written; None there
    leaves the key out). The manifest is written last, with the size and sha256 of every
    file written. Returns its path."""
    d = os.path.join(root, suite, cell, "seed-%d" % seed)
    os.makedirs(d, exist_ok=True)
    cfg = config(approach, lifetimes, epl, lr, seed, eval_episodes=len(team_eval), size=size)
    for table, keys in (extra_config or {}).items():
        cfg.setdefault(table, {}).update(keys)
    sha = hashlib.sha256(json.dumps(cfg, sort_keys=True).encode()).hexdigest()
    successes = sum(1 for t, a in zip(team_eval, adv_eval) if t > a)
    m = {"suite": suite, "cell": cell, "approach": approach, "seed": seed}
    if same_as:
        m["same_as"] = same_as
    m.update({"config_sha256": sha, "status": status, "training_episodes": lifetimes * epl,
              "eval_episodes": len(team_eval), "eval_successes": successes,
              "torch_version": "1.13.0", "blas": "libopenblas-test.so", "blas_core": "TestCore",
              "threads": 1, "openblas_coretype": "TestCore", "wall_s": 1.0, "cpu_s": 1.0,
              "config": cfg})
    m.update(extra_manifest or {})
    # eval.csv: the leader holds the whole team total, adv1 the adversaries' total.
    header = ["episode", "team_resources", "adversary_resources", "success"]
    header += [a + "_resources" for a in TEAM + ADVS]
    header += [a + s for a in TEAM for s in ("_r_c", "_r_e", "_r_a")]
    rows = []
    for i, (t, a) in enumerate(zip(team_eval, adv_eval)):
        rows.append([i, t, a, int(t > a), t, 0, 0, 0, 0, a, 0, 0, 0, 0] + [0] * 15)
    _csv(os.path.join(d, "eval.csv"), header, rows)
    # train.csv: a short, plausible learning curve.
    n = train_episodes or lifetimes * epl
    header = ["episode", "lifetime", "active_allies", "epsilon", "team_resources",
              "adversary_resources"]
    header += [a + s for a in TEAM for s in ("_resources", "_r_c", "_r_e", "_r_a")]
    header += ["mean_step_s"]
    rows = []
    for i in range(n):
        lt = i // epl if approach == "sharing" else 0
        rows.append([i, lt, 0 if (approach == "sharing" and lt == 0) else 4, 1.0,
                     10 + i % 7 + seed, 50 - i % 5] + [0] * 20 + [step_mean_s])
    _csv(os.path.join(d, "train.csv"), header, rows)
    if rewards is not None:
        _csv(os.path.join(d, "rewards.csv"), ["agent", "role", "resources", "r_c", "r_e", "r_a"],
             [[i, "leader" if i == 0 else "ally", int(rc), rc, re, ra]
              for i, (rc, re, ra) in enumerate(rewards)])
    _csv(os.path.join(d, "timing.csv"), ["phase", "count", "mean_s", "var_s", "p50_s", "p99_s"],
         [["observe", 80000, 1e-6, 1e-12, 1e-6, 2e-6],
          ["step", 80000, step_mean_s, step_var_s, step_mean_s, 3 * step_mean_s]])
    c = {"training_steps": 80000, "learners": 1, "parameters_trained": 100000, "updates": 19750,
         "update_samples": 632000, "act_forwards": 400000, "sharings": 9,
         "params_per_copy": 100000, "bytes_shared": 14400000, "central_obs_bytes": 0,
         "central_obs_bytes_per_step": 0,
         # CPU time as if every step took step_mean_s (claims e1-e2 read it).
         "train_cpu_s": step_mean_s * 80000, "total_cpu_s": step_mean_s * 80000 + 10.0}
    c.update(cost or {})
    _csv(os.path.join(d, "cost.csv"), ["metric", "value", "unit"], [[k, v, "x"] for k, v in c.items()])
    # The manifest last, as the runner writes it: with the size and sha256 of every file.
    if "files" not in (extra_manifest or {}):
        m["files"] = files_map(d)
    elif m["files"] is None:
        del m["files"]
    with open(os.path.join(d, "manifest.json"), "w") as f:
        json.dump(m, f, indent=2)
    return d


EXTERNAL_FILES = ("eval.csv", "rewards.csv", "roles.csv", "cost.csv")


def write_external_run(root, approach, seed, *, team_eval, adv_eval, suite="suite",
                       train_cpu_s=10.0, training_steps=1000, bytes_shared=0, version="",
                       size=100, extra_world=None, extra_manifest=None, skip=()):
    """One external run directory, root/<approach>/seed-<seed>/, as forage_env.evaluate
    writes it (src/train/external.cc): eval.csv, rewards.csv (its header: training happened
    elsewhere), roles.csv (evaluation rows only), cost.csv (the reported training steps,
    bytes and CPU seconds, every other count 0) and a manifest with "external"; its config
    holds only the played cell's run, env and reward tables (run.approach the team's
    name). The world is synth's config() world (size), changed by extra_world ({table:
    {key: value}}); skip: files not written. The manifest last, with its files map.
    Returns its path."""
    d = os.path.join(root, approach, "seed-%d" % seed)
    os.makedirs(d, exist_ok=True)
    base = config("sharing", 10, 40, 0.001, seed, eval_episodes=len(team_eval), size=size)
    cfg = {"env": base["env"], "reward": base["reward"],
           "run": {"approach": approach, "lifetimes": 10, "episodes_per_lifetime": 40,
                   "total_episodes": 400, "eval_episodes": len(team_eval), "seeds": [seed]}}
    for table, keys in (extra_world or {}).items():
        cfg.setdefault(table, {}).update(keys)
    sha = hashlib.sha256(("external approach=%s\nversion=%s\n%s" % (
        approach, version, json.dumps(cfg, sort_keys=True))).encode()).hexdigest()
    successes = sum(1 for t, a in zip(team_eval, adv_eval) if t > a)
    files = {}
    header = ["episode", "team_resources", "adversary_resources", "success"]
    header += [a + "_resources" for a in TEAM + ADVS]
    header += [a + s for a in TEAM for s in ("_r_c", "_r_e", "_r_a")]
    files["eval.csv"] = (header, [[i, t, a, int(t > a), t, 0, 0, 0, 0, a, 0, 0, 0, 0] + [0] * 15
                                  for i, (t, a) in enumerate(zip(team_eval, adv_eval))])
    files["rewards.csv"] = (["agent", "role", "resources", "r_c", "r_e", "r_a"], [])
    n = len(team_eval)
    files["roles.csv"] = (
        ["phase", "agent", "role", "episodes", "resources", "r_c", "r_e", "r_a", "share_c",
         "share_e", "share_a", "mean_d_adversary", "mean_d_teammate", "cells_per_episode"],
        [["eval", i, "leader" if i == 0 else "ally", n, 10, 10, 5, 5, 0.5, 0.25, 0.25, 4.0,
          5.0, 25.0] for i in range(5)])
    cost = {"training_steps": training_steps, "learners": 0, "parameters_trained": 0,
            "updates": 0, "update_samples": 0, "act_forwards": 0, "sharings": 0,
            "params_per_copy": 0, "bytes_shared": bytes_shared, "central_obs_bytes": 0,
            "central_obs_bytes_per_step": 0, "train_cpu_s": train_cpu_s,
            "total_cpu_s": train_cpu_s + 0.01}
    files["cost.csv"] = (["metric", "value", "unit"], [[k, v, "x"] for k, v in cost.items()])
    for name, (head, rows) in files.items():
        if name not in skip:
            _csv(os.path.join(d, name), head, rows)
    m = {"suite": suite, "cell": approach, "approach": approach,
         "external": {"version": version, "facts": "", "played": "%s seed %d evaluation worlds"
                      % (suite, seed), "reported": "training episodes, training steps, "
                      "train CPU seconds, bytes"},
         "seed": seed, "config_sha256": sha, "status": "complete", "training_episodes": 0,
         "eval_episodes": n, "eval_successes": successes, "torch_version": "1.13.0",
         "blas": "libopenblas-test.so", "blas_core": "TestCore", "threads": 1,
         "openblas_coretype": "TestCore", "cpu_model": "Test CPU", "wall_s": 0.01,
         "cpu_s": train_cpu_s + 0.01, "config": cfg}
    m.update(extra_manifest or {})
    m["files"] = files_map(d)
    with open(os.path.join(d, "manifest.json"), "w") as f:
        json.dump(m, f, indent=2)
    return d


def episodes(wins, n=50, win_value=30, loss_value=20, adv=25):
    """Team and adversary totals over n episodes with `wins` team wins."""
    team = [win_value] * wins + [loss_value] * (n - wins)
    return team, [adv] * n


SPLITS = [(2, 200), (4, 100), (5, 80), (8, 50), (10, 40), (20, 20)]
NOISE = [-1, 0, 1, 0, 2]  # per-seed offsets, 5 seeds


def paper_like_root(root, lr=0.001, seeds=5):
    """A root where every claim of the paper holds (numbers chosen by hand)."""
    split_wins = {(2, 200): 30, (4, 100): 32, (5, 80): 34, (8, 50): 37, (10, 40): 40, (20, 20): 33}
    explorer = [(10, 10, 10), (5, 5, 40), (10, 10, 10), (10, 10, 11), (10, 10, 9)]
    for (L, E), w in split_wins.items():
        for s in range(seeds):
            t, a = episodes(w + NOISE[s], win_value=60, loss_value=20)
            write_run(root, "sharing", "lifetimes=%d,episodes_per_lifetime=%d" % (L, E), "sharing",
                      s, lifetimes=L, epl=E, lr=lr, team_eval=t, adv_eval=a,
                      rewards=[(rc, re, ra + 0.1 * s) for rc, re, ra in explorer],
                      step_mean_s=0.002 * (1 + 0.01 * s))
    for s in range(seeds):
        t, a = episodes(45 + NOISE[s] // 2, win_value=26, loss_value=20)
        write_run(root, "approaches", "approach=marl", "marl", s, lr=lr, team_eval=t, adv_eval=a,
                  rewards=[(10, 10, 10)] * 5, step_mean_s=0.010 * (1 + 0.01 * s),
                  cost={"learners": 5, "updates": 98750, "bytes_shared": 0})
        # centralised: the same wins as sharing 10x40 on average (40), seeds permuted.
        t, a = episodes(40 + NOISE[(s + 2) % 5], win_value=26, loss_value=20)
        write_run(root, "approaches", "approach=centralised", "centralised", s, lr=lr, team_eval=t,
                  adv_eval=a, rewards=[(10, 10, 10)] * 5, step_mean_s=0.001 * (1 + 0.01 * s),
                  cost={"bytes_shared": 0, "central_obs_bytes": 1000 + s})


def failing_root(root, lr=0.001, seeds=5):
    """A root where every claim fails clearly."""
    # Wins fall with sharing frequency up to 10 x 40, then 20 x 20 is the best; the team
    # always wins fewer than half and is out-collected.
    split_wins = {(2, 200): 20, (4, 100): 17, (5, 80): 14, (8, 50): 11, (10, 40): 8, (20, 20): 22}
    flat = [(10, 10, 10), (10, 10, 10.5), (10, 10, 10), (10, 10, 9.5), (10, 10, 10)]
    for (L, E), w in split_wins.items():
        for s in range(seeds):
            t, a = episodes(w + NOISE[s], win_value=26, loss_value=10)
            write_run(root, "sharing", "L%d-E%d" % (L, E), "sharing", s, lifetimes=L, epl=E, lr=lr,
                      team_eval=t, adv_eval=a, rewards=[(rc, re, ra + 0.1 * s) for rc, re, ra in flat],
                      step_mean_s=0.005 * (1 + 0.01 * s))
    for s in range(seeds):
        t, a = episodes(2 + NOISE[s] + 1, win_value=26, loss_value=1)
        write_run(root, "approaches", "marl", "marl", s, lr=lr, team_eval=t, adv_eval=a,
                  rewards=flat, step_mean_s=0.010 * (1 + 0.01 * s))
        t, a = episodes(30 + NOISE[s], win_value=100, loss_value=1)
        write_run(root, "approaches", "centralised", "centralised", s, lr=lr, team_eval=t,
                  adv_eval=a, rewards=flat, step_mean_s=0.020 * (1 + 0.01 * s))


def edit_manifest(d, change):
    """Applies change(manifest dict) to d/manifest.json in place; returns its path."""
    path = os.path.join(d, "manifest.json")
    with open(path) as f:
        m = json.load(f)
    change(m)
    with open(path, "w") as f:
        json.dump(m, f)
    return path
