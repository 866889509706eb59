"""actseq's metrics on numpy arrays equal `actseq eval`'s metrics.json, and Python predictions written by
actseq.write_predictions are scored by `actseq eval` like its own."""
import sys
import unittest

import numpy as np

import actseq
from support import TempFolder, build_dataset, read_json, run_cli

STEP_KEYS = ("pairs", "positives", "mean_ap", "ap_classes", "ap", "ece", "mean_ece")
SEQUENCE_KEYS = ("top1", "top2", "top3", "maneuvers", "per_sequence")


def cli_metrics(folder, dataset, predictions, truth="auto"):
    out = folder / f"eval-{predictions.stem}-{truth}"
    run_cli("eval", "--data", dataset, "--split", "val", "--predictions", predictions, "--truth", truth, "--out", out)
    return read_json(out / "metrics.json")


class MetricsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.temp = TempFolder()
        cls.folder = cls.temp.__enter__()
        cls.dataset = build_dataset(cls.folder, with_truth=True)
        cls.knn = cls.folder / "knn.bin"
        run_cli("baseline", "--baseline", "knn", "--k", "9", "--train", cls.dataset, "--data", cls.dataset,
                "--split", "val", "--out", cls.knn)
        samples = actseq.Dataset(cls.dataset, "val")
        cls.labels = np.stack([samples.sample(i)["labels"] for i in range(len(samples))])
        cls.truth = np.stack([samples.sample(i)["truth"] for i in range(len(samples))])
        cls.hash = samples.content_hash

    @classmethod
    def tearDownClass(cls):
        cls.temp.__exit__(None, None, None)

    def assert_equal_to_cli(self, probabilities, truth, metrics):
        scored = actseq.evaluate(probabilities, truth)
        for key in STEP_KEYS + SEQUENCE_KEYS:
            self.assertEqual(scored[key], metrics[key], key)
        self.assertEqual(actseq.mean_ap(probabilities, truth), metrics["mean_ap"])
        self.assertEqual(actseq.class_ap(probabilities, truth), metrics["ap"])
        self.assertEqual(actseq.ece(probabilities, truth), {**metrics["ece"], "mean": metrics["mean_ece"]})
        top = actseq.top_n_accuracy(probabilities, truth)
        self.assertEqual(top, {key: metrics[key] for key in SEQUENCE_KEYS})

    def test_knn_predictions_score_as_in_actseq_eval(self):
        predictions = actseq.read_predictions(self.knn)
        self.assertEqual(predictions["split"], "val")
        self.assertEqual(predictions["source"], "knn-9")
        self.assertEqual(predictions["dataset_hash"], self.hash)
        np.testing.assert_array_equal(predictions["positions"], np.arange(len(self.labels)))
        probabilities = predictions["probabilities"]
        self.assertEqual(probabilities.shape, (len(self.labels), 30, 5))
        self.assertEqual(probabilities.dtype, np.float32)
        for truth, name in ((self.labels, "auto"), (self.truth, "sumo")):
            with self.subTest(truth=name):
                self.assert_equal_to_cli(probabilities, truth, cli_metrics(self.folder, self.dataset, self.knn, name))

    def test_python_predictions_are_scored_by_actseq_eval(self):
        rng = np.random.default_rng(7)
        logits = rng.normal(size=(len(self.labels), 30, 5)) + 3.0 * np.eye(5)[self.labels]
        probabilities = np.exp(logits) / np.exp(logits).sum(axis=2, keepdims=True)
        path = self.folder / "python-model.bin"
        actseq.write_predictions(path, probabilities, dataset_hash=self.hash, split="val", source="python-model")
        metrics = cli_metrics(self.folder, self.dataset, path)
        self.assertEqual(metrics["source"], "python-model")
        # The file holds float32: the arrays scored in Python are the ones it holds.
        self.assert_equal_to_cli(probabilities.astype(np.float32), self.labels, metrics)
        self.assertGreater(metrics["mean_ap"], 0.5)

    def test_average_precision_is_scikit_learns(self):
        rng = np.random.default_rng(3)
        scores = np.round(rng.random(200), 1)  # many ties: each tied score is one threshold
        positive = rng.random(200) < 0.3
        try:
            from sklearn.metrics import average_precision_score
        except ImportError:
            self.skipTest("scikit-learn is not installed")
        self.assertAlmostEqual(actseq.average_precision(scores, positive), average_precision_score(positive, scores),
                               places=12)
        self.assertIsNone(actseq.average_precision(scores, np.zeros(200, dtype=bool)))

    def test_the_decoder_finds_a_lane_change_after_cruise(self):
        probabilities = np.full((30, 5), 0.05, dtype=np.float32)
        probabilities[:12, 0] = 0.8
        probabilities[12:, 3] = 0.8
        best = actseq.most_likely_sequences(probabilities, count=3)
        self.assertEqual(best[0]["actions"], ["c", "ll"])
        self.assertEqual(best[0]["switch_steps"], [12])
        self.assertAlmostEqual(best[0]["score"], 0.64, places=6)
        self.assertEqual(len(best), 3)

    def test_mismatched_arrays_are_config_errors(self):
        with self.assertRaises(actseq.ConfigError):
            actseq.mean_ap(np.zeros((2, 30, 5)), np.zeros((3, 30), dtype=int))
        with self.assertRaisesRegex(actseq.ConfigError, "label 7 at sample 0, step 1"):
            actseq.mean_ap(np.full((1, 30, 5), 0.2), np.array([[0, 7] + [0] * 28]))

    def test_non_finite_scores_are_config_errors_not_a_hang(self):
        # A NaN score used to spin average_precision's tie loop forever, holding the GIL.
        with self.assertRaisesRegex(actseq.ConfigError, "score 0 is not finite"):
            actseq.average_precision([np.nan, 0.5], [1, 0])
        probabilities = np.full((2, 30, 5), 0.2)
        probabilities[1, 4, 3] = np.nan
        truth = np.zeros((2, 30), dtype=int)
        for metric in (actseq.mean_ap, actseq.class_ap, actseq.ece, actseq.top_n_accuracy, actseq.evaluate):
            with self.assertRaisesRegex(actseq.ConfigError, "sample 1, step 4: class ll is not finite"):
                metric(probabilities, truth)
        with self.assertRaisesRegex(actseq.ConfigError, "sample 0, step 4: class ll is not finite"):
            actseq.most_likely_sequences(probabilities[1])

    def test_positive_must_be_bool_or_zero_one(self):
        self.assertEqual(actseq.average_precision([0.9, 0.1], [1, 0]), 1.0)
        self.assertEqual(actseq.average_precision([0.9, 0.1], [True, False]), 1.0)
        for bad in ([0.7, 1], [256, 0], [-1, 1]):
            with self.assertRaisesRegex(actseq.ConfigError, "not a bool or 0/1"):
                actseq.average_precision([0.9, 0.1], bad)

    def test_write_predictions_refuses_bad_positions(self):
        probabilities = np.full((2, 30, 5), 0.2)
        path = self.folder / "bad-positions.bin"
        for bad in ([0, -1], [0.5, 1], ["a", "b"]):
            with self.assertRaisesRegex(actseq.ConfigError, "positions"):
                actseq.write_predictions(path, probabilities, dataset_hash=self.hash, split="val", source="x",
                                         positions=np.array(bad))
        self.assertFalse(path.exists())
        actseq.write_predictions(path, probabilities, dataset_hash=self.hash, split="val", source="x",
                                 positions=np.array([3.0, 5]))
        self.assertEqual(actseq.read_predictions(path)["positions"].tolist(), [3, 5])


if __name__ == "__main__":
    sys.exit(0 if unittest.main(exit=False, verbosity=2).result.wasSuccessful() else 1)
