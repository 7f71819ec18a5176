# ILC improvement on the truth against the model error of one parameter (J, the reflected motor inertia; issue 14
# item 3): the pipeline's export (trained on the nominal model) replayed by `bruce evaluate` on
# plants whose motor_inertia is the nominal times 0.7 ... 1.3 (a model-error axis: each case gets a scaled
# copy of options.plant; docs/campaigns.md). The map is a value map: the triggered playback's
# improvement on that plant (summary.truth.improvement_triggered) against the factor. 7 cases.
# Run `bruce pipeline --out out/pipeline` first. The plant file has no link masses (they are the
# URDF's), so the mass error is not an axis of this kind.
name: ilc-model-error-motor_inertia
command: evaluate
options: {compensation: out/pipeline/train, plant: data/bruce/plant.yaml, skip-model: true}
axes:
  plant.elastic_defaults.motor_inertia: {from: 0.7, to: 1.3, step: 0.1}
map: {x: plant.elastic_defaults.motor_inertia, y: summary.truth.improvement_triggered, title: "ILC improvement on the truth against the error of motor_inertia (factor on the nominal)"}
