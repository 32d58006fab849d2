<?xml version="1.0"?>
<!--
  hrp2class.urdf: a humanoid of the HRP-2 class, authored for gaitkit (the default robot of
  gait-sim, described in robot.json beside this file; see README.md for how it is generated).
  It is NOT a model of HRP-2: simple boxes, cylinders and point-like links, no meshes, round
  numbers chosen so that the whole agrees with the published figures below.

  Published figures it follows:
  - Total mass 58 kg, height 1.54 m, 30 degrees of freedom (legs 2 x 6, arms 2 x 6 plus a
    1-DOF gripper each, chest 2, neck 2), 6-axis force sensors in the ankles, gyro and
    accelerometer in the torso: K. Kaneko et al., "Humanoid robot HRP-2", IEEE ICRA 2004
    (1539 mm, 58 kg); the NAIST robotics laboratory HRP-2 page
    (naist-robotics.github.io, pages/pages-equipment/HRP-2.md: 154 cm, 58 kg, 30 DOF including
    the 2-DOF waist, 6-axis force sensors in both wrists and ankles, 3-axis gyro and
    accelerometer in the body).
  - Thigh 0.30 m, shank 0.30 m, ankle axes 0.105 m above the sole: HRP-2's half-sitting in
    stack-of-tasks/sot-hrp2 (src/dynamic_graph/sot/hrp2_14/robot.py.in) has hip pitch
    -0.453786, knee 0.872665, ankle pitch -0.418879 rad with the waist at z = 0.648702 m, and
    0.105 + 0.30 cos(0.418879) + 0.30 cos(0.453786) = 0.648702; sot-hrp2's hrp2.py puts the
    foot force-sensor frames 0.105 m below the ankle, i.e. on the sole.
  - IMU frame at (-0.13, 0, 0.118) m in the chest frame: sot-hrp2 hrp2.py (accelerometer and
    gyrometer positions).
  - Hip joints at y = +-0.09 m (feet 0.18 m apart): the initial feet (0, +-0.09) of the
    jrl-walkgen ShortWalk reference computed for HRP-2 (../shared/reference).
  - The 0.8 s step cycle of the experiments of Morisawa et al., IROS 2010, Sec. VI, is recorded
    in robot.json (step_cycle); a URDF has no place for it.
  Project choices, not HRP-2 data: the mass distribution (pelvis 7 kg, legs 8 kg each, chest
  21.5 kg carrying computers and batteries, head 2 kg, arms 5.75 kg each), the link centres of
  mass, the sole rectangle 0.24 x 0.14 m with its centre 0.01 m ahead of and 0.005 m outward
  of the ankle, the force-sensor frames 0.035 m above the sole, joint limits, and inertias
  (solid box, cylinder or sphere of the link's mass; unused by gaitkit's mass/COM queries).

  Result (gait-robot describe, README.md): 58 kg; at the walking posture
  hrp2class-walk-posture.json (HRP-2's half-sitting leg and arm angles, knees bent) the COM is
  0.8104 m above the soles, omega = sqrt(9.81 / 0.8104) = 3.479 1/s; standing straight (all
  joints 0) the head top is at 1.54 m.

  Frames: x forward, y left, z up; joint axes +x, +y, +z (the left gripper's axis is mirrored
  so that symmetric postures are symmetric). The foot links r_foot / l_foot have their origin
  on the ankle axes; their box collision is the sole.
-->
<robot name="hrp2class">
  <!-- Pelvis, the root (floating base). Its origin is on the hip joint axes. -->
  <link name="waist">
    <inertial>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <mass value="7"/>
      <inertia ixx="0.0543666667" ixy="0" ixz="0" iyy="0.0382666667" iyz="0" izz="0.0627666667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><box size="0.2 0.26 0.16"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><box size="0.2 0.26 0.16"/></geometry>
    </collision>
  </link>
  <joint name="chest_yaw" type="revolute">
    <parent link="waist"/>
    <child link="chest_yaw_link"/>
    <origin xyz="0 0 0.12" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.78" upper="0.78" effort="100" velocity="4"/>
  </joint>
  <link name="chest_yaw_link">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.0008" ixy="0" ixz="0" iyy="0.0008" iyz="0" izz="0.0008"/>
    </inertial>
  </link>
  <joint name="chest_pitch" type="revolute">
    <parent link="chest_yaw_link"/>
    <child link="chest"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.09" upper="1.05" effort="200" velocity="4"/>
  </joint>
  <!-- Chest with the computers and batteries (HRP-2 carries both in its torso). -->
  <link name="chest">
    <inertial>
      <origin xyz="-0.01 0 0.3" rpy="0 0 0"/>
      <mass value="20.7"/>
      <inertia ixx="0.5728725" ixy="0" ixz="0" iyy="0.5045625" iyz="0" izz="0.37881"/>
    </inertial>
    <visual>
      <origin xyz="-0.02 0 0.225" rpy="0 0 0"/>
      <geometry><box size="0.3 0.36 0.45"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.02 0 0.225" rpy="0 0 0"/>
      <geometry><box size="0.3 0.36 0.45"/></geometry>
    </collision>
  </link>
  <!-- IMU (accelerometer and gyrometer) at (-0.13, 0, 0.118) in the chest frame, the placement in stack-of-tasks/sot-hrp2 hrp2.py. -->
  <joint name="imu_joint" type="fixed">
    <parent link="chest"/>
    <child link="imu_link"/>
    <origin xyz="-0.13 0 0.118" rpy="0 0 0"/>
  </joint>
  <link name="imu_link"/>
  <joint name="neck_yaw" type="revolute">
    <parent link="chest"/>
    <child link="neck_link"/>
    <origin xyz="0 0 0.46" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.78" upper="0.78" effort="20" velocity="4"/>
  </joint>
  <link name="neck_link">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000108" ixy="0" ixz="0" iyy="0.000108" iyz="0" izz="0.000108"/>
    </inertial>
  </link>
  <joint name="head_pitch" type="revolute">
    <parent link="neck_link"/>
    <child link="head"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.52" upper="0.78" effort="20" velocity="4"/>
  </joint>
  <!-- Head: its top is 1.54 m above the soles when standing straight (all joints at 0). -->
  <link name="head">
    <inertial>
      <origin xyz="0.01 0 0.12" rpy="0 0 0"/>
      <mass value="1.7"/>
      <inertia ixx="0.0134441667" ixy="0" ixz="0" iyy="0.0145208333" iyz="0" izz="0.0102566667"/>
    </inertial>
    <visual>
      <origin xyz="0.01 0 0.13" rpy="0 0 0"/>
      <geometry><box size="0.2 0.18 0.25"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.01 0 0.13" rpy="0 0 0"/>
      <geometry><box size="0.2 0.18 0.25"/></geometry>
    </collision>
  </link>
  <!-- right arm: shoulder pitch, roll, yaw, elbow, wrist yaw, wrist pitch, gripper (HRP-2 arm layout) -->
  <joint name="r_shoulder_pitch" type="revolute">
    <parent link="chest"/>
    <child link="r_shoulder_pitch_link"/>
    <origin xyz="0 -0.25 0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14" upper="1.05" effort="60" velocity="4"/>
  </joint>
  <link name="r_shoulder_pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0006" ixy="0" ixz="0" iyy="0.0006" iyz="0" izz="0.0006"/>
    </inertial>
  </link>
  <joint name="r_shoulder_roll" type="revolute">
    <parent link="r_shoulder_pitch_link"/>
    <child link="r_shoulder_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.66" upper="0.17" effort="60" velocity="4"/>
  </joint>
  <link name="r_shoulder_roll_link">
    <inertial>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0006" ixy="0" ixz="0" iyy="0.0006" iyz="0" izz="0.0006"/>
    </inertial>
  </link>
  <joint name="r_shoulder_yaw" type="revolute">
    <parent link="r_shoulder_roll_link"/>
    <child link="r_upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="1.6" effort="40" velocity="4"/>
  </joint>
  <link name="r_upper_arm">
    <inertial>
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <mass value="1.7"/>
      <inertia ixx="0.0097147917" ixy="0" ixz="0" iyy="0.0097147917" iyz="0" izz="0.00172125"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.25"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.25"/></geometry>
    </collision>
  </link>
  <joint name="r_elbow" type="revolute">
    <parent link="r_upper_arm"/>
    <child link="r_forearm"/>
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="0" effort="40" velocity="4"/>
  </joint>
  <link name="r_forearm">
    <inertial>
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <mass value="1.3"/>
      <inertia ixx="0.0072908333" ixy="0" ixz="0" iyy="0.0072908333" iyz="0" izz="0.00104"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.25"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.25"/></geometry>
    </collision>
  </link>
  <joint name="r_wrist_yaw" type="revolute">
    <parent link="r_forearm"/>
    <child link="r_wrist_yaw_link"/>
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="1.6" effort="20" velocity="4"/>
  </joint>
  <link name="r_wrist_yaw_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000108" ixy="0" ixz="0" iyy="0.000108" iyz="0" izz="0.000108"/>
    </inertial>
  </link>
  <joint name="r_wrist_pitch" type="revolute">
    <parent link="r_wrist_yaw_link"/>
    <child link="r_hand"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="1.6" effort="20" velocity="4"/>
  </joint>
  <link name="r_hand">
    <inertial>
      <origin xyz="0 0 -0.07" rpy="0 0 0"/>
      <mass value="0.95"/>
      <inertia ixx="0.0020583333" ixy="0" ixz="0" iyy="0.0018366667" iyz="0" izz="0.0007916667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.07" rpy="0 0 0"/>
      <geometry><box size="0.06 0.08 0.14"/></geometry>
    </visual>
  </link>
  <joint name="r_gripper" type="revolute">
    <parent link="r_hand"/>
    <child link="r_gripper_link"/>
    <origin xyz="0 0 -0.1" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="10" velocity="4"/>
  </joint>
  <link name="r_gripper_link">
    <inertial>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.00018" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <geometry><box size="0.02 0.06 0.06"/></geometry>
    </visual>
  </link>
  <!-- left arm: shoulder pitch, roll, yaw, elbow, wrist yaw, wrist pitch, gripper (HRP-2 arm layout) -->
  <joint name="l_shoulder_pitch" type="revolute">
    <parent link="chest"/>
    <child link="l_shoulder_pitch_link"/>
    <origin xyz="0 0.25 0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14" upper="1.05" effort="60" velocity="4"/>
  </joint>
  <link name="l_shoulder_pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0006" ixy="0" ixz="0" iyy="0.0006" iyz="0" izz="0.0006"/>
    </inertial>
  </link>
  <joint name="l_shoulder_roll" type="revolute">
    <parent link="l_shoulder_pitch_link"/>
    <child link="l_shoulder_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.17" upper="1.66" effort="60" velocity="4"/>
  </joint>
  <link name="l_shoulder_roll_link">
    <inertial>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0006" ixy="0" ixz="0" iyy="0.0006" iyz="0" izz="0.0006"/>
    </inertial>
  </link>
  <joint name="l_shoulder_yaw" type="revolute">
    <parent link="l_shoulder_roll_link"/>
    <child link="l_upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="1.6" effort="40" velocity="4"/>
  </joint>
  <link name="l_upper_arm">
    <inertial>
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <mass value="1.7"/>
      <inertia ixx="0.0097147917" ixy="0" ixz="0" iyy="0.0097147917" iyz="0" izz="0.00172125"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.25"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.25"/></geometry>
    </collision>
  </link>
  <joint name="l_elbow" type="revolute">
    <parent link="l_upper_arm"/>
    <child link="l_forearm"/>
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="0" effort="40" velocity="4"/>
  </joint>
  <link name="l_forearm">
    <inertial>
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <mass value="1.3"/>
      <inertia ixx="0.0072908333" ixy="0" ixz="0" iyy="0.0072908333" iyz="0" izz="0.00104"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.25"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.25"/></geometry>
    </collision>
  </link>
  <joint name="l_wrist_yaw" type="revolute">
    <parent link="l_forearm"/>
    <child link="l_wrist_yaw_link"/>
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="1.6" effort="20" velocity="4"/>
  </joint>
  <link name="l_wrist_yaw_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000108" ixy="0" ixz="0" iyy="0.000108" iyz="0" izz="0.000108"/>
    </inertial>
  </link>
  <joint name="l_wrist_pitch" type="revolute">
    <parent link="l_wrist_yaw_link"/>
    <child link="l_hand"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="1.6" effort="20" velocity="4"/>
  </joint>
  <link name="l_hand">
    <inertial>
      <origin xyz="0 0 -0.07" rpy="0 0 0"/>
      <mass value="0.95"/>
      <inertia ixx="0.0020583333" ixy="0" ixz="0" iyy="0.0018366667" iyz="0" izz="0.0007916667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.07" rpy="0 0 0"/>
      <geometry><box size="0.06 0.08 0.14"/></geometry>
    </visual>
  </link>
  <joint name="l_gripper" type="revolute">
    <parent link="l_hand"/>
    <child link="l_gripper_link"/>
    <origin xyz="0 0 -0.1" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="10" velocity="4"/>
  </joint>
  <link name="l_gripper_link">
    <inertial>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.00018" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <geometry><box size="0.02 0.06 0.06"/></geometry>
    </visual>
  </link>
  <!-- right leg: hip yaw, roll, pitch, knee, ankle pitch, roll (HRP-2 leg layout); thigh 0.30 m, shank 0.30 m, ankle 0.105 m above the sole -->
  <joint name="r_hip_yaw" type="revolute">
    <parent link="waist"/>
    <child link="r_hip_yaw_link"/>
    <origin xyz="0 -0.09 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.78" upper="0.78" effort="200" velocity="4"/>
  </joint>
  <link name="r_hip_yaw_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0004"/>
    </inertial>
  </link>
  <joint name="r_hip_roll" type="revolute">
    <parent link="r_hip_yaw_link"/>
    <child link="r_hip_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.35" effort="200" velocity="4"/>
  </joint>
  <link name="r_hip_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.9"/>
      <inertia ixx="0.001296" ixy="0" ixz="0" iyy="0.001296" iyz="0" izz="0.001296"/>
    </inertial>
  </link>
  <joint name="r_hip_pitch" type="revolute">
    <parent link="r_hip_roll_link"/>
    <child link="r_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.2" upper="0.7" effort="300" velocity="4"/>
  </joint>
  <link name="r_thigh">
    <inertial>
      <origin xyz="0 0 -0.11" rpy="0 0 0"/>
      <mass value="3.2"/>
      <inertia ixx="0.02688" ixy="0" ixz="0" iyy="0.02688" iyz="0" izz="0.00576"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.3"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.3"/></geometry>
    </collision>
  </link>
  <joint name="r_knee" type="revolute">
    <parent link="r_thigh"/>
    <child link="r_shank"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.6" effort="300" velocity="4"/>
  </joint>
  <link name="r_shank">
    <inertial>
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.014625" ixy="0" ixz="0" iyy="0.014625" iyz="0" izz="0.00225"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.3"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.3"/></geometry>
    </collision>
  </link>
  <joint name="r_ankle_pitch" type="revolute">
    <parent link="r_shank"/>
    <child link="r_ankle_pitch_link"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.3" upper="0.7" effort="300" velocity="4"/>
  </joint>
  <link name="r_ankle_pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.000256" ixy="0" ixz="0" iyy="0.000256" iyz="0" izz="0.000256"/>
    </inertial>
  </link>
  <joint name="r_ankle_roll" type="revolute">
    <parent link="r_ankle_pitch_link"/>
    <child link="r_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.35" effort="200" velocity="4"/>
  </joint>
  <!-- right foot: its origin is the ankle; the collision box is the sole, 0.24 x 0.14 m, bottom face 0.105 m below the ankle, centre 0.01 m ahead and 0.005 m outward -->
  <link name="r_foot">
    <inertial>
      <origin xyz="0.015 -0.005 -0.075" rpy="0 0 0"/>
      <mass value="1.3"/>
      <inertia ixx="0.0022966667" ixy="0" ixz="0" iyy="0.0064133333" iyz="0" izz="0.0083633333"/>
    </inertial>
    <visual>
      <origin xyz="0.01 -0.005 -0.085" rpy="0 0 0"/>
      <geometry><box size="0.24 0.14 0.04"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.01 -0.005 -0.085" rpy="0 0 0"/>
      <geometry><box size="0.24 0.14 0.04"/></geometry>
    </collision>
  </link>
  <!-- right 6-axis force/torque sensor frame, 0.035 m above the sole -->
  <joint name="r_foot_ft_joint" type="fixed">
    <parent link="r_foot"/>
    <child link="r_foot_ft_sensor"/>
    <origin xyz="0 0 -0.07" rpy="0 0 0"/>
  </joint>
  <link name="r_foot_ft_sensor"/>
  <!-- left leg: hip yaw, roll, pitch, knee, ankle pitch, roll (HRP-2 leg layout); thigh 0.30 m, shank 0.30 m, ankle 0.105 m above the sole -->
  <joint name="l_hip_yaw" type="revolute">
    <parent link="waist"/>
    <child link="l_hip_yaw_link"/>
    <origin xyz="0 0.09 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.78" upper="0.78" effort="200" velocity="4"/>
  </joint>
  <link name="l_hip_yaw_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0004"/>
    </inertial>
  </link>
  <joint name="l_hip_roll" type="revolute">
    <parent link="l_hip_yaw_link"/>
    <child link="l_hip_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.35" upper="0.6" effort="200" velocity="4"/>
  </joint>
  <link name="l_hip_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.9"/>
      <inertia ixx="0.001296" ixy="0" ixz="0" iyy="0.001296" iyz="0" izz="0.001296"/>
    </inertial>
  </link>
  <joint name="l_hip_pitch" type="revolute">
    <parent link="l_hip_roll_link"/>
    <child link="l_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.2" upper="0.7" effort="300" velocity="4"/>
  </joint>
  <link name="l_thigh">
    <inertial>
      <origin xyz="0 0 -0.11" rpy="0 0 0"/>
      <mass value="3.2"/>
      <inertia ixx="0.02688" ixy="0" ixz="0" iyy="0.02688" iyz="0" izz="0.00576"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.3"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.3"/></geometry>
    </collision>
  </link>
  <joint name="l_knee" type="revolute">
    <parent link="l_thigh"/>
    <child link="l_shank"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.6" effort="300" velocity="4"/>
  </joint>
  <link name="l_shank">
    <inertial>
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.014625" ixy="0" ixz="0" iyy="0.014625" iyz="0" izz="0.00225"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.3"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.3"/></geometry>
    </collision>
  </link>
  <joint name="l_ankle_pitch" type="revolute">
    <parent link="l_shank"/>
    <child link="l_ankle_pitch_link"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.3" upper="0.7" effort="300" velocity="4"/>
  </joint>
  <link name="l_ankle_pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.000256" ixy="0" ixz="0" iyy="0.000256" iyz="0" izz="0.000256"/>
    </inertial>
  </link>
  <joint name="l_ankle_roll" type="revolute">
    <parent link="l_ankle_pitch_link"/>
    <child link="l_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.35" upper="0.6" effort="200" velocity="4"/>
  </joint>
  <!-- left foot: its origin is the ankle; the collision box is the sole, 0.24 x 0.14 m, bottom face 0.105 m below the ankle, centre 0.01 m ahead and 0.005 m outward -->
  <link name="l_foot">
    <inertial>
      <origin xyz="0.015 0.005 -0.075" rpy="0 0 0"/>
      <mass value="1.3"/>
      <inertia ixx="0.0022966667" ixy="0" ixz="0" iyy="0.0064133333" iyz="0" izz="0.0083633333"/>
    </inertial>
    <visual>
      <origin xyz="0.01 0.005 -0.085" rpy="0 0 0"/>
      <geometry><box size="0.24 0.14 0.04"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.01 0.005 -0.085" rpy="0 0 0"/>
      <geometry><box size="0.24 0.14 0.04"/></geometry>
    </collision>
  </link>
  <!-- left 6-axis force/torque sensor frame, 0.035 m above the sole -->
  <joint name="l_foot_ft_joint" type="fixed">
    <parent link="l_foot"/>
    <child link="l_foot_ft_sensor"/>
    <origin xyz="0 0 -0.07" rpy="0 0 0"/>
  </joint>
  <link name="l_foot_ft_sensor"/>
</robot>
