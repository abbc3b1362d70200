"""ci/bench_json.py, the one reader of Google Benchmark's JSON, through the two scripts that
use it: bench_ratios.py (CPU medians and their ratio) and bench_compare.py (real-time means
against a baseline), on runs written here in mixed time units."""
import json
import os
import subprocess
import sys
import tempfile
import unittest

CI = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "ci")
sys.path.insert(0, CI)
import bench_json  # noqa: E402


def aggregate(name, kind, real, cpu, unit):
    return {"name": "%s_%s" % (name, kind), "run_name": name, "run_type": "aggregate",
            "aggregate_name": kind, "real_time": real, "cpu_time": cpu, "time_unit": unit}


def write_run(path, rows):
    with open(path, "w") as f:
        json.dump({"context": {"executable": "forage_bench", "host_name": "h", "num_cpus": 2,
                               "date": "2026-12-23"},
                   "benchmarks": [{"name": "BM_Iteration", "run_name": "BM_Iteration",
                                   "run_type": "iteration", "real_time": 1.0, "cpu_time": 1.0,
                                   "time_unit": "s"}] + rows}, f)


def script(name, *args):
    p = subprocess.run([sys.executable, os.path.join(CI, name), *args], capture_output=True,
                       text=True)
    return p.returncode, p.stdout, p.stderr


class BenchJsonTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.run = os.path.join(self.tmp.name, "run.json")
        write_run(self.run, [
            aggregate("BM_Step", "mean", 2100.0, 2000.0, "ns"),
            aggregate("BM_Step", "median", 2050.0, 1950.0, "ns"),
            aggregate("BM_Step", "cv", 0.02, 0.03, "ns"),
            aggregate("BM_Share", "mean", 66.0, 65.0, "ms"),
            aggregate("BM_Share", "median", 65.5, 64.0, "ms"),
            aggregate("BM_Share", "cv", 0.01, 0.05, "ms")])

    def tearDown(self):
        self.tmp.cleanup()

    def test_times_in_seconds_and_a_cv_as_its_ratio(self):
        agg, ctx = bench_json.aggregates(self.run)
        self.assertEqual(set(agg), {"BM_Step", "BM_Share"})  # iterations are not aggregates
        self.assertAlmostEqual(agg["BM_Step"]["median"]["cpu"], 1.95e-6)
        self.assertAlmostEqual(agg["BM_Share"]["mean"]["real"], 0.066)
        self.assertAlmostEqual(agg["BM_Share"]["cv"]["cpu"], 0.05)  # not scaled by ms
        self.assertEqual(ctx["host_name"], "h")

    def test_ratios_of_cpu_medians_with_the_larger_cv(self):
        rc, out, err = script("bench_ratios.py", self.run, "BM_Share=BM_Step")
        self.assertEqual(rc, 0, err)
        row = next(l for l in out.splitlines() if l.startswith("| BM_Share"))
        self.assertEqual(row, "| BM_Share | 64.00 ms | BM_Step | 1.95 us | %.2f | 5.0%% |"
                         % (0.064 / 1.95e-6))
        rc, _, err = script("bench_ratios.py", self.run, "BM_Gone=BM_Step")
        self.assertEqual(rc, 2)
        self.assertIn("has no median of BM_Gone", err)

    def test_compare_reads_real_time_means_in_their_units(self):
        new = os.path.join(self.tmp.name, "new.json")
        write_run(new, [aggregate("BM_Step", "mean", 3.0, 2.9, "us"),
                        aggregate("BM_Step", "cv", 0.01, 0.01, "us"),
                        aggregate("BM_Share", "mean", 0.0661, 0.065, "s"),
                        aggregate("BM_Share", "cv", 0.01, 0.01, "s")])
        rc, out, err = script("bench_compare.py", self.run, new)
        self.assertEqual(rc, 0, err)
        step = next(l for l in out.splitlines() if l.startswith("BM_Step"))
        self.assertIn("2.1 us", step)
        self.assertIn("3 us", step)
        self.assertIn("+42.9%  SLOWER beyond noise", step)  # 3.0 / 2.1: beyond 3 x 2% and 5%
        share = next(l for l in out.splitlines() if l.startswith("BM_Share"))
        self.assertIn("66 ms", share)
        self.assertIn("+0.2%  within noise", share)
        self.assertTrue(out.rstrip().endswith("moved beyond noise: BM_Step"))


if __name__ == "__main__":
    unittest.main()
