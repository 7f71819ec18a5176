#!/usr/bin/env python3
"""`bruce view` as a person sees it (scenario suite; packages: scripts/install-deps.sh --scenario).

  html        headless Chromium opens replay.html from disk (no server) at the push; the
              screenshot must show the robot, the CoM, the ZMP / support polygon and the push
              arrow in their colours, the robot as a figure of plausible height in the frame;
  visualizer  Simbody's Visualizer replays the same run under Xvfb; a frame grabbed with xwd must
              show the robot's skeleton colour over the sky and ground;
  report      headless Chromium opens the run folder's report.html from disk: the screenshot must
              show the figure's lines in their colours, the push marker and the summary table's text.

Pixel counts, not file checks: a blank page, a page whose script failed or a window that shows
nothing fails. Usage: test_scenario_view.py BRUCE_EXE WORK_DIR {html|visualizer}. Exit 77 when
the tool the check needs is not installed (ctest reports it as skipped).
"""

import os
import shutil
import struct
import subprocess
import sys
import time
import zlib

SKIP = 77
ROBOT, COM, ZMP, PUSH = (220, 61, 41), (31, 89, 230), (20, 171, 61), (255, 150, 0)


def read_png(path):
    """8-bit RGB / RGBA, non-interlaced PNG -> (width, height, rows of (r, g, b))."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, w = 8, b"", 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and ctype in (2, 6) and interlace == 0, "unsupported PNG"
            bpp = 3 if ctype == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw = zlib.decompress(idat)
    stride = w * bpp
    rows, prev = [], bytearray(stride)
    for y in range(h):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for x in range(stride):
            a = line[x - bpp] if x >= bpp else 0
            b = prev[x]
            c = prev[x - bpp] if x >= bpp else 0
            if f == 1:
                line[x] = (line[x] + a) & 255
            elif f == 2:
                line[x] = (line[x] + b) & 255
            elif f == 3:
                line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append([tuple(line[i:i + 3]) for i in range(0, stride, bpp)])
        prev = line
    return w, h, rows


def read_xwd(path):
    """ZPixmap XWD of 24/32 bits per pixel (what `xwd -root` writes on Xvfb) -> (w, h, rows)."""
    data = open(path, "rb").read()
    f = struct.unpack(">25I", data[:100])
    header_size, fmt, width, height = f[0], f[2], f[4], f[5]
    byte_order, bpp, bpl = f[7], f[11], f[12]
    masks, ncolors = f[14:17], f[19]
    assert fmt == 2 and bpp in (24, 32), "unsupported XWD"
    shifts = [(m & -m).bit_length() - 1 for m in masks]
    off = header_size + 12 * ncolors
    step, endian = bpp // 8, "<" if byte_order == 0 else ">"
    rows = []
    for y in range(height):
        line = data[off + y * bpl:off + y * bpl + width * step]
        row = []
        for x in range(width):
            px = line[x * step:(x + 1) * step]
            v = int.from_bytes(px, "little" if endian == "<" else "big")
            row.append(tuple((v & m) >> s for m, s in zip(masks, shifts)))
        rows.append(row)
    return width, height, rows


def near(p, c, tol):
    return abs(p[0] - c[0]) <= tol and abs(p[1] - c[1]) <= tol and abs(p[2] - c[2]) <= tol


def census(rows, colour, tol):
    """Pixel count and bounding box (x0, y0, x1, y1) of the pixels near a colour."""
    n, box = 0, [1 << 30, 1 << 30, -1, -1]
    for y, row in enumerate(rows):
        for x, p in enumerate(row):
            if near(p, colour, tol):
                n += 1
                box = [min(box[0], x), min(box[1], y), max(box[2], x), max(box[3], y)]
    return n, box


def run(cmd, **kw):
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **kw)
    if r.returncode != 0:
        raise SystemExit(f"failed ({r.returncode}): {' '.join(cmd)}\n{r.stdout}")
    return r.stdout


def simulated_run(bruce, work):
    out = os.path.abspath(os.path.join(work, "run"))
    shutil.rmtree(out, ignore_errors=True)
    # 1 s settling, the push at 1.5 s, 0.5 s of recovery; from the source folder (ctest's
    # working directory), where the default configuration's relative paths point.
    run([bruce, "simulate", "--duration", "2.0", "--out", out])
    return out


def check(name, ok, detail):
    print(f"{'ok  ' if ok else 'FAIL'} {name}: {detail}")
    return ok


def find_chromium():
    """The headless browser, or None (with the skip message printed)."""
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if not chromium:
        print("skipped: chromium not installed (scripts/install-deps.sh --scenario)")
    return chromium


def screenshot(chromium, page, shot, size, fragment, work):
    """Headless Chromium's screenshot of the page from disk (a file:// URL, no server) at size "W,H"."""
    run([chromium, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", f"--window-size={size}",
         f"--screenshot={shot}", f"file://{os.path.abspath(page)}{fragment}"], cwd=work, timeout=120)


