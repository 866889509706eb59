#!/usr/bin/python3
"""Trains a small PyTorch model on an actseq dataset through the Python module (actseq.Dataset in a DataLoader) and
exports it as a TorchScript model folder that `actseq eval --model`, `actseq predict` and `actseq replay --model`
accept (README.md in this folder walks through it).

    /usr/bin/python3 examples/python/train.py --data out/example/dataset --out out/example/model

The model is yours to change: anything torch.jit.script can compile that maps the rasters [batch, 5 frames, layers,
H, W] to logits [batch, 30 future steps, 5 classes]. The folder records what it reads in torchscript.json (written
from the Dataset's own raster, so the two cannot disagree), and actseq draws the same rasters for it.
"""

import argparse
import os
import sys
import time

import torch
from torch import nn
from torch.utils.data import DataLoader, WeightedRandomSampler

import actseq

# scripts/export_torchscript.py writes the folder (torchscript.pt, torchscript.json, model.json with its hashes).
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
from export_torchscript import FRAME_STEPS, write_torchscript_folder  # noqa: E402


class SmallNet(nn.Module):
    """The five frames stacked as channels, two strided convolutions, a linear head: [B, 5, C, H, W] -> [B, 30, 5]."""

    def __init__(self, layers: int):
        super().__init__()
        self.features = nn.Sequential(
            nn.Conv2d(len(FRAME_STEPS) * layers, 16, 5, stride=2, padding=2), nn.ReLU(),
            nn.Conv2d(16, 32, 3, stride=2, padding=1), nn.ReLU(),
            nn.AdaptiveAvgPool2d(4))
        self.head = nn.Linear(32 * 4 * 4, 30 * len(actseq.ACTIONS))

    def forward(self, rasters: torch.Tensor) -> torch.Tensor:
        batch = rasters.size(0)
        x = self.features(rasters.reshape(batch, -1, rasters.size(3), rasters.size(4)))
        return self.head(x.reshape(batch, -1)).reshape(batch, 30, 5)


def predict(model, dataset: actseq.Dataset, batch_size: int = 64, workers: int = 0):
    """Softmax probabilities float32 [samples, 30, 5] and the automatic labels int64 [samples, 30] of every sample,
    in the dataset's order (what actseq eval scores)."""
    probabilities, labels = [], []
    with torch.no_grad():
        for batch in DataLoader(dataset, batch_size=batch_size, num_workers=workers):
            probabilities.append(torch.softmax(model(batch["raster"]), -1))
            labels.append(batch["labels"])
    return torch.cat(probabilities).numpy(), torch.cat(labels).numpy()


def torchscript_spec(dataset: actseq.Dataset, name: str) -> dict:
    """torchscript.json's object for a model that reads this Dataset's rasters and gives logits."""
    raster = dataset.raster_spec
    return {
        "name": name,
        "input": {
            "resolution_px": raster["resolution_px"],
            "extent_m": raster["extent_m"],
            "forward_offset_m": raster["forward_offset_m"],
            "inputs": raster["inputs"],
            "frames": FRAME_STEPS,
            "layers": dataset.channels,
        },
        "output": "logits",
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--data", required=True, help="dataset folder (actseq dataset build)")
    parser.add_argument("--out", required=True, help="TorchScript model folder to write")
    parser.add_argument("--resolution", type=int, default=32, help="raster pixels per side (default 32, over 50 m)")
    parser.add_argument("--epochs", type=int, default=5)
    parser.add_argument("--epoch-samples", type=int, default=2000, help="samples drawn per epoch (weighted)")
    parser.add_argument("--batch-size", type=int, default=32)
    parser.add_argument("--workers", type=int, default=2, help="DataLoader worker processes drawing rasters")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--name", default="example-smallnet", help="what actseq's reports call the model")
    args = parser.parse_args()

    torch.manual_seed(args.seed)
    torch.set_num_threads(1)  # the DataLoader's workers draw rasters on the other cores
    train = actseq.Dataset(args.data, "train", raster={"resolution_px": args.resolution})
    val = actseq.Dataset(args.data, "val", raster=train.raster_spec)
    print(f"train.py: {train}")
    # The paper's weighted sampling (x3 a turn, x10 a lane change in the horizon), a fixed number per epoch.
    sampler = WeightedRandomSampler(train.sampling_weights(), num_samples=args.epoch_samples,
                                    generator=torch.Generator().manual_seed(args.seed))
    loader = DataLoader(train, batch_size=args.batch_size, sampler=sampler, num_workers=args.workers)
    frames, layers, resolution, _ = train.shape
    model = SmallNet(layers)
    optimizer = torch.optim.Adam(model.parameters(), lr=1e-3)
    loss_of = nn.CrossEntropyLoss(ignore_index=actseq.NO_ACTION)  # per future step; a step without a label is skipped
    for epoch in range(args.epochs):
        model.train()
        started, total, batches = time.monotonic(), 0.0, 0
        for batch in loader:
            logits = model(batch["raster"])
            loss = loss_of(logits.reshape(-1, 5), batch["labels"].reshape(-1))
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            total, batches = total + loss.item(), batches + 1
        model.eval()
        mean_ap = actseq.evaluate(*predict(model, val, workers=args.workers))["mean_ap"]  # actseq eval's metric
        print(f"train.py: epoch {epoch + 1}/{args.epochs}: loss {total / max(batches, 1):.3f}, val mAP "
              f"{'none' if mean_ap is None else f'{mean_ap:.3f}'} ({time.monotonic() - started:.1f} s)")

    write_torchscript_folder(torch.jit.script(model), torchscript_spec(train, args.name), args.out,
                             facts={"trained_by": "examples/python/train.py", "dataset": args.data,
                                    "dataset_content_hash": f"{train.content_hash:016x}"})
    print(f"train.py: wrote {args.out} (torchscript.pt, torchscript.json: input [batch, {frames}, {layers}, "
          f"{resolution}, {resolution}], logits [batch, 30, 5])")


if __name__ == "__main__":
    main()
