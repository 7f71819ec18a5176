# The PSC verified region on CF-CIC (issue 17 item 3; docs/psc.md section 9): `bruce verify`'s
# audit against the push impulse, 8 directions in the horizontal plane and the controller's model
# error in the leg stiffness (--k-scale; D and J do not enter the law: docs/psc.md section 1).
# Per case: exit 0 = "no violation in N steps at tolerance t" and recovered, 1 = violated or fell
# (table.csv: summary.result.verdict, .violated, .fell). The formulation is the tank (docs/psc.md section 7:
# the one that meets issue 17 item 2 on the default run; min_norm is "violated" there). The map: per stiffness factor and
# direction, the largest impulse verified without a violation below the first that was not.
# 3 x 8 x 6 = 144 cases.
name: psc-region-cic-small
command: verify
options: {settle: 2, pre: 0.5, window: 2, formulation: tank}
axes:
  k-scale: [0.8, 1.0, 1.25]
  direction: {from: 0, to: 315, step: 45, unit: deg}
  impulse: {from: 0.1, to: 0.6, step: 0.1, unit: N s}
map: {x: direction, y: impulse, series: k-scale, title: "PSC on CF-CIC: largest impulse without a violation against the push direction"}
