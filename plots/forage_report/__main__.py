"""The analysis command line: python3 -m forage_report SUBCOMMAND [options]."""

import argparse
import sys

import forage_results as R

from . import commands
from .plan import PlanError


def main(argv=None):
    ap = argparse.ArgumentParser(prog="forage_report", description=__doc__)
    sub = ap.add_subparsers(dest="command", required=True)
    for name, (fn, doc, add_args) in commands.COMMANDS.items():
        p = sub.add_parser(name, help=doc, description=doc)
        add_args(p)
        p.set_defaults(fn=fn)
    args = ap.parse_args(argv)
    try:
        return args.fn(args)
    except (R.ResultsError, PlanError) as e:
        # Bad input (a root, a plan): one line naming it, exit 2, nothing written.
        print("forage_report %s: error: %s" % (args.command, e), file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
