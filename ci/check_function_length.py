#!/usr/bin/env python3
"""No C++ function in src/ longer than LIMIT lines (its signature's line to its closing
brace): long functions are where a reader loses the thread.

    /usr/bin/python3 ci/check_function_length.py [ROOT]    (default: the repository's src/)

A definition is a line that ends with "{" after a ")" (a function, a method, a lambda
assigned at namespace scope), not a control statement, whose closing brace is the next
line at its indentation. Prints each one over the limit and "N passed, M failed"; exits
1 when any is. It first checks itself on a function it writes of LIMIT + 10 lines, so it
cannot pass by finding nothing.
"""

import os
import re
import sys
import tempfile

LIMIT = 80
_START = re.compile(r"^(\s{0,4})\S.*\)\s*(const)?\s*(override)?\s*(noexcept)?\s*\{\s*$")
_CONTROL = re.compile(r"^\s*(if|for|while|switch|else|do|namespace|struct|class|enum|return)\b")


def functions(path):
    """[(lines, line number, signature)] of every function defined in path."""
    with open(path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    out, i = [], 0
    while i < len(lines):
        m = _START.match(lines[i])
        if m and not _CONTROL.match(lines[i]):
            close = re.compile(r"^" + m.group(1) + r"\}")
            j = i + 1
            while j < len(lines) and not close.match(lines[j]):
                j += 1
            out.append((j - i + 1, i + 1, lines[i].strip()[:80]))
            i = j
        i += 1
    return out


def sources(root):
    for d, _, files in os.walk(root):
        for f in sorted(files):
            if f.endswith((".cc", ".h")):
                yield os.path.join(d, f)


def self_test():
    body = "\n".join("  x += %d;" % k for k in range(LIMIT + 10))
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "long.cc")
        with open(path, "w") as f:
            f.write("int Long(int x) {\n%s\n  return x;\n}\n\nint Short() {\n  return 1;\n}\n" % body)
        found = [f for f in functions(path) if f[0] > LIMIT]
    return len(found) == 1 and found[0][1] == 1


def main(argv):
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    root = argv[1] if len(argv) > 1 else os.path.join(here, "src")
    if not self_test():
        print("check_function_length: the self-test found no long function: the check is broken")
        return 1
    passed, failed = 0, 0
    for path in sources(root):
        for n, line, sig in functions(path):
            if n <= LIMIT:
                passed += 1
                continue
            failed += 1
            print("%s:%d: %d lines (at most %d): %s" % (os.path.relpath(path, here), line, n,
                                                      LIMIT, sig))
    print("%d passed, %d failed" % (passed, failed))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
