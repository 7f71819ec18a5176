# The PSC verified region on CF-CIC with the tank whose storage holds the spring energy (formulation
# tank_spring, docs/psc.md section 11: the tank books the motors' measured work, no model K), against the
# same axes as psc_region_cic_small.yaml: the controller's leg stiffness times 0.8, 1, 1.25, 8 directions,
# impulses 0.1 .. 0.6 N s. Per case: exit 0 = "no violation in N steps at tolerance t" and recovered.
# 3 x 8 x 6 = 144 cases.
name: psc-region-cic-spring-small
command: verify
options: {settle: 2, pre: 0.5, window: 2, formulation: tank_spring}
axes:
  k-scale: [0.8, 1.0, 1.25]
  direction: {from: 0, to: 315, step: 45, unit: deg}
  impulse: {from: 0.1, to: 0.6, step: 0.1, unit: N s}
map: {x: direction, y: impulse, series: k-scale, title: "PSC (tank, springs in the storage) on CF-CIC: largest impulse without a violation against the push direction"}
