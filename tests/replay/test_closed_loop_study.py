#!/usr/bin/python3
"""scripts/closed_loop_study.py through real replays (tiny: 25-40 s of scenarios/closed_loop_merge.json): a study
killed half-way and resumed (by `run-task` and `run`) gives the same summary.json, byte for byte, as one run straight
through, and the kill ends every replay it started; a second runner is refused while one holds the study's lock; an
arm whose model is the TorchScript export of the network's model folder (scripts/export_torchscript.py) drives the ego
exactly as the network does (issue #22); spec mistakes are one line naming the field. Needs ACTSEQ_BINARY (the actseq
CLI with actseq-replay beside it) and results/models/cpu."""
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
import unittest
from pathlib import Path

SOURCE = Path(os.environ.get("ACTSEQ_SOURCE_DIR", Path(__file__).resolve().parents[2]))
RUNNER = SOURCE / "scripts/closed_loop_study.py"
ACTSEQ = os.environ.get("ACTSEQ_BINARY", "")
MODEL = "results/models/cpu"


def spec(name, arms, seeds, duration_s, **extra):
    return {"name": name, "scenarios": [{"file": "scenarios/closed_loop_merge.json", "egos": ["f0.0"],
                                         "duration_s": duration_s}],
            "seeds": seeds, "model": MODEL, "replay_options": ["--every", "3"], "arms": arms, "resamples": 2000,
            **extra}


TINY_ARMS = [{"name": "default", "policy": "default"},
             {"name": "oracle", "policy": "oracle", "options": ["--look-behind", "15"]},
             {"name": "network", "policy": "prediction", "options": ["--every", "2", "--cut-in-threshold", "0.25"]}]


def runner(*args, **kwargs):
    return subprocess.run([sys.executable, str(RUNNER), *map(str, args), "--actseq", ACTSEQ], capture_output=True,
                          text=True, **kwargs)


def replays_of(folder):
    """Live processes whose command line names the study folder (its replays and run-task children)."""
    found = []
    for proc in Path("/proc").iterdir():
        if proc.name.isdigit():
            try:
                if str(folder) in (proc / "cmdline").read_bytes().decode(errors="replace"):
                    found.append(int(proc.name))
            except OSError:
                pass
    return found


