"""Every approach `run.approach` accepts has its place in the figures and reports.

The valid values come from docs/params.md (which the params_doc test keeps equal to
`forage params`); the order, labels and marks from plots/schema.json (`forage schema
--json`, from config/approaches.h), so a new approach is drawn once it has its row
(docs/adding-an-approach.md).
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


class ApproachesFromTheSchema(unittest.TestCase):
    def test_the_schema_lists_the_accepted_approaches_with_their_marks(self):
        from forage_report import render
        from forage_results import schema
        names = accepted_approaches(os.path.join(ROOT, "docs", "params.md"))
        rows = schema.SCHEMA.approaches
        self.assertEqual([a["name"] for a in rows], names)
        for a in rows:
            with self.subTest(approach=a["name"]):
                self.assertEqual(render.APPROACH_MARKER[a["name"]], a["marker"])
                self.assertEqual(render.APPROACH_COLOUR[a["name"]], a["colour"])
        self.assertEqual(runs.PAPER_APPROACHES, ("sharing", "marl", "centralised"))
        # Distinct marks: the figures tell the approaches apart in grey.
        self.assertEqual(len({a["marker"] for a in rows}), len(rows))

    def test_a_schema_without_approach_rows_is_refused(self):
        import json
        import tempfile
        from forage_results import ResultsError, schema
        with open(schema.SCHEMA_PATH) as f:
            data = json.load(f)
        data["approaches"] = [{"name": "x"}]
        with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
            json.dump(data, f)
        try:
            with self.assertRaises(ResultsError):
                schema.load(f.name)
        finally:
            os.unlink(f.name)


if __name__ == "__main__":
    unittest.main()
