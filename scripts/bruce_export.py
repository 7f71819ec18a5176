#!/usr/bin/env python3
"""Read and play a learned CF-IL-CIC compensation export (`bruce train --out DIR`) without bruce.

BRUCE's own software (Westwood Robotics' BRUCE-OP) is Python; this file lets it use an export with
the standard library only: no numpy, no compiled code. It implements the export contract and the
trigger state machine of docs/ilc.md ("Export contract", "Real-time player"), independently of the
C++ (ilc/include/bruce/ilc/player.hpp); tests/test_ilc_python_player.cpp checks that both play the
same series, bit for bit, on the same trigger input.

As a library:

    from bruce_export import read_export, Player
    exp = read_export("out/train")
    player = Player(exp)
    # every 1 ms control tick, before the CoM impedance law:
    f_x, f_y, f_z = player.step(math.hypot(com_vel_x, com_vel_y))   # [N], added to the CIC force

As a program:

    bruce_export.py info DIR                      # the export's metadata, checked
    bruce_export.py play DIR --quantity Q.csv     # one trigger quantity [m/s] per row -> f_GD^c rows
    bruce_export.py play DIR --rates V.csv        # c_dot_x, c_dot_y [m/s] per row (last two columns)

An export with the push adaptation (format_version 2, docs/ilc.md "Pushes from other directions")
rotates and scales its series into the push it sees: feed it the CoM-rate vector,
player.step_rate(com_vel_x, com_vel_y); step(quantity) then plays it unadapted.

Errors name the file and the field and exit with status 2.
"""

import argparse
import csv
import json
import math
import os
import sys

FORMAT = "bruce-compensation"
FORMAT_VERSION = 1
FORMAT_VERSION_ADAPTED = 2  # with the optional "adaptation"
MAX_BASELINE = 60
TRIGGER_QUANTITY = "com_error_rate_horizontal_norm"
CSV_HEADER = ["t_from_window_start[s]", "f_x[N]", "f_y[N]", "f_z[N]"]


class ExportError(ValueError):
    """A bad export: `file` and `field` say where."""

    def __init__(self, file, field, message):
        self.file, self.field = file, field
        where = f"{file}: '{field}': " if field else f"{file}: "
        super().__init__(where + message)


class Export:
    """What the player needs of an export, and the metadata verbatim (`meta`)."""

    def __init__(self, series, dt, start_offset, threshold, debounce, holdoff, rearm_quiet, meta):
        self.series = series  # list of (f_x, f_y, f_z) [N], one per sample from the window start
        self.dt = dt  # [s]
        self.start_offset = start_offset  # window start relative to the trigger [samples]
        self.threshold = threshold  # [m/s], strictly greater fires
        self.debounce = debounce
        self.holdoff = holdoff
        self.rearm_quiet = rearm_quiet
        self.meta = meta
        self.adaptation = None  # an Adaptation (format_version 2) or None


class Adaptation:
    """The push adaptation of a version-2 export (the C++ ilc::Adaptation)."""

    def __init__(self, mode, baseline, estimate, ref_x, ref_y, scale_min, scale_max, max_angle):
        self.mode = mode  # "rotate" or "project"
        self.baseline = baseline  # ticks before the trigger: the pre-push CoM rate
        self.estimate = estimate  # ticks after the trigger: the rate after the push
        self.ref_x, self.ref_y = ref_x, ref_y  # the training push's rate change [m/s]
        self.scale_min, self.scale_max = scale_min, scale_max
        self.max_angle = max_angle  # [rad]


def _get(obj, path, file):
    node = obj
    for key in path.split("."):
        if not isinstance(node, dict) or key not in node:
            raise ExportError(file, path, "missing")
        node = node[key]
    return node


def _number(obj, path, file):
    v = _get(obj, path, file)
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ExportError(file, path, "must be a number")
    if not math.isfinite(v):
        raise ExportError(file, path, "must be finite")
    return float(v)


def _integer(obj, path, file, lo, hi):
    v = _get(obj, path, file)
    if isinstance(v, bool) or not isinstance(v, int):
        raise ExportError(file, path, "must be an integer")
    if v < lo or v > hi:
        raise ExportError(file, path, f"must be in [{lo}, {hi}]")
    return v


