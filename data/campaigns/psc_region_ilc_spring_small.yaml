# The PSC verified region on CF-IL-CIC with the tank whose storage holds the spring energy (formulation
# tank_spring, docs/psc.md section 11.2): as psc_region_ilc_small.yaml (the pipeline's export playing inside
# PSC, trigger-activated) with the tank booking the motors' measured work, no model K. 3 x 8 x 6 = 144 cases.
# Run `bruce pipeline --out out/pipeline` first.
name: psc-region-ilc-spring-small
command: verify
options: {compensation: out/pipeline/train, no-improvement: true, formulation: tank_spring}
axes:
  k-scale: [0.8, 1.0, 1.25]
  direction: {from: 0, to: 315, step: 45, unit: deg}
  impulse: {from: 0.1, to: 0.6, step: 0.1, unit: N s}
map: {x: direction, y: impulse, series: k-scale, title: "PSC (tank, springs in the storage) on CF-IL-CIC: largest impulse without a violation against the push direction"}
