#!/usr/bin/python3
"""Exports actseq's own network (a model folder of `actseq train`: config.json + weights.pt) to a TorchScript model
folder (predictor/include/actseq/predictor/model_folder.hpp, torchscript_spec.hpp), which `actseq predict`,
`eval --model`, `replay --model` and `calibrate` accept like the original.

    /usr/bin/python3 scripts/export_torchscript.py --model results/models/cpu --out out/cpu-torchscript

The network is rebuilt here in PyTorch from config.json's layer table (the same module names as the C++ ActionNet,
so weights.pt's state dict loads strictly), traced, and checked against the eager module before it is written. The
folder's calibration.json is copied: the exported model gives the same logits, so the same calibration applies.

write_torchscript_folder() is the part any Python model can use (examples/python does): it writes torchscript.pt,
torchscript.json and model.json with the content hashes every actseq reader checks (FNV-1a 64, as model_folder.cpp).
"""

import argparse
import json
import os
import shutil
import sys
import tempfile

import torch
from torch import nn

FUTURE_STEPS = 30
CLASSES = 5  # c, tl, tr, ll, lr
FRAME_STEPS = [0, 4, 9, 14, 19]  # the rasterizer's observed steps (raster.hpp)
PAPER_LAYERS = ["lanes", "target", "target vx", "target vy", "others", "others vx", "others vy"]
LANE_LAYER_GROUPS = [  # raster.hpp's buffer order after the paper's seven, by config.json's lane_layers key
    ("direction", ["lane direction x", "lane direction y"]),
    ("turns", ["turn left", "turn straight", "turn right"]),
    ("lane_change", ["lane change"]),
    ("traffic_lights", ["traffic light"]),
]


def input_layers(raster):
    """The layer names of a frame, in buffer order, for config.json's "raster" object."""
    names = list(PAPER_LAYERS)
    switched_on = raster.get("lane_layers", {})
    for key, group in LANE_LAYER_GROUPS:
        if switched_on.get(key, False):
            names += group
    return names


