#!/usr/bin/env python3
"""CLI-level fuzz of actseq option values (issue #13): runs every command with random and hostile option values
from a seeded generator for SECONDS and checks the promises of `actseq --help`:
  - the exit code is in the table (0-8; 10 = internal error and a crash signal are findings; a run past the
    per-run timeout is counted, not a finding),
  - a failing run prints exactly one "actseq: error: ..." line, as the last stderr line, with no control byte,
  - no file outside the scratch folder changes (the repository's fixtures and scenarios, /dev/null).
Usage: scripts/fuzz_cli.py SECONDS [SEED] [ACTSEQ_BINARY]; findings go to build/fuzz/cli_findings.txt."""
import hashlib, os, random, shutil, signal, stat, subprocess, sys, tempfile, time, collections

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SECONDS = float(sys.argv[1]) if len(sys.argv) > 1 else 120
SEED = int(sys.argv[2]) if len(sys.argv) > 2 else 1
BINARY = os.path.abspath(sys.argv[3]) if len(sys.argv) > 3 else os.path.join(REPO, "build/release/apps/actseq")
RUN_TIMEOUT_S = 20
TABLE = {0, 1, 2, 3, 4, 5, 6, 7, 8}

rng = random.Random(SEED)
scratch = tempfile.mkdtemp(prefix="actseq_cli_fuzz_")
fix = os.path.join(REPO, "tests/fixtures/cli")
MAP = os.path.join(scratch, "pruned_argoverse_PIT_90001_vector_map.xml")
CSV = os.path.join(scratch, "scene.csv")
SCEN = os.path.join(scratch, "intersection4.json")
shutil.copy(os.path.join(fix, "pruned_argoverse_PIT_90001_vector_map.xml"), MAP)
shutil.copy(os.path.join(fix, "scene_PIT.csv"), CSV)
shutil.copy(os.path.join(REPO, "scenarios/intersection4.json"), SCEN)
for heavy in ("actseq-sim", "actseq-torch", "actseq-replay"):  # actseq hands sim / train / predict to these, found beside itself
    if os.path.exists(os.path.join(os.path.dirname(BINARY), heavy)):
        shutil.copy(os.path.join(os.path.dirname(BINARY), heavy), os.path.join(scratch, heavy))
BINARY = shutil.copy(BINARY, os.path.join(scratch, "actseq"))  # a rebuild meanwhile cannot pull it away
shutil.copytree(os.path.join(REPO, "scenarios/networks"), os.path.join(scratch, "networks"), dirs_exist_ok=True)
AV_ROOT = os.path.join(scratch, "av"); os.makedirs(os.path.join(AV_ROOT, "train/data"))
shutil.copy(CSV, os.path.join(AV_ROOT, "train/data/1.csv"))
MAPS = os.path.join(scratch, "maps"); os.makedirs(MAPS); shutil.copy(MAP, MAPS)
DS = os.path.join(scratch, "ds")
subprocess.run([BINARY, "dataset", "build", "--argoverse", AV_ROOT, "--maps", MAPS, "--out", DS, "--quiet"],
               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=120)

MODEL = os.path.join(scratch, "model")  # a trained model folder for predict, eval --model and replay
shutil.copytree(os.path.join(REPO, "results/models/cpu"), MODEL)
TINY = os.path.join(scratch, "tiny.json")  # a model config that trains in about a second
with open(TINY, "w") as f:
    f.write('{"name": "tiny", "raster": {"resolution_px": 16, "extent_m": 50}, "layers": [{"type": "conv2d", '
            '"channels": 4, "kernel": 3, "stride": 2}], "hidden": [8], "training": {"batch_size": 4, '
            '"epochs": 1, "epoch_samples": 8, "loader_workers": 1}}')
MERGE = os.path.join(scratch, "merge.json")
shutil.copy(os.path.join(REPO, "scenarios/closed_loop_merge.json"), MERGE)

def out(name):  # a fresh output path inside the scratch folder
    return os.path.join(scratch, "work", f"{name}{rng.randrange(1000)}")

def hostile():
    return rng.choice([
        "-1", "0", "1", "2", "65537", "4294967295", "4294967296", "18446744073709551615", "18446744073709551616",
        "1e308", "-1e308", "1e-308", "nan", "inf", "-inf", "0x10", "1.5", "", " ", "1,1", "1,,2", ",", "3,2,1,0",
        "\x1b[2J\x1b[31mred", "bell\a", "cr\rlf\n", "a\nactseq: error: forged", "%s%n%x", "ünï©ødé", "\xff",
        "x" * rng.choice([100, 5000, 100000]), "../" * 30 + "etc", "/dev/null", MAP, CSV, DS, scratch,
        "lanes.candidate_radius_m=1e308", "smoother.measurement_sigma_m=-1", "track.min_samples=99999999999",
        "lanes.use_heading=maybe", "nosuch.key=1", "=", "focal", "all", "--help", "-", "--"])

def number(lo, hi):
    return rng.choice([str(rng.randint(lo, hi)), str(rng.uniform(lo, hi)), hostile()])

def maybe(option, value):
    return [option, value] if rng.random() < 0.6 else []

