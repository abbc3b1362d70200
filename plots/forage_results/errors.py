"""The reader's one error and its notes.

A results root or file that cannot be read raises ResultsError, whose message is one line
naming the path and the problem; skipped data is a note on stderr. Importing the package
installs an excepthook, so a script that does not catch ResultsError still ends in that one
line (exit status 1), not a traceback.
"""

import os
import sys


class ResultsError(Exception):
    """A results root or file that cannot be read: the message is one line naming the path
    and the problem (scripts print it as "error: ..." and exit 1)."""


def note(msg):
    """A note for the user on stderr (skipped data, ignored runs)."""
    print("note: " + msg, file=sys.stderr)


def check_root(root):
    """Raise ResultsError unless root is an existing directory."""
    if not os.path.exists(root):
        raise ResultsError("results root %s does not exist" % root)
    if not os.path.isdir(root):
        raise ResultsError("results root %s is not a directory" % root)


def _excepthook(kind, value, tb, _default=sys.excepthook):
    # A script that does not catch ResultsError still ends in one line, not a traceback
    # (the exit status of an uncaught exception is 1).
    if issubclass(kind, ResultsError):
        print("error: %s" % value, file=sys.stderr)
    else:
        _default(kind, value, tb)


if sys.excepthook is sys.__excepthook__:
    sys.excepthook = _excepthook
