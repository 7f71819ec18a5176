# BRUCE, hardware-like truth: the nominal plant (plant.yaml) changed the way the hardware differs
# from it (docs/hardware_truth.md gives each difference, its size and its source).
# Written by scripts/make-hardware-plant.py --seed 1 --spread 0.25 from data/bruce/plant.yaml;
# do not edit by hand: change the script and re-run it.
gravity: 9.80665
floating_base: true
held_defaults: {kp: 5.0, kd: 0.05}
joints:
  hip_yaw_r: {mode: elastic, stiffness: 122.577, motor_damping: 0.0234743, motor_inertia: 0.00206003, link_damping: 0.002, torque_limit: 10.5, motor_coulomb: 0.03, motor_coulomb_velocity: 0.01, motor_static_friction: 0.045, motor_stribeck_velocity: 0.05, backlash: 0.003}
  hip_pitch_r: {mode: elastic, stiffness: 219.384, motor_damping: 0.0199544, motor_inertia: 0.00177404, link_damping: 0.002, torque_limit: 10.5, motor_coulomb: 0.03, motor_coulomb_velocity: 0.01, motor_static_friction: 0.045, motor_stribeck_velocity: 0.05, backlash: 0.003}
  hip_roll_r: {mode: elastic, stiffness: 268.949, motor_damping: 0.0228872, motor_inertia: 0.00145041, link_damping: 0.002, torque_limit: 10.5, motor_coulomb: 0.03, motor_coulomb_velocity: 0.01, motor_static_friction: 0.045, motor_stribeck_velocity: 0.05, backlash: 0.003}
  knee_pitch_r: {mode: elastic, stiffness: 191.043, motor_damping: 0.0233577, motor_inertia: 0.00175882, link_damping: 0.002, torque_limit: 10.5, motor_coulomb: 0.03, motor_coulomb_velocity: 0.01, motor_static_friction: 0.045, motor_stribeck_velocity: 0.05, backlash: 0.003}
  ankle_pitch_r: {mode: elastic, stiffness: 135.737, motor_damping: 0.0150211, motor_inertia: 0.0017703, link_damping: 0.002, torque_limit: 10.5, motor_coulomb: 0.03, motor_coulomb_velocity: 0.01, motor_static_friction: 0.045, motor_stribeck_velocity: 0.05, backlash: 0.003}
  hip_yaw_l: {mode: elastic, stiffness: 166.616, motor_damping: 0.0172876, motor_inertia: 0.0022252, link_damping: 0.002, torque_limit: 10.5, motor_coulomb: 0.03, motor_coulomb_velocity: 0.01, motor_static_friction: 0.045, motor_stribeck_velocity: 0.05, backlash: 0.003}
  hip_pitch_l: {mode: elastic, stiffness: 300.178, motor_damping: 0.0153059, motor_inertia: 0.00138816, link_damping: 0.002, torque_limit: 10.5, motor_coulomb: 0.03, motor_coulomb_velocity: 0.01, motor_static_friction: 0.045, motor_stribeck_velocity: 0.05, backlash: 0.003}
  hip_roll_l: {mode: elastic, stiffness: 255.177, motor_damping: 0.0243915, motor_inertia: 0.0017119, link_damping: 0.002, torque_limit: 10.5, motor_coulomb: 0.03, motor_coulomb_velocity: 0.01, motor_static_friction: 0.045, motor_stribeck_velocity: 0.05, backlash: 0.003}
  knee_pitch_l: {mode: elastic, stiffness: 214.575, motor_damping: 0.0192212, motor_inertia: 0.00139143, link_damping: 0.002, torque_limit: 10.5, motor_coulomb: 0.03, motor_coulomb_velocity: 0.01, motor_static_friction: 0.045, motor_stribeck_velocity: 0.05, backlash: 0.003}
  ankle_pitch_l: {mode: elastic, stiffness: 103.301, motor_damping: 0.0193789, motor_inertia: 0.00181619, link_damping: 0.002, torque_limit: 10.5, motor_coulomb: 0.03, motor_coulomb_velocity: 0.01, motor_static_friction: 0.045, motor_stribeck_velocity: 0.05, backlash: 0.003}
  shoulder_pitch_r: {mode: held, position: 0.0}
  shoulder_roll_r: {mode: held, position: 1.3}
  elbow_pitch_r: {mode: held, position: 0.0}
  shoulder_pitch_l: {mode: held, position: 0.0}
  shoulder_roll_l: {mode: held, position: -1.3}
  elbow_pitch_l: {mode: held, position: 0.0}
actuators: [hip_yaw_r, hip_pitch_r, hip_roll_r, knee_pitch_r, ankle_pitch_r, hip_yaw_l, hip_pitch_l, hip_roll_l, knee_pitch_l, ankle_pitch_l]
contact:
  enabled: true
  stiffness: 1000000.0
  exponent: 1.5
  dissipation: 3.0
  friction: 0.5
  slip_velocity: 0.0001
  ground_height: 0.0
  points:
    r_toe: {frame: r_toe, position: [0, 0, 0]}
    r_heel: {frame: r_heel, position: [0, 0, 0]}
    l_toe: {frame: l_toe, position: [0, 0, 0]}
    l_heel: {frame: l_heel, position: [0, 0, 0]}
payloads:
  electronics: {link: base_link, mass: 0.35, position: [-0.03, 0.0, 0.1]}
