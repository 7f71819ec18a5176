#!/usr/bin/env python3
"""Largest impulse per push direction, by bisection, for the verified loop and plain CF-CIC.

    scripts/largest-impulse.py BRUCE OUT [--directions 8] [--lo 0.1] [--hi 1.2] [--steps 7]
                               [--settle 2] [--pre 0.5] [--window 2] [--jobs 2]
                               [--loops verified,inside,psc,cic] [--formulation tank] [-- extra options]

Per direction (0, 360/n, ... deg from +x towards +y) and loop, bisects the impulse [N s] between
--lo (must succeed) and --hi (must fail; doubled up to 3 times if it does not) in --steps halvings:

  verified  `bruce verify --formulation F`: success = exit 0 ("no violation in N steps" and recovered)
  inside    the same runs: recovered with no violating window inside the law's assumptions: the
            windows that hold a contact sliding, touching down or lifting off are the class "outside
            the law's assumptions: slip" (docs/psc.md section 10; summary.json's
            `inside_assumptions.violated`; a run without such a contact has no block: its violating
            steps count). The trial criterion is not split: probes.csv gives it (trial_violated)
  psc       the same runs' `summary.result.fell` false: the PSC loop recovers, violation or not
  cic       `bruce push --controller cic`: success = exit 0 (recovered)

Every run shares --settle, --pre, --window, the configuration and the push duration (the config's),
so the loops differ only in the controller. A fall is the project's one fall rule (scenario/run.hpp).
Exit code 3 (an integration failure) counts as not recovered, as `push --max-impulse` does.

Writes OUT/probes.csv (every run: loop, direction, impulse, exit code, fell, violated, verdict, the
saturation and dead-zone counts of verify, wall time), OUT/largest_impulse.csv (per direction and
loop: largest success, first failure, what the first failure was), OUT/largest_impulse.svg and
OUT/run.json (command, options, machine load before and after, wall time). Probe folders keep
summary.json only. `--from-csv A.csv B.csv ...` runs nothing: it merges the largest_impulse.csv of earlier
runs (a later file's loop replaces an earlier one's) into OUT/largest_impulse.{csv,svg}. Runs are deterministic: the same options give the same tables (wall times aside).
"""
import argparse
import concurrent.futures as cf
import csv
import json
import math
import os
import shutil
import subprocess
import sys
import threading
import time

CACHE = {}  # (loop run, direction, impulse) -> [done event, row]