def read_export(folder):
    """Reads and checks folder/compensation.json and the CSV it names; raises ExportError."""
    jpath = os.path.join(folder, "compensation.json")
    try:
        with open(jpath, encoding="utf-8") as f:
            meta = json.load(f)
    except OSError as e:
        raise ExportError(jpath, "", f"cannot read the file ({e.strerror})")
    except ValueError as e:
        raise ExportError(jpath, "", f"not valid JSON: {e}")
    if _get(meta, "format", jpath) != FORMAT:
        raise ExportError(jpath, "format", f"must be '{FORMAT}'")
    version = _integer(meta, "format_version", jpath, 1, 1 << 30)
    if version not in (FORMAT_VERSION, FORMAT_VERSION_ADAPTED):
        raise ExportError(jpath, "format_version", f"this reader knows versions {FORMAT_VERSION} and "
                          f"{FORMAT_VERSION_ADAPTED}")
    if (version == FORMAT_VERSION_ADAPTED) != ("adaptation" in meta):
        raise ExportError(jpath, "adaptation", "missing (format_version 2 has it)"
                          if version == FORMAT_VERSION_ADAPTED else "only format_version 2 has it")
    if _get(meta, "trigger.quantity", jpath) != TRIGGER_QUANTITY:
        raise ExportError(jpath, "trigger.quantity", f"must be '{TRIGGER_QUANTITY}'")
    if _get(meta, "trigger.comparison", jpath) != ">":
        raise ExportError(jpath, "trigger.comparison", "must be '>'")
    dt = _number(meta, "sample_time_s", jpath)
    if not dt > 0:
        raise ExportError(jpath, "sample_time_s", "must be positive")
    samples = _integer(meta, "samples", jpath, 1, 1 << 40)
    start = _number(meta, "window_start_relative_to_trigger_s", jpath)
    offset = start / dt
    if abs(offset - round(offset)) > 1e-6:
        raise ExportError(jpath, "window_start_relative_to_trigger_s", "must be a multiple of sample_time_s")
    offset = int(round(offset))
    for key, unit in (("units.force", "N"), ("units.time", "s"), ("units.trigger_quantity", "m/s")):
        if _get(meta, key, jpath) != unit:
            raise ExportError(jpath, key, f"must be '{unit}'")
    threshold = _number(meta, "trigger.threshold_m_per_s", jpath)
    if threshold < 0:
        raise ExportError(jpath, "trigger.threshold_m_per_s", "must be >= 0")
    debounce = _integer(meta, "trigger.debounce_samples", jpath, 1, 1 << 30)
    holdoff = _integer(meta, "trigger.holdoff_samples", jpath, 0, 1 << 30)
    rearm = _integer(meta, "trigger.rearm_quiet_samples", jpath, 1, 1 << 30)
    csv_name = _get(meta, "csv", jpath)
    if not isinstance(csv_name, str) or not csv_name or "/" in csv_name:
        raise ExportError(jpath, "csv", "must be a file name in the same folder")
    adaptation = _read_adaptation(meta, jpath) if version == FORMAT_VERSION_ADAPTED else None
    series = _read_series(os.path.join(folder, csv_name), dt, samples)
    exp = Export(series, dt, offset, threshold, debounce, holdoff, rearm, meta)
    exp.adaptation = adaptation
    return exp


def _pair(obj, path, file):
    v = _get(obj, path, file)
    if (not isinstance(v, list) or len(v) != 2 or any(isinstance(x, bool) or not isinstance(x, (int, float))
                                                       or not math.isfinite(x) for x in v)):
        raise ExportError(file, path, "must be an array of two finite numbers")
    return float(v[0]), float(v[1])


def _read_adaptation(meta, jpath):
    mode = _get(meta, "adaptation.mode", jpath)
    if mode not in ("rotate", "project"):
        raise ExportError(jpath, "adaptation.mode", "must be \"rotate\" or \"project\"")
    baseline = _integer(meta, "adaptation.baseline_samples", jpath, 1, MAX_BASELINE)
    estimate = _integer(meta, "adaptation.estimate_samples", jpath, 0, 1000000)
    rx, ry = _pair(meta, "adaptation.reference_rate_change_m_per_s", jpath)
    if rx * rx + ry * ry <= 0:
        raise ExportError(jpath, "adaptation.reference_rate_change_m_per_s", "must not be zero")
    lo, hi = _pair(meta, "adaptation.scale_range", jpath)
    if not lo <= hi:
        raise ExportError(jpath, "adaptation.scale_range", "needs min <= max")
    max_angle = _number(meta, "adaptation.max_angle_rad", jpath)
    if not max_angle >= 0:
        raise ExportError(jpath, "adaptation.max_angle_rad", "must be >= 0")
    return Adaptation(mode, baseline, estimate, rx, ry, lo, hi, max_angle)


