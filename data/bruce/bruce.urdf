<?xml version="1.0"?>
<!--
  BRUCE humanoid (Westwood Robotics): robot description for this project's simulator.
  Numbers for link frames / joint origins, masses, centres of mass and inertia tensors are taken from
  the public BRUCE model (Westwood-Robotics/BRUCE_simulation_models, Gazebo/urdf/bruce.urdf, commit
  2d21a55, Apache-2.0). Joint limits, actuator effort/velocity and the foot contact points are from
  FACTS.md (controller limits; Koala BEAR legs 10.5 N m, Dynamixel arms). No meshes, no collisions;
  the few <visual> primitives are rough display shapes only (the base box size is not a measured figure).
  Conventions: base frame x forward, y left, z up; SI units, angles in rad; at q = 0 the legs hang
  straight down (ankle axis at z = -0.4446 m) and the arms point sideways. Every joint is revolute
  about its local z. Axes in the base frame at q = 0: hip yaw +z, hip pitch -y, hip roll +x,
  knee and ankle -y (hip pitch > 0 swings the foot forward, knee flexion is negative),
  shoulder pitch -y (right) / +y (left), shoulder roll +x, elbow +z.
  Total mass 4.4497 kg; whole-body CoM at q = 0 about (0.0262, 0.0003, -0.0555) m.
