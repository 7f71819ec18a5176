# plant.yaml with its link masses written out as a factor (link_mass_scale: 1, the URDF's masses), so
# a campaign can scale the simulated robot's mass as a model-error axis (plant.link_mass_scale:
# data/campaigns/ilc_model_error_mass.yaml). Otherwise plant.yaml itself, line for line; the same plant
# and hash (tests/test_plant_mass_scale.cpp).
# Nominal values, chosen from FACTS.md and stated reasoning (docs/plant.md); the elastic
# parameters are exactly what `bruce identify` estimates from logs and writes back in this schema.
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
  points:
    r_toe:  {frame: r_toe,  position: [0, 0, 0]}
    r_heel: {frame: r_heel, position: [0, 0, 0]}
    l_toe:  {frame: l_toe,  position: [0, 0, 0]}
    l_heel: {frame: l_heel, position: [0, 0, 0]}

# Every URDF link's mass and inertia times this factor (docs/plant.md); payloads are not scaled.
link_mass_scale: 1.0
