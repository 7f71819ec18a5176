#!/usr/bin/env python3
"""Throughput and fixed cost of the campaign runner (BENCHMARKS.md, "Campaign throughput").

    bench/campaign_throughput.py [--bruce build/bin/bruce] [--cases 24] [--rounds 5]

Run from the repository root (the cases' default config path is relative). Every measure is
repeated --rounds times, the measures of one round interleaved (so a drift of the machine's load
hits them alike); the report gives the median and the spread (min .. max) of the rounds, the wall
time and, for single processes, the CPU time (user + system of the process and its children, from
wait4: what the machine's load changes least). Prints Markdown.

Measures, per round:
  1. `bruce campaign run DIR --local -j 1` and `-j 2` on fresh plans of a CASES-case push campaign:
     cases per minute and the ratio;
  2. every case of a third plan once as a Slurm array task runs it (`campaign run DIR --case N`) and
     once as the plain command line (`bruce push ... --out D`), alternating which goes first: the
     per-case overhead of the array path;
  3. the array path's fixed cost alone: the binary's start-up (`bruce --version`), the runner on a
     finished case (start-up + reading plan.json: the whole cost of a skipped case) for this plan and
     for the 1152-case plan of data/campaigns/push_directions.yaml.
"""
import argparse
import json
import os
import shutil
import statistics
import subprocess
import tempfile
import time

CAMPAIGN = """name: throughput
command: push
options: {{settle: 1, pre: 0.2, window: 1.0, controller: cic}}
axes:
  impulse: {{from: 0.1, to: 0.6, count: {cases}, unit: N s}}
"""


def timed(args):
    """Wall and CPU time [s] of one process (its children included); its exit code."""
    t0 = time.perf_counter()
    with open(os.devnull, "wb") as null:
        p = subprocess.Popen(args, stdout=null, stderr=null)
        _, status, ru = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t0
    return wall, ru.ru_utime + ru.ru_stime, os.waitstatus_to_exitcode(status)


