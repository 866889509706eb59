#!/usr/bin/python3
"""scripts/closed_loop_check.py on hand-made ego.json files: paired differences, the exact sign-flip p value, the
composite score's collision multiplier and progress against the reference arm, the oracle check's verdict."""
import json
import os
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

SCRIPT = Path(os.environ.get("ACTSEQ_SOURCE_DIR", Path(__file__).resolve().parents[2])) / "scripts/closed_loop_check.py"


def metrics(hard_braking, travel_time_s, collisions=0, min_ttc_s=None):
    return {"hard_braking_events": hard_braking, "travel_time_s": travel_time_s, "collisions": collisions,
            "min_ttc_s": min_ttc_s, "time_uncomfortable_s": 0.0, "interventions": 0}


class ClosedLoopCheck(unittest.TestCase):
    def run_check(self, runs, primary="hard_braking_events"):
        with tempfile.TemporaryDirectory() as tmp:
            for run, arms in runs.items():
                for arm, m in arms.items():
                    folder = Path(tmp, "runs", run, arm)
                    folder.mkdir(parents=True)
                    (folder / "ego.json").write_text(json.dumps({"metrics": m}))
            out = Path(tmp, "summary.json")
            subprocess.run([sys.executable, str(SCRIPT), str(Path(tmp, "runs")), "--primary", primary, "--resamples", "500", "--json",
                            str(out)], check=True, capture_output=True, text=True)
            return json.loads(out.read_text())

    def test_the_oracle_braking_less_in_every_run_of_five(self):
        runs = {f"r{k}": {"default": metrics(2 + k, 100.0), "oracle": metrics(1 + k, 100.0)} for k in range(5)}
        summary = self.run_check(runs)
        row = summary["arms"]["oracle"]["hard_braking_events"]
        self.assertEqual(row["n"], 5)
        self.assertAlmostEqual(row["mean_difference"], -1.0)
        self.assertEqual(row["bootstrap_95"], [-1.0, -1.0])
        self.assertAlmostEqual(row["p_sign_flip"], 2 / 32)  # all minus or all plus, of 2^5 sign patterns
        self.assertFalse(summary["oracle_check"]["passes"])  # five runs can never reach p < 0.01

    def test_the_oracle_check_passes_only_when_the_oracle_is_better(self):
        # 20 runs, every one moved by the same amount: p far below 0.01 either way; only the better way passes.
        better = {f"r{k}": {"default": metrics(3, 100.0), "oracle": metrics(1, 100.0)} for k in range(20)}
        worse = {f"r{k}": {"default": metrics(1, 100.0), "oracle": metrics(3, 100.0)} for k in range(20)}
        passed, failed = self.run_check(better), self.run_check(worse)
        self.assertLess(passed["oracle_check"]["p_sign_flip"], 0.01)
        self.assertLess(failed["oracle_check"]["p_sign_flip"], 0.01)
        self.assertTrue(passed["oracle_check"]["passes"])
        self.assertFalse(failed["oracle_check"]["passes"])
        self.assertFalse(failed["oracle_check"]["oracle_better"])
        # the same difference in every run is no evidence of nothing: Student's p is 0, not 1
        self.assertEqual(passed["arms"]["oracle"]["hard_braking_events"]["p_t"], 0.0)
        self.assertEqual(passed["arms"]["oracle"]["travel_time_s"]["p_t"], 1.0)  # no difference at all

    def test_a_collision_zeroes_the_score_and_a_slower_arm_loses_progress(self):
        runs = {"r0": {"default": metrics(0, 100.0), "oracle": metrics(0, 125.0, collisions=1)},
                "r1": {"default": metrics(0, 100.0), "oracle": metrics(0, 125.0)}}
        rows = self.run_check(runs)["arms"]["oracle"]
        self.assertAlmostEqual(rows["score_progress"]["arm_mean"], 0.8)  # 100 / 125
        # r0: 0 (collision); r1: (5 ttc + 5 * 0.8 + 4 braking + 2 comfort) / 16 = 0.9375; reference: 1 in both
        self.assertAlmostEqual(rows["score"]["arm_mean"], 0.9375 / 2)
        self.assertAlmostEqual(rows["score"]["reference_mean"], 1.0)

    def test_runs_missing_an_arm_or_a_value_are_left_out(self):
        runs = {"r0": {"default": metrics(1, 100.0, min_ttc_s=2.0), "oracle": metrics(0, 100.0)},
                "r1": {"default": metrics(1, 100.0, min_ttc_s=2.0), "oracle": metrics(0, 100.0, min_ttc_s=3.0)},
                "r2": {"default": metrics(1, 100.0, min_ttc_s=1.0), "oracle": metrics(0, 100.0, min_ttc_s=3.0)},
                "r3": {"default": metrics(1, 100.0)}}
        rows = self.run_check(runs)["arms"]["oracle"]
        self.assertEqual(rows["hard_braking_events"]["n"], 3)
        self.assertEqual(rows["min_ttc_s"]["n"], 2)
        self.assertAlmostEqual(rows["min_ttc_s"]["mean_difference"], 1.5)


if __name__ == "__main__":
    try:
        import scipy  # noqa: F401
    except ImportError:
        print("skipped: no scipy")
        sys.exit(77)
    unittest.main()
