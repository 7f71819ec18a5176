# The push map of RESULTS.md: the largest impulse each controller recovers from, against the push
# direction in the ground plane (16 directions, 22.5 deg apart), on the elastic BRUCE standing
# under the default configuration. 3 controllers x 16 directions x 24 impulses = 1152 cases
# (about 1 s each on one core). CF-IL-CIC needs a trained export and is not a `push` controller
# yet: see docs/campaigns.md.
#   bruce campaign plan data/campaigns/push_directions.yaml --out runs/push_directions
#   scripts/campaign-submit.sh runs/push_directions 64      (Slurm)   or
#   bruce campaign run runs/push_directions --local -j 2 && bruce campaign collect runs/push_directions
name: push-directions
command: push
options: {settle: 2, pre: 0.5, window: 2}
axes:
  controller: [pd, qp, cic]
  direction: {from: 0, to: 337.5, step: 22.5, unit: deg}
  impulse: {from: 0.1, to: 2.4, step: 0.1, unit: N s}
map: {x: direction, y: impulse, series: controller, title: "Largest impulse recovered against push direction"}
