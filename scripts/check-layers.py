#!/usr/bin/env python3
"""The layout's rules, checked on the source tree (DESIGN.md "Layout"; run by ctest as test_layout_rules).

- Each module includes only the modules below it: core <- {map, data} <- {labeler, eval, sim, predictor, render}
  <- the orchestration floor (pipeline <- {training, studies, replay}) <- apps; python (the pybind11 module) over
  the floors up to pipeline, without LibTorch or SUMO.
- core includes neither OpenCV nor libpng; eval draws nothing (no OpenCV, no cv::).
- Only predictor_torch's sources include LibTorch; predictor_torch (the trainer's validation) may use eval's metrics,
  which are on its floor and need data only: no cycle.
- No build switch (ACTSEQ_*) inside a command file apps/cmd_*.cpp.
- README.md's layout block (after "The modules, ground floor first") names exactly the module folders.
Prints every breach as FILE:LINE: what, and exits 1 if there is any.
"""
import re
import sys
from pathlib import Path

BELOW = {
    "core": set(),
    "map": {"core"},
    "data": {"core"},
    "labeler": {"core", "map", "data"},
    "eval": {"core", "data"},
    "sim": {"core", "map", "data"},
    "predictor": {"core", "map", "data"},
    "render": {"core", "map", "data"},
    "pipeline": {"core", "map", "data", "labeler", "eval", "predictor", "render"},
}
BELOW["training"] = BELOW["pipeline"] | {"pipeline"}
BELOW["studies"] = BELOW["pipeline"] | {"pipeline", "sim"}
BELOW["replay"] = BELOW["studies"]  # the closed loop: the predictor is passed in, so no LibTorch (training)
# The Python module sits beside apps, over the floors without LibTorch or SUMO (it builds wherever the library does).
BELOW["python"] = BELOW["pipeline"] | {"pipeline"}

root = Path(sys.argv[1] if len(sys.argv) > 1 else Path(__file__).resolve().parent.parent)
problems = []


def sources(folder):
    return sorted(p for p in (root / folder).rglob("*") if p.suffix in (".cpp", ".hpp", ".h"))


torch_cmake = (root / "predictor" / "CMakeLists.txt").read_text()
torch_listed = set(re.findall(r"src/\w+\.cpp", torch_cmake[torch_cmake.find("predictor_torch_sources"):]))
for module, allowed in BELOW.items():
    for path in sources(module):
        text = path.read_text(errors="replace")
        is_torch = module == "predictor" and (re.search(r"#\s*include\s*<torch/", text) is not None
                                              or str(path.relative_to(root / module)) in torch_listed)
        for number, line in enumerate(text.splitlines(), 1):
            where = f"{path.relative_to(root)}:{number}"
            m = re.match(r'\s*#\s*include\s*[<"]actseq/(\w+)/', line)
            if m and m.group(1) == "eval" and is_torch:
                continue
            if m and m.group(1) != module and m.group(1) not in allowed:
                problems.append(f"{where}: {module} includes {m.group(1)}, which is not below it")
            if module == "core" and re.match(r"\s*#\s*include\s*[<\"](opencv2/|png\.h)", line):
                problems.append(f"{where}: core includes OpenCV or libpng")
            if module == "eval" and (re.match(r"\s*#\s*include\s*[<\"]opencv2/", line) or "cv::" in line):
                problems.append(f"{where}: eval draws (OpenCV): pictures belong in render")
            if module != "predictor" and re.match(r"\s*#\s*include\s*[<\"](torch/|ATen/)", line):
                problems.append(f"{where}: LibTorch outside predictor_torch")
core_cmake = (root / "core" / "CMakeLists.txt").read_text()
if re.search(r"OpenCV|PNG", core_cmake):
    problems.append("core/CMakeLists.txt: core links OpenCV or libpng")
for path in sorted((root / "apps").glob("cmd_*.cpp")):
    for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
        if re.match(r"\s*#\s*(if|ifdef|ifndef|elif)\b.*ACTSEQ_", line):
            problems.append(f"{path.relative_to(root)}:{number}: a build switch inside a command file")
readme = root / "README.md"
if readme.exists():
    text = readme.read_text()
    start = text.find("The modules, ground floor first")
    block = text[text.find("```", start) + 3 : text.find("```", text.find("```", start) + 3)] if start >= 0 else ""
    listed = set(re.findall(r"^(\w+)/", block, re.M))
    folders = {p.parent.parent.parent.name for p in root.glob("*/include/actseq/*") if p.name == p.parent.parent.parent.name}
    folders.add("apps")
    if (root / "python").is_dir():  # the pybind11 module: python/src, no include/actseq/python
        folders.add("python")
    for name in sorted(folders - listed):
        problems.append(f"README.md: the layout block does not name the module folder {name}/")
    for name in sorted(listed - folders):
        problems.append(f"README.md: the layout block names {name}/, which is not a module folder")
print("\n".join(problems) if problems else "layout rules: every module includes only what is below it")
sys.exit(1 if problems else 0)
