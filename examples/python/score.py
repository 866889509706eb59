#!/usr/bin/python3
"""Scores a TorchScript model folder on a dataset split in Python: actseq.Dataset draws the rasters the folder's
torchscript.json asks for, the model predicts, actseq.evaluate computes the metrics of `actseq eval` (the same
numbers as `actseq eval --model FOLDER --no-calibration`), and the probabilities are written as an actseq predictions
file that `actseq eval --predictions` reads.

    /usr/bin/python3 examples/python/score.py --data out/example/dataset --model out/example/model \
        --predictions out/example/python-test.bin
"""

import argparse
import json
import os

import torch

import actseq
from train import predict


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--data", required=True, help="dataset folder (actseq dataset build)")
    parser.add_argument("--model", required=True, help="TorchScript model folder (train.py, export_torchscript.py)")
    parser.add_argument("--split", default="test")
    parser.add_argument("--predictions", help="also write the probabilities here (actseq eval --predictions)")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()

    torch.set_num_threads(1)
    samples = actseq.Dataset(args.data, args.split, raster=args.model)  # the raster of torchscript.json
    model = torch.jit.load(os.path.join(args.model, "torchscript.pt"))
    model.eval()
    probabilities, labels = predict(model, samples, workers=args.workers)
    metrics = actseq.evaluate(probabilities, labels)
    with open(os.path.join(args.model, "torchscript.json")) as f:
        name = json.load(f)["name"]
    print(f"score.py: {name} on {args.split} ({len(samples)} samples): mAP {metrics['mean_ap']!r}, "
          f"top-1 {metrics['top1']!r}")
    if args.predictions:
        actseq.write_predictions(args.predictions, probabilities, dataset_hash=samples.content_hash,
                                 split=args.split, source=f"python:{name}")
        print(f"score.py: wrote {args.predictions}")


if __name__ == "__main__":
    main()
