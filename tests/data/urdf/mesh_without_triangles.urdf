<?xml version="1.0"?>
<!-- Broken on purpose: link "hand" uses a mesh without triangles. -->
<robot name="mesh_without_triangles">
  <link name="base_link"/>
  <joint name="wrist" type="continuous">
    <parent link="base_link"/>
    <child link="hand"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="hand">
    <inertial>
      <mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
    <collision>
      <geometry><mesh filename="../meshes/no_triangles.obj"/></geometry>
    </collision>
  </link>
</robot>
