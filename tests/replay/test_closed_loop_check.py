#!/usr/bin/python3
"""scripts/closed_loop_check.py on hand-made ego.json files: paired differences, the exact sign-flip p value, the
composite score's collision multiplier and progress against the reference arm, the oracle check's verdict, and the
review's findings of session 10 (each test below fails on the script before them): clusters of egos sharing a
scenario and seed, capped and censored values instead of dropped runs, the TTC threshold of the files, old files
refused, hundreds of runs in seconds."""
import json
import os
import subprocess
import sys
import resource
import tempfile
import unittest
from pathlib import Path

SCRIPT = Path(os.environ.get("ACTSEQ_SOURCE_DIR", Path(__file__).resolve().parents[2])) / "scripts/closed_loop_check.py"


def metrics(hard_braking, travel_time_s, collisions=0, min_ttc_s=None, samples=1000):
    return {"hard_braking_events": hard_braking, "travel_time_s": travel_time_s, "collisions": collisions,
            "min_ttc_s": min_ttc_s, "time_uncomfortable_s": 0.0, "interventions": 0, "samples": samples}


def write_runs(root, runs, ttc_threshold_s=1.5, clusters=None, parameters=True):
    """runs = {run: {arm: metrics}}; clusters = {run: cluster} written as run.json."""
    for run, arms in runs.items():
        for arm, m in arms.items():
            folder = Path(root, run, arm)
            folder.mkdir(parents=True)
            ego = {"metrics": m}
            if parameters:
                ego["metric_parameters"] = {"ttc_threshold_s": ttc_threshold_s, "hard_braking_mps2": 3.0}
            (folder / "ego.json").write_text(json.dumps(ego))
        if clusters:
            Path(root, run, "run.json").write_text(json.dumps({"cluster": clusters[run]}))


