#!/usr/bin/env python3
"""The PSC region of a `bruce verify` campaign as a Markdown table of cell letters.

    scripts/psc-region-table.py CAMPAIGN_DIR [SERIES]     (after `bruce campaign collect CAMPAIGN_DIR`)

Reads CAMPAIGN_DIR/table.csv; one row per direction, one column per value of the SERIES axis (default
k-scale; e.g. plant.link_mass_scale), the impulses left to right
(a case not run is '.'). Per cell, from summary.json's result (docs/psc.md sections 9 and 10):
  o  no violation, recovered
  s  violated only by the class outside the law's assumptions (a contact sliding, touching down or lifting
     off in the window) or the trial criterion, no violating window inside them; recovered
  v  violating windows inside the assumptions, every one flagged (saturation, infeasible force); recovered
  V  violating windows with no flag (the claim); recovered
  F  fell
"""
import csv
import os
import sys


def letter(r):
    if r["exit_code"] == "":
        return "."
    yes = ("1", "true")  # collect writes booleans as 0 / 1
    if r["summary.result.fell"] in yes:
        return "F"
    if r["summary.result.violated"] not in yes:
        return "o"
    if int(r["summary.result.violations.no_flag"] or 0) > 0:
        return "V"
    inside = r.get("summary.result.inside_assumptions.violated", "")
    if inside in ("0", "false"):
        return "s"
    if inside == "" and r["summary.result.verdict"].startswith("violated: 0 of"):
        return "s"  # no contact event and no violating window: the trial criterion alone
    return "v"


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    series = sys.argv[2] if len(sys.argv) == 3 else "k-scale"
    label = "K x" if series == "k-scale" else series + " ="
    with open(os.path.join(sys.argv[1], "table.csv")) as f:
        rows = list(csv.DictReader(f))
    if rows and series not in rows[0]:
        sys.exit(f"psc-region-table: {sys.argv[1]}/table.csv has no column {series}")
    ks = sorted({float(r[series]) for r in rows})
    ds = sorted({float(r["direction[deg]"]) for r in rows})
    imps = sorted({float(r["impulse[N s]"]) for r in rows})
    cell = {(float(r[series]), float(r["direction[deg]"]), float(r["impulse[N s]"])): letter(r) for r in rows}
    print("| direction [deg] | " + " | ".join(f"{label} {k:g}" for k in ks) + " |")
    print("|---|" + "---|" * len(ks))
    for d in ds:
        print(f"| {d:g} | " + " | ".join("`" + " ".join(cell.get((k, d, i), ".") for i in imps) + "`" for k in ks)
              + " |")
    n = {c: sum(1 for v in cell.values() if v == c) for c in "osvVF."}
    print(f"\nimpulses {', '.join(f'{i:g}' for i in imps)} N s; cells: " + ", ".join(f"{c} {n[c]}" for c in "osvVF."))


if __name__ == "__main__":
    main()
