#!/usr/bin/env python3
"""Side-by-side table of several runs of scripts/largest-impulse.py (docs/psc.md section 11).

    scripts/largest-impulse-table.py LABEL=OUT/largest_impulse.csv[:LOOP,LOOP] ... [--reference LABEL:LOOP]

Each argument names a largest_impulse.csv and a label for its columns; `:LOOP,...` keeps only those
loops (verified, inside, psc, cic). Prints a markdown table, one row per direction, one column per
(label, loop): the largest impulse [N s] that succeeded below the first that did not; with --reference
(default: the first file's cic loop) each column is followed by whether it is >= the reference, and a last
row counts the directions where it is. Runs nothing.
"""
import argparse
import csv
import sys


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+", help="LABEL=PATH[:LOOP,LOOP]")
    ap.add_argument("--reference", default=None, help="LABEL:LOOP the columns are compared with")
    args = ap.parse_args()
    cols, values, dirs = [], {}, []
    for spec in args.runs:
        if "=" not in spec:
            ap.error(f"{spec}: expected LABEL=PATH[:LOOP,...]")
        label, rest = spec.split("=", 1)
        path, keep = (rest.rsplit(":", 1) + [""])[:2] if ":" in rest else (rest, "")
        keep = [k for k in keep.split(",") if k]
        try:
            rows = list(csv.DictReader(open(path)))
        except OSError as e:
            sys.exit(f"largest-impulse-table: {path}: {e.strerror}")
        for r in rows:
            lp = r["loop"]
            if keep and lp not in keep:
                continue
            d = float(r["direction[deg]"])
            if d not in dirs:
                dirs.append(d)
            key = (label, lp)
            if key not in cols:
                cols.append(key)
            values[(key, d)] = float(r["largest_recovered[N s]"])
    if not cols:
        sys.exit("largest-impulse-table: no rows")
    ref = None
    if args.reference:
        lab, lp = args.reference.split(":", 1)
        ref = (lab, lp)
    else:
        ref = next((c for c in cols if c[1] == "cic"), None)
    if ref is not None and ref not in cols:
        ap.error(f"--reference {ref[0]}:{ref[1]} is not a column")
    dirs.sort()
    head = ["direction [deg]"]
    for c in cols:
        head.append(f"{c[0]} {c[1]}")
        if ref is not None and c != ref:
            head.append(">= ref?")
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    count = {c: 0 for c in cols}
    for d in dirs:
        cells = [f"{d:g}"]
        for c in cols:
            v = values.get((c, d))
            cells.append("-" if v is None else f"{v:.3f}")
            if ref is not None and c != ref:
                rv = values.get((ref, d))
                ok = v is not None and rv is not None and v >= rv
                count[c] += ok
                cells.append("yes" if ok else "no")
        print("| " + " | ".join(cells) + " |")
    if ref is not None:
        cells = [f"directions >= {ref[0]} {ref[1]}"]
        for c in cols:
            cells.append("")
            if c != ref:
                cells.append(f"{count[c]} of {len(dirs)}")
        print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
