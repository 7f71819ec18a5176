#!/usr/bin/env python3
"""Value maps of `bruce campaign collect` side by side as one Markdown table.

    scripts/value-map-table.py LABEL=CAMPAIGN_DIR ... [--percent]

Reads each CAMPAIGN_DIR/map.csv (a value map: one x column, one y column; docs/campaigns.md) and prints
one row per x value, one column per campaign (its y, times 100 with --percent). Runs nothing.
"""
import argparse
import csv
import os
import sys


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("maps", nargs="+", help="LABEL=CAMPAIGN_DIR")
    ap.add_argument("--percent", action="store_true")
    args = ap.parse_args()
    cols, val, xs, xname = [], {}, [], None
    for spec in args.maps:
        if "=" not in spec:
            ap.error(f"{spec}: expected LABEL=CAMPAIGN_DIR")
        label, d = spec.split("=", 1)
        try:
            with open(os.path.join(d, "map.csv")) as f:
                rows = list(csv.reader(f))
        except OSError as e:
            sys.exit(f"value-map-table: {d}/map.csv: {e.strerror}")
        head = rows[0]
        if len(head) < 3 or head[0] != "series":
            sys.exit(f"value-map-table: {d}/map.csv is not a value map (series, x, y, ...)")
        xname = xname or head[1]
        cols.append(label)
        for r in rows[1:]:
            x = float(r[1])
            if x not in xs:
                xs.append(x)
            y = float(r[2])
            val[(label, x)] = 100 * y if args.percent else y
    print("| factor on the nominal | " + " | ".join(cols) + " |")
    print("|---|" + "---|" * len(cols))
    for x in sorted(xs):
        cells = [f"{val[(c, x)]:.2f}" if (c, x) in val else "-" for c in cols]
        print(f"| {x:g} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