def test_html(bruce, work):
    chromium = find_chromium()
    if not chromium:
        return SKIP
    out = simulated_run(bruce, work)
    run([bruce, "view", out, "--html"], cwd=work)
    page = os.path.join(out, "replay.html")
    shot = os.path.join(work, "replay.png")
    if os.path.exists(shot):
        os.remove(shot)
    # Paused at the push (1.5 s + 4 ms): the arrow is drawn.
    screenshot(chromium, page, shot, "900,650", "#t=1.504&paused", work)
    w, h, rows = read_png(shot)
    rows = rows[45:]  # below the control bar and its colour key
    h -= 45
    robot, rbox = census(rows, ROBOT, 30)
    com, _ = census(rows, COM, 30)
    zmp, _ = census(rows, ZMP, 30)
    push, _ = census(rows, PUSH, 30)
    ok = check("robot pixels", robot > 3000, f"{robot} of {w * h}, box {rbox}")
    ok &= check("robot height", rbox[3] - rbox[1] > 0.5 * h, f"{rbox[3] - rbox[1]} px of {h}")
    ok &= check("CoM pixels", com > 60, str(com))
    ok &= check("ZMP / support pixels", zmp > 100, str(zmp))
    ok &= check("push arrow pixels", push > 100, str(push))
    # After the push window the arrow is gone, the robot is still there.
    shot2 = os.path.join(work, "replay_late.png")
    screenshot(chromium, page, shot2, "900,650", "#t=1.9&paused", work)
    rows2 = read_png(shot2)[2][45:]
    ok &= check("no arrow after the push", census(rows2, PUSH, 30)[0] < 20, str(census(rows2, PUSH, 30)[0]))
    ok &= check("robot after the push", census(rows2, ROBOT, 30)[0] > 3000, str(census(rows2, ROBOT, 30)[0]))
    return 0 if ok else 1


def test_report(bruce, work):
    chromium = find_chromium()
    if not chromium:
        return SKIP
    out = simulated_run(bruce, work)
    page = os.path.join(out, "report.html")
    if not check("report.html written by the run", os.path.exists(page), page):
        return 1
    shot = os.path.join(work, "report.png")
    if os.path.exists(shot):
        os.remove(shot)
    screenshot(chromium, page, shot, "1000,1400", "", work)
    w, h, rows = read_png(shot)
    # The figure's first two series (svg_plot.cpp's kColours), the push marker, and dark text
    # (the title and the summary table) below the figure.
    blue, bbox = census(rows, (31, 119, 180), 40)
    red, _ = census(rows, (214, 39, 40), 40)
    marker, _ = census(rows, (224, 128, 0), 40)
    text_rows = rows[bbox[3] + 60:] if bbox[3] > 0 else rows
    text, _ = census(text_rows, (0, 0, 0), 90)
    ok = check("first series (CoM x) pixels", blue > 400, f"{blue}, box {bbox}")
    ok &= check("second series (CoM y) pixels", red > 400, str(red))
    ok &= check("push marker pixels", marker > 60, str(marker))
    ok &= check("summary table text below the figure", text > 2000, str(text))
    return 0 if ok else 1