# Each generator returns an argument list; values are hostile or plausible at random.
COMMANDS = {
    "label": lambda: ["label", "--map", rng.choice([MAP, hostile()]), "--tracks", rng.choice([CSV, CSV, hostile()]),
                      "--out", rng.choice([out("labels.csv"), hostile(), MAP, CSV])]
                     + maybe("--agents", rng.choice(["focal", "all", hostile()]))
                     + maybe("--threads", number(0, 4)) + maybe("--set", hostile())
                     + maybe("--summary", rng.choice([out("s.jsonl"), hostile()]))
                     + maybe("--plot", rng.choice([out("plots"), hostile()])),
    "map info": lambda: ["map", "info", rng.choice([MAP, hostile()])] + (["--json"] if rng.random() < 0.5 else []),
    "map render": lambda: ["map", "render", rng.choice([MAP, MAP, hostile()]), "--out",
                           rng.choice([out("m.png"), hostile()])]
                          + maybe("--max-side", number(100, 3000)) + maybe("--px-per-m", number(0, 5))
                          + maybe("--bbox", rng.choice(["2500,1150,2650,1300", hostile()])),
    "tracks info": lambda: ["tracks", "info", rng.choice([CSV, hostile()])],
    "dataset stats": lambda: ["dataset", "stats", rng.choice([DS, hostile()])] + maybe("--out", rng.choice([out("st"), hostile()])),
    "dataset check": lambda: ["dataset", "check", rng.choice([DS, hostile()]), "--golden",
                              rng.choice([out("g.json"), hostile(), os.path.join(DS, "manifest.json")])]
                             + (["--write"] if rng.random() < 0.7 else []),
    "dataset build": lambda: ["dataset", "build", "--argoverse", rng.choice([AV_ROOT, hostile()]), "--maps",
                              rng.choice([MAPS, hostile()]), "--out", rng.choice([out("ds"), hostile(), AV_ROOT]),
                              "--quiet"] + maybe("--chunk", number(1, 5)) + maybe("--threads", number(0, 4))
                             + maybe("--radius", number(0, 100)) + maybe("--set", hostile()),
    "sim run": lambda: ["sim", "run", "--quiet", "--scenario", rng.choice([SCEN, SCEN, hostile()]), "--out",
                        rng.choice([out("run"), hostile(), scratch])]
                       + ["--duration", rng.choice(["1", "2", hostile()])] + maybe("--seed", number(0, 9))
                       + maybe("--noise", number(0, 2)) + maybe("--drop", number(0, 1)),
    "sim check-labeler": lambda: ["sim", "check-labeler", "--scenario", rng.choice([SCEN, hostile()]), "--out",
                                  rng.choice([out("chk"), hostile()]), "--duration", rng.choice(["2", hostile()])]
                                 + maybe("--seeds", rng.choice(["1", "1,1", "1,2", hostile()]))
                                 + maybe("--jobs", number(1, 2)) + maybe("--noise", number(0, 1))
                                 + maybe("--stride", number(1, 50)) + maybe("--failure-pictures", number(0, 3)),
    "sim export-argoverse": lambda: ["sim", "export-argoverse", "--quiet", "--scenario", rng.choice([SCEN, hostile()]),
                                     "--out", rng.choice([out("exp"), hostile(), scratch]), "--duration",
                                     rng.choice(["6", hostile()])]
                                    + maybe("--seeds", rng.choice(["1", "1,1", hostile()]))
                                    + maybe("--val-seeds", rng.choice(["1", "2", hostile()]))
                                    + maybe("--max-files-per-run", number(0, 3)),
    "train": lambda: ["train", "--data", rng.choice([DS, DS, hostile()]), "--config", rng.choice([TINY, TINY, hostile()]),
                      "--out", rng.choice([out("model"), out("model"), hostile(), DS, MODEL])]
                     + maybe("--epochs", number(1, 2)) + maybe("--epoch-samples", number(1, 16))
                     + maybe("--threads", number(0, 4)) + maybe("--seed", number(0, 9))
                     + maybe("--labels", rng.choice(["auto", "sumo", hostile()]))
                     + maybe("--train-every", number(0, 3)) + maybe("--exclude-maps", hostile())
                     + maybe("--max-minutes", number(0, 1)) + (["--resume"] if rng.random() < 0.3 else []),
    "predict": lambda: ["predict", "--model", rng.choice([MODEL, MODEL, hostile(), DS]), "--data",
                        rng.choice([DS, DS, hostile()]), "--out", rng.choice([out("p.bin"), hostile(), MODEL])]
                       + maybe("--split", rng.choice(["train", "test", hostile()])) + maybe("--threads", number(0, 4))
                       + (["--no-calibration"] if rng.random() < 0.3 else []),
    "eval": lambda: ["eval", "--data", rng.choice([DS, DS, hostile()]), "--out", rng.choice([out("ev"), hostile(), DS])]
                    + rng.choice([["--model", rng.choice([MODEL, hostile()])], ["--baseline", rng.choice(
                        ["knn", "random", "map", hostile()]), "--train", rng.choice([DS, hostile()])],
                                  ["--predictions", hostile()], []])
                    + maybe("--split", rng.choice(["train", hostile()])) + maybe("--k", number(0, 5))
                    + maybe("--truth", rng.choice(["auto", "sumo", hostile()]))
                    + maybe("--ordered-truth", rng.choice([CSV, hostile()])) + maybe("--maps", hostile())
                    + maybe("--sequence-actions", number(1, 4)) + maybe("--bootstrap", number(0, 50))
                    + maybe("--threads", number(0, 4)),
    "replay": lambda: ["replay", "--quiet", "--no-video", "--scenario", rng.choice([MERGE, MERGE, hostile()]),
                       "--model", rng.choice([MODEL, MODEL, hostile()]), "--ego", rng.choice(["auto", "none", hostile()]),
                       "--out", rng.choice([out("rp"), hostile(), MODEL]), "--duration", rng.choice(["2", hostile()])]
                      + maybe("--radius", number(0, 100)) + maybe("--every", number(0, 2))
                      + maybe("--seed", number(0, 9)) + maybe("--threads", number(0, 4))
                      + maybe("--ego-policy", rng.choice(["default", "prediction", "oracle", hostile()]))
                      + maybe("--cut-in-threshold", number(0, 1)) + maybe("--oracle-miss", number(0, 2))
                      + maybe("--oracle-reference", rng.choice([CSV, hostile()])),
}

