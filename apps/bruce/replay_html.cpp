#include "replay_html.hpp"

namespace bruce::app {

namespace {

// Colours shared with the Visualizer (model/src/visualizer.cpp): robot (220, 61, 41), CoM
// (31, 89, 230), ZMP and support polygon (20, 171, 61), push (255, 150, 0).
const char* const kHead = R"HTML(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<title>bruce view: replay</title>
<style>
html, body { margin: 0; height: 100%; font: 13px system-ui, sans-serif; background: #f4f4f2; color: #222; }
#bar { display: flex; gap: 10px; align-items: center; padding: 6px 10px; background: #e6e6e2; }
#bar input[type=range] { flex: 1; }
#c { display: block; width: 100%; height: calc(100% - 40px); cursor: grab; }
.key span { display: inline-block; width: 10px; height: 10px; margin: 0 3px 0 8px; border-radius: 5px; }
</style></head><body>
<div id="bar">
  <button id="play" title="space">pause</button>
  <label>speed <select id="speed"><option>0.1</option><option>0.25</option><option>0.5</option>
    <option selected>1</option><option>2</option><option>4</option></select></label>
  <input id="time" type="range" min="0" max="1" step="1" value="0">
  <span id="clock">t = 0.000 s</span>
  <select id="trial"></select>
  <span class="key"><span style="background:rgb(220,61,41)"></span>robot<span style="background:rgb(31,89,230)"></span>CoM
    <span style="background:rgb(20,171,61)"></span>ZMP, support<span style="background:rgb(255,150,0)"></span>push</span>
</div>
<canvas id="c"></canvas>
<script id="data" type="application/json">)HTML";

const char* const kTail = R"HTML(</script>
<script>
"use strict";
const D = JSON.parse(document.getElementById("data").textContent);
const cv = document.getElementById("c"), g = cv.getContext("2d");
const ui = { play: document.getElementById("play"), speed: document.getElementById("speed"),
             time: document.getElementById("time"), clock: document.getElementById("clock"),
             trial: document.getElementById("trial") };
const hash = new URLSearchParams(location.hash.slice(1));
const S = { r: 0, i: 0, t: 0, playing: !hash.has("paused"), az: +(hash.get("az") || 35) * Math.PI / 180,
            el: +(hash.get("el") || 18) * Math.PI / 180, zoom: 1, last: null };
D.replays.forEach((rp, k) => { const o = document.createElement("option"); o.textContent = rp.name; o.value = k; ui.trial.appendChild(o); });
const NL = rp => rp.links.length;
function frame() { return D.replays[S.r].frames[S.i]; }
function setTrial(k) {
  S.r = Math.max(0, Math.min(D.replays.length - 1, k | 0)); ui.trial.value = S.r;
  const fr = D.replays[S.r].frames; ui.time.max = fr.length - 1; S.i = 0; S.t = fr[0][0];
}
function seek(t) {
  const fr = D.replays[S.r].frames; let lo = 0, hi = fr.length - 1;
  if (t <= fr[0][0]) { S.i = 0; S.t = t; return; }
  while (lo < hi) { const m = (lo + hi + 1) >> 1; if (fr[m][0] <= t) lo = m; else hi = m - 1; }
  S.i = lo; S.t = t;
}
function project(p, c, s, W, H) {
  const ca = Math.cos(S.az), sa = Math.sin(S.az), ce = Math.cos(S.el), se = Math.sin(S.el);
  const x = p[0] - c[0], y = p[1] - c[1], z = p[2] - c[2];
  const right = -sa * x + ca * y, up = -se * ca * x - se * sa * y + ce * z;
  return [W / 2 + s * right, H * 0.55 - s * up];
}
function hull(pts) {
  pts = pts.slice().sort((a, b) => a[0] - b[0] || a[1] - b[1]);
  if (pts.length < 3) return pts;
  const cr = (o, a, b) => (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
  const lo = [], up = [];
  for (const p of pts) { while (lo.length >= 2 && cr(lo[lo.length - 2], lo[lo.length - 1], p) <= 0) lo.pop(); lo.push(p); }
  for (const p of pts.reverse()) { while (up.length >= 2 && cr(up[up.length - 2], up[up.length - 1], p) <= 0) up.pop(); up.push(p); }
  return lo.slice(0, -1).concat(up.slice(0, -1));
}
function draw() {
  const dpr = window.devicePixelRatio || 1, W = cv.clientWidth, H = cv.clientHeight;
  if (cv.width !== Math.round(W * dpr) || cv.height !== Math.round(H * dpr)) { cv.width = Math.round(W * dpr); cv.height = Math.round(H * dpr); }
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  g.fillStyle = "#f4f4f2"; g.fillRect(0, 0, W, H);
  const rp = D.replays[S.r], F = frame(), c0 = rp.frames[0][2];
  const c = [c0[0], c0[1], 0.5 * c0[2]], s = S.zoom * 0.8 * H / 0.6;
  const P = p => project(p, c, s, W, H);
  const line = (a, b, col, w) => { const A = P(a), B = P(b); g.strokeStyle = col; g.lineWidth = w; g.beginPath(); g.moveTo(A[0], A[1]); g.lineTo(B[0], B[1]); g.stroke(); };
  const dot = (p, col, r) => { const A = P(p); g.fillStyle = col; g.beginPath(); g.arc(A[0], A[1], r, 0, 2 * Math.PI); g.fill(); };
  g.lineCap = "round";
  for (let k = -6; k <= 6; ++k) {  // ground grid, 5 cm
    line([c[0] + 0.05 * k, c[1] - 0.3, 0], [c[0] + 0.05 * k, c[1] + 0.3, 0], "#dcdcd8", 1);
    line([c[0] - 0.3, c[1] + 0.05 * k, 0], [c[0] + 0.3, c[1] + 0.05 * k, 0], "#dcdcd8", 1);
  }
  const ct = F[4], loaded = [];
  for (let k = 0; k < 4; ++k) if (ct[4 * k + 3] > 0.5) loaded.push([ct[4 * k], ct[4 * k + 1]]);
  const h = hull(loaded);
  if (h.length >= 2) {
    g.beginPath(); h.forEach((q, k) => { const A = P([q[0], q[1], 0]); if (k) g.lineTo(A[0], A[1]); else g.moveTo(A[0], A[1]); });
    g.closePath(); g.fillStyle = "rgba(20,171,61,0.18)"; g.fill(); g.strokeStyle = "rgb(20,171,61)"; g.lineWidth = 2; g.stroke();
  }
  const com = F[2];
  g.setLineDash([4, 4]); line(com, [com[0], com[1], 0], "rgb(31,89,230)", 1.5); g.setLineDash([]);
  dot([com[0], com[1], 0], "rgb(31,89,230)", 3);
  if (F[3]) dot([F[3][0], F[3][1], 0], "rgb(20,171,61)", 5);
  const L = F[1], pos = k => [L[3 * k], L[3 * k + 1], L[3 * k + 2]];
  for (let k = 0; k < NL(rp); ++k) if (rp.parents[k] >= 0) line(pos(rp.parents[k]), pos(k), "rgb(220,61,41)", 6);
  for (let k = 0; k < NL(rp); ++k) dot(pos(k), "rgb(220,61,41)", 4);
  dot(com, "rgb(31,89,230)", 7);
  if (F[5]) {
    const p = F[5].slice(0, 3), f = F[5].slice(3, 6), tail = [p[0] - 0.008 * f[0], p[1] - 0.008 * f[1], p[2] - 0.008 * f[2]];
    line(tail, p, "rgb(255,150,0)", 4);
    const A = P(tail), B = P(p), ang = Math.atan2(B[1] - A[1], B[0] - A[0]);
    g.fillStyle = "rgb(255,150,0)"; g.beginPath(); g.moveTo(B[0], B[1]);
    g.lineTo(B[0] - 14 * Math.cos(ang - 0.4), B[1] - 14 * Math.sin(ang - 0.4));
    g.lineTo(B[0] - 14 * Math.cos(ang + 0.4), B[1] - 14 * Math.sin(ang + 0.4)); g.closePath(); g.fill();
  }
  g.fillStyle = "#555"; g.font = "12px system-ui, sans-serif";
  g.fillText(rp.name + "   " + D.run + "   " + D.version, 10, H - 10);
  ui.clock.textContent = "t = " + F[0].toFixed(3) + " s"; ui.time.value = S.i;
  ui.play.textContent = S.playing ? "pause" : "play";
}
function tick(now) {
  if (S.last !== null && S.playing) {
    const fr = D.replays[S.r].frames, t1 = fr[fr.length - 1][0];
    let t = S.t + (now - S.last) / 1000 * +ui.speed.value;
    if (t > t1) t = fr[0][0];
    seek(t);
  }
  S.last = now; draw(); requestAnimationFrame(tick);
}
ui.play.onclick = () => { S.playing = !S.playing; draw(); };
ui.time.oninput = () => { S.i = +ui.time.value; S.t = frame()[0]; draw(); };
ui.trial.onchange = () => { setTrial(+ui.trial.value); draw(); };
window.onkeydown = e => { if (e.key === " ") { S.playing = !S.playing; e.preventDefault(); draw(); } };
let drag = null;
cv.onmousedown = e => { drag = [e.clientX, e.clientY, S.az, S.el]; };
window.onmouseup = () => { drag = null; };
window.onmousemove = e => { if (!drag) return; S.az = drag[2] - (e.clientX - drag[0]) * 0.01;
  S.el = Math.max(-0.2, Math.min(1.5, drag[3] + (e.clientY - drag[1]) * 0.01)); draw(); };
cv.onwheel = e => { S.zoom *= Math.exp(-e.deltaY * 0.001); e.preventDefault(); draw(); };
window.onresize = draw;
setTrial(+(hash.get("trial") || 0));
if (hash.has("t")) seek(+hash.get("t"));
draw();
requestAnimationFrame(tick);
</script></body></html>
)HTML";

}  // namespace

std::string replayHtml(const std::string& data_json) {
  // "</" cannot appear inside the data block: JSON strings escape it as "<\/".
  std::string data;
  data.reserve(data_json.size());
  for (std::size_t i = 0; i < data_json.size(); ++i) {
    if (data_json[i] == '<' && i + 1 < data_json.size() && data_json[i + 1] == '/') {
      data += "<\\/";
      ++i;
    } else {
      data += data_json[i];
    }
  }
  return std::string(kHead) + data + kTail;
}

}  // namespace bruce::app
