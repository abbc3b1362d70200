"""forage_report calibrate: the cost model's factors per CPU and approach, and the check of
its estimates on fitted and held-out suites.

    /usr/bin/python3 -m unittest tests/plots/test_calibrate.py   (from the repository root)
"""

import os
import sys
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(REPO, "plots"))

from forage_report import calibrate  # noqa: E402


def run(suite, cpu, approach, floor, cpu_s):
    return {"suite": suite, "cpu": cpu, "approach": approach, "floor": floor, "cpu_s": cpu_s}


class CalibrateTest(unittest.TestCase):
    def test_factors_are_medians_of_measured_over_floor(self):
        runs = [run("a", "X", "marl", (100, 10), (200, 5)),
                run("a", "X", "marl", (100, 10), (300, 7)),
                run("a", "X", "marl", (100, 10), (250, 30)),
                run("b", "Y", "marl", (50, 0), (75, 1))]
        f = calibrate.fit(runs)
        self.assertEqual(f["X"]["marl"], {"train": 2.5, "eval": 0.7, "runs": 3})
        # No evaluation floor: the evaluation factor takes the training one.
        self.assertEqual(f["Y"]["marl"], {"train": 1.5, "eval": 1.5, "runs": 1})

    def test_check_counts_runs_within_tolerance_and_marks_held_out(self):
        runs = [run("a", "X", "marl", (100, 0), (100, 0)),
                run("a", "X", "marl", (100, 0), (100, 0)),
                run("h", "X", "marl", (100, 0), (300, 0))]
        f = calibrate.fit([r for r in runs if r["suite"] != "h"])
        rows = {r["suite"]: r for r in calibrate.check(runs, f, {"h"})}
        self.assertEqual((rows["a"]["within"], rows["a"]["held_out"]), (2, False))
        self.assertEqual((rows["h"]["within"], rows["h"]["held_out"]), (0, True))
        self.assertAlmostEqual(rows["h"]["measured_s"] / rows["h"]["expected_s"], 3.0)
        text = calibrate.render(f, calibrate.check(runs, f, {"h"}), "2 runs")
        self.assertIn("| h | X | 1 | 100 | 300 | 3.00 | 0 of 1 | held out |", text)

    def test_a_run_on_an_uncalibrated_cpu_is_not_checked(self):
        f = calibrate.fit([run("a", "X", "marl", (100, 0), (100, 0))])
        self.assertEqual(calibrate.check([run("a", "Z", "marl", (100, 0), (100, 0))], f, set()), [])


if __name__ == "__main__":
    unittest.main()
