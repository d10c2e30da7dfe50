<?xml version="1.0"?>
<!-- A small arm exercising every feature of the loader (tests/sim/urdf_loader_test.cpp):
     revolute, continuous, fixed and prismatic joints; box, cylinder, sphere and mesh geometry;
     a mesh relative to this file, a scaled mesh and a package:// mesh; inertials with origin
     offsets and full (non-diagonal) tensors; joint limits and damping. -->
<robot name="two_link_arm">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>

  <link name="base_link">
    <inertial>
      <origin xyz="0.01 -0.02 0.03" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.06" iyz="0" izz="0.07"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><box size="0.2 0.3 0.1"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><box size="0.2 0.3 0.1"/></geometry>
    </collision>
  </link>

  <joint name="shoulder" type="revolute">
    <parent link="base_link"/>
    <child link="upper_arm"/>
    <origin xyz="0.1 0.02 0.2" rpy="0.1 0.2 0.3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.25" effort="30" velocity="2"/>
    <dynamics damping="0.7" friction="0"/>
  </joint>

  <link name="upper_arm">
    <inertial>
      <origin xyz="0.15 0.01 -0.02" rpy="0.3 -0.2 0.1"/>
      <mass value="2.0"/>
      <inertia ixx="0.02" ixy="0.001" ixz="-0.002" iyy="0.03" iyz="0.0015" izz="0.025"/>
    </inertial>
    <visual>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="0.3"/></geometry>
      <material name="blue"><color rgba="0.1 0.2 0.9 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="0.3"/></geometry>
    </collision>
  </link>

  <joint name="elbow" type="continuous">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0.3 -0.01 0.02" rpy="-0.2 0.5 0.4"/>
    <axis xyz="0.6 0.8 0"/>
    <dynamics damping="0.3"/>
  </joint>

  <link name="forearm">
    <inertial>
      <origin xyz="0.1 0.02 0.01" rpy="0.2 0.1 -0.3"/>
      <mass value="1.0"/>
      <inertia ixx="0.004" ixy="-0.0005" ixz="0.0003" iyy="0.006" iyz="0.0002" izz="0.005"/>
    </inertial>
    <visual>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
  </link>

  <joint name="wrist_fixed" type="fixed">
    <parent link="forearm"/>
    <child link="hand"/>
    <origin xyz="0.2 0.03 0.05" rpy="0.3 -0.4 1.0"/>
  </joint>

  <link name="hand">
    <inertial>
      <origin xyz="0.03 -0.01 0.02" rpy="-0.5 0.2 0.7"/>
      <mass value="0.5"/>
      <inertia ixx="0.001" ixy="0.0001" ixz="-0.0002" iyy="0.0015" iyz="0.00005" izz="0.0012"/>
    </inertial>
    <visual>
      <origin xyz="0.01 0.02 0.03" rpy="0.1 0.2 0.3"/>
      <geometry><mesh filename="../meshes/cube.obj" scale="2 2 2"/></geometry>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://nsr_test_data/meshes/cube.obj"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="../meshes/cube.obj" scale="0.04 0.05 0.06"/></geometry>
    </collision>
  </link>

  <joint name="slider" type="prismatic">
    <parent link="hand"/>
    <child link="finger"/>
    <origin xyz="0.05 0.02 -0.01" rpy="0 0.3 0.2"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.01" upper="0.04" effort="10" velocity="0.1"/>
    <dynamics damping="5.0"/>
  </joint>

  <link name="finger">
    <inertial>
      <origin xyz="0.01 0 0.02" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.00015"/>
    </inertial>
    <visual>
      <geometry><box size="0.02 0.01 0.04"/></geometry>
    </visual>
    <collision>
      <geometry><box size="0.02 0.01 0.04"/></geometry>
    </collision>
  </link>
</robot>