def children(pid):
    """Process ids whose parent is pid (from /proc)."""
    out = []
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open(f"/proc/{d}/stat") as f:
                    if int(f.read().rsplit(")", 1)[1].split()[1]) == pid:
                        out.append(int(d))
            except (OSError, ValueError, IndexError):
                pass
    return out


def test_visualizer(bruce, work):
    xvfb, xwd = shutil.which("Xvfb"), shutil.which("xwd")
    if not xvfb or not xwd:
        print("skipped: Xvfb or xwd not installed (scripts/install-deps.sh --scenario)")
        return SKIP
    out = simulated_run(bruce, work)
    # A free display of our own: high numbers, no lock file, and the server still up after 2 s (a
    # low number like :0 may be answered by another X server on the machine's abstract socket).
    import random
    server, display = None, None
    for n in random.Random(os.getpid()).sample(range(300, 900), 10):
        if os.path.exists(f"/tmp/.X{n}-lock") or os.path.exists(f"/tmp/.X11-unix/X{n}"):
            continue
        server = subprocess.Popen([xvfb, f":{n}", "-screen", "0", "1024x768x24", "-nolisten", "tcp"],
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(2)
        if server.poll() is None:
            display = f":{n}"
            break
    if display is None:
        print("FAIL: no Xvfb display could be started")
        return 1
    viewer = None
    try:
        print(f"Xvfb on {display}")
        env = dict(os.environ, DISPLAY=display)
        env.pop("SIMBODY_VISUALIZER_NAME", None)  # bruce view must set it itself
        log = open(os.path.join(work, "view.log"), "w")
        viewer = subprocess.Popen([bruce, "view", out, "--loop", "--seconds", "20"], env=env, cwd=work,
                                  stdout=log, stderr=subprocess.STDOUT)
        best = (0, None)
        for _ in range(8):  # the window takes a few seconds to come up on a loaded machine
            time.sleep(2)
            grab = os.path.join(work, "visualizer.xwd")
            with open(grab, "wb") as f:
                subprocess.run([xwd, "-root", "-silent", "-display", display], stdout=f, check=True)
            w, h, rows = read_xwd(grab)
            n, box = census(rows, ROBOT, 45)
            if n > best[0]:
                best = (n, box)
            if n > 500:
                break
            if viewer.poll() is not None:
                break
        n, box = best
        print(f"bruce view: {'running' if viewer.poll() is None else 'exit ' + str(viewer.returncode)}")
        ok = check("Visualizer robot pixels", n > 500, f"{n} of {w * h}, box {box}")
        ok &= check("Visualizer robot height", box is not None and box[3] - box[1] > 0.15 * h,
                    f"{(box[3] - box[1]) if box else 0} px of {h}")
        return 0 if ok else 1
    finally:
        if viewer is not None:
            # bruce view and the simbody-visualizer process it started (its child, by pid).
            pids = [viewer.pid] + children(viewer.pid)
            for pid in pids:
                try:
                    os.kill(pid, 15)
                except ProcessLookupError:
                    pass
            try:
                viewer.wait(10)
            except subprocess.TimeoutExpired:
                viewer.kill()
            print(open(os.path.join(work, "view.log")).read())
        server.terminate()
        server.wait(10)


def main():
    if len(sys.argv) != 4 or sys.argv[3] not in ("html", "visualizer", "report"):
        print(__doc__)
        return 2
    bruce, work, what = os.path.abspath(sys.argv[1]), sys.argv[2], sys.argv[3]
    os.makedirs(work, exist_ok=True)
    return {"html": test_html, "visualizer": test_visualizer, "report": test_report}[what](bruce, work)


if __name__ == "__main__":
    sys.exit(main())
