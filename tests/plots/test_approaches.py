"""Every approach `run.approach` accepts has its place in the figures and reports.

The valid values come from docs/params.md (which the params_doc test keeps equal to
`forage params`), so a new approach added to config/learn_settings.h fails here until
plots/forage_results knows its order, label and short name (docs/adding-an-approach.md).
"""

import os
import re
import sys
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "plots"))

from forage_results import runs  # noqa: E402


def accepted_approaches(params_md):
    with open(params_md) as f:
        for line in f:
            if line.startswith("| `run.approach`"):
                valid = re.split(r"(?<!\\)\|", line)[4]  # cells split at unescaped bars
                return [v.strip() for v in valid.replace("\\|", "|").split("|") if v.strip()]
    raise AssertionError("%s has no run.approach row" % params_md)


class ApproachesRegistered(unittest.TestCase):
    def test_every_accepted_approach_is_drawn(self):
        names = accepted_approaches(os.path.join(ROOT, "docs", "params.md"))
        self.assertIn("sharing", names)
        for name in names:
            with self.subTest(approach=name):
                self.assertIn(name, runs.APPROACH_ORDER)
                self.assertIn(name, runs.APPROACH_LABEL)
                self.assertIn(name, runs.APPROACH_SHORT)

    def test_a_missing_approach_is_caught(self):
        # The check can fail: a params table with one more approach is not covered.
        import tempfile
        with tempfile.NamedTemporaryFile("w", suffix=".md", delete=False) as f:
            f.write("| `run.approach` | `\"sharing\"` |  | sharing\\|no-such-approach | doc |\n")
        try:
            names = accepted_approaches(f.name)
        finally:
            os.unlink(f.name)
        self.assertEqual(names, ["sharing", "no-such-approach"])
        self.assertNotIn("no-such-approach", runs.APPROACH_ORDER)


if __name__ == "__main__":
    unittest.main()