def snapshot():
    """Size, mtime and kind of every file under the repository's fixtures and scenarios, and /dev/null."""
    h = hashlib.sha256()
    for root in ("tests/fixtures", "scenarios"):
        for d, _, files in sorted(os.walk(os.path.join(REPO, root))):
            for f in sorted(files):
                st = os.lstat(os.path.join(d, f))
                h.update(f"{d}/{f}:{st.st_size}:{st.st_mtime_ns}:{stat.S_IFMT(st.st_mode)}\n".encode())
    st = os.lstat("/dev/null")
    h.update(f"/dev/null:{stat.S_ISCHR(st.st_mode)}:{st.st_rdev}".encode())
    return h.hexdigest()

def check(args, proc):
    problems = []
    code = proc.returncode
    if code < 0: problems.append(f"killed by signal {-code}")
    elif code not in TABLE: problems.append(f"exit code {code} not in the table")
    lines = proc.stderr.decode("utf-8", "replace").splitlines()
    errors = [l for l in lines if l.startswith("actseq: error:") or l.startswith("actseq: internal error:")]
    if code > 0:
        if len(errors) != 1 or not lines or lines[-1] != errors[0]:
            problems.append(f"{len(errors)} error lines (want exactly one, last)")
        if any(ord(c) < 0x20 and c != "\t" for l in errors for c in l) or b"\x1b" in proc.stderr or b"\r" in proc.stderr:
            problems.append("control byte in stderr")
    elif code == 0 and errors:
        problems.append("error line with exit 0")
    return problems

os.makedirs(os.path.join(scratch, "work"), exist_ok=True)
findings_path = os.path.join(REPO, "build/fuzz/cli_findings.txt"); os.makedirs(os.path.dirname(findings_path), exist_ok=True)
before = snapshot()
runs = collections.Counter(); codes = collections.Counter(); timeouts = 0; findings = []
start = time.time()
while time.time() - start < SECONDS:
    name = rng.choice(list(COMMANDS))
    args = [a.replace("\0", "") for a in COMMANDS[name]()]
    child = subprocess.Popen([BINARY] + args, cwd=os.path.join(scratch, "work"), stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, start_new_session=True)
    try:
        stdout, stderr = child.communicate(timeout=RUN_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        os.killpg(child.pid, signal.SIGKILL)  # the command and the SUMO children in its session
        child.communicate()
        timeouts += 1; runs[name] += 1
        continue
    proc = subprocess.CompletedProcess(args, child.returncode, stdout, stderr)
    runs[name] += 1; codes[proc.returncode] += 1
    for p in check(args, proc):
        findings.append(f"{name}: {p}: {[a[:200] for a in args]!r}: {proc.stderr[-400:]!r}")
    if snapshot() != before:
        findings.append(f"{name}: a file outside the scratch folder changed: {[a[:200] for a in args]!r}")
        before = snapshot()
    if rng.random() < 0.05:  # keep the scratch outputs small
        shutil.rmtree(os.path.join(scratch, "work"), ignore_errors=True); os.makedirs(os.path.join(scratch, "work"))
with open(findings_path, "w") as f:
    f.write("\n".join(findings) + ("\n" if findings else ""))
total = sum(runs.values())
print(f"cli fuzz: seed {SEED}, {SECONDS:.0f} s, {total} runs ({timeouts} over {RUN_TIMEOUT_S} s), findings {len(findings)}")
print("  runs per command: " + ", ".join(f"{k} {v}" for k, v in sorted(runs.items())))
print("  exit codes: " + ", ".join(f"{k}: {v}" for k, v in sorted(codes.items())))
for line in findings[:20]: print("  FINDING " + line[:400])
shutil.rmtree(scratch, ignore_errors=True)
sys.exit(1 if findings else 0)
