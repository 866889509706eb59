"""examples/python's walk-through at its tiny size (walkthrough.sh --tiny): a SUMO dataset built, a PyTorch model
trained on actseq.Dataset and exported as a TorchScript folder, scored by `actseq eval --model` and in Python, run in
`actseq replay --model`. Fails when a step fails; checks that each step's outputs are there and sane. Registered only
where SUMO, LibTorch and Python's torch are (tests/python/CMakeLists.txt)."""
import csv
import math
import os
import re
import subprocess
import sys
import unittest

import actseq
from support import ACTSEQ, SOURCE, TempFolder, read_json

WALKTHROUGH = SOURCE / "examples" / "python" / "walkthrough.sh"


class ExampleTest(unittest.TestCase):
    def test_the_tiny_walkthrough_trains_exports_scores_and_replays_a_python_model(self):
        with TempFolder() as folder:
            out = folder / "example"
            done = subprocess.run([str(WALKTHROUGH), "--tiny", str(out)], capture_output=True, text=True,
                                  env=dict(os.environ, ACTSEQ=ACTSEQ, PYTHON=sys.executable))
            print(done.stdout)
            self.assertEqual(done.returncode, 0, done.stderr)

            # The folder: the TorchScript model, its input as the Dataset it was trained on draws it, model.json.
            model = out / "model"
            self.assertEqual(sorted(p.name for p in model.iterdir()),
                             ["model.json", "torchscript.json", "torchscript.pt"])
            spec = read_json(model / "torchscript.json")
            test = actseq.Dataset(out / "dataset", "test", raster=model)
            self.assertEqual(spec["input"]["layers"], test.channels)
            self.assertEqual(test.shape, (5, 7, 32, 32))

            # actseq eval --model scored every test sample; the Python scoring of the same model gives its numbers.
            metrics = read_json(out / "eval" / "metrics.json")
            self.assertEqual(metrics["source"], "model:example-smallnet")
            self.assertEqual((metrics["split"], metrics["samples"]), ("test", len(test)))
            for key in ("mean_ap", "top1", "top2", "top3"):
                self.assertTrue(0 < metrics[key] <= 1, (key, metrics[key]))
            python = read_json(out / "eval-python" / "metrics.json")
            self.assertEqual(python["source"], "python:example-smallnet")
            self.assertEqual(python["samples"], metrics["samples"])
            self.assertAlmostEqual(python["mean_ap"], metrics["mean_ap"], places=5)
            self.assertAlmostEqual(python["top1"], metrics["top1"], places=9)
            printed = re.search(r"score\.py: example-smallnet on test \(\d+ samples\): mAP (\S+),", done.stdout)
            self.assertIsNotNone(printed, done.stdout)
            self.assertAlmostEqual(float(printed.group(1)), python["mean_ap"], places=9)

            # actseq replay --model: predictions made online, scored against SUMO's truth, written row by row.
            replay = read_json(out / "replay" / "metrics.json")
            self.assertEqual(replay["model_name"], "example-smallnet")
            predictions = replay["counts"]["predictions"]
            self.assertGreater(predictions, 0)
            self.assertTrue(0 < replay["sumo_truth"]["mean_ap"] <= 1, replay["sumo_truth"]["mean_ap"])
            with open(out / "replay" / "predictions.csv", newline="") as f:
                rows = list(csv.DictReader(f))
            self.assertEqual(len(rows), predictions)
            for row in rows:
                for step in range(1, 31):
                    values = [float(row[f"{c}{step}"]) for c in actseq.ACTIONS]
                    self.assertTrue(all(math.isfinite(v) and 0 <= v <= 1 for v in values), row)
                    self.assertAlmostEqual(sum(values), 1, delta=0.003)  # five values written to 3 decimals
            self.assertTrue((out / "replay" / "report.md").is_file())


if __name__ == "__main__":
    sys.exit(0 if unittest.main(exit=False, verbosity=2).result.wasSuccessful() else 1)
