"""actseq.Dataset in torch.utils.data.DataLoader with 2 worker processes (and a spawned one): every sample once, the
same bytes as read in this process. Exits 77 (skipped) where torch is not installed."""
import sys
import unittest

try:
    import torch
    from torch.utils.data import DataLoader
except ImportError:
    print("torch is not installed: skipped")
    sys.exit(77)

import contextlib
import io
import os
import re

import numpy as np

import actseq
from support import SOURCE, TempFolder, build_dataset, read_json, run_cli


class DataLoaderTest(unittest.TestCase):
    def test_two_workers_deliver_every_sample_as_read_here(self):
        with TempFolder() as folder:
            samples = actseq.Dataset(build_dataset(folder), "train", raster={"resolution_px": 32})
            loader = DataLoader(samples, batch_size=4, shuffle=False, num_workers=2)
            seen = []
            for batch in loader:
                self.assertEqual(batch["raster"].dtype, torch.float32)
                self.assertEqual(tuple(batch["raster"].shape[1:]), samples.shape)
                self.assertEqual(batch["labels"].dtype, torch.int64)
                for row, index in enumerate(batch["index"].tolist()):
                    expected = samples[index]
                    self.assertEqual(batch["raster"][row].numpy().tobytes(), expected["raster"].tobytes())
                    np.testing.assert_array_equal(batch["labels"][row].numpy(), expected["labels"])
                    self.assertEqual(batch["id"][row], expected["id"])
                    seen.append(index)
            self.assertEqual(sorted(seen), list(range(len(samples))))
            # A spawned worker gets the Dataset pickled (a forked one inherits it): its pickling is exercised.
            spawned = next(iter(DataLoader(samples, batch_size=len(samples), num_workers=1,
                                           multiprocessing_context="spawn")))
            for row, index in enumerate(spawned["index"].tolist()):
                self.assertEqual(spawned["raster"][row].numpy().tobytes(), samples[index]["raster"].tobytes())
            # A training loop's sampler: the paper's weights.
            sampler = torch.utils.data.WeightedRandomSampler(samples.sampling_weights(), num_samples=8)
            drawn = next(iter(DataLoader(samples, batch_size=8, sampler=sampler, num_workers=2)))
            self.assertEqual(tuple(drawn["raster"].shape), (8, *samples.shape))


class ReadmeTest(unittest.TestCase):
    def test_the_readme_example_runs_and_its_predictions_are_scored(self):
        readme = (SOURCE / "README.md").read_text()
        section = readme[readme.index("## Python"):]
        example = re.search(r"```python\n(.*?)```", section, re.S).group(1)
        with TempFolder() as folder:
            dataset = build_dataset(folder)
            example = example.replace("out/dataset-fixture", str(dataset))
            example = example.replace("out/my-model.bin", str(folder / "my-model.bin"))
            printed = io.StringIO()
            cwd = os.getcwd()
            os.chdir(SOURCE)
            try:
                with contextlib.redirect_stdout(printed):
                    exec(compile(example, "README.md", "exec"), {})
            finally:
                os.chdir(cwd)
            self.assertIn("torch.Size([8, 5, 7, 64, 64]) torch.Size([8, 30])", printed.getvalue())
            run_cli("eval", "--data", dataset, "--split", "val", "--predictions", folder / "my-model.bin", "--out",
                    folder / "eval")
            metrics = read_json(folder / "eval" / "metrics.json")
            self.assertEqual(metrics["source"], "my-model")
            self.assertIn(repr(metrics["mean_ap"]), printed.getvalue())


if __name__ == "__main__":
    torch.set_num_threads(1)
    sys.exit(0 if unittest.main(exit=False, verbosity=2).result.wasSuccessful() else 1)
