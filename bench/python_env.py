"""env.step from Python (forage_env) against the C++ step (forage_bench's BM_EnvStep), at
the paper's sizes, taken in one run, interleaved: writes a small Markdown table.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_env.py build/forage_bench OUT.md
"""

import json
import subprocess
import sys
import time

import numpy as np

import forage_env

ROUNDS, STEPS = 3, 4000


def python_us_per_step(env, rng):
    """Random team moves, as BM_EnvStep's: the joint step with 5 greedy adversaries and
    the 5 observations, plus building the dicts of the parallel API."""
    env.reset(seed=0)
    agents = env.possible_agents
    moves = rng.integers(4, size=(STEPS, len(agents)))
    t = time.perf_counter()
    for i in range(STEPS):
        if not env.agents:
            env.reset()
        env.step(dict(zip(agents, moves[i].tolist())))
    return 1e6 * (time.perf_counter() - t) / STEPS


def cpp_us_per_step(bench):
    out = subprocess.run([bench, "--benchmark_filter=BM_EnvStep$", "--benchmark_format=json",
                          "--benchmark_min_time=0.5"], check=True, capture_output=True, text=True)
    b = json.loads(out.stdout)["benchmarks"][0]
    scale = {"ns": 1e-3, "us": 1.0, "ms": 1e3}[b["time_unit"]]
    return b["real_time"] * scale


def main():
    bench, out = sys.argv[1], sys.argv[2]
    # The paper's world: 100x100, radius 10, 1 leader + 4 allies + 5 adversaries.
    env = forage_env.parallel_env("suites/paper/sharing.toml")
    rng = np.random.default_rng(0)
    py, cpp = [], []
    for _ in range(ROUNDS):
        py.append(python_us_per_step(env, rng))
        cpp.append(cpp_us_per_step(bench))
    p, c = min(py), min(cpp)
    text = (
        "# env.step from Python against C++\n\n"
        "Made by `make bench` (bench/python_env.py): the paper's world (100x100, radius 10, "
        "5 team agents, 5 greedy adversaries), random team moves, minimum of "
        f"{ROUNDS} interleaved rounds.\n\n"
        "| | us per joint step | steps per second |\n|---|---|---|\n"
        f"| C++ (forage_bench BM_EnvStep) | {c:.1f} | {1e6 / c:.0f} |\n"
        f"| Python (forage_env.parallel_env step) | {p:.1f} | {1e6 / p:.0f} |\n\n"
        f"Python / C++: {p / c:.2f}. The difference is the binding: five new observation "
        "arrays and the parallel API's dictionaries per step.\n")
    with open(out, "w") as f:
        f.write(text)
    print(text)


if __name__ == "__main__":
    main()
