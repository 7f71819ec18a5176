#!/usr/bin/env python3
"""The ablation of the hardware-like truth (issue 16 item 3): each difference alone and all together.

usage: scripts/hardware-ablation.py [--bruce build/bin/bruce] [--out out/ablation] [--jobs 2]
                                    [--only ROW[,ROW...]] [--table-only]

Per row one truth (a plant written by scripts/make-hardware-plant.py --only, and the run
configuration of its sensing) and one export evaluated on it with `bruce evaluate` (no random
pushes): the improvement on the truth (time-indexed and triggered), the transfer gap (training
model minus truth, both under the row's sensing) and the settling change. Where the difference is
on the truth only (nothing identifies it), the export is the nominal pipeline's; where it changes
the hanging log the identification reads (K/D/J, the friction law, the backlash), the row
re-identifies: `bruce pipeline --record --truth PLANT` (record on that truth with ROS34PW2 at rtol
1e-4 as --hardware does, identify with the dead-band spring law offered (`--backlash auto`, as --hardware
does), train, evaluate); the sensing rows use an export trained under robot sensing (`bruce pipeline --sensing
robot`), since an oracle export's trigger rule fires on the estimator's noise. The row "all" is
`bruce pipeline --hardware`. Writes OUT/ablation.json, OUT/ablation.md (the table of RESULTS.md)
and OUT/ablation.svg (the figure); every run folder stays under OUT. --table-only rebuilds the
table and the figure from the run folders already there.
"""
import argparse
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

# name, label, plant differences (make-hardware-plant.py --only; None: the nominal plant.yaml),
# sensing (oracle | robot | robot-imu), export: nominal | robot | reidentify | hardware
ROWS = [
    ("none", "none (nominal truth)", None, "oracle", "nominal"),
    ("mass", "mass +0.35 kg on the torso", "mass", "oracle", "nominal"),
    ("kdj", "K, D, J drawn +-25 %", "kdj", "oracle", "reidentify"),
    ("friction", "sharp Coulomb + Stribeck friction", "friction", "oracle", "reidentify"),
    ("backlash", "backlash 0.003 rad", "backlash", "oracle", "reidentify"),
    ("ground", "ground mu 0.5, softer contact", "ground", "oracle", "nominal"),
    ("sensing", "delay + sensor noise (robot sensing)", None, "robot", "robot"),
    ("imu", "... + IMU mounted 1 deg off", None, "robot-imu", "robot"),
    ("all", "all together (pipeline --hardware)", "mass,kdj,friction,backlash,ground", "robot-imu", "hardware"),
]


def run(cmd, log):
    print("+", " ".join(cmd), flush=True)
    with open(log, "w") as f:
        r = subprocess.run(cmd, cwd=ROOT, stdout=f, stderr=subprocess.STDOUT)
    if r.returncode not in (0, 1):
        sys.exit(f"hardware-ablation: {' '.join(cmd)} exited {r.returncode} (see {log})")


def config_for(out, sensing):
    """A run configuration: stand_push.yaml with the row's sensing (absolute paths)."""
    if sensing == "oracle":
        return os.path.join(ROOT, "data/configs/stand_push.yaml")
    params = "data/bruce/sensing.yaml" if sensing == "robot" else "data/bruce/sensing_hardware.yaml"
    src = open(os.path.join(ROOT, "data/configs/stand_push.yaml")).read()
    path = os.path.join(out, f"config_{sensing}.yaml")
    text = src.replace("../bruce/", os.path.join(ROOT, "data/bruce") + "/")
    text += f"\n# hardware-ablation.py: the row's sensing\nsensing:\n  mode: robot\n  params: {os.path.join(ROOT, params)}\n  seed: 1\n"
    open(path, "w").write(text)
    return path


def plant_for(out, only):
    if only is None:
        return os.path.join(ROOT, "data/bruce/plant.yaml")
    if only == "mass,kdj,friction,backlash,ground":
        return os.path.join(ROOT, "data/bruce/plant_hardware.yaml")
    path = os.path.join(out, f"plant_{only.replace(',', '_')}.yaml")
    subprocess.run([sys.executable, os.path.join(HERE, "make-hardware-plant.py"), "--seed", "1", "--only", only,
                    os.path.join(ROOT, "data/bruce/plant.yaml"), path], check=True, stdout=subprocess.DEVNULL)
    return path


