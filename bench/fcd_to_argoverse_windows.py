#!/usr/bin/env python3
"""SUMO --fcd-output XML -> Argoverse 1 forecasting CSVs, one per non-overlapping window of N steps.

Each window holds every vehicle seen in it (at least 2 samples), positions moved from SUMO's front bumper to
the vehicle centre (half the length back along the heading; SUMO angle: 0 = north, clockwise) plus Gaussian
noise. The first vehicle present in all steps of a window is its AGENT, the rest OTHERS. Streams the XML.
"""
import argparse
import math
import os
import random
import xml.etree.ElementTree as ET


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("fcd")
    ap.add_argument("out_dir")
    ap.add_argument("--window-steps", type=int, default=50)
    ap.add_argument("--noise", type=float, default=0.3, help="position noise sigma (m)")
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--vehicle-length", type=float, default=5.0, help="SUMO's default passenger car length (m)")
    args = ap.parse_args()
    rng = random.Random(args.seed)
    os.makedirs(args.out_dir, exist_ok=True)

    window, steps_in_window, written = {}, [], 0

    def flush():
        nonlocal window, steps_in_window, written
        if len(steps_in_window) == args.window_steps and window:
            agent = next((v for v, rows in window.items() if len(rows) == args.window_steps), None)
            rows = []
            for vid, samples in window.items():
                if len(samples) < 2:
                    continue
                kind = "AGENT" if vid == agent else "OTHERS"
                for t, x, y in samples:
                    rows.append((t, vid, kind, x, y))
            rows.sort(key=lambda r: r[0])  # by timestamp; stable: vehicles keep their order
            path = os.path.join(args.out_dir, f"window_{written:05d}.csv")
            with open(path + ".tmp", "w") as f:
                f.write("TIMESTAMP,TRACK_ID,OBJECT_TYPE,X,Y,CITY_NAME\n")
                for t, vid, kind, x, y in rows:
                    f.write(f"{t:.1f},{vid},{kind},{x:.3f},{y:.3f},SUMO\n")
            os.replace(path + ".tmp", path)
            written += 1
        window, steps_in_window = {}, []

    for _, elem in ET.iterparse(args.fcd, events=("end",)):
        if elem.tag != "timestep":
            continue
        t = float(elem.get("time"))
        steps_in_window.append(t)
        for v in elem.iter("vehicle"):
            heading = math.radians(90.0 - float(v.get("angle")))
            half = 0.5 * args.vehicle_length
            x = float(v.get("x")) - half * math.cos(heading) + rng.gauss(0.0, args.noise)
            y = float(v.get("y")) - half * math.sin(heading) + rng.gauss(0.0, args.noise)
            window.setdefault(v.get("id"), []).append((t, x, y))
        elem.clear()
        if len(steps_in_window) == args.window_steps:
            flush()
    print(f"{written} windows")


if __name__ == "__main__":
    main()
