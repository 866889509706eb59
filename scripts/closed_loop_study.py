#!/usr/bin/python3
"""Closed-loop study runner (issue #21): scenarios x seeds x egos x arms x policies from one spec file, each run an
`actseq replay`, in parallel processes, resumable after a kill, then report.md (with figures) and summary.json.

    scripts/closed_loop_study.py run SPEC.json [--out DIR] [--jobs 2] [--actseq build/release/apps/actseq]
    scripts/closed_loop_study.py list SPEC.json [--out DIR] [--count|--commands]   the tasks (a Slurm array's indices)
    scripts/closed_loop_study.py run-task SPEC.json I [--out DIR]        task I alone (its reference first if missing)
    scripts/closed_loop_study.py report SPEC.json [--out DIR] [--partial]   report.md, summary.json, figures

The spec (JSON; scenarios/studies/README.md documents every field, scenarios/studies/*.json are examples):
    {"name": "pilot", "scenarios": [{"file": "scenarios/closed_loop_merge.json", "egos": ["f0.3"], "duration_s": 120}],
     "seeds": {"first": 101, "count": 40}, "model": "results/models/cpu", "replay_options": ["--every", "3"],
     "primary_metric": "hard_braking_events", "reference_arm": "default", "oracle_arm": "oracle",
     "arms": [{"name": "default", "policy": "default"},
              {"name": "oracle", "policy": "oracle", "options": ["--look-behind", "15"]},
              {"name": "oracle-late-1", "policy": "oracle", "options": ["--oracle-delay", "1"],
               "sweep": {"axis": "oracle delay (s)", "value": 1}},
              {"name": "network", "policy": "prediction", "options": ["--every", "0.5"], "place_on_sweep": true}]}
An arm is a replay option set (--model folder, actseq's or TorchScript; --no-calibration; --cut-in-threshold; oracle
degradations; any later option) with an ego policy; "policies" (optional) crosses decision option sets with every
non-reference arm. The reference arm (SUMO drives the ego, --ego-policy default) is also the oracle's reference: its
lane_changes.csv is the oracle's --oracle-reference, declared as an input of the oracle's task and run first.

Layout of DIR (default out/closed-loop-studies/<name>):
    runs/<scenario>-s<seed>-<ego>/run.json             the run's scenario, seed, ego and cluster (<scenario>-s<seed>)
    runs/<scenario>-s<seed>-<ego>/<arm>/               the replay's folder (ego.json, ...) and task.json, written last
    logs/<scenario>-s<seed>-<ego>.<arm>.log            the replay's output;  locks/  per-task locks;  .lock  the study's
    report.md, summary.json, runs.csv, figures/*.png

A task is done when its folder has ego.json and a task.json whose key (the command, with the study folder as
<study>, and the SHA-256 of every input: the actseq binaries, the scenario, the model folder's files, the reference's
lane_changes.csv) matches; anything else is redone, so a killed study resumes where it stopped and a changed spec,
binary or model redoes what it changed. The replay itself replaces its folder only when complete. `run` holds the
study's lock alone; `run-task` (a Slurm array's tasks) holds it shared and locks its own task, so two processes never
write one run. SIGTERM or SIGINT to `run` ends its children (each in its own process group) and leaves no half run.
summary.json is a function of the spec and the ego.json files alone (no times, no paths of this machine): the same
runs give the same bytes, however often the study was interrupted. Every replay runs with --threads 1 (runs are the
parallel unit) and is deterministic per seed.
"""
import argparse
import fcntl
import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import closed_loop_check as check  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
# Options the runner sets per task; an arm or the spec may not set them.
RUNNER_OPTIONS = {"--scenario", "--ego", "--seed", "--duration", "--out", "--ego-policy", "--oracle-reference",
                  "--threads", "--quiet", "--no-video"}


CHILD_GRACE_S = 30  # after SIGTERM, a child that has not ended by then is killed


class SpecError(Exception):
    """A spec file that cannot be run; the message names the file and the field."""


@dataclass
class Task:
    index: int
    run_id: str  # <scenario>-s<seed>-<ego>
    cluster: str  # <scenario>-s<seed>: the egos of one scenario and seed share their traffic
    arm: str
    scenario: str  # as the spec names it (relative to the repository root)
    seed: int
    ego: str
    duration_s: float | None
    policy: str
    options: list
    model: str | None
    reference: int | None = None  # index of the task whose lane_changes.csv this one reads

    @property
    def name(self):
        return f"{self.run_id}/{self.arm}"


