#!/usr/bin/env python3
"""The audit's residual against the integrator's tolerance (docs/psc.md section 11).

    scripts/audit-rtol.py BRUCE OUT --cases 315:0.1,45:0.55,45:0.62 [--rtols 1e-3,1e-4,1e-5,1e-6,1e-7]
                          [--substeps 1] [--formulation tank] [-- extra verify options]

Runs `bruce verify --formulation F --direction D --impulse I --audit-rtol R [--audit-substeps N]` for every
case D:I and tolerance R (the settle keeps the configuration's rtol: the same hand-over state for every R),
one after the other, and writes OUT/rtol.csv (one row per run: the strict verdict's parts from summary.json)
and OUT/rtol.md (the table, every residual also as a multiple of the run's tolerance). A residual that
shrinks with R is the integrator's error; one that does not is something else (the law, the contacts'
sub-tick exchange, the quadrature of the audit). Each R is its own trajectory: the integrator's stop times
differ, and a sliding contact is sensitive to them.
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import time


def run_case(args, d, imp, rt, extra):
    out = os.path.join(args.out, f"d{d:g}_i{imp:g}_r{rt:g}_n{args.substeps}")
    cmd = [args.bruce, "verify", "--formulation", args.formulation, "--direction", f"{d:.17g}", "--impulse",
           f"{imp:.17g}", "--audit-rtol", f"{rt:.17g}", "--out", out, "--overwrite"]
    if args.substeps > 1:
        cmd += ["--audit-substeps", str(args.substeps)]
    cmd += extra
    t0 = time.monotonic()
    c0 = os.times()
    p = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    c1 = os.times()
    wall = time.monotonic() - t0
    if p.returncode == 2 or not os.path.exists(os.path.join(out, "summary.json")):
        sys.exit(f"audit-rtol: {' '.join(cmd)} failed ({p.returncode}): {p.stderr.strip()}")
    r = json.load(open(os.path.join(out, "summary.json")))["result"]
    slip = r.get("outside_assumptions", {}).get("slip", {})
    inside = r.get("inside_assumptions", {})
    tol = r["tolerance"]["step_J"]
    return {
        "direction_deg": f"{d:g}", "impulse_Ns": f"{imp:g}", "audit_rtol": f"{rt:g}", "substeps": args.substeps,
        "exit_code": p.returncode, "fell": int(bool(r.get("fell"))), "steps": r["steps"],
        "tolerance_J": tol,
        "violations": r_violations(r),
        "violations_no_flag": r["violations"]["no_flag"],
        "violations_slip": slip.get("violations", 0),
        "worst_window_J": r["worst_step"]["rho_J"],
        "worst_slip_window_J": slip.get("worst_window_rho_J", 0.0),
        "max_R_model_J": r["max_R_model_J"],
        "trial_violated": int(bool(r["trial_violated"])),
        "max_R_model_outside_windows_J": inside.get("max_R_model_on_steps_outside_the_windows_J", ""),
        "wall_s": round(wall, 2),
        "user_s": round(c1.children_user - c0.children_user, 2),
    }


def r_violations(r):
    # summary.json holds the count of violating steps in the verdict's first number ("violated: N of M ...")
    v = r["verdict"]
    if v.startswith("violated: "):
        return int(v.split()[1])
    return 0


def main():
    argv = sys.argv[1:]
    extra = []
    if "--" in argv:
        i = argv.index("--")
        argv, extra = argv[:i], argv[i + 1:]
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("bruce")
    ap.add_argument("out")
    ap.add_argument("--cases", default="315:0.1,45:0.55,45:0.62")
    ap.add_argument("--rtols", default="1e-3,1e-4,1e-5,1e-6,1e-7")
    ap.add_argument("--substeps", type=int, default=1)
    ap.add_argument("--formulation", default="tank")
    args = ap.parse_args(argv)
    if not os.access(args.bruce, os.X_OK):
        ap.error(f"{args.bruce} is not an executable")
    try:
        cases = [(float(c.split(":")[0]), float(c.split(":")[1])) for c in args.cases.split(",") if c]
        rtols = [float(x) for x in args.rtols.split(",") if x]
    except (ValueError, IndexError):
        ap.error("--cases D:I,... and --rtols R,... are numbers")
    if not cases or not rtols or args.substeps < 1:
        ap.error("at least one case and one rtol, --substeps >= 1")
    os.makedirs(args.out, exist_ok=True)
    load0 = os.getloadavg()
    t0 = time.monotonic()
    rows = [run_case(args, d, imp, rt, extra) for (d, imp) in cases for rt in rtols]
    wall = time.monotonic() - t0
    load1 = os.getloadavg()
    with open(os.path.join(args.out, "rtol.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)

    def x(v, tol):
        return "-" if v == "" else f"{float(v):.3g} ({float(v) / tol:.2f})"

    lines = [
        f"`{' '.join(['scripts/audit-rtol.py', 'BRUCE', 'OUT'] + argv[2:] + (['--'] + extra if extra else []))}`: "
        f"{len(rows)} runs, {wall:.0f} s wall, load {load0[0]:.1f} -> {load1[0]:.1f}. Residuals in J (in "
        f"brackets: times the run's tolerance, 1 % of the push energy).", "",
        "| direction [deg] | impulse [N s] | audit rtol | tolerance [J] | violating windows (slip class) | worst "
        "window | worst slip-class window | max running sum (trial) | running sum outside the slip windows | "
        "exit | user [s] |",
        "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        tol = r["tolerance_J"]
        lines.append(
            f"| {r['direction_deg']} | {r['impulse_Ns']} | {r['audit_rtol']} | {tol:.3g} | {r['violations']} "
            f"({r['violations_slip']}) | {x(r['worst_window_J'], tol)} | {x(r['worst_slip_window_J'], tol)} | "
            f"{x(r['max_R_model_J'], tol)} | {x(r['max_R_model_outside_windows_J'], tol)} | {r['exit_code']}"
            f"{' fell' if r['fell'] else ''} | {r['user_s']} |")
    open(os.path.join(args.out, "rtol.md"), "w").write("\n".join(lines) + "\n")
    print("\n".join(lines))
    json.dump({"command": sys.argv, "wall_s": wall, "load_before": load0, "load_after": load1},
              open(os.path.join(args.out, "run.json"), "w"), indent=1)


if __name__ == "__main__":
    main()
