# ILC improvement on the truth against the model error of one parameter (the mass; issue 14 item 3,
# issue 17's K, D, J, mass): the pipeline's export (trained on the nominal model) replayed by
# `bruce evaluate` on plants whose every URDF link's mass and inertia is the nominal times 0.7 ... 1.3
# (plant.yaml's link_mass_scale, docs/plant.md; the base file is plant.yaml with that key written out
# as 1, since a model-error axis scales a number the file holds). The controller measures the plant
# it runs on as before (oracle sensing: the truth's mass and link gravity), so what the factor changes
# is the plant the export was not trained on. The map is a value map: the triggered playback's
# improvement on that plant (summary.truth.improvement_triggered) against the factor. 7 cases.
# Run `bruce pipeline --out out/pipeline` first.
name: ilc-model-error-mass
command: evaluate
options: {compensation: out/pipeline/train, plant: data/bruce/plant_mass_axis.yaml, skip-model: true}
axes:
  plant.link_mass_scale: {from: 0.7, to: 1.3, step: 0.1}
map: {x: plant.link_mass_scale, y: summary.truth.improvement_triggered, title: "ILC improvement on the truth against the error of the link masses (factor on the nominal)"}
