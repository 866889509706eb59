#!/usr/bin/env python3
"""Compares the outputs of two builds (make.sh folders) file by file.

    compare.py BEFORE AFTER BEFORE_AGAIN

BEFORE_AGAIN is a second make.sh run of the BEFORE binary. A file that differs between BEFORE and BEFORE_AGAIN varies
from run to run (wall times, speeds, shares of time, SUMO's "generated on" dates and temp-folder names, progress
lines, the order in which parallel runs finish); such a file is compared with those lines set aside: the lines that
differ between the two BEFORE runs, after masking temp-folder names and the numbers of lines that carry wall times,
speeds or shares of time. Every other file must have the same bytes.
"""
import re
import sys
from pathlib import Path

before, after, again = (Path(p) for p in sys.argv[1:4])
BINARY = re.compile(r"\.(png|mp4|bin|pt|shard|idx|jpg)$|\.bin\.")


def lines(path):
    text = path.read_bytes().decode("utf-8", "replace")
    # temporaries: <name>.tmp.<pid>.<n> before commit 47256d4, <name>.tmp.<pid>.<start>.<n>.<tag> after
    text = re.sub(r"\.tmp\.[0-9]+\.[0-9]+(\.[0-9]+\.[0-9a-f]{16})?", ".tmp.", text)
    text = re.sub(r"done \(\d+/(\d+)\)", r"done (#/\1)", text)  # the count of runs finished so far
    # Wall times, speeds and shares of time: their numbers masked wherever they stand.
    timing = re.compile(r"\d s\b|seconds|wall|real-time|real_time|per s|/s\b|_per_s|share|\d:\d\d:\d\d|elapsed|\bETA\b|\beta\b")
    return [re.sub(r"\d+(\.\d+)?", "#", row) if timing.search(row) else row for row in text.splitlines()]


def progress_free(rows):
    """Without progress lines (they depend on timing) and in sorted order (parallel runs finish in any order)."""
    return sorted(r for r in rows if not re.search(r"\[[#-]+\]|\bdone \(\d+/\d+\)|/s\b|steps/s|frames", r))


same = varies = differ = 0
report = []
files = sorted(p.relative_to(before) for p in before.rglob("*") if p.is_file())
for f in files:
    a, n, r = before / f, after / f, again / f
    if not n.exists():
        report.append(f"MISSING in after: {f}")
        differ += 1
        continue
    if a.read_bytes() == n.read_bytes():
        same += 1
        continue
    runs_differ = r.exists() and a.read_bytes() != r.read_bytes()
    if not BINARY.search(str(f)) and lines(a) == lines(n):
        varies += 1  # equal but for wall times and temp-folder names
        continue
    if str(f).startswith("runs/") and sorted(lines(a)) == sorted(lines(n)):
        varies += 1  # a command's stderr: the same lines, as its parallel runs finished in another order
        continue
    if not runs_differ:
        report.append(f"DIFF {f}")
        differ += 1
        continue
    if BINARY.search(str(f)):
        report.append(f"varies run to run (binary, not compared): {f}")
        varies += 1
        continue
    la, ln, lr = lines(a), lines(n), lines(r)
    if len(la) == len(lr) == len(ln):
        keep = [i for i in range(len(la)) if la[i] == lr[i]]
        bad = [i for i in keep if la[i] != ln[i]]
    else:
        pa, pn = progress_free(la), progress_free(ln)
        bad = [] if pa == pn or pa == progress_free(lr) and pn == pa else ["line count"]
        if bad and len(pa) == len(pn) == len(progress_free(lr)):
            pr = progress_free(lr)
            bad = [i for i in range(len(pa)) if pa[i] == pr[i] and pa[i] != pn[i]]
    if bad:
        report.append(f"DIFF on lines that do not vary run to run: {f}: {bad[:5]}")
        for i in bad[:3]:
            if isinstance(i, int) and i < len(la) and i < len(ln):
                report.append(f"  before: {la[i][:150]}\n  after:  {ln[i][:150]}")
        differ += 1
    else:
        varies += 1
for p in sorted(after.rglob("*")):
    if p.is_file() and not (before / p.relative_to(after)).exists():
        report.append(f"NEW in after: {p.relative_to(after)}")
        differ += 1
print("\n".join(report))
print(f"{same} files byte-identical, {varies} vary run to run and agree on every line that does not, {differ} differ")
