# The default run (stand_push.yaml) on the hardware-like truth (docs/hardware_truth.md): the plant
# data/bruce/plant_hardware.yaml under robot sensing with the IMU mounted 1 deg off
# (data/bruce/sensing_hardware.yaml). `bruce pipeline --hardware` evaluates on it.
model:
  urdf: ../bruce/bruce.urdf
  plant: ../bruce/plant_hardware.yaml
initial:
  com_height: 0.365
simulation:
  duration: 4.0
  settle: 1.0
integrator:
  type: cvode
  rtol: 1.0e-4
controller:
  type: pd
  kp: 60.0
  kd: 0.6
push:
  force: [25.0, 0.0, 0.0]
  start: 0.5          # after settle
  duration: 0.008
  shape: rectangular
sensing:
  mode: robot
  params: ../bruce/sensing_hardware.yaml
  seed: 1
