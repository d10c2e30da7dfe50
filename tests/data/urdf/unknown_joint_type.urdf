<?xml version="1.0"?>
<!-- Broken on purpose: joint "wrist_ball" has a type URDF does not know ("ball"). -->
<robot name="unknown_joint_type">
  <link name="base_link"/>
  <joint name="wrist_ball" type="ball">
    <parent link="base_link"/>
    <child link="hand"/>
  </joint>
  <link name="hand">
    <inertial>
      <mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
</robot>
