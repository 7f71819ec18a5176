# The default run with rigid leg joints (the motor torque acts on the link: no motor states, no
# rotor inertia), for comparison with rigid-body simulators such as the manufacturer's Gazebo
# model. Without the series spring and the rotor inertia the light foot (3e-5 kg m^2 about the
# ankle) sees the PD directly: at 1 kHz zero-order hold the derivative gain must stay near 0.1
# (0.3 and above make the stance unstable), and the integrator resolves the foot's response to
# every torque step (about 25 steps per tick at rtol 1e-4).
model:
  urdf: ../bruce/bruce.urdf
  plant: ../bruce/plant.yaml
  rigid: true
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
  kd: 0.1
push:
  force: [25.0, 0.0, 0.0]
  start: 0.5
  duration: 0.008
  shape: rectangular
