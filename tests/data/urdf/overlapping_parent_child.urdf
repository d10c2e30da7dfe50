<?xml version="1.0"?>
<!-- Parent-child colliders that overlap at q = 0 (tests/sim/urdf_loader_test.cpp): the base box
     overlaps link1's box by 5 cm, link1's box overlaps link2's by 5 cm; link2 is clear of the
     base. The boxes are off the joint axes (x), so a contact push would turn the joints. -->
<robot name="overlapping_parent_child">
  <link name="base_link">
    <collision>
      <geometry><box size="0.2 0.2 0.2"/></geometry>
    </collision>
  </link>
  <joint name="j1" type="continuous">
    <parent link="base_link"/>
    <child link="link1"/>
    <axis xyz="1 0 0"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0 0.05 0.15"/>
      <mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
    <collision>
      <origin xyz="0 0.05 0.15"/>
      <geometry><box size="0.2 0.2 0.2"/></geometry>
    </collision>
  </link>
  <joint name="j2" type="continuous">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.3"/>
    <axis xyz="1 0 0"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0 0.05 0"/>
      <mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
    <collision>
      <origin xyz="0 0.05 0"/>
      <geometry><box size="0.2 0.2 0.2"/></geometry>
    </collision>
  </link>
</robot>
