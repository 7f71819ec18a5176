# The PSC verified region on CF-CIC against an error of the controller's motor damping (--d-scale; issue 17 item 3,
# docs/psc.md section 11.3): the tank formulation as psc_region_cic_small.yaml, the controller's motor damping times
# 0.8, 1, 1.25, 8 directions x impulses 0.2, 0.4, 0.6 N s: 3 x 8 x 3 = 72 cases.
name: psc-region-d-small
command: verify
options: {settle: 2, pre: 0.5, window: 2, formulation: tank}
axes:
  d-scale: [0.8, 1.0, 1.25]
  direction: {from: 0, to: 315, step: 45, unit: deg}
  impulse: {from: 0.2, to: 0.6, step: 0.2, unit: N s}
map: {x: direction, y: impulse, series: d-scale, title: "PSC on CF-CIC: largest impulse without a violation against the push direction, per motor damping factor"}
