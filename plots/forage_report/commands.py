"""The subcommands of python3 -m forage_report: name -> (function, help, add_arguments)."""

import forage_results as R

from . import plan as planmod
from . import power_report
from . import (budget, compute_floor, figures, pareto, python_iql, replay, roles, sensitivity,
               timing)


def _power_args(p):
    p.add_argument("--root", default="results", help="the pilot's results root")
    p.add_argument("--suites", default="sharing,approaches,seeds-sharing,seeds-approaches",
                   help="the pilot's suites (comma-separated)")
    p.add_argument("--plan", default="suites/confirmatory/plan.toml")
    p.add_argument("--out", default="results/plan-power.md")


def _power(args):
    res = R.load_root(args.root, quiet=True, suites=R.parse_suites(args.suites))
    plan = planmod.load(args.plan)
    power_report.write(plan, res, args.out)
    return 0


COMMANDS = {
    "power": (_power, "the plan's power analysis on the pilot (seeds per cell per test)",
              _power_args),
}

# The figures and the reports beside the claims: each module's run(args) and add_arguments.
COMMANDS.update({
    "figures": (figures.run, "Figs. 1-6 of the paper and the learning curves",
                figures.add_arguments),
    "pareto": (pareto.run, "success per unit of compute: wins against CPU and bytes, the "
               "Pareto frontier", pareto.add_arguments),
    "budget": (budget.run, "the training budget: wins per approach at 400-1,600 episodes",
               budget.add_arguments),
    "roles": (roles.run, "the role index of every run (roles_index.csv)", roles.add_arguments),
    "sensitivity": (sensitivity.run, "the reward-weight and sigma sensitivity figures",
                    sensitivity.add_arguments),
    "replay": (replay.run, "one traced episode as a GIF and a PNG of the trajectories",
               replay.add_arguments),
    "timing": (timing.run, "the timing suite (Fig. 6 in one run) or the scaling study",
               timing.add_arguments),
    "compute-floor": (compute_floor.run, "measured CPU and wall time against the cost model's "
                      "floor", compute_floor.add_arguments),
    "python-iql": (python_iql.run, "the learning curve of examples/python_iql.py",
                   python_iql.add_arguments),
})

