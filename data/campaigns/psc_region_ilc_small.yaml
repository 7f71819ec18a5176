# The PSC verified region on CF-IL-CIC (issue 17 item 3; docs/psc.md section 9): as
# psc_region_cic_small.yaml with the pipeline's export playing inside PSC, trigger-activated
# (`bruce verify --compensation`; its training setup gives the settle, pre-push and window).
# 3 x 8 x 6 = 144 cases. Run `bruce pipeline --out out/pipeline` first.
name: psc-region-ilc-small
command: verify
options: {compensation: out/pipeline/train, no-improvement: true, formulation: tank}
axes:
  k-scale: [0.8, 1.0, 1.25]
  direction: {from: 0, to: 315, step: 45, unit: deg}
  impulse: {from: 0.1, to: 0.6, step: 0.1, unit: N s}
map: {x: direction, y: impulse, series: k-scale, title: "PSC on CF-IL-CIC: largest impulse without a violation against the push direction"}
