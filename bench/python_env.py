"""env.step from Python (forage_env's parallel_env, and vector_env at num_envs 1, 8 and
64) against the C++ step (forage_bench's BM_EnvStep), at the paper's sizes, taken in one
run, interleaved: writes a small Markdown table.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_env.py build/forage_bench OUT.md

Times are CPU times of this process (and of forage_bench for C++), the minimum over the
rounds: on a shared machine the least disturbed, and comparable only within one run.
"""

import json
import os
import subprocess
import sys
import time

import numpy as np

import forage_env
from forage_env.vector import vector_env

# Many short rounds: on a shared machine the minimum of each finds its least disturbed
# moments, and the interleaving gives every variant the same chances.
ROUNDS, STEPS = 15, 2000
NUM_ENVS = (1, 8, 64)
WORLD_STEPS = 16000  # per vector measurement, whatever num_envs
SUITE = "suites/paper/sharing.toml"  # 100x100, radius 10, 1 leader + 4 allies + 5 adversaries


def python_us_per_step(env, rng):
    """Random team moves, as BM_EnvStep's: the joint step with 5 greedy adversaries and
    the 5 observations, plus building the dicts of the parallel API."""
    env.reset(seed=0)
    agents = env.possible_agents
    moves = rng.integers(4, size=(STEPS, len(agents)))
    t = time.process_time()
    for i in range(STEPS):
        if not env.agents:
            env.reset()
        env.step(dict(zip(agents, moves[i].tolist())))
    return 1e6 * (time.process_time() - t) / STEPS


def vector_us_per_world_step(env, rng):
    """Random team moves for every world, one call a step of all of them, its arrays
    returned. A call that only auto-resets (every steps + 1-th: the worlds run in step)
    counts no world-step, so its cost is charged to the steps."""
    env.reset(seed=0)
    calls = WORLD_STEPS // env.num_envs
    moves = rng.integers(4, size=(calls,) + env.action_shape)
    t = time.process_time()
    for k in range(calls):
        env.step(moves[k])
    elapsed = time.process_time() - t
    world_steps = (calls - calls // (env.max_cycles + 1)) * env.num_envs
    return 1e6 * elapsed / world_steps


def cpp_us_per_step(bench):
    out = subprocess.run([bench, "--benchmark_filter=BM_EnvStep$", "--benchmark_format=json",
                          "--benchmark_min_time=0.2"], check=True, capture_output=True, text=True)
    b = json.loads(out.stdout)["benchmarks"][0]
    scale = {"ns": 1e-3, "us": 1.0, "ms": 1e3}[b["time_unit"]]
    return b["cpu_time"] * scale


def table(c, p, vec, load):
    rows = [("C++ (forage_bench BM_EnvStep)", c),
            ("Python, `parallel_env` step (one world)", p)]
    rows += [(f"Python, `vector_env` step, num_envs {n}", vec[n]) for n in NUM_ENVS]
    met = all(vec[n] <= 1.5 * c for n in NUM_ENVS if n >= 8)
    return (
        "# env.step from Python against C++\n\n"
        f"Made by `make bench` (bench/python_env.py): the paper's world ({SUITE}: 100x100, "
        "radius 10, 5 team agents, 5 greedy adversaries), random team moves, CPU time, "
        f"the minimum of {ROUNDS} interleaved rounds. A world-step is one joint step of one "
        "world with its 5 team observations written.\n\n"
        "| | us per world-step | world-steps per second | / C++ |\n|---|---|---|---|\n"
        + "".join(f"| {name} | {t:.2f} | {1e6 / t:.0f} | {t / c:.2f} |\n" for name, t in rows)
        + "\nThe rounds ran on a machine shared with other work (load average "
        f"{load[0]:.2f} at the start, {load[1]:.2f} at the end, {os.cpu_count()} CPUs): "
        "the times are this run's, and only the ratios within the run (the last column) "
        "compare.\n\n"
        "`parallel_env` pays the binding per step: five observation arrays and the "
        "parallel API's dictionaries. `vector_env` pays it once per call for all its "
        "worlds (one C++ call, stacked arrays), so its cost per world-step falls towards "
        "the C++ step as num_envs grows. Target (issue 28), vector_env within 1.5x of the "
        f"C++ step at num_envs >= 8: {'met' if met else 'not met'} in this run.\n")


def main():
    bench, out = sys.argv[1], sys.argv[2]
    load_start = os.getloadavg()[0]
    env = forage_env.parallel_env(SUITE)
    vectors = {n: vector_env(SUITE, num_envs=n) for n in NUM_ENVS}
    rng = np.random.default_rng(0)
    py, cpp, vec = [], [], {n: [] for n in NUM_ENVS}
    for _ in range(ROUNDS):
        py.append(python_us_per_step(env, rng))
        for n in NUM_ENVS:
            vec[n].append(vector_us_per_world_step(vectors[n], rng))
        cpp.append(cpp_us_per_step(bench))
    text = table(min(cpp), min(py), {n: min(v) for n, v in vec.items()},
                 (load_start, os.getloadavg()[0]))
    with open(out, "w") as f:
        f.write(text)
    print(text)


if __name__ == "__main__":
    main()
