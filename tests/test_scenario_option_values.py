#!/usr/bin/env python3
"""Every numeric option of every command against nan, inf, -1, 0 and 1e300 (issue 12).

The commands come from `bruce --list-commands` and their numeric options from each command's
--help (CLI11's own option list: the types FLOAT, INT, UINT), so an option added later is tried
too. Each case runs the real binary with a time limit and must end in one of:
  - exit 0 or 1 (the value was accepted and the command ran; 1 is a result such as a fall), or
  - exit 2 with a line naming the option (e.g. "'--duration': must be ...") and nothing written
    in --out (the folder absent).
A signal (crash), exit 3 or any other code, or running past the limit (hang) fails the case.
Accepted values run the whole command, so each command gets options that keep a run short
(QUICK below); an option under test replaces its quick value.

Usage: test_scenario_option_values.py BRUCE_EXE WORK_DIR [COMMAND ...]
"""

import os
import re
import shutil
import subprocess
import sys

VALUES = ["nan", "inf", "-1", "0", "1e300"]
LIMIT_S = 600  # per case: the longest accepted run (pipeline) takes ~1 min on 2 idle cores

# Arguments that keep an accepted run short; an option under test drops its own entry.
QUICK = {
    "simulate": ["--duration", "1.6"],
    "push": ["--settle", "1", "--pre", "0.2", "--window", "0.5"],
    "record": ["--duration", "0.5"],
    "train": ["--iterations", "1", "--settle", "1", "--warmup", "0.2", "--window", "0.3", "--tail", "0.2",
              "--markov-length", "50"],
    "evaluate": ["--skip-model"],
    "verify": ["--settle", "0.5", "--pre", "0.2", "--window", "0.3"],
    "pipeline": ["--iterations", "1", "--random-push", "1"],
    "push-grid": ["--impulses", "0.2", "--directions", "1"],
}
OPTION_RE = re.compile(r"^\s+(?:-\w,)?(--[a-z0-9-]+)(?:,-\w)?\s+(FLOAT|INT|UINT)\b(.*)$")


def run(args, cwd, limit=LIMIT_S):
    try:
        p = subprocess.run(args, cwd=cwd, capture_output=True, text=True, timeout=limit)
        return p.returncode, p.stdout + p.stderr
    except subprocess.TimeoutExpired as e:
        out = (e.stdout or b"") + (e.stderr or b"")
        return "timeout", out.decode(errors="replace") if isinstance(out, bytes) else out


def numeric_options(bruce, cmd, cwd):
    code, text = run([bruce, cmd, "--help"], cwd, 60)
    assert code == 0, f"{cmd} --help: {code}\n{text}"
    opts = []
    for line in text.splitlines():
        m = OPTION_RE.match(line)
        if m and "DEPRECATED" not in m.group(3):
            count = re.search(r" x (\d+)", m.group(3))
            opts.append((m.group(1), int(count.group(1)) if count else 1))
    return opts


def drop(quick, option):
    out, i = [], 0
    while i < len(quick):
        if quick[i] == option:
            i += 2
            continue
        out.append(quick[i])
        i += 1
    return out


def main():
    bruce, work = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    src = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    code, commands = run([bruce, "--list-commands"], src, 60)
    assert code == 0
    commands = commands.split()
    if len(sys.argv) > 3:
        commands = [c for c in commands if c in sys.argv[3:]]

    # Inputs of the commands that read a run folder: a short simulate and a one-iteration train.
    sim_dir, train_dir = os.path.join(work, "sim"), os.path.join(work, "train")
    code, text = run([bruce, "simulate", "--out", sim_dir] + QUICK["simulate"], src)
    assert code == 0, text
    if {"evaluate", "adapt", "push-grid"} & set(commands):
        code, text = run([bruce, "train", "--out", train_dir] + QUICK["train"], src)
        assert code in (0, 1), text
    required = {
        "evaluate": ["--compensation", train_dir],
        "adapt": ["--compensation", train_dir],
        "push-grid": ["--compensation", train_dir],
        "identify": ["--log", "data/logs/hanging_multisine.csv"],
        "view": [sim_dir, "--html"],
    }

    failures, cases, n = [], 0, 0
    for cmd in commands:
        options = numeric_options(bruce, cmd, src)
        for option, count in options:
            for value in VALUES:
                n += 1
                out = os.path.join(work, f"case{n}")
                # view and inspect write one file; the rest a folder.
                out_args = ["--out", out + ".html"] if cmd == "view" else (
                    ["--out", out + ".json"] if cmd == "inspect" else ["--out", out])
                written = out_args[1]
                args = [bruce, cmd] + required.get(cmd, []) + drop(QUICK.get(cmd, []), option) + out_args
                args += [option] + [value] * count
                code, text = run(args, src)
                cases += 1
                tag = f"{cmd} {option} {value}"
                if code in (0, 1):
                    print(f"ok   {tag}: ran, exit {code}")
                    continue
                if code == 2:
                    lines = [l for l in text.splitlines() if option in l]
                    if not lines:
                        failures.append(f"{tag}: exit 2 without a line naming {option}:\n{text}")
                    elif os.path.exists(written):
                        failures.append(f"{tag}: exit 2 but {written} was written")
                    else:
                        print(f"ok   {tag}: refused: {lines[0].strip()}")
                    continue
                what = "hang (over %d s)" % LIMIT_S if code == "timeout" else (
                    f"crash (signal {-code})" if isinstance(code, int) and code < 0 else f"exit {code}")
                failures.append(f"{tag}: {what}:\n{text[-2000:]}")
    for f in failures:
        print("FAIL " + f)
    print(f"{cases} cases over {len(commands)} commands, {len(failures)} failed")
    return 1 if failures or cases == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
