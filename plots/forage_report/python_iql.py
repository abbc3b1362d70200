"""The learning curve of examples/python_iql.py (independent DQN from Python on the quick
world): the team's resources per training episode, with a 5-episode moving mean, and with
--eval its evaluation: the team's and the greedy adversaries' mean resources an episode
on the evaluation worlds, and the episodes won.

    python3 -m forage_report python-iql results/examples/python_iql_seed0.csv plots/out/python_iql.png \
        --eval results/examples/iql/iql-py/seed-0/eval.csv
"""

import argparse
import csv
import statistics

from . import render
from . import stats as S


def add_arguments(p):
    p.add_argument("csv", help="the example's learning curve (examples/python_iql.py --out)")
    p.add_argument("png", help="the figure to write")
    p.add_argument("--eval", help="the eval.csv of the example's external run (examples/python_iql.py --results)")


def read_rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def run(a):
    src, out = a.csv, a.png
    rows = read_rows(src)
    episode = [int(r["episode"]) for r in rows]
    plt = render.pyplot()
    fig, ax = plt.subplots(figsize=(6, 3.4))
    y = [int(r["team_resources"]) for r in rows]
    ax.plot(episode, y, color="#0072B2", alpha=0.3, lw=1)
    ax.plot(episode, S.moving_average(y, 5), color="#0072B2", lw=2,
            label="training: team (5 IQL learners), mean of 5 episodes")
    title = "examples/python_iql.py on the quick world (suites/quick.toml)"
    if a.eval:
        ev = read_rows(a.eval)
        n, wins = len(ev), sum(int(r["success"]) for r in ev)
        # Beside the curve, after its last episode, the two side by side.
        x0 = episode[-1] + max(2, len(episode) // 20)
        ax.axvline(x0 - max(1, len(episode) // 40), color="0.7", lw=0.8, ls=":")
        ax.text(x0 + 0.75, 0, "evaluation", ha="center", va="bottom", fontsize=7, color="0.4")
        for x, (key, label, colour, marker) in zip((x0, x0 + 1.5), (
                ("team_resources", "evaluation: team", "#0072B2", "o"),
                ("adversary_resources", "evaluation: greedy adversaries", "#D55E00", "s"))):
            v = [int(r[key]) for r in ev]
            m, se = sum(v) / n, statistics.stdev(v) / n ** 0.5 if n > 1 else 0.0
            ax.errorbar([x], [m], yerr=[1.96 * se], color=colour, marker=marker, capsize=3,
                        ls="none", label="%s, mean +-1.96 SE (n=%d)" % (label, n))
        title += "\nevaluation: %d of %d episodes won; one training run, no interval" % (wins, n)
    else:
        title += "\none run: no interval"
    ax.set_xlabel("training episode")
    ax.set_ylabel("resources per episode")
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    base = out[:-len(".png")] if out.endswith(".png") else out
    render.save(fig, base, formats=("png",), dpi=120)
    print(f"wrote {base}.png")
    return 0


def main(argv=None):
    p = argparse.ArgumentParser(prog="forage_report python-iql", description=__doc__.split("\n\n")[0])
    add_arguments(p)
    return run(p.parse_args(argv))
