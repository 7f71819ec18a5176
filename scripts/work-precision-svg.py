#!/usr/bin/env python3
"""Work-precision figure from bench_integrators --json (and bench_vs_mujoco --json): max CoM error
against each program's reference (log) over wall time (log), one polyline per integrator, each
point labelled with its rtol (bench_integrators) or its step in seconds (bench_vs_mujoco).

usage: scripts/work-precision-svg.py [--cpu] [--zmp] RUN.json [RUN.json ...] OUT.svg
  --cpu  over the CPU time of the trial (run.cpu_time_s; the load-robust figure on a shared machine)
  --zmp  the max ZMP error instead of the CoM's (bench_integrators only)
"""
import json
import math
import sys


def main(srcs, dst, cpu=False, zmp=False):
    runs = [json.load(open(s)) for s in srcs]
    src = ", ".join(srcs)
    j = runs[0]
    series = {}
    for t in [t for r in runs for t in r["trials"]]:
        err = t.get("max_zmp_error_m" if zmp else "max_com_error_m")
        wall = t["run"].get("cpu_time_s") if cpu else t["run"]["wall_time_s"]
        if err is None or wall is None or t["run"]["failed"] or t["run"]["budget_hit"] or err <= 0 or wall <= 0:
            continue
        series.setdefault(t["name"], []).append((wall, 1e3 * err, t["rtol"]))
    pts = [p for s in series.values() for p in s]
    if not pts:
        sys.exit("work-precision-svg: no complete trial with an error in " + src)
    W, H, L, R, T, B = 640, 420, 70, 150, 30, 50
    lx0, lx1 = math.floor(math.log10(min(p[0] for p in pts))), math.ceil(math.log10(max(p[0] for p in pts)))
    ly0, ly1 = math.floor(math.log10(min(p[1] for p in pts))), math.ceil(math.log10(max(p[1] for p in pts)))
    lx1, ly1 = max(lx1, lx0 + 1), max(ly1, ly0 + 1)
    X = lambda w: L + (math.log10(w) - lx0) / (lx1 - lx0) * (W - L - R)
    Y = lambda e: H - B - (math.log10(e) - ly0) / (ly1 - ly0) * (H - T - B)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="11">',
           f'<rect width="{W}" height="{H}" fill="white"/>']
    for d in range(lx0, lx1 + 1):
        x = X(10 ** d)
        out.append(f'<line x1="{x:.1f}" y1="{T}" x2="{x:.1f}" y2="{H - B}" stroke="#ddd"/>')
        out.append(f'<text x="{x:.1f}" y="{H - B + 15}" text-anchor="middle">1e{d}</text>')
    for d in range(ly0, ly1 + 1):
        y = Y(10 ** d)
        out.append(f'<line x1="{L}" y1="{y:.1f}" x2="{W - R}" y2="{y:.1f}" stroke="#ddd"/>')
        out.append(f'<text x="{L - 5}" y="{y + 4:.1f}" text-anchor="end">1e{d}</text>')
    out.append(f'<text x="{(L + W - R) / 2}" y="{H - 12}" text-anchor="middle">{"CPU" if cpu else "wall"} time of the 2 s trial [s]</text>')
    out.append(f'<text x="15" y="{(T + H - B) / 2}" text-anchor="middle" transform="rotate(-90 15 {(T + H - B) / 2})">'
               f'max {"ZMP" if zmp else "CoM"} error vs reference [mm]</text>')
    colours = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"]
    for k, (name, s) in enumerate(sorted(series.items())):
        c = colours[k % len(colours)]
        s.sort(key=lambda p: -p[2])  # along the tolerance or step, coarse to fine
        out.append('<polyline fill="none" stroke="%s" points="%s"/>' % (c, " ".join(f"{X(w):.1f},{Y(e):.1f}" for w, e, _ in s)))
        for w, e, rt in s:
            out.append(f'<circle cx="{X(w):.1f}" cy="{Y(e):.1f}" r="3" fill="{c}"/>')
            out.append(f'<text x="{X(w) + 5:.1f}" y="{Y(e) - 4:.1f}" fill="{c}">{rt:g}</text>')
        out.append(f'<text x="{W - R + 10}" y="{T + 15 + 16 * k}" fill="{c}">{name}</text>')
    refs = "; ".join(f'{r.get("reference", {}).get("name", "?")} {r.get("reference", {}).get("rtol", "?")}' for r in runs)
    out.append(f'<text x="{L}" y="{T - 10}">references: {refs}; '
               f'{j["machine"]["date_utc"]}, load {j["machine"]["load_average_start"]}</text>')
    out.append("</svg>")
    open(dst, "w").write("\n".join(out) + "\n")


if __name__ == "__main__":
    flags = [a for a in sys.argv[1:] if a.startswith("--")]
    files = [a for a in sys.argv[1:] if not a.startswith("--")]
    if len(files) < 2 or any(f not in ("--cpu", "--zmp") for f in flags):
        sys.exit(__doc__)
    main(files[:-1], files[-1], cpu="--cpu" in flags, zmp="--zmp" in flags)