def row_figures(ev):
    t = ev["truth"]
    return {
        "improvement_time_indexed": t["improvement_time_indexed"],
        "improvement_triggered": t["improvement_triggered"],
        "improvement_training_model": ev["model"]["improvement_time_indexed"] if ev.get("model") else None,
        "transfer_gap": ev["transfer_gap"]["time_indexed"],
        "com_peak_baseline_mm": 1e3 * t["baseline"]["com_peak_m"],
        "settling_baseline_s": ev["settling"]["baseline_s"],
        "settling_compensated_s": ev["settling"]["time_indexed_s"],
        "settling_change_s": ev["settling"]["change_time_indexed_s"],
        "fell": bool(t["baseline"]["fell"] or t["time_indexed"]["fell"] or t["triggered"]["fell"]),
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bruce", default=os.path.join(ROOT, "build/bin/bruce"))
    ap.add_argument("--out", default=os.path.join(ROOT, "out/ablation"))
    ap.add_argument("--jobs", default="2")
    ap.add_argument("--only", default=None, help="rows to run (default all): " + ", ".join(r[0] for r in ROWS))
    ap.add_argument("--table-only", action="store_true")
    a = ap.parse_args()
    out = os.path.abspath(a.out)
    os.makedirs(out, exist_ok=True)
    names = [r[0] for r in ROWS]
    only = names if a.only is None else a.only.split(",")
    for n in only:
        if n not in names:
            ap.error(f"--only: unknown row '{n}' (one of {', '.join(names)})")
    B, j = os.path.abspath(a.bruce), ["--jobs", a.jobs]
    exports = {"nominal": os.path.join(out, "pipeline_nominal"), "robot": os.path.join(out, "pipeline_robot"),
               "hardware": os.path.join(out, "pipeline_hardware")}
    if not a.table_only:
        need = {ROWS[names.index(n)][4] for n in only}
        if "nominal" in need and not os.path.exists(os.path.join(exports["nominal"], "summary.json")):
            run([B, "pipeline", "--out", exports["nominal"], "--random-push", "1"] + j, exports["nominal"] + ".log")
        if "robot" in need and not os.path.exists(os.path.join(exports["robot"], "summary.json")):
            run([B, "pipeline", "--sensing", "robot", "--out", exports["robot"], "--random-push", "1"] + j,
                exports["robot"] + ".log")
        if "hardware" in need and not os.path.exists(os.path.join(exports["hardware"], "summary.json")):
            run([B, "pipeline", "--hardware", "--out", exports["hardware"], "--random-push", "1"] + j,
                exports["hardware"] + ".log")
        for name, label, diffs, sensing, export in ROWS:
            if name not in only:
                continue
            plant, cfg = plant_for(out, diffs), config_for(out, sensing)
            d = os.path.join(out, name)
            if export == "reidentify":  # record on this truth, identify, train, evaluate
                run([B, "pipeline", "--record", "--truth", plant, "--truth-config", cfg, "--out", d,
                     "--record-integrator", "ros34pw2", "--record-rtol", "1e-4", "--backlash", "auto",
                     "--random-push", "1"] + j,
                    d + ".log")
                continue
            if export == "hardware":
                continue  # its evaluate is the pipeline's
            run([B, "evaluate", "--compensation", os.path.join(exports[export], "train"), "--plant", plant,
                 "--config", cfg, "--random-push", "0", "--out", os.path.join(d, "evaluate")] + j, d + ".log")
    rows = []
    for name, label, diffs, sensing, export in ROWS:
        ev_dir = os.path.join(exports["hardware"] if export == "hardware" else os.path.join(out, name), "evaluate")
        f = os.path.join(ev_dir, "summary.json")
        if not os.path.exists(f):
            continue
        r = {"row": name, "difference": label, "plant": diffs or "nominal", "sensing": sensing,
             "export": export, "evaluate": os.path.relpath(ev_dir, out)}
        r.update(row_figures(json.load(open(f))))
        rows.append(r)
    json.dump({"rows": rows, "definitions": {
        "improvement": "(peak_1 - peak) / (peak_1 - e_ss_1), CoM x, on the row's truth (bruce evaluate)",
        "transfer_gap": "improvement on the training model minus on the truth, both under the row's sensing",
        "settling_change": "5 % settling time, compensated (time-indexed) minus uncompensated, on the truth"}},
        open(os.path.join(out, "ablation.json"), "w"), indent=1)
    write_table(rows, os.path.join(out, "ablation.md"))
    write_svg(rows, os.path.join(out, "ablation.svg"))
    print(f"hardware-ablation: {len(rows)} rows -> {out}/ablation.md, ablation.svg, ablation.json")


def pct(v):
    return "n/a" if v is None else f"{100 * v:.2f} %"


def secs(v):
    return "not settled" if v is None else f"{v:.3f}"


def write_table(rows, path):
    src = {"nominal": "nominal export", "robot": "robot-sensing export", "reidentify": "re-identified",
           "hardware": "pipeline --hardware"}
    lines = ["| difference | export | CoM peak, none [mm] | improvement on the truth, time-indexed / triggered "
             "| transfer gap [points] | settling none -> compensated [s] | change [s] |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        gap = "n/a" if r["transfer_gap"] is None else f"{100 * r['transfer_gap']:+.2f}"
        ch = "n/a" if r["settling_change_s"] is None else f"{r['settling_change_s']:+.3f}"
        lines.append(f"| {r['difference']} | {src[r['export']]} | {r['com_peak_baseline_mm']:.3f} | "
                     f"{pct(r['improvement_time_indexed'])} / {pct(r['improvement_triggered'])} | {gap} | "
                     f"{secs(r['settling_baseline_s'])} -> {secs(r['settling_compensated_s'])} | {ch} |")
    open(path, "w").write("\n".join(lines) + "\n")


def write_svg(rows, path):
    """Three horizontal bar panels per row: improvement [%], transfer gap [points], settling change [s]."""
    W, row_h, left, top = 900, 26, 270, 40
    def scaled(key, k):
        return lambda r: None if r[key] is None else k * r[key]

    panels = [("improvement on the truth [%]", scaled("improvement_time_indexed", 100), "#3a6ea5"),
              ("transfer gap [points]", scaled("transfer_gap", 100), "#c0504d"),
              ("settling change [s]", scaled("settling_change_s", 1), "#9bbb59")]
    pw = (W - left - 20) / len(panels)
    H = top + row_h * len(rows) + 40
    s = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">',
         f'<rect width="{W}" height="{H}" fill="white"/>',
         '<text x="10" y="18" font-size="14">Hardware-like truth, each difference alone and all together '
         '(scripts/hardware-ablation.py)</text>']
    for i, r in enumerate(rows):
        y = top + row_h * i
        s.append(f'<text x="{left - 6}" y="{y + 17}" text-anchor="end">{r["difference"]}</text>')
    for p, (title, val, colour) in enumerate(panels):
        x0 = left + p * pw
        raw = [val(r) for r in rows]  # None: not settled (no change to draw)
        vals = [0.0 if v is None else v for v in raw]
        lo, hi = min(0.0, min(vals)), max(0.0, max(vals))
        span = (hi - lo) or 1.0
        zx = x0 + 10 + (0 - lo) / span * (pw - 60)
        s.append(f'<text x="{x0 + pw / 2}" y="{top - 8}" text-anchor="middle">{title}</text>')
        s.append(f'<line x1="{zx:.1f}" y1="{top}" x2="{zx:.1f}" y2="{top + row_h * len(rows)}" stroke="#444"/>')
        for i, v in enumerate(vals):
            y = top + row_h * i + 4
            if raw[i] is None:
                s.append(f'<text x="{zx + 3:.1f}" y="{y + 13}" font-size="10">n/a (not settled)</text>')
                continue
            x1 = x0 + 10 + (v - lo) / span * (pw - 60)
            s.append(f'<rect x="{min(zx, x1):.1f}" y="{y}" width="{abs(x1 - zx):.1f}" height="{row_h - 8}" '
                     f'fill="{colour}"/>')
            s.append(f'<text x="{max(zx, x1) + 3:.1f}" y="{y + 13}" font-size="10">{v:+.2f}</text>')
    s.append("</svg>")
    open(path, "w").write("\n".join(s) + "\n")


if __name__ == "__main__":
    main()