def _read_series(cpath, dt, samples):
    try:
        with open(cpath, newline="", encoding="utf-8") as f:
            rows = list(csv.reader(f))
    except OSError as e:
        raise ExportError(cpath, "", f"cannot read the file ({e.strerror})")
    if not rows or rows[0] != CSV_HEADER:
        raise ExportError(cpath, "header", "must be " + ",".join(CSV_HEADER))
    series = []
    for row in rows[1:]:
        if not row:
            continue  # an empty line, as the C++ reader skips it
        i = len(series) + 1
        if len(row) != 4:
            raise ExportError(cpath, f"row {i}", "must have 4 columns")
        values = []
        for name, text in zip(CSV_HEADER, row):
            try:
                v = float(text)
            except ValueError:
                v = math.nan
            if not math.isfinite(v):
                raise ExportError(cpath, f"row {i}, {name}", f"not a finite number: '{text}'")
            values.append(v)
        t = (i - 1) * dt
        if abs(values[0] - t) > 1e-9 * max(1.0, abs(t)):
            raise ExportError(cpath, f"row {i}, {CSV_HEADER[0]}", f"must be row index x sample_time_s ({t!r})")
        series.append(tuple(values[1:]))
    if len(series) != samples:
        raise ExportError(cpath, "rows", f"{len(series)} rows, compensation.json says {samples}")
    return series


class Player:
    """The trigger-activated player, one step() per control tick (the C++ CompensationPlayer).

    Disarmed -> Armed after rearm_quiet samples with quantity <= threshold; Armed -> Playing after
    debounce samples with quantity > threshold (that tick is the trigger tick); Playing outputs
    series[i], i = ticks since the trigger - start_offset (zero while i < 0), then Holdoff: holdoff
    samples of zero output, after which the next sample already counts for re-arming. NaN is
    neither above nor quiet. fire() triggers by hand: the next step() is the trigger tick.
    """

    DISARMED, ARMED, PLAYING, HOLDOFF = "disarmed", "armed", "playing", "holdoff"
    ZERO = (0.0, 0.0, 0.0)

    def __init__(self, export):
        self.exp = export
        self.state = Player.DISARMED
        self.output = Player.ZERO
        self.triggers = 0
        self.ticks = 0
        self.last_trigger_tick = -1
        self._fire = False
        self._count = 0
        self._since = 0
        # The push adaptation: the rates of the last ticks (by tick), the window's gain.
        self._hist = {}
        self._base = (0.0, 0.0)
        self.adaptation_known = self.adaptation_valid = False
        self.adaptation_scale = self.adaptation_angle = 0.0
        self._g = (0.0, 0.0)

    def fire(self):
        self._fire = True

    def reset(self):
        self.state, self.output = Player.DISARMED, Player.ZERO
        self._fire, self._count, self._since = False, 0, 0
        self.adaptation_known = self.adaptation_valid = False

    def step_rate(self, vx, vy):
        """One tick fed the CoM-rate vector [m/s]: the trigger sees its norm; a version-2 export's
        series is rotated and scaled into the push d = v(T + estimate) - v(T - baseline), T the
        trigger tick, against the training push's r: G = [r.d, -(r x d); r x d, r.d] / |r|^2
        (rotate; s = |G|, theta its angle, played within scale_range and max_angle), or a = r.d / |r|^2
        times the series (project, a within scale_range); zero before T + estimate and when not played."""
        a = self.exp.adaptation
        k = self.ticks
        self._hist[k] = (vx, vy)
        self._hist.pop(k - MAX_BASELINE - 1, None)
        before = self.triggers
        fx, fy, fz = self.step(math.sqrt(vx * vx + vy * vy))
        if a is None:
            return self.output
        if self.triggers != before:
            self._base = self._hist[max(k - a.baseline, 0)]
            self.adaptation_known = self.adaptation_valid = False
            self.adaptation_scale = self.adaptation_angle = 0.0
            self._g = (0.0, 0.0)
        if self.triggers > 0 and not self.adaptation_known and k - self.last_trigger_tick == a.estimate:
            dx, dy = vx - self._base[0], vy - self._base[1]
            rx, ry = a.ref_x, a.ref_y
            rr = rx * rx + ry * ry
            c, sn = (rx * dx + ry * dy) / rr, (rx * dy - ry * dx) / rr
            self.adaptation_known = True
            if a.mode == "rotate":
                self.adaptation_scale = math.sqrt(c * c + sn * sn)
                self.adaptation_angle = math.atan2(sn, c)
                self.adaptation_valid = (a.scale_min <= self.adaptation_scale <= a.scale_max
                                         and abs(self.adaptation_angle) <= a.max_angle)
                self._g = (c, sn)
            else:
                self.adaptation_scale, self.adaptation_angle = c, 0.0
                self.adaptation_valid = a.scale_min <= c <= a.scale_max
                self._g = (c, 0.0)
            if not self.adaptation_valid:
                self._g = (0.0, 0.0)
        if not (self.adaptation_known and self.adaptation_valid):
            self.output = Player.ZERO
            return self.output
        gc, gs = self._g
        self.output = (gc * fx - gs * fy, gs * fx + gc * fy, self.adaptation_scale * fz)
        return self.output

    def step(self, quantity):
        e = self.exp
        above = quantity > e.threshold  # both False for NaN
        quiet = quantity <= e.threshold
        if self.state == Player.HOLDOFF:
            if self._count >= e.holdoff:
                self.state, self._count = Player.DISARMED, 0
            else:
                self._count += 1
        start = False
        if self._fire:
            self._fire, start = False, True
        elif self.state == Player.DISARMED:
            self._count = self._count + 1 if quiet else 0
            if self._count >= e.rearm_quiet:
                self.state, self._count = Player.ARMED, 0
        elif self.state == Player.ARMED:
            self._count = self._count + 1 if above else 0
            start = self._count >= e.debounce
        if start:
            self.state, self._since, self._count = Player.PLAYING, 0, 0
            self.triggers += 1
            self.last_trigger_tick = self.ticks
        self.output = Player.ZERO
        if self.state == Player.PLAYING:
            i = self._since - e.start_offset
            if 0 <= i < len(e.series):
                self.output = e.series[i]
            self._since += 1
            if self._since - e.start_offset >= len(e.series):
                self.state, self._count = Player.HOLDOFF, 0
        self.ticks += 1
        return self.output


