<?xml version="1.0"?>
<!-- Broken on purpose: joint "free_flyer" is floating, which the loader does not support. -->
<robot name="floating_joint">
  <link name="base_link"/>
  <joint name="free_flyer" type="floating">
    <parent link="base_link"/>
    <child link="body"/>
  </joint>
  <link name="body">
    <inertial>
      <mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
</robot>
