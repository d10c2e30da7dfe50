<?xml version="1.0"?>
<!-- Two sibling links whose boxes overlap by 10 cm in y at q = 0 (tests/sim/urdf_loader_test.cpp);
     the base has no collider. -->
<robot name="overlapping_siblings">
  <link name="base_link"/>
  <joint name="left_hinge" type="continuous">
    <parent link="base_link"/>
    <child link="left_link"/>
    <axis xyz="1 0 0"/>
  </joint>
  <link name="left_link">
    <inertial>
      <origin xyz="0 0.05 0.1"/>
      <mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
    <collision>
      <origin xyz="0 0.05 0.1"/>
      <geometry><box size="0.2 0.2 0.2"/></geometry>
    </collision>
  </link>
  <joint name="right_hinge" type="continuous">
    <parent link="base_link"/>
    <child link="right_link"/>
    <axis xyz="1 0 0"/>
  </joint>
  <link name="right_link">
    <inertial>
      <origin xyz="0 -0.05 0.1"/>
      <mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
    <collision>
      <origin xyz="0 -0.05 0.1"/>
      <geometry><box size="0.2 0.2 0.2"/></geometry>
    </collision>
  </link>
</robot>
