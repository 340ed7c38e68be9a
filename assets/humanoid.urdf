<?xml version="1.0"?>
<!--
  reachlab humanoid upper body: 13 revolute DoF (torso 2, right arm 7, neck 2, eyes 2).
  Frames: x forward, y left, z up. Every joint origin has rpy="0 0 0", so at q = 0 every
  link frame is parallel to the world frame. Units: m, kg, kg m^2, rad, rad/s, N m.
  Right arm is S-R-S: the three shoulder axes meet at one point, the three wrist axes at another.
  Frame `hand` = palm centre; frame `gaze` = cyclopean eye, line of sight = its +x axis.
  Inertias are solid box / cylinder / sphere formulas about the geometric centre.
  See assets/README.md.
-->
<robot name="reachlab_humanoid">

  <material name="grey"><color rgba="0.6 0.6 0.6 1.0"/></material>
  <material name="blue"><color rgba="0.2 0.35 0.7 1.0"/></material>
  <material name="skin"><color rgba="0.9 0.75 0.62 1.0"/></material>
  <material name="dark"><color rgba="0.1 0.1 0.1 1.0"/></material>

  <!-- ============================ root / fixed base ============================ -->
  <link name="base">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/>
    </inertial>
  </link>

  <joint name="base_to_pelvis" type="fixed">
    <parent link="base"/>
    <child link="pelvis"/>
    <origin xyz="0 0 0.95" rpy="0 0 0"/>
  </joint>

  <!-- pelvis: box 0.18 (x) x 0.28 (y) x 0.14 (z), 10 kg, centre 0.14 below the lumbar point -->
  <link name="pelvis">
    <inertial>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="0.0816667" ixy="0" ixz="0" iyy="0.0433333" iyz="0" izz="0.0923333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <geometry><box size="0.18 0.28 0.14"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <geometry><box size="0.18 0.28 0.14"/></geometry>
    </collision>
  </link>

  <!-- ================================== torso ================================== -->
  <joint name="torso_yaw" type="revolute">
    <parent link="pelvis"/>
    <child link="torso_yaw_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.7" upper="0.7" effort="150" velocity="1.0"/>
    <dynamics damping="1.0"/>
  </joint>

  <link name="torso_yaw_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="1.28e-4" ixy="0" ixz="0" iyy="1.28e-4" iyz="0" izz="1.28e-4"/>
    </inertial>
  </link>

  <joint name="torso_pitch" type="revolute">
    <parent link="torso_yaw_link"/>
    <child link="torso"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.25" upper="0.6" effort="200" velocity="1.0"/>
    <dynamics damping="1.0"/>
  </joint>

  <!-- chest: box 0.20 (x) x 0.30 (y) x 0.50 (z), 25 kg, from the torso_pitch axis up -->
  <link name="torso">
    <inertial>
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <mass value="25.0"/>
      <inertia ixx="0.7083333" ixy="0" ixz="0" iyy="0.6041667" iyz="0" izz="0.2708333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <geometry><box size="0.20 0.30 0.50"/></geometry>
      <material name="blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <geometry><box size="0.20 0.30 0.50"/></geometry>
    </collision>
  </link>

  <!-- ================================ right arm ================================ -->
  <!-- shoulder point: (0, -0.21, 0.42) from the torso_pitch frame; all 3 axes pass through it -->
  <joint name="r_shoulder_pitch" type="revolute">
    <parent link="torso"/>
    <child link="r_shoulder_pitch_link"/>
    <origin xyz="0 -0.21 0.42" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.8" upper="3.0" effort="90" velocity="2.5"/>
    <dynamics damping="0.5"/>
  </joint>

  <link name="r_shoulder_pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="1.28e-4" ixy="0" ixz="0" iyy="1.28e-4" iyz="0" izz="1.28e-4"/>
    </inertial>
  </link>

  <joint name="r_shoulder_roll" type="revolute">
    <parent link="r_shoulder_pitch_link"/>
    <child link="r_shoulder_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.3" upper="2.8" effort="90" velocity="2.5"/>
    <dynamics damping="0.5"/>
  </joint>

  <link name="r_shoulder_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="1.28e-4" ixy="0" ixz="0" iyy="1.28e-4" iyz="0" izz="1.28e-4"/>
    </inertial>
  </link>

  <joint name="r_shoulder_yaw" type="revolute">
    <parent link="r_shoulder_roll_link"/>
    <child link="r_upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.4" upper="1.4" effort="90" velocity="2.5"/>
    <dynamics damping="0.5"/>
  </joint>

  <!-- upper arm: cylinder r 0.045, length 0.30 along -z, 2.0 kg -->
  <link name="r_upper_arm">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0160125" ixy="0" ixz="0" iyy="0.0160125" iyz="0" izz="0.002025"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.30"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.30"/></geometry>
    </collision>
  </link>

  <joint name="r_elbow" type="revolute">
    <parent link="r_upper_arm"/>
    <child link="r_forearm"/>
    <origin xyz="0 0 -0.30" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="2.5" effort="60" velocity="3.0"/>
    <dynamics damping="0.3"/>
  </joint>

  <!-- forearm: cylinder r 0.04, length 0.27 along -z, 1.2 kg. The collision cylinder stops
       0.05 short of the wrist: the hand box, swung by the wrist to its limits, reaches up to
       about 0.03 above the wrist centre and must not touch it. -->
  <link name="r_forearm">
    <inertial>
      <origin xyz="0 0 -0.135" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.00777" ixy="0" ixz="0" iyy="0.00777" iyz="0" izz="0.00096"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.135" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.27"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.11" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.22"/></geometry>
    </collision>
  </link>

  <!-- wrist point: 0.27 below the elbow; all 3 wrist axes pass through it -->
  <joint name="r_wrist_pronation" type="revolute">
    <parent link="r_forearm"/>
    <child link="r_wrist_pronation_link"/>
    <origin xyz="0 0 -0.27" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" effort="20" velocity="4.0"/>
    <dynamics damping="0.1"/>
  </joint>

  <link name="r_wrist_pronation_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="1.28e-4" ixy="0" ixz="0" iyy="1.28e-4" iyz="0" izz="1.28e-4"/>
    </inertial>
  </link>

  <joint name="r_wrist_pitch" type="revolute">
    <parent link="r_wrist_pronation_link"/>
    <child link="r_wrist_pitch_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.2" upper="1.2" effort="20" velocity="4.0"/>
    <dynamics damping="0.1"/>
  </joint>

  <link name="r_wrist_pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="1.28e-4" ixy="0" ixz="0" iyy="1.28e-4" iyz="0" izz="1.28e-4"/>
    </inertial>
  </link>

  <joint name="r_wrist_yaw" type="revolute">
    <parent link="r_wrist_pitch_link"/>
    <child link="r_hand_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.4" upper="0.6" effort="20" velocity="4.0"/>
    <dynamics damping="0.1"/>
  </joint>

  <!-- hand: box 0.09 (x, thumb side forward) x 0.03 (y, palm faces +y) x 0.08 (z), 0.45 kg,
       centred between the wrist point and the palm centre -->
  <link name="r_hand_link">
    <inertial>
      <origin xyz="0 0 -0.04" rpy="0 0 0"/>
      <mass value="0.45"/>
      <inertia ixx="0.00027375" ixy="0" ixz="0" iyy="0.00054375" iyz="0" izz="0.0003375"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.04" rpy="0 0 0"/>
      <geometry><box size="0.09 0.03 0.08"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.04" rpy="0 0 0"/>
      <geometry><box size="0.09 0.03 0.08"/></geometry>
    </collision>
  </link>

  <joint name="r_hand_frame" type="fixed">
    <parent link="r_hand_link"/>
    <child link="hand"/>
    <origin xyz="0 0 -0.08" rpy="0 0 0"/>
  </joint>

  <!-- palm centre, 0.08 beyond the wrist point along the hand axis (-z at q = 0) -->
  <link name="hand">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/>
    </inertial>
  </link>

  <!-- ================================ head / eyes ================================ -->
  <joint name="neck_pan" type="revolute">
    <parent link="torso"/>
    <child link="neck_pan_link"/>
    <origin xyz="0 0 0.55" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.2" upper="1.2" effort="30" velocity="2.5"/>
    <dynamics damping="0.3"/>
  </joint>

  <link name="neck_pan_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="1.28e-4" ixy="0" ixz="0" iyy="1.28e-4" iyz="0" izz="1.28e-4"/>
    </inertial>
  </link>

  <joint name="neck_tilt" type="revolute">
    <parent link="neck_pan_link"/>
    <child link="head"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.6" upper="0.8" effort="30" velocity="2.5"/>
    <dynamics damping="0.3"/>
  </joint>

  <!-- head: sphere r 0.10 centred 0.10 above the neck axes, 4.5 kg -->
  <link name="head">
    <inertial>
      <origin xyz="0 0 0.10" rpy="0 0 0"/>
      <mass value="4.5"/>
      <inertia ixx="0.018" ixy="0" ixz="0" iyy="0.018" iyz="0" izz="0.018"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.10" rpy="0 0 0"/>
      <geometry><sphere radius="0.10"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.10" rpy="0 0 0"/>
      <geometry><sphere radius="0.10"/></geometry>
    </collision>
  </link>

  <!-- cyclopean eye point: (0.09, 0, 0.08) from the neck_tilt axis; both eye axes pass through it -->
  <joint name="eyes_tilt" type="revolute">
    <parent link="head"/>
    <child link="eyes_tilt_link"/>
    <origin xyz="0.09 0 0.08" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.6" upper="0.6" effort="3" velocity="6.0"/>
    <dynamics damping="0.1"/>
  </joint>

  <link name="eyes_tilt_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1.25e-5" ixy="0" ixz="0" iyy="1.25e-5" iyz="0" izz="1.25e-5"/>
    </inertial>
  </link>

  <joint name="eyes_version" type="revolute">
    <parent link="eyes_tilt_link"/>
    <child link="eyes"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="3" velocity="6.0"/>
    <dynamics damping="0.1"/>
  </joint>

  <!-- eyes: visual only (it sits inside the head sphere), no collision -->
  <link name="eyes">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1.25e-5" ixy="0" ixz="0" iyy="1.25e-5" iyz="0" izz="1.25e-5"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.015"/></geometry>
      <material name="dark"/>
    </visual>
  </link>

  <joint name="gaze_frame" type="fixed">
    <parent link="eyes"/>
    <child link="gaze"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <!-- cyclopean camera: line of sight = +x of this frame -->
  <link name="gaze">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/>
    </inertial>
  </link>

</robot>
