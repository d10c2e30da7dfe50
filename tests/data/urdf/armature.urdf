<?xml version="1.0"?>
<!-- One link on a revolute joint about z (tests/sim/urdf_loader_test.cpp); its principal axes
     are the link axes, so armature about z adds to the z moment only. -->
<robot name="armature">
  <link name="base_link"/>
  <joint name="spin" type="revolute">
    <parent link="base_link"/>
    <child link="rotor"/>
    <origin xyz="0 0 0.5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <link name="rotor">
    <inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="1.5"/>
      <inertia ixx="0.011" ixy="0" ixz="0" iyy="0.023" iyz="0" izz="0.031"/>
    </inertial>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="base_link"/>
    <child link="carriage"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <link name="carriage">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
</robot>