class ActionNet(nn.Module):
    """actseq's network (predictor/src/action_net.cpp) from a config.json: input [B, 5, C, H, W], logits [B, 30, 5]."""

    def __init__(self, config):
        super().__init__()
        batch_norm = config.get("batch_norm", True)
        in_channels = len(input_layers(config.get("raster", {})))
        self.kinds = []
        self.convs = []  # (conv, norm or None) per layer; registered under the C++ names below
        for i, layer in enumerate(config["layers"]):
            kind = layer["type"]
            self.kinds.append(kind)
            if kind == "maxpool2d":
                self.convs.append((None, None))
                continue
            channels, k, stride = layer["channels"], layer.get("kernel", 3), layer.get("stride", 1)
            if kind == "conv2d":
                conv = nn.Conv2d(in_channels, channels, k, stride=stride, padding=k // 2, bias=not batch_norm)
                norm = nn.BatchNorm2d(channels) if batch_norm else None
            else:
                conv = nn.Conv3d(in_channels, channels, (layer.get("kernel_t", 3), k, k), stride=(1, stride, stride),
                                 padding=(0, k // 2, k // 2), bias=not batch_norm)
                norm = nn.BatchNorm3d(channels) if batch_norm else None
            self.add_module(f"layer{i}", conv)
            if norm is not None:
                self.add_module(f"layer{i}_norm", norm)
            self.convs.append((conv, norm))
            in_channels = channels
        self.hidden = []
        features = self._flat_features(config, in_channels)
        for i, width in enumerate(config.get("hidden", [])):
            linear = nn.Linear(features, width)
            self.add_module(f"hidden{i}", linear)
            self.hidden.append(linear)
            features = width
        self.dropout = nn.Dropout(config.get("dropout", 0.5))
        self.output = nn.Linear(features, FUTURE_STEPS * CLASSES)

    def _flat_features(self, config, channels):
        size = config.get("raster", {}).get("resolution_px", 64)
        time = len(FRAME_STEPS)
        for layer in config["layers"]:
            if layer["type"] == "maxpool2d":
                size //= 2
                continue
            size = (size - 1) // layer.get("stride", 1) + 1
            if layer["type"] == "conv3d":
                time -= layer.get("kernel_t", 3) - 1
        return channels * time * size * size

    def forward(self, x):
        batch = x.size(0)
        for kind, (conv, norm) in zip(self.kinds, self.convs):
            if kind == "conv3d":
                x = conv(x.permute(0, 2, 1, 3, 4))
                if norm is not None:
                    x = norm(x)
                x = torch.relu(x).permute(0, 2, 1, 3, 4)
                continue
            time = x.size(1)
            frames = x.reshape(batch * time, x.size(2), x.size(3), x.size(4))
            if kind == "maxpool2d":
                frames = torch.max_pool2d(frames, 2)
            else:
                frames = conv(frames)
                if norm is not None:
                    frames = norm(frames)
                frames = torch.relu(frames)
            x = frames.reshape(batch, time, frames.size(1), frames.size(2), frames.size(3))
        x = x.reshape(batch, -1)
        for linear in self.hidden:
            x = self.dropout(torch.relu(linear(x)))
        return self.output(x).reshape(batch, FUTURE_STEPS, CLASSES)


def fnv1a64(path):
    """The content hash model.json records: "fnv1a64:" and 16 hex digits of FNV-1a 64 over the file's bytes."""
    state = 0xCBF29CE484222325
    with open(path, "rb") as f:
        for byte in f.read():
            state = ((state ^ byte) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return f"fnv1a64:{state:016x}"


def write_atomically(path, write):
    """Calls write(temporary path), then renames it over `path`: a killed export leaves no half file."""
    directory = os.path.dirname(os.path.abspath(path))
    # A visible name with the target's suffix: torch.jit.save names the archive's records after the file's stem.
    handle, temporary = tempfile.mkstemp(prefix="tmp-", suffix=os.path.splitext(path)[1], dir=directory)
    os.close(handle)
    try:
        write(temporary)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(temporary, 0o666 & ~umask)  # mkstemp's 0600 would make the folder unreadable to others
        os.replace(temporary, path)
    except BaseException:
        os.unlink(temporary)
        raise


def write_torchscript_folder(scripted, spec, out, calibration=None, facts=None):
    """Writes a TorchScript model folder at `out` (created; refused when it holds a model already).

    scripted: a torch.jit.ScriptModule (torch.jit.script or torch.jit.trace) taking [B, 5, layers, H, W] float32 and
    returning [B, 30, 5]; spec: torchscript.json's object (torchscript_spec.hpp); calibration: a calibration.json to
    copy (its probabilities' calibration, fitted for this model's outputs), or None; facts: more fields for model.json.
    """
    os.makedirs(out, exist_ok=True)
    for name in ("config.json", "torchscript.json", "model.json"):
        if os.path.exists(os.path.join(out, name)):
            sys.exit(f"export_torchscript: {out} already holds a model ({name}); choose another --out")
    write_atomically(os.path.join(out, "torchscript.pt"), lambda p: torch.jit.save(scripted, p))
    write_atomically(os.path.join(out, "torchscript.json"),
                     lambda p: open(p, "w").write(json.dumps(spec, indent=2) + "\n"))
    names = ["torchscript.json", "torchscript.pt"]
    if calibration is not None:
        write_atomically(os.path.join(out, "calibration.json"), lambda p: shutil.copyfile(calibration, p))
        names.append("calibration.json")
    record = dict(facts or {})
    record["files"] = {name: fnv1a64(os.path.join(out, name)) for name in names}
    # Last: model.json names a set of files that was complete (model_folder.hpp).
    write_atomically(os.path.join(out, "model.json"),
                     lambda p: open(p, "w").write(json.dumps(record, indent=2) + "\n"))


def spec_of(config, name):
    """torchscript.json for actseq's network of `config`: its raster and its logits."""
    raster = config.get("raster", {})
    return {
        "name": name,
        "input": {
            "resolution_px": raster.get("resolution_px", 64),
            "extent_m": raster.get("extent_m", 50.0),
            "forward_offset_m": raster.get("forward_offset_m", 0.0),
            "inputs": {key: raster.get("inputs", {}).get(key, True) for key in ("target", "social", "map")},
            "frames": FRAME_STEPS,
            "layers": input_layers(raster),
        },
        "output": "logits",
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--model", required=True, help="actseq model folder (config.json, weights.pt, model.json)")
    parser.add_argument("--out", required=True, help="TorchScript model folder to write")
    parser.add_argument("--name", help="what reports call the model (default: config.json's name + '-torchscript')")
    args = parser.parse_args()

    with open(os.path.join(args.model, "config.json")) as f:
        config = json.load(f)
    net = ActionNet(config)
    net.load_state_dict(torch.load(os.path.join(args.model, "weights.pt")), strict=True)
    net.eval()
    spec = spec_of(config, args.name or config.get("name", "unnamed") + "-torchscript")
    resolution = spec["input"]["resolution_px"]
    shape = (len(FRAME_STEPS), len(spec["input"]["layers"]), resolution, resolution)
    generator = torch.Generator().manual_seed(1)
    with torch.no_grad():
        traced = torch.jit.trace(net, torch.rand((2,) + shape, generator=generator))
        check = torch.rand((3,) + shape, generator=generator)  # another batch size: the trace must not fix it
        difference = (traced(check) - net(check)).abs().max().item()
    if difference > 1e-5:
        sys.exit(f"export_torchscript: the traced model differs from the network by {difference:g}")
    calibration = os.path.join(args.model, "calibration.json")
    write_torchscript_folder(traced, spec, args.out,
                             calibration=calibration if os.path.exists(calibration) else None,
                             facts={"exported_from": os.path.abspath(args.model)})
    print(f"export_torchscript: wrote {args.out} ({spec['name']}, input [batch, {', '.join(map(str, shape))}], "
          f"logits [batch, 30, 5]; traced vs eager max difference {difference:.1e})")


if __name__ == "__main__":
    main()