def _read_columns(path, n):
    """The last n columns of each row as floats (a non-numeric first row is a header)."""
    values = []
    with open(path, newline="", encoding="utf-8") as f:
        for i, row in enumerate(csv.reader(f), start=1):
            if not row:
                continue
            try:
                if len(row) < n:
                    raise ValueError
                values.append(tuple(float(x) for x in row[-n:]))
            except ValueError:
                if i == 1:
                    continue
                raise ExportError(path, f"row {i}", f"not {n} number(s): '{','.join(row[-n:])}'")
    return values


def _read_quantities(path):
    """One number per row (the last column of a CSV)."""
    return [v[0] for v in _read_columns(path, 1)]


def _read_rates(path):
    """Two numbers per row (the last two columns of a CSV): c_dot_x, c_dot_y."""
    return _read_columns(path, 2)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    info = sub.add_parser("info", help="print the export's metadata after checking it")
    info.add_argument("dir")
    play = sub.add_parser("play", help="play the export on a series of trigger quantities")
    play.add_argument("dir")
    src = play.add_mutually_exclusive_group(required=True)
    src.add_argument("--quantity", help="CSV, one trigger quantity [m/s] per row (last column)")
    src.add_argument("--rates", help="CSV, c_dot_x and c_dot_y [m/s] per row (last two columns): the "
                     "CoM-rate vector (a version-2 export adapts to it)")
    play.add_argument("--fire-at", type=int, action="append", default=[],
                      help="trigger by hand before this tick (0-based; repeatable): time-indexed playback")
    play.add_argument("--out", help="write here instead of stdout")
    a = ap.parse_args(argv)
    try:
        exp = read_export(a.dir)
        if a.cmd == "info":
            print(f"{len(exp.series)} samples at {exp.dt} s, start offset {exp.start_offset} samples, "
                  f"trigger > {exp.threshold} m/s (debounce {exp.debounce}, holdoff {exp.holdoff}, "
                  f"rearm {exp.rearm_quiet}), model {exp.meta.get('model', {}).get('hash', '?')}")
            return 0
        rates = _read_rates(a.rates) if a.rates else None
        quantities = _read_quantities(a.quantity) if a.quantity else rates
        player = Player(exp)
        fire = set(a.fire_at)
        lines = ["tick,quantity[m/s],state,f_x[N],f_y[N],f_z[N]"]
        for k, q in enumerate(quantities):
            if k in fire:
                player.fire()
            if rates is None:
                fx, fy, fz = player.step(q)
            else:
                fx, fy, fz = player.step_rate(q[0], q[1])
                q = math.sqrt(q[0] * q[0] + q[1] * q[1])
            lines.append(f"{k},{q!r},{player.state},{fx!r},{fy!r},{fz!r}")
        text = "\n".join(lines) + "\n"
        if a.out:
            with open(a.out, "w", encoding="utf-8") as f:
                f.write(text)
        else:
            sys.stdout.write(text)
        return 0
    except ExportError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"error: {e.filename}: {e.strerror}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
