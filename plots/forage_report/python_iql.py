"""The learning curve of examples/python_iql.py (independent DQN from Python on the quick
world): team and adversary resources per training episode, with a 5-episode moving mean.

    python3 -m forage_report python-iql results/examples/python_iql.csv plots/out/python_iql.png
"""

import argparse
import csv

from . import render
from . import stats as S


def add_arguments(p):
    p.add_argument("csv", help="the example's learning curve (examples/python_iql.py --out)")
    p.add_argument("png", help="the figure to write")


def run(a):
    src, out = a.csv, a.png
    with open(src) as f:
        rows = list(csv.DictReader(f))
    episode = [int(r["episode"]) for r in rows]
    plt = render.pyplot()
    fig, ax = plt.subplots(figsize=(6, 3.4))
    for key, label, colour in (("team_resources", "team (5 IQL learners)", "#0072B2"),
                               ("adversary_resources", "greedy adversaries", "#D55E00")):
        y = [int(r[key]) for r in rows]
        ax.plot(episode, y, color=colour, alpha=0.3, lw=1)
        ax.plot(episode, S.moving_average(y, 5), color=colour, lw=2, label=label + " (mean of 5)")
    ax.set_xlabel("training episode")
    ax.set_ylabel("resources per episode")
    ax.legend(fontsize=8)
    ax.set_title("examples/python_iql.py on the quick world (suites/quick.toml)\none run: "
                 "no interval", fontsize=9)
    fig.tight_layout()
    base = out[:-len(".png")] if out.endswith(".png") else out
    render.save(fig, base, formats=("png",), dpi=120)
    print(f"wrote {base}.png")
    return 0


def main(argv=None):
    p = argparse.ArgumentParser(prog="forage_report python-iql", description=__doc__.split("\n\n")[0])
    add_arguments(p)
    return run(p.parse_args(argv))
