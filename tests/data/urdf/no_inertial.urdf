<?xml version="1.0"?>
<!-- Broken on purpose: link "ghost_link" is moved by joint "hinge" but has no <inertial>. -->
<robot name="no_inertial">
  <link name="base_link"/>
  <joint name="hinge" type="revolute">
    <parent link="base_link"/>
    <child link="ghost_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <link name="ghost_link">
    <visual><geometry><box size="0.1 0.1 0.1"/></geometry></visual>
  </link>
</robot>
