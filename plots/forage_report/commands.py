"""The subcommands of python3 -m forage_report: name -> (function, help, add_arguments)."""

import forage_results as R

from . import plan as planmod
from . import power_report, readings, report, tuning
from . import (budget, calibrate, communication, compare, compute_floor, figures, pareto, python_iql, replay, roles,
               sensitivity, timing)


def _power_args(p):
    p.add_argument("--root", default="results", help="the pilot's results root")
    p.add_argument("--suites", default="sharing,approaches,seeds-sharing,seeds-approaches",
                   help="the pilot's suites (comma-separated)")
    p.add_argument("--plan", default="suites/confirmatory/plan.toml")
    p.add_argument("--out", default="results/plan-power.md")


def _power(args):
    R.check_root(args.root)
    res = R.load_root(args.root, quiet=True, suites=R.parse_suites(args.suites))
    plan = planmod.load(args.plan)
    power_report.write(plan, res, args.out)
    return 0


def _claims_args(p):
    p.add_argument("--root", default="results")
    p.add_argument("--out", default="results/claims",
                   help="output prefix: OUT.md, OUT.csv, and cost.csv beside them")
    p.add_argument("--plan", default="suites/confirmatory/plan.toml")
    p.add_argument("--compare-split", default="10,40",
                   help="the sharing split that stands for the plan's 10 x 40 (the pilot's cost "
                        "table and Pareto section)")
    p.add_argument("--lrs", default="0.001,0.01", help="the pilot's learning rates")
    p.add_argument("--suites", default=",".join(report.PILOT_SUITES),
                   help="the pilot's suites (comma-separated)")


def _claims(args):
    R.check_root(args.root)
    rows = report.write(args.root, args.out, args.plan, R.parse_split(args.compare_split),
                        tuple(float(x) for x in args.lrs.split(",")),
                        tuple(R.parse_suites(args.suites)))
    for r in rows:
        print("%-13s %-5s %-32s %s" % (r["lr"], r["id"], r["verdict"], r["measured"]))
    print("wrote %s.md, %s.csv" % (args.out, args.out))
    return 0


def _tuning_args(p):
    p.add_argument("--root", default="results")
    p.add_argument("--plan", default="suites/confirmatory/plan.toml")
    p.add_argument("--out", default="results/tuning.md")


def _tuning(args):
    R.check_root(args.root)
    return tuning.write(args.root, args.plan, args.out)


COMMANDS = {
    "tuning": (_tuning, "the tuning report and the tuned rates, by the plan's rule",
               _tuning_args),
    "claims": (_claims, "the claims report: confirmatory verdicts, then the pilot (exploratory)",
               _claims_args),
    "power": (_power, "the plan's power analysis on the pilot (seeds per cell per test)",
              _power_args),
    "readings": (readings.run, "the readings audit: the plan's claims under each reading "
                 "of the paper's open points (exploratory)", readings.add_arguments),
}

# The figures and the reports beside the claims: each module's run(args) and add_arguments.
COMMANDS.update({
    "figures": (figures.run, "Figs. 1-6 of the paper, the learning curves and, per seed, the "
                "strip of wins, the performance profiles and the aggregates (IQM, P(X > Y))",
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
    "calibrate": (calibrate.run, "the cost model's factors per CPU and approach from the "
                  "record (bench/calibration.json), and its estimates against measured time",
                  calibrate.add_arguments),
    "python-iql": (python_iql.run, "the learning curve of examples/python_iql.py",
                   python_iql.add_arguments),
    "communication": (communication.run, "the communication study (exploratory): which runs "
                      "count, each cell's win rates, the verdicts of its plan",
                      communication.add_arguments),
    "compare": (compare.run, "a variant against a record: the keys that differ, and variant "
                "minus record per cell with intervals (exploratory)", compare.add_arguments),
})

