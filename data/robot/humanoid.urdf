<?xml version="1.0"?>
<!--
  Exemplar humanoid: a pelvis-fixed upper body in the proportions of an adult
  (after the Sarcos DB humanoid of Pollard & Hodgins), used by the planner
  (host/, via KDL) and by the ODE simulator (sim/). One file for both.

  Frames: the root link `pelvis` is welded to the world; its origin is the
  world origin. World z is up, the robot faces +x, its left is +y.

  17 revolute joints, in this order (the order of every joint vector in
  Exemplar): waist_yaw, waist_pitch, waist_roll, then per arm (r_ first,
  then l_) shoulder_pitch, shoulder_roll, shoulder_yaw, elbow, wrist_yaw,
  wrist_pitch, wrist_roll.

  Zero pose: torso upright, arms hanging straight down, elbows straight.
  Sign conventions (axes mirrored left/right, so both arms read alike):
    waist_yaw   + turns the torso to the robot's left (about +z)
    waist_pitch + bends forward (about +y)
    waist_roll  + leans to the robot's right (about +x)
    shoulder_pitch + flexion: the arm swings forward and up
    shoulder_roll  + abduction: the arm swings out to its own side
    shoulder_yaw   + internal rotation about the upper arm
    elbow          + flexion (0 = straight)
    wrist_yaw      + twists the hand about the forearm like shoulder_yaw
    wrist_pitch    + swings the hand forward at the zero pose (as the elbow)
    wrist_roll     + swings the hand out to its own side at the zero pose

  Geometry: shoulders 0.45 m above the pelvis origin and 0.20 m to either
  side; upper arm 0.30 m; forearm 0.27 m; the hand link's frame is at the
  wrist and its collision sphere (radius 0.04 m, the contact surface) is
  centred 0.08 m past the wrist. Masses: pelvis 10 kg (fixed), torso 25 kg,
  upper arm 2.5 kg, forearm 1.5 kg, hand 0.5 kg, small masses at the
  intermediate joint links; inertias are those of solid boxes, cylinders and
  spheres of these sizes. Collision shapes are boxes, cylinders and spheres
  (shortened at the joints so adjacent links do not overlap).
