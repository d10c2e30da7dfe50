<?xml version="1.0"?>
<!-- Broken on purpose: link "light_link" has mass 0. -->
<robot name="zero_mass">
  <link name="base_link"/>
  <joint name="hinge" type="continuous">
    <parent link="base_link"/>
    <child link="light_link"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="light_link">
    <inertial>
      <mass value="0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
</robot>
