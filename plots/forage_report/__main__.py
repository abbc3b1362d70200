"""The analysis command line: python3 -m forage_report SUBCOMMAND [options]."""

import argparse
import sys

from . import commands


def main(argv=None):
    ap = argparse.ArgumentParser(prog="forage_report", description=__doc__)
    sub = ap.add_subparsers(dest="command", required=True)
    for name, (fn, doc, add_args) in commands.COMMANDS.items():
        p = sub.add_parser(name, help=doc, description=doc)
        add_args(p)
        p.set_defaults(fn=fn)
    args = ap.parse_args(argv)
    return args.fn(args)


if __name__ == "__main__":
    sys.exit(main())
