# BRUCE plant parameters (schema: docs/plant.md)
gravity: 9.8066499999999994
floating_base: false
fixed_base_position: [0, 0, 1]
joints:
  hip_yaw_r: {mode: elastic, stiffness: 150, link_damping: 0.002, motor_inertia: 0.00182, motor_damping: 0.02, torque_limit: 10.5}
  hip_pitch_r: {mode: elastic, stiffness: 250, link_damping: 0.002, motor_inertia: 0.00182, motor_damping: 0.02, torque_limit: 10.5}
  hip_roll_r: {mode: elastic, stiffness: 250, link_damping: 0.002, motor_inertia: 0.00182, motor_damping: 0.02, torque_limit: 10.5}
  knee_pitch_r: {mode: elastic, stiffness: 250, link_damping: 0.002, motor_inertia: 0.00182, motor_damping: 0.02, torque_limit: 10.5}
  ankle_pitch_r: {mode: elastic, stiffness: 120, link_damping: 0.002, motor_inertia: 0.00182, motor_damping: 0.02, torque_limit: 10.5}
  hip_yaw_l: {mode: elastic, stiffness: 150, link_damping: 0.002, motor_inertia: 0.00182, motor_damping: 0.02, torque_limit: 10.5}
  hip_pitch_l: {mode: elastic, stiffness: 250, link_damping: 0.002, motor_inertia: 0.00182, motor_damping: 0.02, torque_limit: 10.5}
  hip_roll_l: {mode: elastic, stiffness: 250, link_damping: 0.002, motor_inertia: 0.00182, motor_damping: 0.02, torque_limit: 10.5}
  knee_pitch_l: {mode: elastic, stiffness: 250, link_damping: 0.002, motor_inertia: 0.00182, motor_damping: 0.02, torque_limit: 10.5}
  ankle_pitch_l: {mode: elastic, stiffness: 120, link_damping: 0.002, motor_inertia: 0.00182, motor_damping: 0.02, torque_limit: 10.5}
  shoulder_pitch_r: {mode: held, kp: 5, kd: 0.050000000000000003, position: 0, link_damping: 0}
  shoulder_roll_r: {mode: held, kp: 5, kd: 0.050000000000000003, position: 1.3, link_damping: 0}
  elbow_pitch_r: {mode: held, kp: 5, kd: 0.050000000000000003, position: 0, link_damping: 0}
  shoulder_pitch_l: {mode: held, kp: 5, kd: 0.050000000000000003, position: 0, link_damping: 0}
  shoulder_roll_l: {mode: held, kp: 5, kd: 0.050000000000000003, position: -1.3, link_damping: 0}
  elbow_pitch_l: {mode: held, kp: 5, kd: 0.050000000000000003, position: 0, link_damping: 0}
actuators: [hip_yaw_r, hip_pitch_r, hip_roll_r, knee_pitch_r, ankle_pitch_r, hip_yaw_l, hip_pitch_l, hip_roll_l, knee_pitch_l, ankle_pitch_l]
contact:
  enabled: false
  stiffness: 2000000
  exponent: 1.5
  dissipation: 2
  friction: 0.80000000000000004
  slip_velocity: 0.0001
  ground_height: 0
  points:
    r_toe: {frame: r_toe, position: [0, 0, 0]}
    r_heel: {frame: r_heel, position: [0, 0, 0]}
    l_toe: {frame: l_toe, position: [0, 0, 0]}
    l_heel: {frame: l_heel, position: [0, 0, 0]}
