# The push map with CF-IL-CIC beside PD, QP and CF-CIC (issue 14 item 3): the largest impulse
# recovered against the push direction, on one machine. `ilc` is CF-CIC with the pipeline's export
# played by its trigger-activated player (`bruce push --compensation`). The controllers take over
# 1.05 s before the push like the trainer's CF-CIC (warm-up 1 s, push 0.05 s after the snapshot), so
# the player meets the same hand-over it was trained after. 4 controllers x 16 directions x 8
# impulses = 512 cases. Run `bruce pipeline --out out/pipeline` first (its export: out/pipeline/train).
name: push-directions-ilc-small
command: push
options: {settle: 1, pre: 1.05, window: 1, compensation: out/pipeline/train}
axes:
  controller: [pd, qp, cic, ilc]
  direction: {from: 0, to: 337.5, step: 22.5, unit: deg}
  impulse: {from: 0.2, to: 1.6, step: 0.2, unit: N s}
map: {x: direction, y: impulse, series: controller, title: "Largest impulse recovered against push direction: PD, QP, CF-CIC, CF-IL-CIC (small)"}