# ---------------------------------------------------------------------------------------------------------- the spec
def option_groups(tokens, where):
    """["--a", "1", "--flag", "--b", "x"] -> {"--a": ["1"], "--flag": [], "--b": ["x"]} (later ones win)."""
    if not isinstance(tokens, list) or not all(isinstance(t, (str, int, float)) for t in tokens):
        raise SpecError(f"{where}: options must be a list of strings")
    groups, current = {}, None
    for token in map(str, tokens):
        if token.startswith("--"):
            if token.split("=", 1)[0] in RUNNER_OPTIONS:
                raise SpecError(f"{where}: {token} is set by the runner per task")
            if token.split("=", 1)[0] == "--model":  # its files are hashed into the task's key only from there
                raise SpecError(f"{where}: give the model folder as the arm's (or the spec's) \"model\", not --model")
            current = token
            groups[current] = []
        elif current is None:
            raise SpecError(f"{where}: {token!r} before any --option")
        else:
            groups[current].append(token)
    return groups


def flatten(groups):
    return [t for flag, values in groups.items() for t in [flag, *values]]


def load_spec(path):
    path = Path(path)
    try:
        spec = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as error:
        raise SpecError(f"{path}: not a JSON spec ({error})") from error
    if not isinstance(spec, dict):
        raise SpecError(f"{path}: a spec is a JSON object")
    known = {"name", "description", "scenarios", "seeds", "model", "replay_options", "primary_metric", "better",
             "reference_arm", "oracle_arm", "arms", "policies", "resamples"}
    if unknown := sorted(set(spec) - known):
        raise SpecError(f"{path}: unknown field(s) {', '.join(unknown)} (known: {', '.join(sorted(known))})")
    for field in ("name", "scenarios", "seeds", "arms"):
        if field not in spec:
            raise SpecError(f"{path}: no \"{field}\"")
    if not isinstance(spec["name"], str) or not spec["name"] or "/" in spec["name"]:
        raise SpecError(f"{path}: \"name\" must be a folder name")
    spec.setdefault("reference_arm", "default")
    spec.setdefault("oracle_arm", "oracle")
    spec.setdefault("primary_metric", "hard_braking_events")
    spec.setdefault("replay_options", [])
    spec.setdefault("better", {})
    spec.setdefault("resamples", 10000)
    if not isinstance(spec["better"], dict) or not all(v in {"lower", "higher"} for v in spec["better"].values()):
        raise SpecError(f"{path}: \"better\" maps metrics to \"lower\" or \"higher\"")
    # A primary metric without a direction can never pass the oracle check ("better" would be neither way).
    if not check.better_way(spec["primary_metric"], spec["better"]):
        raise SpecError(f"{path}: primary metric {spec['primary_metric']!r} has no direction: closed_loop_check.py does "
                        "not know it; say \"better\": {\"" + spec["primary_metric"] + "\": \"lower\" or \"higher\"}")
    if isinstance(spec["resamples"], bool) or not isinstance(spec["resamples"], int) or spec["resamples"] < 100:
        raise SpecError(f"{path}: \"resamples\" must be an integer of at least 100")
    spec["_path"] = str(path)
    return spec


def seeds_of(spec):
    seeds = spec["seeds"]
    if isinstance(seeds, dict) and set(seeds) == {"first", "count"}:
        seeds = list(range(int(seeds["first"]), int(seeds["first"]) + int(seeds["count"])))
    if not isinstance(seeds, list) or not seeds or not all(isinstance(s, int) and 0 <= s < 2**32 for s in seeds):
        raise SpecError(f"{spec['_path']}: \"seeds\" must be a list of seeds or {{\"first\": S, \"count\": N}}")
    if len(set(seeds)) != len(seeds):
        raise SpecError(f"{spec['_path']}: a seed is listed twice")
    return seeds