def probe(args, loop, direction, impulse, extra):
    """Runs one case; returns its row."""
    tag = f"{loop}_d{direction:g}_i{impulse:.6f}"
    out = os.path.join(args.out, "probes", tag)
    if os.path.exists(out):
        shutil.rmtree(out)
    common = ["--settle", f"{args.settle:g}", "--pre", f"{args.pre:g}", "--window", f"{args.window:g}",
              "--direction", f"{direction:.17g}", "--impulse", f"{impulse:.17g}", "--out", out]
    if loop == "cic":
        cmd = [args.bruce, "push", "--controller", "cic"] + common + extra
    else:
        cmd = [args.bruce, "verify", "--formulation", args.formulation] + common + extra
    t0 = time.monotonic()
    r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wall = time.monotonic() - t0
    if r.returncode not in (0, 1, 3):
        sys.exit(f"largest-impulse: {' '.join(cmd)} exited {r.returncode}: {r.stderr.strip()[-400:]}")
    row = {"loop": loop, "direction_deg": direction, "impulse_Ns": impulse, "exit_code": r.returncode,
           "fell": "", "violated": "", "verdict": "", "saturated_steps": "", "dead_zone_steps": "",
           "steps": "", "limited_steps": "", "tank_min_J": "", "fell_time_s": "", "violated_inside": "",
           "trial_violated": "", "max_R_model_percent": "",
           "slip_violations": "", "slip_worst_window_J": "", "wall_s": f"{wall:.2f}"}
    summ = os.path.join(out, "summary.json")
    if os.path.exists(summ):
        with open(summ) as f:
            s = json.load(f)
        if loop == "cic":
            row["fell"] = int(bool(s["controllers"]["cic"]["fell"]))
        else:
            res = s["result"]
            row["fell"] = int(bool(res["fell"]))
            row["violated"] = int(bool(res["violated"]))
            row["verdict"] = res["verdict"]
            row["steps"] = res["steps"]
            fs = res.get("flag_steps", {})
            row["saturated_steps"] = fs.get("saturation", "")
            row["dead_zone_steps"] = fs.get("dead_zone", "")
            row["limited_steps"] = s.get("controller", {}).get("limited_steps", "")
            row["tank_min_J"] = s.get("tank", {}).get("min_J", "")
            # Inside the assumptions: the step criterion without the slip class (the trial criterion
            # is not split; a run without a contact event has no such block: its violating steps).
            inside = res.get("inside_assumptions")
            if inside:
                row["violated_inside"] = int(bool(inside["violated"]))
            else:
                v = res["verdict"]
                row["violated_inside"] = int(v.startswith("violated: ") and not v.startswith("violated: 0 of"))
            row["trial_violated"] = int(bool(res.get("trial_violated", False)))
            row["max_R_model_percent"] = res.get("max_R_model_percent_of_push_energy", "")
            slip = res.get("outside_assumptions", {}).get("slip")
            row["slip_violations"] = slip["violations"] if slip else 0
            row["slip_worst_window_J"] = slip["worst_window_rho_J"] if slip else ""
            fail = res.get("failure") or {}
            if isinstance(fail, dict):
                row["fell_time_s"] = fail.get("time_s", "")
    # Keep the summary only (the per-step CSVs of ~200 runs would fill the disk).
    for name in os.listdir(out) if os.path.isdir(out) else []:
        p = os.path.join(out, name)
        if name != "summary.json":
            shutil.rmtree(p) if os.path.isdir(p) else os.remove(p)
    return row


def success(loop, row):
    if loop == "psc":
        return row["exit_code"] in (0, 1) and row["fell"] == 0
    if loop == "inside":
        return row["exit_code"] in (0, 1) and row["fell"] == 0 and row["violated_inside"] == 0
    return row["exit_code"] == 0


def bisect(args, loop, direction, extra, rows, lock):
    """Largest success, first failure and the failing row's description for one loop and direction."""
    run_loop = "verified" if loop in ("psc", "inside") else loop  # psc, inside read the verify runs

    def ok(x):
        # verified and psc read the same verify runs: a probe one of them ran is not run again.
        key = (run_loop, direction, x)
        with lock:
            mine = key not in CACHE
            if mine:
                CACHE[key] = [threading.Event(), None]
        entry = CACHE[key]
        if mine:
            entry[1] = probe(args, run_loop, direction, x, extra)
            with lock:
                rows.append(entry[1])
            entry[0].set()
        entry[0].wait()
        return success(loop, entry[1]), entry[1]

    good, row = ok(args.lo)
    if not good:
        return 0.0, args.lo, describe(loop, row)
    lo, hi, bad = args.lo, args.hi, None
    for _ in range(4):
        good, row = ok(hi)
        if not good:
            bad = row
            break
        lo, hi = hi, 2 * hi
    if bad is None:
        return lo, math.nan, "no failure up to " + f"{lo:g}"
    for _ in range(args.steps):
        mid = 0.5 * (lo + hi)
        good, row = ok(mid)
        if good:
            lo = mid
        else:
            hi, bad = mid, row
    return lo, hi, describe(loop, bad)


def describe(loop, row):
    if row["exit_code"] == 3:
        return "integration failure"
    if row["fell"] == 1:
        return "fell"
    if loop == "inside" and row["violated_inside"] == 1:
        return "violated inside the assumptions (recovered): " + str(row["verdict"])[:80]
    if row["violated"] == 1:
        slip = f"; {row['slip_violations']} outside the assumptions (slip)" if row["slip_violations"] else ""
        return "violated (recovered): " + str(row["verdict"])[:80] + slip
    return "exit %d" % row["exit_code"]


