# What the simulated BRUCE senses and how its actuators act (`--sensing robot`). Schema and the
# reasoning behind every figure: docs/sensing.md. Every value here is the built-in default.
dt: 0.001  # [s] sample period = the control tick (1 kHz)

# Koala BEAR leg actuators (gear 9, k_t 0.35 N m/A at the output): encoder on the motor shaft,
# rate and current, each through the driver's low-pass new = 0.9 old + 0.1 raw.
actuator_sensors:
  encoder_bits: 14        # per motor turn: 2 pi / (2^14 x 9) = 4.26e-5 rad at the joint
  gear_ratio: 9.0
  sigma_rate: 0.01        # [rad/s] white noise on the motor rate (at the output)
  torque_constant: 0.35   # [N m/A]
  sigma_current: 0.03     # [A] white current noise
  filter_alpha: 0.1

# ST ISM330DHCX on the base, read with the foot switches by the IMU board, which also runs an
# orientation filter (modelled as a Mahony complementary filter).
imu:
  gyro_noise_density: 8.7e-5    # [rad/s/sqrt(Hz)] = 5 mdps/sqrt(Hz) (datasheet, typical)
  gyro_bias_initial: 2.0e-3     # [rad/s] standard deviation of the residual bias at start
  gyro_bias_walk: 1.0e-4        # [rad/s/sqrt(s)]
  accel_noise_density: 5.9e-4   # [m/s^2/sqrt(Hz)] = 60 ug/sqrt(Hz) (datasheet, typical)
  accel_bias_initial: 0.02      # [m/s^2]
  accel_bias_walk: 1.0e-3       # [m/s^2/sqrt(s)]
  filter_kp: 1.0                # [rad/s] accelerometer correction gain
  filter_ki: 0.0                # [rad/s^2] gyro-bias integral gain
  mounting_roll: 0.0            # [rad] IMU axes = base axes turned by Rx(roll) Ry(pitch); unknown
  mounting_pitch: 0.0           # [rad] to the estimator (sensing_hardware.yaml: 1 deg)

# Four binary foot switches (right toe, right heel, left toe, left heel).
foot_switches:
  threshold: 5.0              # [N] normal force that presses a switch
  chatter_duration: 0.005     # [s] random readings after a touch-down
  chatter_probability: 0.5

# Actuator model: delay, current limit, hip differential.
actuators:
  delay_ticks: 1          # a command acts one control tick later
  current_limit: 30.0     # [A] per motor: 10.5 N m at k_t = 0.35 N m/A
  torque_constant: 0.35   # [N m/A]
  hip_differential: true  # pitch = (b2 - b3)/2, roll = -(b2 + b3)/2: |tau_pitch| + |tau_roll| <= 21 N m
