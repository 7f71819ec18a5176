#!/usr/bin/env python3
"""Bit-for-bit regression check of every command's outputs across a refactor.

    scripts/golden-outputs.py run BRUCE_BINARY OUT_DIR [--quick]
        runs push --compare, verify, train --iterations 2, identify, record, simulate and
        (unless --quick) pipeline into OUT_DIR/<command>/, from the source folder.
    scripts/golden-outputs.py compare REF_DIR NEW_DIR [--allow-new] [--skip EXT ...]
        compares the two trees file by file and exits 1 if any differ. --allow-new accepts files
        that only NEW_DIR has (a change that adds an output); --skip .svg leaves out files ending in
        .svg (a change that redraws the figures on purpose).

What may differ and is masked before comparing (nothing else is):
  - wall-clock figures: JSON keys that contain "wall", the timing block of
    identify's report (keys under "timing" and per-joint "wall_time_s"), CSV columns named wall*,
    the "Timing:" line of report.md, and the same keys' cells in report.html's tables;
  - version strings (JSON key "version", "0.1.0+<git>" anywhere);
  - the output folder itself where a summary records its absolute path.
Every other byte of summary.json, the CSVs, the exports, the YAML files and the figures must match.
"""
import csv
import io
import json
import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(HERE)

COMMANDS = [
    ("push", ["push", "--compare"]),
    ("verify", ["verify"]),
    ("train", ["train", "--iterations", "2"]),
    ("identify", ["identify", "--log", "data/logs/hanging_multisine.csv"]),
    ("record", ["record", "-e", "hanging", "--duration", "3", "--seed", "7"]),
    ("simulate", ["simulate"]),
    ("pipeline", ["pipeline"]),
]

VERSION_RE = re.compile(r"\d+\.\d+\.\d+\+[0-9a-f]{4,40}(-dirty)?")
TIMING_KEYS = {"timing", "wall_time_s", "real_time_factor"}


def is_wall_key(key):
    k = key.lower()
    return "wall" in k or k in TIMING_KEYS or k == "version"


def mask_json(value):
    if isinstance(value, dict):
        return {k: ("<masked>" if is_wall_key(k) else mask_json(v)) for k, v in value.items()}
    if isinstance(value, list):
        return [mask_json(v) for v in value]
    if isinstance(value, str):
        return VERSION_RE.sub("<version>", value)
    return value


def mask_csv(text):
    rows = list(csv.reader(io.StringIO(text)))
    if not rows:
        return text
    header = rows[0]
    drop = {i for i, h in enumerate(header) if h.lower().startswith("wall")}
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    for row in rows:
        writer.writerow([c for i, c in enumerate(row) if i not in drop])
    return out.getvalue()


HTML_CELL_RE = re.compile(r'(<td class="k">([^<]*)</td><td>)([^<]*)(</td>)')


def mask_html(text):
    """report.html shows summary.json's keys as dotted rows: mask the same keys mask_json does."""

    def cell(m):
        parts = m.group(2).split(".")
        if any(is_wall_key(p) for p in parts):
            return m.group(1) + "&lt;masked&gt;" + m.group(4)
        return m.group(0)

    return HTML_CELL_RE.sub(cell, text)


def normalise(path, root):
    with open(path, "rb") as f:
        data = f.read()
    text = data.decode("utf-8", errors="surrogateescape")
    text = text.replace(os.path.abspath(root), "<out>")
    # The checkout the run came from (a worktree, a clone) is not an output difference.
    text = re.sub(r"/[^\s,\"']*/data/bruce/", "<checkout>/data/bruce/", text)
    if path.endswith(".json"):
        return json.dumps(mask_json(json.loads(text)), indent=1, sort_keys=True)
    text = VERSION_RE.sub("<version>", text)
    if path.endswith(".csv"):
        return mask_csv(text)
    if path.endswith(".md"):
        return "\n".join(l for l in text.split("\n") if not l.startswith("Timing:"))
    if path.endswith(".html"):
        return mask_html(text)
    return text


def run(binary, out, quick):
    binary = os.path.abspath(binary)
    for name, args in COMMANDS:
        if quick and name == "pipeline":
            continue
        dest = os.path.join(os.path.abspath(out), name)
        cmd = [binary] + args + ["--out", dest]
        print("golden:", " ".join(cmd[1:]), flush=True)
        rc = subprocess.run(cmd, cwd=SOURCE, stdout=subprocess.DEVNULL).returncode
        if rc not in (0, 1):  # 1 is a result (e.g. verify's "violated"), not a failure
            print(f"golden: {name} exited {rc}", file=sys.stderr)
            return 2
    return 0


def files_under(root):
    found = []
    for d, _, names in os.walk(root):
        for n in names:
            found.append(os.path.relpath(os.path.join(d, n), root))
    return sorted(found)


def compare(ref, new, allow_new=False, skip=()):
    a = [f for f in files_under(ref) if not f.endswith(tuple(skip))] if skip else files_under(ref)
    b = [f for f in files_under(new) if not f.endswith(tuple(skip))] if skip else files_under(new)
    added = sorted(set(b) - set(a))
    if allow_new and added:
        print("golden: new files (allowed):", added)
        b = [f for f in b if f not in added]
    if a != b:
        print("golden: the file sets differ:", sorted(set(a) ^ set(b)))
        return 1
    bad = 0
    for rel in a:
        x = normalise(os.path.join(ref, rel), ref)
        y = normalise(os.path.join(new, rel), new)
        if x != y:
            bad += 1
            xl, yl = x.split("\n"), y.split("\n")
            line = next((i for i, (p, q) in enumerate(zip(xl, yl)) if p != q), min(len(xl), len(yl)))
            print(f"golden: {rel} differs at line {line + 1}:")
            print("  ref:", xl[line][:200] if line < len(xl) else "<end>")
            print("  new:", yl[line][:200] if line < len(yl) else "<end>")
    print(f"golden: {len(a) - bad} identical, {bad} different")
    return 1 if bad else 0


def main(argv):
    if len(argv) >= 3 and argv[0] == "run":
        return run(argv[1], argv[2], "--quick" in argv[3:])
    if len(argv) >= 3 and argv[0] == "compare":
        rest = argv[3:]
        skip = [rest[i + 1] for i, a in enumerate(rest) if a == "--skip" and i + 1 < len(rest)]
        return compare(argv[1], argv[2], "--allow-new" in rest, skip)
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