def arms_of(spec):
    """[(name, policy, options, model, arm spec)] with the policies crossed in and the spec's options merged."""
    where = spec["_path"]
    common = option_groups(spec["replay_options"], f"{where}: replay_options")
    policies = spec.get("policies") or [{"name": "", "options": []}]
    arms, names = [], set()
    if not isinstance(spec["arms"], list) or not spec["arms"]:
        raise SpecError(f"{where}: \"arms\" must be a non-empty list")
    for k, arm in enumerate(spec["arms"]):
        if not isinstance(arm, dict) or not isinstance(arm.get("name"), str) or not arm["name"]:
            raise SpecError(f"{where}: arms[{k}] needs a \"name\"")
        if not isinstance(arm.get("policy", "prediction"), str) or not arm.get("policy", "prediction"):
            raise SpecError(f"{where}: arm {arm['name']}: \"policy\" must be an --ego-policy value")
        own = option_groups(arm.get("options", []), f"{where}: arm {arm['name']}")
        crossed = [{"name": "", "options": []}] if arm["name"] == spec["reference_arm"] else policies
        for policy in crossed:
            name = arm["name"] + (f".{policy['name']}" if policy.get("name") else "")
            if name in names or "/" in name or name.startswith("."):
                raise SpecError(f"{where}: arm name {name!r} is used twice or is not a folder name")
            names.add(name)
            options = {**common, **option_groups(policy.get("options", []), f"{where}: policy {policy.get('name')}"),
                       **own}
            model = arm.get("model", spec.get("model"))
            # "_decision": the policy option set this arm runs under; the report's checks and sweeps group by it.
            arms.append((name, arm.get("policy", "prediction"), flatten(options), model,
                         {**arm, "_decision": policy.get("name", "")}))
            reads_reference = arm.get("oracle", arm.get("policy") == "oracle")
            if not isinstance(reads_reference, bool):
                raise SpecError(f"{where}: arm {arm['name']}: \"oracle\" must be true or false")
            # actseq replay takes --oracle-reference with --ego-policy oracle only, and needs it there
            if reads_reference != (arm.get("policy") == "oracle"):
                raise SpecError(f"{where}: arm {arm['name']}: \"oracle\": {str(reads_reference).lower()} does not "
                                f"go with policy {arm.get('policy', 'prediction')} (the replay reads the reference's "
                                "lane changes with policy oracle only)")
    reference = next((a for a in arms if a[0] == spec["reference_arm"]), None)
    if reference is None or reference[1] != "default":
        raise SpecError(f"{where}: the reference arm {spec['reference_arm']!r} must be listed, with policy default")
    return arms


def tasks_of(spec):
    """Every task, the reference runs first (the oracle arms read them)."""
    where = spec["_path"]
    if not isinstance(spec["scenarios"], list) or not spec["scenarios"]:
        raise SpecError(f"{where}: \"scenarios\" must be a non-empty list")
    arms, seeds = arms_of(spec), seeds_of(spec)
    references, others = [], []
    for k, scenario in enumerate(spec["scenarios"]):
        if not isinstance(scenario, dict) or not isinstance(scenario.get("file"), str):
            raise SpecError(f"{where}: scenarios[{k}] needs a \"file\"")
        if not (ROOT / scenario["file"]).is_file():
            raise SpecError(f"{where}: scenarios[{k}]: no file {scenario['file']}")
        egos = scenario.get("egos")
        if not isinstance(egos, list) or not egos or not all(isinstance(e, str) and e for e in egos):
            raise SpecError(f"{where}: scenarios[{k}] needs \"egos\": a list of vehicle ids")
        duration = scenario.get("duration_s")
        if duration is not None and (isinstance(duration, bool) or not isinstance(duration, (int, float))
                                     or not 0 < duration <= 86400):
            raise SpecError(f"{where}: scenarios[{k}]: \"duration_s\" must be a number of seconds in (0, 86400]")
        name = scenario.get("name", Path(scenario["file"]).stem)
        for seed in seeds:
            for ego in egos:
                run_id = f"{name}-s{seed}-{ego}"
                reference = None
                for arm, policy, options, model, _ in arms:
                    task = Task(0, run_id, f"{name}-s{seed}", arm, scenario["file"], seed, ego,
                                scenario.get("duration_s"), policy, list(options), model)
                    if arm == spec["reference_arm"]:
                        references.append(task)
                        reference = task
                    else:
                        others.append((task, reference))
    tasks = references + [t for t, _ in others]
    for index, task in enumerate(tasks):
        task.index = index
    reads_reference = {name: arm.get("oracle", policy == "oracle") for name, policy, _, _, arm in arms}
    for task, reference in others:
        if reads_reference[task.arm]:  # an oracle: the reference run's lane changes are its knowledge
            task.reference = reference.index
    if len({t.run_id for t in references}) != len(references):
        raise SpecError(f"{where}: two scenarios share a name; give one a \"name\"")
    return tasks


