<?xml version="1.0"?>
<!-- Test fixture: the shape of PAL Robotics' Tiago (example-robot-data tiago_description/robots/tiago.urdf)
     cut down to a mobile base with an antenna, the torso lift and two arm joints. The antenna's inertia is
     copied from Tiago's base_antenna_left_link: its principal moments are -3.53e-8, 3.50e-8, 9.09e-8
     (not physical). The other numbers are made up. -->
<robot name="tiago_antenna">
  <link name="base_footprint"/>
  <link name="base_link">
    <inertial><origin xyz="0 0 0.1" rpy="0 0 0"/><mass value="28"/>
      <inertia ixx="0.4" ixy="0" ixz="0" iyy="0.4" iyz="0" izz="0.3"/></inertial>
  </link>
  <joint name="base_footprint_joint" type="fixed"><parent link="base_footprint"/><child link="base_link"/>
    <origin xyz="0 0 0.0762" rpy="0 0 0"/></joint>
  <link name="base_antenna_left_link">
    <inertial><origin rpy="0 0 0" xyz="0 0 0"/><mass value="0.000001"/>
      <inertia ixx="0.00000002371" ixy="0.00000006119" ixz="0.00000001179" iyy="0.00000002833" iyz="0.00000000774" izz="0.00000003849"/>
    </inertial>
  </link>
  <joint name="base_antenna_left_joint" type="fixed"><parent link="base_link"/><child link="base_antenna_left_link"/>
    <origin xyz="-0.2 0.1 0.2" rpy="0 0 0"/></joint>
  <link name="torso_lift_link">
    <inertial><origin xyz="-0.04 0 -0.05" rpy="0 0 0"/><mass value="5"/>
      <inertia ixx="0.2" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.05"/></inertial>
  </link>
  <joint name="torso_lift_joint" type="prismatic"><parent link="base_link"/><child link="torso_lift_link"/>
    <origin xyz="-0.062 0 0.87" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit effort="2000" lower="0" upper="0.35" velocity="0.07"/></joint>
  <link name="arm_1_link">
    <inertial><origin xyz="0.06 0 0" rpy="0 0 0"/><mass value="1.5"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.004"/></inertial>
  </link>
  <joint name="arm_1_joint" type="revolute"><parent link="torso_lift_link"/><child link="arm_1_link"/>
    <origin xyz="0.155 0.014 -0.151" rpy="0 0 -1.5708"/><axis xyz="0 0 1"/>
    <limit effort="43" lower="0.07" upper="2.68" velocity="1.95"/></joint>
  <link name="arm_2_link">
    <inertial><origin xyz="0.15 0 0" rpy="0 0 0"/><mass value="1.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.008" iyz="0" izz="0.008"/></inertial>
  </link>
  <joint name="arm_2_joint" type="revolute"><parent link="arm_1_link"/><child link="arm_2_link"/>
    <origin xyz="0.125 0.018 -0.031" rpy="1.5708 0 0"/><axis xyz="0 0 1"/>
    <limit effort="43" lower="-1.5" upper="1.02" velocity="1.95"/></joint>
</robot>
