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

    def summary(self, differences, travel=1.0, oracle_passes=True):
        row = lambda d: {"mean_difference": d, "bootstrap_95": [d - 0.3, d + 0.3], "p_sign_flip": 0.5}  # noqa: E731
        arms = {arm: {"hard_braking_events": row(d)} for arm, d in differences.items()}
        for arm in arms:
            if arm.startswith("net"):
                arms[arm]["travel_time_s"] = {"mean_difference": travel, "reference_mean": 100.0}
        return {"primary_better": "lower", "arms": arms, "oracle_checks": {"": {"passes": oracle_passes}}}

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

    def test_no_share_of_the_gap_where_the_oracle_check_fails(self):
        # review F3: a share of a non-significant gap is noise; the target said "yes" on a failed check
        summary = self.summary({"oracle": -1.0, "late-1": -0.6, "late-2": -0.2, "net": -0.6}, oracle_passes=False)
        met = self.report.targets(self.spec, self.arms, summary, self.runs(4, 1))["net"]
        self.assertIsNone(met["gap_closed_share"])
        self.assertFalse(met["oracle_check_passes"])
        self.assertFalse(met["meets_target"])

    def test_no_placement_on_a_curve_that_does_not_worsen_and_none_beyond_the_oracle(self):
        # review F4: the first crossing of a non-monotone curve was reported as the network's equivalent degradation
        sweep = self.report.sweeps(self.spec, self.arms, self.summary(
            {"oracle": -0.33, "late-1": -1.5, "late-2": 0.0, "net": -0.2}))["delay"]
        self.assertFalse(sweep["worsens_monotonically"])
        self.assertIsNone(sweep["placed"]["net"]["equivalent_degradation"])
        self.assertIn("does not get worse", sweep["placed"]["net"]["where"])
        better = self.report.sweeps(self.spec, self.arms, self.summary(
            {"oracle": -0.5, "late-1": -0.3, "late-2": 0.0, "net": -0.8}))["delay"]
        self.assertEqual(better["placed"]["net"]["where"], "better than the undegraded oracle")

    def test_each_decision_has_its_own_oracle_check_and_sweep(self):
        # review F1: with "policies" no arm was named oracle_arm, so the check failed, and sweeps mixed the policies
        arms = {"default": {"policy": "default", "_decision": ""}}
        for decision in ("a", "b"):
            arms.update({f"oracle.{decision}": {"policy": "oracle", "_decision": decision},
                         f"late-1.{decision}": {"policy": "oracle", "_decision": decision,
                                                "sweep": {"axis": "delay", "value": 1}},
                         f"net.{decision}": {"policy": "prediction", "_decision": decision, "place_on_sweep": True}})
        summary = self.summary({"oracle.a": -1.0, "late-1.a": -0.5, "net.a": -0.75,
                                "oracle.b": -0.2, "late-1.b": 0.4, "net.b": 0.1})
        sweeps = self.report.sweeps(self.spec, arms, summary)
        self.assertEqual(sorted(sweeps), ["delay [a]", "delay [b]"])
        self.assertEqual([p["arm"] for p in sweeps["delay [a]"]["points"]], ["oracle.a", "late-1.a"])
        self.assertAlmostEqual(sweeps["delay [a]"]["placed"]["net.a"]["equivalent_degradation"], 0.5)
        self.assertEqual(list(sweeps["delay [b]"]["placed"]), ["net.b"])
        self.assertAlmostEqual(sweeps["delay [b]"]["placed"]["net.b"]["equivalent_degradation"], 0.5)
        summary["oracle_checks"] = {"a": {"passes": True}, "b": {"passes": False}}
        met = self.report.targets(self.spec, arms, summary, {"r0": {"arms": {
            "net.a": {"values": {"interventions": 4, "unnecessary_interventions": 1}},
            "net.b": {"values": {"interventions": 4, "unnecessary_interventions": 1}}}}})
        self.assertEqual(met["net.a"]["oracle_arm"], "oracle.a")
        self.assertAlmostEqual(met["net.a"]["gap_closed_share"], 0.75)
        self.assertIsNone(met["net.b"]["gap_closed_share"])
        checks = self.report.oracle_checks(self.spec, arms, {"arms": {
            "oracle.a": {"hard_braking_events": {"mean_difference": -1.0, "p_sign_flip": 0.001, "n": 40,
                                                 "clusters": 40}}}})
        self.assertEqual(sorted(checks), ["a", "b"])  # review F12: the reference's "" is no decision of the study
        self.assertTrue(checks["a"]["passes"])
        self.assertEqual(checks["a"]["arm"], "oracle.a")
        self.assertFalse(checks["b"]["passes"])
        self.assertIn("oracle.b", checks["b"]["why"])


