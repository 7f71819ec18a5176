# The PSC verified region on CF-CIC against a mass error (issue 17 item 3; docs/psc.md section 11): the
# simulated robot's every URDF link mass and inertia times 0.8, 1 or 1.2 (plant.yaml's link_mass_scale,
# the base file data/bruce/plant_mass_axis.yaml), the controller's own model the nominal plant.yaml and
# the bundled URDF (--plant-controller; the law reads the total mass from its observation, its dynamics
# model stays the nominal one). 8 directions x impulses 0.2, 0.4, 0.6 N s: 3 x 8 x 3 = 72 cases. The map:
# per mass factor and direction, the largest impulse verified without a violation below the first that was
# not (exit 0 = "no violation in N steps at tolerance t" and recovered).
name: psc-region-mass-small
command: verify
options: {settle: 2, pre: 0.5, window: 2, formulation: tank, plant: data/bruce/plant_mass_axis.yaml, plant-controller: data/bruce/plant.yaml}
axes:
  plant.link_mass_scale: [0.8, 1.0, 1.2]
  direction: {from: 0, to: 315, step: 45, unit: deg}
  impulse: {from: 0.2, to: 0.6, step: 0.2, unit: N s}
map: {x: direction, y: impulse, series: plant.link_mass_scale, title: "PSC on CF-CIC: largest impulse without a violation against the push direction, per link-mass factor"}
