<?xml version="1.0"?>
<!-- Broken on purpose: the <link name="unclosed_link"> tag is never closed. -->
<robot name="malformed_xml">
  <link name="base_link"/>
  <link name="unclosed_link">
    <inertial>
      <mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
</robot>