class RunnerWithoutReplays(unittest.TestCase):
    """The runner's bookkeeping on a scenario folder of its own (no replay runs): what a task's key covers, the task
    table a Slurm array's indices are checked against, the staging folders a killed replay leaves."""

    def setUp(self):
        sys.path.insert(0, str(SOURCE / "scripts"))
        import closed_loop_study

        self.runner = closed_loop_study
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = Path(self.tmp.name)
        (self.dir / "networks").mkdir()
        (self.dir / "networks/road.edg.xml").write_text("<edges/>\n")
        (self.dir / "networks/road.nod.xml").write_text("<nodes/>\n")
        scenario = {"name": "tiny", "network": {"plain": {"nodes": "networks/road.nod.xml",
                                                           "edges": "networks/road.edg.xml"}}, "seed": 1}
        (self.dir / "tiny.json").write_text(json.dumps(scenario))
        (self.dir / "knn").mkdir()
        (self.dir / "knn/manifest.json").write_text("{}\n")
        self.spec_path = self.dir / "spec.json"
        self.write_spec([{"name": "default", "policy": "default"},
                         {"name": "knn", "policy": "prediction", "options": ["--knn-data", str(self.dir / "knn")]}])

    def tearDown(self):
        self.tmp.cleanup()

    def write_spec(self, arms):
        self.spec_path.write_text(json.dumps({"name": "bookkeeping", "model": None, "arms": arms, "seeds": [1, 2],
                                              "scenarios": [{"file": str(self.dir / "tiny.json"), "egos": ["e"]}]}))

    def study(self):
        return self.runner.Study(self.runner.load_spec(self.spec_path), self.dir / "study", sys.executable)

    def test_a_task_key_covers_the_scenarios_files_and_option_files(self):
        # review F2 / F10: an edited network or k-NN dataset was silently reused
        key = lambda: self.study().key(self.study().tasks[2])[0]  # noqa: E731 (the knn arm of seed 1)
        first = key()
        (self.dir / "networks/road.edg.xml").write_text("<edges><edge id='a'/></edges>\n")
        second = key()
        self.assertNotEqual(first, second)
        (self.dir / "knn/manifest.json").write_text('{"content_hash": "x"}\n')
        self.assertNotEqual(second, key())
        self.assertIn("sumo version", self.study().inputs(self.study().tasks[0]))

    def test_run_task_refuses_indices_of_an_edited_spec(self):
        # review F9: an arm added between `sbatch --array` and the array's start shifted every index silently
        listed = subprocess.run([sys.executable, str(RUNNER), "list", str(self.spec_path), "--out",
                                 str(self.dir / "study"), "--actseq", sys.executable, "--count"],
                                capture_output=True, text=True)
        self.assertEqual(listed.returncode, 0, listed.stderr)
        self.assertEqual(json.loads((self.dir / "study/tasks.json").read_text())["tasks"][0], "tiny-s1-e/default")
        self.write_spec([{"name": "default", "policy": "default"}, {"name": "cruise", "policy": "prediction"},
                         {"name": "knn", "policy": "prediction", "options": ["--knn-data", str(self.dir / "knn")]}])
        done = subprocess.run([sys.executable, str(RUNNER), "run-task", str(self.spec_path), "3", "--out",
                               str(self.dir / "study"), "--actseq", sys.executable], capture_output=True, text=True)
        self.assertEqual(done.returncode, 2)
        self.assertIn("changed since `list`", done.stderr)
        self.assertFalse((self.dir / "study/runs").exists())
        # review F13: a plain `list` (to look at the DONE column) keeps the queued array's table and says so
        relisted = subprocess.run([sys.executable, str(RUNNER), "list", str(self.spec_path), "--out",
                                   str(self.dir / "study"), "--actseq", sys.executable], capture_output=True, text=True)
        self.assertEqual(relisted.returncode, 0, relisted.stderr)
        self.assertIn("--write-table", relisted.stderr)
        self.assertEqual(len(json.loads((self.dir / "study/tasks.json").read_text())["tasks"]), 4)
        subprocess.run([sys.executable, str(RUNNER), "list", str(self.spec_path), "--out", str(self.dir / "study"),
                        "--actseq", sys.executable, "--write-table"], capture_output=True, text=True, check=True)
        self.assertEqual(len(json.loads((self.dir / "study/tasks.json").read_text())["tasks"]), 6)

    def test_only_a_killed_replays_staging_folders_are_removed(self):
        # review F7: a killed replay's <arm>.tmp.<pid>.<...> folder was left behind for ever
        folder = self.dir / "study/runs/r/default"
        folder.parent.mkdir(parents=True)
        (folder.parent / "default.tmp.4242.1.0.abcd").mkdir()
        (folder.parent / "default.tmp.notes").mkdir()  # not a replay's staging name
        (folder.parent / "default-old.tmp.4242.1.0.abcd").mkdir()  # another arm's name
        self.runner.remove_killed_staging(folder)
        self.assertEqual(sorted(p.name for p in folder.parent.iterdir()),
                         ["default-old.tmp.4242.1.0.abcd", "default.tmp.notes"])

    def test_a_primary_metric_needs_a_direction(self):
        # review F15: a metric closed_loop_check.py does not know has no "better" way, so the check could never pass
        content = json.loads(self.spec_path.read_text())
        for primary, better, refused in (("time_below_1s_gap_after_cut_in_s", {}, False), ("new_metric", {}, True),
                                         ("new_metric", {"new_metric": "lower"}, False)):
            self.spec_path.write_text(json.dumps({**content, "primary_metric": primary, "better": better}))
            if refused:
                with self.assertRaises(self.runner.SpecError) as raised:
                    self.study()
                self.assertIn("has no direction", str(raised.exception))
            else:
                self.study()

    def test_spec_mistakes_of_the_review(self):
        for arms, message in (
                ([{"name": "default", "policy": "default"}, {"name": "n", "options": ["--model", "x"]}],
                 "not --model"),
                ([{"name": "default", "policy": "default"}, {"name": "o", "policy": "oracle", "oracle": False}],
                 "does not go with policy oracle"),
                ([{"name": "default", "policy": "default"}, {"name": "p", "policy": "prediction", "oracle": True}],
                 "does not go with policy prediction")):
            self.write_spec(arms)
            with self.assertRaises(self.runner.SpecError) as raised:
                self.study()
            self.assertIn(message, str(raised.exception))


if __name__ == "__main__":
    try:
        import matplotlib  # noqa: F401
        import numpy  # noqa: F401
        import scipy  # noqa: F401
    except ImportError:
        print("skipped: no numpy, scipy or matplotlib")
        sys.exit(77)
    unittest.main()