-->
<robot name="bruce">

  <!-- ============ base ============ -->
  <link name="base_link">
    <inertial>
      <origin xyz="0.02259605 -0.00011305 0.06140054" rpy="0 0 0"/>
      <mass value="1.31688922"/>
      <inertia ixx="0.0133543" ixy="-3.36e-06" ixz="0.00182725" iyy="0.01023631" iyz="-1.16e-05" izz="0.005471"/>
    </inertial>
    <visual>
      <origin xyz="0.0226 0 0.06" rpy="0 0 0"/><geometry><box size="0.08 0.17 0.16"/></geometry>
      <material name="grey"><color rgba="0.75 0.77 0.85 1"/></material>
    </visual>
  </link>

  <!-- ============ right leg ============ -->
  <link name="hip_yaw_link_r">
    <inertial>
      <origin xyz="2.71e-06 -0.00024824 0.00522427" rpy="0 0 0"/>
      <mass value="0.63756264"/>
      <inertia ixx="0.00048541" ixy="1.12e-06" ixz="1.74e-06" iyy="0.00161689" iyz="-7.02e-06" izz="0.00152129"/>
    </inertial>
  </link>
  <joint name="hip_yaw_r" type="revolute">
    <parent link="base_link"/>
    <child link="hip_yaw_link_r"/>
    <origin xyz="0.029216 -0.075855745 -0.039765" rpy="0 0 -1.570796327"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5708" upper="1.5708" effort="10.5" velocity="20"/>
  </joint>
  <link name="hip_pitch_link_r">
    <inertial>
      <origin xyz="0 6.88e-06 0" rpy="0 0 0"/>
      <mass value="0.0129553"/>
      <inertia ixx="9.1e-07" ixy="0" ixz="0" iyy="9.1e-07" iyz="0" izz="4.7e-07"/>
    </inertial>
  </link>
  <joint name="hip_pitch_r" type="revolute">
    <parent link="hip_yaw_link_r"/>
    <child link="hip_pitch_link_r"/>
    <origin xyz="0 0 0" rpy="0 1.570796327 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.4000" upper="2.5000" effort="10.5" velocity="20"/>
  </joint>
  <link name="hip_roll_link_r">
    <inertial>
      <origin xyz="0.139 0.00037269 -0.00649" rpy="0 0 0"/>
      <mass value="0.66351862"/>
      <inertia ixx="0.000442" ixy="7.29e-05" ixz="-0.000291" iyy="0.016" iyz="1.11e-06" izz="0.0157"/>
    </inertial>
    <visual>
      <origin xyz="0.102474 0 0" rpy="0 1.570796327 0"/><geometry><cylinder radius="0.015" length="0.204949"/></geometry>
      <material name="grey"><color rgba="0.75 0.77 0.85 1"/></material>
    </visual>
  </link>
  <joint name="hip_roll_r" type="revolute">
    <parent link="hip_pitch_link_r"/>
    <child link="hip_roll_link_r"/>
    <origin xyz="0 0 0" rpy="-1.570796327 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.7854" upper="0.7854" effort="10.5" velocity="20"/>
  </joint>
  <link name="knee_pitch_link_r">
    <inertial>
      <origin xyz="0.07293079 0.01746447 0.00216432" rpy="0 0 0"/>
      <mass value="0.09566544"/>
      <inertia ixx="0.00010962" ixy="5.28e-05" ixz="1.57e-05" iyy="0.00101941" iyz="-6.68e-06" izz="0.00108317"/>
    </inertial>
    <visual>
      <origin xyz="0.0999405 0 0" rpy="0 1.570796327 0"/><geometry><cylinder radius="0.012" length="0.199881"/></geometry>
      <material name="grey"><color rgba="0.75 0.77 0.85 1"/></material>
    </visual>
  </link>
  <joint name="knee_pitch_r" type="revolute">
    <parent link="hip_roll_link_r"/>
    <child link="knee_pitch_link_r"/>
    <origin xyz="0.204949408 0 0" rpy="1.570796327 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5000" upper="0.0000" effort="10.5" velocity="20"/>
  </joint>
  <link name="ankle_pitch_link_r">
    <inertial>
      <origin xyz="0.0120775 0.0019746 0.00029511" rpy="0 0 0"/>
      <mass value="0.02762647"/>
      <inertia ixx="2.04e-05" ixy="2.87e-06" ixz="-3e-08" iyy="6.2e-06" iyz="-2.4e-07" izz="2.59e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.021 0.0075 0" rpy="0 0 0"/><geometry><box size="0.006 0.0945 0.018"/></geometry>
      <material name="grey"><color rgba="0.75 0.77 0.85 1"/></material>
    </visual>
  </link>
  <joint name="ankle_pitch_r" type="revolute">
    <parent link="knee_pitch_link_r"/>
    <child link="ankle_pitch_link_r"/>
    <origin xyz="0.199880614 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5000" upper="1.5000" effort="10.5" velocity="20"/>
  </joint>

  <!-- ============ left leg ============ -->
  <link name="hip_yaw_link_l">
    <inertial>
      <origin xyz="0 -0.00020849 0.00528032" rpy="0 0 0"/>
      <mass value="0.63738621"/>
      <inertia ixx="0.0004852" ixy="0" ixz="-1.6e-07" iyy="0.0016181" iyz="-7.5e-06" izz="0.00152105"/>
    </inertial>
  </link>
  <joint name="hip_yaw_l" type="revolute">
    <parent link="base_link"/>
    <child link="hip_yaw_link_l"/>
    <origin xyz="0.029216 0.075855745 -0.039765" rpy="0 0 -1.570796327"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5708" upper="1.5708" effort="10.5" velocity="20"/>
  </joint>
  <link name="hip_pitch_link_l">
    <inertial>
      <origin xyz="0 6.88e-06 0" rpy="0 0 0"/>
      <mass value="0.0129553"/>
      <inertia ixx="9.1e-07" ixy="0" ixz="0" iyy="9.1e-07" iyz="0" izz="4.7e-07"/>
    </inertial>
  </link>
  <joint name="hip_pitch_l" type="revolute">
    <parent link="hip_yaw_link_l"/>
    <child link="hip_pitch_link_l"/>
    <origin xyz="0 0 0" rpy="0 1.570796327 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.4000" upper="2.5000" effort="10.5" velocity="20"/>
  </joint>
  <link name="hip_roll_link_l">
    <inertial>
      <origin xyz="0.139 -0.00037269 -0.00649" rpy="0 0 0"/>
      <mass value="0.66351862"/>
      <inertia ixx="0.000442" ixy="-7.29e-05" ixz="-0.000291" iyy="0.016" iyz="-1.11e-06" izz="0.0157"/>
    </inertial>
    <visual>
      <origin xyz="0.102474 0 0" rpy="0 1.570796327 0"/><geometry><cylinder radius="0.015" length="0.204949"/></geometry>
      <material name="grey"><color rgba="0.75 0.77 0.85 1"/></material>
    </visual>
  </link>
  <joint name="hip_roll_l" type="revolute">
    <parent link="hip_pitch_link_l"/>
    <child link="hip_roll_link_l"/>
    <origin xyz="0 0 0" rpy="-1.570796327 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.7854" upper="0.7854" effort="10.5" velocity="20"/>
  </joint>
  <link name="knee_pitch_link_l">
    <inertial>
      <origin xyz="0.07309957 0.01781024 -0.00219767" rpy="0 0 0"/>
      <mass value="0.09526543"/>
      <inertia ixx="0.00010799" ixy="5.26e-05" ixz="-1.74e-05" iyy="0.00101705" iyz="6.07e-06" izz="0.0010792"/>
    </inertial>
    <visual>
      <origin xyz="0.0999405 0 0" rpy="0 1.570796327 0"/><geometry><cylinder radius="0.012" length="0.199881"/></geometry>
      <material name="grey"><color rgba="0.75 0.77 0.85 1"/></material>
    </visual>
  </link>
  <joint name="knee_pitch_l" type="revolute">
    <parent link="hip_roll_link_l"/>
    <child link="knee_pitch_link_l"/>
    <origin xyz="0.204949408 0 0" rpy="1.570796327 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5000" upper="0.0000" effort="10.5" velocity="20"/>
  </joint>
  <link name="ankle_pitch_link_l">
    <inertial>
      <origin xyz="0.01233982 0.00253004 -0.00030441" rpy="0 0 0"/>
      <mass value="0.02748291"/>
      <inertia ixx="2.04e-05" ixy="2.91e-06" ixz="3e-08" iyy="6.27e-06" iyz="2.4e-07" izz="2.6e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.021 0.0075 0" rpy="0 0 0"/><geometry><box size="0.006 0.0945 0.018"/></geometry>
      <material name="grey"><color rgba="0.75 0.77 0.85 1"/></material>
    </visual>
  </link>
  <joint name="ankle_pitch_l" type="revolute">
    <parent link="knee_pitch_link_l"/>
    <child link="ankle_pitch_link_l"/>
    <origin xyz="0.199880614 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5000" upper="1.5000" effort="10.5" velocity="20"/>
  </joint>

  <!-- ============ right arm ============ -->
  <!-- Shoulder roll limits. FACTS gives [-1.9, pi/2] for the left arm, "mirrored" on the right.
       Both shoulder roll axes are +x in the base frame at q = 0, and at q = 0 the upper arms point
       sideways (left along +y, right along -y). A positive roll about +x turns +y towards +z, so it
       raises the left arm but lowers the right one. Mirroring in the sagittal plane (y -> -y) flips
       the sign of a rotation about x, so the right-arm range is -[pi/2, -1.9] = [-pi/2, 1.9]:
       both arms may rise by at most pi/2 and drop by at most 1.9 rad. -->
  <link name="shoulder_pitch_link_r">
    <inertial>
      <origin xyz="0 -0.00038323 -0.01413682" rpy="0 0 0"/>
      <mass value="0.04931686"/>
      <inertia ixx="2.51e-05" ixy="0" ixz="0" iyy="2.4e-05" iyz="1.8e-07" izz="8.32e-06"/>
    </inertial>
  </link>
  <joint name="shoulder_pitch_r" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_pitch_link_r"/>
    <origin xyz="0.029216 -0.12375 0.152985" rpy="1.570796327 -1.570796327 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1416" upper="3.1416" effort="1.5" velocity="6"/>
  </joint>
  <link name="shoulder_roll_link_r">
    <inertial>
      <origin xyz="0.05709386 -0.00419463 0.00093738" rpy="0 0 0"/>
      <mass value="0.024"/>
      <inertia ixx="7.75e-06" ixy="-6.9e-06" ixz="2.62e-06" iyy="0.00012556" iyz="-1.1e-07" izz="0.00012619"/>
    </inertial>
    <visual>
      <origin xyz="0.0573 0 0" rpy="0 1.570796327 0"/><geometry><cylinder radius="0.01" length="0.1146"/></geometry>
      <material name="grey"><color rgba="0.75 0.77 0.85 1"/></material>
    </visual>
  </link>
  <joint name="shoulder_roll_r" type="revolute">
    <parent link="shoulder_pitch_link_r"/>
    <child link="shoulder_roll_link_r"/>
    <origin xyz="0 0 0" rpy="1.570796327 -1.570796327 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5708" upper="1.9000" effort="1.5" velocity="6"/>
  </joint>
  <link name="elbow_pitch_link_r">
    <inertial>
      <origin xyz="0.02178843 0 0.0003604" rpy="0 0 0"/>
      <mass value="0.05244037"/>
      <inertia ixx="7.53e-06" ixy="0" ixz="1.8e-07" iyy="7.26e-05" iyz="0" izz="7.1e-05"/>
    </inertial>
  </link>
  <joint name="elbow_pitch_r" type="revolute">
    <parent link="shoulder_roll_link_r"/>
    <child link="elbow_pitch_link_r"/>
    <origin xyz="0.1146 -0.005 0.005" rpy="1.570796327 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.3000" upper="2.3000" effort="1.5" velocity="6"/>
  </joint>
  <link name="shoulder_pitch_link_l">
    <inertial>
      <origin xyz="0 0.00038323 -0.01413682" rpy="0 0 0"/>
      <mass value="0.04931686"/>
      <inertia ixx="2.51e-05" ixy="0" ixz="0" iyy="2.4e-05" iyz="-1.8e-07" izz="8.32e-06"/>
    </inertial>
  </link>
  <joint name="shoulder_pitch_l" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_pitch_link_l"/>
    <origin xyz="0.029216 0.12375 0.152985" rpy="-1.570796327 1.570796327 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1416" upper="3.1416" effort="1.5" velocity="6"/>
  </joint>
  <link name="shoulder_roll_link_l">
    <inertial>
      <origin xyz="0.05709387 0.00419463 0.00094155" rpy="0 0 0"/>
      <mass value="0.03136525"/>
      <inertia ixx="1.01e-05" ixy="9.02e-06" ixz="3.42e-06" iyy="0.00016409" iyz="1.5e-07" izz="0.00016491"/>
    </inertial>
    <visual>
      <origin xyz="0.0573 0 0" rpy="0 1.570796327 0"/><geometry><cylinder radius="0.01" length="0.1146"/></geometry>
      <material name="grey"><color rgba="0.75 0.77 0.85 1"/></material>
    </visual>
  </link>
  <joint name="shoulder_roll_l" type="revolute">
    <parent link="shoulder_pitch_link_l"/>
    <child link="shoulder_roll_link_l"/>
    <origin xyz="0 0 0" rpy="1.570796327 -1.570796327 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.9000" upper="1.5708" effort="1.5" velocity="6"/>
  </joint>

  <!-- ============ left arm ============ -->
  <link name="elbow_pitch_link_l">
    <inertial>
      <origin xyz="0.02178843 0 0.0003604" rpy="0 0 0"/>
      <mass value="0.05244037"/>
      <inertia ixx="7.53e-06" ixy="0" ixz="1.8e-07" iyy="7.26e-05" iyz="0" izz="7.1e-05"/>
    </inertial>
  </link>
  <joint name="elbow_pitch_l" type="revolute">
    <parent link="shoulder_roll_link_l"/>
    <child link="elbow_pitch_link_l"/>
    <origin xyz="0.1146 0.005 0.005" rpy="-1.570796327 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.3000" upper="2.3000" effort="1.5" velocity="6"/>
  </joint>

  <!-- ============ foot contact points ============ -->
  <!-- Massless frames, welded to the ankle links (no inertial on purpose). In the ankle_pitch link frame
       x points down the leg and y forward at q = 0: sole 0.024 m below the ankle axis, toe 0.050 m
       ahead, heel 0.035 m behind, on the foot centre line (z = 0). -->
  <link name="r_toe"/>
  <joint name="r_toe_joint" type="fixed">
    <parent link="ankle_pitch_link_r"/>
    <child link="r_toe"/>
    <origin xyz="0.024 0.050 0" rpy="0 0 0"/>
  </joint>
  <link name="r_heel"/>
  <joint name="r_heel_joint" type="fixed">
    <parent link="ankle_pitch_link_r"/>
    <child link="r_heel"/>
    <origin xyz="0.024 -0.035 0" rpy="0 0 0"/>
  </joint>
  <link name="l_toe"/>
  <joint name="l_toe_joint" type="fixed">
    <parent link="ankle_pitch_link_l"/>
    <child link="l_toe"/>
    <origin xyz="0.024 0.050 0" rpy="0 0 0"/>
  </joint>
  <link name="l_heel"/>
  <joint name="l_heel_joint" type="fixed">
    <parent link="ankle_pitch_link_l"/>
    <child link="l_heel"/>
    <origin xyz="0.024 -0.035 0" rpy="0 0 0"/>
  </joint>
</robot>
