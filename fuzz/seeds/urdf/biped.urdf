<?xml version="1.0"?>
<robot name="biped">
  <link name="torso"><inertial><origin xyz="0 0 0.2"/><mass value="10"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="r_leg"><inertial><origin xyz="0 0 -0.25"/><mass value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="l_leg"><inertial><origin xyz="0 0 -0.25"/><mass value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="r_foot"><inertial><origin xyz="0.05 0 -0.05"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><origin xyz="0.02 0 -0.08" rpy="0 0 0"/><geometry><box size="0.2 0.1 0.02"/></geometry></collision></link>
  <link name="l_foot"><inertial><origin xyz="0.05 0 -0.05"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><origin xyz="0.02 0 -0.08" rpy="0 0 0"/><geometry><box size="0.2 0.1 0.02"/></geometry></collision></link>
  <link name="r_ft_sensor"/>
  <link name="imu_link"/>
  <joint name="r_hip" type="revolute"><parent link="torso"/><child link="r_leg"/><origin xyz="0 -0.1 0"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="l_hip" type="revolute"><parent link="torso"/><child link="l_leg"/><origin xyz="0 0.1 0"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="r_hip" multiplier="1" offset="0"/></joint>
  <joint name="r_ankle" type="revolute"><parent link="r_leg"/><child link="r_foot"/><origin xyz="0 0 -0.5"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="l_ankle" type="continuous"><parent link="l_leg"/><child link="l_foot"/><origin xyz="0 0 -0.5" rpy="0 0 0"/><axis xyz="0 1 0"/></joint>
  <joint name="r_ft_joint" type="fixed"><parent link="r_foot"/><child link="r_ft_sensor"/><origin xyz="0.02 0 -0.06"/></joint>
  <joint name="imu_joint" type="fixed"><parent link="torso"/><child link="imu_link"/><origin xyz="0 0 0.3" rpy="0.1 0 0"/></joint>
</robot>
