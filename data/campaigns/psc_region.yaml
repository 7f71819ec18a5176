# The PSC verdict over a region (docs/psc.md): the Lyapunov audit of `bruce verify` against the push
# amplitude and the controller's model error in the leg stiffness. 4 stiffness factors x 8 forces
# = 32 cases. exit_code 0 = no violation, 1 = violated or fell (a result); the map gives, per
# stiffness factor, the largest force audited without a violation.
name: psc-region
command: verify
options: {settle: 2, pre: 0.5, window: 2}
axes:
  k-scale: [0.5, 0.8, 1.0, 1.25]
  force: {from: 10, to: 80, step: 10, unit: N}
map: {x: k-scale, y: force, title: "PSC audit: largest push force without a violation against the stiffness error"}
