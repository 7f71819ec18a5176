# A small version of push_directions.yaml for one machine: 3 controllers x 16 directions x 8
# impulses = 384 cases with a shorter settle and window (about 0.5 s each on one idle core).
name: push-directions-small
command: push
options: {settle: 1, pre: 0.2, window: 1}
axes:
  controller: [pd, qp, cic]
  direction: {from: 0, to: 337.5, step: 22.5, unit: deg}
  impulse: {from: 0.2, to: 1.6, step: 0.2, unit: N s}
map: {x: direction, y: impulse, series: controller, title: "Largest impulse recovered against push direction (small)"}