@unittest.skipUnless(ACTSEQ and Path(ACTSEQ).is_file(), "needs ACTSEQ_BINARY")
class ClosedLoopStudy(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = Path(self.tmp.name)

    def tearDown(self):
        self.tmp.cleanup()

    def write_spec(self, name, content):
        path = self.dir / f"{name}.json"
        path.write_text(json.dumps(content))
        return path

    def test_a_killed_study_resumes_to_the_same_summary(self):
        spec_path = self.write_spec("tiny", spec("tiny", TINY_ARMS, [101, 103], 20))
        straight, resumed = self.dir / "straight", self.dir / "resumed"
        done = runner("run", spec_path, "--out", straight, "--jobs", "2")
        self.assertEqual(done.returncode, 0, done.stderr)

        study = subprocess.Popen([sys.executable, str(RUNNER), "run", str(spec_path), "--out", str(resumed),
                                  "--jobs", "2", "--actseq", ACTSEQ], stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + 60
        while len(list(resumed.glob("runs/*/*/task.json"))) < 1 and time.monotonic() < deadline:
            time.sleep(0.1)
        second = runner("run", spec_path, "--out", resumed)
        self.assertEqual(second.returncode, 1)
        self.assertIn("holds its lock", second.stderr)
        study.send_signal(signal.SIGTERM)
        _, err = study.communicate(timeout=30)
        self.assertEqual(study.returncode, 128 + signal.SIGTERM, err)
        self.assertIn("rerun the same command to resume", err)
        self.assertEqual(replays_of(resumed), [])  # the runner ended its children
        listed = runner("list", spec_path, "--out", resumed).stdout.splitlines()[1:]
        self.assertIn("no", [row.split("\t")[4] for row in listed])  # the kill left work to do
        self.assertFalse((resumed / "summary.json").exists())

        # a Slurm array task alone: the last task (an oracle's or the network's), its reference first when missing
        last = len(listed) - 1
        alone = runner("run-task", spec_path, last, "--out", resumed)
        self.assertEqual(alone.returncode, 0, alone.stderr)
        again = runner("run", spec_path, "--out", resumed, "--jobs", "2")
        self.assertEqual(again.returncode, 0, again.stderr)
        self.assertEqual((resumed / "summary.json").read_bytes(), (straight / "summary.json").read_bytes())
        summary = json.loads((straight / "summary.json").read_text())
        self.assertEqual(summary["primary_metric"], "hard_braking_events")
        self.assertEqual(summary["runs"], 2)
        self.assertEqual(set(summary["means"]), {"default", "oracle", "network"})
        self.assertIn("passes", summary["oracle_check"])
        self.assertTrue((straight / "report.md").read_text().startswith("# Closed-loop study `tiny`"))
        self.assertTrue((straight / "figures/arm_means.png").stat().st_size > 0)
        # finished work is kept: a rerun runs nothing and leaves the summary as it was
        rerun = runner("run", spec_path, "--out", straight)
        self.assertIn("0 to run", rerun.stderr)

    def test_a_torchscript_export_drives_the_ego_as_the_network_does(self):
        exported = self.dir / "cpu-torchscript"
        export = subprocess.run(["/usr/bin/python3", str(SOURCE / "scripts/export_torchscript.py"), "--model",
                                 str(SOURCE / MODEL), "--out", str(exported)], capture_output=True, text=True)
        self.assertEqual(export.returncode, 0, export.stderr)
        options = ["--every", "0.5", "--cut-in-threshold", "0.25", "--look-behind", "15", "--geometric-adjacency"]
        arms = [{"name": "default", "policy": "default"},
                {"name": "network", "policy": "prediction", "options": options},
                {"name": "torchscript", "policy": "prediction", "options": options, "model": str(exported)}]
        spec_path = self.write_spec("ts", spec("ts", arms, [101], 40))
        out = self.dir / "ts"
        done = runner("run", spec_path, "--out", out, "--jobs", "2")
        self.assertEqual(done.returncode, 0, done.stderr)
        run = out / "runs/closed_loop_merge-s101-f0.0"
        network, scripted = (json.loads((run / arm / "ego.json").read_text()) for arm in ("network", "torchscript"))
        self.assertGreater(network["metrics"]["interventions"], 0)  # the predictions decided something
        self.assertEqual(network["metrics"], scripted["metrics"])
        self.assertEqual(network["interventions"], scripted["interventions"])
        maps = [json.loads((run / arm / "metrics.json").read_text()) for arm in ("network", "torchscript")]
        self.assertEqual(maps[0]["counts"], maps[1]["counts"])
        summary = json.loads((out / "summary.json").read_text())
        self.assertEqual(summary["means"]["network"], summary["means"]["torchscript"])

    def test_the_task_list(self):
        # references first; an oracle reads its own run's reference; policies cross every arm but the reference; an
        # arm's options win over the spec's replay_options
        content = spec("list", TINY_ARMS, [7, 9], 10,
                       policies=[{"name": "a", "options": ["--target-time-gap", "1.0"]}, {"name": "b", "options": []}])
        done = runner("list", self.write_spec("list", content), "--out", self.dir / "list", "--commands")
        self.assertEqual(done.returncode, 0, done.stderr)
        rows = [row.split("\t") for row in done.stdout.splitlines()[1:]]
        self.assertEqual(len(rows), 2 * (1 + 2 * 2))
        names = [r[1] for r in rows]
        self.assertEqual(names[:2], ["closed_loop_merge-s7-f0.0/default", "closed_loop_merge-s9-f0.0/default"])
        self.assertIn("closed_loop_merge-s9-f0.0/oracle.a", names)
        self.assertNotIn("closed_loop_merge-s9-f0.0/default.a", names)
        oracle = rows[names.index("closed_loop_merge-s9-f0.0/oracle.b")]
        self.assertEqual((oracle[2], oracle[3], oracle[4]), ("1", "1", "no"))  # stage 1, reference task 1, not done
        self.assertIn("--oracle-reference " + str(self.dir / "list/runs/closed_loop_merge-s9-f0.0/default/lane_changes.csv"),
                      oracle[5])
        self.assertIn("--oracle-seed 9", oracle[5])
        network = rows[names.index("closed_loop_merge-s7-f0.0/network.a")][5]
        self.assertIn("--target-time-gap 1.0", network)
        self.assertIn("--every 2", network)
        self.assertNotIn("--every 3", network)
        count = runner("list", self.write_spec("list", content), "--count")
        self.assertEqual(count.stdout.strip(), "10")

    def test_spec_mistakes_are_one_line(self):
        cases = {
            "unknown field(s) arm": {**spec("bad", TINY_ARMS, [1], 10), "arm": []},
            "--seed is set by the runner": spec("bad", [TINY_ARMS[0], {"name": "x", "options": ["--seed", "2"]}],
                                                [1], 10),
            "must be listed, with policy default": spec("bad", TINY_ARMS[1:], [1], 10),
            "no file scenarios/none.json": {**spec("bad", TINY_ARMS, [1], 10),
                                            "scenarios": [{"file": "scenarios/none.json", "egos": ["a"]}]},
            "a seed is listed twice": spec("bad", TINY_ARMS, [1, 1], 10),
        }
        for message, content in cases.items():
            done = runner("list", self.write_spec("bad", content))
            self.assertEqual(done.returncode, 2, message)
            self.assertIn(message, done.stderr)
            self.assertEqual(len(done.stderr.strip().splitlines()), 1, done.stderr)


class ReportArithmetic(unittest.TestCase):
    """The sweep placement and issue #21's target on hand-made numbers (no replays)."""

    def setUp(self):
        sys.path.insert(0, str(SOURCE / "scripts"))
        import closed_loop_report

        self.report = closed_loop_report
        self.spec = {"primary_metric": "hard_braking_events", "reference_arm": "default", "oracle_arm": "oracle",
                     "better": {}}
        self.arms = {"default": {"policy": "default"}, "oracle": {"policy": "oracle"},
                     "late-1": {"policy": "oracle", "sweep": {"axis": "delay", "value": 1}},
                     "late-2": {"policy": "oracle", "sweep": {"axis": "delay", "value": 2}},
                     "net": {"policy": "prediction", "place_on_sweep": True}}

    def summary(self, differences, travel=1.0):
        row = lambda d: {"mean_difference": d, "bootstrap_95": [d - 0.3, d + 0.3], "p_sign_flip": 0.5}  # noqa: E731
        arms = {arm: {"hard_braking_events": row(d)} for arm, d in differences.items()}
        arms["net"]["travel_time_s"] = {"mean_difference": travel, "reference_mean": 100.0}
        return {"primary_better": "lower", "arms": arms}

    def runs(self, interventions, unnecessary):
        values = {"interventions": interventions, "unnecessary_interventions": unnecessary}
        return {"r0": {"arms": {"net": {"values": values}}}}

    def test_the_network_is_placed_where_the_sweep_crosses_its_level(self):
        self.assertEqual(self.report.interpolate_crossing([(0, -1.0), (1, -0.5), (2, 0.0)], -0.75), 0.5)
        self.assertIsNone(self.report.interpolate_crossing([(0, -1.0), (1, -0.5)], 0.2))
        sweep = self.report.sweeps(self.spec, self.arms, self.summary(
            {"oracle": -1.0, "late-1": -0.6, "late-2": -0.2, "net": -0.4}))["delay"]
        self.assertEqual([p["arm"] for p in sweep["points"]], ["oracle", "late-1", "late-2"])
        self.assertAlmostEqual(sweep["placed"]["net"]["equivalent_degradation"], 1.5)
        self.assertTrue(sweep["worsens_monotonically"])
        # a 2 s late oracle better than a 1 s late one: not a curve that gets worse as the oracle degrades
        sweep = self.report.sweeps(self.spec, self.arms, self.summary(
            {"oracle": -1.0, "late-1": -0.6, "late-2": -0.8, "net": -0.4}))["delay"]
        self.assertFalse(sweep["worsens_monotonically"])

    def test_the_target_needs_half_the_gap_little_cost_and_few_needless_openings(self):
        summary = self.summary({"oracle": -1.0, "late-1": -0.6, "late-2": -0.2, "net": -0.6})
        met = self.report.targets(self.spec, self.arms, summary, self.runs(4, 1))["net"]
        self.assertAlmostEqual(met["gap_closed_share"], 0.6)
        self.assertAlmostEqual(met["travel_time_cost_share"], 0.01)
        self.assertTrue(met["primary_interval_excludes_0"])
        self.assertTrue(met["meets_target"])
        self.assertFalse(self.report.targets(self.spec, self.arms, summary, self.runs(4, 2))["net"]["meets_target"])
        costly = self.summary({"oracle": -1.0, "late-1": -0.6, "late-2": -0.2, "net": -0.6}, travel=3.0)
        self.assertFalse(self.report.targets(self.spec, self.arms, costly, self.runs(4, 1))["net"]["meets_target"])
        small = self.summary({"oracle": -1.0, "late-1": -0.6, "late-2": -0.2, "net": -0.4})
        self.assertFalse(self.report.targets(self.spec, self.arms, small, self.runs(4, 1))["net"]["meets_target"])


if __name__ == "__main__":
    try:
        import matplotlib  # noqa: F401
        import numpy  # noqa: F401
        import scipy  # noqa: F401
    except ImportError:
        print("skipped: no numpy, scipy or matplotlib")
        sys.exit(77)
    unittest.main()
