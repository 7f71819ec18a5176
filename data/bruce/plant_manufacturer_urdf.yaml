# BRUCE plant parameters for the MANUFACTURER's URDF (Westwood-Robotics/BRUCE_simulation_models,
# Gazebo/urdf/bruce.urdf; not shipped here, Apache-2.0): the same dynamics as plant.yaml, with the
# four contact points placed on the ankle links, because that URDF has no toe/heel frames.
#   bruce inspect --urdf PATH/TO/bruce.urdf --plant data/bruce/plant_manufacturer_urdf.yaml
# Schema: docs/plant.md; the numbers and their reasons: docs/plant.md and docs/robot.md.
gravity: 9.80665
floating_base: true

# Series-elastic leg joints: link torque K (theta - q) - N q_dot; motor J theta_dd + D theta_d +
# K (theta - q) = tau_m. J = 0.00182 kg m^2 is the reflected rotor inertia listed for the Koala
# BEAR actuator (gear 9); N = 0.002 N m s/rad is the Gazebo joint damping; torque limit 10.5 N m
# per motor.
elastic_defaults: {stiffness: 200.0, link_damping: 0.002, motor_inertia: 0.00182, motor_damping: 0.02, torque_limit: 10.5}
# Arms: Dynamixel servos in position mode, modelled as a stiff PD holding the pose.
held_defaults: {kp: 5.0, kd: 0.05}

joints:
  hip_yaw_r:     {mode: elastic, stiffness: 150.0}
  hip_pitch_r:   {mode: elastic, stiffness: 250.0}
  hip_roll_r:    {mode: elastic, stiffness: 250.0}
  knee_pitch_r:  {mode: elastic, stiffness: 250.0}
  ankle_pitch_r: {mode: elastic, stiffness: 120.0}
  hip_yaw_l:     {mode: elastic, stiffness: 150.0}
  hip_pitch_l:   {mode: elastic, stiffness: 250.0}
  hip_roll_l:    {mode: elastic, stiffness: 250.0}
  knee_pitch_l:  {mode: elastic, stiffness: 250.0}
  ankle_pitch_l: {mode: elastic, stiffness: 120.0}
  # Arms hang down: at q = 0 they point sideways; a positive right roll lowers the right arm,
  # a negative left roll lowers the left one.
  shoulder_pitch_r: {mode: held, position: 0.0}
  shoulder_roll_r:  {mode: held, position: 1.3}
  elbow_pitch_r:    {mode: held, position: 0.0}
  shoulder_pitch_l: {mode: held, position: 0.0}
  shoulder_roll_l:  {mode: held, position: -1.3}
  elbow_pitch_l:    {mode: held, position: 0.0}

# Motor (torque) order of the controllers.
actuators: [hip_yaw_r, hip_pitch_r, hip_roll_r, knee_pitch_r, ankle_pitch_r,
            hip_yaw_l, hip_pitch_l, hip_roll_l, knee_pitch_l, ankle_pitch_l]

# Compliant point contacts (Hunt-Crossley normal force, regularised Coulomb friction).
contact:
  enabled: true
  stiffness: 2.0e6       # k [N/m^1.5]: about 0.3 mm static penetration at m g / 4 per point
  exponent: 1.5
  dissipation: 2.0       # c [s/m]
  friction: 0.8          # mu (the QP baseline assumes 0.5)
  slip_velocity: 1.0e-4  # v_s [m/s]
  ground_height: 0.0
  # The sole points in the ankle link's frame (x down the leg, y forward at q = 0): 24 mm below
  # the ankle axis, toe 50 mm ahead, heel 35 mm behind (docs/robot.md). The same points as the
  # r_toe/r_heel/l_toe/l_heel frames of data/bruce/bruce.urdf.
  points:
    r_toe:  {frame: ankle_pitch_link_r, position: [0.024,  0.050, 0]}
    r_heel: {frame: ankle_pitch_link_r, position: [0.024, -0.035, 0]}
    l_toe:  {frame: ankle_pitch_link_l, position: [0.024,  0.050, 0]}
    l_heel: {frame: ankle_pitch_link_l, position: [0.024, -0.035, 0]}