def load():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def spread(values, fmt="{:.3f}"):
    med = statistics.median(values)
    return (fmt + " (" + fmt + " .. " + fmt + ")").format(med, min(values), max(values))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bruce", default="build/bin/bruce")
    ap.add_argument("--cases", type=int, default=24)
    ap.add_argument("--rounds", type=int, default=5)
    a = ap.parse_args()
    bruce = os.path.realpath(a.bruce)
    work = tempfile.mkdtemp()
    try:
        spec = os.path.join(work, "bench.yaml")
        with open(spec, "w") as f:
            f.write(CAMPAIGN.format(cases=a.cases))
        version = subprocess.run([bruce, "--version"], capture_output=True, text=True).stdout.strip()
        cpu = ""
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
        print(f"- version: {version}")
        print(f"- machine: {os.cpu_count()} CPUs, {cpu}")
        print(f"- date: {time.strftime('%Y-%m-%dT%H:%M:%SZ', time.gmtime())}; load average at start: {load()}")
        print(f"- campaign: {a.cases} push cases (controller cic, settle 1 s, window 1 s, impulses 0.1 .. 0.6 N s);"
              f" {a.rounds} rounds, each measure's median (min .. max) over the rounds")
        # The 1152-case plan, for the plan read of a large campaign (planned once).
        big = os.path.join(work, "big")
        subprocess.run([bruce, "campaign", "plan", "data/campaigns/push_directions.yaml", "--out", big],
                       check=True, stdout=subprocess.DEVNULL)
        big_done = os.path.join(big, "cases", "c0000")
        os.makedirs(big_done)
        with open(os.path.join(big_done, "case.json"), "w") as f:
            f.write("{}\n")  # marks case 0 finished: the runner reads the plan and skips it
        m = {k: [] for k in ("j1", "j2", "plain", "array", "plain_cpu", "array_cpu", "start", "start_cpu",
                             "skip", "skip_cpu", "skip_big", "skip_big_cpu")}
        for r in range(a.rounds):
            for j in (1, 2) if r % 2 == 0 else (2, 1):
                d = os.path.join(work, f"r{r}j{j}")
                subprocess.run([bruce, "campaign", "plan", spec, "--out", d], check=True, stdout=subprocess.DEVNULL)
                wall, _, rc = timed([bruce, "campaign", "run", d, "--local", "-j", str(j)])
                if rc != 0:
                    raise SystemExit(f"campaign run --local -j {j} exited {rc}")
                m[f"j{j}"].append(a.cases * 60 / wall)
                shutil.rmtree(d)
            d = os.path.join(work, f"r{r}array")
            subprocess.run([bruce, "campaign", "plan", spec, "--out", d], check=True, stdout=subprocess.DEVNULL)
            with open(os.path.join(d, "plan.json")) as f:
                plan = json.load(f)
            plain = array = plain_cpu = array_cpu = 0.0
            for k in range(a.cases):
                def run_plain():
                    out = os.path.join(work, f"r{r}plain{k}")
                    w, c, _ = timed([bruce] + plan["cases"][k]["args"] + ["--out", out])  # exit 1 (fell) is a result
                    shutil.rmtree(out, ignore_errors=True)
                    return w, c

                def run_array():
                    w, c, rc = timed([bruce, "campaign", "run", d, "--case", str(k)])
                    if rc != 0:
                        raise SystemExit(f"campaign run --case {k} exited {rc}")
                    return w, c

                order = (run_plain, run_array) if (k + r) % 2 else (run_array, run_plain)
                for fn in order:
                    w, c = fn()
                    if fn is run_plain:
                        plain, plain_cpu = plain + w, plain_cpu + c
                    else:
                        array, array_cpu = array + w, array_cpu + c
            m["plain"].append(plain / a.cases)
            m["array"].append(array / a.cases)
            m["plain_cpu"].append(plain_cpu / a.cases)
            m["array_cpu"].append(array_cpu / a.cases)
            # The fixed costs alone, 5 times each per round (their medians).
            for key, args in (("start", [bruce, "--version"]), ("skip", [bruce, "campaign", "run", d, "--case", "0"]),
                              ("skip_big", [bruce, "campaign", "run", big, "--case", "0"])):
                runs = [timed(args) for _ in range(5)]
                m[key].append(statistics.median(x[0] for x in runs))
                m[key + "_cpu"].append(statistics.median(x[1] for x in runs))
            shutil.rmtree(d)
        ratio = [b / a_ for a_, b in zip(m["j1"], m["j2"])]
        over = [100 * (y - x) / x for x, y in zip(m["plain"], m["array"])]
        over_cpu = [100 * (y - x) / x for x, y in zip(m["plain_cpu"], m["array_cpu"])]
        print(f"- load average at end: {load()}")
        print()
        print("| measure | median (min .. max) over the rounds | target |")
        print("| --- | --- | --- |")
        print(f"| `--local -j 1` [cases/min] | {spread(m['j1'], '{:.1f}')} | |")
        print(f"| `--local -j 2` [cases/min] | {spread(m['j2'], '{:.1f}')} | |")
        print(f"| speed-up `-j 2` / `-j 1` (per round) | **{spread(ratio, '{:.2f}')}x** | >= 1.9x |")
        print(f"| plain run, per case: wall [s] | {spread(m['plain'])} | |")
        print(f"| array path (`campaign run --case N`), per case: wall [s] | {spread(m['array'])} | |")
        print(f"| overhead of the array path, wall (per round) | **{spread(over, '{:+.1f}')} %** | <= 5 % |")
        print(f"| plain run, per case: CPU [s] | {spread(m['plain_cpu'])} | |")
        print(f"| array path, per case: CPU [s] | {spread(m['array_cpu'])} | |")
        print(f"| overhead of the array path, CPU (per round) | {spread(over_cpu, '{:+.1f}')} % | |")
        print(f"| fixed: start-up (`bruce --version`), wall / CPU [ms] | {spread([1e3 * x for x in m['start']], '{:.1f}')}"
              f" / {spread([1e3 * x for x in m['start_cpu']], '{:.1f}')} | |")
        print(f"| fixed: runner on a finished case, {a.cases}-case plan, wall / CPU [ms] |"
              f" {spread([1e3 * x for x in m['skip']], '{:.1f}')} / {spread([1e3 * x for x in m['skip_cpu']], '{:.1f}')} | |")
        print(f"| fixed: runner on a finished case, 1152-case plan, wall / CPU [ms] |"
              f" {spread([1e3 * x for x in m['skip_big']], '{:.1f}')} / {spread([1e3 * x for x in m['skip_big_cpu']], '{:.1f}')} | |")
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