# --------------------------------------------------------------------------------------------------- tasks on disk
class Study:
    def __init__(self, spec, out, actseq):
        self.spec = spec
        self.dir = Path(out if out else ROOT / "out/closed-loop-studies" / spec["name"]).resolve()
        self.actseq = Path(actseq).resolve()
        self.arms = arms_of(spec)
        self.tasks = tasks_of(spec)
        self._hashes = {}

    def task_dir(self, task):
        return self.dir / "runs" / task.run_id / task.arm

    def binaries(self):
        found = [self.actseq]
        if (self.actseq.parent / "actseq-replay").is_file():  # the light actseq runs replay in it
            found.append(self.actseq.parent / "actseq-replay")
        return found

    def sha256(self, path):
        path = Path(path)
        stat = path.stat()
        cache_key = (str(path), stat.st_size, stat.st_mtime_ns)
        if cache_key not in self._hashes:
            digest = hashlib.sha256()
            with path.open("rb") as f:
                for block in iter(lambda: f.read(1 << 20), b""):
                    digest.update(block)
            self._hashes[cache_key] = digest.hexdigest()
        return self._hashes[cache_key]

    def argv(self, task):
        argv = [str(self.actseq), "replay", "--scenario", task.scenario, "--ego", task.ego, "--seed", str(task.seed),
                "--out", str(self.task_dir(task)), "--ego-policy", task.policy, "--threads", "1", "--no-video",
                "--quiet"]
        if task.duration_s is not None:
            argv += ["--duration", str(task.duration_s)]
        if task.model:
            argv += ["--model", task.model]
        if task.reference is not None:
            argv += ["--oracle-reference", str(self.reference_lane_changes(task))]
            if "--oracle-seed" not in task.options:  # independent degradation draws per run, fixed per seed
                argv += ["--oracle-seed", str(task.seed)]
        return argv + task.options

    def reference_lane_changes(self, task):
        return self.task_dir(self.tasks[task.reference]) / "lane_changes.csv"

    def inputs(self, task):
        """{name: sha256} of what the task reads, or None while its reference is not done."""
        files = {f"binary {b.name}": b for b in self.binaries()}
        files[task.scenario] = ROOT / task.scenario
        for referenced in scenario_files(ROOT / task.scenario):  # its networks, routes, ...: an edit redoes the run
            files[str(referenced.relative_to(ROOT) if referenced.is_relative_to(ROOT) else referenced)] = referenced
        for value in task.options:  # an option naming a file or folder (--knn-data, ...) is an input too
            candidate = ROOT / value
            if not value.startswith("-") and ("/" in value or "." in value) and candidate.exists():
                for f in [candidate] if candidate.is_file() else folder_files(candidate):
                    files[f"option {f.relative_to(ROOT) if f.is_relative_to(ROOT) else f}"] = f
        if task.model:
            model = ROOT / task.model
            if not model.is_dir():
                raise SpecError(f"{self.spec['_path']}: arm {task.arm}: no model folder {task.model}")
            for f in sorted(model.iterdir()):
                if f.is_file() and f.suffix in {".json", ".pt"}:
                    files[f"{task.model}/{f.name}"] = f
        if task.reference is not None:
            if not self.is_done(self.tasks[task.reference]):
                return None
            files["reference lane_changes.csv"] = self.reference_lane_changes(task)
        hashes = {name: self.sha256(path) for name, path in files.items()}
        hashes["sumo version"] = sumo_version()  # replays on another SUMO (another Slurm node) are other runs
        return hashes

    def key(self, task):
        inputs = self.inputs(task)
        if inputs is None:
            return None, None
        portable = [a.replace(str(self.dir), "<study>") for a in self.argv(task)]
        portable[0] = "actseq"  # the binary's content is in inputs; where it lies does not matter
        key = hashlib.sha256(json.dumps({"argv": portable, "inputs": inputs}, sort_keys=True).encode()).hexdigest()
        return key, inputs

    def is_done(self, task):
        folder = self.task_dir(task)
        record = folder / "task.json"
        if not (folder / "ego.json").is_file() or not record.is_file():
            return False
        try:
            recorded = json.loads(record.read_text())["key"]
        except (OSError, json.JSONDecodeError, KeyError, TypeError):
            return False
        return recorded == self.key(task)[0]

    def lock(self, name, mode, blocking=True):
        """An flock on DIR/<name> (kept open until the returned file is closed), or None when not blocking and held."""
        path = self.dir / name
        path.parent.mkdir(parents=True, exist_ok=True)
        handle = path.open("a")
        try:
            fcntl.flock(handle, mode | (0 if blocking else fcntl.LOCK_NB))
        except BlockingIOError:
            handle.close()
            return None
        return handle

    def write_run_info(self, task):
        info = {"scenario": task.scenario, "seed": task.seed, "ego": task.ego, "cluster": task.cluster}
        path = self.dir / "runs" / task.run_id / "run.json"
        path.parent.mkdir(parents=True, exist_ok=True)
        if not path.is_file() or json.loads(path.read_text()) != info:
            write_atomically(path, json.dumps(info, indent=2) + "\n")