def svg(path, table, loops, title):
    """A line chart: largest success against direction, one polyline per loop."""
    W, H, L, R, T, B = 720, 420, 70, 170, 40, 50
    dirs = sorted({d for (d, _l) in table})
    ymax = max([v[0] for v in table.values()] + [0.1])
    ymax = math.ceil(ymax * 5 + 0.5) / 5
    def X(d):
        return L + (W - L - R) * (d / 360.0)
    def Y(v):
        return H - B - (H - T - B) * (v / ymax)
    colors = {"verified": "#1b9e77", "inside": "#66a61e", "psc": "#7570b3", "cic": "#d95f02"}
    names = {"verified": "PSC tank, verified (no violation, recovered)",
             "inside": "PSC tank, verified inside, the law's assumptions (no slip), recovered",
             "psc": "PSC tank, recovered", "cic": "plain CF-CIC, recovered"}
    s = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" '
         'font-size="12">', f'<rect width="{W}" height="{H}" fill="white"/>',
         f'<text x="{W / 2:.0f}" y="22" text-anchor="middle" font-size="14">{title}</text>']
    for k in range(0, int(round(ymax * 10)) + 1, 1):
        v = k / 10
        s.append(f'<line x1="{L}" x2="{W - R}" y1="{Y(v):.1f}" y2="{Y(v):.1f}" stroke="#ddd"/>')
        s.append(f'<text x="{L - 6}" y="{Y(v) + 4:.1f}" text-anchor="end">{v:.1f}</text>')
    for d in range(0, 361, 45):
        s.append(f'<line x1="{X(d):.1f}" x2="{X(d):.1f}" y1="{T}" y2="{H - B}" stroke="#eee"/>')
        s.append(f'<text x="{X(d):.1f}" y="{H - B + 16}" text-anchor="middle">{d}</text>')
    s.append(f'<text x="{(L + W - R) / 2:.0f}" y="{H - 12}" text-anchor="middle">push direction [deg from +x '
             'towards +y]</text>')
    s.append(f'<text x="18" y="{(T + H - B) / 2:.0f}" text-anchor="middle" transform="rotate(-90 18 '
             f'{(T + H - B) / 2:.0f})">largest impulse [N s]</text>')
    s.append(f'<rect x="{L}" y="{T}" width="{W - L - R}" height="{H - T - B}" fill="none" stroke="black"/>')
    for i, lp in enumerate(loops):
        pts = [(X(d), Y(table[(d, lp)][0])) for d in dirs if (d, lp) in table]
        c = colors.get(lp, "black")
        s.append('<polyline fill="none" stroke="%s" stroke-width="2" points="%s"/>'
                 % (c, " ".join(f"{x:.1f},{y:.1f}" for x, y in pts)))
        for x, y in pts:
            s.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="3" fill="{c}"/>')
        ly = T + 16 + 34 * i
        s.append(f'<line x1="{W - R + 10}" x2="{W - R + 30}" y1="{ly}" y2="{ly}" stroke="{c}" stroke-width="2"/>')
        words = names.get(lp, lp).split(", ")
        for k, wd in enumerate(words):
            s.append(f'<text x="{W - R + 34}" y="{ly + 4 + 13 * k}" font-size="10">{wd}</text>')
    s.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(s) + "\n")


def write_table(path, table, dirs, loops):
    """OUT/largest_impulse.csv: per direction and loop, the largest success and the first failure."""
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["direction[deg]", "loop", "largest_recovered[N s]", "first_failure[N s]", "first_failure_was"])
        for d in dirs:
            for lp in loops:
                lo, hi, what = table[(d, lp)]
                w.writerow([f"{d:g}", lp, f"{lo:.6g}", "" if math.isnan(hi) else f"{hi:.6g}", what])


