# ILC improvement on the truth against the model error of each parameter: a compensation trained
# once (`bruce train --out out/train`, on the nominal plant) replayed by `bruce evaluate` on plants
# whose joint stiffness, motor damping and motor inertia are off by the factors below (model-error
# axes: each case gets a scaled copy of options.plant; docs/campaigns.md). 5 x 3 x 3 = 45 cases.
# Train first; the campaign reads the compensation from out/train.
name: ilc-model-error
command: evaluate
options: {compensation: out/train, plant: data/bruce/plant.yaml}
axes:
  plant.joints.*.stiffness: [0.7, 0.85, 1.0, 1.15, 1.3]
  plant.elastic_defaults.motor_damping: [0.5, 1.0, 2.0]
  plant.elastic_defaults.motor_inertia: [0.8, 1.0, 1.25]
