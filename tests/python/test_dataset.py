"""actseq.Dataset: samples of a dataset folder with the C++ rasterizer's bytes, their labels and SUMO truth, pickled
and re-opened."""
import json
import pickle
import subprocess
import sys
import unittest

import numpy as np

import actseq
from support import HELPER, SOURCE, TempFolder, build_dataset, cli_error_line, read_json

CPU_ALL = SOURCE / "configs" / "ablation" / "cpu-all.json"  # 64 px, forward crop, every lane layer
TRAFFIC_LIGHTS = SOURCE / "configs" / "ablation" / "cpu-traffic-lights.json"  # the paper's 7 + traffic light


def cpp_raster(dataset, split, index, shape, config=None):
    with TempFolder() as folder:
        out = folder / "raster.bin"
        subprocess.run([HELPER, "raster", dataset, split, str(index), out] + ([config] if config else []), check=True)
        return np.fromfile(out, dtype=np.float32).reshape(shape)


class DatasetTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.temp = TempFolder()
        cls.dataset = build_dataset(cls.temp.__enter__(), with_truth=True)

    @classmethod
    def tearDownClass(cls):
        cls.temp.__exit__(None, None, None)

    def test_samples_hold_rasters_labels_truth_and_metadata(self):
        manifest = read_json(self.dataset / "manifest.json")
        counts = {split["name"]: split["samples"] for split in manifest["splits"]}
        train = actseq.Dataset(self.dataset)  # split 'train', the paper's raster
        self.assertEqual(len(train), counts["train"])
        self.assertEqual(sorted(train.splits), sorted(counts))
        self.assertEqual(train.shape, (5, 7, 128, 128))
        self.assertEqual(train.channels[:2], ["lanes", "target"])
        item = train[0]
        self.assertEqual(item["raster"].shape, train.shape)
        self.assertEqual(item["raster"].dtype, np.float32)
        self.assertTrue(item["raster"].flags.c_contiguous)
        self.assertEqual(item["labels"].shape, (30,))
        np.testing.assert_array_equal(item["truth"][1:], item["labels"][:-1])  # the helper's truth
        self.assertEqual(item["target_history"].shape, (20, 4))
        self.assertEqual(item["future_positions"].shape, (30, 2))
        self.assertEqual(item["index"], 0)
        self.assertIn("/", item["id"])
        # The target is drawn in its own pixel at t0: the centre of the paper's raster.
        self.assertEqual(item["raster"][4, 1, 64, 64], 1.0)
        self.assertEqual(item["raster"][4, 1].sum(), 1.0)
        self.assertEqual(train[-1]["index"], len(train) - 1)
        with self.assertRaises(IndexError):
            train[len(train)]
        self.assertEqual(len(list(train)), len(train))  # iteration stops at the end
        weights = train.sampling_weights()
        self.assertEqual(weights.shape, (len(train),))
        classes = np.array([train.sample(i)["weight_class"] for i in range(len(train))])
        np.testing.assert_array_equal(weights, np.choose(classes, [1.0, 3.0, 10.0]))

    def test_rasters_are_the_cpp_rasterizers_bytes(self):
        for raster, config in ((None, None), (str(CPU_ALL), CPU_ALL)):
            with self.subTest(raster=raster):
                val = actseq.Dataset(self.dataset, "val", raster=raster)
                for i in (0, len(val) - 1):
                    expected = cpp_raster(self.dataset, "val", i, val.shape, config)
                    self.assertEqual(val[i]["raster"].tobytes(), expected.tobytes())
        spec = actseq.Dataset(self.dataset, "val", raster=str(CPU_ALL)).raster_spec
        self.assertEqual(spec["resolution_px"], 64)
        by_dict = actseq.Dataset(self.dataset, "val", raster=spec)
        self.assertEqual(by_dict.shape, (5, 13, 64, 64))
        self.assertEqual(by_dict[1]["raster"].tobytes(), cpp_raster(self.dataset, "val", 1, by_dict.shape,
                                                                     CPU_ALL).tobytes())

    def test_traffic_light_rasters_are_training_s_bytes(self):
        # Dataset drew without the dataset's signal states while training drew them: the layer must not differ.
        signalled = self.dataset.parent / "dataset-signals"
        if not signalled.exists():
            subprocess.run([HELPER, "with-signals", self.dataset, signalled], check=True)
        val = actseq.Dataset(signalled, "val", raster=str(TRAFFIC_LIGHTS))
        channel = val.channels.index("traffic light")
        for i in (0, len(val) - 1):
            raster = val[i]["raster"]
            self.assertEqual(raster.tobytes(), cpp_raster(signalled, "val", i, val.shape, TRAFFIC_LIGHTS).tobytes())
            self.assertGreater(np.count_nonzero(raster[:, channel] == 1.0), 0)  # every lane red: lit lanes

    def test_rotation_turns_the_scene_around_the_target(self):
        val = actseq.Dataset(self.dataset, "val", raster={"resolution_px": 64})
        turned = val.raster(0, rotation_deg=5.0)
        self.assertFalse(np.array_equal(turned, val.raster(0)))
        self.assertEqual(turned[4, 1, 32, 32], 1.0)

    def test_pickled_dataset_reopens_with_the_same_samples(self):
        val = actseq.Dataset(self.dataset, "val", raster={"resolution_px": 32, "inputs": {"social": False}},
                             rotation_deg=2.0)
        again = pickle.loads(pickle.dumps(val))
        self.assertEqual((len(again), again.split, again.raster_spec, again.rotation_deg),
                         (len(val), val.split, val.raster_spec, val.rotation_deg))
        self.assertEqual(again[3]["raster"].tobytes(), val[3]["raster"].tobytes())
        self.assertEqual(val[3]["raster"][:, 4:7].sum(), 0.0)  # the social layers switched off

    def test_a_torchscript_model_folder_gives_the_raster_its_torchscript_json_describes(self):
        layers = ["lanes", "target", "target vx", "target vy", "others", "others vx", "others vy",
                  "turn left", "turn straight", "turn right"]
        spec = {"name": "mine", "output": "logits",
                "input": {"resolution_px": 24, "extent_m": 40, "forward_offset_m": 5, "inputs": {"map": False},
                          "frames": [0, 4, 9, 14, 19], "layers": layers}}
        with TempFolder() as folder:
            (folder / "torchscript.json").write_text(json.dumps(spec))
            val = actseq.Dataset(self.dataset, "val", raster=folder)
            self.assertEqual((val.shape, val.channels), ((5, 10, 24, 24), layers))
            self.assertEqual((val.raster_spec["extent_m"], val.raster_spec["forward_offset_m"]), (40.0, 5.0))
            self.assertEqual(val.raster_spec["inputs"], {"target": True, "social": True, "map": False})
            self.assertEqual(val.raster_spec["lane_layers"]["turns"], True)
            # The same raster as the dict form of the same fields; the file itself may be named too.
            same = actseq.Dataset(self.dataset, "val", raster=val.raster_spec)
            self.assertEqual(same[0]["raster"].tobytes(), val[0]["raster"].tobytes())
            self.assertEqual(actseq.Dataset(self.dataset, "val", raster=folder / "torchscript.json").raster_spec,
                             val.raster_spec)
            # A folder with both model files is no model folder, and a layer list the rasterizer does not draw is
            # refused naming the file, as `actseq eval --model` refuses them.
            (folder / "config.json").write_text("{}")
            with self.assertRaisesRegex(actseq.InputError, "holds both config.json"):
                actseq.Dataset(self.dataset, "val", raster=folder)
            (folder / "config.json").unlink()
            spec["input"]["layers"] = layers[:8]
            (folder / "torchscript.json").write_text(json.dumps(spec))
            with self.assertRaisesRegex(actseq.InputError, "torchscript.json: input.layers: the rasterizer draws"):
                actseq.Dataset(self.dataset, "val", raster=folder)

    def test_samples_without_truth_say_so_and_still_collate(self):
        with TempFolder() as folder:
            plain = actseq.Dataset(build_dataset(folder), "val").sample(0)
            self.assertFalse(plain["has_truth"])
            np.testing.assert_array_equal(plain["truth"], np.full(30, actseq.NO_ACTION))
            with_truth = actseq.Dataset(self.dataset, "val").sample(0)
            self.assertTrue(with_truth["has_truth"])
            # One key set and shape for both: a batch of the two stacks (as DataLoader's collate does).
            self.assertEqual(plain.keys(), with_truth.keys())
            self.assertEqual(np.stack([plain["truth"], with_truth["truth"]]).shape, (2, 30))

    def test_bad_arguments_are_actseq_errors(self):
        with self.assertRaises(actseq.ConfigError) as caught:
            actseq.Dataset(self.dataset, "test")
        with TempFolder() as folder:  # the message and exit code of the command line's same refusal
            code, message = cli_error_line("raster", "--data", self.dataset, "--sample", 0, "--split", "test",
                                           "--out", folder / "x.png")
        self.assertEqual((caught.exception.exit_code, str(caught.exception)), (code, message))
        with self.assertRaisesRegex(actseq.ConfigError, 'unknown key "resolution"'):
            actseq.Dataset(self.dataset, "val", raster={"resolution": 64})
        with self.assertRaisesRegex(actseq.ConfigError, "resolution_px"):
            actseq.Dataset(self.dataset, "val", raster={"resolution_px": 4})
        # The dict is read as a model config's "raster" object is (one reader), velocity_scale_mps besides.
        with self.assertRaisesRegex(actseq.ConfigError, "^raster.inputs.social: expected true or false$"):
            actseq.Dataset(self.dataset, "val", raster={"inputs": {"social": 1}})
        with self.assertRaisesRegex(actseq.ConfigError, "^raster.resolution_px: expected an integer$"):
            actseq.Dataset(self.dataset, "val", raster={"resolution_px": 32.0})
        with self.assertRaisesRegex(actseq.ConfigError, "^raster.extent_m: a set is not a JSON value"):
            actseq.Dataset(self.dataset, "val", raster={"extent_m": {50}})
        self.assertEqual(actseq.Dataset(self.dataset, "val", raster={"velocity_scale_mps": 5}).raster_spec[
            "velocity_scale_mps"], 5.0)
        with self.assertRaises(actseq.Error):
            actseq.Dataset(self.dataset / "no-such-folder")


if __name__ == "__main__":
    sys.exit(0 if unittest.main(exit=False, verbosity=2).result.wasSuccessful() else 1)