def scenario_files(scenario_path):
    """The files a scenario JSON names (network plain files, route and additional files, ...): every string value
    that is the path of an existing file relative to the scenario's folder."""
    try:
        content = json.loads(Path(scenario_path).read_text())
    except (OSError, json.JSONDecodeError) as error:
        raise SpecError(f"{scenario_path}: not a scenario JSON ({error})") from error
    found, stack = [], [content]
    while stack:
        value = stack.pop()
        if isinstance(value, dict):
            stack.extend(value.values())
        elif isinstance(value, list):
            stack.extend(value)
        elif isinstance(value, str) and ("/" in value or "." in value) and len(value) < 4096:
            candidate = (Path(scenario_path).parent / value).resolve()
            if candidate.is_file():
                found.append(candidate)
    return sorted(set(found))


def folder_files(folder):
    """A folder option's files that describe its content (a dataset's manifest pins its shards by checksum)."""
    manifest = folder / "manifest.json"
    return [manifest] if manifest.is_file() else sorted(f for f in folder.rglob("*") if f.is_file())


_SUMO_VERSION = []


def sumo_version():
    """The first line of `sumo --version` (libsumo comes from the same package), once per process."""
    if not _SUMO_VERSION:
        try:
            out = subprocess.run(["sumo", "--version"], capture_output=True, text=True, timeout=30).stdout
            _SUMO_VERSION.append(out.splitlines()[0].strip() if out.strip() else "unknown")
        except (OSError, subprocess.TimeoutExpired):
            _SUMO_VERSION.append("unknown")
    return _SUMO_VERSION[0]


def ends_with_parent():
    """A preexec_fn for a child: SIGTERM when this process dies, even by SIGKILL (Linux prctl PR_SET_PDEATHSIG), and
    at once if it died before the prctl took effect."""
    parent = os.getpid()

    def arm():
        # A child started while its parent holds SIGTERM/SIGINT (command_run) would inherit the block across exec.
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGTERM, signal.SIGINT})
        try:
            import ctypes

            ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)  # 1 = PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            return  # not Linux: a runner killed by SIGKILL leaves its children to finish their task
        if os.getppid() != parent:  # the parent died between fork and prctl: no signal is coming
            os.kill(os.getpid(), signal.SIGTERM)

    return arm


def write_atomically(path, text):
    path = Path(path)
    temporary = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    temporary.write_text(text)
    os.replace(temporary, path)