-->
<robot name="exemplar_humanoid">
  <material name="shell"><color rgba="0.82 0.82 0.85 1"/></material>
  <material name="joint"><color rgba="0.25 0.25 0.3 1"/></material>
  <material name="right"><color rgba="0.85 0.35 0.3 1"/></material>
  <material name="left"><color rgba="0.3 0.45 0.85 1"/></material>

  <!-- Pelvis: the root link; the simulator welds it to the world at the world origin. -->
  <link name="pelvis">
    <inertial>
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <mass value="10"/>
      <inertia ixx="0.106667" ixy="0" ixz="0" iyy="0.0546667" iyz="0" izz="0.118667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <geometry><box size="0.2 0.32 0.16"/></geometry>
      <material name="shell"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <geometry><box size="0.2 0.32 0.16"/></geometry>
    </collision>
  </link>

  <!-- Waist: three intersecting axes 0.10 m above the pelvis origin. -->
  <joint name="waist_yaw" type="revolute">
    <parent link="pelvis"/>
    <child link="waist_yaw_link"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.7" upper="0.7" velocity="3" effort="150"/>
  </joint>
  <link name="waist_yaw_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.00144" ixy="0" ixz="0" iyy="0.00144" iyz="0" izz="0.00144"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
      <material name="joint"/>
    </visual>
  </link>
  <joint name="waist_pitch" type="revolute">
    <parent link="waist_yaw_link"/>
    <child link="waist_pitch_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.35" upper="0.9" velocity="3" effort="150"/>
  </joint>
  <link name="waist_pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.00144" ixy="0" ixz="0" iyy="0.00144" iyz="0" izz="0.00144"/>
    </inertial>
  </link>
  <joint name="waist_roll" type="revolute">
    <parent link="waist_pitch_link"/>
    <child link="torso"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.45" upper="0.45" velocity="3" effort="150"/>
  </joint>
  <link name="torso">
    <inertial>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <mass value="25"/>
      <inertia ixx="0.603333" ixy="0" ixz="0" iyy="0.434167" iyz="0" izz="0.370833"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.22" rpy="0 0 0"/>
      <geometry><box size="0.22 0.3 0.36"/></geometry>
      <material name="shell"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.22" rpy="0 0 0"/>
      <geometry><box size="0.22 0.3 0.36"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0.5" rpy="0 0 0"/>
      <geometry><sphere radius="0.1"/></geometry>
      <material name="shell"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.5" rpy="0 0 0"/>
      <geometry><sphere radius="0.1"/></geometry>
    </collision>
  </link>

  <!-- Right arm (r_): 7 joints, hanging straight down at the zero pose. -->
  <joint name="r_shoulder_pitch" type="revolute">
    <parent link="torso"/>
    <child link="r_shoulder_pitch_link"/>
    <origin xyz="0 -0.2 0.35" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.8" upper="3" velocity="5" effort="100"/>
  </joint>
  <link name="r_shoulder_pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0004"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.055"/></geometry>
      <material name="joint"/>
    </visual>
  </link>
  <joint name="r_shoulder_roll" type="revolute">
    <parent link="r_shoulder_pitch_link"/>
    <child link="r_shoulder_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.6" upper="2.8" velocity="5" effort="100"/>
  </joint>
  <link name="r_shoulder_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0004"/>
    </inertial>
  </link>
  <joint name="r_shoulder_yaw" type="revolute">
    <parent link="r_shoulder_roll_link"/>
    <child link="r_upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.3" upper="1.3" velocity="5" effort="80"/>
  </joint>
  <link name="r_upper_arm">
    <inertial>
      <origin xyz="0 0 -0.13" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.0200156" ixy="0" ixz="0" iyy="0.0200156" iyz="0" izz="0.00253125"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.2"/></geometry>
      <material name="right"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.2"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0 -0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
      <material name="joint"/>
    </visual>
  </link>
  <joint name="r_elbow" type="revolute">
    <parent link="r_upper_arm"/>
    <child link="r_forearm"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="2.5" velocity="6" effort="60"/>
  </joint>
  <link name="r_forearm">
    <inertial>
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.00957188" ixy="0" ixz="0" iyy="0.00957188" iyz="0" izz="0.00091875"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.135" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.19"/></geometry>
      <material name="right"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.135" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.19"/></geometry>
    </collision>
  </link>
  <joint name="r_wrist_yaw" type="revolute">
    <parent link="r_forearm"/>
    <child link="r_wrist_yaw_link"/>
    <origin xyz="0 0 -0.27" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" velocity="6" effort="20"/>
  </joint>
  <link name="r_wrist_yaw_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.15"/>
      <!-- izz includes the wrist-yaw drive's reflected rotor inertia (armature, 2 g m^2): without it the
           joint's effective inertia is the hand's spin alone (0.41 g m^2) and a 1 kHz PD with kd 0.4
           sits at h kd / I = 0.98 of the sampled-damping limit 2, which rang in closed loop. -->
      <inertia ixx="5.4e-05" ixy="0" ixz="0" iyy="5.4e-05" iyz="0" izz="2.054e-03"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.03"/></geometry>
      <material name="joint"/>
    </visual>
  </link>
  <joint name="r_wrist_pitch" type="revolute">
    <parent link="r_wrist_yaw_link"/>
    <child link="r_wrist_pitch_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.2" upper="1.2" velocity="6" effort="20"/>
  </joint>
  <link name="r_wrist_pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="3.6e-05" ixy="0" ixz="0" iyy="3.6e-05" iyz="0" izz="3.6e-05"/>
    </inertial>
  </link>
  <joint name="r_wrist_roll" type="revolute">
    <parent link="r_wrist_pitch_link"/>
    <child link="r_hand"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.5" upper="0.5" velocity="6" effort="20"/>
  </joint>
  <link name="r_hand">
    <inertial>
      <origin xyz="0 0 -0.08" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.00032" ixy="0" ixz="0" iyy="0.00032" iyz="0" izz="0.00032"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.08" rpy="0 0 0"/>
      <geometry><sphere radius="0.04"/></geometry>
      <material name="right"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.08" rpy="0 0 0"/>
      <geometry><sphere radius="0.04"/></geometry>
    </collision>
  </link>

  <!-- Left arm (l_): 7 joints, hanging straight down at the zero pose. -->
  <joint name="l_shoulder_pitch" type="revolute">
    <parent link="torso"/>
    <child link="l_shoulder_pitch_link"/>
    <origin xyz="0 0.2 0.35" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.8" upper="3" velocity="5" effort="100"/>
  </joint>
  <link name="l_shoulder_pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0004"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.055"/></geometry>
      <material name="joint"/>
    </visual>
  </link>
  <joint name="l_shoulder_roll" type="revolute">
    <parent link="l_shoulder_pitch_link"/>
    <child link="l_shoulder_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="2.8" velocity="5" effort="100"/>
  </joint>
  <link name="l_shoulder_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0004"/>
    </inertial>
  </link>
  <joint name="l_shoulder_yaw" type="revolute">
    <parent link="l_shoulder_roll_link"/>
    <child link="l_upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-1.3" upper="1.3" velocity="5" effort="80"/>
  </joint>
  <link name="l_upper_arm">
    <inertial>
      <origin xyz="0 0 -0.13" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.0200156" ixy="0" ixz="0" iyy="0.0200156" iyz="0" izz="0.00253125"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.2"/></geometry>
      <material name="left"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.2"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0 -0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
      <material name="joint"/>
    </visual>
  </link>
  <joint name="l_elbow" type="revolute">
    <parent link="l_upper_arm"/>
    <child link="l_forearm"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="2.5" velocity="6" effort="60"/>
  </joint>
  <link name="l_forearm">
    <inertial>
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.00957188" ixy="0" ixz="0" iyy="0.00957188" iyz="0" izz="0.00091875"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.135" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.19"/></geometry>
      <material name="left"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.135" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.19"/></geometry>
    </collision>
  </link>
  <joint name="l_wrist_yaw" type="revolute">
    <parent link="l_forearm"/>
    <child link="l_wrist_yaw_link"/>
    <origin xyz="0 0 -0.27" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-1.5" upper="1.5" velocity="6" effort="20"/>
  </joint>
  <link name="l_wrist_yaw_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.15"/>
      <!-- izz includes the wrist-yaw drive's reflected rotor inertia (armature, 2 g m^2): without it the
           joint's effective inertia is the hand's spin alone (0.41 g m^2) and a 1 kHz PD with kd 0.4
           sits at h kd / I = 0.98 of the sampled-damping limit 2, which rang in closed loop. -->
      <inertia ixx="5.4e-05" ixy="0" ixz="0" iyy="5.4e-05" iyz="0" izz="2.054e-03"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.03"/></geometry>
      <material name="joint"/>
    </visual>
  </link>
  <joint name="l_wrist_pitch" type="revolute">
    <parent link="l_wrist_yaw_link"/>
    <child link="l_wrist_pitch_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.2" upper="1.2" velocity="6" effort="20"/>
  </joint>
  <link name="l_wrist_pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="3.6e-05" ixy="0" ixz="0" iyy="3.6e-05" iyz="0" izz="3.6e-05"/>
    </inertial>
  </link>
  <joint name="l_wrist_roll" type="revolute">
    <parent link="l_wrist_pitch_link"/>
    <child link="l_hand"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" velocity="6" effort="20"/>
  </joint>
  <link name="l_hand">
    <inertial>
      <origin xyz="0 0 -0.08" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.00032" ixy="0" ixz="0" iyy="0.00032" iyz="0" izz="0.00032"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.08" rpy="0 0 0"/>
      <geometry><sphere radius="0.04"/></geometry>
      <material name="left"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.08" rpy="0 0 0"/>
      <geometry><sphere radius="0.04"/></geometry>
    </collision>
  </link>

</robot>
