"""What the Python module's tests share: the built binaries and fixtures (from ctest's environment), running the
command line, and a tiny dataset built by it."""
import json
import os
import subprocess
import tempfile
from pathlib import Path

SOURCE = Path(os.environ.get("ACTSEQ_SOURCE_DIR", Path(__file__).resolve().parents[2]))
FIXTURES = SOURCE / "tests" / "fixtures"
ACTSEQ = os.environ.get("ACTSEQ_BINARY", str(SOURCE / "build" / "release" / "apps" / "actseq"))
HELPER = os.environ.get("ACTSEQ_TEST_HELPER", "")  # tests/python/test_helper.cpp
SUMO_EXPORT = FIXTURES / "dataset_sumo_argoverse"  # 30 windows of a SUMO world in Argoverse layout, with truth


def run_cli(*args, check=True):
    """Runs `actseq ARGS`; returns (exit code, stdout, stderr)."""
    done = subprocess.run([ACTSEQ, *map(str, args)], capture_output=True, text=True)
    if check and done.returncode != 0:
        raise AssertionError(f"actseq {' '.join(map(str, args))} exited {done.returncode}: {done.stderr}")
    return done.returncode, done.stdout, done.stderr


def cli_error_line(*args):
    """The exit code and message of a failing command: stderr's 'actseq: error: <message>' line."""
    code, _, stderr = run_cli(*args, check=False)
    line = stderr.strip().splitlines()[-1]
    prefix = "actseq: error: "
    assert line.startswith(prefix), line
    return code, line[len(prefix):]


def build_dataset(folder, with_truth=False):
    """The SUMO export fixture built as a dataset (train 20, val 10 samples) under `folder`; returns its path. With
    truth: a copy whose samples also carry simulator truth labels (the future labels one step later)."""
    out = Path(folder) / "dataset"
    run_cli("dataset", "build", "--argoverse", SUMO_EXPORT, "--maps", SUMO_EXPORT / "map_files", "--out", out,
            "--chunk", "16")
    if not with_truth:
        return out
    truth = Path(folder) / "dataset-truth"
    subprocess.run([HELPER, "with-truth", out, truth], check=True)
    return truth


class TempFolder:
    def __enter__(self):
        self._dir = tempfile.TemporaryDirectory(prefix="actseq-python-")
        return Path(self._dir.name)

    def __exit__(self, *exc):
        self._dir.cleanup()


def read_json(path):
    return json.loads(Path(path).read_text())
