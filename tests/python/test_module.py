"""actseq imports, documents itself, reads maps as `actseq map info` does, and raises the command line's errors."""
import json
import pydoc
import re
import sys
import unittest

import numpy as np

import actseq
from support import FIXTURES, TempFolder, cli_error_line, run_cli

PIT_MAP = FIXTURES / "cli" / "pruned_argoverse_PIT_90001_vector_map.xml"


class ModuleTest(unittest.TestCase):
    def test_help_lists_every_function_with_a_docstring(self):
        text = pydoc.render_doc(actseq, renderer=pydoc.plaintext)
        for name in ("read_map", "label", "Dataset", "average_precision", "mean_ap", "class_ap", "ece",
                     "top_n_accuracy", "evaluate", "most_likely_sequences", "read_predictions",
                     "write_predictions"):
            self.assertIn(name, text)
            self.assertTrue(getattr(actseq, name).__doc__, name)
        self.assertEqual(actseq.ACTIONS, ("c", "tl", "tr", "ll", "lr"))

    def test_stubs_name_what_the_module_has(self):
        stub = (FIXTURES.parent.parent / "python" / "actseq.pyi").read_text()
        for name in (n for n in dir(actseq) if not n.startswith("_") or n == "__version__"):
            self.assertRegex(stub, re.compile(rf"^(def |class )?{name}\b", re.M), name)


class ReadMapTest(unittest.TestCase):
    def test_summary_is_map_info_json(self):
        lanes = actseq.read_map(str(PIT_MAP))
        _, stdout, _ = run_cli("map", "info", str(PIT_MAP), "--json")
        self.assertEqual(lanes.summary, json.loads(stdout))
        self.assertEqual(lanes.format, "argoverse1")
        self.assertEqual(lanes.city, "PIT")

    def test_lane_arrays_describe_the_graph(self):
        lanes = actseq.read_map(PIT_MAP)  # a pathlib.Path works too
        n = len(lanes)
        self.assertEqual(n, lanes.summary["lanes"])
        self.assertEqual(len(lanes.ids), n)
        for array in (lanes.turn, lanes.width_m, lanes.length_m, lanes.left_neighbour, lanes.right_neighbour):
            self.assertEqual(array.shape, (n,))
        self.assertEqual(lanes.successor_offsets.shape, (n + 1,))
        self.assertEqual(len(lanes.successors), lanes.summary["successor_links"])
        neighbours = (lanes.left_neighbour >= 0).sum() + (lanes.right_neighbour >= 0).sum()
        self.assertEqual(neighbours, lanes.summary["neighbour_links"])
        self.assertEqual((lanes.turn == 1).sum(), lanes.summary["turn_left"])
        self.assertEqual((lanes.turn == 2).sum(), lanes.summary["turn_right"])
        self.assertEqual(lanes.in_intersection.sum(), lanes.summary["intersection_lanes"])
        self.assertAlmostEqual(lanes.length_m.sum(), lanes.summary["total_length_m"], places=6)
        for i in range(n):
            begin, end = lanes.centerline_offsets[i], lanes.centerline_offsets[i + 1]
            np.testing.assert_array_equal(lanes.centerline(i), lanes.centerline_points[begin:end])
            self.assertEqual(lanes.find(lanes.ids[i]), i)
            # A successor starts where its lane ends (Argoverse successors share the end node).
            for j in lanes.successors[lanes.successor_offsets[i]:lanes.successor_offsets[i + 1]]:
                self.assertIn(i, lanes.predecessors[lanes.predecessor_offsets[j]:lanes.predecessor_offsets[j + 1]])
        self.assertIsNone(lanes.find("no such lane"))

    def test_arrays_are_read_only_views(self):
        lanes = actseq.read_map(PIT_MAP)
        line = lanes.centerline(0)
        self.assertFalse(line.flags.writeable)
        self.assertFalse(line.flags.owndata)  # a view of the lane graph's own points
        with self.assertRaises(ValueError):
            lanes.turn[0] = 3
        with self.assertRaises(IndexError):
            lanes.centerline(len(lanes))


class ErrorTest(unittest.TestCase):
    def assert_same_as_cli(self, error, cli_args, kind, exit_code):
        code, message = cli_error_line(*cli_args)
        self.assertIsInstance(error, kind)
        self.assertIsInstance(error, actseq.Error)
        self.assertEqual(error.exit_code, exit_code)
        self.assertEqual(code, exit_code)
        self.assertEqual(str(error), message)

    def test_a_missing_file_is_an_io_error_with_the_cli_message(self):
        with TempFolder() as folder:
            missing = folder / "none.xml"
            with self.assertRaises(actseq.IoError) as caught:
                actseq.read_map(missing)
            self.assertIsInstance(caught.exception, OSError)
            self.assert_same_as_cli(caught.exception, ["map", "info", missing], actseq.IoError, 6)

    def test_a_malformed_map_is_an_input_error_with_the_cli_message(self):
        with TempFolder() as folder:
            broken = folder / "broken.xml"
            broken.write_text("<ArgoverseVectorMap>\n<node id=\"1\" x=\"nan\" y=\"0\"/>\n</ArgoverseVectorMap>\n")
            with self.assertRaises(actseq.InputError) as caught:
                actseq.read_map(broken)
            self.assertIsInstance(caught.exception, ValueError)
            self.assert_same_as_cli(caught.exception, ["map", "info", broken], actseq.InputError, 3)

    def test_a_bad_parameter_is_a_config_error_with_the_cli_message(self):
        scene = FIXTURES / "cli" / "scene_PIT.csv"
        with TempFolder() as folder:
            with self.assertRaises(actseq.ConfigError) as caught:
                actseq.label(PIT_MAP, scene, overrides=["lanes.candidate_radius_m=1000"])
            self.assert_same_as_cli(caught.exception,
                                    ["label", "--map", PIT_MAP, "--tracks", scene, "--out", folder / "l.csv",
                                     "--set", "lanes.candidate_radius_m=1000"], actseq.ConfigError, 2)

    def test_a_malformed_recording_is_an_input_error_with_the_cli_message(self):
        broken = FIXTURES / "cli" / "broken_scene_PIT.csv"
        with TempFolder() as folder:
            with self.assertRaises(actseq.InputError) as caught:
                actseq.label(PIT_MAP, broken)
            self.assert_same_as_cli(caught.exception,
                                    ["label", "--map", PIT_MAP, "--tracks", broken, "--out", folder / "l.csv"],
                                    actseq.InputError, 3)

    def test_every_class_carries_its_exit_code(self):
        codes = {actseq.Error: 1, actseq.ConfigError: 2, actseq.InputError: 3, actseq.MissingIdError: 4,
                 actseq.GeometryError: 5, actseq.IoError: 6, actseq.ExternalError: 7, actseq.InternalError: 10}
        for kind, code in codes.items():
            self.assertEqual(kind.exit_code, code)
            self.assertTrue(issubclass(kind, actseq.Error))
            self.assertEqual(kind.__module__, "actseq")


if __name__ == "__main__":
    sys.exit(0 if unittest.main(exit=False, verbosity=2).result.wasSuccessful() else 1)