# ---------------------------------------------------------------------------------------------------- one task
class Interrupted(Exception):
    def __init__(self, signum):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def run_one(study, task, log=sys.stderr):
    """Runs a task unless done (its reference first); returns True when done, False when its replay failed."""
    if task.reference is not None and not run_one(study, study.tasks[task.reference], log):
        print(f"{task.name}: its reference {study.tasks[task.reference].name} failed", file=log)
        return False
    with study.lock(f"locks/{task.run_id}.{task.arm}.lock", fcntl.LOCK_EX):
        if study.is_done(task):
            return True
        key, inputs = study.key(task)
        study.write_run_info(task)
        folder = study.task_dir(task)
        (folder / "task.json").unlink(missing_ok=True)  # a half-done folder: the replay replaces it as a whole
        remove_killed_staging(folder)
        log_path = study.dir / "logs" / f"{task.run_id}.{task.arm}.log"
        log_path.parent.mkdir(parents=True, exist_ok=True)
        argv = study.argv(task)
        env = dict(os.environ, OMP_WAIT_POLICY=os.environ.get("OMP_WAIT_POLICY", "PASSIVE"),
                   SUMO_HOME=os.environ.get("SUMO_HOME", "/usr/share/sumo"))
        load = os.getloadavg()
        start = time.monotonic()
        with log_path.open("w") as out:
            out.write(" ".join(argv) + "\n")
            out.flush()
            child = subprocess.Popen(argv, cwd=ROOT, stdout=out, stderr=subprocess.STDOUT, env=env,
                                     preexec_fn=ends_with_parent())
            try:
                code = child.wait()
            except Interrupted:
                child.terminate()
                child.wait()
                raise
        wall_s = time.monotonic() - start
        if code != 0 or not (folder / "ego.json").is_file():
            tail = log_path.read_text().splitlines()[-3:]
            print(f"{task.name}: actseq replay exit {code} ({log_path}): {' | '.join(tail)}", file=log)
            return False
        record = {"task": task.name, "key": key, "argv": argv, "inputs": inputs, "wall_s": round(wall_s, 2),
                  "load_at_start": [round(x, 2) for x in load], "finished_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ",
                                                                                              time.gmtime())}
        write_atomically(folder / "task.json", json.dumps(record, indent=2) + "\n")
        return True


def remove_killed_staging(folder):
    """The staging folders a killed replay of this task left (`actseq replay` stages --out as <out>.tmp.<pid>.<n>).
    Called under the task's lock, inside the study folder this runner owns: no one else writes there."""
    import shutil

    for staged in folder.parent.glob(f"{folder.name}.tmp.*"):
        parts = staged.name[len(folder.name):].split(".")  # ["", "tmp", pid, ...]
        if staged.is_dir() and not staged.is_symlink() and len(parts) >= 3 and parts[2].isdigit():
            shutil.rmtree(staged)


def raise_interrupted(signum, _frame):
    raise Interrupted(signum)


# ------------------------------------------------------------------------------------------------------ commands
def write_task_table(study, replace):
    """DIR/tasks.json: index -> task name and the spec's SHA-256, which `run-task I` checks (a Slurm array's indices
    are those of the spec as it was when the array was sized). An existing table of another spec is replaced only
    when `replace` (`run`, `list --write-table`): a queued array still runs under it. Returns a warning or None."""
    study.dir.mkdir(parents=True, exist_ok=True)
    table = {"spec_sha256": spec_sha256(study.spec), "tasks": [t.name for t in study.tasks]}
    path = study.dir / "tasks.json"
    if path.is_file():
        try:
            if json.loads(path.read_text()) == table:
                return None
        except (OSError, json.JSONDecodeError):
            pass
        if not replace:
            return (f"{path} is of another version of the spec (an array submitted with it would run other tasks "
                    "under its indices): `list --write-table` replaces it, then resubmit")
    write_atomically(path, json.dumps(table, indent=1) + "\n")
    return None


def spec_sha256(spec):
    return hashlib.sha256(Path(spec["_path"]).read_bytes()).hexdigest()


def task_table_problem(study, index):
    """Why task `index` of DIR/tasks.json is not task `index` of the spec now, or None (no table: nothing to check)."""
    path = study.dir / "tasks.json"
    if not path.is_file():
        return None
    try:
        table = json.loads(path.read_text())
        recorded, names = table["spec_sha256"], table["tasks"]
    except (OSError, json.JSONDecodeError, KeyError, TypeError):
        return f"{path}: not a task table; rerun `list`"
    if recorded != spec_sha256(study.spec):
        return (f"{study.spec['_path']} changed since `list` wrote {path} (the array's indices are the old spec's); "
                "rerun `list` and resubmit")
    if index >= len(names) or names[index] != study.tasks[index].name:
        return f"{path}: task {index} is not {study.tasks[index].name}; rerun `list`"
    return None


def command_list(study, args):
    if warning := write_task_table(study, args.write_table):
        print(warning, file=sys.stderr)
    if args.count:
        print(len(study.tasks))
        return 0
    print("INDEX\tTASK\tSTAGE\tREFERENCE\tDONE" + ("\tCOMMAND" if args.commands else ""))
    for task in study.tasks:
        reference = study.tasks[task.reference].index if task.reference is not None else "-"
        stage = 0 if task.arm == study.spec["reference_arm"] else 1
        command = "\t" + " ".join(study.argv(task)) if args.commands else ""
        print(f"{task.index}\t{task.name}\t{stage}\t{reference}\t{'yes' if study.is_done(task) else 'no'}{command}")
    return 0