def main():
    argv = sys.argv[1:]
    extra = []
    if "--" in argv:
        i = argv.index("--")
        argv, extra = argv[:i], argv[i + 1:]
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("bruce")
    ap.add_argument("out")
    ap.add_argument("--directions", type=int, default=8)
    ap.add_argument("--lo", type=float, default=0.1)
    ap.add_argument("--hi", type=float, default=1.2)
    ap.add_argument("--steps", type=int, default=7)
    ap.add_argument("--settle", type=float, default=2.0)
    ap.add_argument("--pre", type=float, default=0.5)
    ap.add_argument("--window", type=float, default=2.0)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--loops", default="verified,inside,psc,cic")
    ap.add_argument("--formulation", default="tank")
    ap.add_argument("--from-csv", nargs="+", default=None)
    args = ap.parse_args(argv)
    if args.from_csv:
        table, loops, dirs = {}, [], []
        for name in args.from_csv:
            with open(name) as f:
                for r in csv.DictReader(f):
                    d, lp = float(r["direction[deg]"]), r["loop"]
                    ff = r["first_failure[N s]"]
                    table[(d, lp)] = (float(r["largest_recovered[N s]"]), float(ff) if ff else math.nan,
                                      r["first_failure_was"])
                    if lp not in loops:
                        loops.append(lp)
                    if d not in dirs:
                        dirs.append(d)
        order = [x for x in ("verified", "inside", "psc", "cic") if x in loops]
        os.makedirs(args.out, exist_ok=True)
        write_table(os.path.join(args.out, "largest_impulse.csv"), table, sorted(dirs), order)
        svg(os.path.join(args.out, "largest_impulse.svg"), table, order,
            f"Largest impulse against push direction (bisection, {args.steps} halvings; settle {args.settle:g} s, "
            f"window {args.window:g} s)")
        return
    if not os.access(args.bruce, os.X_OK):
        ap.error(f"{args.bruce} is not an executable")
    if args.directions < 1 or not (0 < args.lo < args.hi) or args.steps < 0 or args.jobs < 1:
        ap.error("--directions >= 1, 0 < --lo < --hi, --steps >= 0, --jobs >= 1")
    loops = [x for x in args.loops.split(",") if x]
    for lp in loops:
        if lp not in ("verified", "inside", "psc", "cic"):
            ap.error(f"--loops: unknown loop '{lp}' (verified, inside, psc, cic)")
    if os.path.exists(args.out) and os.listdir(args.out):
        ap.error(f"{args.out} is not empty")
    os.makedirs(os.path.join(args.out, "probes"), exist_ok=True)
    lock = threading.Lock()
    rows = []
    dirs = [360.0 * k / args.directions for k in range(args.directions)]
    load0 = os.getloadavg()
    t0 = time.monotonic()
    tasks = [(lp, d) for d in dirs for lp in loops]
    table = {}
    with cf.ThreadPoolExecutor(max_workers=args.jobs) as ex:
        futs = {ex.submit(bisect, args, lp, d, extra, rows, lock): (lp, d) for (lp, d) in tasks}
        for fu in cf.as_completed(futs):
            lp, d = futs[fu]
            table[(d, lp)] = fu.result()
            print(f"largest-impulse: {lp:8s} {d:6.1f} deg: {table[(d, lp)][0]:.4f} N s "
                  f"(first failure {table[(d, lp)][1]:.4f}: {table[(d, lp)][2]})", flush=True)
    wall = time.monotonic() - t0
    load1 = os.getloadavg()
    rows.sort(key=lambda r: (r["loop"], r["direction_deg"], r["impulse_Ns"]))
    with open(os.path.join(args.out, "probes.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    write_table(os.path.join(args.out, "largest_impulse.csv"), table, dirs, loops)
    svg(os.path.join(args.out, "largest_impulse.svg"), table, loops,
        f"Largest impulse against push direction (bisection, {args.steps} halvings; settle {args.settle:g} s, "
        f"window {args.window:g} s)")
    with open(os.path.join(args.out, "run.json"), "w") as f:
        json.dump({"command": sys.argv, "options": vars(args), "extra_options": extra, "runs": len(rows),
                   "wall_s": round(wall, 1), "loadavg_before": load0, "loadavg_after": load1,
                   "cpus": os.cpu_count()}, f, indent=2)
    print(f"largest-impulse: {len(rows)} runs in {wall:.0f} s (load average {load0[0]:.1f} -> {load1[0]:.1f})")


if __name__ == "__main__":
    main()
