<?xml version="1.0"?>
<!-- Broken on purpose: link "impossible_link" has principal moments 0.01, 0.01, 0.05, which
     violate the triangle inequality (0.01 + 0.01 < 0.05): no rigid body has that inertia. -->
<robot name="bad_inertia">
  <link name="base_link"/>
  <joint name="hinge" type="continuous">
    <parent link="base_link"/>
    <child link="impossible_link"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="impossible_link">
    <inertial>
      <mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.05"/>
    </inertial>
  </link>
</robot>
