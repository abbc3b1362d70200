"""The learning curve of examples/python_iql.py (independent DQN from Python on the quick
world): team and adversary resources per training episode, with a 5-episode moving mean.

    python3 -m forage_report python-iql results/examples/python_iql.csv plots/out/python_iql.png
"""

import argparse
import csv

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def moving_mean(x, k=5):
    x = np.asarray(x, dtype=float)
    return np.array([x[max(0, i - k + 1):i + 1].mean() for i in range(len(x))])


def add_arguments(p):
    p.add_argument("csv", help="the example's learning curve (examples/python_iql.py --out)")
    p.add_argument("png", help="the figure to write")


def run(a):
    src, out = a.csv, a.png
    with open(src) as f:
        rows = list(csv.DictReader(f))
    episode = [int(r["episode"]) for r in rows]
    fig, ax = plt.subplots(figsize=(6, 3.4))
    for key, label, colour in (("team_resources", "team (5 IQL learners)", "tab:blue"),
                               ("adversary_resources", "greedy adversaries", "tab:red")):
        y = [int(r[key]) for r in rows]
        ax.plot(episode, y, color=colour, alpha=0.3, lw=1)
        ax.plot(episode, moving_mean(y), color=colour, lw=2, label=label)
    ax.set_xlabel("training episode")
    ax.set_ylabel("resources per episode")
    ax.set_title("examples/python_iql.py on the quick world (30x30, 50 steps)", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")
    return 0


def main(argv=None):
    p = argparse.ArgumentParser(prog="forage_report python-iql", description=__doc__.split("\n\n")[0])
    add_arguments(p)
    return run(p.parse_args(argv))
