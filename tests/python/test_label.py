"""actseq.label gives what `actseq label` writes (labels CSV and summary), from a CSV path and from numpy columns."""
import csv
import json
import sys
import unittest

import numpy as np

import actseq
from support import FIXTURES, TempFolder, run_cli

# (map, tracks, --set overrides): Argoverse 1 with a focal car, the AV and another car; an Argoverse 2 crop whose
# tracks leave the map (labelled part with a map cut) or drive off it in the middle (not labelable).
CASES = [
    (FIXTURES / "cli" / "pruned_argoverse_PIT_90001_vector_map.xml", FIXTURES / "cli" / "scene_PIT.csv", []),
] + [
    (FIXTURES / "labeler_map_cut" / "log_map_archive_map-cut____TST_city_5.json",
     FIXTURES / "labeler_map_cut" / name, ["track.label_on_map_part=true"])
    for name in ("leaves_the_map.csv", "drives_onto_the_map.csv", "off_the_map_in_the_middle.csv")
]


def cli_labels(folder, map_path, tracks, overrides):
    out, summary = folder / "labels.csv", folder / "summary.jsonl"
    args = ["label", "--map", map_path, "--tracks", tracks, "--agents", "all", "--out", out, "--summary", summary]
    for assignment in overrides:
        args += ["--set", assignment]
    run_cli(*args)
    rows = list(csv.DictReader(out.open()))
    return rows, [json.loads(line) for line in summary.read_text().splitlines()]


def columns_of(tracks_csv):
    rows = list(csv.DictReader(open(tracks_csv)))
    return {"track_id": [r["TRACK_ID"] for r in rows], "t": np.array([float(r["TIMESTAMP"]) for r in rows]),
            "x": np.array([float(r["X"]) for r in rows]), "y": np.array([float(r["Y"]) for r in rows]),
            "object_type": [r["OBJECT_TYPE"] for r in rows]}


class LabelTest(unittest.TestCase):
    def assert_same_as_cli(self, labelled, rows, summary):
        self.assertEqual(len(labelled), len(summary))
        steps = [(track, i) for track in labelled for i in range(len(track["t"]))]
        self.assertEqual(len(steps), len(rows))
        for (track, i), row in zip(steps, rows):
            self.assertEqual(track["track_id"], row["TRACK_ID"])
            self.assertEqual(track["t"][i], float(row["TIMESTAMP"]))
            for key in ("x", "y", "vx", "vy"):  # the CSV's 3 decimals
                self.assertLessEqual(abs(track[key][i] - float(row[key.upper()])), 0.0005 + 1e-9)
            self.assertLessEqual(abs(track["confidence"][i] - float(row["CONFIDENCE"])), 0.0005 + 1e-9)
            self.assertEqual(track["lane_id"][i], row["LANE_ID"])
            action = track["action"][i]
            self.assertEqual(actseq.ACTIONS[action] if action >= 0 else "", row["ACTION"])
        for track, line in zip(labelled, summary):
            self.assertEqual(track["track_id"], line["track_id"])
            self.assertEqual(track["labelable"], line["labelable"])
            self.assertEqual(track["reason_detail"], line["reason"])
            self.assertEqual(track["ordered"], line["ordered"])
            self.assertEqual(len(track["t"]), line["steps"])
            self.assertEqual(track["map_cut"], line.get("map_cut"))

    def test_labels_equal_the_cli_from_a_csv_and_from_columns(self):
        kinds = set()
        for map_path, tracks, overrides in CASES:
            with self.subTest(tracks=tracks.name), TempFolder() as folder:
                rows, summary = cli_labels(folder, map_path, tracks, overrides)
                from_csv = actseq.label(str(map_path), tracks, agents="all", overrides=overrides)
                self.assert_same_as_cli(from_csv, rows, summary)
                lanes = actseq.read_map(map_path)
                from_columns = actseq.label(lanes, columns_of(tracks), agents="all", overrides=overrides)
                self.assert_same_as_cli(from_columns, rows, summary)
                for track in from_csv:
                    kinds.add("cut" if track["map_cut"] else track["reason"] or "labelled")
                    lane = track["lane"]
                    ids = [lanes.ids[i] if i >= 0 else "" for i in lane]
                    self.assertEqual(ids, track["lane_id"])
        # The cases cover labelled tracks and tracks not labelable (their reason category named).
        self.assertLessEqual({"labelled", "off the map"}, kinds)

    def test_focal_agent_by_default_and_parameters_from_a_dict(self):
        map_path, tracks, _ = CASES[0]
        focal = actseq.label(map_path, tracks)
        self.assertEqual([t["object_type"] for t in focal], ["AGENT"])
        self.assertEqual(focal[0]["action"].dtype, np.int8)
        # A config dict as actseq label --config reads it: the same labels as the defaults it repeats.
        same = actseq.label(map_path, tracks, config={"lanes": {"candidate_radius_m": 5.0}})
        np.testing.assert_array_equal(same[0]["action"], focal[0]["action"])
        with self.assertRaises(actseq.ConfigError):
            actseq.label(map_path, tracks, config={"lanes": {"no_such_key": 1}})

    def test_bad_columns_are_refused_by_row(self):
        map_path, tracks, _ = CASES[0]
        columns = columns_of(tracks)
        columns["t"][3] = np.nan
        with self.assertRaisesRegex(actseq.InputError, "row 3: track '.*': a non-finite"):
            actseq.label(map_path, columns, agents="all")
        columns = columns_of(tracks)
        columns["object_type"][0] = "CAR"
        with self.assertRaisesRegex(actseq.InputError, "row 0: object_type 'CAR'"):
            actseq.label(map_path, columns, agents="all")
        with self.assertRaisesRegex(actseq.ConfigError, "'x' is missing"):
            actseq.label(map_path, {"track_id": [1], "t": [0.0], "y": [0.0]})
        for name in ("x", "y", "track_id", "object_type"):  # a 2-d column is a ConfigError, not an internal one
            columns = columns_of(tracks)
            columns[name] = np.asarray(columns[name]).reshape(-1, 1)
            with self.assertRaisesRegex(actseq.ConfigError, "tracks: .*" if name != "object_type" else "object_type"):
                actseq.label(map_path, columns, agents="all")
        for threads in (1025, 100000):
            with self.assertRaisesRegex(actseq.ConfigError, "threads"):
                actseq.label(map_path, tracks, threads=threads)
        without_agent = columns_of(tracks)
        without_agent.pop("object_type")
        with self.assertRaises(actseq.InputError):  # focal needs an AGENT track
            actseq.label(map_path, without_agent)


if __name__ == "__main__":
    sys.exit(0 if unittest.main(exit=False, verbosity=2).result.wasSuccessful() else 1)