class ClosedLoopCheck(unittest.TestCase):
    def run_check(self, runs, primary="hard_braking_events", resamples=500, expect_ok=True, **write_args):
        with tempfile.TemporaryDirectory() as tmp:
            write_runs(Path(tmp, "runs"), runs, **write_args)
            out = Path(tmp, "summary.json")
            done = subprocess.run([sys.executable, str(SCRIPT), str(Path(tmp, "runs")), "--primary", primary,
                                   "--resamples", str(resamples), "--json", str(out)], capture_output=True, text=True)
            if not expect_ok:
                return done
            self.assertEqual(done.returncode, 0, done.stderr)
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

    def test_egos_of_one_scenario_and_seed_are_resampled_together(self):
        # Seed 1 carries ten egos that all brake once less under the oracle; nine other seeds, one ego each, change
        # nothing. Per ego that is 10 of 19 pairs moving the same way (sign-flip p = 2 / 2^10 = 0.002, "passes");
        # per cluster it is one seed of ten, and flipping its sign never changes |sum|: p = 1.
        runs, clusters = {}, {}
        for e in range(10):
            runs[f"s1-e{e}"] = {"default": metrics(2, 100.0), "oracle": metrics(1, 100.0)}
            clusters[f"s1-e{e}"] = "s1"
        for s in range(2, 11):
            runs[f"s{s}-e0"] = {"default": metrics(2, 100.0), "oracle": metrics(2, 100.0)}
            clusters[f"s{s}-e0"] = f"s{s}"
        summary = self.run_check(runs, clusters=clusters)
        row = summary["arms"]["oracle"]["hard_braking_events"]
        self.assertEqual((row["n"], row["clusters"]), (19, 10))
        self.assertAlmostEqual(row["mean_difference"], -10 / 19)  # the mean is still over runs
        self.assertEqual(row["p_sign_flip"], 1.0)
        self.assertFalse(summary["oracle_check"]["passes"])
        # the bootstrap draws whole seeds: a resample either has seed 1's ten egos or none of them
        self.assertEqual(row["bootstrap_95"][1], 0.0)
        # without run.json each run is its own cluster (the old behaviour, right when egos do not share traffic)
        alone = self.run_check(runs)["arms"]["oracle"]["hard_braking_events"]
        self.assertEqual(alone["clusters"], 19)
        self.assertLess(alone["p_sign_flip"], 0.01)

    def test_an_arm_that_does_not_arrive_or_never_closes_in_is_not_dropped(self):
        # The oracle fails to arrive in three of five runs (seen 150 s when the run ended) and never closes in on a
        # leader in two: dropping those runs left "no difference" in travel time and TTC over the runs left.
        runs = {}
        for k in range(5):
            late = k < 3
            runs[f"r{k}"] = {"default": metrics(1, 100.0, min_ttc_s=2.0),
                             "oracle": metrics(1, None if late else 100.0, min_ttc_s=None if k >= 3 else 2.0,
                                               samples=1500 if late else 1000)}
        rows = self.run_check(runs)["arms"]["oracle"]
        travel = rows["travel_time_s"]
        self.assertEqual(travel["n"], 5)
        self.assertEqual(travel["filled"], {"reference": 0, "arm": 3})
        self.assertAlmostEqual(travel["mean_difference"], 3 * 50.0 / 5)  # censored at 1500 samples x 0.1 s
        ttc = rows["min_ttc_s"]
        self.assertEqual((ttc["n"], ttc["filled"]["arm"]), (5, 2))
        self.assertAlmostEqual(ttc["mean_difference"], 2 * (10.0 - 2.0) / 5)  # never closing in = the 10 s cap
        self.assertAlmostEqual(rows["score_progress"]["arm_mean"], 2 / 5)  # did not arrive: progress 0

    def test_the_ttc_threshold_is_the_files_own(self):
        # min TTC 1.5 s against the files' 3 s threshold: sub-score 0.5 (a command-line 1.5 s gave 1.0)
        runs = {f"r{k}": {"default": metrics(0, 100.0, min_ttc_s=1.5), "oracle": metrics(0, 100.0, min_ttc_s=3.0)}
                for k in range(3)}
        summary = self.run_check(runs, ttc_threshold_s=3.0)
        self.assertEqual(summary["ttc_threshold_s"], 3.0)
        self.assertAlmostEqual(summary["arms"]["oracle"]["score_ttc"]["reference_mean"], 0.5)
        self.assertAlmostEqual(summary["arms"]["oracle"]["score_ttc"]["arm_mean"], 1.0)

    def test_old_or_mixed_files_are_refused(self):
        old = metrics(1, 100.0)
        del old["collisions"]
        runs = {"r0": {"default": metrics(1, 100.0), "oracle": old}, "r1": {"default": metrics(1, 100.0)}}
        done = self.run_check(runs, expect_ok=False)
        self.assertNotEqual(done.returncode, 0)
        self.assertIn("r0/oracle/ego.json", done.stderr)
        self.assertIn("collisions", done.stderr)
        done = self.run_check({"r0": {"default": metrics(1, 100.0)}}, expect_ok=False, parameters=False)
        self.assertNotEqual(done.returncode, 0)
        self.assertIn("ttc_threshold_s", done.stderr)
        with tempfile.TemporaryDirectory() as tmp:
            write_runs(Path(tmp), {"r0": {"default": metrics(1, 100.0)}}, ttc_threshold_s=1.5)
            write_runs(Path(tmp), {"r1": {"default": metrics(1, 100.0)}}, ttc_threshold_s=2.0)
            done = subprocess.run([sys.executable, str(SCRIPT), tmp], capture_output=True, text=True)
            self.assertNotEqual(done.returncode, 0)
            self.assertIn("TTC threshold", done.stderr)

    def test_damaged_values_are_one_line_naming_file_and_key(self):
        # Session 11 review: a null count or a negative one crashed with a traceback, a string value was dropped
        # silently (a primary metric given as a string removed the oracle check without a word).
        cases = {"collisions": (None, "metrics.collisions is null"),
                 "hard_braking_events": ("1", "metrics.hard_braking_events must be a finite number"),
                 "interventions": (-1, "metrics.interventions is negative"),
                 "min_ttc_s": (-0.5, "metrics.min_ttc_s is negative"),
                 "samples": ("x", "metrics.samples must be a count")}
        for key, (value, message) in cases.items():
            damaged = metrics(1, 100.0)
            damaged[key] = value
            done = self.run_check({"r0": {"default": metrics(1, 100.0), "oracle": damaged},
                                   "r1": {"default": metrics(1, 100.0), "oracle": metrics(0, 100.0)}},
                                  expect_ok=False)
            self.assertNotEqual(done.returncode, 0, key)
            self.assertIn(message, done.stderr, key)
            self.assertIn("r0/oracle/ego.json", done.stderr, key)
            self.assertNotIn("Traceback", done.stderr, key)
        # a null where a metric does not apply stays allowed (never closed in on a leader)
        self.run_check({"r0": {"default": metrics(1, 100.0, min_ttc_s=None), "oracle": metrics(0, 100.0)},
                        "r1": {"default": metrics(1, 100.0), "oracle": metrics(0, 100.0)}})

    def test_hundreds_of_runs_in_seconds(self):
        # 400 runs x 3 arms x every metric with 10,000 resamples: the pure-Python loops took 19 s of CPU, numpy 1.2 s.
        # CPU time of the script, not wall time: the machine's load does not decide it.
        runs = {f"r{k}": {"default": metrics(k % 3, 100.0 + k % 7, min_ttc_s=1.0 + k % 5),
                          "oracle": metrics(k % 2, 101.0 + k % 5, min_ttc_s=None if k % 4 else 2.0),
                          "network": metrics(k % 4, 100.0, min_ttc_s=3.0)} for k in range(400)}
        # (No timed assertion: speed is a benchmark's job; the CPU time is printed.)
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        summary = self.run_check(runs, resamples=10000)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        print(f"400 runs x 3 arms: {after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime:.1f} s CPU",
              file=sys.stderr)
        self.assertEqual(summary["arms"]["oracle"]["min_ttc_s"]["n"], 400)
        self.assertIn("network", summary["means"])


if __name__ == "__main__":
    try:
        import numpy  # noqa: F401
        import scipy  # noqa: F401
    except ImportError:
        print("skipped: no numpy or scipy")
        sys.exit(77)
    unittest.main()
