"""cmake --install into a temporary prefix: the binaries side by side in <prefix>/bin (the light `actseq` hands heavy
commands to the installed actseq-torch / actseq-sim / actseq-replay beside it), the module and its stubs in the site
folder, importable from there with PYTHONPATH=<prefix>/<site folder> and nothing of the build tree."""
import os
import subprocess
import sys
import unittest
from pathlib import Path

from support import FIXTURES, TempFolder

BUILD = os.environ["ACTSEQ_BUILD_DIR"]
CMAKE = os.environ.get("CMAKE_COMMAND", "cmake")
SITE = os.environ["ACTSEQ_PYTHON_INSTALL_DIR"]  # relative to the prefix
MAP = FIXTURES / "cli" / "pruned_argoverse_PIT_90001_vector_map.xml"


class InstallTest(unittest.TestCase):
    def test_installed_module_imports_and_installed_binaries_run(self):
        with TempFolder() as prefix:
            done = subprocess.run([CMAKE, "--install", BUILD, "--prefix", str(prefix)], capture_output=True,
                                  text=True)
            self.assertEqual(done.returncode, 0, done.stdout + done.stderr)
            site = prefix / SITE
            modules = list(site.glob("actseq.*.so"))
            self.assertEqual(len(modules), 1, sorted(p.name for p in site.iterdir()))
            self.assertTrue((site / "actseq.pyi").is_file())

            # A fresh interpreter that knows only the installed folder (the build tree's module is not on its path).
            environment = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
            environment["PYTHONPATH"] = str(site)
            code = ("import actseq, sys; lanes = actseq.read_map(sys.argv[1]); "
                    "print(actseq.__file__); print(len(lanes), lanes.format)")
            imported = subprocess.run([sys.executable, "-c", code, str(MAP)], capture_output=True, text=True,
                                      env=environment, cwd=prefix)
            self.assertEqual(imported.returncode, 0, imported.stderr)
            module_file, lanes = imported.stdout.splitlines()
            self.assertEqual(Path(module_file), modules[0])
            self.assertTrue(lanes.endswith(" argoverse1") and int(lanes.split()[0]) > 0, lanes)

            binaries = prefix / "bin"
            shown = subprocess.run([binaries / "actseq", "map", "info", str(MAP)], capture_output=True, text=True)
            self.assertEqual(shown.returncode, 0, shown.stderr)
            self.assertRegex(shown.stdout, rf"(?m)^lanes: +{lanes.split()[0]}$")
            # Each heavy binary installed beside it takes its commands over (handover.cpp finds it in <prefix>/bin).
            for heavy, command in (("actseq-torch", ["train"]), ("actseq-sim", ["sim", "run"]),
                                   ("actseq-replay", ["replay"])):
                if not (Path(BUILD) / "apps" / heavy).exists():
                    continue
                self.assertTrue((binaries / heavy).is_file(), heavy)
                helped = subprocess.run([binaries / "actseq", *command, "--help"], capture_output=True, text=True)
                self.assertEqual(helped.returncode, 0, f"{heavy}: {helped.stderr}")
                self.assertIn("Usage: ", helped.stdout)


if __name__ == "__main__":
    sys.exit(0 if unittest.main(exit=False, verbosity=2).result.wasSuccessful() else 1)