def command_run_task(study, args):
    if not 0 <= args.index < len(study.tasks):
        print(f"task {args.index}: the study has tasks 0 .. {len(study.tasks) - 1}", file=sys.stderr)
        return 2
    if problem := task_table_problem(study, args.index):
        print(problem, file=sys.stderr)
        return 2
    lock = None
    if not args.child:  # under `run` the runner holds the study's lock
        lock = study.lock(".lock", fcntl.LOCK_SH, blocking=False)
        if lock is None:
            print(f"{study.dir}: a `run` of this study is in progress (.lock)", file=sys.stderr)
            return 1
    signal.signal(signal.SIGTERM, raise_interrupted)
    signal.signal(signal.SIGINT, raise_interrupted)
    try:
        return 0 if run_one(study, study.tasks[args.index]) else 1
    except Interrupted as stop:
        return 128 + stop.signum
    finally:
        if lock:
            lock.close()


class Progress:
    """One line on a terminal (redrawn), one line per finished task otherwise."""

    def __init__(self, total, done, jobs):
        self.total, self.done, self.jobs = total, done, jobs
        self.failed, self.start, self.walls = 0, time.monotonic(), []
        self.tty = sys.stderr.isatty()

    def update(self, running, finished=None, wall_s=None):
        if wall_s is not None:
            self.walls.append(wall_s)
        left = self.total - self.done - self.failed
        elapsed = time.monotonic() - self.start
        eta = "?"
        if self.walls:
            eta = clock(sum(self.walls) / len(self.walls) * max(0, left - running / 2) / self.jobs)
        width = 30
        filled = int(width * (self.done + self.failed) / max(1, self.total))
        line = (f"[{'=' * filled}{' ' * (width - filled)}] {self.done}/{self.total} done, {running} running, "
                f"{self.failed} failed, {clock(elapsed)} elapsed, ETA {eta}")
        if self.tty:
            print("\r" + line, end="", file=sys.stderr, flush=True)
        elif finished:
            print(f"{line}  ({finished})", file=sys.stderr, flush=True)

    def close(self):
        if self.tty:
            print(file=sys.stderr)


def clock(seconds):
    seconds = int(round(seconds))
    return f"{seconds // 3600}:{seconds // 60 % 60:02d}:{seconds % 60:02d}"


