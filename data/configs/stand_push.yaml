# The default run: BRUCE standing under the joint PD, pushed at the torso, recovering.
model:
  urdf: ../bruce/bruce.urdf
  plant: ../bruce/plant.yaml
initial:
  com_height: 0.365
simulation:
  duration: 4.0
  settle: 1.0
integrator:
  type: cvode
  rtol: 1.0e-4
  rhs: articulated    # the O(n) articulated-body RHS on Eigen (docs/integrators.md); simbody: Simbody's realisation
controller:
  type: pd
  kp: 60.0
  kd: 0.6
push:
  force: [25.0, 0.0, 0.0]
  start: 0.5          # after settle
  duration: 0.008
  shape: rectangular