def command_run(study, args):
    lock = study.lock(".lock", fcntl.LOCK_EX, blocking=False)
    if lock is None:
        print(f"{study.dir}: another run or run-task of this study holds its lock (.lock)", file=sys.stderr)
        return 1
    write_atomically(study.dir / "spec.json", Path(study.spec["_path"]).read_text())
    write_task_table(study, replace=True)
    todo = [t for t in study.tasks if not study.is_done(t)]
    done = {t.index for t in study.tasks} - {t.index for t in todo}
    print(f"{study.dir}: {len(study.tasks)} tasks, {len(done)} done, {len(todo)} to run, {args.jobs} at a time",
          file=sys.stderr)
    progress = Progress(len(study.tasks), len(done), args.jobs)
    running, failed = {}, set()
    stop = []

    def end_children(signum, _frame):
        stop.append(signum)
        for child, _, _ in running.values():
            try:
                os.killpg(child.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass

    signal.signal(signal.SIGTERM, end_children)
    signal.signal(signal.SIGINT, end_children)
    pending = list(todo)
    while (pending or running) and not stop:
        for task in list(pending):
            if len(running) >= args.jobs or stop:
                break
            if task.reference is not None and task.reference not in done:
                if task.reference in failed:
                    pending.remove(task)
                    failed.add(task.index)
                    progress.failed += 1
                continue
            pending.remove(task)
            log = (study.dir / "logs" / f"{task.run_id}.{task.arm}.runner.log")
            log.parent.mkdir(parents=True, exist_ok=True)
            # A signal between the start and the registration would miss this child: hold signals until it is known.
            signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGTERM, signal.SIGINT})
            try:
                with log.open("w") as err:
                    child = subprocess.Popen([sys.executable, __file__, "run-task", study.spec["_path"],
                                              str(task.index), "--out", str(study.dir), "--actseq", str(study.actseq),
                                              "--child"], stdout=subprocess.DEVNULL, stderr=err,
                                             start_new_session=True, preexec_fn=ends_with_parent())
                running[child.pid] = (child, task, time.monotonic())
            finally:
                signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGTERM, signal.SIGINT})
        progress.update(len(running))
        if not running:  # nothing could start: every pending task waits on a reference that is not coming
            failed.update(t.index for t in pending)
            break
        try:
            pid, status = os.wait()
        except ChildProcessError:
            continue
        except InterruptedError:
            continue
        if pid not in running:
            continue
        child, task, started = running.pop(pid)
        if os.waitstatus_to_exitcode(status) == 0:
            done.add(task.index)
            progress.done += 1
            progress.update(len(running), task.name, time.monotonic() - started)
        else:
            failed.add(task.index)
            progress.failed += 1
            progress.update(len(running), f"{task.name} FAILED")
    for child, _, _ in running.values():  # after a signal: wait for the ended children, then make sure
        try:
            child.wait(timeout=CHILD_GRACE_S)
        except subprocess.TimeoutExpired:
            try:
                os.killpg(child.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass  # the group ended in between
            child.wait()
    progress.close()
    lock.close()
    if stop:
        print(f"stopped by {signal.Signals(stop[0]).name}; rerun the same command to resume", file=sys.stderr)
        return 128 + stop[0]
    if failed:
        names = [study.tasks[i].name for i in sorted(failed)]
        print(f"{len(failed)} task(s) failed: {', '.join(names[:10])}{' ...' if len(names) > 10 else ''} "
              f"(logs in {study.dir / 'logs'})", file=sys.stderr)
        return 1
    if args.no_report:
        return 0
    return command_report(study, args)


def command_report(study, args):
    import closed_loop_report  # matplotlib only where a report is made

    missing = [t for t in study.tasks if not study.is_done(t)]
    if missing and not args.partial:
        print(f"{study.dir}: {len(missing)} of {len(study.tasks)} tasks not done (first: {missing[0].name}); run "
              "them, or --partial", file=sys.stderr)
        return 1
    try:
        closed_loop_report.write_report(study, [t for t in study.tasks if t not in missing], len(missing))
    except check.CheckError as error:
        print(str(error), file=sys.stderr)
        return 1
    print(f"wrote {study.dir / 'report.md'}, summary.json, runs.csv and figures/", file=sys.stderr)
    return 0


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True)

    def common(sub):
        sub.add_argument("spec", help="the study's spec file (JSON)")
        sub.add_argument("--out", help="the study folder (default out/closed-loop-studies/<name>)")
        sub.add_argument("--actseq", default=os.environ.get("ACTSEQ", str(ROOT / "build/release/apps/actseq")),
                         help="the actseq binary (actseq-replay beside it); default $ACTSEQ or build/release")
        return sub

    run = common(commands.add_parser("run", help="run every task not done, then the report"))
    run.add_argument("--jobs", type=int, default=2, help="replays at once (default 2)")
    run.add_argument("--no-report", action="store_true")
    run.add_argument("--partial", action="store_true", help=argparse.SUPPRESS)
    listing = common(commands.add_parser("list", help="the tasks: index, name, stage, reference, done"))
    listing.add_argument("--count", action="store_true", help="only the number of tasks")
    listing.add_argument("--commands", action="store_true", help="each task's actseq replay command too")
    listing.add_argument("--write-table", action="store_true",
                         help="replace DIR/tasks.json when the spec changed (then resubmit any array)")
    task = common(commands.add_parser("run-task", help="run task I alone (a Slurm array task)"))
    task.add_argument("index", type=int)
    task.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    report = common(commands.add_parser("report", help="report.md, summary.json, runs.csv, figures/"))
    report.add_argument("--partial", action="store_true", help="report the tasks done, say how many are missing")
    args = parser.parse_args()
    if getattr(args, "jobs", 1) < 1:
        parser.error("--jobs must be at least 1")
    try:
        study = Study(load_spec(args.spec), args.out, args.actseq)
        if not study.actseq.is_file():  # its hash is part of every task's key
            raise SpecError(f"no actseq binary at {study.actseq} (--actseq or $ACTSEQ)")
        handler = {"run": command_run, "list": command_list, "run-task": command_run_task, "report": command_report}
        return handler[args.command](study, args)
    except SpecError as error:
        print(str(error), file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
